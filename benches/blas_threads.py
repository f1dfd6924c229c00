"""Every solve runs numpy's and SciPy's BLAS on one thread (`hstraj._blas`), so that its
bits do not depend on where it runs. This measures what that costs: the default `solve`
against the same dispatch with the BLAS library's own thread count (one per core), side
by side, medians of `--repeat` runs, on random 6-joint problems of 8 to 64 via-points.

    python benches/blas_threads.py [--repeat 5]
"""

import argparse
import contextlib
import statistics
import time
from unittest import mock

import numpy as np

import hstraj


def interleaved_medians(runs, repeat):
    """The median wall time of each of `runs` (functions), run in turn `repeat` times so
    that the machine's noise falls on all alike; and each one's last result."""
    times = [[] for _ in runs]
    results = [None] * len(runs)
    for _ in range(repeat):
        for k, run in enumerate(runs):
            began = time.perf_counter()
            results[k] = run()
            times[k].append(time.perf_counter() - began)
    return [statistics.median(t) for t in times], results


def library_threads(problem):
    """`hstraj.solve` without its BLAS limit (the library's own thread count)."""
    with mock.patch("hstraj._solve.one_blas_thread", contextlib.nullcontext):
        return hstraj.solve(problem)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=9)
    args = parser.parse_args()
    paper = hstraj.paper_problem()
    rng = np.random.default_rng(1)
    print("| via-points x joints | method | one BLAS thread (ms) | the library's threads (ms) | ratio | same bits |")
    print("|---|---|---|---|---|---|")
    for points in (4, 8, 16, 28, 40, 48, 64):
        waypoints = paper.waypoints if points == 4 else rng.uniform(-90, 90, (points, 6))
        problem = hstraj.Problem(waypoints, paper.max_velocity, paper.max_acceleration, paper.max_jerk)
        (one, library), (mine, theirs) = interleaved_medians(
            [
                lambda problem=problem: hstraj.solve(problem),
                lambda problem=problem: library_threads(problem),
            ],
            args.repeat,
        )
        same = np.array_equal(mine.x, theirs.x)
        print(
            f"| {points} x 6 | {mine.method} | {one * 1e3:.1f} | {library * 1e3:.1f} | {one / library:.2f} | {same} |"
        )


if __name__ == "__main__":
    main()
