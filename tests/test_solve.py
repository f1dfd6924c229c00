"""`hstraj.solve` on the paper's benchmark and on random problems."""

import numpy as np
import pytest

import hstraj
from helpers import assert_respects_limits_densely, random_problem

PAPER_HS_200K = 8.5577


@pytest.mark.parametrize("seed", range(5))
def test_paper_benchmark_beats_the_paper(paper, seed):
    r = hstraj.solve(paper, method="hs", iterations=200_000, seed=seed)
    assert r.feasible
    assert r.total_time < PAPER_HS_200K
    assert r.iterations == 200_000
    assert_respects_limits_densely(r)
    # At the optimum at least one limit is active.
    assert abs(r.evaluation.max_violation) < 1e-9


def test_result_fields(paper):
    r = hstraj.solve(paper, method="hs", iterations=20_000, seed=3)
    assert r.intervals.shape == (5,) and np.all(r.intervals > 0)
    assert r.total_time == pytest.approx(r.intervals.sum())
    assert r.trajectory.duration == pytest.approx(r.total_time)
    assert r.history.ndim == 1 and r.history.shape == r.history_iterations.shape
    assert r.history_iterations[-1] == 20_000
    assert np.all(np.diff(r.history) <= 0), "the best total time never gets worse"
    assert r.history[-1] == pytest.approx(r.total_time)
    assert "total_time=" in repr(r) and "feasible=True" in repr(r)


def test_same_seed_same_result(paper):
    a = hstraj.solve(paper, method="hs", iterations=10_000, seed=7)
    b = hstraj.solve(paper, method="hs", iterations=10_000, seed=7)
    c = hstraj.solve(paper, method="hs", iterations=10_000, seed=8)
    assert np.array_equal(a.intervals, b.intervals)
    assert not np.array_equal(a.intervals, c.intervals)


@pytest.mark.parametrize("joints,points", [(1, 2), (3, 3), (7, 6), (2, 8)])
def test_random_problems_feasible(joints, points):
    problem = random_problem(10 * joints + points, joints, points)
    r = hstraj.solve(problem, method="hs", iterations=30_000, seed=1)
    assert r.feasible
    assert_respects_limits_densely(r)


# sha256 of the seed-0 intervals (float64 bytes) of `solve(paper_problem(), method="hs")`
# (the default until "auto"), and of its
# history, recorded before the core was layered: a seed's result must never change unnoticed.
SEED_0_INTERVALS_SHA256 = "12e195232ffb148182e408e02a588b7575575da157c89ee9ea00657813e18694"
SEED_0_HISTORY_SHA256 = "5e7bbfee96c22f604ea202b042d4ba31164fb581d6aa43163ed4ac72869f721f"


def test_the_default_search_is_bit_identical_to_the_recorded_one(paper):
    import hashlib

    r = hstraj.solve(paper, method="hs")
    assert hashlib.sha256(r.x.tobytes()).hexdigest() == SEED_0_INTERVALS_SHA256
    assert hashlib.sha256(r.history.tobytes()).hexdigest() == SEED_0_HISTORY_SHA256


def test_the_default_returns_the_optimum(paper):
    # "auto": the better of SLSQP from the naive start and a short search polished by SLSQP.
    r = hstraj.solve(paper)
    assert r.method == "auto" and r.success
    assert r.total_time == pytest.approx(8.530954416844, rel=1e-9)
    assert_respects_limits_densely(r)
    # With Harmony Search settings and no method, the hybrid runs with them.
    assert hstraj.solve(paper, iterations=5_000).method == "hybrid"


@pytest.mark.parametrize("joints,points", [(3, 20), (2, 48)])
def test_the_default_for_longer_paths(joints, points):
    # Beyond 16 via-points the native method alone, in scaled variables, to 1e-12: it agrees
    # with SLSQP and IPOPT to 1e-9 and is never above IPOPT by more than rounding.
    problem = random_problem(7 * joints + points, joints, points)
    r = hstraj.solve(problem)
    assert r.method == "native" and r.success and "scaled" in r.message
    for method in ("sqp", "ipopt"):
        other = hstraj.solve(problem, method=method)
        assert r.total_time == pytest.approx(other.total_time, rel=1e-9)
    assert r.total_time <= hstraj.solve(problem, method="ipopt").total_time * (1 + 1e-11)
    assert_respects_limits_densely(r)


def test_the_long_path_default_falls_back_where_the_native_method_does_not_converge(monkeypatch):
    # A native solve that ends at its iteration cap is followed by IPOPT (or, without
    # casadi, the native method in both variable sets), and the better end point is kept.
    from hstraj import _native, _strategies

    problem = random_problem(61, 2, 24)
    real = _native.distinct_runs

    def capped(level, starts, *options):
        return [(result, False) for result, _ in real(level, starts, *options)]

    from hstraj import _ipopt

    fallbacks, real_ipopt = [], _ipopt.solve_ipopt

    def counted(problem, z, **counts):
        fallbacks.append(real_ipopt(problem, z, **counts))
        return fallbacks[-1]

    monkeypatch.setattr(_strategies, "distinct_runs", capped)
    monkeypatch.setattr(_ipopt, "solve_ipopt", counted)
    r = hstraj.solve(problem)
    assert len(fallbacks) == 1 and r.success
    assert r.total_time <= fallbacks[0].total_time
    assert r.total_time == pytest.approx(hstraj.solve(problem, method="sqp").total_time, rel=1e-9)
