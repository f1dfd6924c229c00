"""The strategies of `solve` (`_strategies`) driven by fake back ends that return scripted
runs: infeasible, stopped, interrupted, feasible at chosen durations. They test the composition (which
fallback runs, which point is kept, whose verdict and counts are reported) with no solver
time; the back ends themselves are tested against independent computation elsewhere."""

import dataclasses

import numpy as np
import pytest

import hstraj
from helpers import assert_respects_limits_densely, random_problem
from hstraj import _hs, _solve, _sqp, _strategies
from hstraj._result import Result
from hstraj._run import Run, Status


def limited():
    """The paper's problem with position limits 1 degree outside the via-points' range: its
    naive start is 0.06 rad outside between knots (a scripted infeasible point)."""
    base = hstraj.paper_problem()
    lo, hi = base.waypoints.min(axis=0) - 1.0, base.waypoints.max(axis=0) + 1.0
    return hstraj.Problem(
        base.waypoints, base.max_velocity, base.max_acceleration, base.max_jerk, min_position=lo, max_position=hi
    )


def scripted(problem, x, method="sqp", status=Status.CONVERGED, nit=3, message="scripted"):
    return Run(problem, np.asarray(x, dtype=float), method=method, status=status, message=message, nit=nit, nfev=nit)


class Calls:
    """A fake back end: returns its scripted results in turn and records its calls."""

    def __init__(self, *results):
        self.results, self.calls = list(results), []

    def __call__(self, *args, **kwargs):
        self.calls.append((args, kwargs))
        return self.results.pop(0)


@pytest.fixture
def problem():
    return limited()


@pytest.fixture
def feasible(problem):
    """A feasible motion (the default's optimum) and a slower feasible one."""
    best = hstraj.solve(problem)
    slower = best.x.copy()
    slower[: problem.n_intervals] *= 1.5
    return best.x, slower


def test_the_guard_passes_a_feasible_converged_result_untouched(problem, feasible, monkeypatch):
    sqp = Calls()
    monkeypatch.setattr(_strategies, "solve_sqp", sqp)
    result = scripted(problem, feasible[0], method="ipopt")
    assert _strategies.within_position_limits(problem, result) is result and not sqp.calls


def test_the_guard_stops_at_the_first_feasible_fallback(problem, feasible, monkeypatch):
    outside = scripted(problem, problem.naive_start(), method="ipopt")
    assert not outside.feasible and outside.status == Status.INFEASIBLE
    sqp = Calls(scripted(problem, feasible[1], nit=5))  # SLSQP from the result: feasible
    monkeypatch.setattr(_strategies, "solve_sqp", sqp)
    monkeypatch.setattr(_strategies, "search_and_polish", Calls())  # never reached
    guarded = _strategies.within_position_limits(problem, outside)
    assert len(sqp.calls) == 1 and np.array_equal(sqp.calls[0][0][1], outside.x)
    assert guarded.feasible and np.array_equal(guarded.x, feasible[1])
    assert guarded.method == "ipopt" and guarded.nit == outside.nit + 5
    assert guarded.settings["position_limit_fallback"] == "SLSQP from the result"
    assert "after ipopt violated a position limit" in guarded.message


def test_where_every_fallback_fails_the_guard_returns_the_least_violating(problem, monkeypatch):
    # Three infeasible candidates besides the result: the core's order keeps the nearest to
    # feasible, not the shortest.
    z = problem.naive_start()
    shapes = [np.r_[z[:1] * f, z[1:]] for f in (1.0, 3.0, 0.3, 1.2)]
    candidates = [scripted(problem, s, status=Status.STOPPED) for s in shapes]
    violations = [c.evaluation.max_violation for c in candidates]
    assert all(v > hstraj.FEASIBILITY_TOLERANCE for v in violations)
    sqp = Calls(candidates[1], candidates[2])
    monkeypatch.setattr(_strategies, "solve_sqp", sqp)
    monkeypatch.setattr(_strategies, "search_and_polish", Calls(scripted(problem, shapes[3], method="hybrid")))
    guarded = _strategies.within_position_limits(problem, candidates[0])
    assert len(sqp.calls) == 2  # both SLSQP fallbacks, then the search
    # The search's point (violation 0.057) is the nearest to feasible; SLSQP's second point
    # is the shortest motion (9.58 s) and the farthest outside (0.21).
    assert int(np.argmin(violations)) == 3 and int(np.argmin([c.total_time for c in candidates])) == 2
    assert np.array_equal(guarded.x, shapes[3]) and not guarded.feasible
    assert guarded.settings["position_limit_fallback"] == "Harmony Search then SLSQP"


def test_a_feasible_result_that_stopped_short_gets_the_fallbacks_until_one_converges(problem, feasible, monkeypatch):
    stopped = scripted(problem, feasible[1], status=Status.STOPPED)
    sqp = Calls(
        scripted(problem, feasible[1], status=Status.STOPPED),  # from the result: stalls again
        scripted(problem, feasible[0]),  # from the naive start: converges, faster
    )
    monkeypatch.setattr(_strategies, "solve_sqp", sqp)
    guarded = _strategies.within_position_limits(problem, stopped)
    assert len(sqp.calls) == 2 and np.array_equal(guarded.x, feasible[0])
    assert "stopped short" in guarded.message and guarded.success


def test_a_feasible_native_continuation_result_passes_even_where_it_stopped(problem, feasible, monkeypatch):
    # Its last level polished its best already; infeasible, it gets the fallbacks as any.
    sqp = Calls(scripted(problem, feasible[0]))
    monkeypatch.setattr(_strategies, "solve_sqp", sqp)
    stopped = dataclasses.replace(
        scripted(problem, feasible[1], method="auto", status=Status.STOPPED), settings={"local_solver": "native"}
    )
    assert _strategies.within_position_limits(problem, stopped) is stopped and not sqp.calls
    outside = dataclasses.replace(stopped, x=problem.naive_start())
    assert not outside.feasible
    guarded = _strategies.within_position_limits(problem, outside)
    assert len(sqp.calls) == 1 and guarded.feasible


def test_search_and_polish_keeps_the_better_point_and_reports_the_polish(feasible, monkeypatch):
    problem = hstraj.paper_problem()
    best = hstraj.solve(problem).x
    slower = best.copy()
    slower *= 1.2
    searched = scripted(problem, slower, method="hs", status=Status.COMPLETED, nit=1000)
    # A polish that ends worse than the search's point (stopped): the search's point is
    # kept, the verdict is the polish's, the counts are both.
    worse = scripted(problem, slower * 1.1, status=Status.STOPPED, nit=1000 + 7)
    monkeypatch.setattr(_strategies, "harmony_search", Calls(searched))
    monkeypatch.setattr(_strategies, "solve_sqp", Calls(worse))
    r = _strategies.search_and_polish(problem, hstraj.HarmonyConfig(), None, False)
    assert np.array_equal(r.x, slower) and r.method == "hybrid"
    assert r.status == Status.STOPPED and r.nit == 1007 and r.settings["sqp_iterations"] == 7


def test_the_small_portfolio_keeps_the_better_of_its_two_starts(monkeypatch):
    problem = hstraj.paper_problem()
    best = hstraj.solve(problem).x
    direct = scripted(problem, best * 1.3, nit=4)
    searched = scripted(problem, best * 1.2, method="hs", status=Status.COMPLETED, nit=10_000)
    polished = scripted(problem, best, nit=10_000 + 6)
    sqp = Calls(direct, polished)
    monkeypatch.setattr(_strategies, "solve_sqp", sqp)
    monkeypatch.setattr(_strategies, "harmony_search", Calls(searched))
    r = _strategies.auto_small(problem)
    assert np.array_equal(r.x, best) and r.method == "auto" and r.nit == 4 + 10_006
    assert np.array_equal(sqp.calls[1][0][1], searched.x)  # the polish starts at the search's point


# -- Ctrl-C as a status: an interrupted run ends the strategy, `solve` alone raises --------


def test_an_interrupted_search_is_not_polished(monkeypatch):
    problem = hstraj.paper_problem()
    stopped = scripted(problem, problem.naive_start(), method="hs", status=Status.INTERRUPTED, nit=500)
    sqp = Calls()
    monkeypatch.setattr(_strategies, "harmony_search", Calls(stopped))
    monkeypatch.setattr(_strategies, "solve_sqp", sqp)
    assert _strategies.search_and_polish(problem, hstraj.HarmonyConfig(), None, False) is stopped
    assert not sqp.calls


def test_the_small_portfolio_stops_at_an_interrupted_slsqp_with_the_better_point(monkeypatch):
    # The search runs beside the first SLSQP solve; an interrupted SLSQP stops it, and the
    # better of the two points is returned, interrupted, with no polish.
    problem = hstraj.paper_problem()
    best = hstraj.solve(problem).x
    direct = scripted(problem, problem.naive_start(), status=Status.INTERRUPTED, nit=2)
    searched = scripted(problem, best * 1.2, method="hs", status=Status.COMPLETED, nit=10_000)
    sqp = Calls(direct)
    monkeypatch.setattr(_strategies, "solve_sqp", sqp)
    monkeypatch.setattr(_strategies, "harmony_search", Calls(searched))
    r = _strategies.auto_small(problem)
    assert r.interrupted and r.method == "auto" and np.array_equal(r.x, searched.x) and len(sqp.calls) == 1


def test_a_search_in_the_background_stops_when_told_and_raises_its_errors_in_the_caller():
    problem = hstraj.paper_problem()
    search = _hs.InBackground(lambda: _hs.harmony_search(problem, hstraj.HarmonyConfig(iterations=10**9)))
    search.stop()  # seen at the core's next poll (every 20 ms) as a Ctrl-C would be
    run = search.result()
    assert run.interrupted and run.feasible and 0 < run.nit < 10**9
    with pytest.raises(ZeroDivisionError):
        _hs.InBackground(lambda: 1 / 0).result()


def test_the_guard_passes_an_interrupted_run_untouched(problem, monkeypatch):
    sqp = Calls()
    monkeypatch.setattr(_strategies, "solve_sqp", sqp)
    outside = scripted(problem, problem.naive_start(), method="hs", status=Status.INTERRUPTED)
    assert not outside.feasible
    assert _strategies.within_position_limits(problem, outside) is outside and not sqp.calls


def test_an_interrupted_fallback_ends_the_guard_with_the_best_point_so_far(problem, feasible, monkeypatch):
    outside = scripted(problem, problem.naive_start(), method="ipopt", status=Status.STOPPED)
    sqp = Calls(scripted(problem, feasible[1], status=Status.INTERRUPTED))
    monkeypatch.setattr(_strategies, "solve_sqp", sqp)
    guarded = _strategies.within_position_limits(problem, outside)
    assert len(sqp.calls) == 1 and guarded.interrupted and np.array_equal(guarded.x, feasible[1])


def test_solve_raises_keyboard_interrupt_with_the_result_of_an_interrupted_run(problem, feasible, monkeypatch):
    reached = scripted(problem, feasible[1], status=Status.INTERRUPTED, nit=9)
    monkeypatch.setattr(_strategies, "solve_sqp", Calls(reached))
    with pytest.raises(KeyboardInterrupt) as caught:
        hstraj.solve(problem, "sqp", x0=feasible[1][: problem.n_intervals])
    result = caught.value.result
    assert type(result) is Result and result.status == Status.INTERRUPTED
    assert np.array_equal(result.x, feasible[1]) and result.nit == 9 and result.problem == problem


def test_slsqp_interrupted_in_a_pass_keeps_the_best_point_reached(monkeypatch):
    # A Ctrl-C inside SciPy's SLSQP raises there; the back end returns the best point of the
    # passes before (or the one it last evaluated), interrupted, and does not raise.
    problem = hstraj.paper_problem()
    whole = _sqp.solve_sqp(problem)
    passes = []
    one_pass = _sqp._one_pass

    def interrupted_second_pass(*args):
        passes.append(1)
        if len(passes) == 2:
            raise KeyboardInterrupt
        solution = one_pass(*args)
        solution.success = False  # so that a second pass follows
        return solution

    monkeypatch.setattr(_sqp, "_one_pass", interrupted_second_pass)
    r = _sqp.solve_sqp(problem)
    assert r.interrupted and r.feasible and r.message.startswith("SLSQP: interrupted")
    assert r.total_time == pytest.approx(whole.total_time, rel=1e-9)


def test_result_from_run_converts_the_runs_too():
    problem = hstraj.paper_problem()
    inner = scripted(problem, problem.naive_start(), method="hs", status=Status.COMPLETED)
    outer = Run(problem, problem.naive_start(), method="hs", status=Status.COMPLETED, runs=(inner, inner))
    result = Result.from_run(outer)
    assert type(result) is Result and all(type(r) is Result for r in result.runs)
    assert Result.from_run(result) is result
    assert result.trajectory.duration == pytest.approx(outer.total_time)


def test_every_method_makes_frozen_options_from_its_own_keywords():
    for method in _solve.METHODS.values():
        options = method.options.from_keywords({})
        with pytest.raises(dataclasses.FrozenInstanceError):
            options.x0 = 1
        assert method.keywords == method.options.KEYWORDS


def test_within_one_thread_per_solve_the_background_work_runs_in_the_callers_thread():
    import threading

    here = threading.get_ident()
    assert _hs.InBackground(threading.get_ident).result() != here  # a thread of its own
    with _hs.one_thread_per_solve():
        assert _hs.InBackground(threading.get_ident).result() == here


def test_a_ctrl_c_while_ipopts_model_is_built_gives_the_start_as_the_result(monkeypatch):
    from hstraj import _ipopt

    def interrupted_build(*args, **kwargs):
        raise KeyboardInterrupt  # where casadi's build returns to Python with a Ctrl-C pending

    problem = hstraj.paper_problem()
    monkeypatch.setattr(_ipopt, "IpoptSolver", interrupted_build)
    with pytest.raises(KeyboardInterrupt) as caught:
        hstraj.solve(problem, "ipopt")
    result = caught.value.result
    assert result.status == Status.INTERRUPTED and result.feasible and "model" in result.message
    assert result.total_time == pytest.approx(problem.naive_start().sum())


def test_the_portfolios_local_solve_is_slsqp_up_to_its_threshold_and_native_beyond():
    """The default's portfolio (`auto_small`) polishes with SLSQP up to `SLSQP_UP_TO`
    via-points and with the native long-path solve beyond (faster there, the same optima to
    its tolerance: BENCHMARKS.md "Session 19"); either way no worse than SLSQP from the naive
    start, and feasible under dense sampling."""
    for n_points, solver in [
        (_strategies.SLSQP_UP_TO, "SLSQP"),
        (_strategies.SLSQP_UP_TO + 1, "the native long-path solve"),
    ]:
        problem = random_problem(30 + n_points, 3, n_points)
        r = _strategies.auto_small(problem)
        assert r.success and r.feasible
        assert_respects_limits_densely(r, samples=20_001)
        assert r.settings["strategy"] == f"best of {solver} (naive start) and Harmony Search then {solver}"
        assert r.total_time <= _sqp.solve_sqp(problem).total_time * (1 + 1e-9)
    assert _solve.AUTO_HS_UP_TO == _strategies.PORTFOLIO_UP_TO > _strategies.SLSQP_UP_TO
