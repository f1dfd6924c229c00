"""The `hstraj` command through subprocess: demo, solve of TOML and JSON files, bad files."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import hstraj

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "hstraj", *map(str, args)], capture_output=True, text=True, cwd=cwd)


@pytest.mark.slow
def test_demo_prints_the_paper_comparison(tmp_path):
    figure, comparison = tmp_path / "paper.png", tmp_path / "side_by_side.png"
    out = run("demo", "--iterations", 20000, "--plot", figure, "--free-knots", 1, "--comparison", comparison)
    assert out.returncode == 0, out.stderr
    for figure_text in (
        "8.5726",
        "8.5718",
        "8.5577",
        "interval times",
        "joint",
        "1 free knots per interval",
        "7.874780",
    ):
        assert figure_text in out.stdout
    assert figure.stat().st_size > 10_000 and comparison.stat().st_size > 10_000


@pytest.mark.slow
def test_solve_with_free_knots_from_the_flag_and_from_the_file(tmp_path):
    result_path = tmp_path / "r.json"
    out = run("solve", EXAMPLES / "paper.json", "--free-knots", 1, "--output", result_path)
    assert out.returncode == 0, out.stderr
    assert "3 free knots" in out.stdout and "free knot positions" in out.stdout
    r = hstraj.Result.from_json(result_path)
    assert r.problem.free_knots == (1, 1, 1) and r.method == "hybrid"
    assert r.total_time == pytest.approx(7.874780, rel=1e-6)
    data = json.loads((EXAMPLES / "paper.json").read_text())
    data["free_knots"] = [0, 1, 0]
    data.pop("solver", None)
    path = tmp_path / "uneven.json"
    path.write_text(json.dumps(data))
    out = run("solve", path, "--method", "ipopt", "--output", result_path)
    assert out.returncode == 0, out.stderr
    assert hstraj.Result.from_json(result_path).problem.free_knots == (0, 1, 0)


def test_help_on_every_command():
    for args in (["--help"], ["demo", "--help"], ["solve", "--help"]):
        out = run(*args)
        assert out.returncode == 0 and "usage" in out.stdout


@pytest.mark.parametrize("name", ["pick_and_place.toml", "paper.json"])
def test_solve_example_files(tmp_path, name):
    result_path, csv_path = tmp_path / "result.json", tmp_path / "samples.csv"
    out = run("solve", EXAMPLES / name, "--iterations", 20000, "--output", result_path, "--csv", csv_path, "--dt", 0.05)
    assert out.returncode == 0, out.stderr
    assert "total time" in out.stdout
    r = hstraj.Result.from_json(result_path)
    assert r.feasible
    rows = np.loadtxt(csv_path, delimiter=",", skiprows=1)
    assert rows.shape == (len(r.trajectory.sample_uniform(0.05)), 1 + 4 * r.problem.n_joints)
    np.testing.assert_allclose(np.diff(rows[:-1, 0]), 0.05)
    assert rows[-1, 0] == pytest.approx(r.total_time)


def test_flags_override_the_file(tmp_path):
    result_path = tmp_path / "r.json"
    out = run("solve", EXAMPLES / "paper.json", "--method", "sqp", "--output", result_path)
    assert out.returncode == 0, out.stderr
    assert hstraj.Result.from_json(result_path).method == "sqp"


def test_method_sqp_drops_the_files_harmony_search_settings(tmp_path):
    # The file asks for the hybrid with HS settings; --method sqp must not pass them on
    # (solve raises for options that do not apply to the method).
    result_path = tmp_path / "r.json"
    out = run("solve", EXAMPLES / "pick_and_place.toml", "--method", "sqp", "--output", result_path)
    assert out.returncode == 0, out.stderr
    r = hstraj.Result.from_json(result_path)
    assert r.method == "sqp" and r.status == "converged" and r.feasible


def test_time_limit_flag(tmp_path):
    result_path = tmp_path / "r.json"
    out = run(
        "solve",
        EXAMPLES / "paper.json",
        "--method",
        "hs",
        "--iterations",
        10**11,
        "--time-limit",
        0.3,
        "--output",
        result_path,
    )
    assert out.returncode == 0, out.stderr
    r = hstraj.Result.from_json(result_path)
    assert r.status == "time_limit" and r.nit < 10**11 and r.feasible


def test_a_bug_is_not_reported_as_bad_input(monkeypatch, tmp_path):
    # Only hstraj's own errors (and file errors) become "hstraj: error: ..." with status 2;
    # anything else is a bug and must show its traceback.
    import hstraj.cli

    def broken(*args, **kwargs):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(hstraj.cli, "solve", broken)
    with pytest.raises(ZeroDivisionError):
        hstraj.cli.main(["solve", str(EXAMPLES / "paper.json")])


def test_an_unwritable_output_is_a_one_line_error(tmp_path):
    out = run("solve", EXAMPLES / "paper.json", "--iterations", 1000, "--output", tmp_path / "no" / "such" / "r.json")
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert "r.json" in out.stderr


BAD_FILES = [
    ("missing.toml", None, "cannot read"),
    ("broken.toml", "waypoints = [[1, 2", "not valid TOML"),
    ("broken.json", "{", "not valid JSON"),
    (
        "nokey.toml",
        "waypoints = [[0.0], [1.0]]\nmax_velocity = [1.0]\nmax_acceleration = [1.0]\n",
        "missing key 'max_jerk'",
    ),
    (
        "typo.json",
        json.dumps({"waypoints": [[0], [1]], "max_velocity": 1, "max_acceleration": 1, "max_jerk": 1, "max_jrk": 2}),
        "unknown key 'max_jrk'",
    ),
    (
        "negative.json",
        json.dumps({"waypoints": [[0, 0], [1, 1]], "max_velocity": [1, -2], "max_acceleration": 1, "max_jerk": 1}),
        "max_velocity[joint 1] must be positive, got -2",
    ),
    (
        "shape.json",
        json.dumps({"waypoints": [0, 1, 2], "max_velocity": 1, "max_acceleration": 1, "max_jerk": 1}),
        "waypoints must be 2-D",
    ),
    (
        "solver.toml",
        "waypoints = [[0.0], [1.0]]\nmax_velocity = 1\nmax_acceleration = 1\nmax_jerk = 1\n[solver]\niteration = 5\n",
        "unknown key 'solver.iteration'",
    ),
    (
        "hmcr.toml",
        "waypoints = [[0.0], [1.0]]\nmax_velocity = 1\nmax_acceleration = 1\nmax_jerk = 1\n[solver]\nhmcr = 2.0\n",
        "hmcr must be in [0, 1], got 2",
    ),
    ("format.yaml", "waypoints: []", "unknown format '.yaml'"),
]


@pytest.mark.parametrize("name,text,message", BAD_FILES, ids=[b[0] for b in BAD_FILES])
def test_bad_files_get_one_line_and_status_2(tmp_path, name, text, message):
    path = tmp_path / name
    if text is not None:
        path.write_text(text)
    out = run("solve", path)
    assert out.returncode == 2, (out.stdout, out.stderr)
    assert "Traceback" not in out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], out.stderr


def test_infeasible_result_exits_1(tmp_path):
    path = tmp_path / "light.json"
    path.write_text(
        json.dumps(
            {
                "waypoints": [[0, 0], [50, 20], [10, 40]],
                "max_velocity": 50,
                "max_acceleration": 50,
                "max_jerk": 50,
                "solver": {"method": "hs", "constraints": "penalty", "penalty_weight": 0.01, "iterations": 2000},
            }
        )
    )
    out = run("solve", path)
    assert out.returncode == 1, (out.stdout, out.stderr)
    assert "feasible: False" in out.stdout


@pytest.mark.parametrize("flag", ["--plot", "--comparison"])
def test_a_figure_without_matplotlib_is_one_line_and_exit_2(tmp_path, flag):
    # matplotlib blocked in a fresh interpreter: what a user without the "plot" extra sees.
    code = (
        "import sys; sys.modules['matplotlib'] = None; sys.modules['matplotlib.pyplot'] = None\n"
        "from hstraj.cli import main\n"
        f"sys.exit(main(['demo', '--iterations', '1000', {flag!r}, {str(tmp_path / 'f.png')!r}]))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 2
    assert out.stdout == ""
    assert out.stderr.strip().splitlines() == [f'hstraj: error: {flag} needs matplotlib: pip install "hstraj[plot]"']
    assert not (tmp_path / "f.png").exists()


def test_free_knots_beyond_64_bits_is_one_line_and_exit_2():
    out = run("solve", EXAMPLES / "paper.json", "--free-knots", 2**70)
    assert out.returncode == 2 and "Traceback" not in out.stderr, out.stderr
    assert out.stderr.strip() == "hstraj: error: free_knots[0] must be in [0, 1000], got 1.1805916207174113e21"


@pytest.mark.parametrize(
    "command,flag",
    [("solve", "--plot"), ("solve", "--convergence"), ("demo", "--comparison")],
)
def test_a_figure_format_matplotlib_cannot_write_is_refused_before_the_solve(tmp_path, command, flag):
    # It was matplotlib's ValueError with a traceback, after the whole solve.
    pytest.importorskip("matplotlib")
    target = [EXAMPLES / "paper.json"] if command == "solve" else ["--free-knots", 1]
    out = run(command, *target, flag, tmp_path / "figure.xyz")
    assert out.returncode == 2 and out.stdout == "", (out.stdout, out.stderr)
    assert out.stderr.startswith(f"hstraj: error: {flag} '{tmp_path / 'figure.xyz'}': matplotlib cannot write '.xyz'")
    assert len(out.stderr.strip().splitlines()) == 1


def test_an_output_that_fails_without_a_file_name_is_named(monkeypatch, tmp_path, capsys):
    # A write that fails at close (`--csv /proc/version`: EIO) raised an OSError without a
    # file name: the error line was ": Input/output error".
    import errno

    import hstraj.cli

    def failing(self, path, dt):
        raise OSError(errno.EIO, "Input/output error")

    monkeypatch.setattr(hstraj.Trajectory, "to_csv", failing)
    target = tmp_path / "samples.csv"
    status = hstraj.cli.main(["solve", str(EXAMPLES / "paper.json"), "--iterations", "1000", "--csv", str(target)])
    assert status == 2
    assert capsys.readouterr().err.strip() == f"hstraj: error: {target}: Input/output error"
