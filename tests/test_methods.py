"""The methods of `hstraj.solve` (HS variants, constraint handling, SQP, hybrid, runs), the
time-jerk objective, position limits, and `hstraj.compare`."""

import numpy as np
import pytest

import hstraj
from helpers import PAPER_OPTIMUM, assert_respects_limits_densely, random_problem
from hstraj._result import Result, Status

# SLSQP from the naive start, polished: the best total time known for the paper's problem.


def test_sqp_and_hybrid_reach_the_paper_optimum(paper):
    sqp = hstraj.solve(paper, method="sqp")
    hybrid = hstraj.solve(paper, method="hybrid", seed=3)
    assert sqp.method == "sqp" and hybrid.method == "hybrid"
    for r in (sqp, hybrid):
        assert r.feasible
        assert r.total_time == pytest.approx(PAPER_OPTIMUM, rel=1e-7)
        assert_respects_limits_densely(r)


@pytest.mark.parametrize("seed", range(5))
def test_hs_default_reaches_the_optimum_closely(paper, seed):
    r = hstraj.solve(paper, method="hs", seed=seed)
    assert r.total_time == pytest.approx(PAPER_OPTIMUM, rel=1e-6)


def test_sqp_from_a_given_start(paper):
    r = hstraj.solve(paper, method="sqp", x0=[1.0, 2.0, 3.0, 2.0, 1.0])
    assert r.settings["x0"] == [1.0, 2.0, 3.0, 2.0, 1.0]
    assert r.total_time == pytest.approx(PAPER_OPTIMUM, rel=1e-7)


@pytest.mark.parametrize("joints,points", [(1, 3), (2, 5), (4, 2), (6, 6), (3, 8)])
def test_sqp_and_hybrid_agree_on_random_problems(joints, points):
    problem = random_problem(7 * joints + points, joints, points)
    sqp = hstraj.solve(problem, method="sqp")
    hybrid = hstraj.solve(problem, method="hybrid", iterations=50_000)
    assert sqp.feasible and hybrid.feasible
    assert sqp.total_time == pytest.approx(hybrid.total_time, rel=1e-7)
    assert_respects_limits_densely(hybrid)


@pytest.mark.parametrize("variant", ["classic", "improved", "global-best"])
def test_every_variant_is_selectable_and_feasible(paper, variant):
    r = hstraj.solve(paper, method="hs", iterations=20_000, variant=variant)
    assert r.settings["variant"] == variant
    assert r.feasible and r.total_time < 9.0


def test_penalty_handling_reproduces_the_papers_way(paper):
    heavy = hstraj.solve(paper, method="hs", constraints="penalty", penalty_weight=1000.0, runs=2)
    assert heavy.feasible and heavy.total_time == pytest.approx(PAPER_OPTIMUM, rel=1e-4)
    # A light penalty buys time with violations: the reason the paper's way needs tuning.
    light = hstraj.solve(paper, method="hs", constraints="penalty", penalty_weight=1.0)
    assert not light.feasible and light.total_time < PAPER_OPTIMUM
    assert heavy.settings["constraints"] == "penalty" and heavy.settings["bounds"] == [0.1, 5.0]


def test_runs_return_the_best_and_every_run(paper):
    r = hstraj.solve(paper, method="hs", iterations=5_000, seed=10, runs=3)
    assert [x.seed for x in r.runs] == [10, 11, 12]
    assert r.total_time == min(x.total_time for x in r.runs)
    alone = hstraj.solve(paper, method="hs", iterations=5_000, seed=11)
    assert np.array_equal(r.runs[1].intervals, alone.intervals)


def independent_time_jerk_objective(problem, intervals):
    # k_T N T + k_J sum_j integral(jerk^2), with jerk sampled at the interval midpoints
    # (jerk is constant on each interval).
    tr = problem.trajectory(intervals)
    middles = tr.knot_times[:-1] + np.asarray(intervals) / 2
    jerk = tr.sample(middles).jerk
    integral = np.sum(jerk**2 * np.asarray(intervals)[:, None])
    return problem.time_weight * problem.n_joints * np.sum(intervals) + problem.jerk_weight * integral


def test_time_jerk_objective(paper):
    p = hstraj.Problem(paper.waypoints, paper.max_velocity, paper.max_acceleration, paper.max_jerk, jerk_weight=0.05)
    h = np.array([1.0, 2.0, 3.0, 2.0, 1.5])
    assert p.objective(h) == pytest.approx(independent_time_jerk_objective(p, h), rel=1e-12)
    assert paper.objective(h) == pytest.approx(6 * h.sum(), rel=1e-15)
    hs = hstraj.solve(p, method="hs", seed=1)
    sqp = hstraj.solve(p, method="sqp")
    hybrid = hstraj.solve(p, method="hybrid")
    for r in (hs, sqp, hybrid):
        assert r.feasible
    assert sqp.objective == pytest.approx(hybrid.objective, rel=1e-7)
    assert hs.objective == pytest.approx(sqp.objective, rel=1e-5)
    # Smoother than minimum time: longer, with less jerk.
    assert hs.total_time > PAPER_OPTIMUM


def test_position_limits_are_kept_by_every_method(paper):
    lo, hi = paper.waypoints.min(axis=0) - 2.0, paper.waypoints.max(axis=0) + 2.0
    p = hstraj.Problem(
        paper.waypoints, paper.max_velocity, paper.max_acceleration, paper.max_jerk, min_position=lo, max_position=hi
    )
    # The unconstrained optimum overshoots these limits.
    free = p.evaluate(hstraj.solve(paper, method="sqp").intervals)
    assert not free.feasible
    assert np.any(free.highest_position > hi) or np.any(free.lowest_position < lo)
    results = [hstraj.solve(p, method="hs", seed=0), hstraj.solve(p, method="sqp"), hstraj.solve(p, method="hybrid")]
    for r in results:
        assert r.feasible, r
        s = r.trajectory.sample(np.linspace(0, r.total_time, 50_001))
        span = hi - lo
        assert np.all(s.position.min(axis=0) >= lo - 1e-8 * span)
        assert np.all(s.position.max(axis=0) <= hi + 1e-8 * span)
        assert_respects_limits_densely(r)
    assert results[1].total_time == pytest.approx(results[2].total_time, rel=1e-7)
    assert results[0].total_time >= results[1].total_time * (1 - 1e-9)


def test_compare_table_on_the_paper(paper, capsys):
    c = hstraj.compare(paper, seeds=2)
    printed = capsys.readouterr().out
    assert "HS, 200,000 iterations" in printed and "paper: HS, 200,000 iterations" in printed
    assert c.best_total_time == pytest.approx(PAPER_OPTIMUM, rel=1e-7)
    assert c["SQP (SLSQP, naive start)"].feasible
    assert c.gap(c["hybrid (HS 200,000 + SLSQP)"].worst) < 1e-7
    assert c.paper is not None and len(c.methods) == 4


def test_compare_without_the_paper_rows():
    c = hstraj.compare(random_problem(3, 2, 3), seeds=1, verbose=False)
    assert c.paper is None and "paper" not in c.table()


@pytest.mark.parametrize("joints,points", [(1, 2), (2, 3), (6, 4), (7, 6), (3, 8), (6, 12), (1, 20)])
def test_ipopt_agrees_with_slsqp(joints, points):
    # Both solve the same KKT conditions: each one's optimum is a fixed point of the other.
    # (Which local optimum each reaches from the naive start can depend on the SciPy version:
    # on (1, 20) SciPy 1.13's SLSQP reaches 32.754 s, 1.16's and IPOPT 34.593 s.)
    problem = random_problem(300 + 10 * joints + points, joints, points)
    ipopt = hstraj.solve(problem, method="ipopt")
    sqp = hstraj.solve(problem, method="sqp")
    assert ipopt.method == "ipopt" and ipopt.success
    assert_respects_limits_densely(ipopt)
    from_sqp = hstraj.solve(problem, method="ipopt", x0=sqp.intervals)
    assert from_sqp.total_time == pytest.approx(sqp.total_time, rel=1e-9)
    from_ipopt = hstraj.solve(problem, method="sqp", x0=ipopt.intervals)
    assert from_ipopt.total_time == pytest.approx(ipopt.total_time, rel=1e-9)


def test_ipopt_with_position_limits_and_the_jerk_objective(paper):
    lo, hi = paper.waypoints.min(axis=0) - 2.0, paper.waypoints.max(axis=0) + 2.0
    p = hstraj.Problem(paper.waypoints, paper.max_velocity, paper.max_acceleration, paper.max_jerk, jerk_weight=0.02)
    assert hstraj.solve(p, method="ipopt").fun == pytest.approx(hstraj.solve(p, method="sqp").fun, rel=1e-8)
    limited = hstraj.Problem(
        paper.waypoints, paper.max_velocity, paper.max_acceleration, paper.max_jerk, min_position=lo, max_position=hi
    )
    # IPOPT holds position limits between knots too (the core's certificates), by itself.
    r = hstraj._ipopt.solve_ipopt(limited, limited.naive_start())
    assert r.x.shape == (5,) and r.feasible and r.success, r.message
    assert_respects_limits_densely(r)


def _one_degree_outside():
    base = hstraj.paper_problem()
    lo, hi = base.waypoints.min(axis=0) - 1.0, base.waypoints.max(axis=0) + 1.0
    return hstraj.Problem(
        base.waypoints, base.max_velocity, base.max_acceleration, base.max_jerk, min_position=lo, max_position=hi
    )


def test_tight_position_limits_give_a_feasible_result_whatever_the_local_solver():
    # Limits 1 deg outside the via-points' range. IPOPT solves the core's formulation, whose
    # certificates hold the limits between knots (on casadi's own model, which held them at
    # the knots only, it ended 0.1 deg outside), and reaches the default's optimum (SLSQP's
    # here, 1.1e-8 above IPOPT's); an
    # SLSQP polish from Harmony Search's point has stopped early (SciPy 1.13). Every method
    # but the pure search returns a feasible motion.
    p = _one_degree_outside()
    raw = hstraj._ipopt.solve_ipopt(p, p.naive_start())
    assert raw.feasible and raw.success, raw.message
    assert_respects_limits_densely(raw)
    default = hstraj.solve(p).total_time
    assert default - 1e-7 < raw.total_time < default + 1e-9
    for method in ("auto", "sqp", "ipopt", "hybrid"):
        r = hstraj.solve(p, method=method)
        assert r.feasible, (method, r.evaluation.max_violation, r.message)
        assert_respects_limits_densely(r)


def test_the_guard_replaces_a_motion_outside_the_position_limits(monkeypatch):
    # A back end that returns a motion outside a position limit (the naive start, 0.06 rad
    # outside between knots), scripted: the guard's fallbacks find a feasible one, and say so.
    p = _one_degree_outside()
    outside = Result(p, p.naive_start(), method="ipopt", status=Status.CONVERGED, message="scripted")
    assert not outside.feasible
    monkeypatch.setattr(hstraj._strategies, "solve_ipopt", lambda problem, x0=None, **counts: outside)
    guarded = hstraj.solve(p, method="ipopt")
    assert guarded.feasible and guarded.method == "ipopt"
    assert "after ipopt violated a position limit" in guarded.message
    assert_respects_limits_densely(guarded)


def test_the_cores_rescaling_makes_an_end_point_exactly_feasible():
    # What every local solver's end point goes through: intervals raised to the floor, then
    # scaled by their exact best scale, so that the motion touches its binding limit.
    p = hstraj.paper_problem().with_free_knots(1)
    z = p.naive_start()
    z[: p.n_intervals] *= np.linspace(0.5, 1.5, p.n_intervals)  # not at its best scale
    z[0] = 1e-9  # below the floor
    floor = 1e-3
    rescaled = p._core.rescale_to_limits(z, floor)
    h, free = rescaled[: p.n_intervals], rescaled[p.n_intervals :]
    np.testing.assert_array_equal(free, z[p.n_intervals :])  # positions do not scale
    ratio = h / np.maximum(z[: p.n_intervals], floor)
    np.testing.assert_allclose(ratio, ratio[0], rtol=1e-15)
    r = hstraj.Result(p, rescaled, method="sqp", status="converged")
    assert r.feasible and -1e-12 < r.evaluation.max_violation <= 1e-12
    bad = z.copy()
    bad[1] = np.nan
    assert p._core.rescale_to_limits(bad, floor) is None
    with pytest.raises(hstraj.InvalidArgumentError, match="z must have length"):
        p._core.rescale_to_limits(z[:-1], floor)
