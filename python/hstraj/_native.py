"""The native back end: the core's interior-point method on the simultaneous formulation
(`rust/native.rs`), from many starts at once, in parallel on every core, without the GIL,
and with nothing but the core (no casadi)."""

from __future__ import annotations

import dataclasses
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _budget
from ._problem import Problem
from ._run import Run, Status, best_of

#: The native method's statuses of an end point at a local optimum ("acceptable": IPOPT's
#: "Solved_To_Acceptable_Level", where rounding keeps the error just above the tolerance).
NATIVE_CONVERGED = ("converged", "acceptable")

#: The variables the native method iterates on, each start solved in each (`native.rs`,
#: `Variables`): which local optimum a solve reaches depends on its path, and on the 22
#: benchmark problems each set alone missed the best known optimum on three (by 3.5e-4 to
#: 4.7e-3, not the same three), both together on one, and that one IPOPT's fallback fixes.
NATIVE_VARIABLES = ("raw", "scaled")


@dataclasses.dataclass(frozen=True)
class NativeOptions:
    """The native method's settings: the variable sets each start is solved in (the better
    end point is kept), how its KKT factorizations' inertia is judged (`inertia`: "signs",
    each pivot its row's sign, or "count", the inertia itself: `kkt::InertiaTest`), and the
    core's options where not None (its defaults otherwise: `tolerance` of the KKT
    conditions, `theta_max_factor` of the filter's constraint violation, `max_iterations`)."""

    variables: Tuple[str, ...] = NATIVE_VARIABLES
    inertia: str = "signs"
    tolerance: Optional[float] = None
    theta_max_factor: Optional[float] = None
    max_iterations: Optional[int] = None

    def core_options(self) -> Dict[str, Any]:
        """The options given, as the core's `native_solve` takes them."""
        names = ("tolerance", "theta_max_factor", "max_iterations")
        return {name: getattr(self, name) for name in names if getattr(self, name) is not None}


def native_runs(
    level: Problem, starts: Sequence[np.ndarray], options: NativeOptions = NativeOptions()
) -> List[Tuple[Run, bool]]:
    """The native method (with `options`) from every start at once, in each of its variable
    sets (in parallel, in the core): for each start, its best end point as a result, and whether any
    of its solves converged. A start equal to an earlier one (the insertion rules of a
    continuation level often pick the same sub-interval: 47 of 972 starts on the benchmark
    problems) is solved once; its copies get the same end point with no iterations of their
    own (a solve is deterministic). A Ctrl-C stops every solve at its next iteration: each
    start's run is then its best point, interrupted where a solve of it was."""
    first: Dict[bytes, int] = {}
    index = [first.setdefault(np.asarray(z, dtype=float).tobytes(), k) for k, z in enumerate(starts)]
    distinct = sorted(set(index))
    solved = dict(zip(distinct, distinct_runs(level, [starts[k] for k in distinct], options)))
    return [
        solved[k] if k == i else (dataclasses.replace(solved[k][0], nit=0, nfev=0), solved[k][1])
        for i, k in enumerate(index)
    ]


def distinct_runs(
    level: Problem, starts: Sequence[np.ndarray], options: NativeOptions = NativeOptions()
) -> List[Tuple[Run, bool]]:
    """`native_runs` of distinct starts, with `options` (each start in every one of its
    variable sets)."""
    began = time.perf_counter()
    variables = options.variables
    rows = np.array([z for z in starts for _ in variables])
    row_variables = list(variables) * len(starts)
    inertia = [options.inertia] * len(rows)
    by_count = ", inertia by count" if options.inertia == "count" else ""
    # Within a composite strategy's deadline (`_budget`), no longer than the time left.
    runs = level._core.native_solve(
        rows, variables=row_variables, inertia=inertia, time_limit=_budget.stage_limit(), **options.core_options()
    )
    wall_time = time.perf_counter() - began
    solved = [
        (
            Run(
                level,
                x,
                method="native",
                status=(
                    Status.CONVERGED
                    if status in NATIVE_CONVERGED
                    else Status.INTERRUPTED
                    if status == "interrupted"
                    else Status.STOPPED
                ),
                message=f"native interior point ({variables} variables{by_count}): {status}",
                nit=iterations,
                nfev=iterations,
                wall_time=wall_time / len(rows),
            ),
            status in NATIVE_CONVERGED,
        )
        for (x, status, iterations), variables in zip(runs, row_variables)
    ]
    width = len(variables)
    out = []
    for k in range(len(starts)):
        mine = solved[k * width : (k + 1) * width]
        best = best_of(r for r, _ in mine)
        nit = sum(r.nit for r, _ in mine)
        status = Status.INTERRUPTED if any(r.interrupted for r, _ in mine) else best.status
        out.append((dataclasses.replace(best, nit=nit, nfev=nit, status=status), any(c for _, c in mine)))
    return out


def solve_native(problem: Problem, x0, **counts) -> Run:
    """The native method from `x0` (the intervals, or the intervals then the free positions),
    the better end point of its two variable sets; `counts` as `solve_ipopt` takes them
    (`nit` and `nfev` added to its own, `seed` kept)."""
    began = time.perf_counter()
    result, _ = native_runs(problem, [problem.decision_vector(x0)])[0]
    return dataclasses.replace(
        result,
        nit=result.nit + counts.get("nit", 0),
        nfev=result.nfev + counts.get("nfev", 0),
        seed=counts.get("seed"),
        wall_time=time.perf_counter() - began,
    )
