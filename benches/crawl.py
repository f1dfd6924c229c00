"""The native method where it crawls, against IPOPT from the same start: the default's two
slowest free-knot problems of BENCHMARKS.md (the paper's problem with position limits
2 degrees outside its via-points, and the random 4 x 6 problem of `free_knots.py` with
limits 5% of each joint's via range outside, both with 2 free knots per interval), from
their naive starts, one native solve in each variable set and with each inertia test (at
the default's caps: 150 iterations with the pivots' signs, 600 with their count), and
IPOPT with the default's fallback options. Prints the status, iterations, total time and
wall time of each: the measure for the next step on the native method (BENCHMARKS.md,
"Session 20": static 2 x 2 pivots and a restoration phase, each measured alone, neither
enough).

    python benches/crawl.py
"""

from __future__ import annotations

import time

import numpy as np

import hstraj
from free_knots import RANDOM_SHAPES, benchmark_problem, with_limits
from hstraj import _continuation, _ipopt
from hstraj._backends import BACKENDS


def problems():
    yield "paper, limits 2 degrees outside, e = 2", with_limits(hstraj.paper_problem().with_free_knots(2), 2.0)
    random = benchmark_problem(RANDOM_SHAPES.index((4, 6)), 2)
    span = random.waypoints.max(axis=0) - random.waypoints.min(axis=0)
    yield "random 4 x 6, limits 5% outside, e = 2", with_limits(random, 0.05 * span)


def main() -> None:
    print("| problem | solver | status | iterations | total time (s) | wall |")
    print("|---|---|---|---|---|---|")
    for name, problem in problems():
        start = problem.naive_start()
        solvers = []
        for inertia, cap in (("signs", None), ("count", _continuation.FALLBACK_MAX_ITER)):
            for variables in ("raw", "scaled"):
                options = BACKENDS["native"].options(variables=(variables,), inertia=inertia, max_iterations=cap)
                solvers.append((f"native, {variables}, {inertia}", BACKENDS["native"].prepare(problem, options)))
        if _ipopt.available():
            solvers.append(
                ("IPOPT (the fallback's options)", _ipopt.IpoptSolver(problem, _continuation.FALLBACK_OPTIONS).solve)
            )
        for label, solve in solvers:
            began = time.perf_counter()
            run = solve(np.array(start))
            wall = time.perf_counter() - began
            status = run.message.rsplit(": ", 1)[-1]
            total = f"{run.total_time:.9f}" if run.feasible else "infeasible"
            print(f"| {name} | {label} | {status} | {run.nit} | {total} | {wall * 1e3:.0f} ms |", flush=True)


if __name__ == "__main__":
    main()
