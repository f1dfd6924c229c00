"""Via-point tolerances: the `via_tolerance` keyword and its shapes and checks, every method
(feasible under dense sampling, each via-point passed inside its box, no slower than exact
passage for the default), the local methods' agreement, a tolerant motion as the exact
motion through the positions it passes, zero tolerances as exact passage bit for bit, and
the tolerances in files, JSON, pickle, batches, re-planning and plots."""

import json
import pickle

import numpy as np
import pytest

import hstraj
from helpers import METHODS, assert_respects_limits_densely, random_problem, solve_with, with_limits

PAPER = hstraj.paper_problem()


def tolerant(problem: hstraj.Problem, tolerance) -> hstraj.Problem:
    return problem.with_via_tolerance(tolerance)


def assert_passes_within_the_boxes(result):
    """Sampled at its via knots, the motion is at `via_positions`, each within its box (and
    exactly at the via-points without a tolerance)."""
    p, tr = result.problem, result.trajectory
    at_vias = tr.sample(tr.knot_times[p.knot_kinds == "via"]).position
    np.testing.assert_allclose(at_vias, result.via_positions, rtol=0, atol=1e-9)
    offset = np.abs(result.via_positions - p.waypoints)
    assert np.all(offset <= p.via_tolerance * (1 + 1e-12) + 1e-12)
    assert np.all(offset[p.via_tolerance == 0] == 0)


CASES = {
    "paper, 2 degrees": tolerant(PAPER, 2.0),
    "paper, free knots, 5 degrees": tolerant(PAPER.with_free_knots(1), 5.0),
    "random 3 x 5, per joint": tolerant(random_problem(7, 3, 5), [1.0, 4.0, 0.0]),
    # Limits 1 degree outside the via-points: the boxes are cut to them.
    "paper, position limits": tolerant(with_limits(PAPER, 1.0), 3.0),
}


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("method", METHODS)
def test_every_method_passes_every_via_point_within_its_box_and_every_limit(case, method):
    result = solve_with(CASES[case], method)
    assert result.feasible, result.message
    assert_respects_limits_densely(result)
    assert_passes_within_the_boxes(result)
    if method == "auto":
        assert result.success, result.message
        # Never slower than exact passage: the default starts from its motion.
        assert result.total_time <= result.settings["exact_total_time"] * (1 + 1e-12)


def test_a_tolerance_shortens_the_motion_and_the_local_methods_agree():
    problem = tolerant(PAPER, 5.0)
    exact = hstraj.solve(PAPER)
    sqp = hstraj.solve(problem, "sqp")
    assert sqp.total_time < exact.total_time * (1 - 1e-4)
    if hstraj._ipopt.available():
        ipopt = hstraj.solve(problem, "ipopt")
        assert abs(ipopt.total_time - sqp.total_time) < 1e-6 * sqp.total_time
    # Some box is active at the optimum: a tolerance that did not bind would not shorten it.
    offset = np.abs(sqp.via_positions - PAPER.waypoints)[1:-1]
    assert np.isclose(offset.max(), 5.0, rtol=1e-6)


def test_a_tolerant_motion_is_the_exact_motion_through_its_via_positions():
    problem = tolerant(random_problem(3, 4, 6), 3.0)
    rng = np.random.default_rng(0)
    via = problem.waypoints + rng.uniform(-3.0, 3.0, problem.waypoints.shape) * (problem.via_tolerance > 0)
    h = rng.uniform(0.3, 2.0, problem.n_intervals)
    exact = hstraj.Problem(via, problem.max_velocity, problem.max_acceleration, problem.max_jerk)
    mine, theirs = problem.evaluate(h, via_positions=via), exact.evaluate(h)
    np.testing.assert_allclose(mine.peak_velocity, theirs.peak_velocity, rtol=1e-12)
    np.testing.assert_allclose(mine.peak_jerk, theirs.peak_jerk, rtol=1e-12)
    t = np.linspace(0, float(np.sum(h)), 1001)
    np.testing.assert_allclose(
        problem.trajectory(h, via_positions=via).sample(t).position, exact.trajectory(h).sample(t).position, atol=1e-9
    )


def test_the_shapes_of_a_tolerance():
    m, n = PAPER.waypoints.shape
    rows = tolerant(PAPER, 2.0).via_tolerance
    assert rows.shape == (m, n) and not rows.flags.writeable
    np.testing.assert_array_equal(rows[[0, -1]], 0.0)
    np.testing.assert_array_equal(rows[1:-1], 2.0)
    per_joint = tolerant(PAPER, np.arange(6.0)).via_tolerance
    np.testing.assert_array_equal(per_joint[1], np.arange(6.0))
    given = np.full((m, n), 1.5)
    np.testing.assert_array_equal(tolerant(PAPER, given).via_tolerance, given)  # the ends too
    assert tolerant(PAPER, given).n_positions == m * n
    np.testing.assert_array_equal(PAPER.via_tolerance, 0.0)
    assert PAPER.n_positions == 0 and PAPER.tolerant_entries.size == 0


@pytest.mark.parametrize(
    ("value", "error", "words"),
    [
        (-1.0, hstraj.InvalidArgumentError, r"via_tolerance\[point 1, joint 0\] must be in \[0, inf\)"),
        (np.nan, hstraj.InvalidArgumentError, "must be finite"),
        ([1.0, 2.0], hstraj.InvalidArgumentError, "one per joint"),
        (np.ones((3, 6)), hstraj.InvalidArgumentError, r"shape \(4, 6\)"),
        (True, TypeError, "bool"),
        ("2", TypeError, "via_tolerance"),
        (np.ones((1, 4, 6)), TypeError, "via_tolerance"),
    ],
)
def test_a_bad_tolerance_is_refused_naming_it(value, error, words):
    with pytest.raises(error, match=words):
        tolerant(PAPER, value)


def test_a_via_position_outside_its_box_is_refused_naming_the_point_and_joint():
    problem = tolerant(PAPER, 2.0)
    h = np.ones(problem.n_intervals)
    via = problem.waypoints.copy()
    via[2, 4] += 2.5
    with pytest.raises(hstraj.InvalidArgumentError, match=r"via_positions\[point 2, joint 4\] = .* lies outside"):
        problem.evaluate(h, via_positions=via)
    via = problem.waypoints.copy()
    via[0, 1] += 0.5  # the first via-point has no tolerance
    with pytest.raises(hstraj.InvalidArgumentError, match=r"via_positions\[point 0, joint 1\] = .* must equal"):
        problem.trajectory(h, via_positions=via)
    with pytest.raises(hstraj.InvalidArgumentError, match="shape"):
        problem.evaluate(h, via_positions=via[:2])


def test_zero_tolerances_are_exact_passage_bit_for_bit():
    zero = tolerant(PAPER, 0.0)
    assert zero == PAPER and zero.to_dict() == PAPER.to_dict() and zero.n_variables == PAPER.n_variables
    a = hstraj.solve(zero, "hs", seed=0, iterations=20_000)
    b = hstraj.solve(PAPER, "hs", seed=0, iterations=20_000)
    assert a.x.tobytes() == b.x.tobytes()
    np.testing.assert_array_equal(a.via_positions, PAPER.waypoints)


def test_tolerances_survive_dict_pickle_files_json_and_free_knots(tmp_path):
    problem = CASES["random 3 x 5, per joint"]
    assert hstraj.Problem.from_dict(problem.to_dict()) == problem
    assert pickle.loads(pickle.dumps(problem)) == problem
    assert problem.with_free_knots(2).via_tolerance.tobytes() == problem.via_tolerance.tobytes()
    assert "via tolerances" in repr(problem) and "via_tolerance" not in PAPER.to_dict()
    path = tmp_path / "tolerant.json"
    path.write_text(json.dumps(problem.to_dict()))
    from hstraj._io import load_problem_file

    loaded, _, _ = load_problem_file(path)
    assert loaded == problem
    result = hstraj.solve(problem, "sqp")
    again = hstraj.Result.from_json_text(result.to_json())
    assert again.problem == problem and again.x.tobytes() == result.x.tobytes()
    np.testing.assert_array_equal(again.via_positions, result.via_positions)
    assert pickle.loads(pickle.dumps(result.trajectory)).via_positions.tobytes() == result.via_positions.tobytes()


def test_a_batch_plans_tolerant_motions():
    problems = [CASES["paper, 2 degrees"], PAPER, CASES["random 3 x 5, per joint"]]
    for problem, result in zip(problems, hstraj.solve_many(problems, method="sqp")):
        assert result.problem == problem and result.feasible
        assert_passes_within_the_boxes(result)


def test_continuing_a_tolerant_motion_keeps_the_remaining_tolerances():
    problem = CASES["paper, 2 degrees"]
    result = hstraj.solve(problem, "sqp")
    rest = hstraj.Problem.continuing(result.trajectory, 1.0)
    np.testing.assert_array_equal(rest.via_tolerance[0], 0.0)  # the state, exact
    np.testing.assert_array_equal(rest.via_tolerance[1:], problem.via_tolerance[1:])
    replanned = hstraj.solve(rest, "sqp")
    assert replanned.feasible
    assert_passes_within_the_boxes(replanned)


def test_the_plot_draws_a_box_per_tolerant_via_point(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.patches import Rectangle

    result = hstraj.solve(CASES["paper, 2 degrees"], "sqp")
    figure = result.plot(tmp_path / "tolerant.png")
    boxes = [p for axis in figure.axes for p in axis.patches if isinstance(p, Rectangle) and p.get_gid() == "via box"]
    # One per intermediate via-point and joint, on the position panels.
    assert len(boxes) == 2 * 6
    assert (tmp_path / "tolerant.png").stat().st_size > 0


@pytest.mark.parametrize("method", ["auto", "hs"])
def test_a_huge_tolerance_leaves_the_via_points_free_and_the_arithmetic_finite(method):
    # Boxes of 1e300: Harmony Search searches each within its joint's window (the box's
    # width would overflow), and the motion goes straight from the start to the goal.
    problem = tolerant(PAPER, 1e300)
    result = hstraj.solve(problem, method, **({"iterations": 5_000} if method == "hs" else {}))
    assert result.feasible and np.all(np.isfinite(result.x))
    assert result.total_time < hstraj.solve(PAPER).total_time
    assert_respects_limits_densely(result)


def test_the_exports_carry_the_motion_through_its_via_positions(tmp_path):
    result = hstraj.solve(CASES["paper, 2 degrees"], "sqp")
    tr, p = result.trajectory, result.problem
    points = tr.to_joint_trajectory()["points"]  # sampled at the knots
    at_vias = np.array([points[k]["positions"] for k in np.flatnonzero(p.knot_kinds == "via")])
    np.testing.assert_allclose(at_vias, result.via_positions, rtol=0, atol=1e-9)
    rows = tr.to_csv(tmp_path / "tolerant.csv", dt=0.01)
    table = np.loadtxt(tmp_path / "tolerant.csv", delimiter=",", skiprows=1)
    assert table.shape[0] == rows
    np.testing.assert_allclose(table[:, 1], tr.sample(table[:, 0]).position[:, 0], atol=1e-9)


def test_the_default_converges_on_a_tolerant_free_knot_problem_in_motion():
    # Within the boxes the native method stopped at its iteration cap from the exact
    # motion (9.830305 s) and IPOPT converged higher (9.838998): the default runs the native
    # method again from the best end point, which converges there.
    from test_end_states import moving

    rng = np.random.default_rng(5)
    rng.integers(1, 5), rng.integers(2, 6)  # the random case's draws of its shape, (3, 5)
    tolerance = rng.uniform(0, 10, (5, 3)) * (rng.uniform(size=(5, 3)) < 0.7)
    problem = moving(tolerant(random_problem(105, 3, 5), tolerance).with_free_knots(1), 5, 0.3)
    result = hstraj.solve(problem)
    assert result.success, result.message
    assert result.total_time < 9.8304
    assert_passes_within_the_boxes(result)
