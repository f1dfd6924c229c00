"""Figures (matplotlib, an optional extra: ``pip install "hstraj[plot]"``).

`plot_trajectory` lays out the paper's Figures 1 to 6 as one grid: a row per joint, columns
position, velocity, acceleration and jerk against time, with the limits dashed and the knots
marked (the extra knots hollow, free knots as diamonds) and each via-point's tolerance box
drawn around it. `plot_convergence` draws the best total time against iteration.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Optional, Sequence

import numpy as np

from ._errors import invalid, shown

if TYPE_CHECKING:
    from ._result import Result
    from ._trajectory import Trajectory


def _pyplot():
    # matplotlib picks its backend itself (off-screen when there is no display, since 3.x);
    # forcing one here would break plt.show() on macOS and Windows.
    try:
        import matplotlib.pyplot as plt
    except ImportError as err:  # pragma: no cover - depends on the environment
        raise ImportError('plotting needs matplotlib: pip install "hstraj[plot]"') from err
    return plt


def check_figure_path(path, quantity: str = "path") -> None:
    """Refuse a figure file whose extension matplotlib cannot write, before anything is
    drawn (and, from the command line, before the solve): matplotlib's own ValueError came
    only at `savefig`, after the work. A path without an extension is matplotlib's default
    format; a file object is not checked."""
    if not isinstance(path, (str, os.PathLike)):
        return
    extension = os.path.splitext(os.fspath(path))[1][1:].lower()
    if not extension:
        return
    _pyplot()  # the ImportError that names the extra, where matplotlib is missing
    from matplotlib.backend_bases import FigureCanvasBase

    formats = FigureCanvasBase.get_supported_filetypes()
    if extension not in formats:
        raise invalid(
            f"{quantity} {shown(os.fspath(path))}: matplotlib cannot write '.{extension}' figures"
            f" (it writes {', '.join(sorted(formats))})",
            quantity,
            value=os.fspath(path),
        )


def draw_via_boxes(
    ax, trajectory: "Trajectory", joint: int, scale: float = 1.0, color: str = "C1", width: float = 0.012
) -> None:
    """The tolerance box of every via-point of `joint` that has one (`Problem.via_tolerance`),
    in position over `scale`: as tall as the box, `width` of the motion's duration wide,
    centred on the via knot's time; the given via-point marked inside it. Each has the gid
    "via box"."""
    from matplotlib.patches import Rectangle

    problem = trajectory.problem
    times = trajectory.knot_times[trajectory.knot_kinds == "via"]
    width = width * trajectory.duration
    # The boxes cut to the position limits: the bounds of the tolerant entries' positions.
    n_free = problem.n_free * problem.n_joints
    lower, upper = (bound[n_free:] for bound in problem.position_bounds)
    for entry, low, high in zip(problem.tolerant_entries, lower, upper):
        k, j = divmod(int(entry), problem.n_joints)
        if j != joint:
            continue
        centre = problem.waypoints[k, joint]
        box = Rectangle(
            (times[k] - width / 2, low / scale),
            width,
            (high - low) / scale,
            facecolor=color,
            edgecolor=color,
            alpha=0.25,
            lw=0.8,
            gid="via box",
        )
        ax.add_patch(box)
        ax.plot([times[k]], [centre / scale], "x", color=color, ms=4)


def plot_trajectory(trajectory: "Trajectory", path: Optional[str] = None, *, units: str = "deg", samples: int = 2000):
    """Position, velocity, acceleration and jerk of every joint; returns the figure."""
    check_figure_path(path)
    plt = _pyplot()
    problem = trajectory.problem
    t = np.linspace(0.0, trajectory.duration, samples)
    s = trajectory.sample(np.union1d(t, trajectory.knot_times))
    knots = trajectory.sample(trajectory.knot_times)
    n = problem.n_joints
    fig, axes = plt.subplots(n, 4, figsize=(15, 1.9 * n + 0.8), sharex=True, squeeze=False)
    columns = [
        ("position", f"{units}", s.position, knots.position, None),
        ("velocity", f"{units}/s", s.velocity, knots.velocity, problem.max_velocity),
        ("acceleration", f"{units}/s²", s.acceleration, knots.acceleration, problem.max_acceleration),
        ("jerk", f"{units}/s³", s.jerk, knots.jerk, problem.max_jerk),
    ]
    kinds = trajectory.knot_kinds
    via, extra, free = kinds == "via", kinds == "extra", kinds == "free"
    for j in range(n):
        for c, (name, unit, values, at_knots, limit) in enumerate(columns):
            ax = axes[j, c]
            drawstyle = "steps-post" if name == "jerk" else "default"
            ax.plot(s.time, values[:, j], color="C0", lw=1.4, drawstyle=drawstyle)
            if name != "jerk":
                ax.plot(trajectory.knot_times[via], at_knots[via, j], "o", color="C1", ms=4)
                ax.plot(trajectory.knot_times[extra], at_knots[extra, j], "o", mfc="white", mec="C1", ms=4)
                if free.any():
                    ax.plot(trajectory.knot_times[free], at_knots[free, j], "D", color="C2", ms=3.5)
            if limit is not None:
                for sign in (1, -1):
                    ax.axhline(sign * limit[j], color="C3", ls="--", lw=0.9)
            if name == "position":
                draw_via_boxes(ax, trajectory, j)
            if name == "position" and problem.min_position is not None and problem.max_position is not None:
                for bound in (problem.min_position[j], problem.max_position[j]):
                    ax.axhline(bound, color="C3", ls="--", lw=0.9)
            for tk in trajectory.knot_times:
                ax.axvline(tk, color="0.85", lw=0.6, zorder=0)
            ax.grid(alpha=0.3)
            if j == 0:
                ax.set_title(f"{name} ({unit})")
            if c == 0:
                ax.set_ylabel(f"joint {j + 1}")
            if j == n - 1:
                ax.set_xlabel("time (s)")
    fig.suptitle(
        f"clamped cubic spline trajectory, T = {trajectory.duration:.5f} s "
        + (
            "(dots: via-points, hollow: extra knots, diamonds: free knots, dashed: limits"
            if free.any()
            else "(dots: via-points, hollow: extra knots, dashed: limits"
        )
        + (", boxes: via tolerances)" if problem.tolerant_entries.size else ")")
    )
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
        plt.close(fig)
    return fig


def plot_convergence(result: "Result", path: Optional[str] = None):
    """Best total time against iteration (one line per run when there are several)."""
    check_figure_path(path)
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    runs = result.runs or [result]
    for r in runs:
        keep = r.history_iterations > 0
        ax.plot(r.history_iterations[keep], r.history[keep], lw=1.2, label=f"seed {r.seed}")
    ax.set_xscale("log")
    ax.set_xlabel("iteration")
    ax.set_ylabel("best total time (s)")
    ax.set_title(f"convergence ({result.method}), final {result.total_time:.6f} s")
    ax.grid(alpha=0.3, which="both")
    if len(runs) <= 10:
        ax.legend()
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
        plt.close(fig)
    return fig


def plot_side_by_side(results: "Sequence[Result]", path: Optional[str] = None, *, labels=None, samples: int = 2000):
    """Motions of the same problem side by side, one column each: every joint's velocity,
    acceleration and jerk as a fraction of its limit (dashed: the limits), and position, all
    on one time axis, knots marked. Shows how much of the limits each motion uses."""
    check_figure_path(path)
    plt = _pyplot()
    rows = [
        ("position", None),
        ("velocity", "max_velocity"),
        ("acceleration", "max_acceleration"),
        ("jerk", "max_jerk"),
    ]
    fig, axes = plt.subplots(len(rows), len(results), figsize=(6.5 * len(results), 9), sharex=True, squeeze=False)
    longest = max(r.total_time for r in results)
    for c, result in enumerate(results):
        tr = result.trajectory
        t = np.union1d(np.linspace(0.0, tr.duration, samples), tr.knot_times)
        s = tr.sample(t)
        values = {"position": s.position, "velocity": s.velocity, "acceleration": s.acceleration, "jerk": s.jerk}
        label = labels[c] if labels else f"{result.method}, {result.problem.n_free} free knots"
        for r, (name, limit) in enumerate(rows):
            ax = axes[r, c]
            y = values[name] / (getattr(result.problem, limit) if limit else 1.0)
            for j in range(y.shape[1]):
                ax.plot(
                    t, y[:, j], lw=1.2, drawstyle="steps-post" if name == "jerk" else "default", label=f"joint {j + 1}"
                )
                if name == "position":
                    draw_via_boxes(ax, tr, j, color=f"C{j % 10}")
            if limit:
                for sign in (1, -1):
                    ax.axhline(sign, color="C3", ls="--", lw=0.9)
                ax.set_ylim(-1.15, 1.15)
            for tk, kind in zip(tr.knot_times, tr.knot_kinds):
                ax.axvline(tk, color="0.6" if kind == "via" else "0.88", lw=0.8 if kind == "via" else 0.6, zorder=0)
            ax.set_xlim(0, longest)
            ax.grid(alpha=0.3)
            if c == 0:
                ax.set_ylabel(name if not limit else f"{name} / limit")
            if r == 0:
                ax.set_title(f"{label}: T = {result.total_time:.6f} s")
            if r == len(rows) - 1:
                ax.set_xlabel("time (s)")
    axes[0, 0].legend(fontsize=7, ncol=2)
    fig.suptitle("same via-points and limits (dark lines: via-points, light: other knots)")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
        plt.close(fig)
    return fig
