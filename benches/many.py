"""`hstraj.solve_many` on 1,000 paper-size problems (6 joints, 4 via-points: the paper's
via-points moved by up to +-20 deg each, its limits): one process in a loop, the default
local process pool, a thread pool, and a Dask LocalCluster (2 worker processes, 1 thread
each), for the default method and for Harmony Search alone (whose Rust core releases the
GIL). The default is threads for "hs" and the process pool otherwise. Wall time of the
whole batch, the cluster's and pool's start-up included, and the problems per second.

    python benches/many.py [--problems 1000]
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import platform
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np

import hstraj


def problems(count: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    paper = hstraj.paper_problem()
    w = np.asarray(paper.waypoints)
    return [
        hstraj.Problem(
            w + rng.uniform(-20, 20, size=w.shape), paper.max_velocity, paper.max_acceleration, paper.max_jerk
        )
        for _ in range(count)
    ]


def timed(label, run, count, reference=None):
    began = time.perf_counter()
    outcomes = run()
    wall = time.perf_counter() - began
    assert all(isinstance(o, hstraj.Result) and o.feasible for o in outcomes), label
    totals = np.array([o.total_time for o in outcomes])
    same = "-" if reference is None else f"{np.max(np.abs(totals - reference)):.1e} s"
    print(f"| {label} | {wall:.2f} s | {count / wall:.0f} | {same} |", flush=True)
    return totals


def table(batch, options) -> None:
    """One row per way of running `batch` with these solve options."""
    from distributed import Client, LocalCluster

    print("| how | wall time | problems/s | max difference of total time to the loop |")
    print("|---|---|---|---|")
    reference = timed("one process, a loop", lambda: [hstraj.solve(p, **options) for p in batch], len(batch))
    timed("solve_many, default", lambda: hstraj.solve_many(batch, **options), len(batch), reference)
    cores = os.cpu_count() or 1
    for label, pool in (
        (
            "solve_many, a spawn process pool",
            ProcessPoolExecutor(cores, mp_context=multiprocessing.get_context("spawn")),
        ),
        (f"solve_many, ThreadPoolExecutor({cores})", ThreadPoolExecutor(cores)),
    ):
        with pool:
            timed(label, lambda pool=pool: hstraj.solve_many(batch, executor=pool, **options), len(batch), reference)

    def on_dask():
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
            with Client(cluster) as client:
                return hstraj.solve_many(batch, executor=client.get_executor(), **options)

    timed("solve_many, Dask LocalCluster (2 processes)", on_dask, len(batch), reference)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--problems", type=int, default=1000)
    args = parser.parse_args()
    batch = problems(args.problems)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    for options, name in (({}, "default (auto)"), ({"method": "hs", "iterations": 20_000}, "hs, 20k iterations")):
        print(f"\n{name}, {args.problems} problems\n")
        table(batch, options)


if __name__ == "__main__":
    main()
