"""The default start of free-knot problems: continuation in the number of free knots.

A free-knot problem's landscape has many local optima close to each other, so where SLSQP
starts matters. Continuation starts it from the optimum of the problem with one free knot
fewer per via-interval: a knot inserted into a cubic spline at a time t, at the spline's own
position there, leaves the spline unchanged (the old spline satisfies every equation of the
new one, and the solution is unique), so the start is feasible and exactly as fast as that
optimum, and the local solver can only improve on it. Where the new knot goes matters (the
landscape has local optima 1e-4 apart), so each level is a small portfolio: the new knot in
the longest, the first or the last sub-interval of its via-interval, and the level's own
naive start; the best feasible end point seeds the next level. Measured on the paper's
problem (BENCHMARKS.md): each of the four starts wins at some level, and the chain reaches
every reference optimum for 1 to 4 free knots.
"""

from __future__ import annotations

import time
from typing import Any, List, Mapping, Sequence

import numpy as np

from . import _budget, _ipopt
from ._native import NativeOptions, native_runs, solve_native
from ._problem import Problem
from ._run import Run, Status, best_of
from ._sqp import solve_sqp


def insert_knots(result: Run, target: Problem, rule: str = "longest", exact: bool = False) -> np.ndarray:
    """A decision vector of `target` (the same via-points with more free knots in some
    via-intervals) describing the same motion as `result`: each new knot splits the
    sub-interval `rule` picks (one of `INSERTIONS`) of its via-interval at its middle, at
    the position of the motion there (`Problem.insert_knots`: the core's, `rust/knots.rs`,
    which owns the knot layout). Its intervals are differences of the knot times, within
    about 1e-12 of the exact halves `exact` gives (`knots::Intervals`): as the local solvers'
    starts these measured better (on 20 problems at rest with 3 and 4 free knots the exact
    starts ended longer on 9, by up to 2.3e-3 s, and shorter on 1; BENCHMARKS.md "Session
    18"), while the exact motion is the one `carried` keeps."""
    return result.problem._inserted(
        result.intervals, result.free_positions, target, rule, result.via_positions, exact=exact
    )


def levels(counts: Sequence[int]) -> List[List[int]]:
    """The free-knot counts of each continuation level: one knot more per via-interval a
    level, up to `counts`."""
    return [[min(level, e) for e in counts] for level in range(1, max(counts) + 1)]


#: Where each level's new knots go, one start each (`insert_knots`' rules): in the longest,
#: the first or the last sub-interval of their via-interval.
INSERTIONS = ("longest", "first", "last")


#: Random starts added at the last level, up to `RANDOM_UP_TO` free knots per interval: on
#: random problems with 1 and 2 the continuation and independent random starts each miss
#: the best known optimum on a few problems, rarely the same ones, so the portfolio takes
#: both; on the paper's problem with 3 and 4 they never won and cost 2.5 s (BENCHMARKS.md).
RANDOM_STARTS, RANDOM_UP_TO = 6, 2


def random_starts(problem: Problem, count: int, seed: int = 0) -> List[np.ndarray]:
    """`count` decision vectors: shapes uniform in [0.2, 1] scaled to feasibility, free
    positions uniform in each joint's via-point range; the same for the same seed."""
    rng = np.random.default_rng(seed)
    low, high = problem.waypoints.min(axis=0), problem.waypoints.max(axis=0)
    out = []
    for _ in range(count):
        free = rng.uniform(low, high, size=(problem.n_free, problem.n_joints))
        h = problem.start_intervals(rng.uniform(0.2, 1.0, problem.n_intervals), free)
        out.append(problem.variables(h, free))
    return out


def _feasible_fallback(level: Problem, insertions: Sequence[np.ndarray]) -> List[Run]:
    """Where no solve of a level ends within the position limits (both interior-point
    methods hold them between knots, on the core's certificates, and neither returns a
    worse point than a feasible start, so this is a safety net): SLSQP from each insertion
    start in turn until one ends feasible. The previous level's motion itself is every
    level's candidate anyway (`carried`, the exact insertion: the rounded insertion starts
    here were candidates too until session 19, the same motion to the knot times'
    rounding), so a level is never worse than the one before. (SciPy 1.13's SLSQP stopped
    on "Singular matrix E in LSQ subproblem" from the first start of the paper's problem
    with position limits, at an infeasible point; SciPy 1.16's did not.) Interrupted, the
    SLSQP run ends the list."""
    results: List[Run] = []
    for z in insertions:
        results.append(solve_sqp(level, z))
        if results[-1].feasible or results[-1].interrupted:
            break
    return results


def carried(level: Problem, z: np.ndarray) -> Run:
    """The previous level's motion with the new knots on it (`z`), as a run of `level`: a
    candidate of every level, so that no level ends worse than the one before (with the
    exact insertion, `insert_knots(..., exact=True)`: the knot times' rounding made the
    random 7 x 6 benchmark problem's optimum at e = 3, carried into e = 4, violate a limit by
    6.6e-7, and the level ended 1.9e-6 s longer than the one before)."""
    return Run(
        level,
        z,
        method="continuation",
        status=Status.STOPPED,
        message="the previous level's motion with the new knots on it (no local solver improved on it)",
    )


#: Relative difference in total time below which two motions are the same optimum to
#: rounding (solves that end there differ by a few units in the last place).
ROUNDING = 1e-12


def solved_unless_shorter(results: Sequence[Run], kept: Run) -> Run:
    """The best of a level's `results` and `kept` (the previous level's motion, carried),
    but a converged solve rather than `kept` where they are the same optimum to `ROUNDING`:
    a solve that converges back to the carried motion, one unit in the last place longer,
    is that optimum found again, and its status says so (on CPython 3.9 with SciPy 1.9 a
    3-joint problem with 3 free knots ended "stopped" on the carried motion, 4.178474247451587
    s, where three solves had converged at 4.178474247451588 s)."""
    best = best_of([*results, kept])
    converged = [r for r in results if r.success]
    if best is kept and converged:
        solved = best_of(converged)
        if solved.total_time <= kept.total_time * (1 + ROUNDING):
            return solved
    return best


#: Why a free-knot solve was cut short (`cut_short_as`), in its message.
CUT_SHORT = {Status.INTERRUPTED: "interrupted (Ctrl-C)", Status.TIME_LIMIT: "stopped at the time limit"}


def cut_short_as(
    problem: Problem,
    point: Run,
    method: str,
    nit: int,
    nfev: int,
    wall_time: float,
    settings: Mapping[str, Any],
    status: Status = Status.INTERRUPTED,
) -> Run:
    """The run of a free-knot solve cut short at `point` (by a Ctrl-C, or by the time limit
    with `status` TIME_LIMIT), `point` a run of the same via-points with fewer free knots (or
    as many): a motion of `problem` itself, `point`'s motion with the missing knots inserted
    on it (the same motion, so as feasible and as long)."""
    same = tuple(point.problem.free_knots) == tuple(problem.free_knots)
    return Run(
        problem,
        point.x if same else insert_knots(point, problem),
        method=method,
        status=status,
        message=f"{CUT_SHORT[status]}: the best motion so far, with the free knots it lacked inserted on it",
        nit=nit,
        nfev=nfev,
        seed=point.seed,
        wall_time=wall_time,
        settings=settings,
    )


#: The local solvers of a level: "native" (the default: the core's interior-point method from
#: every start at once, in parallel on every core, each start in both of its variable sets,
#: `_native.NATIVE_VARIABLES`; then `COUNTED` from the starts it converged from in neither,
#: and IPOPT, where casadi can be imported, from those that still did not converge; and at
#: the last level `NATIVE_RANDOM_STARTS` more, native only, where that constant says; then
#: `polished`) or "ipopt" (IPOPT from every start: `method="ipopt"`). Measured side by side
#: (BENCHMARKS.md, "Native solver"): on the 22 benchmark problems without position limits
#: the native path reached the IPOPT path's optimum on all and beat it by 0.35% on one, in
#: 36.1 s in all against 41.5 s (faster on 16); with position limits, which it holds exactly
#: between knots, it found motions up to 49% shorter (the paper's problem, limits 2 degrees
#: outside the via-points, e = 1: 8.141 s against 15.540 s).
LOCAL_SOLVERS = ("native", "ipopt")


#: IPOPT's iterations per solve where it follows the native method (a tenth of them need
#: more than 150, and from such starts IPOPT converges in 42 to 569; measured on the 22
#: benchmark problems and the paper's with position limits, BENCHMARKS.md "IPOPT on the
#: core's formulation"). The solves that reached IPOPT's own cap of 1000 there never ended
#: better than the level's best, and were a quarter of the default's time on those problems.
FALLBACK_MAX_ITER = 600

#: The native method with each KKT factorization's inertia judged by count, not by each
#: pivot's sign (`kkt::InertiaTest`: the signs ask for a Hessian regularization wherever
#: the elimination order meets a pivot of the other sign, and on some problems a solve
#: then crawls to the iteration cap): from the starts the default's native solves did
#: not converge from, before IPOPT (where `counted_follows`). Measured on those starts
#: of 28 problems (the 22 benchmark problems and the paper's with position limits;
#: BENCHMARKS.md, "Session 16"): where it converged its best was IPOPT's to 1.6e-10 or
#: below (2 x 8 at e = 2: 8.780483686 against 8.780483712), and it spares IPOPT 846
#: of 846 iterations on one problem, 2,092 of 3,779 on another, 797 of 921 on a third;
#: where it does not converge IPOPT follows as before. With IPOPT's fallback's iteration
#: cap (`FALLBACK_MAX_ITER`, 600, against the native default's 150; a native iteration
#: costs about a tenth of IPOPT's: 0.8 against 7.8 ms on the paper's problem with limits
#: 2 degrees outside at e = 2, 503 variables, measured): on 46 free-knot problems (the
#: paper's at e = 1..4, its six position-limit cases, the 18 random ones with and
#: without limits; two rounds each, alternating; BENCHMARKS.md "Session 17")
#: 94.0 -> 67.6 s in all (2 x 8 at e = 2 5.6 -> 2.4 s, with limits 6.1 -> 1.6 s and
#: 1.5e-7 shorter; 4 x 6 at e = 2 6.3 -> 3.0 s and 1.8e-9 longer, 7.894279177 against
#: IPOPT's 7.894279163; 7 x 6 at e = 2 with limits 3.4e-10 longer); the other 43 the
#: same.
COUNTED = NativeOptions(inertia="count", max_iterations=FALLBACK_MAX_ITER)


def counted_follows(level: Problem) -> bool:
    """Whether `COUNTED` follows the level's unconverged native solves: at rest at every
    free-knot count, in motion up to `RANDOM_UP_TO` per interval. While its cap was 150 it
    was held to `RANDOM_UP_TO` everywhere (beyond, it improved on nothing and cost the
    paper's problem at e = 4 a quarter of a second). With the cap of 600, measured one run
    each, old and new (BENCHMARKS.md, "Session 18"): at rest, on the paper's problem and the 9
    random shapes at e = 3 and 4, 163.8 -> 87.2 s in all (IPOPT's fallback 149.6 -> 64.0 s;
    the paper's e = 4 1.39 -> 0.74 s, its one IPOPT solve spared), the same optimum on 17 and
    shorter on 3 (4 x 6 at e = 3 and 4 by 3.1e-4 and 3.4e-4 s, 6 x 8 at e = 4 by 1.0e-4 s);
    with position limits at e = 3 (the paper's 2 degrees outside, the 9 shapes 5% outside)
    the same on all 10 (to 2e-9 s); but in motion at e = 3 (the 9 shapes with random end
    states) longer on 2 of 9 (4 x 6 by 1.6%, 9.609593 -> 9.767489 s, where a start it
    converged from at a worse optimum no longer went on to IPOPT; 7 x 6 by 1.5e-4 s)."""
    return level.at_rest or max(level.free_knots) <= RANDOM_UP_TO


def solve_level(
    level: Problem,
    starts: List[np.ndarray],
    local: str,
    extra: Sequence[np.ndarray] = (),
    unfollowed: Sequence[np.ndarray] = (),
) -> List[Run]:
    """The level's local solves from `starts`: IPOPT from each, or the native method from
    all of them, the native method with the inertia judged by count (`COUNTED`, where
    `counted_follows`) from those it did not converge from, and IPOPT (where casadi can
    be imported) from those neither converged from; the native method from the
    `unfollowed` starts, whose results count as the first ones' but with nothing after
    them (`randoms_unfollowed`); and the native method from the `extra` starts, whose
    results count where they converged (nothing follows them either). All first native
    solves go to the core at once, so that its threads share them out (two calls left a
    core idle at the end of each). With IPOPT, `unfollowed` are solved as `starts`. An
    interrupted run ends the level: the runs so far, it among them; so does the solve's
    deadline (`_budget`): no stage starts after it, the native and IPOPT solves under way
    stop there with their points, and every point counts (an `extra` start's too, ranked as
    every result is: feasibility first)."""
    if local == "ipopt":
        return _ipopt_from_each(_ipopt.IpoptSolver(level), [*starts, *unfollowed])
    solved = native_runs(level, [*starts, *unfollowed, *extra])
    if any(r.interrupted for r, _ in solved) or _budget.passed():
        return [r for r, _ in solved]
    followed = len(starts) + len(unfollowed)
    mine, theirs = solved[: len(starts)], solved[followed:]
    unconverged = [z for z, (_, converged) in zip(starts, mine) if not converged]
    results = [r for r, _ in solved[:followed]]
    extras = [r for r, converged in theirs if converged]
    if unconverged and counted_follows(level):
        counted = native_runs(level, unconverged, COUNTED)
        results += [r for r, _ in counted]
        if any(r.interrupted for r, _ in counted):
            return results + extras
        unconverged = [z for z, (_, converged) in zip(unconverged, counted) if not converged]
    if unconverged and _ipopt.available() and not _budget.passed():
        fallback = _ipopt.IpoptSolver(level, FALLBACK_OPTIONS)
        results += _ipopt_from_each(fallback, unconverged)
    return results + extras


def own_starts_first(
    level: Problem,
    own: List[np.ndarray],
    randoms: List[np.ndarray],
    local: str,
    extra: Sequence[np.ndarray],
    unfollowed: Sequence[np.ndarray],
) -> List[Run]:
    """`solve_level` from the level's `own` starts (its naive start and the insertions) and
    its followed `randoms`, with the `extra` and `unfollowed` ones; within a deadline
    (`_budget`) the own starts first, then the random ones with the time left. One call would
    share the time among all of them, and a deadline then stops most solves half way; the own
    starts alone reach the paper's optima at e = 1 to 4 (BENCHMARKS.md, "Session 21")."""
    if _budget.remaining() is None:
        return solve_level(level, [*own, *randoms], local, extra, unfollowed)
    results = solve_level(level, own, local)
    if (randoms or extra or unfollowed) and not _budget.passed() and not any(r.interrupted for r in results):
        results += solve_level(level, randoms, local, extra, unfollowed)
    return results


def polished(level: Problem, runs: List[Run]) -> List[Run]:
    """`runs`, and where the best of them did not end normally (a native solve that stalled
    or reached its cap ranks first) the native method again from that end point, in both
    variable sets: a fresh barrier from there converges where the first path stopped (the
    paper's problem with 3 free knots: stalled at 7.670445224, converged from there at
    7.670445130; a random 3 x 5 tolerant problem in motion: at its cap at 9.830305, converged
    from there at 9.830305, where IPOPT from the start converged at 9.838998). Not once the
    solve's deadline has passed (`_budget`)."""
    best = best_of(runs)
    if best.success or best.interrupted or _budget.passed():
        return runs
    return [*runs, solve_native(level, best.x)]


def _ipopt_from_each(solver: "_ipopt.IpoptSolver", starts: Sequence[np.ndarray]) -> List[Run]:
    """IPOPT from each start in turn, up to the first solve a Ctrl-C interrupted or the
    solve's deadline (`_budget`)."""
    runs: List[Run] = []
    for z in starts:
        if _budget.passed():
            break
        runs.append(solver.solve(z))
        if runs[-1].interrupted:
            break
    return runs


#: IPOPT's options where it follows the native method: `FALLBACK_MAX_ITER`, and no wall-time
#: cap (IPOPT's own default, 1e20 s), so that the level's result does not depend on the
#: machine's load. With `_ipopt.MAX_WALL_TIME`'s cap (2 s plus 5 ms per variable), on the
#: loaded 2-core VM of session 17, the paper's problem with limits 2 degrees outside at e = 2
#: ended at 7.982623195 in two runs and at 7.982639253 in two others (two of its four
#: fallback solves stopped by the cap, at 474 and 487 iterations, in one of them), and the
#: random 4 x 6 at e = 2 with limits at three different values; without the cap, the same
#: in each of two runs. On 46 free-knot problems (BENCHMARKS.md, "Session 17") one run each with
#: and without the cap gave the same results, in 92.7 and 81.5 s in all (the load's noise).
FALLBACK_OPTIONS = _ipopt.IpoptOptions(max_iter=FALLBACK_MAX_ITER, max_wall_time=1e20, wall_time_per_variable=0.0)

#: Random starts the native path adds at the last level: extra chances at a better local
#: optimum, solved by the native method alone (where it does not converge no IPOPT follows).
#: At rest up to `RANDOM_UP_TO` free knots per interval, as `RANDOM_STARTS`; in motion at
#: every count. Every solve of the default logged per start and variable set (BENCHMARKS.md,
#: "Random starts beyond two free knots"): with 1 or 2 free knots they reach the best known
#: optimum where no other start does (6 x 4 at e = 1 by 3.6e-3, from one start in raw
#: variables; at e = 2 by 8.8e-5, from two in scaled ones); at rest with 3 and 4, on 18
#: random problems, never better than the continuation's starts (the same optimum to
#: 5e-15), and on the paper's problem by 1.5e-8 and 8.6e-10 of the total time, while they
#: were 72-93% of the native iterations; in motion with 3 and 4 they won on 5 of 12
#: problems, by up to 12%.
NATIVE_RANDOM_STARTS = 32


def randoms_unfollowed(level: Problem) -> bool:
    """Whether the level's random starts are solved by the native method alone, and no
    `NATIVE_RANDOM_STARTS` added: at rest with position limits. There the random starts
    (`random_starts`: free positions in the via-points' range, but a spline through them
    leaves the limits between knots) rarely converge (none of the 38, the 6 and the 32
    extras, on the paper's problem with limits 2 degrees outside at e = 2), so `COUNTED`
    and IPOPT's fallback followed nearly all of them, to their caps. Measured side by side
    on 24 problems (the paper's with limits 1, 2 and 5 degrees outside, the 18 random
    free-knot problems of BENCHMARKS.md with limits 5% of each joint's via range outside;
    e = 1 and 2; BENCHMARKS.md, "Session 17"): in 17% of the old time on the paper's six
    (97.3 -> 17.0 s) and 28% on the random ones (182.7 -> 51.1 s); the same optimum on 23
    (to 2e-9, where IPOPT from a random start converged tighter); on 4 x 6 at e = 2 the old
    path's result varied from run to run (IPOPT's wall-time cap, since removed:
    `FALLBACK_OPTIONS`). The native extras never won there; a random start solved natively
    did (2 x 4 at e = 2, 9e-4 shorter than without it). In motion the extras win with limits
    too (4 x 6 at e = 1 by 0.5%): there nothing changes."""
    return level.min_position is not None and level.at_rest


def continuation(problem: Problem, base: Run, method: str, local: str = "native") -> Run:
    """The free-knot `problem` solved level by level from `base`, a run of the same
    via-points and limits without free knots, with the `local` solvers at every level (see
    `LOCAL_SOLVERS`); the last level's best as a `Run` of `problem` under `method`'s name.
    Interrupted (a Ctrl-C) or at the solve's deadline (`_budget`), the best motion so far, with
    the free knots it lacks inserted (``status="time_limit"`` at the deadline)."""
    began = time.perf_counter()
    best, nit, nfev, record = base, base.nit, base.nfev, [base.total_time]
    timed_out = False

    def stopped(point: Run, status: Status = Status.INTERRUPTED) -> Run:
        settings = {**base.settings, "start": "continuation", "continuation_total_times": record}
        wall_time = base.wall_time + time.perf_counter() - began
        return cut_short_as(problem, point, method, nit, nfev, wall_time, settings, status)

    try:
        for counts in levels(problem.free_knots):
            if _budget.passed():
                return stopped(best, Status.TIME_LIMIT)
            level = problem if list(counts) == list(problem.free_knots) else problem.with_free_knots(counts)
            own = [level.naive_start()] + [insert_knots(best, level, rule) for rule in INSERTIONS]
            few = max(counts) <= RANDOM_UP_TO
            randoms = random_starts(level, RANDOM_STARTS) if level is problem and few else []
            alone = randoms_unfollowed(level)
            unfollowed = randoms if alone else []
            extras_wanted = not level.at_rest or (few and not alone)
            native_random = local == "native" and level is problem and extras_wanted
            extra = random_starts(level, NATIVE_RANDOM_STARTS, seed=1) if native_random else ()
            results = own_starts_first(level, own, [] if alone else randoms, local, extra, unfollowed)
            timed_out = _budget.passed()
            if level is problem and local == "native":
                results = polished(level, results)
            if not any(r.feasible or r.interrupted for r in results) and not timed_out:
                results += _feasible_fallback(level, own[1:])
            nit += sum(r.nit for r in results)
            nfev += sum(r.nfev for r in results)
            if any(r.interrupted for r in results):
                return stopped(best_of([best, *results]))
            # Last, so that a solve's end point as good wins. A guarantee, not a measured
            # gain: session 9's 45-solve digest is identical with it, and no case measured in
            # motion changed (BENCHMARKS.md, "Motions in motion").
            best = solved_unless_shorter(results, carried(level, insert_knots(best, level, exact=True)))
            record.append(best.total_time)
    except KeyboardInterrupt:
        # The back ends return a Ctrl-C as an interrupted run; this is one that came in the
        # Python between their calls (building a level's starts or IPOPT's solver).
        return stopped(best)
    return Run(
        problem,
        best.x,
        method=method,
        status=Status.TIME_LIMIT if timed_out else best.status,
        message=f"{CUT_SHORT[Status.TIME_LIMIT]}: the best motion found" if timed_out else best.message,
        nit=nit,
        nfev=nfev,
        history=base.history,
        history_iterations=base.history_iterations,
        seed=base.seed,
        wall_time=base.wall_time + time.perf_counter() - began,
        runs=base.runs,
        settings={
            **base.settings,
            "start": "continuation",
            "continuation_total_times": record,
            "local_solver": local,
        },
    )
