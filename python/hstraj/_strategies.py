"""The strategies of `solve`: compositions of the back ends (`_hs`, `_sqp`, `_ipopt`,
`_native`) and of the free-knot continuation (`_continuation`): the default's portfolio for
small problems, the long-path solve, Harmony Search then a local polish, a local method with
its default start, Harmony Search over free positions, and the position-limit guard every
result passes through. Each returns a `Run`; a back end's interrupted run (Ctrl-C) ends the
strategy, which returns the best point so far as interrupted (`stop_here`)."""

from __future__ import annotations

import dataclasses
import time
from typing import Callable

from . import _budget, _ipopt
from ._continuation import continuation, cut_short_as, insert_knots, polished, solve_level
from ._core import LONG_PATH_THETA_MAX_FACTOR, LONG_PATH_TOLERANCE, HarmonyConfig
from ._hs import InBackground, harmony_search
from ._ipopt import solve_ipopt
from ._native import NativeOptions, distinct_runs, solve_native
from ._problem import Problem
from ._run import Run, Status, best_of
from ._sqp import POLISH, solve_sqp

#: Up to `SLSQP_UP_TO` via-points the local solve without free knots (`local_solve`) is
#: SLSQP's, beyond it the native long-path solve (`solve_long_path`): the default's from the
#: naive start and the polish of a Harmony Search's point. SLSQP's QP grows with the cube of
#: the problem: from the same search points the long-path polish reached SLSQP's optima to
#: 3e-12 from 17 to 40 via-points and IPOPT's or below (by 2e-11 to 2e-10) from 48 to 256,
#: 1.1-6.8x faster than either (BENCHMARKS.md, "The hybrid's polish on long paths"). Session
#: 19 measured the default's portfolio (`auto_small`) both ways, side by side (BENCHMARKS.md
#: "Session 19"): on random walks of 6 to 16 via-points (6 joints, 4 each, medians of 5)
#: the native solve was 1.06-3.5x faster on all 12 from 10 to 16 via-points, at 8 twice as
#: slow on one of 4 (IPOPT's fallback after a search point it did not converge from), and
#: SLSQP 1.6x faster on the paper's problem; on 30 default solves of 10 to 16 via-points
#: (walks at rest and in motion, with position limits, with via tolerances; medians of 3)
#: faster on 28 (16 x 6 with tolerances 5.1 s -> 93 ms), slower on 2 with position limits
#: (10 x 6: 51 -> 139 ms, 54 -> 60 ms); the same optima to 3e-11 (its tolerance). The search
#: without free knots takes `AUTO_HS_ITERATIONS`; it runs up to `PORTFOLIO_UP_TO` via-points
#: (`_solve.AUTO_HS_UP_TO`).
SLSQP_UP_TO, PORTFOLIO_UP_TO, AUTO_HS_ITERATIONS = 9, 16, 10_000


def stop_here(runs, **replaced) -> Run:
    """The best of `runs` (`best_of`) as an interrupted run, with the fields `replaced`: what
    a strategy returns when one of its back ends' runs was interrupted."""
    return dataclasses.replace(best_of(runs), status=Status.INTERRUPTED, **replaced)


def ipopt_or_native():
    """IPOPT (`solve_ipopt`), or where casadi cannot be imported `solve_native`, which needs
    nothing but the core."""
    return _ipopt.solve_ipopt if _ipopt.available() else solve_native


#: The default's local solve without free knots beyond `_solve.AUTO_HS_UP_TO` via-points:
#: the native method in scaled variables (raw ones, from the naive start, reach the
#: iteration cap at 256 via-points), with the core's long-path options (its tolerance and
#: filter bound, `native::long_path_options`, which says why).
LONG_PATH_OPTIONS = NativeOptions(
    variables=("scaled",), tolerance=LONG_PATH_TOLERANCE, theta_max_factor=LONG_PATH_THETA_MAX_FACTOR
)


def solve_long_path(problem: Problem, x0) -> Run:
    """The native method from `x0` in scaled variables with `LONG_PATH_OPTIONS`; where it
    does not converge, also IPOPT (where casadi can be imported) or the native method in
    both variable sets, and the better end point."""
    began = time.perf_counter()
    z = problem.decision_vector(x0)
    ((result, converged),) = distinct_runs(problem, [z], LONG_PATH_OPTIONS)
    if not converged and not result.interrupted:
        fallback = ipopt_or_native()(problem, z)
        fallback = dataclasses.replace(fallback, nit=fallback.nit + result.nit)
        result = stop_here((result, fallback)) if fallback.interrupted else best_of((result, fallback))
    return dataclasses.replace(result, wall_time=time.perf_counter() - began)


def solved_by_slsqp(problem: Problem) -> bool:
    """Whether `local_solve` runs SLSQP on `problem` (up to `SLSQP_UP_TO` via-points) rather
    than the native long-path solve."""
    return problem.n_points <= SLSQP_UP_TO


def local_solve(problem: Problem, x0=None, *, nit: int = 0, nfev: int = 0, seed=None) -> Run:
    """The local solve without free knots from `x0` (the naive start where None): SLSQP up
    to `SLSQP_UP_TO` via-points, the native long-path solve beyond; `nit` and `nfev` added
    to its own, `seed` kept."""
    if solved_by_slsqp(problem):
        return solve_sqp(problem, x0, nit=nit, nfev=nfev, seed=seed)
    solved = solve_long_path(problem, problem.naive_start() if x0 is None else x0)
    return dataclasses.replace(solved, nit=solved.nit + nit, nfev=solved.nfev + nfev, seed=seed)


def local_solver_name(problem: Problem) -> str:
    """The local solver `local_solve` runs on `problem`, as `auto_small`'s strategy names it."""
    return "SLSQP" if solved_by_slsqp(problem) else "the native long-path solve"


def with_free_knots(reached: Run, problem: Problem, method: str) -> Run:
    """An interrupted search of the spline without free knots as a run of `problem`: its
    point with the free knots inserted on it."""
    return cut_short_as(problem, reached, method, reached.nit, reached.nfev, reached.wall_time, reached.settings)


#: With free knots, Harmony Search first searches the spline without them for this share of
#: its iterations (and of its time limit).
FREE_KNOT_PRE_SEARCH = 0.1


def search_from_the_paper_spline(problem: Problem, settings: HarmonyConfig, time_limit, progress: bool) -> Run:
    """Harmony Search with free knots, its memory filled with a motion of the paper's spline.

    From a random memory the search over shapes and free positions ended far above the
    spline without free knots (20.66 s against 8.53 s on the paper's problem with 4 free
    knots per interval): most random positions make slow motions. So a search of the spline
    without free knots comes first (`FREE_KNOT_PRE_SEARCH` of the iterations); its motion,
    with the free knots inserted on it (the same motion, see `_continuation.insert_knots`),
    fills the memory, and the pitch adjustments move the knots from there (e = 1, 2, 4 on
    the paper's problem: 8.126, 8.310, 8.526 s; BENCHMARKS.md). The result is never slower
    than the pre-search's motion."""
    # The settings and sizes of the search with free knots are refused before the pre-search,
    # not after it (`runs` = 100,000 at 1000 free knots per interval cost 13.5 s first).
    problem._core.check_harmony_search(settings)
    began = time.perf_counter()
    base_problem = problem.with_free_knots(0)
    iterations = max(1, int(settings.iterations * FREE_KNOT_PRE_SEARCH))
    base = harmony_search(
        base_problem,
        settings.replace(iterations=iterations),
        time_limit=None if time_limit is None else time_limit * FREE_KNOT_PRE_SEARCH,
    )
    if base.interrupted:
        return with_free_knots(base, problem, "hs")
    start = insert_knots(base, problem)
    remaining = None if time_limit is None else max(time_limit - (time.perf_counter() - began), 1e-3)
    result = harmony_search(
        problem, settings, time_limit=remaining, progress=progress, starts=start[None, :], fill_memory=True
    )
    # The search's variables are interval ratios within `bounds`: a start whose intervals
    # differ by more (at 1000 free knots per interval the extra knots' intervals are 390
    # times the others) is clamped into them, a much slower motion (466.9 s from a 9.618 s
    # start on the paper's problem). The start itself is the fallback, so that the result
    # is never slower than the pre-search's motion.
    inserted = Run(
        problem,
        start,
        method="hs",
        status=result.status,
        message=f"{result.message}; no motion it found was faster than its start (the pre-search's, "
        "with the free knots inserted on it), which is returned",
        history=result.history,
        history_iterations=result.history_iterations,
        seed=result.seed,
        settings=result.settings,
    )
    return dataclasses.replace(
        best_of((result, inserted)),
        nit=base.nit + result.nit,
        nfev=base.nfev + result.nfev,
        wall_time=time.perf_counter() - began,
        settings={
            **result.settings,
            "start": f"Harmony Search of the spline without free knots, {base.nit} iterations",
        },
    )


def within_position_limits(problem: Problem, result: Run) -> Run:
    """`result`, or, where it violates a position limit, the best (by `Evaluation.rank_key`: the least
    violating first) of it and of fallbacks tried in turn until one is feasible: SLSQP from
    it, SLSQP from the naive start, and Harmony Search (which ranks by violation first) then
    SLSQP. SLSQP can stall outside position limits
    ("Singular matrix E in LSQ subproblem" or "Inequality constraints incompatible", seen on
    a 7-joint Franka Panda problem where Harmony Search then SLSQP finds a feasible 9.374 s
    motion). With free knots the search is of the spline without them, its motion with the
    free knots inserted on it (the same motion). Limits of velocity, acceleration and jerk
    need no guard: the exact time scaling makes every result feasible for them.

    A feasible result where SLSQP stopped short ("Singular matrix E" again) gets the same
    fallbacks, until one converges: on the Panda problem SLSQP from the search's point
    stalled at a feasible 7162 s motion with one BLAS thread (and at an infeasible 15.09 s
    with two), where the fallbacks reach 9.374 s. Not a feasible result of the native
    free-knot continuation, though, stopped or not: its last level's portfolio ended with the
    native method again from its best point (`_continuation.polished`), and of 24 free-knot
    problems with position limits (BENCHMARKS.md, "Session 17") the fallbacks ran on one,
    2 x 8 at e = 2, for 17.6 s of its 24.5 s and 2.3e-7 of its total time. An interrupted run
    passes untouched, and an interrupted fallback ends the fallbacks (the best point so far,
    interrupted)."""
    polished = result.settings.get("local_solver") == "native"
    if (
        problem.min_position is None
        or result.interrupted
        or (result.feasible and (result.status != Status.STOPPED or polished))
    ):
        return result
    stopped_short = result.feasible

    def searched() -> Run:
        base = problem.with_free_knots(0)
        found = search_and_polish(base, HarmonyConfig(), None, False)
        if not problem.n_free:
            return found
        inserted = insert_knots(found, problem)
        return Run(
            problem,
            inserted,
            method="hybrid",
            status=found.status,
            message=found.message,
            nit=found.nit,
            nfev=found.nfev,
            wall_time=found.wall_time,
        )

    fallbacks = (
        ("SLSQP from the result", lambda: solve_sqp(problem, result.x)),
        ("SLSQP from the naive start", lambda: solve_sqp(problem)),
        ("Harmony Search then SLSQP", searched),
    )
    candidates, names = [result], []
    for name, fallback in fallbacks:
        candidates.append(fallback())
        names.append(name)
        if candidates[-1].interrupted or (candidates[-1].feasible and (candidates[-1].success or not stopped_short)):
            break
    best = best_of(candidates)
    interrupted = candidates[-1].interrupted
    if best is result and not interrupted:
        return result
    chosen = "none" if best is result else names[candidates.index(best) - 1]
    why = "stopped short" if stopped_short else "violated a position limit"
    return Run(
        problem,
        best.x,
        method=result.method,
        status=Status.INTERRUPTED if interrupted else best.status,
        message=f"{best.message} ({chosen}, after {result.method} {why})",
        nit=sum(r.nit for r in candidates),
        nfev=sum(r.nfev for r in candidates),
        history=result.history,
        history_iterations=result.history_iterations,
        seed=result.seed,
        wall_time=sum(r.wall_time for r in candidates),
        runs=result.runs,
        settings={**result.settings, "position_limit_fallback": chosen},
    )


def search_and_polish(problem: Problem, settings: HarmonyConfig, time_limit, progress: bool) -> Run:
    """Harmony Search, then the local solve (`local_solve`: SLSQP, or the long-path solve
    beyond `SLSQP_UP_TO` via-points) from its best: the better point, with the local
    solver's verdict and both solvers' counts (``settings["sqp_iterations"]``: the polish's
    iterations, whichever solver made them)."""
    result = harmony_search(problem, settings, time_limit=time_limit, progress=progress)
    if result.interrupted:
        return result
    polished = local_solve(problem, result.x, nit=result.nit, nfev=result.nfev, seed=result.seed)
    keep = best_of((polished, result))
    return Run(
        problem,
        keep.x,
        method="hybrid",
        # The local solver's verdict: whether the polish converged, whichever point is kept.
        status=polished.status,
        message=polished.message,
        nit=polished.nit,
        nfev=polished.nfev,
        history=result.history,
        history_iterations=result.history_iterations,
        seed=result.seed,
        wall_time=result.wall_time + polished.wall_time,
        runs=result.runs,
        settings={**result.settings, "sqp_iterations": polished.nit - result.nit},
    )


def auto_small(problem: Problem) -> Run:
    """The better of the local solve (`local_solve`: SLSQP, or the native long-path solve
    beyond `SLSQP_UP_TO` via-points) from the naive start and a short Harmony Search
    polished by it (the search guards against the naive start's basin being a local
    optimum). The search runs on a thread of its own beside the first local solve (the core
    releases the GIL; SLSQP holds it): on the paper's problem 2.1 of the 6.9 ms in turn."""
    began = time.perf_counter()
    # The search's thread has no deadline of its own (`_budget`): its share is given here.
    limit = _budget.stage_limit()
    search = InBackground(
        lambda: harmony_search(problem, HarmonyConfig(iterations=AUTO_HS_ITERATIONS), time_limit=limit)
    )
    direct = local_solve(problem)
    if direct.interrupted:
        search.stop()
    searched = search.result()
    if direct.interrupted or searched.interrupted:
        return stop_here((direct, searched), method="auto", wall_time=time.perf_counter() - began)
    polished = local_solve(problem, searched.x, nit=searched.nit, nfev=searched.nfev, seed=searched.seed)
    if polished.interrupted:
        return stop_here((direct, searched, polished), method="auto", wall_time=time.perf_counter() - began)
    best = best_of((direct, polished))
    solver = local_solver_name(problem)
    return Run(
        problem,
        best.x,
        method="auto",
        message=best.message,
        nit=direct.nit + polished.nit,
        nfev=direct.nfev + polished.nfev,
        history=searched.history,
        history_iterations=searched.history_iterations,
        seed=searched.seed,
        wall_time=time.perf_counter() - began,
        status=best.status,
        settings={"strategy": f"best of {solver} (naive start) and Harmony Search then {solver}", **searched.settings},
    )


def local_solves(problem: Problem, starts) -> "list[Run]":
    """The default's local solves of `problem` from each of `starts`: with free knots a
    continuation level's (`_continuation.solve_level`: the native method, IPOPT where it does
    not converge; then `_continuation.polished`: the native method again from the best end
    point where that did not converge; from that end point IPOPT went back to its own
    optimum, 9.838998 against the native method's 9.830305, on the random problem
    `polished` names), else `local_solve` (SLSQP up to `SLSQP_UP_TO` via-points, the
    long-path solve beyond)."""
    if problem.n_free:
        return polished(problem, solve_level(problem, list(starts), "native"))
    return [local_solve(problem, z) for z in starts]


def also_from(problem: Problem, result: Run, start) -> Run:
    """The default's `result`, or where it ranks first the local solve from `start` (a
    caller's `x0`: the rest of a motion being re-planned, `Trajectory.remainder`) or `start`
    itself: one more start of the default's portfolio, so that its result is never worse
    than that start."""
    if result.interrupted:
        return result
    began = time.perf_counter()
    solved = local_solves(problem, [start])
    # The start itself, last (a solve's end point as good wins), with the verdict of the best
    # solve from it: a start no converged solve improves on is as good as that optimum.
    from_start = best_of(solved)
    given = Run(
        problem,
        start,
        method="auto",
        status=from_start.status,
        message=f"the start x0 ({from_start.message}, and no lower than x0)",
    )
    nit, nfev = result.nit + sum(r.nit for r in solved), result.nfev + sum(r.nfev for r in solved)
    wall_time = result.wall_time + time.perf_counter() - began
    if any(r.interrupted for r in solved):
        return stop_here((result, *solved, given), method=result.method, nit=nit, nfev=nfev, wall_time=wall_time)
    best = best_of((result, *solved, given))
    return dataclasses.replace(
        best,
        method=result.method,
        nit=nit,
        nfev=nfev,
        wall_time=wall_time,
        settings={**result.settings, "x0": "the default's own point" if best is result else "from x0"},
    )


def exact_then_within_tolerances(problem: Problem, solve_exact: Callable[[Problem], Run]) -> Run:
    """The default with via tolerances: the problem with exact passage solved by
    `solve_exact` (the default of that problem), then local solves of `problem` from its
    motion, which passes every via-point at its centre and so lies inside every box: SLSQP
    up to `SLSQP_UP_TO` via-points (the long-path solve beyond), with free knots a
    continuation level's solves (`_continuation.solve_level`: the native method, IPOPT where
    it does not converge). The best of them and that motion, so never slower than exact
    passage. Searching the tolerant problem from the start instead (its own continuation)
    took 1.2-2.4x the time of exact passage on the paper's problem with 4 free knots, for
    the same optima to 3e-9 (BENCHMARKS.md, "Via tolerances")."""
    began = time.perf_counter()
    exact = solve_exact(problem.with_via_tolerance(None))
    start = problem.variables(exact.intervals, exact.free_positions)
    kept = Run(
        problem,
        start,
        method="auto",
        status=exact.status,
        message=f"{exact.message}; the motion with exact passage (no local solve improved on it within the tolerances)",
        nit=exact.nit,
        nfev=exact.nfev,
        seed=exact.seed,
        wall_time=exact.wall_time,
        settings=exact.settings,
    )
    if exact.interrupted:
        return kept
    relaxed = local_solves(problem, [start])
    wall_time = time.perf_counter() - began
    nit, nfev = exact.nit + sum(r.nit for r in relaxed), exact.nfev + sum(r.nfev for r in relaxed)
    if any(r.interrupted for r in relaxed):
        return stop_here((*relaxed, kept), method="auto", nit=nit, nfev=nfev, wall_time=wall_time)
    best = best_of((*relaxed, kept))
    return Run(
        problem,
        best.x,
        method="auto",
        status=best.status,
        message=best.message,
        nit=nit,
        nfev=nfev,
        history=exact.history,
        history_iterations=exact.history_iterations,
        seed=exact.seed,
        wall_time=wall_time,
        settings={
            **exact.settings,
            "strategy": "exact passage first, then local solves within the via tolerances",
            "exact_total_time": exact.total_time,
        },
    )


def local(problem: Problem, method: str, x0) -> Run:
    """SLSQP or IPOPT from `x0`, or from the default start."""
    local = solve_sqp if method == "sqp" else solve_ipopt
    if x0 is not None:
        return local(problem, x0)
    if not problem.n_free:
        return local(problem, problem.naive_start())
    base = problem.with_free_knots(0)
    first = local(base, base.naive_start())
    if first.interrupted:
        return with_free_knots(first, problem, method)
    # IPOPT's own continuation for method="ipopt"; the default's (native) for SLSQP's start.
    start = continuation(problem, first, method, "ipopt" if method == "ipopt" else "native")
    if method == "ipopt" or start.interrupted:
        return start
    polished = solve_sqp(problem, start.x, nit=start.nit, nfev=start.nfev, options=POLISH)
    keep = best_of((polished, start))
    return Run(
        problem,
        keep.x,
        method=method,
        status=polished.status,
        message=polished.message,
        nit=polished.nit,
        nfev=polished.nfev,
        wall_time=start.wall_time + polished.wall_time,
        settings={**start.settings, "polish": "SLSQP"},
    )
