"""Ctrl-C, threads, processes, pickling and progress: the solve as a process sees it."""

import concurrent.futures
import pickle
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import hstraj

#: A progress bar for a child's search that prints "started" at its first update, which the
#: core's waiting thread makes once the search has done iterations: the parent then knows the
#: search is running, with no guess at how long that takes (tqdm itself is replaced).
STARTED_BAR = textwrap.dedent(
    """
    import tqdm.auto

    class StartedBar:
        def __init__(self, *args, **kwargs):
            self.n, self.total, self.told = 0, kwargs.get("total"), False

        def update(self, count):
            self.n += count
            if self.n > 0 and not self.told:
                # Told first: the Ctrl-C the test sends on reading the line can interrupt
                # `print` after the line is out, and the search's last update would then
                # print it again (what made the hybrid's test fail on CPython 3.9).
                self.told = True
                print("started", flush=True)

        def close(self):
            pass

    tqdm.auto.tqdm = StartedBar
    """
)

LONG_SOLVE = STARTED_BAR + textwrap.dedent(
    """
    import sys, hstraj
    try:
        hstraj.solve(hstraj.paper_problem(), method="hs", iterations=10**11, runs={runs}, progress=True)
    except KeyboardInterrupt as err:
        r = err.result
        print("interrupted", r.status, r.feasible, r.total_time, r.nit < 10**11, flush=True)
        raise
    """
)


def interrupted_output(code: str, delay: float):
    """`(stdout, stderr)` of `code` run in a child Python sent SIGINT `delay` seconds after it
    prints "started"; fails the test if the child does not end within 30 s of the signal."""
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "started"
    time.sleep(delay)
    child.send_signal(signal.SIGINT)
    try:
        return child.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        child.kill()
        pytest.fail("the child did not stop on SIGINT")


@pytest.mark.parametrize("runs", [1, 2])
def test_ctrl_c_stops_a_long_solve(runs):
    out, err = interrupted_output(LONG_SOLVE.format(runs=runs), 0.0)  # "started" from inside the loop
    # The exception carries the best point found: feasible, and better than the paper's.
    words = out.split()
    assert words[:3] == ["interrupted", "interrupted", "True"], out
    assert float(words[3]) < 8.6 and words[4] == "True", out
    assert "KeyboardInterrupt" in err
    assert "PanicException" not in err


def test_concurrent_solves_equal_sequential_ones(paper):
    seeds = [0, 1, 2, 3]
    sequential = [hstraj.solve(paper, method="hs", iterations=20_000, seed=s).intervals for s in seeds]
    with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
        concurrent_ = list(
            pool.map(lambda s: hstraj.solve(paper, method="hs", iterations=20_000, seed=s).intervals, seeds)
        )
    for a, b in zip(sequential, concurrent_):
        assert np.array_equal(a, b)


def test_same_seed_is_bit_identical_across_processes(paper):
    code = (
        "import hstraj; p = hstraj.paper_problem(); "
        "print(hstraj.solve(p, method='hs', iterations=20000, seed=5).intervals.tobytes().hex())"
    )
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    here = hstraj.solve(paper, method="hs", iterations=20_000, seed=5).intervals.tobytes().hex()
    assert other == here


def test_runs_setting_does_not_change_a_run(paper):
    alone = hstraj.solve(paper, method="hs", iterations=10_000, seed=2)
    among_two = hstraj.solve(paper, method="hs", iterations=10_000, seed=1, runs=2).runs[1]
    among_five = hstraj.solve(paper, method="hs", iterations=10_000, seed=0, runs=5).runs[2]
    assert np.array_equal(alone.intervals, among_two.intervals)
    assert np.array_equal(alone.intervals, among_five.intervals)


def test_problem_result_trajectory_pickle(paper):
    lo, hi = paper.waypoints.min(axis=0) - 5, paper.waypoints.max(axis=0) + 5
    p = hstraj.Problem(
        paper.waypoints, paper.max_velocity, 80.0, paper.max_jerk, min_position=lo, max_position=hi, jerk_weight=0.01
    )
    r = hstraj.solve(p, method="hs", iterations=5_000, runs=2)
    for thing in (p, r, r.trajectory, paper):
        clone = pickle.loads(pickle.dumps(thing))
        assert type(clone) is type(thing)
    assert pickle.loads(pickle.dumps(p)) == p
    back = pickle.loads(pickle.dumps(r))
    assert np.array_equal(back.intervals, r.intervals) and back.total_time == r.total_time
    assert len(back.runs) == 2 and back.settings == r.settings
    assert np.array_equal(back.history, r.history)
    tr = pickle.loads(pickle.dumps(r.trajectory))
    t = np.linspace(0, tr.duration, 11)
    assert np.array_equal(tr.sample(t).position, r.trajectory.sample(t).position)


def test_progress_bar(paper, capsys):
    r = hstraj.solve(paper, method="hs", iterations=300_000, progress=True)
    assert r.iterations == 300_000
    err = capsys.readouterr().err
    assert "hstraj" in err and "300k/300k" in err and "100%" in err


def test_a_time_limit_ends_the_search_with_its_best_point(paper):
    r = hstraj.solve(paper, method="hs", iterations=10**11, time_limit=0.2)
    assert r.status == hstraj.Status.TIME_LIMIT and r.status == "time_limit"
    assert r.success and r.feasible
    assert 0 < r.nit < 10**11 and r.nfev > r.nit
    assert r.settings["time_limit"] == 0.2


def test_a_time_limit_applies_to_every_parallel_run(paper):
    r = hstraj.solve(paper, method="hs", iterations=10**11, time_limit=0.2, runs=3)
    assert [run.status for run in r.runs] == ["time_limit"] * 3
    assert r.feasible


def test_the_progress_callback_error_propagates_and_stops_the_search(paper, monkeypatch):
    import tqdm.auto

    class Broken:
        def __init__(self, *args, **kwargs):
            self.n, self.total = 0, kwargs.get("total")

        def update(self, n):
            raise RuntimeError("progress bar broke")

        def close(self):
            pass

    monkeypatch.setattr(tqdm.auto, "tqdm", Broken)
    with pytest.raises(RuntimeError, match="progress bar broke"):
        hstraj.solve(paper, method="hs", iterations=10**11, progress=True)


IPOPT_SOLVE = textwrap.dedent(
    """
    import numpy as np, hstraj
    rng = np.random.default_rng(0)
    problem = hstraj.Problem(np.cumsum(rng.uniform(-30, 30, size=(600, 7)), axis=0), 100.0, 60.0, 70.0)
    from hstraj import _ipopt

    class AnnouncingFlag:
        # The Ctrl-C flag as IPOPT's iteration callback reads it: "started" at its first read,
        # after IPOPT's first iteration, so the parent signals a solve that is running.
        def __init__(self, flag):
            self.flag, self.told = flag, False

        def __getitem__(self, i):
            if not self.told:
                print("started", flush=True)
                self.told = True
            return self.flag[i]

    real = _ipopt._stop_request
    _ipopt._stop_request = lambda n_x, n_g, n_p, flag: real(n_x, n_g, n_p, AnnouncingFlag(flag))
    solver = _ipopt.IpoptSolver(problem)
    # A back end returns a Ctrl-C as a status: the point IPOPT reached, not its start (it
    # made iterations; their first iterates can be longer than the start, so the total time
    # says nothing yet). `solve` alone raises.
    run = solver.solve(problem.naive_start())
    print(run.status, run.feasible, run.nit > 0, flush=True)
    """
)


def test_ctrl_c_stops_an_ipopt_solve_with_its_point():
    child = subprocess.Popen(
        [sys.executable, "-c", IPOPT_SOLVE], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    assert child.stdout.readline().strip() == "started"  # IPOPT made its first iteration
    child.send_signal(signal.SIGINT)  # the whole solve takes about 2 s (40 iterations)
    out, err = child.communicate(timeout=60)
    assert out.split() == ["interrupted", "True", "True"], (out, err[-500:])
    assert child.returncode == 0 and "KeyboardInterrupt" not in err, err[-500:]
    assert "WARNING" not in err  # casadi's own interrupt path is not taken


FREE_KNOT_SOLVE = textwrap.dedent(
    """
    import hstraj
    problem = hstraj.paper_problem().with_free_knots(4)
    print("started", flush=True)
    try:
        hstraj.solve(problem, method="ipopt")
        print("finished", flush=True)
    except KeyboardInterrupt as err:
        r = err.result
        print("interrupted", r.status, r.feasible, r.problem == problem, r.total_time < 8.6, flush=True)
        raise
    """
)


def test_ctrl_c_in_the_free_knot_continuation_gives_a_motion_of_the_callers_problem():
    # The solve's lazy imports (SciPy for the BLAS controller, casadi) before "started": on a
    # loaded CI the signal 1 s after it landed inside SciPy's import, before any point.
    code = 'import hstraj\nhstraj.solve(hstraj.paper_problem(), method="ipopt")\n' + FREE_KNOT_SOLVE
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "started"
    time.sleep(1.0)  # inside the continuation's first levels (the whole solve takes seconds)
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=60)
    if out.strip() == "finished":
        pytest.skip("the solve ended before the signal (a fast machine)")
    # Every free knot of the caller's problem present, the motion feasible and no longer
    # than the paper's spline (the continuation starts from its optimum).
    assert out.split() == ["interrupted", "interrupted", "True", "True", "True"], (out, err[-500:])
    assert "WARNING" not in err


def test_ctrl_c_in_the_hybrids_search_with_free_knots_gives_a_motion_of_the_callers_problem():
    # "started" comes from inside the Harmony Search of the spline without free knots.
    code = STARTED_BAR + FREE_KNOT_SOLVE.replace('print("started", flush=True)\n', "").replace(
        'method="ipopt"', 'method="hybrid", iterations=10**11, progress=True'
    )
    out, err = interrupted_output(code, 0.0)
    assert out.split() == ["interrupted", "interrupted", "True", "True", "True"], (out, err[-500:])


NATIVE_PORTFOLIO = textwrap.dedent(
    """
    import numpy as np, hstraj
    from hstraj._continuation import random_starts
    problem = hstraj.paper_problem().with_free_knots(4)
    starts = np.array(random_starts(problem, 400))
    print("started", flush=True)
    runs = problem._core.native_solve(starts)
    statuses = [status for _, status, _ in runs]
    feasible = all(problem.evaluate(x[:problem.n_intervals], x[problem.n_intervals:].reshape(-1, 6)).feasible
                   for x, _, _ in runs)
    print(len(runs), statuses.count("interrupted") > 0, feasible, flush=True)
    """
)


def test_ctrl_c_stops_a_native_portfolio_with_every_point_it_reached():
    # 400 native solves at e = 4 take tens of seconds; a Ctrl-C stops them all at their next
    # iteration, and every start has its (feasible) point in order.
    out, err = interrupted_output(NATIVE_PORTFOLIO, 0.5)
    assert out.split() == ["400", "True", "True"], (out, err[-500:])
