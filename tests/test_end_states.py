"""Motions that start and end in motion: the Problem keywords and their checks, every method
(feasible under dense sampling, starting and ending in the given states, through every
via-point), zero states as rest bit for bit, `Trajectory.state`, `Problem.from_state` and
`Problem.continuing` (re-planning from mid-motion)."""

import pickle

import numpy as np
import pytest

import hstraj
from helpers import METHODS, assert_respects_limits_densely, random_problem, solve_with, with_limits
from hstraj import _strategies
from hstraj._problem import END_STATES


def moving(problem: hstraj.Problem, seed: int, fraction: float = 0.6) -> hstraj.Problem:
    """`problem` with random end states each joint can hold: accelerations within `fraction`
    of a bound that leaves the velocity room, velocities within `fraction` of that room."""
    rng = np.random.default_rng(seed)
    vc, ac, jc = problem.max_velocity, problem.max_acceleration, problem.max_jerk
    states = {}
    for side in ("start", "end"):
        a = rng.uniform(-fraction, fraction, problem.n_joints) * np.minimum(ac, np.sqrt(vc * jc))
        room = vc - a * a / (2 * jc)
        states[f"{side}_velocity"] = rng.uniform(-fraction, fraction, problem.n_joints) * room
        states[f"{side}_acceleration"] = a
    arguments = {**problem._arguments(), **states}
    return hstraj.Problem(**arguments)


def assert_meets_the_states(result):
    """The motion starts and ends in its problem's states and passes every via-point."""
    p, tr = result.problem, result.trajectory
    start, end = tr.state(0.0), tr.state(tr.duration)
    for got, want in [
        (start.velocity, p.start_velocity),
        (start.acceleration, p.start_acceleration),
        (end.velocity, p.end_velocity),
        (end.acceleration, p.end_acceleration),
    ]:
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9 * (1 + np.abs(want).max()))
    vias = tr.knot_positions[p.knot_kinds == "via"]
    np.testing.assert_allclose(vias, p.waypoints, rtol=0, atol=1e-9)


PAPER = hstraj.paper_problem()
CASES = {
    "paper": moving(PAPER, 1),
    "paper, free knots": moving(PAPER, 2).with_free_knots(1),
    "random 3 x 5": moving(random_problem(7, 3, 5), 3),
    # Limits 20 degrees outside the via-points, and states each joint can brake within them.
    "paper, position limits": moving(with_limits(PAPER, 20.0), 4, fraction=0.2),
}


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("method", METHODS)
def test_every_method_meets_the_end_states_within_every_limit(case, method):
    result = solve_with(CASES[case], method)
    # A local method from the naive start may stop short of an optimum (SLSQP on a line
    # search); every result is feasible, and the default's converged.
    assert result.feasible, result.message
    if method == "auto":
        assert result.success, result.message
    assert_respects_limits_densely(result)
    assert_meets_the_states(result)


def test_the_local_methods_agree_in_motion():
    problem = CASES["paper"]
    sqp = hstraj.solve(problem, "sqp")
    default = hstraj.solve(problem)
    assert default.total_time <= sqp.total_time + 1e-9
    if hstraj._ipopt.available():
        ipopt = hstraj.solve(problem, "ipopt")
        assert abs(ipopt.total_time - sqp.total_time) < 1e-6 * sqp.total_time


def test_zero_states_are_the_problem_at_rest_bit_for_bit():
    zeros = hstraj.Problem(
        PAPER.waypoints,
        PAPER.max_velocity,
        PAPER.max_acceleration,
        PAPER.max_jerk,
        start_velocity=0,
        start_acceleration=[0.0] * 6,
        end_velocity=0.0,
    )
    assert zeros == PAPER and zeros.at_rest
    assert zeros.to_dict() == PAPER.to_dict()
    a = hstraj.solve(zeros, "hs", seed=0, iterations=20_000)
    b = hstraj.solve(PAPER, "hs", seed=0, iterations=20_000)
    assert a.x.tobytes() == b.x.tobytes()
    np.testing.assert_array_equal(zeros.start_velocity, np.zeros(6))


@pytest.mark.parametrize(
    ("keyword", "value", "error", "words"),
    [
        ("start_velocity", [0, 0, 101, 0, 0, 0], hstraj.InvalidArgumentError, "exceeds max_velocity[joint 2] = 100"),
        ("end_acceleration", [0, 0, 0, -71, 0, 0], hstraj.InvalidArgumentError, "exceeds max_acceleration"),
        ("start_velocity", [0, 0, np.nan, 0, 0, 0], hstraj.InvalidArgumentError, "must be finite"),
        ("end_velocity", [0, 0, 0], hstraj.InvalidArgumentError, "length 6"),
    ],
)
def test_a_state_beyond_a_limit_is_refused_naming_the_joint_and_value(keyword, value, error, words):
    with pytest.raises(error) as caught:
        hstraj.Problem(PAPER.waypoints, PAPER.max_velocity, PAPER.max_acceleration, PAPER.max_jerk, **{keyword: value})
    assert words in str(caught.value)
    assert caught.value.quantity == keyword


def test_a_state_no_jerk_limited_motion_can_hold_is_infeasible():
    # Joint 0: 95 of its 100 deg/s, accelerating at 50 deg/s^2 with jerk 60 deg/s^3: the
    # acceleration carries the velocity on by 50^2 / 120 = 20.8 deg/s before it can stop.
    with pytest.raises(hstraj.InfeasibleProblemError) as caught:
        hstraj.Problem(
            PAPER.waypoints,
            PAPER.max_velocity,
            PAPER.max_acceleration,
            PAPER.max_jerk,
            start_velocity=[95, 0, 0, 0, 0, 0],
            start_acceleration=[50, 0, 0, 0, 0, 0],
        )
    assert caught.value.joint == 0 and caught.value.quantity == "start_velocity"
    assert "max_jerk[joint 0]" in str(caught.value)


def test_a_start_state_that_cannot_stop_within_a_position_limit_is_infeasible():
    # Joint 0 starts 5 deg above its lower limit: from 10 deg/s towards it the brake needs
    # 3.9 deg, from 15 deg/s 7.1 (`ends::braking_extreme`).
    limited = with_limits(PAPER, 5.0)
    arguments = limited._arguments()
    hstraj.Problem(**{**arguments, "start_velocity": [-10, 0, 0, 0, 0, 0]})
    with pytest.raises(hstraj.InfeasibleProblemError) as caught:
        hstraj.Problem(**{**arguments, "start_velocity": [-15, 0, 0, 0, 0, 0]})
    assert "min_position[joint 0]" in str(caught.value) and caught.value.joint == 0
    assert "  " not in str(caught.value)


def test_a_bool_is_not_a_state():
    with pytest.raises(hstraj.HstrajError):
        hstraj.Problem(PAPER.waypoints, PAPER.max_velocity, PAPER.max_acceleration, PAPER.max_jerk, end_velocity=True)


def test_states_survive_dict_pickle_files_and_free_knots(tmp_path):
    problem = CASES["paper"]
    assert hstraj.Problem.from_dict(problem.to_dict()) == problem
    assert pickle.loads(pickle.dumps(problem)) == problem
    assert problem.with_free_knots(2).start_velocity.tobytes() == problem.start_velocity.tobytes()
    assert "in motion" in repr(problem)
    import json

    path = tmp_path / "moving.json"
    path.write_text(json.dumps(problem.to_dict()))
    from hstraj._io import load_problem_file

    loaded, _, _ = load_problem_file(path)
    assert loaded == problem
    for name in END_STATES:
        assert not getattr(loaded, name).flags.writeable
        assert name not in PAPER.to_dict()  # at rest, the dict of before
    result = hstraj.solve(problem, "sqp")
    again = hstraj.Result.from_json_text(result.to_json())
    assert again.problem == problem and again.x.tobytes() == result.x.tobytes()


def test_a_batch_plans_motions_in_motion():
    problems = [CASES["paper"], PAPER, CASES["random 3 x 5"]]
    results = hstraj.solve_many(problems, method="sqp")
    for problem, result in zip(problems, results):
        assert result.problem == problem and result.feasible
        assert_meets_the_states(result)


def test_the_state_of_a_trajectory_is_its_sample():
    result = hstraj.solve(PAPER, "sqp")
    tr = result.trajectory
    state = tr.state(3.0)
    sample = tr.sample(3.0)
    assert state.time == 3.0
    np.testing.assert_array_equal(state.position, sample.position[0])
    np.testing.assert_array_equal(state.velocity, sample.velocity[0])
    np.testing.assert_array_equal(state.acceleration, sample.acceleration[0])
    assert not state.velocity.flags.writeable
    with pytest.raises(hstraj.InvalidArgumentError):
        tr.state(tr.duration + 1.0)


def test_a_motion_from_a_state_starts_in_it():
    tr = hstraj.solve(PAPER, "sqp").trajectory
    state = tr.state(2.5)
    problem = hstraj.Problem.from_state(
        state, PAPER.waypoints[2:], PAPER.max_velocity, PAPER.max_acceleration, PAPER.max_jerk
    )
    np.testing.assert_array_equal(problem.waypoints[0], state.position)
    np.testing.assert_array_equal(problem.start_velocity, state.velocity)
    result = hstraj.solve(problem)
    assert result.success
    assert_meets_the_states(result)
    assert_respects_limits_densely(result)
    with pytest.raises(hstraj.HstrajError):
        hstraj.Problem.from_state(
            state, PAPER.waypoints[2:], PAPER.max_velocity, PAPER.max_acceleration, PAPER.max_jerk, start_velocity=0
        )
    with pytest.raises(hstraj.HstrajError):
        hstraj.Problem.from_state(state.position, PAPER.waypoints, PAPER.max_velocity, 1, 1)


@pytest.mark.slow
def test_continuing_a_motion_keeps_its_remaining_via_points_and_settings():
    source = with_limits(PAPER, 5.0).with_free_knots([1, 2, 1])
    result = hstraj.solve(source, "sqp")
    tr = result.trajectory
    via_times = tr.knot_times[source.knot_kinds == "via"]
    # Between the second and the third via-point: two remain, in the interval of 2 free knots.
    t = 0.5 * (via_times[1] + via_times[2])
    problem = hstraj.Problem.continuing(tr, t)
    assert problem.n_points == 3
    np.testing.assert_array_equal(problem.waypoints[1:], source.waypoints[2:])
    assert problem.free_knots == (2, 1)
    np.testing.assert_array_equal(problem.min_position, source.min_position)
    state = tr.state(t)
    np.testing.assert_array_equal(problem.start_acceleration, state.acceleration)
    # A via-point's own time counts as passed.
    assert hstraj.Problem.continuing(tr, float(via_times[1])).n_points == 3
    assert hstraj.Problem.continuing(tr, t, free_knots=0).n_free == 0
    with pytest.raises(hstraj.InvalidArgumentError):
        hstraj.Problem.continuing(tr, tr.duration)
    with pytest.raises(hstraj.HstrajError):
        hstraj.Problem.continuing(tr, t, speed=2)


@pytest.mark.slow
def test_re_planning_the_rest_of_a_motion_from_mid_motion_is_no_longer():
    """The rest of a motion is a motion of the continuing problem when that has as many
    knots: cut the paper's e = 1 optimum at 3 s (inside its second via-interval, which keeps
    its free knot and the next via-point) and re-plan with 2 free knots per interval."""
    original = hstraj.solve(PAPER.with_free_knots(1))
    cut = 3.0
    problem = hstraj.Problem.continuing(original.trajectory, cut, free_knots=2)
    replanned = hstraj.solve(problem)
    assert replanned.success
    assert replanned.total_time <= original.total_time - cut + 1e-9
    assert_meets_the_states(replanned)
    state, start = original.trajectory.state(cut), replanned.trajectory.state(0.0)
    for got, want in [(start.position, state.position), (start.velocity, state.velocity)]:
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)


@pytest.mark.parametrize(
    ("problem", "cut"),
    [
        (PAPER.with_free_knots([2, 1, 0]), 1.0),  # in the first via-interval, between knots
        (PAPER.with_free_knots(1), 4.0),  # in the middle
        (PAPER, 7.0),  # in the last, only the goal left
        (CASES["paper, free knots"].with_via_tolerance(3.0), 2.0),  # in motion, tolerant
    ],
)
def test_the_remainder_of_a_motion_is_the_same_motion_as_a_start_of_the_continuing_problem(problem, cut):
    tr = hstraj.solve(problem, "sqp").trajectory
    for extra in (0, 1):  # as many free knots as the motion has left, and one more
        rest = hstraj.Problem.continuing(tr, cut)
        if extra:
            rest = rest.with_free_knots([e + 1 for e in rest.free_knots])
        x0 = tr.remainder(cut, rest)
        n = rest.n_intervals
        free, via = rest.split_positions(x0[n:])
        mine = rest.trajectory(x0[:n], free, via)
        assert mine.duration == pytest.approx(tr.duration - cut, rel=1e-12)
        t = np.linspace(0.0, mine.duration, 1001)
        np.testing.assert_allclose(mine.sample(t).position, tr.sample(t + cut).position, rtol=0, atol=1e-9)
        np.testing.assert_allclose(mine.sample(t).velocity, tr.sample(t + cut).velocity, rtol=0, atol=1e-7)


def test_the_remainders_intervals_are_the_motions_own_and_their_exact_halves():
    """Past the cut, the remainder's intervals are the motion's own to the bit, and where the
    problem has more knots their exact halves (differences of knot times, as before, missed
    them by rounding: with knots nearly merged the same motion could then miss a limit)."""
    tr = hstraj.solve(PAPER.with_free_knots(1), "sqp").trajectory

    def exact_pieces(x0, rest, cut_piece):
        pieces = x0[: rest.n_intervals].tolist()
        assert sum(pieces) == pytest.approx(tr.duration - cut, rel=1e-14)
        whole = {*tr.intervals.tolist(), cut_piece}
        return all(any(p * 2**k in whole for k in range(4)) for p in pieces)

    # In an interval (the rest's first via-interval has an extra knot more than the motion
    # there: a piece halved), at a knot, and with one more free knot per via-interval.
    for cut, free_knots in [
        (0.5 * (tr.knot_times[3] + tr.knot_times[4]), None),
        (tr.knot_times[4], None),
        (tr.knot_times[4], 2),
    ]:
        rest = hstraj.Problem.continuing(tr, cut)
        if free_knots is not None:
            rest = rest.with_free_knots(free_knots)
        cut_piece = tr.knot_times[4] - cut if cut < tr.knot_times[4] else tr.intervals[4]
        assert exact_pieces(tr.remainder(cut, rest), rest, cut_piece)


def test_the_remainder_needs_the_problem_that_continues_the_motion():
    tr = hstraj.solve(PAPER.with_free_knots(1), "sqp").trajectory
    rest = hstraj.Problem.continuing(tr, 3.0)
    moved = rest.waypoints.copy()
    moved[-1] += 1.0
    with pytest.raises(hstraj.InvalidArgumentError, match="does not continue this motion"):
        tr.remainder(3.0, hstraj.Problem(**{**rest._arguments(), "waypoints": moved}))
    with pytest.raises(hstraj.InvalidArgumentError, match="does not continue this motion"):
        tr.remainder(2.0, rest)
    with pytest.raises(hstraj.InvalidArgumentError, match="give it more free knots"):
        tr.remainder(3.0, rest.with_free_knots(0))
    with pytest.raises(TypeError):
        tr.remainder(3.0, "rest")


@pytest.mark.slow
def test_the_free_knot_default_in_motion_starts_from_the_default_without_free_knots():
    """In motion the continuation starts from the default's own solve of the spline without
    free knots (its 10,000-iteration search and SLSQP), not from "hybrid"'s 200,000-iteration
    search, which costs seconds there (no closed-form time scaling): the same motion here."""
    p = moving(PAPER.with_free_knots(1), 0)
    r, hybrid = hstraj.solve(p), hstraj.solve(p, method="hybrid")
    assert r.method == "hybrid" and r.success and r.settings["start"] == "continuation"
    assert r.settings["iterations"] == _strategies.AUTO_HS_ITERATIONS and "strategy" in r.settings
    assert hybrid.settings["iterations"] == hstraj.HarmonyConfig().iterations
    assert r.total_time == pytest.approx(hybrid.total_time, rel=1e-9)
    assert_meets_the_states(r)
    # With search settings given, the default is "hybrid" with them, in motion too.
    assert hstraj.solve(p, iterations=5_000).settings["iterations"] == 5_000


@pytest.mark.slow
def test_the_default_from_the_remainder_is_never_longer_than_carrying_on():
    """Cut at 1 s, the default alone re-plans the paper's e = 1 motion slower than its rest
    (it finds another local optimum); given the rest as x0, never."""
    original = hstraj.solve(PAPER.with_free_knots(1))
    rest = hstraj.Problem.continuing(original.trajectory, 1.0)
    x0 = original.trajectory.remainder(1.0, rest)
    replanned = hstraj.solve(rest, x0=x0)
    assert replanned.success and replanned.feasible
    assert replanned.total_time <= original.total_time - 1.0 + 1e-9
    assert replanned.settings["x0"] in ("from x0", "the default's own point")
    assert_meets_the_states(replanned)
    with pytest.raises(hstraj.InvalidArgumentError, match="x0 must have length"):
        hstraj.solve(rest, x0=x0[:-1])


def test_the_state_at_an_end_is_the_problems_own_and_a_motion_from_it_is_at_rest():
    tr = hstraj.solve(PAPER, "sqp").trajectory
    start, end = tr.state(0.0), tr.state(tr.duration)
    assert start.position.tobytes() == PAPER.waypoints[0].tobytes()
    assert end.position.tobytes() == PAPER.waypoints[-1].tobytes()
    for state in (start, end):
        assert not state.velocity.any() and not state.acceleration.any()
        assert not state.position.flags.writeable
    again = hstraj.Problem.from_state(
        start, PAPER.waypoints[1:], PAPER.max_velocity, PAPER.max_acceleration, PAPER.max_jerk
    )
    assert again == PAPER and again.at_rest
    moving_end = hstraj.solve(CASES["paper"], "sqp").trajectory.state(0.0)
    assert moving_end.velocity.tobytes() == CASES["paper"].start_velocity.tobytes()
