"""Every method against the number of via-points: random-walk via-points (steps uniform in
[-30, 30] degrees), the paper's limits cycled over 6 and 7 joints, 4 to 256 via-points. Wall
time of one solve (Python overhead included) and the gap to the best total time any method
found on that problem. A method is dropped for larger sizes once one of its solves took more
than `--cap` seconds, or once the next size would take more than 4 times that at 16 times the
last wall time (SLSQP grew 68 times from 128 to 256 via-points, in 287 s): that is where it
stops being practical. Writes the table (markdown) to
stdout and a log-log plot of wall time to benches/scale.png.

    python benches/scale.py [--cap 15]
    python benches/scale.py --targets [--repeat 7]

`--targets` times only the default method at the issue's target sizes (the paper's problem,
32 x 6, 128 x 6, 256 x 7, and 64 / 256 x 6 for the exponent): the median of `--repeat`
solves each, since one solve on a shared machine can be 1.5x off.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np

import hstraj

SIZES = (4, 8, 16, 32, 64, 128, 256)
METHODS = ("auto", "hs", "hybrid", "sqp", "ipopt")


def walk_problem(n_points: int, n_joints: int, seed: int = 0) -> hstraj.Problem:
    rng = np.random.default_rng(seed)
    paper = hstraj.paper_problem()
    waypoints = np.cumsum(rng.uniform(-30, 30, size=(n_points, n_joints)), axis=0)

    def cycled(limits):
        return np.resize(limits, n_joints)

    return hstraj.Problem(waypoints, cycled(paper.max_velocity), cycled(paper.max_acceleration), cycled(paper.max_jerk))


TARGETS = (
    ("paper", None, None),
    ("32 x 6", 32, 6),
    ("64 x 6", 64, 6),
    ("128 x 6", 128, 6),
    ("256 x 6", 256, 6),
    ("256 x 7", 256, 7),
)


def targets(repeat: int) -> None:
    """Median wall time of the default method at the target sizes."""
    print(f"| problem | auto: median of {repeat} (min - max) | total time (s) |")
    print("|---|---|---|")
    medians = {}
    for label, points, joints in TARGETS:
        problem = hstraj.paper_problem() if points is None else walk_problem(points, joints)
        walls, totals = [], set()
        for _ in range(repeat):
            began = time.perf_counter()
            r = hstraj.solve(problem)
            walls.append(time.perf_counter() - began)
            totals.add(round(r.total_time, 9))
        medians[label] = float(np.median(walls))
        print(
            f"| {label} | {medians[label] * 1e3:.1f} ms ({min(walls) * 1e3:.1f} - {max(walls) * 1e3:.1f}) "
            f"| {', '.join(f'{t:.9f}' for t in sorted(totals))} |",
            flush=True,
        )
    exponent = np.log(medians["256 x 6"] / medians["32 x 6"]) / np.log(256 / 32)
    print(f"\nauto, 6 joints: median wall time ~ points^{exponent:.2f} from 32 to 256 via-points")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--cap", type=float, default=15.0, help="seconds after which a method is dropped")
    parser.add_argument("--plot", default=str(Path(__file__).with_name("scale.png")))
    parser.add_argument("--targets", action="store_true", help="only the default method at the target sizes")
    parser.add_argument("--repeat", type=int, default=7, help="solves per size with --targets (the median is kept)")
    args = parser.parse_args()
    machine = platform.processor() or platform.machine()
    print(
        f"machine: {machine}, {os.cpu_count()} cores, Python {platform.python_version()}, hstraj {hstraj.__version__}\n"
    )
    if args.targets:
        targets(args.repeat)
        return
    print("| joints | via-points | " + " | ".join(f"{m}: wall time / gap" for m in METHODS) + " |")
    print("|---|---|" + "---|" * len(METHODS))
    walls = {(m, j): {} for m in METHODS for j in (6, 7)}
    for joints in (6, 7):
        dropped = set()
        for points in SIZES:
            problem = walk_problem(points, joints)
            results = {}
            for method in METHODS:
                if method in dropped:
                    continue
                began = time.perf_counter()
                r = hstraj.solve(problem, method=method)
                wall = time.perf_counter() - began
                assert r.feasible, (joints, points, method)
                results[method] = (wall, r.total_time)
                walls[(method, joints)][points] = wall
                if wall > args.cap or 16 * wall > 4 * args.cap:
                    dropped.add(method)
            best = min(t for _, t in results.values())
            cells = []
            for method in METHODS:
                if method not in results:
                    cells.append("-")
                    continue
                wall, total = results[method]
                cells.append(f"{wall * 1e3:.0f} ms / {total / best - 1:.1e}")
            print(f"| {joints} | {points} | " + " | ".join(cells) + " |", flush=True)
    # Cost per via-point from 32 to 256: the exponent of wall time in the number of via-points.
    print()
    for method in ("auto", "ipopt"):
        for joints in (6, 7):
            series = walls[(method, joints)]
            if 32 in series and 256 in series:
                exponent = np.log(series[256] / series[32]) / np.log(256 / 32)
                print(f"{method}, {joints} joints: wall time ~ points^{exponent:.2f} from 32 to 256 via-points")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for c, method in enumerate(METHODS):
        for joints, style in ((6, "-"), (7, "--")):
            series = walls[(method, joints)]
            if series:
                x = sorted(series)
                ax.plot(
                    x,
                    [series[p] for p in x],
                    style,
                    color=f"C{c}",
                    marker="o",
                    ms=3,
                    label=f"{method}, {joints} joints",
                )
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("via-points")
    ax.set_ylabel("wall time of one solve (s)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("hstraj methods against path length (random-walk via-points)")
    fig.tight_layout()
    fig.savefig(args.plot, dpi=110)


if __name__ == "__main__":
    main()
