"""`hstraj.solve`: Harmony Search (in Rust), SLSQP, IPOPT, or Harmony Search then a local
solver. Dispatches to the back ends (`_sqp`, `_ipopt`, `_continuation`); `Result` lives in
`_result`."""

from __future__ import annotations

import dataclasses
import time
from typing import Any, Dict, Optional, Sequence

from ._blas import one_blas_thread
from ._continuation import continuation, insert_knots, interrupted_as, longest
from ._core import HarmonyConfig, SearchRun
from ._errors import invalid, shown, wrong_type
from ._ipopt import solve_ipopt
from ._native import ipopt_or_native, solve_long_path
from ._problem import Problem
from ._result import Result, Status, best_of
from ._sqp import naive_start, solve_sqp
from ._validate import as_flag, as_time_limit

METHODS = ("auto", "hs", "sqp", "ipopt", "hybrid")

#: The default ("auto"), measured (BENCHMARKS.md): up to `AUTO_HS_UP_TO` via-points, the
#: better of SLSQP from the naive start and a short Harmony Search (`AUTO_HS_ITERATIONS`)
#: polished by SLSQP; beyond, the native method from the naive start
#: (`_native.solve_long_path`: the same optima as SLSQP to 3e-12 and IPOPT's or below, 2-8x
#: faster than SLSQP from 17 to 40 via-points and 5-6x faster than IPOPT from 48 to 256).
#: With free knots, "hybrid", whose polish is SLSQP up to `SLSQP_UP_TO` via-points and IPOPT
#: beyond (SLSQP's QP grows with the cube of the problem).
AUTO_HS_UP_TO, SLSQP_UP_TO, AUTO_HS_ITERATIONS = 16, 40, 10_000
#: The methods that take a start `x0`.
LOCAL_METHODS = ("sqp", "ipopt")

#: The keywords of `solve` that are Harmony Search settings (fields of `HarmonyConfig`).
HS_SETTINGS = (
    "iterations",
    "seed",
    "hms",
    "hmcr",
    "par",
    "par_final",
    "bw",
    "bw_final",
    "variant",
    "runs",
    "constraints",
    "penalty_weight",
    "bounds",
)


def check_method(method) -> None:
    """`method` is one of `METHODS`, else `InvalidArgumentError` naming it."""
    if method not in METHODS:
        choices = ", ".join(map(repr, METHODS))
        raise invalid(f"method must be one of {choices}, got {shown(method)}", "method", value=method)


def solve(
    problem: Problem,
    method: Optional[str] = None,
    *,
    config: Optional[HarmonyConfig] = None,
    iterations: Optional[int] = None,
    seed: Optional[int] = None,
    hms: Optional[int] = None,
    hmcr: Optional[float] = None,
    par: Optional[float] = None,
    par_final: Optional[float] = None,
    bw: Optional[float] = None,
    bw_final: Optional[float] = None,
    variant: Optional[str] = None,
    runs: Optional[int] = None,
    constraints: Optional[str] = None,
    penalty_weight: Optional[float] = None,
    bounds: Optional[Sequence[float]] = None,
    time_limit: Optional[float] = None,
    progress: bool = False,
    x0=None,
) -> Result:
    """Plan the minimum-time (or time-jerk) motion of `problem`.

    method : "auto" (the default: the method that reaches the optimum for this problem's
        size, see `AUTO_HS_UP_TO`), "hs" (Harmony Search alone: the paper's method), "sqp"
        (SciPy's SLSQP), "ipopt" (IPOPT on the simultaneous formulation), or "hybrid"
        (Harmony Search, then a local solver). Without free knots "hybrid" polishes the
        search's best with SLSQP (IPOPT beyond `SLSQP_UP_TO` via-points). With Harmony
        Search settings given and no method, "auto" is "hybrid" with those settings. With free knots, the local methods
        and "hybrid" start from a continuation in the number of free knots (IPOPT at every
        level, see `hstraj._continuation`): "hybrid" from Harmony Search's optimum of the
        spline without free knots, "sqp" and "ipopt" from their own; "sqp" then polishes
        with SLSQP. "hs" searches the free positions too, its memory filled with the
        motion of a search of the spline without free knots (a tenth of the iterations).
    config : a `HarmonyConfig` with the Harmony Search settings; the keywords below
        override its fields. Without it, the defaults of `HarmonyConfig()` apply.
    iterations, seed, hms, hmcr, par, par_final, bw, bw_final, variant, runs, constraints,
        penalty_weight, bounds : Harmony Search settings (see `HarmonyConfig`).
    time_limit : seconds; Harmony Search stops there with its best point so far
        (``status="time_limit"``). The SLSQP polish of "hybrid" runs after it.
    progress : show a tqdm progress bar of the search.
    x0 : the start of "sqp" and "ipopt": the intervals, or (with free knots) the intervals
        then the free positions (default: equal intervals scaled to feasibility, or the
        continuation with free knots).

    Options that do not apply to the method raise `InvalidArgumentError`: every Harmony
    Search setting, `config`, `time_limit` and `progress` for "sqp" and "ipopt"; `x0` for
    the others.

    Ctrl-C stops a search within milliseconds and raises `KeyboardInterrupt`, whose
    ``result`` attribute holds the best point found (``status="interrupted"``).

    numpy's and SciPy's BLAS run on one thread during a solve, so that its bits are the
    same in this process, on a worker of `solve_many` or on any thread (`hstraj._blas`).
    """
    if not isinstance(problem, Problem):
        raise wrong_type(f"problem must be an hstraj.Problem, got {type(problem).__name__}", "problem")
    given = dict(
        iterations=iterations,
        seed=seed,
        hms=hms,
        hmcr=hmcr,
        par=par,
        par_final=par_final,
        bw=bw,
        bw_final=bw_final,
        variant=variant,
        runs=runs,
        constraints=constraints,
        penalty_weight=penalty_weight,
        bounds=bounds,
    )
    # Every path ends in the one position-limit guard (no method holds the limits between
    # knots on every problem: SLSQP can stall outside them).
    # One BLAS thread, so that the bits do not depend on where the solve runs (`_blas`).
    with one_blas_thread():
        return _solve_guarded(problem, method, config, given, time_limit, progress, x0)


def _solve_guarded(problem: Problem, method, config, given: Dict[str, Any], time_limit, progress, x0) -> Result:
    """`solve` within the BLAS limit: the method's result through the position-limit guard."""
    return _within_position_limits(
        problem,
        _dispatch(
            problem,
            method,
            config=config,
            given=given,
            time_limit=time_limit,
            progress=progress,
            x0=x0,
        ),
    )


def _dispatch(problem: Problem, method, *, config, given: Dict[str, Any], time_limit, progress, x0) -> Result:
    """The result of the method asked for (or chosen, for "auto"), before the guard."""
    if method is None:
        method = "auto"
    check_method(method)
    time_limit = as_time_limit(time_limit)
    progress = as_flag("progress", progress)
    given = {name: value for name, value in given.items() if value is not None}
    wants_search = bool(given) or config is not None or time_limit is not None or bool(progress)
    if method == "auto":
        if x0 is not None:
            raise invalid("x0 is the start of method='sqp' or 'ipopt'; method='auto' chooses its own", "x0")
        if problem.n_free or wants_search:
            method = "hybrid"
        elif problem.n_points > AUTO_HS_UP_TO:
            return solve_long_path(problem, naive_start(problem))
        else:
            return _auto_small(problem)
    if method in LOCAL_METHODS:
        extra = list(given) + [
            name
            for name, value in (("config", config), ("time_limit", time_limit), ("progress", progress or None))
            if value is not None
        ]
        if extra:
            raise invalid(
                f"{extra[0]} does not apply to method={shown(method)} "
                f"(it is a Harmony Search setting; {shown(method)} takes x0)",
                extra[0],
                value=method,
            )
        return _local(problem, method, x0)
    if x0 is not None:
        raise invalid(
            f"x0 is the start of method='sqp' or 'ipopt'; method={shown(method)} does not take one", "x0", value=method
        )
    if config is None:
        settings = HarmonyConfig(**given)
    elif isinstance(config, HarmonyConfig):
        settings = config.replace(**given) if given else config
    else:
        raise wrong_type(f"config must be an hstraj.HarmonyConfig, got {type(config).__name__}", "config")
    if method == "hybrid" and problem.n_free:
        # Harmony Search chooses the start: its polished optimum of the paper's spline.
        try:
            start = _search_and_polish(problem.with_free_knots(0), settings, time_limit, bool(progress))
        except KeyboardInterrupt as err:
            raise _with_free_knots(err, problem, "hybrid") from None
        return continuation(problem, start, "hybrid")
    if method == "hybrid":
        return _search_and_polish(problem, settings, time_limit, bool(progress))
    if problem.n_free:
        return _search_from_the_paper_spline(problem, settings, time_limit, bool(progress))
    return harmony_search(problem, settings, time_limit=time_limit, progress=bool(progress))


def _with_free_knots(err: KeyboardInterrupt, problem: Problem, method: str) -> KeyboardInterrupt:
    """A Ctrl-C during a search of the spline without free knots, as one of `problem`: its
    point with the free knots inserted on it (`err` itself when it carries no point)."""
    reached = getattr(err, "result", None)
    if reached is None:
        return err
    return interrupted_as(problem, reached, method, reached.nit, reached.nfev, reached.wall_time, reached.settings)


#: With free knots, Harmony Search first searches the spline without them for this share of
#: its iterations (and of its time limit).
FREE_KNOT_PRE_SEARCH = 0.1


def _search_from_the_paper_spline(problem: Problem, settings: HarmonyConfig, time_limit, progress: bool) -> Result:
    """Harmony Search with free knots, its memory filled with a motion of the paper's spline.

    From a random memory the search over shapes and free positions ended far above the
    spline without free knots (20.66 s against 8.53 s on the paper's problem with 4 free
    knots per interval): most random positions make slow motions. So a search of the spline
    without free knots comes first (`FREE_KNOT_PRE_SEARCH` of the iterations); its motion,
    with the free knots inserted on it (the same motion, see `_continuation.insert_knots`),
    fills the memory, and the pitch adjustments move the knots from there (e = 1, 2, 4 on
    the paper's problem: 8.126, 8.310, 8.526 s; BENCHMARKS.md). The result is never slower
    than the pre-search's motion."""
    began = time.perf_counter()
    base_problem = problem.with_free_knots(0)
    iterations = max(1, int(settings.iterations * FREE_KNOT_PRE_SEARCH))
    try:
        base = harmony_search(
            base_problem,
            settings.replace(iterations=iterations),
            time_limit=None if time_limit is None else time_limit * FREE_KNOT_PRE_SEARCH,
        )
    except KeyboardInterrupt as err:
        raise _with_free_knots(err, problem, "hs") from None
    start = insert_knots(base, problem, longest)
    remaining = None if time_limit is None else max(time_limit - (time.perf_counter() - began), 1e-3)
    result = harmony_search(
        problem, settings, time_limit=remaining, progress=progress, starts=start[None, :], fill_memory=True
    )
    # The search's variables are interval ratios within `bounds`: a start whose intervals
    # differ by more (at 1000 free knots per interval the extra knots' intervals are 390
    # times the others) is clamped into them, a much slower motion (466.9 s from a 9.618 s
    # start on the paper's problem). The start itself is the fallback, so that the result
    # is never slower than the pre-search's motion.
    inserted = Result(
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


def _within_position_limits(problem: Problem, result: Result) -> Result:
    """`result`, or, where it violates a position limit, the best (by `rank_key`: the least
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
    with two), where the fallbacks reach 9.374 s."""
    if problem.min_position is None or (result.feasible and result.status != Status.STOPPED):
        return result
    stopped_short = result.feasible

    def searched() -> Result:
        base = problem.with_free_knots(0)
        found = _search_and_polish(base, HarmonyConfig(), None, False)
        if not problem.n_free:
            return found
        inserted = insert_knots(found, problem, longest)
        return Result(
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
        if candidates[-1].feasible and (candidates[-1].success or not stopped_short):
            break
    best = best_of(candidates)
    if best is result:
        return result
    chosen = names[candidates.index(best) - 1]
    why = "stopped short" if stopped_short else "violated a position limit"
    return Result(
        problem,
        best.x,
        method=result.method,
        status=best.status,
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


def _search_and_polish(problem: Problem, settings: HarmonyConfig, time_limit, progress: bool) -> Result:
    """Harmony Search, then SLSQP (IPOPT beyond `SLSQP_UP_TO` via-points) from its best: the
    better point, with the local solver's verdict and both solvers' counts."""
    result = harmony_search(problem, settings, time_limit=time_limit, progress=progress)
    polish = solve_sqp if problem.n_points <= SLSQP_UP_TO else ipopt_or_native()
    polished = polish(problem, result.x, nit=result.nit, nfev=result.nfev, seed=result.seed)
    keep = best_of((polished, result))
    return Result(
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


def _auto_small(problem: Problem) -> Result:
    """The better of SLSQP from the naive start and a short Harmony Search polished by
    SLSQP (the search guards against the naive start's basin being a local optimum)."""
    began = time.perf_counter()
    direct = solve_sqp(problem)
    searched = harmony_search(problem, HarmonyConfig(iterations=AUTO_HS_ITERATIONS))
    polished = solve_sqp(problem, searched.x, nit=searched.nit, nfev=searched.nfev, seed=searched.seed)
    best = best_of((direct, polished))
    return Result(
        problem,
        best.x,
        method="auto",
        status=best.status,
        message=best.message,
        nit=direct.nit + polished.nit,
        nfev=direct.nfev + polished.nfev,
        history=searched.history,
        history_iterations=searched.history_iterations,
        seed=searched.seed,
        wall_time=time.perf_counter() - began,
        settings={"strategy": "best of SLSQP (naive start) and Harmony Search then SLSQP", **searched.settings},
    )


def _local(problem: Problem, method: str, x0) -> Result:
    """SLSQP or IPOPT from `x0`, or from the default start."""
    local = solve_sqp if method == "sqp" else solve_ipopt
    if x0 is not None:
        return local(problem, x0)
    if not problem.n_free:
        return local(problem, naive_start(problem))
    base = problem.with_free_knots(0)
    # IPOPT's own continuation for method="ipopt"; the default's (native) for SLSQP's start.
    start = continuation(problem, local(base, naive_start(base)), method, "ipopt" if method == "ipopt" else "native")
    if method == "ipopt":
        return start
    polished = solve_sqp(problem, start.x, nit=start.nit, nfev=start.nfev, polish=True)
    keep = best_of((polished, start))
    return Result(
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


def _run_result(problem: Problem, run: SearchRun, settings: dict, wall_time: float) -> Result:
    return Result(
        problem,
        problem.variables(run.intervals, run.free_positions),
        method="hs",
        status=Status(run.status),
        nit=run.iterations,
        nfev=run.evaluations,
        history=run.history,
        history_iterations=run.history_iterations,
        seed=run.seed,
        wall_time=wall_time,
        settings={**settings, "seed": run.seed},
    )


def harmony_search(
    problem: Problem,
    config: HarmonyConfig,
    *,
    time_limit=None,
    progress: bool = False,
    starts=None,
    fill_memory: bool = False,
) -> Result:
    """Harmony Search runs of `config` on `problem`, the best of them as a `Result`; `starts`
    (decision vectors, one per row) are put in every run's memory (in turn in every member
    of it with `fill_memory`)."""
    bar = None
    callback = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=config.iterations * config.runs, unit="it", unit_scale=True, desc="hstraj")

        def callback(done: int) -> None:
            bar.update(done - bar.n)

    start = time.perf_counter()
    try:
        raw_runs = problem._core.harmony_search(
            config, time_limit=time_limit, progress=callback, starts=starts, fill_memory=fill_memory
        )
        if bar is not None:
            bar.update(bar.total - bar.n)  # the last poll comes before the end of the run
    finally:
        if bar is not None:
            bar.close()
    wall_time = time.perf_counter() - start
    recorded = config.to_dict()
    if time_limit is not None:
        recorded["time_limit"] = time_limit
    results = [_run_result(problem, run, recorded, wall_time) for run in raw_runs]
    # Feasibility first, then objective, as the core ranks them.
    best = best_of(results)
    if len(results) > 1:
        best = Result(
            problem,
            best.x,
            method="hs",
            status=best.status,
            nit=sum(r.nit for r in results),
            nfev=sum(r.nfev for r in results),
            history=best.history,
            history_iterations=best.history_iterations,
            seed=best.seed,
            wall_time=wall_time,
            runs=tuple(results),
            settings=recorded,
        )
    if best.status == Status.INTERRUPTED:
        interrupted = KeyboardInterrupt("hstraj.solve interrupted; the best point so far is in .result")
        interrupted.result = best  # type: ignore[attr-defined]
        raise interrupted
    return best
