"""Long paths without free knots: the default (one native solve in scaled variables to 1e-12,
`hstraj._strategies.solve_long_path`) against the default it replaced (SLSQP up to 40
via-points, IPOPT beyond, from the same naive start), side by side on the random walks of
`benches/scale.py`: total time, the gap, and the median wall time of each.

    python benches/long_paths.py [--repeat 3] [--sizes 17x6,24x6,...] [--seeds 0,1,2]
"""

from __future__ import annotations

import argparse
import os
import platform

import hstraj
from free_knots import timed
from hstraj._backends import BACKENDS
from scale import walk_problem

SIZES = "17x6,24x6,32x6,40x6,48x6,64x6,128x6,256x6,256x7"


def previous_default(problem: hstraj.Problem) -> hstraj.Result:
    """The default without free knots until session 7: SLSQP up to 40 via-points, IPOPT beyond."""
    local = BACKENDS["slsqp" if problem.n_points <= 40 else "ipopt"]
    return hstraj.Result.from_run(local.run(problem, problem.naive_start()))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--sizes", default=SIZES, help="points x joints, comma separated")
    parser.add_argument("--seeds", default="0,1,2")
    args = parser.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores\n")
    print("| problem | seed | previous default (s) | wall | default (s) | wall | gap |")
    print("|---|---|---|---|---|---|---|")
    for size in args.sizes.split(","):
        points, joints = (int(v) for v in size.split("x"))
        for seed in (int(s) for s in args.seeds.split(",")):
            problem = walk_problem(points, joints, seed)
            before_wall, before = timed(lambda problem=problem: previous_default(problem), args.repeat)
            wall, now = timed(lambda problem=problem: hstraj.solve(problem), args.repeat)
            assert now.feasible and before.feasible
            print(
                f"| {points} x {joints} | {seed} | {before.total_time:.9f} | {before_wall * 1e3:.0f} ms "
                f"| {now.total_time:.9f} | {wall * 1e3:.0f} ms | {now.total_time / before.total_time - 1:+.1e} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
