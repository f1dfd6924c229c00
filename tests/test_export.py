"""Exports (CSV, JSON round trip, ROS JointTrajectory shape) and figures."""

import json

import numpy as np
import pytest

import hstraj


@pytest.fixture(scope="module")
def result():
    return hstraj.solve(hstraj.paper_problem(), method="hs", iterations=20_000, seed=1, runs=2)


def test_csv_columns_and_rows(result, tmp_path):
    path = tmp_path / "s.csv"
    rows = result.trajectory.to_csv(path, dt=0.1, joint_names=list("abcdef"))
    header = path.read_text().splitlines()[0].split(",")
    assert header[:5] == ["time", "a_position", "a_velocity", "a_acceleration", "a_jerk"]
    assert len(header) == 1 + 4 * 6
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    assert data.shape == (rows, 25)
    assert rows == int(result.total_time / 0.1) + 2  # 0, 0.1, ..., and the end time
    np.testing.assert_allclose(data[:, 0][:-1], np.arange(rows - 1) * 0.1)
    assert data[-1, 0] == pytest.approx(result.total_time)
    np.testing.assert_allclose(data[[0, -1], 1::4], result.problem.waypoints[[0, -1]], atol=1e-9)


def test_json_round_trip(result, tmp_path):
    text = result.to_json()
    back = hstraj.Result.from_json_text(text)
    assert back == result
    assert np.array_equal(back.intervals, result.intervals)
    path = tmp_path / "r.json"
    result.to_json(path)
    assert hstraj.Result.from_json(path) == result
    data = json.loads(text)
    assert data["summary"]["total_time"] == result.total_time and data["summary"]["feasible"] is True
    with pytest.raises(ValueError, match="not an hstraj result"):
        hstraj.Result.from_json_text('{"format": "something else"}')


def test_from_json_reads_a_path_whatever_its_name(result, tmp_path, monkeypatch):
    # A str is a file name, never parsed as JSON text (`from_json_text` takes that): a
    # relative name that begins like JSON is read as the file it names; only where no such
    # file exists does the error point to `from_json_text`.
    monkeypatch.chdir(tmp_path)
    result.to_json("{result}.json")
    assert hstraj.Result.from_json("{result}.json") == result
    with pytest.raises(hstraj.InvalidArgumentError, match="from_json_text"):
        hstraj.Result.from_json(result.to_json())


def test_joint_trajectory_shape(result):
    msg = result.trajectory.to_joint_trajectory()
    assert msg["joint_names"] == [f"joint_{j}" for j in range(1, 7)]
    assert len(msg["points"]) == 6  # the knots
    first, last = msg["points"][0], msg["points"][-1]
    assert set(first) >= {"positions", "velocities", "accelerations", "time_from_start"}
    assert len(first["positions"]) == 6 and first["time_from_start"] == {"sec": 0, "nanosec": 0}
    end = last["time_from_start"]
    assert end["sec"] + end["nanosec"] * 1e-9 == pytest.approx(result.total_time, abs=1e-9)
    assert last["velocities"] == pytest.approx([0.0] * 6, abs=1e-9)
    sampled = result.trajectory.to_joint_trajectory(dt=0.5, joint_names=list("abcdef"), convert_degrees=True)
    assert sampled["joint_names"] == list("abcdef")
    assert sampled["points"][0]["positions"] == pytest.approx(np.radians(result.problem.waypoints[0]))
    times = [p["time_from_start"]["sec"] + 1e-9 * p["time_from_start"]["nanosec"] for p in sampled["points"]]
    assert np.all(np.diff(times) > 0)
    with pytest.raises(ValueError, match="one name per joint"):
        result.trajectory.to_joint_trajectory(joint_names=["a"])


def test_figures_are_drawn(result, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.image import imread

    for draw, name in ((result.plot, "trajectory.png"), (result.plot_convergence, "convergence.png")):
        path = tmp_path / name
        draw(path)
        image = imread(path)
        assert image.shape[0] > 200 and image.shape[1] > 200
        assert image[..., :3].std() > 0.05, f"{name} looks blank"
