"""Free knots: the paper's problem with e = 0..4 free knots per via-interval, every method
(total time, gap to the reference optimum, median wall time), and random problems with e = 1
and 2, where the default method is measured against the best of 20 independent starts of
IPOPT (random shapes and free positions) and against those starts at the same time budget.

    python benches/free_knots.py [--repeats 5] [--starts 20]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numpy as np

import hstraj
from hstraj import _continuation
from hstraj._ipopt import IpoptSolver

REFERENCE = {0: 8.530954416844, 1: 7.874780, 2: 7.713157, 3: 7.670445, 4: 7.664579}


def timed(call, repeats):
    walls, result = [], None
    for _ in range(repeats):
        began = time.perf_counter()
        result = call()
        walls.append(time.perf_counter() - began)
    return statistics.median(walls), result


def paper_table(repeats: int) -> None:
    print("| free knots per interval | method | total time (s) | gap to the reference | median wall time |")
    print("|---|---|---|---|---|")
    base = hstraj.paper_problem()
    for e in range(5):
        problem = base.with_free_knots(e)
        methods = ["hs", "hybrid", "sqp", "ipopt"]
        for method in methods:
            runs = 1 if (method == "sqp" and e >= 3) else repeats  # SLSQP is slow there
            wall, r = timed(lambda method=method, problem=problem: hstraj.solve(problem, method=method), runs)
            assert r.feasible, (e, method)
            gap = r.total_time / REFERENCE[e] - 1
            print(f"| {e} | {method} | {r.total_time:.7f} | {gap:+.1e} | {wall * 1e3:.0f} ms |")
        if e:
            walls = [native_path(problem) for _ in range(repeats)]
            wall, r = statistics.median(w for w, _ in walls), walls[-1][1]
            gap = r.total_time / REFERENCE[e] - 1
            print(f"| {e} | hybrid, native path | {r.total_time:.7f} | {gap:+.1e} | {wall * 1e3:.0f} ms |")


def random_problem(seed: int, n_joints: int, n_points: int, free_knots: int) -> hstraj.Problem:
    rng = np.random.default_rng(seed)
    return hstraj.Problem(
        np.cumsum(rng.uniform(-60, 60, size=(n_points, n_joints)), axis=0),
        rng.uniform(50, 150, n_joints),
        rng.uniform(40, 120, n_joints),
        rng.uniform(40, 150, n_joints),
        free_knots=free_knots,
    )


def random_restarts(problem: hstraj.Problem, starts: int, seed: int):
    """(best total time, wall time per start) of IPOPT from `starts` random points: shapes
    uniform in [0.2, 1] scaled to feasibility, free positions uniform in the via-point range."""
    rng = np.random.default_rng(seed)
    solver = IpoptSolver(problem)
    lo, hi = problem.waypoints.min(axis=0), problem.waypoints.max(axis=0)
    times, walls = [], []
    for _ in range(starts):
        began = time.perf_counter()
        free = rng.uniform(lo, hi, size=(problem.n_free, problem.n_joints))
        h = problem.scale_to_limits(rng.uniform(0.2, 1.0, problem.n_intervals), free)
        r = solver.solve(problem.variables(h, free))
        walls.append(time.perf_counter() - began)
        times.append(r.total_time if r.feasible else np.inf)
    return np.array(times), np.array(walls)


def native_path(problem: hstraj.Problem):
    """The default's free-knot continuation with the native solver at its first levels
    (`_continuation.LOCAL_SOLVERS`), from the same start as the default (Harmony Search's
    polished optimum without free knots): (wall time, result)."""

    def solve():
        base = hstraj.solve(problem.with_free_knots(0), method="hybrid")
        return _continuation.continuation(problem, base, "hybrid", local="native")

    return timed(solve, 1)


def random_table(starts: int) -> None:
    print(
        f"\n| joints | via-points | e | default (s) | default wall | native path (s) | native path wall "
        f"| best of {starts} starts (s) | default's gap | multi-start at the default's time budget: gap |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    worst = 0.0
    shapes = [(1, 2), (3, 3), (7, 2), (2, 4), (6, 4), (4, 6), (7, 6), (2, 8), (6, 8)]
    for case, (joints, points) in enumerate(shapes):
        for e in (1, 2):
            problem = random_problem(2000 + case, joints, points, e)
            wall, r = timed(lambda problem=problem: hstraj.solve(problem), 1)
            native_wall, native = native_path(problem)
            assert r.feasible and native.feasible
            times, walls = random_restarts(problem, starts, seed=1000 + case)
            best = min(times.min(), r.total_time, native.total_time)
            within = times[: max(1, int(np.searchsorted(np.cumsum(walls), wall, side="right")))]
            gap, budget_gap = r.total_time / best - 1, within.min() / best - 1
            worst = max(worst, gap)
            print(
                f"| {joints} | {points} | {e} | {r.total_time:.6f} | {wall:.2f} s | {native.total_time:.6f} "
                f"| {native_wall:.2f} s | {times.min():.6f} | {gap:.1e} "
                f"| {budget_gap:.1e} ({len(within)} starts) |"
            )
    print(f"\nworst gap of the default to the best known: {worst:.1e}")


def native_table() -> None:
    """The default (IPOPT at every continuation level) and the native path side by side, one
    solve each, on the paper's problem (e = 1..4) and the random problems: total time, wall
    time, and the native path's gap to the default."""
    print("| problem | IPOPT path, the default (s) | wall | native path (s) | wall | gap |")
    print("|---|---|---|---|---|---|")
    cases = [(f"paper, e = {e}", hstraj.paper_problem().with_free_knots(e)) for e in range(1, 5)]
    shapes = [(1, 2), (3, 3), (7, 2), (2, 4), (6, 4), (4, 6), (7, 6), (2, 8), (6, 8)]
    for case, (joints, points) in enumerate(shapes):
        for e in (1, 2):
            cases.append((f"{joints} x {points}, e = {e}", random_problem(2000 + case, joints, points, e)))
    for label, problem in cases:
        wall, r = timed(lambda problem=problem: hstraj.solve(problem), 1)
        native_wall, native = native_path(problem)
        assert r.feasible and native.feasible
        gap = native.total_time / r.total_time - 1
        print(
            f"| {label} | {r.total_time:.7f} | {wall:.2f} s | {native.total_time:.7f} | {native_wall:.2f} s "
            f"| {gap:+.1e} |",
            flush=True,
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--starts", type=int, default=20)
    parser.add_argument("--skip-paper", action="store_true")
    parser.add_argument("--skip-random", action="store_true")
    parser.add_argument("--native", action="store_true", help="only the default and the native path side by side")
    args = parser.parse_args()
    machine = platform.processor() or platform.machine()
    print(
        f"machine: {machine}, {os.cpu_count()} cores, Python {platform.python_version()}, hstraj {hstraj.__version__}\n"
    )
    if args.native:
        native_table()
        return
    if not args.skip_paper:
        paper_table(args.repeats)
    if not args.skip_random:
        random_table(args.starts)


if __name__ == "__main__":
    main()
