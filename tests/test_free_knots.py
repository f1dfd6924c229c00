"""Free knots through the Python API: validation, the layout, the reference optima of the
paper's problem reached by the default method and feasible under dense sampling, every
method, exports, and the continuation's invariance."""

import json
import pickle

import numpy as np
import pytest

import hstraj
from helpers import assert_respects_limits_densely
from hstraj import _continuation, _strategies
from hstraj._continuation import INSERTIONS, insert_knots
from hstraj._run import Run, Status

#: Reference optima of the paper's problem with e free knots per via-interval (problem.md).
REFERENCE = {1: 7.874780, 2: 7.713157, 3: 7.670445, 4: 7.664579}


def assert_feasible_densely(result):
    assert_respects_limits_densely(result, samples=200_001)


@pytest.fixture(scope="module")
def paper_free():
    return {e: hstraj.solve(hstraj.paper_problem().with_free_knots(e)) for e in REFERENCE}


@pytest.mark.parametrize("e", sorted(REFERENCE))
def test_the_default_method_reaches_the_reference_optimum(paper_free, e):
    r = paper_free[e]
    assert r.method == "hybrid" and r.success
    # The chain starts from the default's own solve of the spline without free knots (its
    # short search and SLSQP), not from a 200,000-iteration search.
    assert r.settings["iterations"] == _strategies.AUTO_HS_ITERATIONS
    assert r.total_time == pytest.approx(REFERENCE[e], rel=1e-6)
    assert_feasible_densely(r)
    # The continuation's record: every level no slower than the one before.
    record = r.settings["continuation_total_times"]
    assert len(record) == e + 1 and all(b <= a * (1 + 1e-9) for a, b in zip(record, record[1:]))


def test_free_knot_results_carry_their_positions(paper_free):
    r = paper_free[2]
    p = r.problem
    assert p.free_knots == (2, 2, 2) and p.n_free == 6 and p.n_knots == 12
    assert r.free_positions.shape == (6, 6) and r.intervals.shape == (11,)
    assert np.array_equal(r.x, np.concatenate([r.intervals, r.free_positions.ravel()]))
    tr = r.trajectory
    kinds = tr.knot_kinds
    assert list(kinds) == ["via", "extra", "free", "free", "via", "free", "free", "via", "free", "free", "extra", "via"]
    # Every knot in time order: the via-points where they belong, the free knots at theirs.
    np.testing.assert_allclose(tr.knot_positions[kinds == "via"], p.waypoints, atol=1e-9)
    np.testing.assert_allclose(tr.knot_positions[kinds == "free"], r.free_positions, atol=1e-9)
    np.testing.assert_allclose(tr.sample(tr.knot_times[kinds == "free"]).position, r.free_positions, atol=1e-9)


def test_free_knot_results_round_trip(paper_free, tmp_path):
    r = paper_free[1]
    back = hstraj.Result.from_json_text(r.to_json())
    assert back == r and np.array_equal(back.free_positions, r.free_positions)
    assert pickle.loads(pickle.dumps(r)) == r
    assert pickle.loads(pickle.dumps(r.problem)) == r.problem
    rows = r.trajectory.to_csv(tmp_path / "s.csv", dt=0.05)
    assert rows == len(r.trajectory.sample_uniform(0.05))
    msg = r.trajectory.to_joint_trajectory()
    assert len(msg["points"]) == r.problem.n_knots
    json.dumps(msg)


@pytest.mark.parametrize("rule", sorted(INSERTIONS))
def test_inserting_a_knot_on_the_curve_leaves_the_motion_unchanged(paper_free, rule):
    # The continuation's premise: a knot inserted at the spline's own position there leaves
    # the spline as it was (same duration, same states everywhere).
    r = paper_free[1]
    target = r.problem.with_free_knots(2)
    z = insert_knots(r, target, rule)
    assert z[: target.n_intervals].sum() == pytest.approx(r.total_time, rel=1e-12)
    before = r.trajectory
    after = target.trajectory(z[: target.n_intervals], z[target.n_intervals :].reshape(target.n_free, 6))
    t = np.linspace(0, before.duration, 1001)
    a, b = before.sample(t), after.sample(np.minimum(t, after.duration))
    for q in ("position", "velocity", "acceleration"):
        np.testing.assert_allclose(getattr(b, q), getattr(a, q), atol=1e-7)


@pytest.mark.slow
def test_every_method_works_with_free_knots():
    p = hstraj.paper_problem().with_free_knots(1)
    hs = hstraj.solve(p, method="hs", iterations=20_000)
    assert hs.method == "hs" and hs.feasible and hs.free_positions.shape == (3, 6)
    assert hs.total_time > REFERENCE[1]  # honest: the search alone does not reach it
    for method in ("sqp", "ipopt"):
        r = hstraj.solve(p, method=method)
        assert r.method == method and r.total_time == pytest.approx(REFERENCE[1], rel=1e-6)
        assert_feasible_densely(r)
    # A start of the intervals alone puts the free knots at their default positions.
    r = hstraj.solve(p, method="ipopt", x0=np.ones(p.n_intervals))
    assert r.feasible


@pytest.mark.parametrize(
    "e, moving, limited",
    [(1, False, False), (2, False, False), (3, False, False), (3, True, False), (2, False, True), (2, True, True)],
)
def test_random_starts_join_the_last_level_up_to_two_free_knots(e, moving, limited, monkeypatch):
    """The portfolio's size by level (`_continuation.RANDOM_UP_TO`): every level solves the
    naive start and the three insertions; the last adds `RANDOM_STARTS` for every local
    solver and `NATIVE_RANDOM_STARTS` for the native method alone, with up to two free knots
    per interval only (beyond, measured, they never won at rest and were most of the work);
    in motion the native ones at every count (there they won by up to 12%). At rest with
    position limits the random starts are solved natively with nothing after them, and no
    native extras join (`randoms_unfollowed`: measured, they never won there)."""
    seen = []
    solve_level = _continuation.solve_level

    def spy(level, starts, local, extra=(), unfollowed=()):
        seen.append((level.free_knots, len(starts), len(extra), len(unfollowed)))
        return solve_level(level, starts, local, extra, unfollowed)

    monkeypatch.setattr(_continuation, "solve_level", spy)
    start = {"start_velocity": [10.0, -5.0]} if moving else {}
    limits = {"min_position": [-40.0, -40.0], "max_position": [50.0, 50.0]} if limited else {}
    p = hstraj.Problem(
        [[0.0, 0.0], [30.0, -20.0], [10.0, 25.0]], [80, 60], [60, 90], [100, 70], free_knots=e, **start, **limits
    )
    r = hstraj.solve(p)
    assert r.success and r.problem.free_knots == (e, e)
    plain, few = 1 + len(INSERTIONS), e <= _continuation.RANDOM_UP_TO
    randoms = _continuation.RANDOM_STARTS if few else 0
    unfollowed = randoms if limited and not moving else 0
    last = (
        plain + randoms - unfollowed,
        _continuation.NATIVE_RANDOM_STARTS if (few and not unfollowed) or moving else 0,
        unfollowed,
    )
    assert seen == [((k, k), plain, 0, 0) for k in range(1, e)] + [((e, e), *last)]


def test_unfollowed_starts_count_but_nothing_follows_them(monkeypatch):
    """`solve_level`'s `unfollowed` starts: solved by the native method with the others, in one
    call; their results among the level's whether they converged or not; neither `COUNTED`
    nor IPOPT from them."""
    paper = hstraj.paper_problem()
    w = paper.waypoints
    p = hstraj.Problem(
        w,
        paper.max_velocity,
        paper.max_acceleration,
        paper.max_jerk,
        min_position=w.min(0) - 2,
        max_position=w.max(0) + 2,
    ).with_free_knots(1)
    calls = []
    native_runs = _continuation.native_runs

    def unconverged(level, starts, *options):
        # Every solve reported as not converged, so that whatever follows a start runs.
        calls.append((len(starts), options[0].inertia if options else "signs"))
        return [(run, False) for run, _ in native_runs(level, starts, *options)]

    monkeypatch.setattr(_continuation, "native_runs", unconverged)
    monkeypatch.setattr(_continuation._ipopt, "available", lambda: False)
    randoms = _continuation.random_starts(p, 3)
    results = _continuation.solve_level(p, [p.naive_start()], "native", unfollowed=randoms)
    assert calls == [(4, "signs"), (1, "count")], "only the followed start goes on"
    assert len(results) == 5 and all(r.method == "native" for r in results)


@pytest.mark.slow
def test_position_limits_hold_with_free_knots():
    base = hstraj.paper_problem()
    lo, hi = base.waypoints.min(axis=0) - 1.0, base.waypoints.max(axis=0) + 1.0
    p = hstraj.Problem(
        base.waypoints,
        base.max_velocity,
        base.max_acceleration,
        base.max_jerk,
        min_position=lo,
        max_position=hi,
        free_knots=1,
    )
    r = hstraj.solve(p)
    assert r.feasible and r.evaluation.max_violation <= hstraj.FEASIBILITY_TOLERANCE
    assert_feasible_densely(r)
    assert np.all(r.free_positions >= lo - 1e-9) and np.all(r.free_positions <= hi + 1e-9)


def test_the_time_jerk_objective_with_free_knots():
    base = hstraj.paper_problem()
    p = hstraj.Problem(
        base.waypoints, base.max_velocity, base.max_acceleration, base.max_jerk, jerk_weight=0.01, free_knots=1
    )
    r = hstraj.solve(p, method="ipopt")
    assert r.feasible
    without = hstraj.solve(p.with_free_knots(0), method="ipopt")
    assert r.fun <= without.fun * (1 + 1e-9)


def test_uneven_counts_and_the_layout():
    p = hstraj.paper_problem().with_free_knots([0, 2, 1])
    assert p.free_knots == (0, 2, 1) and p.n_free == 3
    assert list(p.knot_kinds) == ["via", "extra", "via", "free", "free", "via", "free", "extra", "via"]
    assert p.default_free_positions.shape == (3, 6)
    r = hstraj.solve(p)
    assert r.feasible and r.total_time < 8.530954


@pytest.mark.parametrize(
    "value,error,fragment",
    [
        (-1, hstraj.InvalidArgumentError, "free_knots[0]"),
        ([1, 1], hstraj.InvalidArgumentError, "free_knots must have length 3"),
        ([1, 1, 2000], hstraj.InvalidArgumentError, "[0, 1000]"),
        # Beyond 64 bits: the range error, not an OverflowError from the binding.
        (2**70, hstraj.InvalidArgumentError, "free_knots[0] must be in [0, 1000], got 1.18"),
        ([0, -(2**70), 0], hstraj.InvalidArgumentError, "free_knots[1] must be in [0, 1000], got -1.18"),
        (np.uint64(2**64 - 1), hstraj.InvalidArgumentError, "free_knots[0] must be in [0, 1000]"),
        (1.5, hstraj.ArgumentTypeError, "integer"),
        ("2", hstraj.ArgumentTypeError, "free_knots"),
        (True, hstraj.ArgumentTypeError, "integer"),
    ],
)
def test_bad_free_knots_are_refused(value, error, fragment):
    with pytest.raises(error) as caught:
        hstraj.paper_problem().with_free_knots(value)
    assert fragment in str(caught.value)
    assert caught.value.quantity == "free_knots"


def test_bad_free_positions_are_refused():
    p = hstraj.paper_problem().with_free_knots(1)
    h = np.ones(p.n_intervals)
    with pytest.raises(hstraj.InvalidArgumentError, match="free_positions must have length 18"):
        p.evaluate(h, np.zeros((2, 6)))
    with pytest.raises(hstraj.InvalidArgumentError, match=r"free_positions\[point 1, joint 2\] must be finite"):
        bad = np.zeros((3, 6))
        bad[1, 2] = np.nan
        p.evaluate(h, bad)
    with pytest.raises(
        hstraj.InvalidArgumentError,
        match=r"x0 must have length 8 or 26 \(the intervals, or the intervals then the free positions\), got 9",
    ):
        hstraj.solve(p, method="sqp", x0=np.ones(p.n_intervals + 1))


@pytest.mark.slow
def test_compare_handles_free_knots():
    c = hstraj.compare(hstraj.paper_problem().with_free_knots(1), seeds=1, verbose=False)
    assert c.paper is None  # the paper's figures are for its own spline
    assert c.best_total_time == pytest.approx(REFERENCE[1], rel=1e-6)
    assert c["hybrid (HS 200,000, then continuation)"].feasible


@pytest.mark.parametrize("free_knots", [2, 4])
def test_harmony_search_with_free_knots_starts_from_the_papers_spline(free_knots):
    # The search over free positions starts from the motion of a search of the paper's
    # spline (a tenth of the iterations, same seed), so it is never slower than that; from a
    # random memory it ended at 12.2 s and 20.7 s here, against 8.53 s without free knots.
    paper = hstraj.paper_problem()
    p = paper.with_free_knots(free_knots)
    r = hstraj.solve(p, method="hs", iterations=20_000, seed=1)
    pre = hstraj.solve(paper, method="hs", iterations=2_000, seed=1)
    assert r.feasible and r.problem == p and r.free_positions.shape == (3 * free_knots, 6)
    assert r.total_time <= pre.total_time * (1 + 1e-9)
    assert r.total_time < 8.6
    assert r.nit == 22_000 and "spline without free knots" in r.settings["start"]
    assert_feasible_densely(r)
    # Ctrl-C and time limits reach both searches: a time limit ends with a motion of p.
    limited = hstraj.solve(p, method="hs", iterations=10**11, time_limit=0.2)
    assert limited.status == "time_limit" and limited.problem == p and limited.feasible


def test_problem_insert_knots_is_a_warm_start_for_more_knots_and_refuses_other_targets():
    p = hstraj.paper_problem()
    r = hstraj.solve(p)
    target = p.with_free_knots([0, 2, 1])
    z = p.insert_knots(r.intervals, None, target, rule="first")
    assert z.shape == (target.n_variables,)
    assert z[: target.n_intervals].sum() == pytest.approx(r.total_time, rel=1e-14)
    started = hstraj.solve(target, method="sqp", x0=z)
    assert started.total_time <= r.total_time * (1 + 1e-12)
    with pytest.raises(hstraj.ArgumentTypeError, match="target must be an hstraj.Problem"):
        p.insert_knots(r.intervals, None, "target")
    with pytest.raises(hstraj.InvalidArgumentError, match="rule must be one of"):
        p.insert_knots(r.intervals, None, target, rule="middle")
    with pytest.raises(hstraj.ArgumentTypeError, match="rule must be a str"):
        p.insert_knots(r.intervals, None, target, rule=3)
    with pytest.raises(hstraj.InvalidArgumentError, match="at least as many free knots") as err:
        target.insert_knots(z[: target.n_intervals], z[target.n_intervals :].reshape(3, 6), p)
    assert err.value.quantity == "target"
    with pytest.raises(hstraj.InvalidArgumentError, match="same via-points"):
        p.insert_knots(r.intervals, None, hstraj.Problem(p.waypoints[::-1], 100, 100, 100, free_knots=1))


def test_a_converged_solve_at_the_carried_motion_to_rounding_is_the_levels_result():
    """`_continuation.solved_unless_shorter`: the previous level's motion, carried, wins over
    the level's solves only where it is shorter than every converged one by more than
    `ROUNDING`; a solve that converged back to it (as long to rounding) is the result, and
    its status says it converged."""
    level = hstraj.paper_problem().with_free_knots(1)
    z = level.naive_start()
    kept = _continuation.carried(level, z)
    again = Run(level, z, method="native", status=Status.CONVERGED, message="converged")
    assert again.total_time == kept.total_time and again.success and not kept.success
    assert _continuation.solved_unless_shorter([again], kept) is again
    # A solve that did not converge, as long to rounding, is not taken for it.
    stopped = Run(level, z * (1 + 1e-13), method="native", status=Status.STOPPED, message="at its cap")
    assert stopped.total_time > kept.total_time
    assert _continuation.solved_unless_shorter([stopped], kept) is kept
    # Nor is the converged one where it is the longer by more than rounding.
    longer = Run(level, z * (1 + 1e-9), method="native", status=Status.CONVERGED, message="converged")
    assert _continuation.solved_unless_shorter([longer], kept) is kept
    # One unit in the last place longer, it is.
    close = Run(level, z * (1 + 1e-13), method="native", status=Status.CONVERGED, message="converged")
    assert _continuation.solved_unless_shorter([close], kept) is close


def test_knot_insertion_halves_the_split_intervals_exactly():
    """`Problem.insert_knots` keeps this motion's intervals and halves each split one exactly
    (`knots::Intervals::Halved`), where knots have nearly merged too; the continuation's
    starts keep the knot times' differences, within 1e-12 of them (measured the better
    starts), which here round (0.1 + 0.7 - 0.1 is not 0.7)."""
    p = hstraj.paper_problem()
    h = np.array([0.1, 0.7, 0.3, 7.39e-4, 0.6])
    target = p.with_free_knots(1)
    exact = p.insert_knots(h, None, target)[: target.n_intervals]
    halves = [0.1, 0.35, 0.35, 0.15, 0.15, 7.39e-4 / 2, 7.39e-4 / 2, 0.6]
    assert exact.tolist() == halves
    run = Run(p, h, method="sqp", status=Status.CONVERGED, message="converged")
    starts = insert_knots(run, target)[: target.n_intervals]
    assert np.allclose(starts, halves, rtol=1e-12, atol=0) and starts.tolist() != halves
    assert insert_knots(run, target, exact=True)[: target.n_intervals].tolist() == halves


def test_each_level_carries_the_previous_levels_motion_exactly(monkeypatch):
    """The candidate that keeps a level from ending worse than the one before is the
    previous level's best with the new knots inserted exactly (`carried`, `insert_knots(...,
    exact=True)`): with the knot times' rounding, a motion whose knots had nearly merged
    violated a limit there and ranked below longer solves."""
    bests, carried = [], []
    keep = _continuation.solved_unless_shorter

    def spy(results, kept):
        carried.append(kept.x)
        bests.append(keep(results, kept))
        return bests[-1]

    monkeypatch.setattr(_continuation, "solved_unless_shorter", spy)
    p = hstraj.Problem([[0.0, 0.0], [30.0, -20.0], [10.0, 25.0]], [80, 60], [60, 90], [100, 70], free_knots=2)
    hstraj.solve(p)
    assert len(carried) == 2
    assert np.array_equal(carried[1], insert_knots(bests[0], p, exact=True))
