"""Harmony Search settings measured on the paper's problem: how often each setting reaches
the best total time known (SLSQP from the naive start, polished), over 20 seeds.

    python benches/tune.py            # prints a Markdown table (kept in BENCHMARKS.md)

Budget 200,000 and 10,000 iterations; "hit" = within 1e-5 (relative) of the best known.
"""

from __future__ import annotations

import argparse
import itertools

import numpy as np

import hstraj

SEEDS = range(20)


def measure(problem, best, iterations, **settings):
    r = hstraj.solve(problem, method="hs", iterations=iterations, seed=0, runs=len(SEEDS), **settings)
    if not all(run.feasible for run in r.runs):
        raise AssertionError(f"an infeasible result with {settings}")
    times = np.array([run.total_time for run in r.runs])
    gaps = times / best - 1
    return {
        "hits": int(np.sum(gaps <= 1e-5)),
        "median_gap": float(np.median(gaps)),
        "worst_gap": float(np.max(gaps)),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="a smaller grid")
    args = parser.parse_args()
    problem = hstraj.paper_problem()
    best = hstraj.solve(problem, method="sqp").total_time
    print(f"best known total time: {best:.10f} s (SLSQP from the naive start)\n")
    grid = {
        "variant": ["classic", "improved", "global-best"],
        "hms": [5, 10, 20, 50],
        "par": [0.3, 0.5, 0.7],
        "bw": [0.05, 0.2, 0.5],
    }
    if args.quick:
        grid = {"variant": ["improved"], "hms": [10, 20], "par": [0.3], "bw": [0.05, 0.2]}
    print("| variant | hms | par | bw | 200k: hits / 20 | 200k: median gap | 200k: worst gap | 10k: median gap |")
    print("|---|---|---|---|---|---|---|---|")
    rows = []
    for variant, hms, par, bw in itertools.product(*grid.values()):
        if variant == "global-best" and bw != grid["bw"][0]:
            continue  # global-best copies from the best member: no bandwidth
        settings = dict(variant=variant, hms=hms, par=par, bw=bw)
        long = measure(problem, best, 200_000, **settings)
        short = measure(problem, best, 10_000, **settings)
        rows.append((settings, long, short))
        print(
            f"| {variant} | {hms} | {par} | {bw} | {long['hits']} | {long['median_gap']:.1e} | "
            f"{long['worst_gap']:.1e} | {short['median_gap']:.1e} |",
            flush=True,
        )
    ranked = sorted(rows, key=lambda row: (-row[1]["hits"], row[2]["median_gap"], row[1]["worst_gap"]))
    print("\nbest:", ranked[0][0])


if __name__ == "__main__":
    main()
