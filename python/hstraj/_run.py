"""What a back end or a strategy of `solve` returns: a `Run` (the point it reached, why it
ended, its counts and its record), and `Status`, why it ended. A Ctrl-C is a status here,
not an exception: back ends and strategies return the point they reached with
``Status.INTERRUPTED``, and `hstraj.solve` alone raises `KeyboardInterrupt` (with the
`Result` made from the run: `Result.from_run`)."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from functools import cached_property
from types import MappingProxyType
from typing import Any, ClassVar, FrozenSet, Iterable, Mapping, Optional, Tuple, TypeVar

import numpy as np

from ._core import Evaluation
from ._problem import Problem


class Status(str, enum.Enum):
    """Why a solve ended. A `str`, so ``result.status == "completed"`` works."""

    #: Harmony Search used its whole iteration budget.
    COMPLETED = "completed"
    #: Harmony Search stopped at its `time_limit`.
    TIME_LIMIT = "time_limit"
    #: Stopped by Ctrl-C (the result is the best point found until then).
    INTERRUPTED = "interrupted"
    #: A local solver (SLSQP, IPOPT, the native method) met its tolerance.
    CONVERGED = "converged"
    #: A local solver stopped without converging (iteration limit, failed line search).
    STOPPED = "stopped"
    #: A local solver met its tolerance at a point outside a limit (SLSQP stalled outside a
    #: position limit, say): never a success. `Result` sets it in place of
    #: ``converged`` wherever the point is not feasible.
    INFEASIBLE = "infeasible"

    def __str__(self) -> str:
        return self.value


#: The statuses of a solve that ended as it was asked to.
_SUCCESSFUL = (Status.COMPLETED, Status.TIME_LIMIT, Status.CONVERGED)

_MESSAGES = {
    Status.COMPLETED: "Harmony Search used its iteration budget",
    Status.TIME_LIMIT: "Harmony Search reached its time limit",
    Status.INTERRUPTED: "interrupted (Ctrl-C); the best point found so far",
}


def _readonly(values, dtype) -> np.ndarray:
    array = np.array(values, dtype=dtype)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False, repr=False)
class Run:
    """A back end's or a strategy's outcome (`hstraj.Result` is the public one, made from it
    by `Result.from_run`, with the same fields and derived values; see its attributes).
    Frozen: every array is read-only."""

    problem: Problem
    x: np.ndarray
    method: str
    status: Status
    message: str = ""
    nit: int = 0
    nfev: int = 0
    history: np.ndarray = field(default_factory=lambda: _readonly([], np.float64))
    history_iterations: np.ndarray = field(default_factory=lambda: _readonly([], np.int64))
    seed: Optional[int] = None
    wall_time: float = float("nan")
    runs: Tuple["Run", ...] = ()
    settings: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        put = object.__setattr__  # the dataclass is frozen; this is its constructor
        put(self, "x", _readonly(self.x, np.float64))
        put(self, "status", Status(self.status))
        put(self, "nit", int(self.nit))
        put(self, "nfev", int(self.nfev))
        put(self, "history", _readonly(self.history, np.float64))
        put(self, "history_iterations", _readonly(self.history_iterations, np.int64))
        put(self, "wall_time", float(self.wall_time))
        put(self, "runs", tuple(self.runs))
        put(self, "settings", MappingProxyType(dict(self.settings)))
        if not self.message:
            put(self, "message", _MESSAGES.get(self.status, str(self.status)))
        if self.status == Status.CONVERGED and not self.feasible:
            # One owner for the rule "a point outside a limit has not converged", whichever
            # solver reported it.
            put(self, "status", Status.INFEASIBLE)
            put(self, "message", f"{self.message}; but the point violates a limit (maxcv {self.maxcv:.3g})")

    # -- derived -----------------------------------------------------------------------
    @property
    def intervals(self) -> np.ndarray:
        """(n_knots - 1,) the interval times (the start of `x`)."""
        return self.x[: self.problem.n_intervals]

    @property
    def free_positions(self) -> np.ndarray:
        """(n_free, N) the free knots' positions (in `x` after the intervals; empty without
        free knots)."""
        return self.problem.split_positions(self.x[self.problem.n_intervals :])[0]

    @property
    def via_positions(self) -> np.ndarray:
        """(m, N) where the motion passes each via-point: the waypoints, but for the entries
        with a tolerance (the end of `x`), where it chose to pass within it."""
        return self.problem.split_positions(self.x[self.problem.n_intervals :])[1]

    @property
    def iterations(self) -> int:
        """The same as `nit`."""
        return self.nit

    @property
    def total_time(self) -> float:
        return float(np.sum(self.intervals))

    @cached_property
    def evaluation(self) -> Evaluation:
        """Exact peaks of the result."""
        return self.problem.evaluate(self.intervals, self.free_positions, self.via_positions)

    @property
    def fun(self) -> float:
        """The objective at `x` (``N * total_time`` for minimum time)."""
        return self.evaluation.objective

    @property
    def objective(self) -> float:
        """The same as `fun`."""
        return self.fun

    @property
    def maxcv(self) -> float:
        """The largest constraint violation (peak / limit - 1, position overshoot / range),
        0 when every limit holds."""
        return max(0.0, self.evaluation.max_violation)

    @property
    def feasible(self) -> bool:
        return self.evaluation.feasible

    @property
    def success(self) -> bool:
        """The solve ended normally (completed, time limit, converged) at a feasible point."""
        return self.status in _SUCCESSFUL and self.feasible

    @property
    def interrupted(self) -> bool:
        """Stopped by Ctrl-C: a strategy that gets such a run stops and returns it (or the
        point it carries as a motion of its own problem)."""
        return self.status == Status.INTERRUPTED


R = TypeVar("R", bound=Run)


def best_of(results: Iterable[R]) -> R:
    """The best of `results` by the core's order (`Evaluation.rank_key`: the least
    violating first, every feasible one equal on it, then the smaller objective); the first
    of equals wins."""
    return min(results, key=lambda r: r.evaluation.rank_key)


@dataclass(frozen=True)
class LocalOptions:
    """The options of the local solvers (SLSQP, IPOPT): the start `x0`, the intervals or
    (with free knots) the intervals then the free positions (None: their default start)."""

    x0: Any = None

    #: The keywords of `solve` these options are made from.
    KEYWORDS: ClassVar[FrozenSet[str]] = frozenset({"x0"})

    @classmethod
    def from_keywords(cls, given: Mapping[str, Any]) -> "LocalOptions":
        return cls(given.get("x0"))
