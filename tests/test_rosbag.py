"""Trajectory.to_rosbag and `hstraj solve --rosbag`: the bag read back with rosbags, against
Trajectory.sample."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import hstraj
from hstraj._rosbag import check_topic

rosbag2 = pytest.importorskip("rosbags.rosbag2")
typesys = pytest.importorskip("rosbags.typesys")

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def read_bag(path):
    """[(topic, msgtype, message)] of every message in the bag at `path`."""
    store = typesys.get_typestore(typesys.Stores.ROS2_HUMBLE)
    with rosbag2.Reader(path) as reader:
        return [
            (connection.topic, connection.msgtype, store.deserialize_cdr(raw, connection.msgtype))
            for connection, _, raw in reader.messages()
        ]


def durations(points):
    return np.array([p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in points])


@pytest.fixture(scope="module")
def paper_result():
    return hstraj.solve(hstraj.paper_problem(), method="sqp")


def test_the_bag_holds_the_knot_samples(tmp_path, paper_result):
    trajectory = paper_result.trajectory
    path = trajectory.to_rosbag(tmp_path / "bag", topic="/arm/joint_trajectory", convert_degrees=True)
    [(topic, msgtype, msg)] = read_bag(path)
    assert (topic, msgtype) == ("/arm/joint_trajectory", "trajectory_msgs/msg/JointTrajectory")
    assert list(msg.joint_names) == [f"joint_{j + 1}" for j in range(6)]
    expected = trajectory.sample(trajectory.knot_times)
    assert len(msg.points) == len(trajectory.knot_times)
    np.testing.assert_allclose(durations(msg.points), expected.time, atol=1e-9)
    for field, values in (("positions", expected.position), ("velocities", expected.velocity)):
        got = np.array([getattr(p, field) for p in msg.points])
        np.testing.assert_allclose(got, np.radians(values), rtol=1e-13, atol=1e-13)
    got = np.array([p.accelerations for p in msg.points])
    np.testing.assert_allclose(got, np.radians(expected.acceleration), rtol=1e-13, atol=1e-13)


def test_uniform_samples_names_and_units_as_given(tmp_path, paper_result):
    trajectory = paper_result.trajectory
    names = [f"axis{j}" for j in range(6)]
    path = trajectory.to_rosbag(tmp_path / "bag", dt=0.05, joint_names=names)
    [(topic, _, msg)] = read_bag(path)
    assert topic == "/joint_trajectory"
    assert list(msg.joint_names) == names
    expected = trajectory.sample_uniform(0.05)
    np.testing.assert_allclose(durations(msg.points), expected.time, atol=1e-9)
    assert durations(msg.points)[-1] == pytest.approx(trajectory.duration, abs=1e-9)
    # No conversion asked: the problem's own units (degrees here).
    np.testing.assert_array_equal(np.array([p.positions for p in msg.points]), expected.position)
    np.testing.assert_array_equal(np.array([p.velocities for p in msg.points]), expected.velocity)


def test_bad_topic_and_existing_directory_are_refused(tmp_path, paper_result):
    trajectory = paper_result.trajectory
    for topic in ("", "/a//b", "/9lives", "/has space", "/trailing/", "/" + "a" * 247, "a" * 247):
        with pytest.raises(hstraj.InvalidArgumentError, match="topic"):
            trajectory.to_rosbag(tmp_path / "never", topic=topic)
    with pytest.raises(hstraj.ArgumentTypeError):
        trajectory.to_rosbag(tmp_path / "never", topic=7)
    assert not (tmp_path / "never").exists()
    # rmw's longest (`RMW_TOPIC_MAX_NAME_LENGTH`, 247) is taken; a 100,000-character one was.
    assert check_topic("a" * 246) == "/" + "a" * 246
    (tmp_path / "taken").mkdir()
    with pytest.raises(FileExistsError):
        trajectory.to_rosbag(tmp_path / "taken")
    with pytest.raises(hstraj.InvalidArgumentError, match="one name per joint"):
        trajectory.to_rosbag(tmp_path / "never", joint_names=["a"])


def test_cli_writes_the_robot_example_bag_with_its_joint_names(tmp_path):
    bag = tmp_path / "ur5e_bag"
    out = subprocess.run(
        [sys.executable, "-m", "hstraj", "solve", str(EXAMPLES / "ur5e.toml"), "--rosbag", str(bag)],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    assert "ROS 2 bag written" in out.stdout
    [(topic, _, msg)] = read_bag(bag)
    assert topic == "/joint_trajectory"
    problem = hstraj.Problem.from_robot(
        [[0.0] * 6, [1.0] * 6],
        msg.joint_names,
        urdf=EXAMPLES / "ur5e.urdf",
        joint_limits=EXAMPLES / "ur5e_joint_limits.yaml",
        max_jerk=15.0,
    )
    assert problem.joint_names == tuple(msg.joint_names)
    assert msg.joint_names[0] == "shoulder_pan_joint"
    # The file is in radians: positions as planned, the first and last via-points exactly.
    np.testing.assert_allclose(msg.points[0].positions, [0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0], atol=1e-12)
    np.testing.assert_allclose(msg.points[-1].positions, [-0.9, -1.05, 1.55, -2.1, -1.5708, -0.9], atol=1e-12)
    # Velocities within the URDF's limit (pi rad/s) at every knot.
    assert np.max(np.abs([p.velocities for p in msg.points])) <= np.pi + 1e-9
    again = subprocess.run(
        [sys.executable, "-m", "hstraj", "solve", str(EXAMPLES / "ur5e.toml"), "--rosbag", str(bag)],
        capture_output=True,
        text=True,
    )
    assert again.returncode == 2 and "exists already" in again.stderr and again.stdout == ""


def test_cli_refuses_a_bad_topic_before_solving(tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "hstraj", "solve", str(EXAMPLES / "paper.json"), "--rosbag", str(tmp_path / "b")]
        + ["--topic", "/bad topic"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 2 and out.stdout == ""
    assert "not a valid ROS 2 topic name" in out.stderr
    assert not (tmp_path / "b").exists()
