"""The back ends by name (`BACKENDS`, read-only): each with its frozen options type, and one
way to run it: ``prepare(problem, options)`` builds what the back end needs for the problem
once (IPOPT's model, say) and gives a solve of a start, ``solve(start) -> Run``; ``run``
does both for one start.

The strategies compose the back ends' own functions (a continuation level needs IPOPT built
once for many starts, the native method many starts at once); this table is the one way in
from outside them: for the tests of each back end and for the benches, so that neither
reaches into a back end's module for its internals.
"""

from __future__ import annotations

import dataclasses
from types import MappingProxyType
from typing import Any, Callable, Mapping, Optional, Type

import numpy as np

from ._hs import SearchOptions, harmony_search
from ._ipopt import IpoptOptions, IpoptSolver
from ._native import NativeOptions, distinct_runs
from ._problem import Problem
from ._run import Run
from ._sqp import SlsqpOptions, solve_sqp

#: A back end prepared for one problem: a solve of a start.
Solve = Callable[[Optional[np.ndarray]], Run]


@dataclasses.dataclass(frozen=True)
class Backend:
    """A back end: its name, its frozen options type (``options()`` gives its defaults) and
    `prepare`. A start is a decision vector (the intervals, or with free knots the
    intervals then the free positions) or None: the problem's naive start for the local
    solvers, a random memory for Harmony Search (a start given goes into its memory)."""

    name: str
    options: Type[Any]
    prepare: Callable[[Problem, Any], Solve]

    def run(self, problem: Problem, start: Optional[np.ndarray] = None, options: Any = None) -> Run:
        """One solve of `problem` from `start` with `options` (default: the defaults)."""
        return self.prepare(problem, self.options() if options is None else options)(start)


def _start(problem: Problem, start: Optional[np.ndarray]) -> np.ndarray:
    return problem.naive_start() if start is None else problem.decision_vector(start)


def _search(problem: Problem, options: SearchOptions) -> Solve:
    def solve(start: Optional[np.ndarray]) -> Run:
        starts = None if start is None else problem.decision_vector(start)[None, :]
        return harmony_search(
            problem, options.settings, time_limit=options.time_limit, progress=options.progress, starts=starts
        )

    return solve


def _slsqp(problem: Problem, options: SlsqpOptions) -> Solve:
    return lambda start: solve_sqp(problem, start, options=options)


def _ipopt(problem: Problem, options: IpoptOptions) -> Solve:
    solver = IpoptSolver(problem, options)  # the model, built once for every start
    return lambda start: solver.solve(_start(problem, start))


def _native(problem: Problem, options: NativeOptions) -> Solve:
    return lambda start: distinct_runs(problem, [_start(problem, start)], options)[0][0]


#: Every back end, by name (read-only).
BACKENDS: Mapping[str, Backend] = MappingProxyType(
    {
        "hs": Backend("hs", SearchOptions, _search),
        "slsqp": Backend("slsqp", SlsqpOptions, _slsqp),
        "ipopt": Backend("ipopt", IpoptOptions, _ipopt),
        "native": Backend("native", NativeOptions, _native),
    }
)
