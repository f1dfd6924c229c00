"""The benchmark of Tangpattanakul & Artrit (2009), Tables II and III, and their results,
as the Rust core holds them (`rust/paper.rs`, the one copy)."""

from __future__ import annotations

# Table II (PAPER_WAYPOINTS: rows are via-points, columns joints 1..6, degrees) and Table
# III (the limits per joint, deg/s, deg/s^2, deg/s^3), and the paper's reported results.
from ._core import (
    PAPER_HS_10K,
    PAPER_HS_200K,
    PAPER_MAX_ACCELERATION,
    PAPER_MAX_JERK,
    PAPER_MAX_VELOCITY,
    PAPER_SQP,
    PAPER_WAYPOINTS,
)
from ._problem import Problem

#: Total times (s) reported by the paper, k_T = 1, k_J = 0.
PAPER_RESULTS = {
    "SQP (fmincon, Gasparetto & Zanotto)": PAPER_SQP,
    "HS, 10,000 iterations": PAPER_HS_10K,
    "HS, 200,000 iterations": PAPER_HS_200K,
}


def paper_problem() -> Problem:
    """The paper's benchmark: 6 joints, 4 via-points, degrees and seconds."""
    return Problem(PAPER_WAYPOINTS, PAPER_MAX_VELOCITY, PAPER_MAX_ACCELERATION, PAPER_MAX_JERK)
