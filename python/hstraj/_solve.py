"""`hstraj.solve`, the dispatcher: one check of the options against the method's table
entry (`METHODS`: each method's frozen options type says which keywords it takes), one pure
choice for the default (`choose`), then the method's strategy (`_strategies`,
`_continuation`) or back end (`_hs`), the position-limit guard every run passes through, and
the one `Result.from_run`. A Ctrl-C comes back from them as an interrupted run; `solve`
alone raises `KeyboardInterrupt` for it. No rule of a method lives here."""

from __future__ import annotations

import dataclasses
from types import MappingProxyType
from typing import Any, Callable, ClassVar, Dict, FrozenSet, Iterable, Mapping, Optional, Sequence, Type, Union

from . import _budget, _sqp
from ._blas import one_blas_thread
from ._continuation import continuation
from ._core import HarmonyConfig
from ._errors import invalid, shown, wrong_type
from ._hs import SearchOptions, harmony_search
from ._problem import Problem
from ._result import Result
from ._run import LocalOptions, Run
from ._strategies import (
    PORTFOLIO_UP_TO,
    also_from,
    auto_small,
    exact_then_within_tolerances,
    local,
    search_and_polish,
    search_from_the_paper_spline,
    solve_long_path,
    with_free_knots,
    within_position_limits,
)
from ._validate import as_flag, as_time_limit

#: The default ("auto"), measured (BENCHMARKS.md): up to `AUTO_HS_UP_TO` via-points, the
#: better of the local solve from the naive start and a short Harmony Search
#: (`_strategies.AUTO_HS_ITERATIONS`) polished by it (`_strategies.auto_small`; the local
#: solve is SLSQP up to `_strategies.SLSQP_UP_TO` via-points, the native long-path solve
#: beyond, `_strategies.local_solve`); beyond, the native method from the naive start
#: alone (`_strategies.solve_long_path`: the same optima as SLSQP to 3e-12 and IPOPT's or
#: below, 2-8x faster than SLSQP from 17 to 40 via-points and 5-6x faster than IPOPT from
#: 48 to 256). With Harmony Search settings given, "hybrid", whose polish is the same local
#: solve. With free knots, the continuation from this default's solve of the spline
#: without them (`_free_knots`).
AUTO_HS_UP_TO = PORTFOLIO_UP_TO

#: The keywords of a Harmony Search (`SearchOptions.KEYWORDS`): the CLI's problem files
#: take them as keys.
SEARCH_KEYWORDS = SearchOptions.KEYWORDS


@dataclasses.dataclass(frozen=True)
class DefaultOptions(SearchOptions):
    """The default's options: a Harmony Search's (its strategies may run one; `given` says
    whether any was given), and `x0`, a start it solves from too (`_strategies.also_from`)."""

    x0: Any = None

    KEYWORDS: ClassVar[FrozenSet[str]] = SearchOptions.KEYWORDS | {"x0"}

    @classmethod
    def from_keywords(cls, given: Mapping[str, Any]) -> "DefaultOptions":
        search = SearchOptions.from_keywords({name: value for name, value in given.items() if name != "x0"})
        return cls(search.settings, search.time_limit, search.progress, search.given, given.get("x0"))


Options = Union[SearchOptions, LocalOptions]


def _auto(problem: Problem, options: DefaultOptions) -> Run:
    if options.x0 is None:
        return _auto_alone(problem, options)
    start = problem.decision_vector(options.x0)
    return also_from(problem, _auto_alone(problem, options), start)


def _auto_alone(problem: Problem, options: SearchOptions) -> Run:
    chosen = choose(problem, options.given)
    if chosen == "tolerances":
        return exact_then_within_tolerances(problem, lambda exact: _auto_alone(exact, options))
    if chosen == "long path":
        return solve_long_path(problem, problem.naive_start())
    if chosen == "portfolio":
        return auto_small(problem)
    if chosen == "free knots":
        return _free_knots(problem, options)
    return _hybrid(problem, options)


def _free_knots(problem: Problem, options: SearchOptions) -> Run:
    """The default with free knots: the continuation from the default's own solve of the
    spline without free knots, not from "hybrid"'s 200,000-iteration search. At rest the two
    bases ended at the same optima of every benchmark problem (the paper's at e = 1 to 4 and
    the 18 random ones, to 4.5e-14; the paper's with position limits 1, 2 and 5 degrees
    outside the via-points at e = 1 and 2, to the microsecond), and on the paper's spline
    "hybrid" took 87 ms, the default 18 ms (BENCHMARKS.md, "Session 16"). In motion Harmony
    Search has no closed-form time scaling (a candidate costs about 12 times as much), and
    the search took 0.9-4.8 s where the default without free knots took 0.06-0.24 s, to the
    same optimum of that spline or a shorter one. The continuations from the two ended at
    the same motions to 4e-10 on nine of those ten, shorter on one; on twelve more the chain
    from this base was shorter on six and longer on two (0.30% at most; BENCHMARKS.md, "The
    free-knot default in motion" and "Random starts beyond two free knots")."""
    return _continued(problem, _auto_alone(problem.with_free_knots(0), options))


def _hs(problem: Problem, options: SearchOptions) -> Run:
    if problem.n_free:
        return search_from_the_paper_spline(problem, options.settings, options.time_limit, options.progress)
    return harmony_search(problem, options.settings, time_limit=options.time_limit, progress=options.progress)


def _hybrid(problem: Problem, options: SearchOptions) -> Run:
    searched = search_and_polish(
        problem.with_free_knots(0) if problem.n_free else problem,
        options.settings,
        options.time_limit,
        options.progress,
    )
    if not problem.n_free:
        return searched
    # Harmony Search chose the start: its polished optimum of the paper's spline.
    return _continued(problem, searched)


def _continued(problem: Problem, base: Run) -> Run:
    """The free-knot `problem` continued from `base`, a run of its spline without free knots
    (interrupted, `base` itself with the free knots inserted), as "hybrid"."""
    if base.interrupted:
        return with_free_knots(base, problem, "hybrid")
    return continuation(problem, base, "hybrid")


@dataclasses.dataclass(frozen=True)
class Method:
    """A method of `solve`: its frozen options type (whose `KEYWORDS` are the keywords it
    takes besides the problem; every other one is refused, in one check: `check_options`),
    what it runs, whether its solves run without holding the GIL (Harmony Search alone:
    `solve_many` runs those on threads, the rest on processes), and whether its time limit
    is the whole solve's deadline (`_budget`: the composite strategies, whose stages share
    it) rather than one search's."""

    options: Union[Type[SearchOptions], Type[DefaultOptions], Type[LocalOptions]]
    run: Callable[[Problem, Any], Run]
    gil_free: bool = False
    whole_solve_time_limit: bool = False

    @property
    def keywords(self) -> FrozenSet[str]:
        return self.options.KEYWORDS


#: Every method of `solve`, by name (read-only): what `solve`, the CLI and `solve_many`
#: check against.
METHODS: Mapping[str, Method] = MappingProxyType(
    {
        "auto": Method(DefaultOptions, _auto, whole_solve_time_limit=True),
        "hs": Method(SearchOptions, _hs, gil_free=True),
        "sqp": Method(LocalOptions, lambda problem, options: local(problem, "sqp", options.x0)),
        "ipopt": Method(LocalOptions, lambda problem, options: local(problem, "ipopt", options.x0)),
        "hybrid": Method(SearchOptions, _hybrid, whole_solve_time_limit=True),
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
    """The strategy the default ("auto") runs for `problem`: with via tolerances (and no
    Harmony Search settings given) "tolerances" (`_strategies.exact_then_within_tolerances`:
    this choice for the problem with exact passage, then local solves within the
    tolerances); "hybrid" with Harmony Search settings given (`wants_search`); with free
    knots "free knots" (`_free_knots`: this choice for the problem without them, then the
    continuation); else by the number of via-points (`AUTO_HS_UP_TO`) "portfolio"
    (`_strategies.auto_small`) or "long path" (`_strategies.solve_long_path`). Pure: it
    solves nothing."""
    if problem.tolerant_entries.size and not wants_search:
        return "tolerances"
    if wants_search:
        return "hybrid"
    if problem.n_free:
        return "free knots"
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
        size, see `AUTO_HS_UP_TO`), "hs" (Harmony Search alone: the paper's method),
        "sqp" (SciPy's SLSQP), "ipopt" (IPOPT on the simultaneous formulation), or
        "hybrid" (Harmony Search, then a local solver). Without free knots "hybrid"
        polishes the search's best with SLSQP (the native long-path solve beyond
        `_strategies.SLSQP_UP_TO` via-points). With Harmony Search settings given and no
        method, "auto" is "hybrid" with those settings. With free knots, "auto", the
        local methods and "hybrid" start from a continuation in the number of free knots
        (see `hstraj._continuation`): "auto" from its own optimum of the spline without
        free knots, "hybrid" from Harmony Search's, "sqp" and "ipopt" from theirs; "sqp"
        then polishes with SLSQP. "hs" searches the free positions too, its memory
        filled with the motion of a search of the spline without free knots (a tenth of
        the iterations).
    config : a `HarmonyConfig` with the Harmony Search settings; the keywords below
        override its fields. Without it, the defaults of `HarmonyConfig()` apply.
    iterations, seed, hms, hmcr, par, par_final, bw, bw_final, variant, runs, constraints,
        penalty_weight, bounds, history_points : Harmony Search settings (see
        `HarmonyConfig`).
    time_limit : seconds for the whole solve. "hs" stops there with its best point so far
        (``status="time_limit"``); "auto" and "hybrid" share it among every stage they run
        (Harmony Search, the native method's and IPOPT's solves, the levels of a free-knot
        continuation, each given the time left) and return the best motion found by then,
        ``status="time_limit"`` where the continuation was cut short. SLSQP's polishes,
        milliseconds each, run to their end once started; the clock starts once SciPy's
        optimizer is loaded (0.3-0.5 s, the first time in a process). A time limit alone does
        not make "auto" search: it keeps its own strategy within the limit.
    progress : show a tqdm progress bar of the search.
    x0 : the start of "sqp" and "ipopt": the intervals, or the intervals then the positions
        (free knots', tolerant via-points'; default: equal intervals scaled to feasibility,
        or the continuation with free knots). For "auto", a start it also solves from (its
        result is never worse than it): the rest of a motion being re-planned
        (`Trajectory.remainder`), say.

    Options that do not apply to the method raise `InvalidArgumentError`: every Harmony
    Search setting, `config`, `time_limit` and `progress` for "sqp" and "ipopt"; `x0` for
    "hs" and "hybrid".

    Ctrl-C stops a search within milliseconds (an IPOPT or native solve at its next
    iteration) and raises `KeyboardInterrupt`, whose ``result`` attribute holds the best
    point found (``status="interrupted"``), whatever the method.

    numpy's and SciPy's BLAS run on one thread during a solve, so that its bits are the
    same in this process, on a worker of `solve_many` or on any thread (`hstraj._blas`).
    """
    if not isinstance(problem, Problem):
        raise wrong_type(f"problem must be an hstraj.Problem, got {type(problem).__name__}", "problem")
    given: Dict[str, Any] = dict(
        config=config,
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
        time_limit=time_limit,
        progress=progress,
        x0=x0,
    )
    # One BLAS thread, so that the bits do not depend on where the solve runs (`_blas`).
    with one_blas_thread():
        method, options = _options(method, given)
        chosen = METHODS[method]
        deadline = getattr(options, "time_limit", None) if chosen.whole_solve_time_limit else None
        if deadline is not None:
            _sqp.load()
        with _budget.deadline(deadline):
            # Every path ends in the one position-limit guard (no method holds the limits
            # between knots on every problem: SLSQP can stall outside them).
            result = Result.from_run(within_position_limits(problem, chosen.run(problem, options)))
    if result.interrupted:
        interrupted = KeyboardInterrupt("hstraj.solve interrupted; the best motion so far is in .result")
        interrupted.result = result  # type: ignore[attr-defined]
        raise interrupted
    return result


def _options(method, given: Dict[str, Any]) -> "tuple[str, Options]":
    """The method asked for ("auto" for None), and its options made from the keywords
    `given` (those not None; a progress bar only where asked for), each checked."""
    if method is None:
        method = "auto"
    check_method(method)
    given["time_limit"] = as_time_limit(given["time_limit"])
    given["progress"] = as_flag("progress", given["progress"]) or None
    given = {name: value for name, value in given.items() if value is not None}
    check_options(method, given)
    return method, METHODS[method].options.from_keywords(given)
