"""What the Python tests share: random problems, position limits around the via-points, and
the independent checks of a motion (dense sampling against the limits and the exact peaks).
Imported by the tests as `helpers`; `conftest.py` keeps only the fixtures."""

import numpy as np
import pytest

import hstraj

#: The paper's formulation's global optimum on its problem (s): README, "Results".
PAPER_OPTIMUM = 8.530954416844


#: Every method of `solve`, with the settings the tests run it with (short searches).
METHODS = {
    "auto": {},
    "hs": {"iterations": 20_000},
    "sqp": {},
    "ipopt": {},
    "hybrid": {"iterations": 20_000},
}


def solve_with(problem: hstraj.Problem, method: str):
    """`solve(problem, method)` with the tests' settings of `METHODS` (skipped for "ipopt"
    where casadi is not installed)."""
    if method == "ipopt" and not hstraj._ipopt.available():
        pytest.skip("casadi is not installed")
    return hstraj.solve(problem, method, **METHODS[method])


def random_problem(seed: int, n_joints: int, n_points: int, **kwargs) -> hstraj.Problem:
    rng = np.random.default_rng(seed)
    return hstraj.Problem(
        rng.uniform(-180, 180, size=(n_points, n_joints)),
        rng.uniform(20, 200, n_joints),
        rng.uniform(20, 200, n_joints),
        rng.uniform(20, 200, n_joints),
        **kwargs,
    )


def with_limits(problem: hstraj.Problem, margin: float, **kwargs) -> hstraj.Problem:
    """`problem` with position limits `margin` outside its via-points' range per joint
    (`kwargs` replace other settings, `jerk_weight=` say)."""
    w = problem.waypoints
    settings = dict(
        min_position=w.min(axis=0) - margin,
        max_position=w.max(axis=0) + margin,
        free_knots=problem.free_knots,
        **kwargs,
    )
    return hstraj.Problem(w, problem.max_velocity, problem.max_acceleration, problem.max_jerk, **settings)


def random_intervals(seed: int, problem: hstraj.Problem) -> np.ndarray:
    return np.random.default_rng(seed + 1000).uniform(0.2, 3.0, problem.n_intervals)


def assert_respects_limits_densely(result, samples=100_001):
    """Every limit holds (to 1e-9) on a dense uniform sampling of the result's motion,
    position limits included."""
    problem = result.problem  # a Result or a back end's Run: the trajectory from the problem
    tr = problem.trajectory(result.intervals, result.free_positions, result.via_positions)
    s = tr.sample(np.linspace(0, tr.duration, samples))
    slack = 1 + 1e-9
    assert np.all(np.abs(s.velocity).max(axis=0) <= problem.max_velocity * slack)
    assert np.all(np.abs(s.acceleration).max(axis=0) <= problem.max_acceleration * slack)
    assert np.all(np.abs(s.jerk).max(axis=0) <= problem.max_jerk * slack)
    if problem.min_position is not None:
        span = problem.max_position - problem.min_position
        assert np.all(s.position.min(axis=0) >= problem.min_position - 1e-9 * span)
        assert np.all(s.position.max(axis=0) <= problem.max_position + 1e-9 * span)


def assert_peaks_match_sampling(problem, h, samples, upper_rtol):
    """The exact peaks bound the sampled ones and are approached by them within `upper_rtol`.
    The samples are spread evenly over each interval, knots included (acceleration peaks at
    knots; an interior velocity peak is missed by jerk * (dt/2)^2 / 2, so a short interval
    needs as many samples as a long one). Returns the evaluation and the samples."""
    e = problem.evaluate(h)
    tr = problem.trajectory(h)
    per_interval = max(samples // len(h), 50)
    times = np.concatenate([np.linspace(a, b, per_interval) for a, b in zip(tr.knot_times[:-1], tr.knot_times[1:])])
    s = tr.sample(np.clip(times, 0.0, tr.duration))
    for exact, sampled in [
        (e.peak_velocity, np.abs(s.velocity).max(axis=0)),
        (e.peak_acceleration, np.abs(s.acceleration).max(axis=0)),
        (e.peak_jerk, np.abs(s.jerk).max(axis=0)),
    ]:
        assert np.all(exact >= sampled * (1 - 1e-9) - 1e-9)
        assert np.all(exact <= sampled * (1 + upper_rtol) + 1e-9)
    return e, s


CASES = [(hstraj.paper_problem(), np.array([0.7, 2.1, 3.0, 1.8, 0.9]))] + [
    (p, random_intervals(s, p))
    for s, (joints, points) in enumerate([(1, 2), (2, 3), (3, 5), (7, 8), (4, 20)])
    for p in [random_problem(s, joints, points)]
]
