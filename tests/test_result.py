"""`Result` (frozen, scipy's fields), `Status`, and `HarmonyConfig` (frozen, validated)."""

import dataclasses
import pickle

import numpy as np
import pytest

import hstraj
from helpers import PAPER_OPTIMUM
from hstraj._run import best_of


@pytest.fixture(scope="module")
def hs_result():
    return hstraj.solve(hstraj.paper_problem(), method="hs", iterations=20_000, seed=4)


def test_result_has_scipy_fields(hs_result):
    r = hs_result
    assert np.array_equal(r.x, r.intervals) and r.x.shape == (5,) and r.free_positions.shape == (0, 6)
    assert r.fun == pytest.approx(6 * r.total_time)  # minimum time: N * T
    assert r.status is hstraj.Status.COMPLETED and r.success
    assert r.message == "Harmony Search used its iteration budget"
    assert r.nit == r.iterations == 20_000
    # Every iteration evaluates one candidate; the memory and each new best add more.
    assert 20_000 < r.nfev < 40_100
    assert r.maxcv == 0.0


def test_result_cannot_be_mutated(hs_result):
    with pytest.raises(dataclasses.FrozenInstanceError):
        hs_result.x = np.ones(5)
    with pytest.raises(dataclasses.FrozenInstanceError):
        hs_result.status = "converged"
    with pytest.raises(ValueError):
        hs_result.x[0] = 1.0
    with pytest.raises(ValueError):
        hs_result.history[0] = 1.0
    with pytest.raises(TypeError):
        hs_result.settings["hms"] = 3
    with pytest.raises(ValueError):
        hs_result.evaluation.peak_velocity[0] = 0.0
    with pytest.raises(AttributeError):
        hs_result.evaluation.objective = 0.0


def test_sqp_reports_slsqps_status(paper):
    r = hstraj.solve(paper, method="sqp")
    assert r.status is hstraj.Status.CONVERGED and r.success
    assert r.message.startswith("SLSQP: ") and r.nfev >= r.nit > 0
    assert r.history.shape == (0,)


def test_hybrid_reports_slsqps_status_and_both_counts(paper):
    hs = hstraj.solve(paper, method="hs", iterations=20_000, seed=1)
    hybrid = hstraj.solve(paper, method="hybrid", iterations=20_000, seed=1)
    assert hybrid.status is hstraj.Status.CONVERGED and hybrid.message.startswith("SLSQP: ")
    assert hybrid.nit == 20_000 + hybrid.settings["sqp_iterations"] and hybrid.nfev > hs.nfev
    assert np.array_equal(hybrid.history, hs.history)
    assert hybrid.total_time == pytest.approx(PAPER_OPTIMUM, rel=1e-9)


def test_a_stopped_slsqp_is_not_a_success(paper, monkeypatch):
    import hstraj._sqp as sqp
    from hstraj import _strategies

    real = sqp.solve_sqp
    one_iteration = sqp.SlsqpOptions(maxiter=1, restarts=0)
    monkeypatch.setattr(
        _strategies, "solve_sqp", lambda problem, x0=None, **kw: real(problem, x0, **kw, options=one_iteration)
    )
    r = hstraj.solve(paper, method="sqp")
    assert r.status is hstraj.Status.STOPPED and not r.success
    assert "Iteration limit" in r.message


def test_status_is_a_string_enum():
    assert hstraj.Status("time_limit") is hstraj.Status.TIME_LIMIT
    assert str(hstraj.Status.INTERRUPTED) == "interrupted"


def test_result_pickles_and_round_trips_json_with_its_status(hs_result):
    for back in (pickle.loads(pickle.dumps(hs_result)), hstraj.Result.from_json_text(hs_result.to_json())):
        assert back == hs_result
        assert back.status is hstraj.Status.COMPLETED and back.nfev == hs_result.nfev


def test_version_1_json_still_reads(hs_result):
    import json

    state = json.loads(hs_result.to_json())
    for key in ("status", "message", "nit", "nfev"):
        del state[key]
    state.update(version=1, iterations=hs_result.nit)
    back = hstraj.Result.from_json_text(json.dumps(state))
    assert back.status is hstraj.Status.COMPLETED and back.nit == hs_result.nit
    assert np.array_equal(back.x, hs_result.x)


def test_harmony_config_defaults_repr_equality_and_pickle():
    c = hstraj.HarmonyConfig()
    assert (c.iterations, c.hms, c.hmcr, c.par, c.bw, c.variant) == (200_000, 10, 0.95, 0.7, 0.05, "improved")
    assert c.constraints == "scaling" and c.penalty_weight is None and c.bounds == (0.01, 1.0) and c.runs == 1
    assert repr(c).startswith("HarmonyConfig(iterations=200000, seed=0, hms=10, hmcr=0.95")
    assert c == hstraj.HarmonyConfig() and c != hstraj.HarmonyConfig(seed=1)
    assert pickle.loads(pickle.dumps(c)) == c
    p = hstraj.HarmonyConfig(constraints="penalty")
    assert p.penalty_weight == 1000.0 and p.bounds == (0.1, 5.0)
    assert pickle.loads(pickle.dumps(p)) == p
    with pytest.raises(AttributeError):
        c.hms = 3


def test_harmony_config_replace_validates_again():
    c = hstraj.HarmonyConfig(hms=5, seed=3)
    d = c.replace(hms=7)
    assert (d.hms, d.seed, c.hms) == (7, 3, 5)
    with pytest.raises(hstraj.InvalidArgumentError, match="hmcr"):
        c.replace(hmcr=-1.0)
    assert c.replace(constraints="penalty").bounds == (0.1, 5.0)


def test_solve_with_a_config_equals_solve_with_keywords(paper):
    config = hstraj.HarmonyConfig(iterations=5_000, seed=9, hms=6)
    a = hstraj.solve(paper, method="hs", config=config)
    b = hstraj.solve(paper, method="hs", iterations=5_000, seed=9, hms=6)
    c = hstraj.solve(paper, method="hs", config=hstraj.HarmonyConfig(iterations=5_000, hms=6), seed=9)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.x, c.x)


def test_evaluation_and_score_pickle_with_every_field():
    p = hstraj.paper_problem()
    h = np.array([0.8, 2.2, 3.0, 1.8, 0.9])
    evaluation, score = p.evaluate(h), p.score(h)
    again = pickle.loads(pickle.dumps(evaluation))
    for name in (
        "intervals",
        "peak_velocity",
        "peak_acceleration",
        "peak_jerk",
        "lowest_position",
        "highest_position",
        "jerk_squared_integral",
    ):
        np.testing.assert_array_equal(getattr(again, name), getattr(evaluation, name))
        assert not getattr(again, name).flags.writeable
    for name in ("objective", "max_violation", "feasible", "total_time"):
        assert getattr(again, name) == getattr(evaluation, name)
    score_again = pickle.loads(pickle.dumps(score))
    assert (score_again.scale, score_again.total_time, score_again.objective, score_again.violation) == (
        score.scale,
        score.total_time,
        score.objective,
        score.violation,
    )
    with pytest.raises(hstraj.InvalidArgumentError, match="peak_jerk must have length 6"):
        kwargs = evaluation.__getnewargs_ex__()[1]
        hstraj.Evaluation(**{**kwargs, "peak_jerk": np.ones(5)})


def test_one_order_of_motions_the_cores_rank_key():
    # Deb's rules with the package's tolerance: every feasible motion equal on violation,
    # then the objective; outside a limit the nearer to feasible first, not the shorter.
    base = hstraj.paper_problem()
    lo, hi = base.waypoints.min(axis=0) - 1.0, base.waypoints.max(axis=0) + 1.0
    p = hstraj.Problem(
        base.waypoints, base.max_velocity, base.max_acceleration, base.max_jerk, min_position=lo, max_position=hi
    )
    outside = hstraj.Result(p, p.naive_start(), method="sqp", status="stopped")
    inside = hstraj.solve(p)
    slower_inside = hstraj.Result(p, inside.x * np.r_[np.full(p.n_intervals, 1.5)], method="sqp", status="stopped")
    assert not outside.feasible and inside.feasible and slower_inside.feasible
    assert outside.total_time < slower_inside.total_time
    keys = {
        name: r.evaluation.rank_key for name, r in (("outside", outside), ("inside", inside), ("slower", slower_inside))
    }
    assert keys["inside"][0] == keys["slower"][0] == 0.0 < keys["outside"][0]
    assert keys["inside"] < keys["slower"] < keys["outside"]
    assert best_of([outside, slower_inside, inside]) is inside
    assert best_of([outside, slower_inside]) is slower_inside
    score = p.score(p.naive_start()[: p.n_intervals])
    assert score.rank_key == (score.violation, score.objective) and score.violation > hstraj.FEASIBILITY_TOLERANCE
