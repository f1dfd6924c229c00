"""`hstraj.solve`, the dispatcher: one check of the options against the method's table
entry (`METHODS`), one pure choice for the default (`choose`), then the method's strategy
(`_strategies`, `_continuation`) or back end (`_hs`), and the position-limit guard every
result passes through. No rule of a method lives here but which keywords it takes."""

from __future__ import annotations

import dataclasses
from types import MappingProxyType
from typing import Any, Callable, Dict, FrozenSet, Iterable, Mapping, Optional, Sequence

from ._blas import one_blas_thread
from ._continuation import continuation
from ._core import HarmonyConfig
from ._errors import invalid, shown, wrong_type
from ._hs import harmony_search
from ._problem import Problem
from ._result import Result
from ._strategies import (
    auto_small,
    local,
    search_and_polish,
    search_from_the_paper_spline,
    solve_long_path,
    with_free_knots,
    within_position_limits,
)
from ._validate import as_flag, as_time_limit

#: The default ("auto"), measured (BENCHMARKS.md): up to `AUTO_HS_UP_TO` via-points, the
#: better of SLSQP from the naive start and a short Harmony Search
#: (`_strategies.AUTO_HS_ITERATIONS`) polished by SLSQP; beyond, the native method from the
#: naive start (`_strategies.solve_long_path`: the same optima as SLSQP to 3e-12 and IPOPT's
#: or below, 2-8x faster than SLSQP from 17 to 40 via-points and 5-6x faster than IPOPT from
#: 48 to 256). With free knots, or with Harmony Search settings given, "hybrid", whose polish
#: is SLSQP up to `_strategies.SLSQP_UP_TO` via-points and IPOPT beyond (SLSQP's QP grows
#: with the cube of the problem).
AUTO_HS_UP_TO = 16

#: The keywords of a Harmony Search: its settings (`HarmonyConfig.FIELDS`, the one list of
#: them), the settings object, the time limit and the progress bar.
SEARCH_KEYWORDS = frozenset(HarmonyConfig.FIELDS) | {"config", "time_limit", "progress"}


@dataclasses.dataclass(frozen=True)
class Plan:
    """What `solve` was asked for besides the problem and the method, checked: the Harmony
    Search settings (None for a method that takes none), the time limit, the progress bar,
    the local methods' start, and whether Harmony Search settings were given at all."""

    settings: Optional[HarmonyConfig]
    time_limit: Optional[float]
    progress: bool
    x0: Any
    wants_search: bool


def _auto(problem: Problem, plan: Plan) -> Result:
    chosen = choose(problem, plan.wants_search)
    if chosen == "long path":
        return solve_long_path(problem, problem.naive_start())
    if chosen == "portfolio":
        return auto_small(problem)
    return _hybrid(problem, plan)


def _hs(problem: Problem, plan: Plan) -> Result:
    assert plan.settings is not None
    if problem.n_free:
        return search_from_the_paper_spline(problem, plan.settings, plan.time_limit, plan.progress)
    return harmony_search(problem, plan.settings, time_limit=plan.time_limit, progress=plan.progress)


def _hybrid(problem: Problem, plan: Plan) -> Result:
    assert plan.settings is not None
    if not problem.n_free:
        return search_and_polish(problem, plan.settings, plan.time_limit, plan.progress)
    # Harmony Search chooses the start: its polished optimum of the paper's spline.
    try:
        start = search_and_polish(problem.with_free_knots(0), plan.settings, plan.time_limit, plan.progress)
    except KeyboardInterrupt as err:
        raise with_free_knots(err, problem, "hybrid") from None
    return continuation(problem, start, "hybrid")


@dataclasses.dataclass(frozen=True)
class Method:
    """A method of `solve`: the keywords it takes besides the problem (every other one is
    refused, in one check: `check_options`), what it runs, and whether its solves run
    without holding the GIL (Harmony Search alone: `solve_many` runs those on threads, the
    rest on processes)."""

    keywords: FrozenSet[str]
    run: Callable[[Problem, Plan], Result]
    gil_free: bool = False


#: Every method of `solve`, by name (read-only): what `solve`, the CLI and `solve_many`
#: check against.
METHODS: Mapping[str, Method] = MappingProxyType(
    {
        "auto": Method(SEARCH_KEYWORDS, _auto),
        "hs": Method(SEARCH_KEYWORDS, _hs, gil_free=True),
        "sqp": Method(frozenset({"x0"}), lambda problem, plan: local(problem, "sqp", plan.x0)),
        "ipopt": Method(frozenset({"x0"}), lambda problem, plan: local(problem, "ipopt", plan.x0)),
        "hybrid": Method(SEARCH_KEYWORDS, _hybrid),
    }
)


def check_method(method) -> None:
    """`method` is one of `METHODS`, else `InvalidArgumentError` naming it."""
    if not isinstance(method, str) or method not in METHODS:
        choices = ", ".join(map(repr, METHODS))
        raise invalid(f"method must be one of {choices}, got {shown(method)}", "method", value=method)


def check_options(method: str, given: Iterable[str]) -> None:
    """Every keyword in `given` applies to `method`, else `InvalidArgumentError` naming the
    first that does not and the methods that take it."""
    for name in given:
        if name not in METHODS[method].keywords:
            takers = ", ".join(repr(m) for m, spec in METHODS.items() if name in spec.keywords)
            raise invalid(
                f"{name} does not apply to method={shown(method)} (it is taken by {takers})", name, value=method
            )


def choose(problem: Problem, wants_search: bool) -> str:
    """The strategy the default ("auto") runs for `problem`: "hybrid" with free knots or
    with Harmony Search settings given (`wants_search`), else by the number of via-points
    (`AUTO_HS_UP_TO`) "portfolio" (`_strategies.auto_small`) or "long path"
    (`_strategies.solve_long_path`). Pure: it solves nothing."""
    if problem.n_free or wants_search:
        return "hybrid"
    return "long path" if problem.n_points > AUTO_HS_UP_TO else "portfolio"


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
    history_points: Optional[int] = None,
    time_limit: Optional[float] = None,
    progress: bool = False,
    x0=None,
) -> Result:
    """Plan the minimum-time (or time-jerk) motion of `problem`.

    method : "auto" (the default: the method that reaches the optimum for this problem's
        size, see `AUTO_HS_UP_TO`), "hs" (Harmony Search alone: the paper's method), "sqp"
        (SciPy's SLSQP), "ipopt" (IPOPT on the simultaneous formulation), or "hybrid"
        (Harmony Search, then a local solver). Without free knots "hybrid" polishes the
        search's best with SLSQP (IPOPT beyond `_strategies.SLSQP_UP_TO` via-points). With Harmony
        Search settings given and no method, "auto" is "hybrid" with those settings. With free knots, the local methods
        and "hybrid" start from a continuation in the number of free knots (IPOPT at every
        level, see `hstraj._continuation`): "hybrid" from Harmony Search's optimum of the
        spline without free knots, "sqp" and "ipopt" from their own; "sqp" then polishes
        with SLSQP. "hs" searches the free positions too, its memory filled with the
        motion of a search of the spline without free knots (a tenth of the iterations).
    config : a `HarmonyConfig` with the Harmony Search settings; the keywords below
        override its fields. Without it, the defaults of `HarmonyConfig()` apply.
    iterations, seed, hms, hmcr, par, par_final, bw, bw_final, variant, runs, constraints,
        penalty_weight, bounds, history_points : Harmony Search settings (see
        `HarmonyConfig`).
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
        history_points=history_points,
    )
    # Every path ends in the one position-limit guard (no method holds the limits between
    # knots on every problem: SLSQP can stall outside them).
    # One BLAS thread, so that the bits do not depend on where the solve runs (`_blas`).
    with one_blas_thread():
        return _solve_guarded(problem, method, config, given, time_limit, progress, x0)


def _solve_guarded(problem: Problem, method, config, given: Dict[str, Any], time_limit, progress, x0) -> Result:
    """`solve` within the BLAS limit: the method's result through the position-limit guard."""
    return within_position_limits(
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
    extra = {"config": config, "time_limit": time_limit, "progress": progress or None, "x0": x0}
    keywords = [*given, *(name for name, value in extra.items() if value is not None)]
    check_options(method, keywords)
    settings = None
    if "config" in METHODS[method].keywords:
        if config is None:
            settings = HarmonyConfig(**given)
        elif isinstance(config, HarmonyConfig):
            settings = config.replace(**given) if given else config
        else:
            raise wrong_type(f"config must be an hstraj.HarmonyConfig, got {type(config).__name__}", "config")
    wants_search = any(name in SEARCH_KEYWORDS for name in keywords)
    return METHODS[method].run(problem, Plan(settings, time_limit, bool(progress), x0, wants_search))
