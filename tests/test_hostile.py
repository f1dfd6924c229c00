"""The failures a hostile-user probe found (issue 17), one test per class of bug: resource
bombs, aborts, errors that are not `HstrajError`, values taken that should be refused. Each
test failed on the code before its fix."""

import re

import numpy as np
import pytest

import hstraj
from hstraj import InvalidArgumentError
from hstraj._files import MAX_FILE_BYTES

P = hstraj.paper_problem()


@pytest.fixture(scope="module")
def trajectory():
    return hstraj.solve(P).trajectory


# -- sampling that cannot fit raises, before allocating (it aborted the interpreter) ------


@pytest.mark.parametrize(
    "export",
    [
        lambda t, tmp: t.to_csv(tmp / "x.csv", dt=t.duration / 9.9e8),
        lambda t, tmp: t.to_joint_trajectory(dt=1e-7),
        lambda t, tmp: t.sample_uniform(1e-300),
        lambda t, tmp: t.to_joint_trajectory(dt=t.duration / 1e6),
    ],
)
def test_sampling_that_cannot_fit_names_dt_the_count_and_the_bytes(trajectory, tmp_path, export):
    with pytest.raises(
        InvalidArgumentError, match=r"dt = .* asks for [\d.e+]+ samples \(.*B\).*use a larger dt"
    ) as err:
        export(trajectory, tmp_path)
    assert err.value.quantity == "dt"


def test_an_astronomical_sample_count_is_stated_by_its_exponent(trajectory):
    # It was printed in full: dt as 300 decimals and the count as 294 digits.
    with pytest.raises(InvalidArgumentError) as err:
        trajectory.sample_uniform(1e-300)
    message = str(err.value)
    assert re.match(r"dt = 1e-300 asks for \d\.\de\d+ samples \(", message)
    assert len(message) < 200


def test_too_many_sample_times_raise_before_allocating(trajectory):
    with pytest.raises(InvalidArgumentError, match=r"asks for 600000000 sample values \(19.2 GB\)"):
        trajectory.sample(np.zeros(100_000_000))


def test_a_rosbag_that_cannot_fit_raises_before_writing(trajectory, tmp_path):
    pytest.importorskip("rosbags")
    with pytest.raises(InvalidArgumentError, match="dt = "):
        trajectory.to_rosbag(tmp_path / "bag", dt=trajectory.duration / 9.9e8)
    assert not (tmp_path / "bag").exists()


def test_sampling_within_the_budget_still_works(trajectory):
    # 100,000 samples at 6 joints: 20 MB.
    assert len(trajectory.sample_uniform(trajectory.duration / 99_999.5)) == 100_001


# -- Harmony Search with free knots is never slower than its start ------------------------


def test_harmony_search_at_the_most_free_knots_is_never_slower_than_its_start():
    # The start (the pre-search's motion with 1000 knots per interval inserted on it) has
    # intervals 390 times apart, more than the search's interval ratios span: clamped into
    # them it was a 466.9 s motion, returned as the result.
    problem = P.with_free_knots(1000)
    result = hstraj.solve(problem, method="hs", iterations=2000, seed=0)
    pre_search = hstraj.solve(P, method="hs", iterations=200, seed=0)
    assert result.feasible
    assert result.total_time <= pre_search.total_time * (1 + 1e-12)


# -- robot files: bounded, strict, and every failure an HstrajError ------------------------

EXAMPLES = __import__("pathlib").Path(__file__).resolve().parent.parent / "examples"
J = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
W = np.array([[0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0], [0.6, -1.0, 1.6, -2.2, -1.5708, 0.6]])
URDF = (EXAMPLES / "ur5e.urdf").read_text()


def yaml_bomb() -> str:
    levels = "abcdefghi"
    lines = ["a: &a [x,x,x,x,x,x,x,x,x]"]
    for previous, name in zip(levels, levels[1:]):
        lines.append(f"{name}: &{name} [{','.join(['*' + previous] * 9)}]")
    lines.append("joint_limits: {shoulder_pan_joint: *i}")
    return "\n".join(lines) + "\n"


def limits_file(tmp_path, text, name="joint_limits.yaml"):
    path = tmp_path / name
    path.write_bytes(text.encode() if isinstance(text, str) else text)
    return path


def test_a_yaml_alias_bomb_is_refused_at_once_with_a_short_message(tmp_path):
    path = limits_file(tmp_path, yaml_bomb())
    assert path.stat().st_size < 400  # 9^9 = 387 million x's once expanded
    with pytest.raises(InvalidArgumentError, match="aliases") as err:
        hstraj.Problem.from_robot(W, J, joint_limits=path, max_jerk=15)
    assert len(str(err.value)) < 500 and "\n" not in str(err.value)


@pytest.mark.parametrize("value", ["abc", "''", ".nan", ".inf", "0x10"])
def test_an_angle_tag_on_a_non_number_is_an_hstraj_error(tmp_path, value):
    text = f"joint_limits:\n  shoulder_pan_joint:\n    has_velocity_limits: true\n    max_velocity: !degrees {value}\n"
    with pytest.raises(InvalidArgumentError, match="!degrees needs a decimal number"):
        hstraj.Problem.from_robot(
            W, J, joint_limits=limits_file(tmp_path, text), max_jerk=15, urdf=EXAMPLES / "ur5e.urdf"
        )


@pytest.mark.parametrize("name", ["joint_limits.yaml", "robot.urdf"])
def test_a_non_utf8_or_oversized_file_is_an_hstraj_error(tmp_path, name):
    bad = limits_file(tmp_path, b"joint_limits:\n  \xff\xfe: {}\n", name)
    kind = "joint_limits" if name.endswith(".yaml") else "urdf"
    with pytest.raises(InvalidArgumentError, match="not UTF-8|not valid XML"):
        hstraj.Problem.from_robot(W, J, **{kind: bad}, max_jerk=15)
    big = limits_file(tmp_path, b" " * (MAX_FILE_BYTES + 1), "big_" + name)
    with pytest.raises(InvalidArgumentError, match="MiB a file may be"):
        hstraj.Problem.from_robot(W, J, **{kind: big}, max_jerk=15)


def test_a_yaml_error_is_one_line(tmp_path):
    path = limits_file(tmp_path, "joint_limits: !!python/object/apply:os.system ['true']\n")
    with pytest.raises(InvalidArgumentError, match="not valid YAML") as err:
        hstraj.Problem.from_robot(W, J, joint_limits=path, max_jerk=15)
    assert "\n" not in str(err.value)


def test_a_path_that_is_not_a_path_is_a_type_error_of_hstraj():
    with pytest.raises(hstraj.ArgumentTypeError, match="urdf must be a path"):
        hstraj.Problem.from_robot(W, J, urdf=5, max_jerk=15)


def urdf_with(tmp_path, old, new):
    assert old in URDF
    path = tmp_path / "robot.urdf"
    path.write_text(URDF.replace(old, new, 1))
    return path


PAN = '<joint name="shoulder_pan_joint" type="revolute">'


@pytest.mark.parametrize(
    "old, new, match",
    [
        (PAN, PAN.replace("shoulder_pan", "shoulder_lift"), "'shoulder_lift_joint' is defined twice"),
        (PAN, PAN.replace("revolute", "banana"), "has type 'banana'"),
        (PAN, PAN.replace("revolute", "spherical"), "has type 'spherical'"),
        (PAN, PAN.replace(' type="revolute"', ""), "has no type"),
        ("</joint>", '<mimic joint="elbow_joint"/></joint>', "mimics joint 'elbow_joint'"),
        ('velocity="3.141592653589793"', 'velocity="0"', "'shoulder_pan_joint' has a velocity limit of 0.0 in"),
    ],
)
def test_urdf_quirks_are_refused_naming_the_joint_and_the_file(tmp_path, old, new, match):
    path = urdf_with(tmp_path, old, new)
    with pytest.raises(InvalidArgumentError, match=match) as err:
        hstraj.Problem.from_robot(W, J, urdf=path, max_jerk=15, max_acceleration=3.0)
    assert "defined twice" in match or "robot.urdf" in str(err.value)


def test_a_limit_with_only_an_upper_bound_has_the_urdf_default_lower_bound(tmp_path):
    path = urdf_with(tmp_path, 'lower="-6.283185307179586" upper="6.283185307179586"', 'upper="1"')
    problem = hstraj.Problem.from_robot(np.abs(W) * 0.1, J, urdf=path, max_jerk=15, max_acceleration=3.0)
    assert problem.min_position[0] == 0.0 and problem.max_position[0] == 1.0


def test_a_urdf_with_a_default_namespace_is_read(tmp_path):
    path = urdf_with(tmp_path, '<robot name="ur5e"', '<robot xmlns="http://www.ros.org" name="ur5e"')
    problem = hstraj.Problem.from_robot(W, J, urdf=path, max_jerk=15, max_acceleration=3.0)
    assert problem.max_velocity[0] == pytest.approx(np.pi)


def test_xml_entities_are_refused(tmp_path):
    path = tmp_path / "robot.urdf"
    path.write_text('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaa">]><robot name="r">&a;</robot>')
    with pytest.raises(InvalidArgumentError, match="entity"):
        hstraj.Problem.from_robot(W, J, urdf=path, max_jerk=15)


# -- result files: a schema, every key checked, path and text kept apart ------------------


@pytest.fixture(scope="module")
def result_state():
    import json

    return json.loads(hstraj.solve(P, method="hs", iterations=2000, runs=2).to_json())


def mutated(state, path, value):
    import copy

    out = copy.deepcopy(state)
    target = out
    for key in path[:-1]:
        target = target[key]
    if value is KeyError:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return out


@pytest.mark.parametrize(
    "path, value, key",
    [
        (("runs",), 5, "runs"),
        (("status",), "bogus", "status"),
        (("method",), "nope", "method"),
        (("nit",), -5, "nit"),
        (("nit",), True, "nit"),
        (("intervals",), ["1", "2", "3", "4", "5"], "intervals"),
        (("intervals",), [1.0, 2.0], "intervals"),
        (("history",), KeyError, "history"),
        (("problem",), KeyError, "problem"),
        (("problem",), [], "problem"),
        (("runs", 0, "nfev"), "x", "runs[0].nfev"),
        (("runs", 1, "seed"), -1, "runs[1].seed"),
        (("version",), True, "version"),
        (("settings",), 3, "settings"),
    ],
)
def test_a_bad_key_in_a_result_file_is_named(result_state, path, value, key):
    import json

    with pytest.raises(InvalidArgumentError, match=key.replace("[", r"\[")) as err:
        hstraj.Result.from_json_text(json.dumps(mutated(result_state, path, value)))
    assert err.value.quantity == key


def test_a_bad_problem_in_a_result_file_is_named(result_state):
    import json

    state = mutated(result_state, ("problem", "max_velocity"), [1.0, -1.0, 1.0, 1.0, 1.0, 1.0])
    with pytest.raises(InvalidArgumentError, match="key 'problem'.*max_velocity") as err:
        hstraj.Result.from_json_text(json.dumps(state))
    assert err.value.quantity == "problem.max_velocity"
    with pytest.raises(InvalidArgumentError, match="problem"):
        hstraj.Result.from_json_text(json.dumps(mutated(result_state, ("problem", "colour"), 1)))


@pytest.mark.parametrize(
    "text",
    ["garbage", '{"format": "hstraj.result", "intervals"', '{"format": "hstraj.result"}', "[" * 100_000, "[1, 2]", ""],
)
def test_garbage_result_text_is_an_invalid_argument(text):
    with pytest.raises(InvalidArgumentError):
        hstraj.Result.from_json_text(text)


def test_from_json_takes_a_path_and_from_json_text_takes_text(tmp_path, result_state):
    import json

    with pytest.raises(InvalidArgumentError, match="from_json_text"):
        hstraj.Result.from_json("[1, 2]")
    bad = tmp_path / "r.json"
    bad.write_bytes(b'{"format": "hstraj.result", "x": "\xff"}')
    with pytest.raises(InvalidArgumentError, match="not UTF-8"):
        hstraj.Result.from_json(bad)
    good = tmp_path / "good.json"
    good.write_text(json.dumps(result_state))
    assert hstraj.Result.from_json(str(good)) == hstraj.Result.from_json_text(json.dumps(result_state))
    with pytest.raises(hstraj.ArgumentTypeError):
        hstraj.Result.from_json_text(b"{}")


# -- batches: nothing lost, nothing hangs, the same bits -----------------------------------


def perturbed(count, seed=0):
    rng = np.random.default_rng(seed)
    return [
        hstraj.Problem(
            P.waypoints + rng.uniform(-20, 20, P.waypoints.shape), P.max_velocity, P.max_acceleration, P.max_jerk
        )
        for _ in range(count)
    ]


def test_solve_many_gives_the_bits_of_solve(monkeypatch):
    # Workers and this process solve with one BLAS thread each (`hstraj._blas`): 35 of 40
    # results differed by up to 8.9e-16 when only the workers did.
    monkeypatch.setattr(hstraj._batch, "POOL_START_UP", 0.0)
    problems = perturbed(40)
    here = [hstraj.solve(p) for p in problems]
    there = hstraj.solve_many(problems)
    assert [r.x.tobytes() for r in there] == [r.x.tobytes() for r in here]
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(2) as pool:
        threads = hstraj.solve_many(problems[:8], executor=pool, method="sqp", batch_size=1)
    assert [r.x.tobytes() for r in threads] == [hstraj.solve(p, method="sqp").x.tobytes() for p in problems[:8]]


class KillsItsWorker(hstraj.Problem):
    """A problem whose unpickling ends the process that unpickles it: a worker that dies
    whenever it gets this problem's batch."""

    def __reduce__(self):
        import os

        return (os._exit, (9,))


def test_a_batch_that_kills_its_worker_costs_only_its_own_problems(monkeypatch):
    from concurrent.futures.process import BrokenProcessPool

    monkeypatch.setattr(hstraj._batch, "POOL_START_UP", 0.0)
    problems = perturbed(12)
    problems[5] = KillsItsWorker(P.waypoints, P.max_velocity, P.max_acceleration, P.max_jerk)
    outcomes = hstraj.solve_many(problems, method="sqp", batch_size=1)
    assert isinstance(outcomes[5], BrokenProcessPool)
    others = [o for i, o in enumerate(outcomes) if i != 5]
    assert all(isinstance(o, hstraj.Result) and o.feasible for o in others)
    assert [o.problem for o in others] == [p for i, p in enumerate(problems) if i != 5]


#: The start of a script run in its own process: `problems(count)` perturbed paper problems,
#: and `when_the_pool_runs(seconds, act)`, which calls `act` that long after the first
#: worker process started, on a thread of its own.
SCRIPT_PRELUDE = """
import faulthandler, multiprocessing, os, signal, sys, threading, time
faulthandler.dump_traceback_later(100, exit=True)  # where it hangs, if it does
import numpy as np
import hstraj

def problems(count):
    rng = np.random.default_rng(0)
    P = hstraj.paper_problem()
    return [hstraj.Problem(P.waypoints + rng.uniform(-20, 20, P.waypoints.shape), P.max_velocity,
                           P.max_acceleration, P.max_jerk) for _ in range(count)]

def when_the_pool_runs(seconds, act):
    def wait_and_act():
        while not multiprocessing.active_children():
            time.sleep(0.01)
        time.sleep(seconds)
        act()
    threading.Thread(target=wait_and_act, daemon=True).start()
"""

RUN_AND_KILL_ONE_WORKER = (
    SCRIPT_PRELUDE
    + """
if __name__ == "__main__":
    when_the_pool_runs(1.0, lambda: os.kill(multiprocessing.active_children()[0].pid, signal.SIGKILL))
    outcomes = hstraj.solve_many(problems(400))
    print(sum(isinstance(o, hstraj.Result) for o in outcomes), len(outcomes))
"""
)


def run_script(tmp_path, text, *args, timeout=120):
    import subprocess
    import sys

    script = tmp_path / "script.py"
    script.write_text(text)
    return subprocess.run([sys.executable, str(script), *args], capture_output=True, text=True, timeout=timeout)


def test_a_worker_killed_mid_batch_loses_nothing(tmp_path):
    # One worker SIGKILLed a second into 400 problems: its batch and every batch not yet
    # finished run again on a fresh pool (it lost 399 of 400 before).
    done = run_script(tmp_path, RUN_AND_KILL_ONE_WORKER)
    assert done.stdout.split() == ["400", "400"], done.stderr[-2000:]


INTERRUPT_A_BATCH = (
    SCRIPT_PRELUDE
    + """
sent = None

def interrupt():
    global sent
    sent = time.perf_counter()
    os.kill(os.getpid(), signal.SIGINT)

if __name__ == "__main__":
    problems = problems(2000)
    when_the_pool_runs(1.5, interrupt)
    try:
        hstraj.solve_many(problems)
    except KeyboardInterrupt as err:
        waited = time.perf_counter() - sent
        results = err.results
        finished = [i for i, r in enumerate(results) if r is not None]
        in_place = all(results[i].problem == problems[i] for i in finished)
        print(len(results), len(finished) > 0, len(finished) < 2000, in_place, round(waited, 3))
        for _ in range(200):  # reaped within 2 s at most
            if not multiprocessing.active_children():
                break
            time.sleep(0.01)
        print("alive", len(multiprocessing.active_children()))
"""
)


def test_ctrl_c_in_solve_many_stops_the_workers_and_keeps_what_finished(tmp_path):
    done = run_script(tmp_path, INTERRUPT_A_BATCH)
    lines = done.stdout.splitlines()
    assert len(lines) == 2, (done.stdout, done.stderr[-2000:])
    count, some, not_all, in_place, waited = lines[0].split()
    assert (count, some, not_all, in_place) == ("2000", "True", "True", "True")
    # Terminated, not waited for (5.3 s before); the target, 0.5 s, is for the benchmark.
    assert float(waited) < 2.5, waited
    assert lines[1] == "alive 0"
    # And the interpreter exits: before 3.12 the pool's queue feeder kept it waiting forever
    # (gh-94777) and the prelude's watchdog ended it with status 1 after 100 s.
    assert done.returncode == 0, done.stderr[-2000:]


INTERRUPT_THREADED_SEARCHES = (
    SCRIPT_PRELUDE
    + """
def interrupt_once_the_pool_runs(before):
    while threading.active_count() <= before:  # the pool's worker threads started
        time.sleep(0.01)
    time.sleep(0.5)
    os.kill(os.getpid(), signal.SIGINT)

if __name__ == "__main__":
    before = threading.active_count() + 1  # this helper thread itself
    threading.Thread(target=interrupt_once_the_pool_runs, args=(before,), daemon=True).start()
    try:
        hstraj.solve_many([hstraj.paper_problem()] * 4, method="hs", iterations=10**9)
    except KeyboardInterrupt as err:
        print(len(err.results), sum(r is not None for r in err.results), flush=True)
"""
)


def test_ctrl_c_stops_the_searches_of_solve_many_on_threads(tmp_path):
    # method="hs" runs on threads, which a Ctrl-C does not reach: their searches of 10**9
    # iterations (minutes each) ran on after the KeyboardInterrupt, and the interpreter's exit
    # waited for them. Now they stop as a search in the main thread does, and the script ends.
    done = run_script(tmp_path, INTERRUPT_THREADED_SEARCHES, timeout=60)
    assert done.stdout.split() == ["4", "0"], done.stderr[-2000:]
    assert done.returncode == 0, done.stderr[-2000:]


# -- the command line: one line and exit 2 for every bad input -----------------------------


def cli(*args):
    import io
    from contextlib import redirect_stderr, redirect_stdout

    err, out = io.StringIO(), io.StringIO()
    with redirect_stderr(err), redirect_stdout(out):
        status = hstraj.cli.main([str(a) for a in args])
    return status, out.getvalue(), err.getvalue()


def paper_file(tmp_path, solver=None, name="p.json", text=None):
    import json

    data = json.loads((EXAMPLES / "paper.json").read_text())
    if solver is not None:
        data["solver"] = solver
    path = tmp_path / name
    path.write_bytes(text if text is not None else json.dumps(data).encode())
    return path


@pytest.mark.parametrize(
    "solver",
    [
        {"iterations": "x"},
        {"iterations": ""},
        {"iterations": {}},
        {"iterations": []},
        {"iterations": 1.5},
        {"runs": "x"},
        {"time_limit": "x"},
        {"time_limit": True},
        {"time_limit": -1},
    ],
)
def test_bad_solver_settings_in_a_file_are_one_line_and_exit_2(tmp_path, solver):
    import hstraj.cli  # noqa: F401

    status, _, err = cli("solve", paper_file(tmp_path, solver))
    assert status == 2 and err.count("\n") == 1 and err.startswith("hstraj: error:"), err


@pytest.mark.parametrize(
    "name, text",
    [
        ("p.json", b'{"waypoints": "\xff"}'),
        ("p.toml", b'waypoints = "\xff"'),
        ("p.json", b"[" * 100_000),
        ("p.toml", b"a = " + b"[" * 100_000),
        ("p.json", b'{"waypoints": [[0, 0], [1, 1]], "max_velocity": true, "max_acceleration": 1, "max_jerk": 1}'),
    ],
)
def test_unreadable_problem_files_are_one_line_and_exit_2(tmp_path, name, text):
    import hstraj.cli  # noqa: F401

    status, _, err = cli("solve", paper_file(tmp_path, name=name, text=text))
    assert status == 2 and err.count("\n") == 1, err


def test_the_cli_refuses_a_dangling_symlink_as_the_bag_before_solving(tmp_path):
    import hstraj.cli  # noqa: F401

    pytest.importorskip("rosbags")
    bag = tmp_path / "bag"
    bag.symlink_to(tmp_path / "nowhere")
    status, out, err = cli("solve", paper_file(tmp_path), "--rosbag", bag, "--method", "sqp")
    assert status == 2 and "exists already" in err and "total time" not in out


def test_a_bag_that_cannot_be_written_is_an_oserror(trajectory, tmp_path):
    pytest.importorskip("rosbags")
    (tmp_path / "a_file").write_text("")
    with pytest.raises(OSError):
        trajectory.to_rosbag(tmp_path / "a_file" / "bag")


def test_the_cli_table_shows_the_position_limits_when_they_are_left(tmp_path):
    import json

    import hstraj.cli  # noqa: F401

    data = json.loads((EXAMPLES / "paper.json").read_text())
    w = np.array(data["waypoints"], dtype=float)
    data.update(min_position=(w.min(axis=0) - 0.5).tolist(), max_position=(w.max(axis=0) + 0.5).tolist())
    data["solver"] = {"method": "hs", "iterations": 300}
    path = tmp_path / "tight.json"
    path.write_text(json.dumps(data))
    status, out, _ = cli("solve", path)
    assert "position range / limits" in out
    if status == 1:  # infeasible: the table shows which joint left its range
        assert "OUTSIDE" in out


# -- values that should be refused ---------------------------------------------------------


def test_a_bool_is_not_a_number_and_a_flag_must_be_a_bool(trajectory, tmp_path):
    with pytest.raises(hstraj.ArgumentTypeError, match="bool"):
        hstraj.Problem(P.waypoints, True, P.max_acceleration, P.max_jerk)
    with pytest.raises(hstraj.ArgumentTypeError, match="bool"):
        hstraj.Problem(P.waypoints, [True] * 6, P.max_acceleration, P.max_jerk)
    with pytest.raises(hstraj.ArgumentTypeError, match="time_limit"):
        hstraj.solve(P, method="hs", time_limit=True)
    with pytest.raises(hstraj.ArgumentTypeError, match="convert_degrees"):
        trajectory.to_joint_trajectory(convert_degrees="no")
    with pytest.raises(hstraj.ArgumentTypeError, match="progress"):
        hstraj.solve(P, method="hs", iterations=100, progress=1)
    with pytest.raises(hstraj.ArgumentTypeError, match="raise_errors"):
        hstraj.solve_many([P], raise_errors="yes")


@pytest.mark.parametrize("method", ["hs", "hybrid", "sqp", "ipopt", "auto"])
@pytest.mark.parametrize("time_limit", ["1", -1, 0, float("nan"), float("inf")])
def test_a_bad_time_limit_is_refused_by_every_method_as_given(method, time_limit):
    with pytest.raises(InvalidArgumentError, match="time_limit") as err:
        hstraj.solve(P.with_free_knots(1), method=method, time_limit=time_limit)
    if not isinstance(time_limit, str):
        assert repr(time_limit) in str(err.value) or str(time_limit) in str(err.value)


def test_solve_many_of_one_problem_says_so():
    with pytest.raises(hstraj.ArgumentTypeError, match="for one problem: solve"):
        hstraj.solve_many(P)


@pytest.mark.parametrize("names", [["a"] * 6, [""] * 6, [None] * 6, "abcdef", ["a", "b"]])
def test_export_joint_names_are_checked_as_problems_check_them(trajectory, tmp_path, names):
    with pytest.raises(InvalidArgumentError, match="joint_names"):
        trajectory.to_joint_trajectory(joint_names=names)
    with pytest.raises(InvalidArgumentError, match="joint_names"):
        trajectory.to_csv(tmp_path / "x.csv", joint_names=names)


@pytest.mark.parametrize(
    "make, quantity",
    [
        (lambda: hstraj.solve(P.with_free_knots(1000), method="hs", iterations=10, hms=100_000), "hms"),
        (lambda: hstraj.solve(P.with_free_knots(1000), method="hs", iterations=10, runs=100_000), "runs"),
        (
            lambda: hstraj.Problem(
                np.random.default_rng(0).uniform(-90, 90, (3000, 6)), 100.0, 100.0, 100.0, free_knots=1000
            ),
            "free_knots",
        ),
    ],
)
def test_sizes_that_cannot_fit_are_refused_before_allocating(make, quantity):
    # Each asked for 2 to 17 GB: the process was killed by the kernel.
    with pytest.raises(InvalidArgumentError, match=r"asks for \d+ .* GB\), more than the 268.4 MB") as err:
        make()
    assert err.value.quantity == quantity


def test_a_free_knot_search_too_large_is_refused_before_its_pre_search(monkeypatch):
    # Harmony Search with free knots searches the spline without them first; with 100,000
    # runs that took 13.5 s before the free-knot search refused its size.
    from hstraj import _strategies

    searched = []
    monkeypatch.setattr(_strategies, "harmony_search", lambda problem, *a, **k: searched.append(problem))
    with pytest.raises(InvalidArgumentError, match="runs = 100000 asks for"):
        hstraj.solve(P.with_free_knots(1000), method="hs", iterations=10, runs=100_000)
    assert searched == []


DASK_KILL_ONE_WORKER = (
    SCRIPT_PRELUDE
    + """
import distributed

if __name__ == "__main__":
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        def kill_a_worker():
            pids = list(client.run(os.getpid).values())
            os.kill(pids[0], signal.SIGKILL)

        when_the_pool_runs(1.0, kill_a_worker)
        outcomes = hstraj.solve_many(problems(600), executor=client.get_executor(), batch_size=10)
    print(sum(isinstance(o, hstraj.Result) for o in outcomes), len(outcomes))
"""
)


# Slow (11-16 s), and what it checks is distributed's own recovery, not hstraj's pool code
# (test_a_worker_killed_mid_batch_loses_nothing covers that on every Python).
@pytest.mark.slow
def test_dask_loses_nothing_when_a_worker_is_killed(tmp_path):
    # Dask re-runs the tasks of a lost worker on the others (600 of 600); hstraj relies on it.
    pytest.importorskip("distributed")
    done = run_script(tmp_path, DASK_KILL_ONE_WORKER)
    assert done.stdout.split()[-2:] == ["600", "600"], (done.stdout, done.stderr[-2000:])


@pytest.mark.skipif(not hasattr(__import__("os"), "mkfifo"), reason="needs named pipes")
def test_a_named_pipe_or_a_directory_is_not_read(tmp_path):
    import os

    fifo = tmp_path / "limits.yaml"
    os.mkfifo(fifo)  # reading it would block until something writes to it
    with pytest.raises(InvalidArgumentError, match="not a regular file"):
        hstraj.Problem.from_robot(W, J, joint_limits=fifo, max_jerk=15)
    with pytest.raises(InvalidArgumentError, match="not a regular file"):
        hstraj.Result.from_json(tmp_path)


@pytest.mark.parametrize("write", ["trajectory", "convergence", "side by side"])
def test_a_figure_format_matplotlib_cannot_write_is_refused_before_drawing(tmp_path, write):
    # matplotlib's ValueError (not an HstrajError) came from `savefig`, after the drawing.
    pytest.importorskip("matplotlib")
    from hstraj import plotting

    result = hstraj.solve(P, method="hs", iterations=1000)
    draw = {
        "trajectory": lambda path: result.plot(path),
        "convergence": lambda path: result.plot_convergence(path),
        "side by side": lambda path: plotting.plot_side_by_side([result, result], path),
    }[write]
    with pytest.raises(InvalidArgumentError, match=r"'\.xyz' figures \(it writes .*png.*\)") as err:
        draw(tmp_path / "figure.XYZ")
    assert err.value.quantity == "path"
    assert not (tmp_path / "figure.XYZ").exists()
    draw(tmp_path / "figure.SVG")  # matplotlib takes an extension in any case
    assert (tmp_path / "figure.SVG").read_bytes().startswith(b"<?xml")


def test_vias_after_checks_its_time_as_sampling_does(trajectory):
    # A NaN counted every via-point as passed, and a string raised numpy's TypeError.
    times, remaining = trajectory.vias_after(0.0)
    assert list(remaining) == list(range(1, len(times)))
    with pytest.raises(InvalidArgumentError, match=r"t\[0\] = NaN is outside the trajectory's time range"):
        trajectory.vias_after(float("nan"))
    with pytest.raises(InvalidArgumentError, match="outside the trajectory's time range"):
        trajectory.vias_after(trajectory.duration + 1.0)
    with pytest.raises(hstraj.ArgumentTypeError, match="t must be a real number"):
        trajectory.vias_after("1")


@pytest.mark.parametrize("data", [None, [1, 2], "waypoints", 3.0])
def test_from_dict_takes_a_mapping_only(data):
    # None and a list raised Python's TypeError; a string was read as its characters.
    with pytest.raises(hstraj.ArgumentTypeError, match="from_dict takes a mapping"):
        hstraj.Problem.from_dict(data)


def test_from_dict_names_an_unknown_key_of_any_type():
    # Keys of mixed types failed to sort: TypeError instead of the unknown key's name.
    with pytest.raises(InvalidArgumentError, match=r"unknown key ('zzz'|1) \(known: "):
        hstraj.Problem.from_dict({**P.to_dict(), 1: 2, "zzz": 3})
