"""The free-knot default under a time limit: `hstraj.solve(p, time_limit=t)` against the
default without one, on the paper's problem at e = 1..4 and (unless `--paper-only`) the 18
random free-knot problems of `free_knots.py` at e = 1 and 2. Per case and limit: the median
wall time of `--repeats` solves, the motion's total time, its gap to the unlimited default's,
and the status. The table of BENCHMARKS.md "Session 21".

    python benches/time_limit.py [--paper-only] [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import time

import hstraj
from free_knots import RANDOM_SHAPES, benchmark_problem

LIMITS = (0.02, 0.05, 0.1, 0.2, 0.5)


def timed(problem, repeats: int, time_limit=None):
    """The median wall time of `repeats` solves, and the last solve's result."""
    walls = []
    for _ in range(repeats):
        began = time.perf_counter()
        result = hstraj.solve(problem, time_limit=time_limit)
        walls.append(time.perf_counter() - began)
    return statistics.median(walls), result


def cases(paper_only: bool):
    paper = hstraj.paper_problem()
    for e in (1, 2, 3, 4):
        yield f"paper, e = {e}", paper.with_free_knots(e)
    if paper_only:
        return
    for case, (joints, points) in enumerate(RANDOM_SHAPES):
        for e in (1, 2):
            yield f"random {joints} x {points}, e = {e}", benchmark_problem(case, e)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--paper-only", action="store_true")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--limits", type=float, nargs="+", default=list(LIMITS))
    args = parser.parse_args()
    hstraj.solve(hstraj.paper_problem().with_free_knots(1))  # imports and first calls
    header = " | ".join(f"time_limit={t:g}" for t in args.limits)
    print(f"| problem | no limit | {header} |")
    print(f"|---|---|{'---|' * len(args.limits)}")
    for name, problem in cases(args.paper_only):
        wall, full = timed(problem, args.repeats)
        cells = [f"{1e3 * wall:.0f} ms, {full.total_time:.9f}"]
        for limit in args.limits:
            wall, limited = timed(problem, args.repeats, limit)
            gap = limited.total_time / full.total_time - 1
            cells.append(f"{1e3 * wall:.0f} ms, {gap:+.1e} ({limited.status})")
        print(f"| {name} | {' | '.join(cells)} |", flush=True)


if __name__ == "__main__":
    main()
