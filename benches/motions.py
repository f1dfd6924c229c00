"""Motions as robots run them (issue 19): via tolerances, re-planning from mid-motion, and
every method on random problems with random admissible end states.

    python benches/motions.py              # the tables of BENCHMARKS.md, "Via tolerances"
                                           # and "Motions in motion"
    python benches/motions.py --quick      # fewer problems, starts and repeats

Via tolerances: the paper's problem with every intermediate via-point's tolerance 1, 2 and 5
degrees, e = 0 and 4. The default's total time and wall time against exact passage (solved
in turn with it, medians), the largest distance from a box (negative: inside) of the motion
sampled at each via knot, and the tolerant problem's own continuation ("hybrid": Harmony
Search of e = 0, then every level with the tolerances) for comparison.

Re-plan: the default's e = 4 optimum of the paper's problem, cut at t (3 s is the issue's
target), re-planned from its state there through the remaining via-points with e = 4: its
total time against the rest of the original motion, the start state's error, the wall time;
and the default given the rest of the motion as a start (`x0=Trajectory.remainder`).

Random problems: random-walk via-points, random limits, random end states each joint can
hold (a fraction of the limits that leaves the velocity room to stop). Every method's result
is checked under dense sampling (100,001 samples); "best of 20" is the best of SLSQP from 20
independent random starts (shapes uniform in [0.2, 1], `Problem.start_intervals`) and
IPOPT from the same starts where casadi is installed.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import hstraj


def moving(problem: hstraj.Problem, seed: int, fraction: float = 0.5) -> hstraj.Problem:
    """`problem` with random end states each joint can hold (tests/test_end_states.py)."""
    rng = np.random.default_rng(seed)
    vc, ac, jc = problem.max_velocity, problem.max_acceleration, problem.max_jerk
    states = {}
    for side in ("start", "end"):
        a = rng.uniform(-fraction, fraction, problem.n_joints) * np.minimum(ac, np.sqrt(vc * jc))
        room = vc - a * a / (2 * jc)
        states[f"{side}_velocity"] = rng.uniform(-fraction, fraction, problem.n_joints) * room
        states[f"{side}_acceleration"] = a
    return hstraj.Problem(**{**problem._arguments(), **states})


def random_walk(seed: int, n_joints: int, n_points: int) -> hstraj.Problem:
    rng = np.random.default_rng(seed)
    steps = rng.uniform(-60, 60, size=(n_points, n_joints))
    steps[0] = rng.uniform(-90, 90, n_joints)
    return hstraj.Problem(
        np.cumsum(steps, axis=0),
        rng.uniform(50, 200, n_joints),
        rng.uniform(30, 150, n_joints),
        rng.uniform(30, 150, n_joints),
    )


def feasible_densely(result) -> bool:
    p, tr = result.problem, result.trajectory
    s = tr.sample(np.linspace(0, tr.duration, 100_001))
    slack = 1 + 1e-9
    return bool(
        np.all(np.abs(s.velocity).max(axis=0) <= p.max_velocity * slack)
        and np.all(np.abs(s.acceleration).max(axis=0) <= p.max_acceleration * slack)
        and np.all(np.abs(s.jerk).max(axis=0) <= p.max_jerk * slack)
    )


def timed(function, repeat: int):
    times, out = [], None
    for _ in range(repeat):
        began = time.perf_counter()
        out = function()
        times.append(time.perf_counter() - began)
    return out, statistics.median(times)


def outside_the_boxes(result) -> float:
    """The largest distance of the motion, sampled at its via knots, outside its box (as a
    fraction of the tolerance where there is one; negative inside)."""
    p, tr = result.problem, result.trajectory
    at_vias = tr.sample(tr.knot_times[p.knot_kinds == "via"]).position
    tolerant = p.via_tolerance > 0
    offset = np.abs(at_vias - p.waypoints)
    return float(np.max((offset[tolerant] - p.via_tolerance[tolerant]) / p.via_tolerance[tolerant]))


def tolerance_table(degrees, free_knots, repeat: int) -> None:
    print(
        "| e | tolerance (deg) | total time (s) | against exact | own continuation (s) "
        "| outside the boxes (max, of the tolerance) | wall (median) | against exact |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for e in free_knots:
        exact_problem = hstraj.paper_problem().with_free_knots(e)
        problems = [exact_problem.with_via_tolerance(d) for d in degrees]
        walls = {d: [] for d in (0, *degrees)}
        results = {}
        for _ in range(repeat):  # in turn, so that the ratios are side by side
            for d, problem in zip((0, *degrees), (exact_problem, *problems)):
                began = time.perf_counter()
                results[d] = hstraj.solve(problem)
                walls[d].append(time.perf_counter() - began)
        exact, exact_wall = results[0], statistics.median(walls[0])
        print(f"| {e} | 0 | {exact.total_time:.9f} | | | | {exact_wall:.3f} s | |")
        for d, problem in zip(degrees, problems):
            r, wall = results[d], statistics.median(walls[d])
            assert r.feasible and feasible_densely(r)
            own = hstraj.solve(problem, "hybrid")
            print(
                f"| {e} | {d:g} | {r.total_time:.9f} | {r.total_time / exact.total_time - 1:+.3%} | "
                f"{own.total_time:.9f} | {outside_the_boxes(r):+.1e} | {wall:.3f} s | {wall / exact_wall:.2f}x |",
                flush=True,
            )


def replan_table(cuts, repeat: int) -> None:
    paper = hstraj.paper_problem().with_free_knots(4)
    original, wall = timed(lambda: hstraj.solve(paper), 1)
    print(f"The paper's problem, e = 4, the default: {original.total_time:.9f} s in {wall:.2f} s\n")
    print(
        "| cut at (s) | via-points left | rest of the original (s) | re-planned (s) | difference "
        "| start state error | wall (median) | with x0 = the rest (s) | difference | wall (median) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for cut in cuts:
        problem = hstraj.Problem.continuing(original.trajectory, cut)
        replanned, wall = timed(lambda problem=problem: hstraj.solve(problem), repeat)
        x0 = original.trajectory.remainder(cut, problem)
        warm, warm_wall = timed(lambda problem=problem, x0=x0: hstraj.solve(problem, x0=x0), repeat)
        state, start = original.trajectory.state(cut), replanned.trajectory.state(0.0)
        error = max(
            np.abs(state.position - start.position).max(),
            np.abs(state.velocity - start.velocity).max(),
            np.abs(state.acceleration - start.acceleration).max(),
        )
        rest = original.total_time - cut
        print(
            f"| {cut:g} | {problem.n_points - 1} | {rest:.9f} | {replanned.total_time:.9f} | "
            f"{replanned.total_time - rest:+.1e} | {error:.1e} | {wall:.2f} s | {warm.total_time:.9f} | "
            f"{warm.total_time - rest:+.1e} | {warm_wall:.2f} s |",
            flush=True,
        )


def random_table(cases, starts: int, repeat: int) -> None:
    methods = {"auto": {}, "hs": {}, "sqp": {}, "ipopt": {}, "hybrid": {}}
    if not hstraj._ipopt.available():
        del methods["ipopt"]
    print(
        "| joints | via-points | e | best of "
        f"{starts} (s) | "
        + " | ".join(f"{m} gap" for m in methods)
        + " | all feasible (dense) | default wall: at rest / in motion |"
    )
    print("|---" * (5 + len(methods) + 1) + "|")
    for seed, (joints, points, e) in enumerate(cases):
        rest = random_walk(2000 + seed, joints, points).with_free_knots(e)
        problem = moving(rest, seed)
        rng = np.random.default_rng(seed)
        independent = []
        for _ in range(starts):
            h = problem.start_intervals(rng.uniform(0.2, 1.0, problem.n_intervals))
            x0 = problem.variables(h)
            independent.append(hstraj.solve(problem, "sqp", x0=x0))
            if "ipopt" in methods:
                independent.append(hstraj.solve(problem, "ipopt", x0=x0))
        best = min(r.total_time for r in independent if r.feasible)
        results = {m: hstraj.solve(problem, m, **kw) for m, kw in methods.items()}
        feasible = all(feasible_densely(r) and r.feasible for r in results.values())
        _, at_rest = timed(lambda rest=rest: hstraj.solve(rest), repeat)
        _, in_motion = timed(lambda problem=problem: hstraj.solve(problem), repeat)
        gaps = " | ".join(f"{r.total_time / best - 1:+.1e}" for r in results.values())
        print(
            f"| {joints} | {points} | {e} | {best:.6f} | {gaps} | {'yes' if feasible else 'NO'} | "
            f"{at_rest:.3f} / {in_motion:.3f} s |",
            flush=True,
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="fewer problems, starts and repeats")
    args = parser.parse_args()
    repeat = 1 if args.quick else 3
    tolerance_table((1.0, 2.0, 5.0), (0,) if args.quick else (0, 4), repeat)
    print()
    replan_table([3.0] if args.quick else [1.0, 3.0, 5.5], repeat)
    print()
    cases = [(2, 3, 0), (3, 4, 0), (6, 4, 0), (4, 6, 0), (7, 6, 0), (6, 8, 0), (3, 4, 1), (6, 4, 1)]
    random_table(cases[:3] if args.quick else cases, 5 if args.quick else 20, repeat)


if __name__ == "__main__":
    main()
