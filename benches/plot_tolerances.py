"""The README's via-tolerance figure: the paper's problem solved by the default with every
intermediate via-point's tolerance 0 (exact passage), 1, 2 and 5 degrees, side by side: each
joint's position with its tolerance boxes (top) and acceleration over its limit (bottom).

    python benches/plot_tolerances.py docs/tolerances.png
"""

from __future__ import annotations

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import hstraj  # noqa: E402
from hstraj.plotting import draw_via_boxes  # noqa: E402

TOLERANCES = (0.0, 1.0, 2.0, 5.0)


def main(path: str) -> None:
    paper = hstraj.paper_problem()
    results = [hstraj.solve(paper.with_via_tolerance(d)) for d in TOLERANCES]
    figure, axes = plt.subplots(2, len(results), figsize=(16, 6.5), sharex=True, sharey="row")
    longest = max(r.total_time for r in results)
    for c, (d, result) in enumerate(zip(TOLERANCES, results)):
        tr = result.trajectory
        t = np.union1d(np.linspace(0, tr.duration, 1500), tr.knot_times)
        s = tr.sample(t)
        for j in range(paper.n_joints):
            colour = f"C{j}"
            axes[0, c].plot(t, s.position[:, j], color=colour, lw=1.2, label=f"joint {j + 1}")
            draw_via_boxes(axes[0, c], tr, j, color=colour, width=0.05)
            axes[1, c].plot(t, s.acceleration[:, j] / paper.max_acceleration[j], color=colour, lw=1.2)
        for tk in tr.knot_times[tr.knot_kinds == "via"]:
            for ax in axes[:, c]:
                ax.axvline(tk, color="0.75", lw=0.7, zorder=0)
        for sign in (1, -1):
            axes[1, c].axhline(sign, color="C3", ls="--", lw=0.9)
        name = "exact passage" if d == 0 else f"tolerance {d:g} deg"
        axes[0, c].set_title(f"{name}: T = {result.total_time:.4f} s")
        axes[1, c].set_xlabel("time (s)")
        axes[1, c].set_xlim(0, longest)
        for ax in axes[:, c]:
            ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("position (deg)")
    axes[1, 0].set_ylabel("acceleration / limit")
    axes[0, 0].legend(fontsize=7, ncol=2)
    figure.suptitle("The paper's problem, the default solve: each intermediate via-point passed within its box")
    figure.tight_layout()
    figure.savefig(path, dpi=100)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "docs/tolerances.png")
