"""Position limits on real robots: every path of `solve` returns a motion within them where
one is found, infeasible candidates rank by their violation, and a point outside a limit is
never reported as converged or successful."""

import json
from pathlib import Path

import numpy as np
import pytest

import hstraj
from helpers import assert_respects_limits_densely
from hstraj._ipopt import solve_ipopt
from hstraj._result import Result, Status
from hstraj._run import best_of

DATA = Path(__file__).parent / "data"

#: The Franka Panda case of the native-solver issue: panda.urdf of example-robot-data (its
#: seven arm joints' position and velocity limits), acceleration 2x and jerk 10x the velocity
#: limits, via-points 1% inside the position limits from numpy.random.default_rng(0). The
#: default returned 9.537 s with joint 7 at 3.29 rad against its 2.8973 limit; Harmony
#: Search then SLSQP finds a feasible 9.374 s.
PANDA_WAYPOINTS = [
    [0.7777654294858412, 1.0823762442179907, 0.24773358803462875, -0.5193309144504341, 2.0623870517796794,
     0.12482985701402746, 0.6552383556494883],
    [-1.3073140302553996, 1.4261068419853289, 2.47064925354299, -2.9429725808743363, 0.23544616311827893,
     0.47937699335528894, -0.6605612031926085],
    [-2.60667732183534, 0.36843598922387377, 1.7936401046183779, -0.8951628628209618, -1.1373776895102288,
     2.4978889625270866, 2.8235100400456794],
    [-2.745498383903058, 0.792930813897081, -2.823802857175779, -2.5250081904120956, -0.43903669548708724,
     2.411306369462224, 2.730523484991288],
]  # fmt: skip
PANDA_VELOCITY = np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61])


def panda() -> hstraj.Problem:
    return hstraj.Problem(
        PANDA_WAYPOINTS,
        PANDA_VELOCITY,
        2 * PANDA_VELOCITY,
        10 * PANDA_VELOCITY,
        min_position=[-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973],
        max_position=[2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973],
    )


def talos() -> hstraj.Problem:
    """32 joints of TALOS with its URDF's position limits (tests/data; its source inside)."""
    data = json.loads((DATA / "talos_position_limits.json").read_text())
    keys = ("waypoints", "max_velocity", "max_acceleration", "max_jerk", "min_position", "max_position")
    return hstraj.Problem(**{key: data[key] for key in keys}, joint_names=data["joint_names"])


@pytest.mark.parametrize("method", ["auto", "sqp", "ipopt", "hybrid"])
def test_every_method_returns_the_panda_motion_within_its_limits(method):
    r = hstraj.solve(panda(), method=method)
    assert r.feasible, r
    assert_respects_limits_densely(r)
    if method != "sqp":
        # SLSQP alone is only as good as its path: SciPy 1.9's stops at a feasible 132 s
        # ("stopped"), SciPy 1.16's reaches 9.374 s. The guard promises feasibility, the
        # others the optimum.
        assert r.success and r.total_time <= 9.375, r


def test_the_default_keeps_a_whole_body_robot_within_its_limits():
    # The default's SLSQP stalled outside the limits here (9.52 s, infeasible) and IPOPT
    # held them at the knots only; the guard's last fallback, Harmony Search then SLSQP,
    # found a motion within them (40.31 s). With one BLAS thread for every solve, the
    # default's own SLSQP converges within them (38.78 s, as "hybrid"): which path gets
    # there depends on rounding, that one does is the promise.
    p = talos()
    assert p.n_joints == 32
    r = hstraj.solve(p)
    assert r.feasible, r
    assert_respects_limits_densely(r)


def test_a_converged_status_outside_a_limit_becomes_infeasible():
    # A local solver's "converged" at a point outside a position limit (the naive start,
    # 0.07 outside between knots) is never a success.
    p = panda()
    r = Result(p, p.naive_start(), method="ipopt", status="converged", message="IPOPT: Solve_Succeeded")
    assert not r.feasible and r.maxcv > 0.05
    assert r.status == Status.INFEASIBLE and not r.success
    assert "violates a limit" in r.message and "Solve_Succeeded" in r.message


def test_ipopt_holds_the_position_limits_between_knots():
    # On the core's certificates, at its constraint tolerance for position limits, IPOPT
    # reaches the Panda optimum from the naive start within the limits between knots (it
    # held them at the knots only and ended 0.1 rad outside; at its general tolerance it
    # ended 6.8e-9 outside, beyond the package's 1e-9).
    p = panda()
    r = solve_ipopt(p, p.naive_start())
    assert r.feasible and r.success and r.total_time <= 9.375, r.message
    assert_respects_limits_densely(r)


def test_a_feasible_converged_point_keeps_its_status():
    p = hstraj.paper_problem()
    r = Result(p, hstraj.solve(p, method="sqp").x, method="sqp", status="converged")
    assert r.status == Status.CONVERGED and r.success


def test_infeasible_candidates_rank_by_their_violation():
    p = panda()
    outside = Result(p, p.naive_start(), method="sqp", status="stopped")  # 0.07 outside between knots
    assert 0.05 < outside.maxcv < 0.2
    # The same shape 10% faster: shorter, and further outside (its jerk 37% over the limit).
    faster = Result(p, outside.x * 0.9, method="sqp", status="stopped")
    assert faster.total_time < outside.total_time and faster.maxcv > outside.maxcv
    assert best_of([faster, outside]) is outside
    # The same shape 3x slower: the same position overshoot, so the shorter of the two wins.
    slower = Result(p, outside.x * 3, method="sqp", status="stopped")
    assert slower.maxcv == pytest.approx(outside.maxcv, rel=1e-9)
    assert best_of([slower, outside]) is outside
    # Any feasible motion beats every infeasible one, however long.
    feasible = hstraj.solve(p, method="sqp")
    assert best_of([outside, faster, feasible]) is feasible
