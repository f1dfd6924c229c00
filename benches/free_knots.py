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
from hstraj import _continuation, _strategies
from hstraj._backends import BACKENDS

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
            walls = [ipopt_path(problem) for _ in range(repeats)]
            wall, r = statistics.median(w for w, _ in walls), walls[-1][1]
            gap = r.total_time / REFERENCE[e] - 1
            print(f"| {e} | hybrid, IPOPT path | {r.total_time:.7f} | {gap:+.1e} | {wall * 1e3:.0f} ms |")


def random_problem(seed: int, n_joints: int, n_points: int, free_knots: int) -> hstraj.Problem:
    rng = np.random.default_rng(seed)
    return hstraj.Problem(
        np.cumsum(rng.uniform(-60, 60, size=(n_points, n_joints)), axis=0),
        rng.uniform(50, 150, n_joints),
        rng.uniform(40, 120, n_joints),
        rng.uniform(40, 150, n_joints),
        free_knots=free_knots,
    )


#: The shapes (joints, via-points) of BENCHMARKS.md's random free-knot problems, by case.
RANDOM_SHAPES = [(1, 2), (3, 3), (7, 2), (2, 4), (6, 4), (4, 6), (7, 6), (2, 8), (6, 8)]


def benchmark_problem(case: int, free_knots: int) -> hstraj.Problem:
    """The random free-knot problem of BENCHMARKS.md of shape `RANDOM_SHAPES[case]` (seed
    2000 + case) with `free_knots` per interval."""
    joints, points = RANDOM_SHAPES[case]
    return random_problem(2000 + case, joints, points, free_knots)


def with_limits(problem: hstraj.Problem, margin: float | np.ndarray) -> hstraj.Problem:
    """`problem` with joint position limits `margin` (per joint, or one for all) outside its
    via-points' range."""
    waypoints = problem.waypoints
    return hstraj.Problem(
        waypoints,
        problem.max_velocity,
        problem.max_acceleration,
        problem.max_jerk,
        min_position=waypoints.min(axis=0) - margin,
        max_position=waypoints.max(axis=0) + margin,
        free_knots=problem.free_knots,
    )


def random_restarts(problem: hstraj.Problem, starts: int, seed: int):
    """(best total time, wall time per start) of IPOPT from `starts` random points: shapes
    uniform in [0.2, 1] scaled to feasibility, free positions uniform in the via-point range."""
    rng = np.random.default_rng(seed)
    solve = BACKENDS["ipopt"].prepare(problem, BACKENDS["ipopt"].options())
    lo, hi = problem.waypoints.min(axis=0), problem.waypoints.max(axis=0)
    times, walls = [], []
    for _ in range(starts):
        began = time.perf_counter()
        free = rng.uniform(lo, hi, size=(problem.n_free, problem.n_joints))
        h = problem.scale_to_limits(rng.uniform(0.2, 1.0, problem.n_intervals), free)
        r = solve(problem.variables(h, free))
        walls.append(time.perf_counter() - began)
        times.append(r.total_time if r.feasible else np.inf)
    return np.array(times), np.array(walls)


def ipopt_path(problem: hstraj.Problem):
    """The default's free-knot continuation with IPOPT at every level (the default until
    session 5; `_continuation.LOCAL_SOLVERS`), from the same start as the default (Harmony
    Search's polished optimum without free knots): (wall time, result)."""

    def solve():
        base = hstraj.solve(problem.with_free_knots(0), method="hybrid")
        return _continuation.continuation(problem, base, "hybrid", local="ipopt")

    return timed(solve, 1)


def random_table(starts: int) -> None:
    print(
        f"\n| joints | via-points | e | default (s) | default wall | IPOPT path (s) | IPOPT path wall "
        f"| best of {starts} starts (s) | default's gap | multi-start at the default's time budget: gap |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    worst = 0.0
    for case, (joints, points) in enumerate(RANDOM_SHAPES):
        for e in (1, 2):
            problem = benchmark_problem(case, e)
            wall, r = timed(lambda problem=problem: hstraj.solve(problem), 1)
            ipopt_wall, ipopt = ipopt_path(problem)
            assert r.feasible and ipopt.feasible
            times, walls = random_restarts(problem, starts, seed=1000 + case)
            best = min(times.min(), r.total_time, ipopt.total_time)
            within = times[: max(1, int(np.searchsorted(np.cumsum(walls), wall, side="right")))]
            gap, budget_gap = r.total_time / best - 1, within.min() / best - 1
            worst = max(worst, gap)
            print(
                f"| {joints} | {points} | {e} | {r.total_time:.6f} | {wall:.2f} s | {ipopt.total_time:.6f} "
                f"| {ipopt_wall:.2f} s | {times.min():.6f} | {gap:.1e} "
                f"| {budget_gap:.1e} ({len(within)} starts) |"
            )
    print(f"\nworst gap of the default to the best known: {worst:.1e}")


def native_table() -> None:
    """The IPOPT path (IPOPT at every continuation level, the default until session 5) and
    the default (the native path) side by side, one solve each, on the paper's problem
    (e = 1..4) and the random problems: total time, wall time, and the default's gap to the
    IPOPT path."""
    print("| problem | IPOPT path (s) | wall | native path, the default (s) | wall | gap |")
    print("|---|---|---|---|---|---|")
    cases = [(f"paper, e = {e}", hstraj.paper_problem().with_free_knots(e)) for e in range(1, 5)]
    for case, (joints, points) in enumerate(RANDOM_SHAPES):
        for e in (1, 2):
            cases.append((f"{joints} x {points}, e = {e}", benchmark_problem(case, e)))
    for label, problem in cases:
        ipopt_wall, ipopt = ipopt_path(problem)
        wall, r = timed(lambda problem=problem: hstraj.solve(problem), 1)
        assert r.feasible and ipopt.feasible
        gap = r.total_time / ipopt.total_time - 1
        print(
            f"| {label} | {ipopt.total_time:.7f} | {ipopt_wall:.2f} s | {r.total_time:.7f} | {wall:.2f} s "
            f"| {gap:+.1e} |",
            flush=True,
        )


def the_old_default(problem: hstraj.Problem) -> hstraj.Result:
    """`hstraj.solve(problem)` as it was until session 5 for free-knot problems: Harmony
    Search then SLSQP without free knots, IPOPT at every continuation level, then the
    position-limit guard, as now."""
    if not problem.n_free:
        return hstraj.solve(problem)
    base = _strategies.search_and_polish(problem.with_free_knots(0), hstraj.HarmonyConfig(), None, False)
    run = _continuation.continuation(problem, base, "hybrid", local="ipopt")
    return hstraj.Result.from_run(_strategies.within_position_limits(problem, run))


def position_limits_table() -> None:
    """The paper's problem with joint position limits `margin` degrees outside the
    via-points' range, e = 0, 1, 2: the IPOPT path and the default side by side."""
    print("| limits outside the via range | e | IPOPT path (s) | wall | the default (s) | wall |")
    print("|---|---|---|---|---|---|")
    paper = hstraj.paper_problem()
    for margin in (1.0, 2.0, 5.0):
        for e in (0, 1, 2):
            problem = with_limits(paper.with_free_knots(e), margin)
            wall, r = timed(lambda problem=problem: hstraj.solve(problem), 1)
            ipopt_wall, ipopt = timed(lambda problem=problem: the_old_default(problem), 1) if e else (wall, r)
            assert r.feasible and ipopt.feasible
            print(
                f"| {margin:g} degrees | {e} | {ipopt.total_time:.6f} | {ipopt_wall:.2f} s | {r.total_time:.6f} "
                f"| {wall:.2f} s |",
                flush=True,
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--starts", type=int, default=20)
    parser.add_argument("--skip-paper", action="store_true")
    parser.add_argument("--skip-random", action="store_true")
    parser.add_argument("--native", action="store_true", help="only the IPOPT path and the default side by side")
    args = parser.parse_args()
    machine = platform.processor() or platform.machine()
    print(
        f"machine: {machine}, {os.cpu_count()} cores, Python {platform.python_version()}, hstraj {hstraj.__version__}\n"
    )
    if args.native:
        native_table()
        print()
        position_limits_table()
        return
    if not args.skip_paper:
        paper_table(args.repeats)
    if not args.skip_random:
        random_table(args.starts)


if __name__ == "__main__":
    main()
