"""The SQP method: SciPy's SLSQP on the interval times, with the objective, the per-interval
constraint vector and their exact derivatives evaluated by the Rust core."""

from __future__ import annotations

import dataclasses
import time
import warnings
from typing import Optional

import numpy as np

from ._core import FEASIBILITY_TOLERANCE
from ._problem import Problem
from ._run import Run, Status


@dataclasses.dataclass(frozen=True)
class SlsqpOptions:
    """SLSQP's settings: the iteration limit of one pass, its tolerance (SciPy's `ftol`, on
    the objective scaled to 1 at the start), and the passes after the first (each restarts
    from the best point so far)."""

    maxiter: int = 500
    ftol: float = 1e-14
    restarts: int = 4


#: The polish of a point another solver found: one pass, a few iterations (on free-knot
#: problems SLSQP's QP is slow and the point is already a KKT point to 1e-12).
POLISH = SlsqpOptions(maxiter=30, restarts=0)


def solve_sqp(
    problem: Problem,
    x0=None,
    *,
    nit: int = 0,
    nfev: int = 0,
    seed: Optional[int] = None,
    options: SlsqpOptions = SlsqpOptions(),
) -> Run:
    """SLSQP from `x0` (default `Problem.naive_start`) over every interval time and free position.
    `nit` and `nfev` are added to the counts of the run (the hybrid passes Harmony
    Search's); `options` are SLSQP's (`POLISH`: one short pass). A Ctrl-C ends it with the
    best point of the passes before, interrupted (SciPy's SLSQP has no way to stop within a
    pass and return its iterate: the Ctrl-C's exception is raised inside it), or the point
    it last evaluated, rescaled to the kinematic limits, where that ranks first."""
    core = problem._core
    start = problem.naive_start() if x0 is None else problem.decision_vector(x0)
    n = problem.n_intervals
    # SLSQP works on scaled variables (intervals over their mean, positions over the largest
    # via-point range) with the objective divided by its value at the start, so that
    # variables and objective are of order one whatever the problem's units (unscaled, some
    # random problems stopped far above the optimum: BENCHMARKS.md).
    interval_unit = float(np.mean(start[:n]))
    spread = float(np.max(np.ptp(problem.waypoints, axis=0))) if problem.n_positions else 1.0
    units = np.concatenate([np.full(n, interval_unit), np.full(start.shape[0] - n, spread or 1.0)])
    objective_unit = float(core.objective(start))
    nlp = core.reduced_nlp()  # one evaluator for the whole solve
    floor = 1e-6 * interval_unit
    evaluations = 0
    # The tolerant via positions' boxes (the last entries; free positions are unbounded:
    # the constraints hold them within any position limits).
    tolerant = slice(n + problem.n_free * problem.n_joints, None)
    box_low, box_high = (bound[problem.n_free * problem.n_joints :] for bound in problem.position_bounds)

    def to_variables(x):
        z = x * units
        z[:n] = np.maximum(z[:n], floor)
        # SLSQP holds its bounds to rounding; the core refuses a position outside its box.
        z[tolerant] = np.clip(z[tolerant], box_low, box_high)
        return z

    reached = [start / units]  # the last point SLSQP evaluated: where a Ctrl-C finds it

    def objective(x):
        nonlocal evaluations
        evaluations += 1
        reached[0] = x
        z = to_variables(x)
        value, gradient = nlp.objective_and_gradient(z)
        return value / objective_unit, gradient * (units / objective_unit)

    constraint = {
        "type": "ineq",
        "fun": lambda x: nlp.constraints(to_variables(x)),
        "jac": lambda x: nlp.jacobian(to_variables(x)) * units,
    }
    began = time.perf_counter()

    def finish(z, otherwise):
        # SLSQP ends within its tolerance of the constraint boundary, on either side: the
        # core's exact rescaling makes the point feasible to rounding (`otherwise` where
        # SLSQP diverged).
        rescaled = core.rescale_to_limits(np.ascontiguousarray(z, dtype=float), floor)
        return otherwise if rescaled is None else rescaled

    def rank(z):
        # Feasible first (position limits; the kinematic ones hold after `finish`), then the
        # objective. Between two infeasible points of its own passes SLSQP keeps the shorter,
        # not the less violating (`Evaluation.rank_key`, the rule everywhere else): this point is where
        # the next pass restarts, and restarts from the least violating went to long detours
        # (a 31-joint Romeo problem of benches/robots.py: 1064 s instead of 23.1 s).
        positions = np.ascontiguousarray(z[n:]) if problem.n_positions else None
        return (core.score(z[:n], positions).violation > FEASIBILITY_TOLERANCE, core.objective(z))

    # SLSQP started far from the optimum can stop on a failed line search ("positive
    # directional derivative"). Restarting it from its own end point, rescaled to
    # feasibility, recovers (measured on random problems: BENCHMARKS.md). Stop when a pass
    # succeeds without improving.
    best = finish(start, start)
    iterations, messages, converged = 0, [], False
    point = start
    scaled_box = zip(box_low / units[tolerant], box_high / units[tolerant])
    free_bounds = [(None, None)] * (problem.n_free * problem.n_joints)
    bounds = [(floor / interval_unit, None)] * n + free_bounds + [(float(a), float(b)) for a, b in scaled_box]
    interrupted = False
    for _ in range(1 + options.restarts):
        try:
            solution = _one_pass(objective, point / units, bounds, constraint, options)
        except KeyboardInterrupt:
            # The point the pass reached, rescaled, where it ranks before the best so far.
            interrupted = True
            candidate = finish(to_variables(np.array(reached[0], dtype=float)), best)
            if rank(candidate) <= rank(best):
                best = candidate
            break
        iterations += int(solution.nit)
        messages.append(str(solution.message))
        candidate = finish(to_variables(solution.x), best)
        (worse_now, new), (worse_before, old) = rank(candidate), rank(best)
        improved = (worse_now, new) < (worse_before, old * (1 - 1e-13))
        if (worse_now, new) <= (worse_before, old):
            best = candidate
        converged = bool(solution.success)
        if converged and not improved:
            break
        point = best.copy()
        if not improved:
            # Stuck where it started (a naive start exactly at a point where the line search
            # fails at once). A fixed small nudge of the intervals, alternating in sign,
            # moves it off.
            point[:n] = best[:n] * (1 + 0.01 * (-1.0) ** np.arange(n))
    if interrupted:
        status, message = Status.INTERRUPTED, "SLSQP: interrupted (Ctrl-C); the best point reached"
    else:
        status, message = (Status.CONVERGED if converged else Status.STOPPED), f"SLSQP: {messages[-1]}"
    return Run(
        problem,
        best,
        method="sqp",
        status=status,
        message=message,
        nit=nit + iterations,
        nfev=nfev + evaluations,
        seed=seed,
        wall_time=time.perf_counter() - began,
        settings={"x0": start.tolist(), "passes": len(messages)},
    )


def load() -> None:
    """Imports SciPy's optimizer now rather than at the first SLSQP pass (`_one_pass`): a
    solve with a time limit loads it before its clock starts, or the first solve of a process
    would spend 0.3-0.5 s of its limit on the import (the paper's problem at e = 2 with
    `time_limit=0.1`: 475 ms, and the motion without free knots, in a fresh process)."""
    import scipy.optimize  # noqa: F401


def _one_pass(objective, x0: np.ndarray, bounds, constraint, options: SlsqpOptions):
    """One SLSQP pass in scaled variables, from `x0`."""
    # Imported on first use: scipy.optimize is 0.6-0.9 s of `import hstraj` otherwise, which
    # every command of the CLI (even `--help` and a refused file) and every worker process
    # of `solve_many` would pay, whether or not it runs SLSQP.
    from scipy.optimize import minimize

    with warnings.catch_warnings():
        # SLSQP may step outside the bounds by rounding; the floor of `solve_sqp` absorbs it.
        warnings.simplefilter("ignore", RuntimeWarning)
        return minimize(
            objective,
            x0,
            jac=True,
            method="SLSQP",
            bounds=bounds,
            constraints=[constraint],
            options={"maxiter": options.maxiter, "ftol": options.ftol},
        )
