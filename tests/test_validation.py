"""Every bad input is refused with one of hstraj's typed errors (a ValueError; a TypeError too
for a wrong type) whose message names the quantity, the joint or index, and the value, and
whose attributes carry them; no Rust panic reaches Python."""

import numpy as np
import pytest

import hstraj

W = np.array([[0.0, 10.0], [30.0, -5.0], [45.0, 20.0]])  # 3 via-points, 2 joints
V, A, J = [100.0, 90.0], [60.0, 50.0], [70.0, 80.0]


def problem(**changes):
    arguments = dict(waypoints=W, max_velocity=V, max_acceleration=A, max_jerk=J)
    arguments.update(changes)
    return hstraj.Problem(**arguments)


def with_value(array, index, value):
    out = np.array(array, dtype=float)
    out[index] = value
    return out


P = problem()
GOOD_H = np.array([1.0, 1.0, 1.0, 1.0])

CASES = [
    # (id, callable, exception type, fragments the message must contain)
    (
        "nan waypoint",
        lambda: problem(waypoints=with_value(W, (1, 0), np.nan)),
        ValueError,
        ["waypoints", "point 1, joint 0", "nan"],
    ),
    (
        "inf waypoint",
        lambda: problem(waypoints=with_value(W, (2, 1), np.inf)),
        ValueError,
        ["waypoints", "point 2, joint 1", "inf"],
    ),
    (
        "nan velocity limit",
        lambda: problem(max_velocity=[100.0, np.nan]),
        ValueError,
        ["max_velocity", "joint 1", "nan"],
    ),
    ("inf jerk limit", lambda: problem(max_jerk=[np.inf, 1.0]), ValueError, ["max_jerk", "joint 0", "inf"]),
    (
        "zero acceleration limit",
        lambda: problem(max_acceleration=[60.0, 0.0]),
        ValueError,
        ["max_acceleration", "joint 1", "positive", "0"],
    ),
    (
        "negative velocity limit",
        lambda: problem(max_velocity=[-5.0, 90.0]),
        ValueError,
        ["max_velocity", "joint 0", "-5"],
    ),
    ("limit of wrong length", lambda: problem(max_jerk=[1.0, 2.0, 3.0]), ValueError, ["max_jerk", "2", "3"]),
    ("2-D limits", lambda: problem(max_velocity=[[1.0, 2.0]]), ValueError, ["max_velocity", "1-D", "(1, 2)"]),
    ("1-D waypoints", lambda: problem(waypoints=[0.0, 1.0, 2.0]), ValueError, ["waypoints", "2-D", "(3,)"]),
    ("3-D waypoints", lambda: problem(waypoints=np.zeros((3, 2, 2))), ValueError, ["waypoints", "2-D", "(3, 2, 2)"]),
    ("ragged waypoints", lambda: problem(waypoints=[[0.0, 1.0], [2.0]]), ValueError, ["waypoints", "rectangular"]),
    ("text waypoints", lambda: problem(waypoints=[["a", "b"], ["c", "d"]]), TypeError, ["waypoints", "numeric"]),
    (
        "object waypoints",
        lambda: problem(waypoints=np.array([[None, 1], [2, 3]], dtype=object)),
        TypeError,
        ["waypoints", "numeric"],
    ),
    ("complex limit", lambda: problem(max_velocity=[1 + 2j, 1.0]), TypeError, ["max_velocity", "real"]),
    ("string limit", lambda: problem(max_velocity="fast"), TypeError, ["max_velocity", "numeric"]),
    ("one via-point", lambda: problem(waypoints=W[:1]), ValueError, ["waypoints", "at least 2 via-points", "1"]),
    (
        "no joint",
        lambda: problem(waypoints=np.zeros((3, 0)), max_velocity=[], max_acceleration=[], max_jerk=[]),
        ValueError,
        ["joint", "0"],
    ),
    ("nothing moves", lambda: problem(waypoints=np.ones((3, 2))), ValueError, ["no joint moves"]),
    (
        "overflowing waypoints",
        lambda: problem(waypoints=with_value(W, (1, 0), 1e300)),
        ValueError,
        ["overflow", "rescale"],
    ),
    (
        "underflowing limits",
        lambda: problem(max_velocity=[1e-300] * 2, max_acceleration=[1e-300] * 2, max_jerk=[1e-300] * 2),
        ValueError,
        ["overflow", "duration"],
    ),
    (
        "min without max position",
        lambda: problem(min_position=[-90, -90]),
        ValueError,
        ["min_position", "max_position"],
    ),
    (
        "crossed position limits",
        lambda: problem(min_position=[0, 50], max_position=[90, 40]),
        ValueError,
        ["min_position[joint 1]", "50", "40"],
    ),
    (
        "via-point outside position limits",
        lambda: problem(min_position=[-90, -90], max_position=[40, 90]),
        ValueError,
        ["waypoints[point 2, joint 0]", "45", "[-90, 40]"],
    ),
    ("zero time weight", lambda: problem(time_weight=0.0), ValueError, ["time_weight", "positive", "0"]),
    ("negative jerk weight", lambda: problem(jerk_weight=-1.0), ValueError, ["jerk_weight", "-1"]),
    ("nan jerk weight", lambda: problem(jerk_weight=np.nan), ValueError, ["jerk_weight", "finite", "nan"]),
    # intervals
    ("intervals of wrong length", lambda: P.evaluate([1.0, 1.0]), ValueError, ["intervals", "4", "2"]),
    ("zero interval", lambda: P.evaluate([1.0, 0.0, 1.0, 1.0]), ValueError, ["intervals[1]", "positive", "0"]),
    ("negative interval", lambda: P.trajectory([1.0, 1.0, -2.0, 1.0]), ValueError, ["intervals[2]", "-2"]),
    ("nan interval", lambda: P.objective([np.nan, 1.0, 1.0, 1.0]), ValueError, ["intervals[0]", "finite", "nan"]),
    ("inf interval", lambda: P.evaluate([1.0, 1.0, 1.0, np.inf]), ValueError, ["intervals[3]", "inf"]),
    ("2-D intervals", lambda: P.evaluate(np.ones((2, 2))), ValueError, ["intervals", "1-D"]),
    # sampling
    ("time before the start", lambda: P.trajectory(GOOD_H).sample([-0.1]), ValueError, ["t[0]", "-0.1", "[0, 4]"]),
    ("time after the end", lambda: P.trajectory(GOOD_H).sample([0.0, 4.5]), ValueError, ["t[1]", "4.5"]),
    ("nan time", lambda: P.trajectory(GOOD_H).sample([np.nan]), ValueError, ["t[0]", "nan"]),
    ("bad dt", lambda: P.trajectory(GOOD_H).sample_uniform(0.0), ValueError, ["dt", "0"]),
    # solve settings
    (
        "zero iterations",
        lambda: hstraj.solve(P, method="hs", iterations=0),
        ValueError,
        ["iterations", "[1, 2^63)", "0"],
    ),
    ("negative iterations", lambda: hstraj.solve(P, method="hs", iterations=-5), ValueError, ["iterations", "-5"]),
    (
        "float iterations",
        lambda: hstraj.solve(P, method="hs", iterations=1e5),
        TypeError,
        ["iterations", "integer", "100000.0"],
    ),
    ("bool iterations", lambda: hstraj.solve(P, method="hs", iterations=True), TypeError, ["iterations", "integer"]),
    ("hmcr above 1", lambda: hstraj.solve(P, method="hs", hmcr=1.2), ValueError, ["hmcr", "[0, 1]", "1.2"]),
    ("negative par", lambda: hstraj.solve(P, method="hs", par=-0.1), ValueError, ["par", "[0, 1]", "-0.1"]),
    ("par_final above 1", lambda: hstraj.solve(P, par_final=3), ValueError, ["par_final", "3"]),
    ("zero harmony memory", lambda: hstraj.solve(P, method="hs", hms=0), ValueError, ["hms", "[1, 100000]", "0"]),
    ("zero bandwidth", lambda: hstraj.solve(P, method="hs", bw=0.0), ValueError, ["bw", "0"]),
    ("nan bandwidth", lambda: hstraj.solve(P, method="hs", bw=np.nan), ValueError, ["bw", "nan"]),
    (
        "final bandwidth above start",
        lambda: hstraj.solve(P, method="hs", bw=0.01, bw_final=0.1),
        ValueError,
        ["bw_final", "0.1"],
    ),
    ("negative seed", lambda: hstraj.solve(P, method="hs", seed=-1), ValueError, ["seed", "-1"]),
    ("huge seed", lambda: hstraj.solve(P, method="hs", seed=2**64), ValueError, ["seed", str(2**64)]),
    ("zero runs", lambda: hstraj.solve(P, method="hs", runs=0), ValueError, ["runs", "0"]),
    (
        "unknown method",
        lambda: hstraj.solve(P, method="newton"),
        ValueError,
        ["method", "'newton'", "'hs'", "'sqp'", "'hybrid'"],
    ),
    (
        "unknown variant",
        lambda: hstraj.solve(P, method="hs", variant="jazz"),
        ValueError,
        ["variant", "'jazz'", "'classic'"],
    ),
    (
        "unknown constraints",
        lambda: hstraj.solve(P, method="hs", constraints="soft"),
        ValueError,
        ["constraints", "'soft'"],
    ),
    ("crossed bounds", lambda: hstraj.solve(P, method="hs", bounds=(1.0, 0.5)), ValueError, ["lower", "1"]),
    (
        "bounds of three",
        lambda: hstraj.solve(P, method="hs", bounds=(0.1, 0.5, 1.0)),
        ValueError,
        ["bounds", "(lower, upper)"],
    ),
    (
        "zero penalty weight",
        lambda: hstraj.solve(P, method="hs", constraints="penalty", penalty_weight=0.0),
        ValueError,
        ["penalty_weight", "(0, inf)", "0"],
    ),
    ("x0 for hs", lambda: hstraj.solve(P, method="hs", x0=GOOD_H), ValueError, ["x0", "sqp"]),
    ("x0 of wrong length", lambda: hstraj.solve(P, method="sqp", x0=[1.0, 1.0]), ValueError, ["x0", "4", "2"]),
    ("negative x0", lambda: hstraj.solve(P, method="sqp", x0=[1.0, -1.0, 1.0, 1.0]), ValueError, ["x0[1]", "-1"]),
    ("not a problem", lambda: hstraj.solve({"waypoints": W}), TypeError, ["hstraj.Problem", "dict"]),
    ("compare seeds", lambda: hstraj.compare(P, seeds=0, verbose=False), ValueError, ["seeds", "0"]),
    # Refused before any solve (it ran out of memory building the list of seeds).
    (
        "compare seeds beyond the maximum",
        lambda: hstraj.compare(P, seeds=2**70, verbose=False),
        ValueError,
        ["seeds", "[1, 10000]", "1180591620717411303424"],
    ),
    (
        "x0 of wrong length for ipopt",
        lambda: hstraj.solve(P, method="ipopt", x0=[1.0, 1.0]),
        ValueError,
        ["x0", "4", "2"],
    ),
    (
        "negative x0 for ipopt",
        lambda: hstraj.solve(P, method="ipopt", x0=[1.0, -1.0, 1.0, 1.0]),
        ValueError,
        ["x0[1]", "-1"],
    ),
    ("hms for ipopt", lambda: hstraj.solve(P, method="ipopt", hms=3), ValueError, ["hms", "does not apply", "ipopt"]),
    ("x0 for hybrid", lambda: hstraj.solve(P, method="hybrid", x0=GOOD_H), ValueError, ["x0", "hybrid"]),
    # options that do not apply to the method
    ("hms for sqp", lambda: hstraj.solve(P, method="sqp", hms=0), ValueError, ["hms", "does not apply", "sqp"]),
    ("time limit for sqp", lambda: hstraj.solve(P, method="sqp", time_limit=1.0), ValueError, ["time_limit", "sqp"]),
    (
        "penalty weight without penalty",
        lambda: hstraj.solve(P, method="hs", penalty_weight=5.0),
        ValueError,
        ["penalty_weight", "penalty", "5"],
    ),
    (
        "zero time limit",
        lambda: hstraj.solve(P, method="hs", time_limit=0.0),
        ValueError,
        ["time_limit", "positive", "0"],
    ),
    (
        "config of another type",
        lambda: hstraj.solve(P, method="hs", config={"hms": 3}),
        TypeError,
        ["config", "HarmonyConfig", "dict"],
    ),
    ("config with a bad setting", lambda: hstraj.HarmonyConfig(hmcr=2.0), ValueError, ["hmcr", "[0, 1]", "2"]),
    ("config with a string count", lambda: hstraj.HarmonyConfig(hms="10"), TypeError, ["hms", "integer", "'10'"]),
]


@pytest.mark.parametrize("call,error,fragments", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_refused_with_a_message_naming_the_culprit(call, error, fragments):
    with pytest.raises(error) as caught:
        call()
    assert type(caught.value).__name__ != "PanicException"
    assert isinstance(caught.value, hstraj.HstrajError), type(caught.value)
    message = str(caught.value)
    for fragment in fragments:
        # Case-blind for NaN: Rust writes "NaN", Python "nan".
        assert fragment.lower() in message.lower(), f"{fragment!r} not in {message!r}"


def test_scalar_limits_apply_to_every_joint():
    p = problem(max_velocity=100.0, max_acceleration=60, max_jerk=np.float32(70.0))
    assert p.max_velocity.tolist() == [100.0, 100.0] and p.max_jerk.tolist() == [70.0, 70.0]


def test_a_joint_that_stays_still_is_fine():
    p = problem(waypoints=np.column_stack([W[:, 0], np.full(3, 5.0)]))
    r = hstraj.solve(p, method="hs", iterations=5_000)
    assert r.feasible and np.all(np.isfinite(r.intervals))
    assert r.evaluation.peak_velocity[1] == 0.0


def test_inputs_are_copied_and_read_only():
    w = W.copy()
    p = problem(waypoints=w)
    w[0, 0] = 99.0
    assert p.waypoints[0, 0] == 0.0
    with pytest.raises(ValueError):
        p.waypoints[0, 0] = 1.0


ATTRIBUTE_CASES = [
    # (id, callable, class, quantity, index, joint, value)
    (
        "negative limit",
        lambda: problem(max_velocity=[-5.0, 90.0]),
        hstraj.InvalidArgumentError,
        "max_velocity",
        0,
        0,
        -5.0,
    ),
    (
        "nan waypoint",
        lambda: problem(waypoints=with_value(W, (1, 0), np.nan)),
        hstraj.InvalidArgumentError,
        "waypoints",
        (1, 0),
        0,
        None,
    ),
    ("wrong length", lambda: problem(max_jerk=[1.0, 2.0, 3.0]), hstraj.InvalidArgumentError, "max_jerk", None, None, 3),
    (
        "unknown variant",
        lambda: hstraj.HarmonyConfig(variant="jazz"),
        hstraj.InvalidArgumentError,
        "variant",
        None,
        None,
        "jazz",
    ),
    ("huge seed", lambda: hstraj.HarmonyConfig(seed=2**64), hstraj.InvalidArgumentError, "seed", None, None, 2**64),
    ("zero interval", lambda: P.evaluate([1.0, 0.0, 1.0, 1.0]), hstraj.InvalidArgumentError, "intervals", 1, None, 0.0),
    ("late time", lambda: P.trajectory(GOOD_H).sample([0.0, 4.5]), hstraj.InvalidArgumentError, "t", 1, None, 4.5),
    (
        "nothing moves",
        lambda: problem(waypoints=np.ones((3, 2))),
        hstraj.InfeasibleProblemError,
        "waypoints",
        None,
        None,
        None,
    ),
    (
        "outside limits",
        lambda: problem(min_position=[-90, -90], max_position=[40, 90]),
        hstraj.InfeasibleProblemError,
        "waypoints",
        (2, 0),
        0,
        45.0,
    ),
    (
        "overflow",
        lambda: problem(waypoints=with_value(W, (1, 0), 1e300)),
        hstraj.NumericalRangeError,
        None,
        None,
        None,
        None,
    ),
    (
        # A joint moving in numbers below f64's normal range (its spline would round its
        # positions to 5e-324): a motion it times broke its jerk limit by 12%.
        "subnormal span",
        lambda: problem(waypoints=[[0.0, 0.0], [5e-324, 10.0], [0.0, 20.0]]),
        hstraj.NumericalRangeError,
        None,
        None,
        None,
        None,
    ),
    (
        "string limit",
        lambda: problem(max_velocity="fast"),
        hstraj.ArgumentTypeError,
        "max_velocity",
        None,
        None,
        "fast",
    ),
]


@pytest.mark.parametrize(
    "call,cls,quantity,index,joint,value", [c[1:] for c in ATTRIBUTE_CASES], ids=[c[0] for c in ATTRIBUTE_CASES]
)
def test_errors_carry_the_quantity_index_joint_and_value(call, cls, quantity, index, joint, value):
    with pytest.raises(cls) as caught:
        call()
    err = caught.value
    assert type(err) is cls
    if value is not None and isinstance(value, float) and np.isnan(value):
        assert np.isnan(err.value)
    elif value is not None:
        assert err.value == value
    assert (err.quantity, err.index, err.joint) == (quantity, index, joint)


def test_errors_pickle_with_their_attributes():
    import pickle

    with pytest.raises(hstraj.InvalidArgumentError) as caught:
        problem(max_velocity=[-5.0, 90.0])
    back = pickle.loads(pickle.dumps(caught.value))
    assert type(back) is hstraj.InvalidArgumentError and str(back) == str(caught.value)
    assert (back.quantity, back.index, back.joint, back.value) == ("max_velocity", 0, 0, -5.0)


def test_type_errors_are_also_type_errors_and_invalid_arguments():
    assert issubclass(hstraj.ArgumentTypeError, TypeError) and issubclass(
        hstraj.ArgumentTypeError, hstraj.InvalidArgumentError
    )
    for cls in (hstraj.InvalidArgumentError, hstraj.InfeasibleProblemError, hstraj.NumericalRangeError):
        assert issubclass(cls, hstraj.HstrajError) and issubclass(cls, ValueError)


@pytest.mark.parametrize("setting", ["variant", "constraints"])
def test_a_long_wrong_name_is_cut_in_the_message(setting):
    with pytest.raises(hstraj.InvalidArgumentError, match=f"{setting} must be one of") as caught:
        hstraj.HarmonyConfig(**{setting: "x" * 10_000})
    assert len(str(caught.value)) < 300
