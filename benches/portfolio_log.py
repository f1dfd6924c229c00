"""Where the free-knot default's local solves go: every native solve of `hstraj.solve` (each
start in each variable set, with each inertia test) logged by its status and iterations, and
IPOPT's fallback solves counted with their wall time and listed by level (iterations, status,
end point, and whether the solve gave the level's best), on the 46 free-knot problems of
BENCHMARKS.md "Session 17" (the paper's problem at e = 1..4; with position limits 1, 2 and 5
degrees outside its via range at e = 1 and 2; the 18 random problems of `free_knots.py`, with
and without limits 5% of each joint's via range outside). Prints the table of BENCHMARKS.md
"Session 20" ("Where the native iterations go"), the converged solves' iteration counts and
the table of IPOPT's solves of BENCHMARKS.md "Session 21".
The solves are deterministic, so on one machine the table is the same on every run,
whatever the load (the wall times are not).

    python benches/portfolio_log.py [--paper-only]
"""

from __future__ import annotations

import argparse
import collections
import statistics
import time

import hstraj
from free_knots import RANDOM_SHAPES, benchmark_problem, with_limits
from hstraj import _continuation, _native
from hstraj._run import best_of


def problems(paper_only: bool):
    paper = hstraj.paper_problem()
    for e in (1, 2, 3, 4):
        yield f"paper, e = {e}", paper.with_free_knots(e)
    for margin in (1.0, 2.0, 5.0):
        for e in (1, 2):
            degrees = "degree" if margin == 1 else "degrees"
            yield f"paper, limits {margin:g} {degrees} outside, e = {e}", with_limits(paper.with_free_knots(e), margin)
    if paper_only:
        return
    for case, (joints, points) in enumerate(RANDOM_SHAPES):
        for e in (1, 2):
            problem = benchmark_problem(case, e)
            yield f"random {joints} x {points}, e = {e}", problem
            span = problem.waypoints.max(axis=0) - problem.waypoints.min(axis=0)
            yield f"random {joints} x {points}, limits 5% outside, e = {e}", with_limits(problem, 0.05 * span)


class LoggedCore:
    """A problem's core with its `native_solve` logged: one (inertia, status, iterations) per
    solve, into `log`."""

    def __init__(self, core, log):
        self._core, self._log = core, log

    def __getattr__(self, name):
        return getattr(self._core, name)

    def native_solve(self, rows, *, inertia, **options):
        runs = self._core.native_solve(rows, inertia=inertia, **options)
        self._log.extend((test, status, iterations) for (_, status, iterations), test in zip(runs, inertia))
        return runs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--paper-only", action="store_true", help="only the paper's problem (10 cases)")
    args = parser.parse_args()
    native_log, ipopt_walls, ipopt_runs, ipopt_levels = [], [], [], []
    distinct_runs, ipopt_from_each = _native.distinct_runs, _continuation._ipopt_from_each
    solve_level = _continuation.solve_level
    solving = ""

    def logged_runs(level, starts, *options):
        core = level._core
        level._core = LoggedCore(core, native_log)
        try:
            return distinct_runs(level, starts, *options)
        finally:
            level._core = core

    def timed_ipopt(solver, starts):
        began = time.perf_counter()
        runs = ipopt_from_each(solver, starts)
        ipopt_walls.append((len(runs), time.perf_counter() - began))
        ipopt_runs.extend(runs)
        return runs

    def listed_level(level, *args, **kwargs):
        before = len(ipopt_runs)
        results = solve_level(level, *args, **kwargs)
        if len(ipopt_runs) > before:
            best = best_of(results)
            ipopt_levels.append((solving, max(level.free_knots), [(r, r is best) for r in ipopt_runs[before:]]))
        return results

    _native.distinct_runs, _continuation._ipopt_from_each = logged_runs, timed_ipopt
    _continuation.solve_level = listed_level
    began = time.perf_counter()
    print("| problem | total time (s) | native solves | IPOPT's fallback solves | wall |")
    print("|---|---|---|---|---|")
    for name, problem in problems(args.paper_only):
        solving = name
        before, fallbacks = len(native_log), len(ipopt_walls)
        start = time.perf_counter()
        result = hstraj.solve(problem)
        wall = time.perf_counter() - start
        ipopt = sum(n for n, _ in ipopt_walls[fallbacks:])
        print(f"| {name} | {result.total_time:.9f} | {len(native_log) - before} | {ipopt} | {wall:.2f} s |", flush=True)
    total = time.perf_counter() - began

    tally = collections.defaultdict(lambda: [0, 0])
    for test, status, iterations in native_log:
        tally[test, status][0] += 1
        tally[test, status][1] += iterations
    statuses = sorted({status for _, status, _ in native_log})
    print(f"\n| inertia test | {' | '.join(statuses)} |")
    print(f"|---|{'---|' * len(statuses)}")
    for test in sorted({test for test, _, _ in native_log}):
        cells = [f"{tally[test, s][0]:,} / {tally[test, s][1]:,}" for s in statuses]
        print(f"| {test}: solves / iterations | {' | '.join(cells)} |")
    iterations = sum(n for _, _, n in native_log)
    converged = [n for _, status, n in native_log if status in _native.NATIVE_CONVERGED]
    print(
        f"\n{len(native_log):,} native solves, {iterations:,} iterations; converged or acceptable: "
        f"median {statistics.median(converged):g} iterations, {sum(n > 100 for n in converged)} above 100, "
        f"{sum(n > 120 for n in converged)} above 120"
    )
    print(
        f"IPOPT's fallback: {sum(n for n, _ in ipopt_walls)} solves at {len(ipopt_walls)} levels, "
        f"{sum(w for _, w in ipopt_walls):.1f} s of {total:.1f} s in all"
    )
    print("\n| problem | level (free knots) | IPOPT's solves: iterations, status, total time (s) |")
    print("|---|---|---|")
    for name, knots, runs in ipopt_levels:
        marks = [("" if r.feasible else " infeasible") + (" (best)" if won else "") for r, won in runs]
        cells = [f"{r.nit} {r.status}, {r.total_time:.9f}{mark}" for (r, _), mark in zip(runs, marks)]
        print(f"| {name} | {knots} | {'; '.join(cells)} |")


if __name__ == "__main__":
    main()
