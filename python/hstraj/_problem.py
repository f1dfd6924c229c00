"""The planning problem: via-points and limits, validated by the Rust core, and the
evaluation of interval times."""

from __future__ import annotations

from typing import TYPE_CHECKING, Optional

import numpy as np

from . import _core
from ._core import Evaluation, Score
from ._validate import as_float, as_float_array, as_joint_vector

if TYPE_CHECKING:
    from ._trajectory import Trajectory

__all__ = ["Evaluation", "Problem", "Score"]


class Problem:
    """Via-points and limits of a manipulator motion.

    Parameters
    ----------
    waypoints : array (m, N)
        Rows are the via-points in order (the first is the start, the last the goal),
        columns the joints. m >= 2.
    max_velocity, max_acceleration, max_jerk : array (N,) or scalar
        Positive limits per joint, in the units of the waypoints per second (per s^2, s^3).
    min_position, max_position : array (N,) or scalar, optional
        Joint position limits, given together. The spline may overshoot between via-points;
        with limits every method keeps it inside them.
    time_weight, jerk_weight : float
        Weights of the objective ``k_T * N * T + k_J * sum_j integral(jerk_j^2)``.
        The default (1, 0) is minimum time.

    Raises `InvalidArgumentError` (a `ValueError`) for a bad value, naming the quantity, the
    joint and the value; `InfeasibleProblemError` when no motion exists (no joint moves, a
    via-point outside the position limits); `NumericalRangeError` when the values are too
    extreme for float64 arithmetic.
    """

    def __init__(
        self,
        waypoints,
        max_velocity,
        max_acceleration,
        max_jerk,
        *,
        min_position=None,
        max_position=None,
        time_weight: float = 1.0,
        jerk_weight: float = 0.0,
    ) -> None:
        points = as_float_array("waypoints", waypoints, 2)
        n = points.shape[1]

        def optional(name, value):
            return None if value is None else as_joint_vector(name, value, n)

        self._core = _core.CoreProblem(
            points,
            as_joint_vector("max_velocity", max_velocity, n),
            as_joint_vector("max_acceleration", max_acceleration, n),
            as_joint_vector("max_jerk", max_jerk, n),
            optional("min_position", min_position),
            optional("max_position", max_position),
            as_float("time_weight", time_weight),
            as_float("jerk_weight", jerk_weight),
        )
        # The core's validated copies, read once (read-only arrays).
        core = self._core
        self._waypoints = core.waypoints
        self._max_velocity = core.max_velocity
        self._max_acceleration = core.max_acceleration
        self._max_jerk = core.max_jerk
        self._min_position = core.min_position
        self._max_position = core.max_position

    # -- description -------------------------------------------------------------------
    @property
    def n_joints(self) -> int:
        return int(self._waypoints.shape[1])

    @property
    def n_points(self) -> int:
        """Number of via-points m (the spline has m + 2 knots and m + 1 intervals)."""
        return int(self._waypoints.shape[0])

    @property
    def n_intervals(self) -> int:
        return self.n_points + 1

    @property
    def waypoints(self) -> np.ndarray:
        return self._waypoints

    @property
    def max_velocity(self) -> np.ndarray:
        return self._max_velocity

    @property
    def max_acceleration(self) -> np.ndarray:
        return self._max_acceleration

    @property
    def max_jerk(self) -> np.ndarray:
        return self._max_jerk

    @property
    def min_position(self) -> Optional[np.ndarray]:
        return self._min_position

    @property
    def max_position(self) -> Optional[np.ndarray]:
        return self._max_position

    @property
    def time_weight(self) -> float:
        return self._core.time_weight

    @property
    def jerk_weight(self) -> float:
        return self._core.jerk_weight

    # -- evaluation --------------------------------------------------------------------
    def _intervals(self, intervals, name: str = "intervals") -> np.ndarray:
        return as_float_array(name, intervals, 1)

    def evaluate(self, intervals) -> Evaluation:
        """Exact peaks, objective and feasibility of the motion with these interval times."""
        return self._core.evaluate(self._intervals(intervals))

    def objective(self, intervals) -> float:
        """``k_T N sum(h) + k_J sum_j integral(jerk_j^2)`` at these intervals (not rescaled)."""
        return self._core.objective(self._intervals(intervals))

    def trajectory(self, intervals) -> "Trajectory":
        """The spline motion with these interval times (a `Trajectory`)."""
        from ._trajectory import Trajectory

        return Trajectory(self, self._intervals(intervals))

    def scale_to_limits(self, shape) -> np.ndarray:
        """The intervals ``s * shape`` with the best scale s, in closed form.

        For minimum time (``jerk_weight = 0``) s is the smallest feasible scale: the motion
        touches at least one limit. With a jerk weight s minimises the time-jerk objective
        over the feasible scales, so the motion may stay below every limit (slower and
        smoother is then better).
        """
        d = self._intervals(shape, "shape")
        return d * self._core.score(d).scale

    def score(self, shape) -> Score:
        """`shape` scaled to its best scale (see `scale_to_limits`): scale, total time,
        objective and position-limit violation."""
        return self._core.score(self._intervals(shape, "shape"))

    # -- Python protocol ---------------------------------------------------------------
    def _arguments(self) -> dict:
        return dict(
            waypoints=self._waypoints,
            max_velocity=self._max_velocity,
            max_acceleration=self._max_acceleration,
            max_jerk=self._max_jerk,
            min_position=self._min_position,
            max_position=self._max_position,
            time_weight=self.time_weight,
            jerk_weight=self.jerk_weight,
        )

    def __reduce__(self):
        return (_rebuild_problem, (self._arguments(),))

    def __eq__(self, other) -> bool:
        if not isinstance(other, Problem):
            return NotImplemented
        a, b = self._arguments(), other._arguments()
        return all(
            (a[k] is None and b[k] is None) or (a[k] is not None and b[k] is not None and np.array_equal(a[k], b[k]))
            for k in a
        )

    __hash__ = None  # type: ignore[assignment]  # equal by content, and numpy content is not hashable

    def __repr__(self) -> str:
        extra = ""
        if self._min_position is not None:
            extra += ", position limits"
        if self.jerk_weight != 0.0:
            extra += f", time_weight={self.time_weight:g}, jerk_weight={self.jerk_weight:g}"
        return f"Problem(n_joints={self.n_joints}, n_points={self.n_points}{extra})"


def _rebuild_problem(arguments: dict) -> Problem:
    return Problem(**arguments)
