"""hstraj against pure-Python Harmony Search (pyHarmonySearch, objective in numpy) and
SciPy's SLSQP on the paper's problem, with the same iteration budgets.

    pip install ".[bench]" && python benches/compare.py [--repeats 5] [--skip-slow]

The numpy objective is written here from the spec, independently of the Rust core (a dense
solve of the continuity equations); the script checks that it agrees with hstraj at
hstraj's optimum before it times anything.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numpy as np

import hstraj

BOUNDS = (0.01, 1.0)  # of the interval shape, as hstraj's search uses


def numpy_total_time(shape, waypoints, vmax, amax, jmax) -> float:
    """Total time of a shape scaled to its smallest feasible duration (spec, time scaling)."""
    h = np.asarray(shape, dtype=float)
    m, joints = waypoints.shape
    n = m + 2
    c = np.vstack([waypoints[:1], waypoints[:1], waypoints[1:-1], waypoints[-1:], waypoints[-1:]])
    g = np.zeros(n)
    g[1], g[n - 2] = h[0] ** 2 / 6, h[n - 2] ** 2 / 6
    a_matrix = np.zeros((m, m))
    rhs = np.zeros((m, joints))
    for r in range(m):
        k = r + 1
        for idx, v in ((k - 1, h[k - 1]), (k, 2 * (h[k - 1] + h[k])), (k + 1, h[k])):
            if 1 <= idx <= n - 2:
                a_matrix[r, idx - 1] += v
        for idx, v in ((k + 1, -6 / h[k]), (k, 6 / h[k] + 6 / h[k - 1]), (k - 1, -6 / h[k - 1])):
            rhs[r] -= v * c[idx]
            if 1 <= idx <= n - 2:
                a_matrix[r, idx - 1] += v * g[idx]
    a = np.zeros((n, joints))
    a[1:-1] = np.linalg.solve(a_matrix, rhs)
    q = c + g[:, None] * a
    hh = h[:, None]
    a0, a1 = a[:-1], a[1:]
    v0 = (q[1:] - q[:-1]) / hh - hh * (2 * a0 + a1) / 6
    crossing = a0 * a1 < 0
    with np.errstate(divide="ignore", invalid="ignore"):
        interior = np.where(crossing, np.abs(v0 + hh * a0**2 / (2 * (a0 - a1))), 0.0)
    velocity = np.maximum(np.abs(v0), interior).max(axis=0)
    acceleration = np.abs(a).max(axis=0)
    jerk = (np.abs(a1 - a0) / hh).max(axis=0)
    scale = max((velocity / vmax).max(), np.sqrt((acceleration / amax).max()), np.cbrt((jerk / jmax).max()))
    return float(scale * h.sum())


def run_pyharmonysearch(problem, iterations, seed, hms=10, hmcr=0.95, par=0.7, mpap=0.05):
    from pyharmonysearch import ObjectiveFunctionInterface
    from pyharmonysearch.harmony_search import harmony_search_serial

    data = (np.asarray(problem.waypoints), problem.max_velocity, problem.max_acceleration, problem.max_jerk)

    class Objective(ObjectiveFunctionInterface):
        def get_fitness(self, vector):
            return numpy_total_time(vector, *data)

        def get_value(self, i, j=None):
            return np.random.uniform(*BOUNDS)

        def get_lower_bound(self, i):
            return BOUNDS[0]

        def get_upper_bound(self, i):
            return BOUNDS[1]

        def is_variable(self, i):
            return True

        def is_discrete(self, i):
            return False

        def get_num_parameters(self):
            return problem.n_intervals

        def use_random_seed(self):
            return True

        def get_random_seed(self):
            return seed

        def get_max_imp(self):
            return iterations

        def get_hmcr(self):
            return hmcr

        def get_par(self):
            return par

        def get_hms(self):
            return hms

        def get_mpai(self):
            return 0

        def get_mpap(self):
            return mpap

        def maximize(self):
            return False

    np.random.seed(seed)
    start = time.perf_counter()
    result = harmony_search_serial(Objective(), 1)
    return time.perf_counter() - start, float(result.best_fitness)


def median_time(fn, repeats):
    walls, values = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        value = fn()
        walls.append(time.perf_counter() - start)
        values.append(value)
    return statistics.median(walls), values


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5, help="timed repeats of the fast methods")
    parser.add_argument("--skip-slow", action="store_true", help="skip pyHarmonySearch at 200,000 iterations (~40 s)")
    args = parser.parse_args()
    problem = hstraj.paper_problem()
    data = (np.asarray(problem.waypoints), problem.max_velocity, problem.max_acceleration, problem.max_jerk)

    reference = hstraj.solve(problem, method="sqp")
    check = numpy_total_time(reference.intervals, *data)
    assert abs(check / reference.total_time - 1) < 1e-12, (check, reference.total_time)
    machine = platform.processor() or platform.machine()
    print(f"machine: {machine}, {os.cpu_count()} cores, Python {platform.python_version()}")
    print(f"numpy objective agrees with hstraj at the optimum: {check:.10f} vs {reference.total_time:.10f}\n")

    rows = []
    for iterations in (10_000, 200_000):
        wall, results = median_time(
            lambda iterations=iterations: hstraj.solve(problem, method="hs", iterations=iterations, seed=0),
            args.repeats,
        )
        rows.append((f"hstraj HS ({iterations:,} it.)", wall, results[0].total_time, results[0].feasible))
        if iterations == 200_000 and args.skip_slow:
            continue
        repeats = args.repeats if iterations == 10_000 else 1
        walls, values = zip(*(run_pyharmonysearch(problem, iterations, seed=s) for s in range(repeats)))
        rows.append((f"pyHarmonySearch ({iterations:,} it.)", statistics.median(walls), min(values), True))
    wall, results = median_time(lambda: hstraj.solve(problem, method="sqp"), args.repeats)
    rows.append(("SciPy SLSQP via hstraj (naive start)", wall, results[0].total_time, results[0].feasible))
    wall, results = median_time(lambda: hstraj.solve(problem, method="hybrid"), args.repeats)
    rows.append(("hstraj hybrid (HS 200,000 + SLSQP)", wall, results[0].total_time, results[0].feasible))

    py = {name.split("(")[1]: wall for name, wall, _, _ in rows if name.startswith("pyHarmonySearch")}
    print("| method | wall time (median) | total time (s) | feasible | speed-up vs pyHarmonySearch |")
    print("|---|---|---|---|---|")
    for name, wall, total, feasible in rows:
        speedup = ""
        if name.startswith("hstraj HS"):
            key = name.split("(")[1]
            if key in py:
                speedup = f"{py[key] / wall:,.0f}x"
        print(f"| {name} | {wall * 1e3:,.1f} ms | {total:.8f} | {feasible} | {speedup} |")


if __name__ == "__main__":
    main()
