"""`hstraj.Result`: the outcome of `hstraj.solve`, frozen, with scipy's `OptimizeResult`
fields (`x`, `fun`, `success`, `status`, `message`, `nit`, `nfev`, `maxcv`) beside the
trajectory-specific ones."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from functools import cached_property
from typing import Tuple

import numpy as np

from ._errors import HstrajError, invalid, wrong_type
from ._files import parse_json, read_text
from ._problem import Problem
from ._run import Run, Status
from ._schema import (
    Reader,
    count,
    counts_list,
    integer_in,
    mapping,
    number,
    numbers_list,
    objects_list,
    one_of,
    optional_count,
    rows_of_numbers,
)
from ._schema import text as a_text
from ._trajectory import Trajectory

__all__ = ["Result", "Status"]


#: The names a result's `method` can have: the methods of `solve`, and the back ends and
#: strategies whose results a solve keeps (in `runs`, or as the result of a level).
RESULT_METHODS = ("auto", "hs", "sqp", "ipopt", "hybrid", "native", "continuation")


@dataclass(frozen=True, eq=False, repr=False)
class Result(Run):
    """Outcome of `hstraj.solve`. Frozen: every attribute is read-only (arrays too).

    Attributes
    ----------
    problem : Problem
        The problem solved.
    x : ndarray (n_variables,)
        The solution: the interval times between consecutive knots (s), then (with free
        knots) the free positions, row by row, then (with via tolerances) the tolerant
        via-points' positions (`Problem.tolerant_entries`). `intervals` is a view;
        `free_positions` (n_free, N) and `via_positions` (m, N: where the motion passes
        each via-point) are read from `x`.
    method : str
        The method of `solve` that made it (``"auto"``, ``"hs"``, ``"sqp"``, ``"ipopt"``,
        ``"hybrid"``); a run in `runs` is named by its back end.
    status : Status
        Why the solve ended: completed, time_limit (Harmony Search), interrupted (Ctrl-C,
        any method), converged, stopped (a local solver; for ``"hybrid"``, its polish),
        infeasible (a local solver met its tolerance at a point outside a limit; never
        reported as converged).
    message : str
        A description of the cause of the termination.
    nit : int
        Iterations: of Harmony Search, of SLSQP, or (hybrid) of both together.
    nfev : int
        Candidate evaluations (Harmony Search) plus objective evaluations (SLSQP).
    history, history_iterations : ndarray
        The best total time along a Harmony Search run, and the iterations it was taken at
        (empty for ``"sqp"``).
    seed : int or None
        The seed of the Harmony Search run (of the best run, when there were several).
    wall_time : float
        Seconds the solve took.
    runs : tuple of Result
        Every run when ``runs > 1`` (the result is the best of them), else empty.
    settings : mapping
        The settings used, as recorded for JSON (read-only).

    Derived (computed once, on first access): `fun` (the objective at `x`), `maxcv` (the
    largest constraint violation, 0 when feasible), `feasible`, `success` (`status` is a
    normal end and `x` is feasible), `total_time`, `evaluation` (exact peaks) and
    `trajectory`.
    """

    runs: Tuple["Result", ...] = ()

    @classmethod
    def from_run(cls, run: Run) -> "Result":
        """The `Result` of a back end's or strategy's `Run` (its runs too): how `solve` makes
        every result. The run's exact peaks, where it computed them, come along."""
        if isinstance(run, cls):
            return run
        result = cls(
            run.problem,
            run.x,
            method=run.method,
            status=run.status,
            message=run.message,
            nit=run.nit,
            nfev=run.nfev,
            history=run.history,
            history_iterations=run.history_iterations,
            seed=run.seed,
            wall_time=run.wall_time,
            runs=tuple(cls.from_run(r) for r in run.runs),
            settings=run.settings,
        )
        if "evaluation" in run.__dict__:  # computed (cached_property) for the same x
            result.__dict__["evaluation"] = run.__dict__["evaluation"]
        return result

    @cached_property
    def trajectory(self) -> Trajectory:
        return self.problem.trajectory(self.intervals, self.free_positions, self.via_positions)

    def plot(self, path=None, *, units: str = "deg"):
        """The trajectory figure (see `Trajectory.plot`)."""
        return self.trajectory.plot(path, units=units)

    def plot_convergence(self, path=None):
        """Best total time against iteration."""
        from .plotting import plot_convergence

        return plot_convergence(self, path)

    # -- JSON --------------------------------------------------------------------------
    FORMAT = "hstraj.result"
    VERSION = 2

    def _json_state(self, with_problem: bool = True) -> dict:
        state = {
            "intervals": self.intervals.tolist(),
            "free_positions": self.free_positions.tolist(),
            "method": self.method,
            "status": self.status.value,
            "message": self.message,
            "nit": self.nit,
            "nfev": self.nfev,
            "history": self.history.tolist(),
            "history_iterations": self.history_iterations.tolist(),
            "seed": self.seed,
            "wall_time": self.wall_time,
            "settings": dict(self.settings),
            "runs": [r._json_state(with_problem=False) for r in self.runs],
        }
        if self.problem.tolerant_entries.size:
            state["via_positions"] = self.via_positions.tolist()
        if with_problem:
            e = self.evaluation
            state = {
                "format": self.FORMAT,
                "version": self.VERSION,
                "problem": self.problem.to_dict(),
                "summary": {
                    "total_time": self.total_time,
                    "feasible": self.feasible,
                    "objective": self.fun,
                    "knot_times": self.trajectory.knot_times.tolist(),
                    "peak_velocity": e.peak_velocity.tolist(),
                    "peak_acceleration": e.peak_acceleration.tolist(),
                    "peak_jerk": e.peak_jerk.tolist(),
                },
                **state,
            }
        return state

    def to_json(self, path=None, *, indent: int = 2) -> str:
        """The result as JSON (problem, intervals, run record and a summary of the peaks);
        written to `path` when given. `Result.from_json` reads it back."""
        text = json.dumps(self._json_state(), indent=indent, allow_nan=True)
        if path is not None:
            with open(path, "w", encoding="utf-8") as f:
                f.write(text + "\n")
        return text

    @classmethod
    def from_json(cls, path) -> "Result":
        """A `Result` from a file that `to_json` wrote (format versions 1 and 2); for JSON
        text, `from_json_text`. Every key is checked: a file that is not such a result
        raises `InvalidArgumentError` naming the key (`quantity` is it, e.g. ``"runs[0].nit"``);
        one that cannot be opened raises its `OSError`. A str is a file name: only where no
        such file exists and it reads like JSON text does the error say to use
        `from_json_text` (an `InvalidArgumentError`), so a file named ``{run}.json`` reads."""
        if isinstance(path, str) and path.lstrip()[:1] in ("{", "[") and not os.path.exists(path):
            raise invalid("from_json takes a path; for JSON text use Result.from_json_text", "path")
        return cls._from_parsed(read_text(path, "path"), str(path))

    @classmethod
    def from_json_text(cls, text: str) -> "Result":
        """A `Result` from the JSON text `to_json` returns (see `from_json`)."""
        if not isinstance(text, str):
            raise wrong_type(f"text must be a str, got {type(text).__name__}", "text")
        return cls._from_parsed(text, "JSON text")

    @classmethod
    def _from_parsed(cls, text: str, source: str) -> "Result":
        data = parse_json(text, source, "text" if source == "JSON text" else "path")
        if not isinstance(data, dict) or data.get("format") != cls.FORMAT:
            raise invalid(f"{source}: not an hstraj result (expected format {cls.FORMAT!r})", "format")
        reader = Reader(data, source)
        version = reader.get("version", integer_in((1, 2)))
        arguments = reader.get("problem", mapping)
        try:
            problem = Problem.from_dict(arguments)
        except HstrajError as err:
            raise invalid(f"{source}: key 'problem': {err}", f"problem.{err.quantity}", value=err.value) from None
        return cls._from_reader(problem, reader, version)

    @classmethod
    def _from_reader(cls, problem: Problem, reader, version: int, depth: int = 0) -> "Result":
        intervals = reader.get("intervals", numbers_list)
        free = reader.get("free_positions", rows_of_numbers, [])
        if len(intervals) != problem.n_intervals:
            raise reader.error("intervals", f"must have {problem.n_intervals} entries", len(intervals))
        if np.shape(free) not in ((problem.n_free, problem.n_joints), (0,)) or (problem.n_free and not free):
            raise reader.error("free_positions", f"must be {problem.n_free} rows of {problem.n_joints}", np.shape(free))
        history = reader.get("history", numbers_list)
        history_iterations = reader.get("history_iterations", counts_list)
        if len(history) != len(history_iterations):
            raise reader.error("history_iterations", f"must have as many entries as history ({len(history)})")
        # A result's runs are results without runs of their own.
        runs = reader.nested_list("runs") if depth == 0 else []
        if depth > 0 and reader.get("runs", objects_list, []):
            raise reader.error("runs", "must be empty in a run")
        x = np.concatenate([np.array(intervals, dtype=np.float64), np.array(free, dtype=np.float64).ravel()])
        if problem.tolerant_entries.size:
            via = reader.get("via_positions", rows_of_numbers)
            if np.shape(via) != problem.waypoints.shape:
                shape = f"must be {problem.n_points} rows of {problem.n_joints}"
                raise reader.error("via_positions", shape, np.shape(via))
            x = np.concatenate([x, np.array(via, dtype=np.float64).ravel()[problem.tolerant_entries]])
        fields = dict(
            method=reader.get("method", one_of(RESULT_METHODS)),
            # Version 1 had neither status nor message nor nfev; its runs had completed.
            status=reader.get("status", one_of(tuple(s.value for s in Status)), Status.COMPLETED),
            message=reader.get("message", a_text, ""),
            nit=reader.get("nit", count) if "nit" in reader.data else reader.get("iterations", count, 0),
            nfev=reader.get("nfev", count, 0),
            history=history,
            history_iterations=history_iterations,
            seed=reader.get("seed", optional_count),
            wall_time=reader.get("wall_time", number),
            runs=tuple(cls._from_reader(problem, run, version, depth + 1) for run in runs),
            settings=reader.get("settings", mapping),
        )
        try:
            return cls(problem, x, **fields)
        except HstrajError as err:  # intervals the problem refuses (not positive, ...)
            raise invalid(f"{reader.source}: {reader.prefix}{err}", f"{reader.prefix}{err.quantity}") from None

    # -- Python protocol ---------------------------------------------------------------
    def __eq__(self, other) -> bool:
        if not isinstance(other, Result):
            return NotImplemented
        return (
            self.problem == other.problem
            and np.array_equal(self.x, other.x)
            and (self.method, self.status, self.message, self.nit, self.nfev, self.seed)
            == (other.method, other.status, other.message, other.nit, other.nfev, other.seed)
            and np.array_equal(self.history, other.history)
            and np.array_equal(self.history_iterations, other.history_iterations)
            and dict(self.settings) == dict(other.settings)
            and self.runs == other.runs
        )

    __hash__ = None  # type: ignore[assignment]

    def __reduce__(self):
        fields = dict(
            method=self.method,
            status=self.status.value,
            message=self.message,
            nit=self.nit,
            nfev=self.nfev,
            history=np.array(self.history),
            history_iterations=np.array(self.history_iterations),
            seed=self.seed,
            wall_time=self.wall_time,
            runs=self.runs,
            settings=dict(self.settings),
        )
        return (_rebuild_result, (self.problem, np.array(self.x), fields))

    def __repr__(self) -> str:
        intervals = ", ".join(f"{h:.6g}" for h in self.intervals)
        runs = f", runs={len(self.runs)}" if len(self.runs) > 1 else ""
        return (
            f"Result(method={self.method!r}, status={self.status.value!r}, total_time={self.total_time:.8g}, "
            f"feasible={self.feasible}, nit={self.nit}{runs}, intervals=[{intervals}])"
        )


def _rebuild_result(problem: Problem, x: np.ndarray, fields: dict) -> Result:
    return Result(problem, x, **fields)
