"""A planned motion: knots, exact sampling, export and plots."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, List

import numpy as np

from ._core import Samples
from ._errors import invalid, wrong_type
from ._validate import as_flag, as_float, as_float_array, as_joint_names

if TYPE_CHECKING:
    from ._problem import Problem

__all__ = ["Samples", "State", "Trajectory"]

#: What one point of `to_joint_trajectory` takes in Python (dicts, lists, float objects),
#: measured with tracemalloc: 1,215 bytes at 6 joints, about 600 + 100 per joint.
EXPORT_POINT_BYTES, EXPORT_JOINT_BYTES = 600, 100


@dataclass(frozen=True)
class State:
    """The state of every joint at one time of a motion (`Trajectory.state`): arrays (N,),
    read-only. `Problem.from_state` starts a new motion from it."""

    time: float
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray


class Trajectory:
    """The clamped cubic spline of every joint for given interval times.

    Knots include the two extra knots (the second and the second-to-last), whose positions
    are solved for so that velocity and acceleration take the problem's end states (zero
    by default) at both ends. The spline is solved once, in Rust; `sample` evaluates it
    exactly at any times.
    """

    def __init__(self, problem: "Problem", intervals, free_positions=None, via_positions=None) -> None:
        self._problem = problem
        self._intervals = as_float_array("intervals", intervals, 1)
        self._intervals.setflags(write=False)
        positions = problem._positions(free_positions, via_positions)
        self._core = problem._core.trajectory(self._intervals, positions)
        if positions is None:
            positions = problem._positions(problem.default_free_positions)
        self._free_positions, self._via_positions = problem.split_positions(positions)
        self._free_positions.setflags(write=False)
        self._via_positions.setflags(write=False)
        self._knot_times = self._core.knot_times
        self._knot_positions = self._core.knot_positions
        self._knot_accelerations = self._core.knot_accelerations

    @property
    def problem(self) -> "Problem":
        return self._problem

    @property
    def intervals(self) -> np.ndarray:
        return self._intervals

    @property
    def duration(self) -> float:
        return self._core.duration

    @property
    def n_joints(self) -> int:
        return self._problem.n_joints

    @property
    def knot_times(self) -> np.ndarray:
        """(n_knots,) times of every knot, from 0 to `duration` (m + 2 knots without free
        knots)."""
        return self._knot_times

    @property
    def free_positions(self) -> np.ndarray:
        """(n_free, N) positions of the free knots (empty without free knots)."""
        return self._free_positions

    @property
    def via_positions(self) -> np.ndarray:
        """(m, N) where the motion passes each via-point: the waypoints, but for the entries
        with a tolerance (`Problem.via_tolerance`), where it chose to pass within it."""
        return self._via_positions

    @property
    def knot_positions(self) -> np.ndarray:
        """(n_knots, N) positions at every knot, in time order: the via-points, the two extra
        knots (rows 1 and -2) and the free knots; `knot_kinds` tells them apart."""
        return self._knot_positions

    @property
    def knot_accelerations(self) -> np.ndarray:
        """(n_knots, N) accelerations at the knots (the first and last row are the
        problem's end accelerations, zero at rest)."""
        return self._knot_accelerations

    @property
    def knot_kinds(self) -> np.ndarray:
        """(n_knots,) kind of each knot: ``"via"`` (a given via-point), ``"extra"`` (the two
        knots next to the ends, whose positions are solved for) or ``"free"`` (a free knot,
        whose time and position were chosen by the solver)."""
        return self._problem.knot_kinds

    def sample(self, t) -> Samples:
        """Exact position, velocity, acceleration and jerk at times `t` (scalar or 1-D).

        Times must lie in ``[0, duration]``; others raise `InvalidArgumentError` (they are
        not clamped, since a time past the end usually means a unit or offset mistake).
        """
        return self._core.sample(as_float_array("t", np.atleast_1d(t), 1))

    def state(self, t: float) -> State:
        """The exact state of every joint at time `t` (in ``[0, duration]``, as `sample`).
        At 0 and at `duration` it is the problem's own end state, bit for bit (the first or
        last via position, the start or end velocity and acceleration), where sampling the
        cubics there rounds (1e-14 in position and velocity on the paper's motion, which made
        a motion from ``state(0)`` of a motion at rest start in motion)."""
        samples = self.sample(as_float("t", t))
        rows = [array[0].copy() for array in (samples.position, samples.velocity, samples.acceleration, samples.jerk)]
        time = float(samples.time[0])
        p = self._problem
        if time == 0.0:
            rows[:3] = [self._via_positions[0].copy(), p.start_velocity.copy(), p.start_acceleration.copy()]
        elif time == self.duration:
            rows[:3] = [self._via_positions[-1].copy(), p.end_velocity.copy(), p.end_acceleration.copy()]
        for row in rows:
            row.setflags(write=False)
        return State(time, *rows)

    def vias_after(self, t: float) -> "tuple[np.ndarray, np.ndarray]":
        """The times of the via-points, and the indices of those not yet passed at time `t`
        (a via-point at `t` exactly counts as passed): what a continuation from `t` keeps
        (`Problem.continuing`, `remainder`). `t` is checked as `sample` checks it (a NaN
        counted every via-point as passed)."""
        t = float(self.sample(as_float("t", t)).time[0])
        via_times = self._knot_times[self._problem.knot_kinds == "via"]
        return via_times, np.flatnonzero(via_times > t)

    def remainder(self, t: float, problem: "Problem") -> np.ndarray:
        """The decision vector of `problem` that is the rest of this motion from time `t`:
        a start for solving `problem` (``solve(problem, x0=...)``) as long as the motion
        that was to run, so that re-planning never ends slower than carrying on.

        `problem` must continue this motion at `t` (`Problem.continuing(self, t)`): start in
        its state there, pass the via-points it has not passed (a via-point at `t` exactly
        counts as passed) and end in its end state, with at least as many knots in each
        via-interval as this motion has left there. Its knots are this motion's after `t`,
        with more in the middle of the longest sub-interval where it has more; a knot added
        into a cubic at the cubic's own position leaves the spline unchanged (as
        `Problem.insert_knots`), so the vector describes the same motion; its intervals are
        this motion's own (the first cut at `t`) and their exact halves."""
        state = self.state(t)
        source = self._problem
        if not isinstance(problem, type(source)):
            raise wrong_type(f"problem must be an hstraj.Problem, got {type(problem).__name__}", "problem")
        _, remaining = self.vias_after(state.time)
        rest = np.vstack([state.position, source.waypoints[remaining]])
        ends = [
            (problem.start_velocity, state.velocity),
            (problem.start_acceleration, state.acceleration),
            (problem.end_velocity, source.end_velocity),
            (problem.end_acceleration, source.end_acceleration),
        ]
        if (
            remaining.size == 0
            or problem.waypoints.shape != rest.shape
            or not np.array_equal(problem.waypoints, rest)
            or not all(np.array_equal(mine, theirs) for mine, theirs in ends)
        ):
            raise invalid(
                f"problem does not continue this motion at t = {state.time}: it must start in the motion's state "
                "there, pass the via-points left and end in its end state (Problem.continuing(trajectory, t))",
                "problem",
            )
        intervals = self._remaining_intervals(state.time, np.flatnonzero(problem.knot_kinds == "via"))
        knot_times = state.time + np.concatenate([[0.0], np.cumsum(intervals)])
        free_times = knot_times[problem.knot_kinds == "free"]
        free_positions = self.sample(free_times).position if free_times.size else None
        via_positions = np.vstack([state.position, self.via_positions[remaining]])
        return problem.variables(intervals, free_positions, via_positions)

    def _remaining_intervals(self, t: float, new_vias: np.ndarray) -> np.ndarray:
        """The intervals of the motion after `t` with the knots `remainder`'s problem has
        (its via knots at `new_vias`): this motion's own intervals, the first cut at `t`,
        and where a via-interval needs more knots its longest piece halved until it has
        them. The pieces are the motion's intervals and their exact halves, not differences
        of knot times: with two knots nearly merged those miss the interval by rounding, and
        a motion that was within its limits can then miss one (as the core's knot insertion
        did, `knots::Intervals::Halved`)."""
        times, kinds = self._knot_times, self._problem.knot_kinds
        first = int(np.searchsorted(times, t, side="right"))
        # The first piece: the cut interval's rest (its whole length where `t` is a knot).
        pieces = [self._intervals[first - 1] if times[first - 1] == t else times[first] - t]
        out: List[float] = []
        s = 0  # the via-interval of `problem` the pieces fill, between its vias s and s + 1
        for k in range(first, times.size):
            if kinds[k] != "via":
                pieces.append(self._intervals[k])
                continue
            wanted = int(new_vias[s + 1] - new_vias[s] - 1)
            if len(pieces) - 1 > wanted:
                raise invalid(
                    f"problem has {wanted} knots between its via-points {s} and {s + 1}, fewer than the "
                    f"{len(pieces) - 1} this motion has there: give it more free knots",
                    "problem",
                )
            while len(pieces) - 1 < wanted:
                longest = int(np.argmax(pieces))
                half = 0.5 * pieces[longest]
                pieces[longest : longest + 1] = [half, half]
            out += pieces
            pieces = [self._intervals[k]] if k + 1 < times.size else []
            s += 1
        return np.array(out)

    def sample_uniform(self, dt: float) -> Samples:
        """Samples every `dt` seconds from 0, with the end time always included. A `dt` so
        small that the samples would take more than 256 MiB raises `InvalidArgumentError`
        (naming dt, the count and the bytes) before anything is allocated."""
        return self._core.sample(self._core.uniform_times(as_float("dt", dt)))

    def _export_samples(self, dt) -> Samples:
        """Samples at the knots (`dt` None) or every `dt` seconds, for an export that builds
        Python objects per sample: the count is checked against what those take."""
        if dt is None:
            return self.sample(self._knot_times)
        bytes_per_point = EXPORT_POINT_BYTES + EXPORT_JOINT_BYTES * self.n_joints
        return self._core.sample(self._core.uniform_times(as_float("dt", dt), bytes_per_point))

    # -- export ------------------------------------------------------------------------
    def _joint_names(self, joint_names) -> list:
        if joint_names is None:
            if self._problem.joint_names is not None:
                return list(self._problem.joint_names)
            return [f"joint_{j + 1}" for j in range(self.n_joints)]
        return list(as_joint_names(joint_names, self.n_joints))

    def to_csv(self, path, dt: float = 0.01, *, joint_names=None) -> int:
        """Write time and each joint's position, velocity, acceleration and jerk every `dt`
        seconds (the end time included), with a header row. Returns the number of rows."""
        s = self.sample_uniform(dt)
        names = self._joint_names(joint_names)
        header = ["time"] + [f"{n}_{q}" for n in names for q in ("position", "velocity", "acceleration", "jerk")]
        columns = [s.time[:, None]]
        for j in range(self.n_joints):
            columns.append(np.stack([s.position[:, j], s.velocity[:, j], s.acceleration[:, j], s.jerk[:, j]], axis=1))
        np.savetxt(path, np.hstack(columns), delimiter=",", header=",".join(header), comments="", fmt="%.12g")
        return len(s)

    def to_joint_trajectory(self, dt=None, joint_names=None, *, convert_degrees: bool = False) -> dict:
        """A dict in the shape of ROS ``trajectory_msgs/JointTrajectory``: ``joint_names`` and
        ``points``, each with ``positions``, ``velocities``, ``accelerations`` and
        ``time_from_start`` (``{"sec", "nanosec"}``, as ROS 2's Duration). Sampled at the knots
        when `dt` is None, else every `dt` seconds. Values are in the problem's units; ROS
        expects radians, so pass ``convert_degrees=True`` when the problem is in degrees."""
        factor = np.pi / 180.0 if as_flag("convert_degrees", convert_degrees) else 1.0
        names = self._joint_names(joint_names)
        s = self._export_samples(dt)
        points = []
        for i, t in enumerate(s.time):
            nanoseconds = int(round(float(t) * 1e9))
            points.append(
                {
                    "positions": (s.position[i] * factor).tolist(),
                    "velocities": (s.velocity[i] * factor).tolist(),
                    "accelerations": (s.acceleration[i] * factor).tolist(),
                    "effort": [],
                    "time_from_start": {"sec": nanoseconds // 1_000_000_000, "nanosec": nanoseconds % 1_000_000_000},
                }
            )
        return {"header": {"frame_id": ""}, "joint_names": names, "points": points}

    def to_rosbag(
        self,
        path,
        *,
        topic: str = "/joint_trajectory",
        dt=None,
        joint_names=None,
        convert_degrees: bool = False,
    ):
        """Write the motion as one ROS 2 ``trajectory_msgs/msg/JointTrajectory`` message on
        `topic` into a new bag directory `path` (rosbag2, sqlite3 storage), with the
        `rosbags` library: ``pip install "hstraj[ros]"``. Returns the bag's path.

        Sampled at the knots when `dt` is None, else every `dt` seconds (the end included).
        `joint_names` default to the problem's (`Problem.from_robot` sets them), else
        ``joint_1`` ... Values are in the problem's units; ROS expects radians, so pass
        ``convert_degrees=True`` for a problem in degrees. The bag directory must not exist
        (`FileExistsError`); a bad topic name raises `InvalidArgumentError`.
        """
        from ._rosbag import write_rosbag

        return write_rosbag(self, path, topic=topic, dt=dt, joint_names=joint_names, convert_degrees=convert_degrees)

    def plot(self, path=None, *, units: str = "deg"):
        """Figure of every joint's position, velocity, acceleration and jerk (matplotlib)."""
        from .plotting import plot_trajectory

        return plot_trajectory(self, path, units=units)

    def __reduce__(self):
        return (Trajectory, (self._problem, self._intervals, self._free_positions, self._via_positions))

    def __repr__(self) -> str:
        return (
            f"Trajectory(duration={self.duration:.6g}, n_joints={self.n_joints}, n_knots={self._knot_times.shape[0]})"
        )
