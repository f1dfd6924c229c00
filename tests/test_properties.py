"""Property-based tests (hypothesis) over random problems: 1 to 8 joints, 2 to 20 via-points,
random limits and intervals; checked against SciPy's spline and dense sampling."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.interpolate import CubicSpline

import hstraj
from helpers import assert_peaks_match_sampling

finite = dict(allow_nan=False, allow_infinity=False)


@st.composite
def problems(draw):
    joints = draw(st.integers(1, 8))
    points = draw(st.integers(2, 20))
    # On a grid of 1e-9: a joint whose via-points differ by less than 1e-292 is refused
    # (`NumericalRangeError`: f64 has too few digits there), and draws found such joints.
    waypoints = np.round(draw(arrays(float, (points, joints), elements=st.floats(-180, 180, **finite))), 9)
    if np.all(waypoints == waypoints[0]):
        waypoints[-1, 0] += 1.0  # some joint must move
    limits = [draw(arrays(float, joints, elements=st.floats(1.0, 500.0, **finite))) for _ in range(3)]
    intervals = draw(arrays(float, points + 1, elements=st.floats(0.05, 5.0, **finite)))
    return hstraj.Problem(waypoints, *limits), intervals


SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(problems())
def test_spline_interpolates_is_clamped_and_matches_scipy(case):
    problem, h = case
    tr = problem.trajectory(h)
    n = len(tr.knot_times)
    rows = [0] + list(range(2, n - 2)) + [n - 1]
    scale = 1 + np.abs(tr.knot_positions).max() + np.abs(tr.knot_accelerations).max()
    np.testing.assert_allclose(tr.knot_positions[rows], problem.waypoints, atol=1e-9 * scale)
    ends = tr.sample([0.0, tr.duration])
    assert np.abs(ends.velocity).max() <= 1e-8 * scale
    assert np.abs(ends.acceleration).max() <= 1e-8 * scale
    reference = CubicSpline(tr.knot_times, tr.knot_positions, bc_type="natural")
    t = np.linspace(0, tr.duration, 301)
    s = tr.sample(t)
    np.testing.assert_allclose(s.position, reference(t), atol=1e-7 * scale)
    np.testing.assert_allclose(s.velocity, reference(t, 1), atol=1e-6 * scale)


@SETTINGS
@given(problems(), st.floats(0.2, 5.0))
def test_exact_peaks_match_dense_sampling_and_scale(case, s):
    problem, h = case
    e, _ = assert_peaks_match_sampling(problem, h, 20_001, upper_rtol=1e-3)
    scaled = problem.evaluate(s * h)
    np.testing.assert_allclose(scaled.peak_velocity * s, e.peak_velocity, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(scaled.peak_acceleration * s**2, e.peak_acceleration, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(scaled.peak_jerk * s**3, e.peak_jerk, rtol=1e-9, atol=1e-12)


@settings(max_examples=25, deadline=None)
@given(problems(), st.integers(0, 2**32))
def test_every_solve_result_is_feasible_when_sampled(case, seed):
    problem, _ = case
    r = hstraj.solve(problem, method="hs", iterations=1_000, seed=seed)
    assert r.feasible
    tr = r.trajectory
    s = tr.sample(np.union1d(np.linspace(0, tr.duration, 5_001), tr.knot_times))
    slack = 1 + 1e-9
    assert np.all(np.abs(s.velocity).max(axis=0) <= problem.max_velocity * slack)
    assert np.all(np.abs(s.acceleration).max(axis=0) <= problem.max_acceleration * slack)
    assert np.all(np.abs(s.jerk).max(axis=0) <= problem.max_jerk * slack)
