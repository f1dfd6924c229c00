"""The README's re-planning figure: the paper's problem with 4 free knots per interval, cut at
3 s and re-planned from its state there, once through the remaining via-points (the same
motion, no longer) and once to a goal that moved (every joint's last via-point 30 degrees
away).

    python benches/plot_replan.py docs/replan.png
"""

from __future__ import annotations

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import hstraj  # noqa: E402

CUT = 3.0


def main(path: str) -> None:
    original = hstraj.solve(hstraj.paper_problem().with_free_knots(4))
    tr = original.trajectory
    same = hstraj.solve(hstraj.Problem.continuing(tr, CUT))
    goal = hstraj.Problem.continuing(tr, CUT)
    moved = goal.waypoints.copy()
    moved[-1] += np.array([30.0, -30.0, 30.0, -30.0, 30.0, -30.0])
    moved_goal = hstraj.solve(hstraj.Problem(**{**goal._arguments(), "waypoints": moved}))
    figure, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    t = np.linspace(0, tr.duration, 800)
    s = tr.sample(t)
    replans = [(same, "-", "re-planned, same via-points"), (moved_goal, ":", "re-planned, goal moved")]
    for result, style, label in replans:
        r = result.trajectory
        u = np.linspace(0, r.duration, 600)
        q = r.sample(u)
        for j in range(6):
            axes[0].plot(CUT + u, q.position[:, j], style, color=colours[j], lw=1.6)
            axes[1].plot(CUT + u, q.velocity[:, j], style, color=colours[j], lw=1.6)
        axes[0].plot([], [], style, color="k", label=f"{label}: {result.total_time:.6f} s after the cut")
    for j in range(6):
        axes[0].plot(t, s.position[:, j], color=colours[j], alpha=0.35, lw=4)
        axes[1].plot(t, s.velocity[:, j], color=colours[j], alpha=0.35, lw=4)
    axes[0].plot([], [], color="k", alpha=0.35, lw=4, label=f"original, 4 free knots: {original.total_time:.6f} s")
    for axis in axes:
        axis.axvline(CUT, color="k", lw=0.8)
        axis.grid(alpha=0.3)
    axes[0].set_ylabel("position (deg)")
    axes[1].set_ylabel("velocity (deg/s)")
    axes[1].set_xlabel("time (s)")
    axes[0].legend(loc="lower right", fontsize=8)
    axes[0].set_title(f"Re-planned from the state at t = {CUT:g} s (position, velocity and acceleration kept)")
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    print(
        f"{path}: original {original.total_time:.9f} s; rest {original.total_time - CUT:.9f} s; "
        f"re-planned {same.total_time:.9f} s; goal moved {moved_goal.total_time:.9f} s"
    )


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "docs/replan.png")
