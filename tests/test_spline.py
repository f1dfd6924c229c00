"""The spline through the Python API, against independent computation (SciPy's natural cubic
spline through the same knots, dense sampling, finite differences)."""

import numpy as np
from scipy.interpolate import CubicSpline

from helpers import assert_peaks_match_sampling


def via_rows(n_knots):
    return [0] + list(range(2, n_knots - 2)) + [n_knots - 1]


def test_passes_through_via_points(case):
    problem, h = case
    tr = problem.trajectory(h)
    rows = via_rows(len(tr.knot_times))
    np.testing.assert_allclose(tr.knot_positions[rows], problem.waypoints, rtol=1e-12, atol=1e-10)
    s = tr.sample(tr.knot_times[rows])
    np.testing.assert_allclose(s.position, problem.waypoints, rtol=1e-12, atol=1e-9)


def test_zero_velocity_and_acceleration_at_both_ends(case):
    problem, h = case
    tr = problem.trajectory(h)
    s = tr.sample([0.0, tr.duration])
    scale = np.abs(problem.waypoints).max()
    assert np.abs(s.velocity).max() < 1e-10 * scale
    assert np.abs(s.acceleration).max() < 1e-10 * scale


def test_matches_scipy_natural_spline_through_the_same_knots(case):
    # a_1 = a_n = 0 is the natural boundary condition: given our knots (extra ones included),
    # SciPy's natural spline must be our spline, and its end velocity must then be zero.
    problem, h = case
    tr = problem.trajectory(h)
    reference = CubicSpline(tr.knot_times, tr.knot_positions, bc_type="natural")
    t = np.linspace(0, tr.duration, 2001)
    s = tr.sample(t)
    scale = 1 + np.abs(tr.knot_positions).max()
    for order, ours in enumerate([s.position, s.velocity, s.acceleration]):
        np.testing.assert_allclose(ours, reference(t, order), atol=1e-8 * scale)
    np.testing.assert_allclose(reference(tr.knot_times[[0, -1]], 1), 0, atol=1e-8 * scale)


def test_continuity_at_knots(case):
    problem, h = case
    tr = problem.trajectory(h)
    inner = tr.knot_times[1:-1]
    eps = 1e-7
    before, after = tr.sample(inner - eps), tr.sample(inner + eps)
    scale = 1 + np.abs(tr.knot_positions).max()
    np.testing.assert_allclose(before.position, after.position, atol=1e-5 * scale)
    np.testing.assert_allclose(before.velocity, after.velocity, atol=1e-5 * scale)
    np.testing.assert_allclose(before.acceleration, after.acceleration, atol=1e-5 * scale)


def test_peaks_match_dense_sampling(case):
    problem, h = case
    e, s = assert_peaks_match_sampling(problem, h, 200_001, upper_rtol=1e-4)
    np.testing.assert_allclose(e.lowest_position, s.position.min(axis=0), rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(e.highest_position, s.position.max(axis=0), rtol=1e-6, atol=1e-6)


def test_derivatives_match_finite_differences(case):
    problem, h = case
    tr = problem.trajectory(h)
    t = np.linspace(0.01, tr.duration - 0.01, 500)
    d = 1e-5
    lo, mid, hi = tr.sample(t - d), tr.sample(t), tr.sample(t + d)
    scale = 1 + np.abs(mid.position).max()
    np.testing.assert_allclose((hi.position - lo.position) / (2 * d), mid.velocity, atol=1e-5 * scale)
    np.testing.assert_allclose((hi.velocity - lo.velocity) / (2 * d), mid.acceleration, atol=1e-5 * scale)


def test_time_scaling_law(case):
    problem, h = case
    base = problem.evaluate(h)
    knots = problem.trajectory(h).knot_positions
    for s in (0.4, 3.0):
        e = problem.evaluate(s * h)
        np.testing.assert_allclose(e.peak_velocity, base.peak_velocity / s, rtol=1e-10)
        np.testing.assert_allclose(e.peak_acceleration, base.peak_acceleration / s**2, rtol=1e-10)
        np.testing.assert_allclose(e.peak_jerk, base.peak_jerk / s**3, rtol=1e-10)
        np.testing.assert_allclose(problem.trajectory(s * h).knot_positions, knots, rtol=1e-10, atol=1e-10)


def test_scale_to_limits_makes_one_limit_exactly_active(case):
    problem, h = case
    e = problem.evaluate(problem.scale_to_limits(h))
    assert e.feasible
    assert abs(e.max_violation) < 1e-12
    assert problem.evaluate(0.999 * problem.scale_to_limits(h)).max_violation > 1e-4


def test_evaluation_feasibility_flag(paper):
    slow = paper.evaluate(np.full(5, 3.0))
    fast = paper.evaluate(np.full(5, 0.5))
    assert slow.feasible and slow.max_violation < 0
    assert not fast.feasible and fast.max_violation > 0
    assert "feasible=False" in repr(fast)
