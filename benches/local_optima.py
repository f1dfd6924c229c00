"""How often the default ends in a local optimum: random problems (via-points uniform in
[-180, 180] deg, random limits, as in benches/random_problems.py) of 1, 3 and 6 joints and 8
to 40 via-points; the default `solve(p)` against the best of IPOPT from `--starts` random
interval shapes (uniform in [0.2, 1.8], scaled to feasibility) and SLSQP from each of the same
starts. Prints one row per problem and a summary.

    python benches/local_optima.py [--starts 8]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import hstraj
from random_problems import random_problem

CASES = [(j, m, s) for j in (1, 3, 6) for m in (8, 12, 20, 30, 40) for s in (0, 1)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--starts", type=int, default=8)
    args = parser.parse_args()
    print(f"| joints | via-points | seed | default (s) | default wall | best of {args.starts} starts (s) | gap |")
    print("|---|---|---|---|---|---|---|")
    gaps = []
    for joints, points, seed in CASES:
        problem = random_problem(5000 + 100 * joints + 10 * points + seed, joints, points)
        began = time.perf_counter()
        default = hstraj.solve(problem)
        wall = time.perf_counter() - began
        rng = np.random.default_rng(seed)
        best = default.total_time
        for _ in range(args.starts):
            x0 = problem.scale_to_limits(rng.uniform(0.2, 1.8, problem.n_intervals))
            for method in ("ipopt", "sqp"):
                r = hstraj.solve(problem, method=method, x0=x0)
                if r.feasible:
                    best = min(best, r.total_time)
        gap = default.total_time / best - 1
        gaps.append(gap)
        cells = [joints, points, seed, f"{default.total_time:.6f}", f"{wall * 1e3:.0f} ms", f"{best:.6f}", f"{gap:.1e}"]
        print("| " + " | ".join(map(str, cells)) + " |", flush=True)
    gaps = np.array(gaps)
    print(
        f"\n{np.sum(gaps > 1e-9)} of {len(gaps)} problems: the default above the best start by more than 1e-9 "
        f"(worst {gaps.max():.1e}; above 1e-3 on {np.sum(gaps > 1e-3)})"
    )


if __name__ == "__main__":
    main()
