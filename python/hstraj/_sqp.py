"""The SQP method: SciPy's SLSQP on the interval times, with the objective, the per-interval
constraint vector and their exact derivatives evaluated by the Rust core."""

from __future__ import annotations

import time
import warnings
from typing import Optional

import numpy as np
from scipy.optimize import minimize

from ._core import FEASIBILITY_TOLERANCE
from ._problem import Problem
from ._result import Result, Status
from ._validate import as_float_array

#: SLSQP settings: the iteration limit of one pass, its tolerance, and the passes after the
#: first (each restarts from the best point so far).
MAXITER, FTOL, RESTARTS = 500, 1e-14, 4


def naive_start(problem: Problem) -> np.ndarray:
    """Equal intervals, scaled to the smallest feasible duration."""
    return problem.scale_to_limits(np.ones(problem.n_intervals))


def solve_sqp(problem: Problem, x0=None, *, nit: int = 0, nfev: int = 0, seed: Optional[int] = None) -> Result:
    """SLSQP from `x0` (default `naive_start`). `nit` and `nfev` are added to the counts of
    the result (the hybrid passes Harmony Search's)."""
    core = problem._core
    if x0 is None:
        start = naive_start(problem)
    else:
        start = as_float_array("x0", x0, 1)
        core.check_intervals(start, "x0")
    # SLSQP works on x = h / unit with the objective divided by its value at the start, so
    # that variables and objective are of order one whatever the problem's units (unscaled,
    # some random problems stopped far above the optimum: BENCHMARKS.md).
    unit = float(np.mean(start))
    objective_unit = float(core.objective(start))
    floor = 1e-6 * unit
    evaluations = 0

    def to_intervals(x):
        return np.maximum(x * unit, floor)

    def objective(x):
        nonlocal evaluations
        evaluations += 1
        h = to_intervals(x)
        return core.objective(h) / objective_unit, core.objective_gradient(h) * (unit / objective_unit)

    constraint = {
        "type": "ineq",
        "fun": lambda x: core.constraints(to_intervals(x)),
        "jac": lambda x: core.constraint_jacobian(to_intervals(x)) * unit,
    }
    began = time.perf_counter()

    def finish(h):
        # SLSQP ends within its tolerance of the constraint boundary, on either side. The
        # exact best scale of its shape (closed form, for either objective) makes the point
        # feasible to rounding.
        shape = np.maximum(h, floor)
        return shape * core.score(shape).scale

    def rank(h):
        # Feasibility first (position limits; the kinematic ones hold after `finish`), then
        # the objective, as the search ranks candidates.
        return (core.score(h).violation > FEASIBILITY_TOLERANCE, core.objective(h))

    # SLSQP started far from the optimum can stop on a failed line search ("positive
    # directional derivative"). Restarting it from its own end point, rescaled to
    # feasibility, recovers (measured on random problems: BENCHMARKS.md). Stop when a pass
    # succeeds without improving.
    best = finish(start)
    iterations, messages, converged = 0, [], False
    point = start
    for _ in range(1 + RESTARTS):
        with warnings.catch_warnings():
            # SLSQP may step outside the bounds by rounding; the floor above absorbs it.
            warnings.simplefilter("ignore", RuntimeWarning)
            solution = minimize(
                objective,
                point / unit,
                jac=True,
                method="SLSQP",
                bounds=[(floor / unit, None)] * problem.n_intervals,
                constraints=[constraint],
                options={"maxiter": MAXITER, "ftol": FTOL},
            )
        iterations += int(solution.nit)
        messages.append(str(solution.message))
        candidate = finish(to_intervals(solution.x))
        (worse_now, new), (worse_before, old) = rank(candidate), rank(best)
        improved = (worse_now, new) < (worse_before, old * (1 - 1e-13))
        if (worse_now, new) <= (worse_before, old):
            best = candidate
        converged = bool(solution.success)
        if converged and not improved:
            break
        point = best
        if not improved:
            # Stuck where it started (a naive start exactly at a point where the line search
            # fails at once). A fixed small nudge, alternating in sign, moves it off.
            point = best * (1 + 0.01 * (-1.0) ** np.arange(problem.n_intervals))
    return Result(
        problem,
        best,
        method="sqp",
        status=Status.CONVERGED if converged else Status.STOPPED,
        message=f"SLSQP: {messages[-1]}",
        nit=nit + iterations,
        nfev=nfev + evaluations,
        seed=seed,
        wall_time=time.perf_counter() - began,
        settings={"x0": start.tolist(), "passes": len(messages)},
    )
