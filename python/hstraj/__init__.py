"""hstraj: minimum-time joint trajectories through via-points.

Each joint follows a clamped cubic spline with two extra knots (zero velocity and acceleration
at both ends); the interval times are chosen by Harmony Search (Tangpattanakul & Artrit,
2009), SciPy's SLSQP, or both, so that the motion is as short as possible within every
joint's velocity, acceleration and jerk limits. The numerical core is in Rust.
"""

from ._batch import solve_many
from ._compare import Comparison, MethodSummary, compare
from ._core import FEASIBILITY_TOLERANCE, Evaluation, HarmonyConfig, Samples, Score, __version__
from ._errors import (
    ArgumentTypeError,
    HstrajError,
    InfeasibleProblemError,
    InvalidArgumentError,
    NumericalRangeError,
)
from ._paper import PAPER_RESULTS, paper_problem
from ._problem import Problem
from ._result import Result, Status
from ._solve import solve
from ._trajectory import State, Trajectory

__all__ = [
    "ArgumentTypeError",
    "Comparison",
    "Evaluation",
    "FEASIBILITY_TOLERANCE",
    "HarmonyConfig",
    "HstrajError",
    "InfeasibleProblemError",
    "InvalidArgumentError",
    "MethodSummary",
    "NumericalRangeError",
    "PAPER_RESULTS",
    "Problem",
    "Result",
    "Samples",
    "State",
    "Score",
    "Status",
    "Trajectory",
    "__version__",
    "compare",
    "paper_problem",
    "solve",
    "solve_many",
]
