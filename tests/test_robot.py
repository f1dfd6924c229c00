"""Problem.from_robot: limits from a URDF and MoveIt's joint_limits.yaml, their precedence,
and the errors for what is missing or malformed."""

import ast
import math
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import hstraj
from hstraj._robot import UNBOUNDED

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
UR5E = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
TWO_POINTS = [[0.0, 0.0], [0.5, -0.5]]

URDF = """<?xml version="1.0"?>
<robot name="two">
  <link name="l0"/><link name="l1"/><link name="l2"/><link name="tool"/>
  <joint name="a" type="revolute"><parent link="l0"/><child link="l1"/>
    <limit lower="-2" upper="2" velocity="2.0" effort="10"/></joint>
  <joint name="b" type="continuous"><parent link="l1"/><child link="l2"/>
    <limit velocity="3.0" effort="10"/></joint>
  <joint name="flange" type="fixed"><parent link="l2"/><child link="tool"/></joint>
  <transmission name="t"><joint name="not_a_robot_joint"/></transmission>
</robot>
"""

YAML = """joint_limits:
  a:
    has_velocity_limits: true
    max_velocity: 1.5
    has_acceleration_limits: true
    max_acceleration: !degrees 90
    has_jerk_limits: true
    max_jerk: 40
  b:
    has_velocity_limits: false
    max_velocity: 99.0
    has_acceleration_limits: true
    max_acceleration: 4
    has_position_limits: false
"""


@pytest.fixture
def files(tmp_path):
    urdf, yaml = tmp_path / "two.urdf", tmp_path / "two.yaml"
    urdf.write_text(URDF)
    yaml.write_text(YAML)
    return urdf, yaml


def test_the_example_ur5e_reads_its_published_limits():
    p = hstraj.Problem.from_robot(
        [[0.0] * 6, [0.5] * 6],
        UR5E,
        urdf=EXAMPLES / "ur5e.urdf",
        joint_limits=EXAMPLES / "ur5e_joint_limits.yaml",
        max_jerk=15.0,
    )
    assert p.joint_names == tuple(UR5E)
    np.testing.assert_allclose(p.max_velocity, np.radians(180.0))  # 180 deg/s, UR5e manual
    np.testing.assert_allclose(p.max_acceleration, np.radians(180.0))
    np.testing.assert_array_equal(p.max_jerk, 15.0)
    np.testing.assert_allclose(p.max_position, [2 * np.pi, 2 * np.pi, np.pi, 2 * np.pi, 2 * np.pi, 2 * np.pi])
    np.testing.assert_allclose(p.min_position, -p.max_position)
    # The URDF alone gives the same positions and velocities.
    only_urdf = hstraj.Problem.from_robot(
        [[0.0] * 6, [0.5] * 6], UR5E, urdf=EXAMPLES / "ur5e.urdf", max_acceleration=3.0, max_jerk=15.0
    )
    np.testing.assert_array_equal(only_urdf.max_velocity, p.max_velocity)
    np.testing.assert_array_equal(only_urdf.max_position, p.max_position)
    assert hstraj.solve(p).feasible


def test_yaml_wins_over_urdf_and_keywords_over_both(files):
    urdf, yaml = files
    p = hstraj.Problem.from_robot(TWO_POINTS, ["a", "b"], urdf=urdf, joint_limits=yaml, max_jerk=[50.0, 60.0])
    # a: velocity 2.0 in the URDF, 1.5 in the YAML; b: the YAML's flag is false, so the URDF's 3.0.
    np.testing.assert_array_equal(p.max_velocity, [1.5, 3.0])
    np.testing.assert_allclose(p.max_acceleration, [math.pi / 2, 4.0])  # !degrees 90
    np.testing.assert_array_equal(p.max_jerk, [50.0, 60.0])  # the keyword over the YAML's 40
    # b is continuous: no position limits of its own, bounds no motion reaches.
    np.testing.assert_array_equal(p.min_position, [-2.0, -UNBOUNDED])
    np.testing.assert_array_equal(p.max_position, [2.0, UNBOUNDED])
    overridden = hstraj.Problem.from_robot(
        TWO_POINTS, ["b", "a"], urdf=urdf, joint_limits=yaml, max_velocity=0.5, max_jerk=9.0, free_knots=1
    )
    np.testing.assert_array_equal(overridden.max_velocity, [0.5, 0.5])
    np.testing.assert_allclose(overridden.max_acceleration, [4.0, math.pi / 2])  # in joint_names' order
    assert overridden.n_free == 1
    result = hstraj.solve(overridden)
    assert result.feasible


def test_joint_names_survive_pickle_and_free_knots(files):
    urdf, yaml = files
    p = hstraj.Problem.from_robot(TWO_POINTS, ["a", "b"], urdf=urdf, joint_limits=yaml, max_jerk=10.0)
    assert pickle.loads(pickle.dumps(p)) == p
    assert pickle.loads(pickle.dumps(p)).joint_names == ("a", "b")
    assert p.with_free_knots(2).joint_names == ("a", "b")
    assert hstraj.paper_problem().joint_names is None


@pytest.mark.parametrize(
    "kwargs, quantity, words",
    [
        (dict(joint_names=["a", "c"]), "joint_names", ["'c'", "two.urdf", "two.yaml", "joints there: a, b"]),
        (dict(joint_names=["a", "flange"]), "joint_names", ["'flange'", "fixed joint"]),
        (dict(joint_names=["a", "not_a_robot_joint"]), "joint_names", ["'not_a_robot_joint'"]),
        (dict(joint_names=["b", "a"], yaml=None), "max_acceleration", ["'b'", "acceleration", "URDF has no"]),
        (dict(joint_names=["a", "b"]), "max_jerk", ["'b'", "jerk", "URDF has no jerk", "max_jerk="]),
        (dict(joint_names=["a"]), "joint_names", ["one name per joint"]),
        (dict(joint_names=["a", "a"]), "joint_names", ["unique", "'a'"]),
    ],
)
def test_errors_name_the_joint_and_the_file(files, kwargs, quantity, words):
    urdf, yaml = files
    yaml = kwargs.pop("yaml", yaml)
    with pytest.raises(hstraj.InvalidArgumentError) as caught:
        hstraj.Problem.from_robot(TWO_POINTS, kwargs["joint_names"], urdf=urdf, joint_limits=yaml)
    assert caught.value.quantity == quantity
    for word in words:
        assert word in str(caught.value)


def test_jerk_error_has_the_joint_index(files):
    urdf, yaml = files
    with pytest.raises(hstraj.InvalidArgumentError) as caught:
        hstraj.Problem.from_robot(TWO_POINTS, ["a", "b"], urdf=urdf, joint_limits=yaml)
    assert caught.value.joint == 1 and caught.value.value == "b"


@pytest.mark.parametrize(
    "name, text, words",
    [
        ("bad.urdf", "<robot><joint name='a'", ["bad.urdf", "not valid XML"]),
        ("bad.urdf", "<sdf/>", ["bad.urdf", "not a URDF", "<sdf>"]),
        (
            "bad.urdf",
            "<robot><joint name='a' type='revolute'><limit velocity='fast'/></joint></robot>",
            ["bad.urdf", "'a'", "velocity must be a number", "'fast'"],
        ),
        ("bad.yaml", "joint_limits: [a, b", ["bad.yaml", "not valid YAML"]),
        ("bad.yaml", "a: {max_velocity: 1}", ["bad.yaml", "top-level 'joint_limits'"]),
        ("bad.yaml", "joint_limits: {a: {has_velocity_limits: true}}", ["joint_limits.a", "max_velocity is missing"]),
        ("bad.yaml", "joint_limits: {a: {has_velocity_limits: yes please}}", ["has_velocity_limits", "true or false"]),
        ("bad.yaml", "joint_limits: {a: {has_jerk_limits: true, max_jerk: .nan}}", ["joint_limits.a", "NaN"]),
        ("bad.yaml", "joint_limits: {a: {has_jerk_limits: true, max_jerk: true}}", ["max_jerk must be a number"]),
        # A quoted number is a YAML string, which MoveIt refuses too (it was taken as 1).
        (
            "bad.yaml",
            'joint_limits: {a: {has_velocity_limits: true, max_velocity: "1"}}',
            ["joint_limits.a", "max_velocity must be a number", "'1'"],
        ),
        # Infinite limits: the Problem's error named neither the file nor the joint.
        ("bad.yaml", "joint_limits: {a: {has_jerk_limits: true, max_jerk: .inf}}", ["bad.yaml", "max_jerk is inf"]),
        (
            "bad.urdf",
            "<robot><joint name='a' type='revolute'><limit velocity='1e999'/></joint></robot>",
            ["bad.urdf", "'a'", "velocity is inf", "must be finite"],
        ),
    ],
)
def test_malformed_files_are_named(tmp_path, name, text, words):
    path = tmp_path / name
    path.write_text(text)
    which = {"urdf": path} if name.endswith(".urdf") else {"joint_limits": path}
    with pytest.raises(hstraj.InvalidArgumentError) as caught:
        hstraj.Problem.from_robot([[0.0], [1.0]], ["a"], **which, max_acceleration=1.0, max_jerk=1.0)
    for word in words:
        assert word in str(caught.value)


def test_no_file_an_unknown_keyword_and_a_missing_file(tmp_path, files):
    with pytest.raises(hstraj.InvalidArgumentError, match="urdf=, joint_limits="):
        hstraj.Problem.from_robot(TWO_POINTS, ["a", "b"])
    with pytest.raises(hstraj.ArgumentTypeError, match="max_jerks"):
        hstraj.Problem.from_robot(TWO_POINTS, ["a", "b"], urdf=files[0], max_jerks=1.0)
    with pytest.raises(hstraj.ArgumentTypeError, match="joint_names"):
        hstraj.Problem.from_robot(TWO_POINTS, "ab", urdf=files[0])
    with pytest.raises(FileNotFoundError):
        hstraj.Problem.from_robot(TWO_POINTS, ["a", "b"], urdf=tmp_path / "missing.urdf")


def test_problem_file_with_robot_files(tmp_path, files):
    urdf, yaml = files
    problem_file = tmp_path / "cell.toml"
    problem_file.write_text(
        'urdf = "two.urdf"\njoint_limits = "two.yaml"\njoint_names = ["a", "b"]\nmax_jerk = 30.0\n'
        "waypoints = [[0.0, 0.0], [0.5, -0.5], [1.0, 0.0]]\n"
    )
    out = subprocess.run([sys.executable, "-m", "hstraj", "solve", str(problem_file)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "rad/s" in out.stdout  # the robot files' unit is the default
    problem_file.write_text('urdf = "two.urdf"\nwaypoints = [[0.0, 0.0], [0.5, -0.5]]\n')
    out = subprocess.run([sys.executable, "-m", "hstraj", "solve", str(problem_file)], capture_output=True, text=True)
    assert out.returncode == 2 and "missing key 'joint_names'" in out.stderr
    problem_file.write_text('urdf = "two.urdf"\njoint_names = ["a", "b"]\nwaypoints = [[0.0, 0.0], [0.5, -0.5]]\n')
    out = subprocess.run([sys.executable, "-m", "hstraj", "solve", str(problem_file)], capture_output=True, text=True)
    assert out.returncode == 2 and "has no acceleration limit in" in out.stderr and "two.urdf" in out.stderr


def test_the_readme_robot_example_runs_as_written(tmp_path):
    readme = (EXAMPLES.parent / "README.md").read_text(encoding="utf-8")
    section = readme[readme.index("## Robots:") :]
    code = section.split("```python\n", 1)[1].split("```", 1)[0]
    (tmp_path / "example.py").write_text(code)
    (tmp_path / "examples").symlink_to(EXAMPLES)
    out = subprocess.run([sys.executable, "example.py"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    totals = ast.literal_eval(out.stdout.strip())  # the printed list of total times
    assert len(totals) == 8 and totals == sorted(totals)  # moving the middle point further costs time
    assert (tmp_path / "ur5e_bag" / "metadata.yaml").exists()


def test_joint_names_reach_the_exports(tmp_path, files):
    urdf, yaml = files
    p = hstraj.Problem.from_robot(TWO_POINTS, ["b", "a"], urdf=urdf, joint_limits=yaml, max_jerk=10.0)
    r = hstraj.solve(p)
    r.to_json(tmp_path / "r.json")
    again = hstraj.Result.from_json(tmp_path / "r.json")
    assert again.problem == p and again.problem.joint_names == ("b", "a")
    r.trajectory.to_csv(tmp_path / "r.csv")
    assert (tmp_path / "r.csv").read_text().splitlines()[0].startswith("time,b_position,b_velocity")
    assert r.trajectory.to_joint_trajectory()["joint_names"] == ["b", "a"]
