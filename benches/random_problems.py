"""Every method on random problems: several joint counts, 2 to 8 via-points, random limits.

    python benches/random_problems.py       # prints a Markdown table (kept in BENCHMARKS.md)

"best" is the lowest feasible total time any method found; HS runs seeds 0..19 (20 runs in
parallel), the hybrid seeds 0..4. Gaps are relative to "best".
"""

from __future__ import annotations

import argparse

import numpy as np

import hstraj


def random_problem(seed: int, n_joints: int, n_points: int) -> hstraj.Problem:
    rng = np.random.default_rng(seed)
    return hstraj.Problem(
        rng.uniform(-180, 180, size=(n_points, n_joints)),
        rng.uniform(50, 200, n_joints),
        rng.uniform(30, 150, n_joints),
        rng.uniform(30, 150, n_joints),
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=20)
    args = parser.parse_args()
    print(
        f"| joints | via-points | best (s) | HS 200k: hits / {args.seeds} (1e-5) | HS 200k: worst gap "
        "| HS 10k: median gap | SQP gap | hybrid: worst gap |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for case, (joints, points) in enumerate([(j, m) for j in (1, 3, 6, 8) for m in (2, 3, 5, 8)]):
        problem = random_problem(1000 + case, joints, points)
        long = hstraj.solve(problem, method="hs", iterations=200_000, runs=args.seeds)
        short = hstraj.solve(problem, method="hs", iterations=10_000, runs=args.seeds)
        sqp = hstraj.solve(problem, method="sqp")
        hybrid = [hstraj.solve(problem, method="hybrid", seed=s) for s in range(5)]
        everything = [*long.runs, *short.runs, sqp, *hybrid]
        assert all(r.feasible for r in everything), f"infeasible result on case {case}"
        best = min(r.total_time for r in everything)

        def gap(r, best=best):
            return r.total_time / best - 1

        hits = sum(gap(r) <= 1e-5 for r in long.runs)
        print(
            f"| {joints} | {points} | {best:.8f} | {hits} | {max(map(gap, long.runs)):.1e} | "
            f"{np.median([gap(r) for r in short.runs]):.1e} | {gap(sqp):.1e} | {max(map(gap, hybrid)):.1e} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
