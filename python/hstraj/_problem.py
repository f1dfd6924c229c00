"""The planning problem: via-points and limits, validated by the Rust core, and the
evaluation of interval times."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Dict, Optional

import numpy as np

from ._core import CoreProblem, Evaluation, Score
from ._errors import invalid, shown, wrong_type
from ._trajectory import State, Trajectory
from ._validate import as_float, as_float_array, as_int, as_joint_names, as_joint_vector, as_tolerance_rows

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
    free_knots : int or sequence of int
        Free knots in each interval between two consecutive via-points: their times and
        positions (per joint) become decision variables, which allows shorter motions. An
        int applies to every interval; a sequence gives one count per interval (m - 1 of
        them). 0, the default, is the paper's spline. The knots are, in time order,
        ``via_1, extra, free.., via_2, free.., ..., free.., extra, via_m``.
    joint_names : sequence of str, optional
        One unique name per joint: labels for exports (`Trajectory.to_rosbag`,
        `to_joint_trajectory`, `to_csv`) and errors. `from_robot` sets them.
    start_velocity, start_acceleration, end_velocity, end_acceleration : array (N,) or scalar
        The state the motion starts from and ends in, per joint; the default 0 is rest (the
        paper's motion). A motion interrupted at time t continues from
        ``Problem.from_state(trajectory.state(t), ...)``. Each must lie within its joint's
        limit, and a jerk-limited motion must be able to hold the velocity within its limit
        from the start state (and into the end state). Time scaling does not hold for a motion
        in motion: its searches find their time scale numerically, and are slower.
    via_tolerance : scalar, array (N,) or array (m, N), optional
        How far (in joint units) the motion may pass from each via-point: it passes via-point
        k of joint j anywhere within ``[waypoints[k, j] - tol, waypoints[k, j] + tol]`` (a box
        per via-point in joint space, cut to the position limits), and the position there
        becomes a decision variable. A scalar or one value per joint applies to the
        intermediate via-points, the first and the last staying exact; an (m, N) array gives
        every via-point's, the first and last included. 0 (the default) is exact passage.
        `Result.via_positions` says where each was passed. Time scaling still holds.

    Raises `InvalidArgumentError` (a `ValueError`) for a bad value, naming the quantity, the
    joint and the value (an end state beyond its limit, say); `InfeasibleProblemError` when no
    motion exists (no joint moves, a via-point outside the position limits, a start state
    whose acceleration carries the velocity past its limit); `NumericalRangeError` when the
    values are too extreme for float64 arithmetic.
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
        free_knots=0,
        joint_names=None,
        start_velocity=None,
        start_acceleration=None,
        end_velocity=None,
        end_acceleration=None,
        via_tolerance=None,
    ) -> None:
        points = as_float_array("waypoints", waypoints, 2)
        n = points.shape[1]
        self._joint_names = None if joint_names is None else as_joint_names(joint_names, n)
        if isinstance(free_knots, (str, bytes)) or np.ndim(free_knots) not in (0, 1):
            raise wrong_type(f"free_knots must be an int or a sequence of ints, got {shown(free_knots)}", "free_knots")
        if np.ndim(free_knots) == 0:
            counts = [as_int("free_knots", free_knots)] * max(points.shape[0] - 1, 0)
        else:
            counts = [as_int("free_knots", e) for e in free_knots]

        def optional(name, value):
            return None if value is None else as_joint_vector(name, value, n)

        states = {
            "start_velocity": start_velocity,
            "start_acceleration": start_acceleration,
            "end_velocity": end_velocity,
            "end_acceleration": end_acceleration,
        }
        end_states = None
        if any(value is not None for value in states.values()):
            v0, a0, ve, ae = (as_joint_vector(name, 0.0 if v is None else v, n) for name, v in states.items())
            end_states = (v0, a0, ve, ae)

        self._core = CoreProblem(
            points,
            as_joint_vector("max_velocity", max_velocity, n),
            as_joint_vector("max_acceleration", max_acceleration, n),
            as_joint_vector("max_jerk", max_jerk, n),
            optional("min_position", min_position),
            optional("max_position", max_position),
            as_float("time_weight", time_weight),
            as_float("jerk_weight", jerk_weight),
            counts if any(counts) or np.ndim(free_knots) == 1 else None,
            end_states,
            None if via_tolerance is None else as_tolerance_rows(via_tolerance, points.shape),
        )
        # The core's validated copies, read once (read-only arrays).
        core = self._core
        self._waypoints = core.waypoints
        self._max_velocity = core.max_velocity
        self._max_acceleration = core.max_acceleration
        self._max_jerk = core.max_jerk
        self._min_position = core.min_position
        self._max_position = core.max_position
        # None at rest (zero states given are rest too: the core keeps none).
        self._end_states = core.end_states
        # None for exact passage (all-zero tolerances too), else (m, N).
        self._via_tolerance = core.via_tolerance
        self._tolerant = np.array(core.tolerant_entries, dtype=np.intp)
        self._tolerant.flags.writeable = False

    @classmethod
    def from_robot(cls, waypoints, joint_names, *, urdf=None, joint_limits=None, **overrides) -> "Problem":
        """A problem whose limits come from the robot's own files.

        Parameters
        ----------
        waypoints : array (m, N)
            Via-points, one column per joint of `joint_names`, in the files' units (radians,
            metres for prismatic joints).
        joint_names : sequence of N str
            The joints to plan, in the order of the waypoints' columns.
        urdf : path, optional
            A URDF file: ``<limit lower upper velocity/>`` per joint (continuous joints have
            no position limits).
        joint_limits : path, optional
            A MoveIt ``joint_limits.yaml``: ``joint_limits: {name: {has_velocity_limits,
            max_velocity, has_acceleration_limits, max_acceleration, has_jerk_limits,
            max_jerk, has_position_limits, min_position, max_position}}``. Where both files
            give a limit, the YAML wins.
        **overrides
            Any keyword of `Problem` (``max_jerk=``, ``free_knots=``, ...); it wins over both
            files.

        A URDF has no acceleration or jerk limits, and few YAML files have jerk limits: pass
        ``max_jerk=`` then. A joint missing from the files, a missing limit, or a file that
        cannot be parsed raises `InvalidArgumentError` naming the joint and the file; a file
        that cannot be read raises `OSError`. A continuous joint among joints with position
        limits gets bounds no motion reaches (``_robot.UNBOUNDED``).
        """
        from ._robot import robot_limits

        points = as_float_array("waypoints", waypoints, 2)
        names = as_joint_names(joint_names, points.shape[1])
        unknown = sorted(set(overrides) - PROBLEM_KEYWORDS)
        if unknown:
            raise wrong_type(
                f"from_robot() got an unexpected keyword {shown(unknown[0])} (it takes any keyword of Problem: "
                f"{', '.join(sorted(PROBLEM_KEYWORDS))})",
                unknown[0],
            )
        keywords = robot_limits(names, urdf=urdf, joint_limits=joint_limits, overrides=overrides)
        return cls(points, joint_names=names, **keywords)  # type: ignore[arg-type]

    @classmethod
    def from_state(cls, state: State, waypoints, max_velocity, max_acceleration, max_jerk, **keywords) -> "Problem":
        """A motion that starts in `state` (`Trajectory.state`: its position is the first
        via-point, its velocity and acceleration the start state) and passes through
        `waypoints` (rows, the via-points after the start; the last is the goal).
        `keywords` are `Problem`'s (``end_velocity=``, ``free_knots=``, limits...); an (m, N)
        ``via_tolerance`` counts the state's position as its first row."""
        if not isinstance(state, State):
            raise wrong_type(f"state must be an hstraj.State (Trajectory.state), got {type(state).__name__}", "state")
        for name in ("start_velocity", "start_acceleration"):
            if name in keywords:
                raise wrong_type(f"from_state() takes {name} from the state, not as a keyword", name)
        rest = as_float_array("waypoints", waypoints, 2)
        if rest.shape[1] != state.position.shape[0]:
            raise invalid(
                f"waypoints must have {state.position.shape[0]} columns (the state's joints), got {rest.shape[1]}",
                "waypoints",
                value=rest.shape[1],
            )
        return cls(
            np.vstack([state.position, rest]),
            max_velocity,
            max_acceleration,
            max_jerk,
            start_velocity=state.velocity,
            start_acceleration=state.acceleration,
            **keywords,
        )

    @classmethod
    def continuing(cls, trajectory: Trajectory, t: float, **overrides) -> "Problem":
        """The rest of `trajectory`'s motion as a problem of its own: from its state at time
        `t` through the via-points it has not yet passed there (a via-point at `t` exactly
        counts as passed), with its problem's limits, end state and settings. Each remaining
        via-interval keeps its free-knot count (the one `t` lies in, its own). `overrides`
        are keywords of `Problem` and win (``free_knots=``, ``max_velocity=``...): so a
        motion interrupted at 3 s re-plans in one line,
        ``solve(Problem.continuing(result.trajectory, 3.0))``."""
        if not isinstance(trajectory, Trajectory):
            raise wrong_type(f"trajectory must be an hstraj.Trajectory, got {type(trajectory).__name__}", "trajectory")
        state = trajectory.state(t)
        source = trajectory.problem
        _, remaining = trajectory.vias_after(state.time)
        if remaining.size == 0:
            raise invalid(
                f"t = {state.time} is the end of the motion ({trajectory.duration} s): no via-point remains",
                "t",
                value=state.time,
            )
        arguments = source._arguments()
        counts = list(source.free_knots)[remaining[0] - 1 :]
        if source._via_tolerance is not None:
            # The start is the state's own position, exact.
            arguments["via_tolerance"] = np.vstack([np.zeros(source.n_joints), source._via_tolerance[remaining]])
        arguments.update(
            waypoints=np.vstack([state.position, source.waypoints[remaining]]),
            free_knots=counts,
            start_velocity=state.velocity,
            start_acceleration=state.acceleration,
        )
        unknown = sorted(set(overrides) - PROBLEM_KEYWORDS - {"joint_names"})
        if unknown:
            raise wrong_type(
                f"continuing() got an unexpected keyword {shown(unknown[0])} (it takes any keyword of Problem)",
                unknown[0],
            )
        return cls(**{**arguments, **overrides})

    # -- description -------------------------------------------------------------------
    @property
    def joint_names(self) -> Optional[tuple]:
        """The joints' names, or None when none were given."""
        return self._joint_names

    @property
    def n_joints(self) -> int:
        return int(self._waypoints.shape[1])

    @property
    def n_points(self) -> int:
        """Number of via-points m (the spline has m + 2 knots and m + 1 intervals)."""
        return int(self._waypoints.shape[0])

    @property
    def n_intervals(self) -> int:
        """Interval times between consecutive knots (``n_knots - 1``)."""
        return self._core.n_intervals

    @property
    def n_knots(self) -> int:
        return self._core.n_intervals + 1

    @property
    def free_knots(self) -> tuple:
        """Free knots in each interval between consecutive via-points."""
        return tuple(self._core.free_knots)

    @property
    def n_free(self) -> int:
        """Number of free knots (each has one position per joint)."""
        return self._core.n_free

    @property
    def n_positions(self) -> int:
        """Positions in the decision vector after the intervals: the free knots' (``n_free *
        N``, row by row), then one per via-point entry with a tolerance (`tolerant_entries`)."""
        return self._core.n_positions

    @property
    def n_variables(self) -> int:
        """Decision variables: every interval time, then every position (`n_positions`)."""
        return self._core.n_variables

    @property
    def via_tolerance(self) -> np.ndarray:
        """(m, N) how far the motion may pass from each via-point (zeros: exact passage)."""
        if self._via_tolerance is None:
            zeros = np.zeros(self._waypoints.shape)
            zeros.flags.writeable = False
            return zeros
        return self._via_tolerance

    @property
    def tolerant_entries(self) -> np.ndarray:
        """Flat indices ``point * N + joint`` of the via-point entries with a tolerance, in
        the order their positions take in the decision vector."""
        return self._tolerant

    @property
    def position_bounds(self) -> "tuple[np.ndarray, np.ndarray]":
        """(lower, upper), `n_positions` each: a free position within the position limits
        (unbounded without), a tolerant via position within its box cut to them."""
        return self._core.position_bounds

    @property
    def knot_kinds(self) -> np.ndarray:
        """(n_knots,) ``"via"``, ``"extra"`` or ``"free"`` for each knot, in time order."""
        return np.array(self._core.knot_kinds, dtype=object)

    @property
    def default_free_positions(self) -> np.ndarray:
        """(n_free, N) free positions on the straight line between the via-points around
        them, equally spaced: what `evaluate` and `trajectory` use when given none."""
        return self._core.default_free_positions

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

    def _end_state(self, index: int) -> np.ndarray:
        if self._end_states is None:
            zeros = np.zeros(self.n_joints)
            zeros.flags.writeable = False
            return zeros
        return self._end_states[index]

    @property
    def start_velocity(self) -> np.ndarray:
        """Velocity per joint at the start (zeros at rest)."""
        return self._end_state(0)

    @property
    def start_acceleration(self) -> np.ndarray:
        """Acceleration per joint at the start (zeros at rest)."""
        return self._end_state(1)

    @property
    def end_velocity(self) -> np.ndarray:
        """Velocity per joint at the end (zeros at rest)."""
        return self._end_state(2)

    @property
    def end_acceleration(self) -> np.ndarray:
        """Acceleration per joint at the end (zeros at rest)."""
        return self._end_state(3)

    @property
    def at_rest(self) -> bool:
        """The motion starts and ends at rest (every end state zero): time scaling holds."""
        return self._end_states is None

    @property
    def time_weight(self) -> float:
        return self._core.time_weight

    @property
    def jerk_weight(self) -> float:
        return self._core.jerk_weight

    # -- evaluation --------------------------------------------------------------------
    def _intervals(self, intervals, name: str = "intervals") -> np.ndarray:
        return as_float_array(name, intervals, 1)

    def _positions(self, free_positions=None, via_positions=None) -> Optional[np.ndarray]:
        """The positions of a decision vector (1-D, after the intervals: the free knots'
        row by row, then the tolerant via-points' in `tolerant_entries` order) of
        `free_positions` (n_free, N) and `via_positions` (m, N); None where both are None
        (the defaults). The core checks them (finite, each in its box)."""
        if free_positions is None and via_positions is None:
            return None
        if free_positions is None:
            free = self.default_free_positions.ravel()
        else:
            free = as_float_array("free_positions", free_positions, 2).ravel()
        if via_positions is None:
            return np.ascontiguousarray(np.concatenate([free, self._waypoints.ravel()[self._tolerant]]))
        via = as_float_array("via_positions", via_positions, 2)
        if via.shape != self._waypoints.shape:
            raise invalid(
                f"via_positions must have shape {self._waypoints.shape} (the waypoints'), got {via.shape}",
                "via_positions",
                value=via.shape,
            )
        exact = np.ones(via.size, dtype=bool)
        exact[self._tolerant] = False
        moved = np.flatnonzero(exact & (via.ravel() != self._waypoints.ravel()))
        if moved.size:
            k, j = divmod(int(moved[0]), self.n_joints)
            raise invalid(
                f"via_positions[point {k}, joint {j}] = {via[k, j]!r} must equal waypoints[point {k}, joint {j}] = "
                f"{self._waypoints[k, j]!r} (that via-point has no tolerance for that joint)",
                "via_positions",
                index=(k, j),
                joint=j,
                value=float(via[k, j]),
            )
        return np.ascontiguousarray(np.concatenate([free, via.ravel()[self._tolerant]]))

    def split_positions(self, positions) -> "tuple[np.ndarray, np.ndarray]":
        """`(free_positions, via_positions)` of the positions of a decision vector (the
        part after the intervals, `n_positions` long): the free knots' (n_free, N), and
        where the motion passes each via-point (m, N: the waypoints, with the tolerant
        entries' positions put in)."""
        tail = as_float_array("positions", positions, 1)
        n_free = self.n_free * self.n_joints
        if tail.shape[0] != self.n_positions:
            raise invalid(
                f"positions must have length {self.n_positions}, got {tail.shape[0]}", "positions", value=tail.shape[0]
            )
        via = self._waypoints.copy()
        via.ravel()[self._tolerant] = tail[n_free:]
        return tail[:n_free].reshape(self.n_free, self.n_joints), via

    def variables(self, intervals, free_positions=None, via_positions=None) -> np.ndarray:
        """The decision vector ``[intervals, free positions, tolerant via positions]``
        (`n_variables` long; by default the free knots on the straight line and the via
        positions at the via-points)."""
        h = self._intervals(intervals)
        self._core.check_intervals(h)
        positions = self._positions(free_positions, via_positions)
        if positions is None:
            positions = self._positions(self.default_free_positions)
        return np.concatenate([h, positions])

    def evaluate(self, intervals, free_positions=None, via_positions=None) -> Evaluation:
        """Exact peaks, objective and feasibility of the motion with these interval times
        (and free positions, (n_free, N), by default `default_free_positions`; and where it
        passes the via-points, (m, N), by default at them)."""
        return self._core.evaluate(self._intervals(intervals), self._positions(free_positions, via_positions))

    def objective(self, intervals, free_positions=None, via_positions=None) -> float:
        """``k_T N sum(h) + k_J sum_j integral(jerk_j^2)`` at these intervals (not rescaled)."""
        return self._core.objective(self.variables(intervals, free_positions, via_positions))

    def trajectory(self, intervals, free_positions=None, via_positions=None) -> Trajectory:
        """The spline motion with these interval times (and free and via positions)."""
        return Trajectory(self, self._intervals(intervals), free_positions, via_positions)

    def insert_knots(
        self, intervals, free_positions, target: "Problem", rule: str = "longest", via_positions=None
    ) -> np.ndarray:
        """The decision vector of `target` (the same via-points with at least as many free
        knots per interval) describing this problem's motion at `intervals` and
        `free_positions` (None for the defaults; and `via_positions`): each knot `target`
        has more splits the sub-interval `rule` picks of its via-interval ("longest",
        "first" or "last"), at the middle, at the motion's position there; its intervals are
        this motion's, each split one in exact halves. The same motion, so as feasible and
        as fast: a start for `target`'s local solvers (`solve(target, method="sqp", x0=...)`)."""
        return self._inserted(intervals, free_positions, target, rule, via_positions, exact=True)

    def _inserted(self, intervals, free_positions, target: "Problem", rule: str, via_positions, exact: bool):
        """`insert_knots`, its intervals halved exactly (`exact`) or as differences of the
        knot times (`knots::Intervals`: the free-knot continuation's starts)."""
        if not isinstance(target, Problem):
            raise wrong_type(f"target must be an hstraj.Problem, got {type(target).__name__}", "target")
        if not isinstance(rule, str):
            raise wrong_type(f"rule must be a str ('longest', 'first' or 'last'), got {shown(rule)}", "rule")
        positions = self._positions(free_positions, via_positions)
        return self._core.insert_knots(self._intervals(intervals), positions, target._core, rule, exact)

    def naive_start(self) -> np.ndarray:
        """Equal intervals scaled to the smallest feasible duration (`start_intervals`), with
        the default free positions: the decision vector every local method starts from by
        default."""
        return self.variables(self.start_intervals(np.ones(self.n_intervals)))

    #: How much shorter `start_intervals` tries the end intervals of a motion in motion.
    END_INTERVAL_FRACTIONS = (1.0, 0.5, 0.25, 0.1, 0.05, 0.02, 0.01)

    def start_intervals(self, shape, free_positions=None, via_positions=None) -> np.ndarray:
        """Intervals of `shape` scaled to feasibility, as a start for a local method.

        At rest, `scale_to_limits`. In motion, a long first (or last) interval carries the
        start velocity and acceleration too far at every scale, so the end intervals are
        also tried shorter (`END_INTERVAL_FRACTIONS` of their length) and the feasible shape
        of the shortest motion is taken; where none is feasible, the shape scaled as the
        problem at rest would scale it (an infeasible start the local methods move from).
        """
        d = self._intervals(shape, "shape")
        free = self._positions(free_positions, via_positions)
        if self.at_rest:
            return d * self._core.score(d, free).scale
        best = None
        for fraction in self.END_INTERVAL_FRACTIONS:
            trial = d.copy()
            trial[[0, -1]] *= fraction
            score = self._core.score(trial, free)
            if np.isfinite(score.total_time) and (best is None or score.total_time < best[0]):
                best = (score.total_time, trial * score.scale)
        if best is not None:
            return best[1]
        at_rest = Problem(**{**self._arguments(), **dict.fromkeys(END_STATES)})
        return at_rest.scale_to_limits(d, free_positions, via_positions)

    def decision_vector(self, x0, name: str = "x0") -> np.ndarray:
        """`x0` as a full decision vector, checked: the intervals alone (free knots and via
        positions at their defaults) or the intervals then the positions (`n_variables`);
        `name` is what errors call it."""
        start = as_float_array(name, x0, 1)
        lengths = sorted({self.n_intervals, self.n_variables})
        if start.shape[0] not in lengths:
            expected = " or ".join(map(str, lengths))
            what = (
                "the intervals, or the intervals then the positions (the free knots', then the tolerant via-points')"
                if self._tolerant.size
                else "the intervals, or the intervals then the free positions"
                if self.n_free
                else "one per interval"
            )
            raise invalid(
                f"{name} must have length {expected} ({what}), got {start.shape[0]}", name, value=start.shape[0]
            )
        if start.shape[0] == self.n_intervals and self.n_positions:
            start = self.variables(start)
        self._core.check_intervals(start[: self.n_intervals], name)
        self._core.check_variables(start)
        return start

    def scale_to_limits(self, shape, free_positions=None, via_positions=None) -> np.ndarray:
        """The intervals ``s * shape`` with the best scale s: in closed form at rest, found
        numerically in motion (where time scaling does not hold; infinite where no scale is
        feasible, see `start_intervals`).

        For minimum time (``jerk_weight = 0``) s is the smallest feasible scale: the motion
        touches at least one limit. With a jerk weight s minimises the time-jerk objective
        over the feasible scales, so the motion may stay below every limit (slower and
        smoother is then better).
        """
        d = self._intervals(shape, "shape")
        return d * self._core.score(d, self._positions(free_positions, via_positions)).scale

    def score(self, shape, free_positions=None, via_positions=None) -> Score:
        """`shape` scaled to its best scale (see `scale_to_limits`): scale, total time,
        objective and position-limit violation. Positions do not scale."""
        return self._core.score(self._intervals(shape, "shape"), self._positions(free_positions, via_positions))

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
            free_knots=list(self.free_knots),
            joint_names=self._joint_names,
            via_tolerance=self._via_tolerance,
            **{name: None if self._end_states is None else self._end_states[i] for i, name in enumerate(END_STATES)},
        )

    def to_dict(self) -> Dict[str, Any]:
        """The problem as plain data (lists, numbers, None), for JSON and problem files:
        `Problem.from_dict` builds it back. The end states only where the motion is not at
        rest (a problem at rest writes what it wrote before they existed)."""
        return {
            k: (None if v is None else (v.tolist() if hasattr(v, "tolist") else v))
            for k, v in self._arguments().items()
            if not (v is None and k in OMITTED_WHEN_NONE)
        }

    @classmethod
    def from_dict(cls, data: Dict[str, Any]) -> "Problem":
        """The problem of `to_dict`'s mapping; a key `Problem` does not take, or a missing
        one, raises `InvalidArgumentError` naming it, and anything but a mapping
        `ArgumentTypeError` (a list or None raised Python's `TypeError`, a string was read
        as its characters, keys of mixed types failed to sort)."""
        if not isinstance(data, Mapping):
            raise wrong_type(f"from_dict takes a mapping, got {shown(data)} ({type(data).__name__})", "data", data)
        unknown = sorted(set(data) - PROBLEM_KEYS, key=repr)
        if unknown:
            raise invalid(f"unknown key {shown(unknown[0])} (known: {', '.join(sorted(PROBLEM_KEYS))})", unknown[0])
        missing = [key for key in REQUIRED_KEYS if key not in data]
        if missing:
            raise invalid(f"missing key {missing[0]!r}", missing[0])
        arguments = dict(data)
        return cls(
            arguments.pop("waypoints"),
            arguments.pop("max_velocity"),
            arguments.pop("max_acceleration"),
            arguments.pop("max_jerk"),
            **arguments,
        )

    def with_free_knots(self, free_knots) -> "Problem":
        """The same via-points and limits with other free-knot counts."""
        return Problem(**{**self._arguments(), "free_knots": free_knots})

    def with_via_tolerance(self, via_tolerance) -> "Problem":
        """The same problem with other via tolerances (None or 0: exact passage)."""
        return Problem(**{**self._arguments(), "via_tolerance": via_tolerance})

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
        if self._end_states is not None:
            extra += ", in motion at its ends"
        if self._via_tolerance is not None:
            extra += ", via tolerances"
        if self.n_free:
            counts = set(self.free_knots)
            extra += f", free_knots={counts.pop() if len(counts) == 1 else list(self.free_knots)}"
        return f"Problem(n_joints={self.n_joints}, n_points={self.n_points}{extra})"


#: The keywords of `Problem` besides the waypoints: what `from_robot` accepts as overrides.
PROBLEM_KEYWORDS = {
    "max_velocity",
    "max_acceleration",
    "max_jerk",
    "min_position",
    "max_position",
    "time_weight",
    "jerk_weight",
    "free_knots",
    "start_velocity",
    "start_acceleration",
    "end_velocity",
    "end_acceleration",
    "via_tolerance",
}

#: The end states' keywords, in the core's order.
END_STATES = ("start_velocity", "start_acceleration", "end_velocity", "end_acceleration")

#: The keys `to_dict` leaves out at their default (rest, exact passage): a problem without
#: them writes what it wrote before they existed.
OMITTED_WHEN_NONE = (*END_STATES, "via_tolerance")


#: Every key of `to_dict`, and those `from_dict` needs.
PROBLEM_KEYS = {"waypoints", "joint_names", *PROBLEM_KEYWORDS}
REQUIRED_KEYS = ("waypoints", "max_velocity", "max_acceleration", "max_jerk")


def _rebuild_problem(arguments: dict) -> Problem:
    return Problem(**arguments)
