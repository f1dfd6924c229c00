"""Real robots with their URDF's position limits: every movable joint with finite limits of a
robot description, via-points drawn uniformly 1% inside the position limits
(`numpy.random.default_rng(seed)`), acceleration 2x and jerk 10x each joint's URDF velocity
limit; the default `solve(p)` against `method="hybrid"` and `"ipopt"`, each checked for
feasibility under dense sampling. Prints one row per (robot, seed).

    python benches/robots.py path/to/robot.urdf [more.urdf ...] [--seeds 3] [--points 4]

The descriptions are not shipped: `pip download example-robot-data` has 69 public ones.
"""

from __future__ import annotations

import argparse
import time
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np

import hstraj

METHODS = ("auto", "hybrid", "ipopt")


def movable_joints(urdf: Path) -> dict:
    """The revolute and prismatic joints with finite position limits and a positive velocity
    limit, not mimicking another joint, in file order: name -> (lower, upper, velocity)."""
    joints = {}
    for joint in ElementTree.parse(urdf).getroot().iter("joint"):
        limit = joint.find("limit")
        if joint.get("type") not in ("revolute", "prismatic") or limit is None or joint.find("mimic") is not None:
            continue
        lower, upper = float(limit.get("lower", 0)), float(limit.get("upper", 0))
        velocity = float(limit.get("velocity", 0))
        if velocity > 0 and upper > lower:
            joints[joint.get("name")] = (lower, upper, velocity)
    return joints


def robot_problem(urdf: Path, seed: int, points: int) -> hstraj.Problem:
    joints = movable_joints(urdf)
    names = list(joints)
    low, high, velocity = (np.array(column) for column in zip(*joints.values()))
    margin = 0.01 * (high - low)
    rng = np.random.default_rng(seed)
    waypoints = rng.uniform(low + margin, high - margin, size=(points, len(names)))
    return hstraj.Problem.from_robot(waypoints, names, urdf=urdf, max_acceleration=2 * velocity, max_jerk=10 * velocity)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("urdf", nargs="+", type=Path)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--points", type=int, default=4)
    args = parser.parse_args()
    header = " | ".join(f"{m} (s) | {m} feasible | {m} wall" for m in METHODS)
    print(f"| robot | joints | seed | {header} |")
    print("|---|---|---|" + "---|" * (3 * len(METHODS)))
    misses = 0
    for urdf in args.urdf:
        for seed in range(args.seeds):
            try:
                problem = robot_problem(urdf, seed, args.points)
            except hstraj.HstrajError as err:
                print(f"| {urdf.stem} | - | {seed} | {err} |")
                break
            cells, feasible = [], {}
            for method in METHODS:
                began = time.perf_counter()
                result = hstraj.solve(problem, method=method)
                wall = time.perf_counter() - began
                feasible[method] = result.feasible
                cells.append(f"{result.total_time:.4f} | {result.feasible} | {wall * 1e3:.0f} ms")
            misses += any(feasible.values()) and not feasible["auto"]
            print(f"| {urdf.stem} | {problem.n_joints} | {seed} | " + " | ".join(cells) + " |")
    print(f"\ndefault infeasible where another method found a feasible motion: {misses}")


if __name__ == "__main__":
    main()
