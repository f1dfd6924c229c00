"""The benchmark of Tangpattanakul & Artrit (2009), Tables II and III, and their results,
as the Rust core holds them (`rust/paper.rs`, the one copy)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from . import _core

if TYPE_CHECKING:
    from ._problem import Problem

#: Table II: rows are via-points, columns joints 1..6 (degrees).
PAPER_WAYPOINTS = _core.PAPER_WAYPOINTS
#: Table III: limits per joint (deg/s, deg/s^2, deg/s^3).
PAPER_MAX_VELOCITY = _core.PAPER_MAX_VELOCITY
PAPER_MAX_ACCELERATION = _core.PAPER_MAX_ACCELERATION
PAPER_MAX_JERK = _core.PAPER_MAX_JERK

#: Total times (s) reported by the paper, k_T = 1, k_J = 0.
PAPER_RESULTS = {
    "SQP (fmincon, Gasparetto & Zanotto)": _core.PAPER_SQP,
    "HS, 10,000 iterations": _core.PAPER_HS_10K,
    "HS, 200,000 iterations": _core.PAPER_HS_200K,
}


def paper_problem() -> "Problem":
    """The paper's benchmark: 6 joints, 4 via-points, degrees and seconds."""
    from ._problem import Problem

    return Problem(PAPER_WAYPOINTS, PAPER_MAX_VELOCITY, PAPER_MAX_ACCELERATION, PAPER_MAX_JERK)
