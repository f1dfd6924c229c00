"""`solve(p, time_limit=t)` as one deadline for every stage of the composite strategies
("auto", "hybrid"): Harmony Search, the native method, IPOPT and the free-knot continuation.
No wall time is asserted (the machines are shared): a stage's status says the deadline
reached it, and the motion returned must be feasible and a motion of the problem asked."""

import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import hstraj
from helpers import assert_respects_limits_densely
from hstraj import _budget, _ipopt, _native, _solve
from hstraj._hs import SearchOptions
from hstraj._run import Status

#: The paper's optimum without free knots (problem.md): the default's continuation starts
#: from it.
PAPER_OPTIMUM = 8.530954417


def test_a_deadline_is_the_thread_s_own_and_the_earlier_one_wins():
    assert _budget.remaining() is None and not _budget.passed() and _budget.stage_limit(2.0) == 2.0
    with _budget.deadline(100.0):
        assert 99.0 < _budget.remaining() <= 100.0
        assert _budget.stage_limit(2.0) == 2.0 and 99.0 < _budget.stage_limit() <= 100.0
        with _budget.deadline(1000.0):
            assert _budget.remaining() <= 100.0
        with _budget.deadline(None):
            assert 99.0 < _budget.remaining() <= 100.0
        seen = []
        other = threading.Thread(target=lambda: seen.append(_budget.remaining()))
        other.start()
        other.join()
        assert seen == [None]
    assert _budget.remaining() is None
    with _budget.deadline(0.0):
        assert _budget.passed() and _budget.remaining() == 0.0
        # A stage started at the deadline is still given a positive time limit (the core
        # refuses others), and stops at its first check.
        assert _budget.stage_limit() == _budget.SHORTEST and _budget.stage_limit(5.0) == _budget.SHORTEST


def test_a_time_limit_alone_does_not_make_the_default_search():
    p = hstraj.paper_problem().with_free_knots(1)
    assert not SearchOptions.from_keywords({"time_limit": 1.0}).given
    assert _solve.choose(p, SearchOptions.from_keywords({"time_limit": 1.0}).given) == "free knots"
    assert SearchOptions.from_keywords({"time_limit": 1.0, "iterations": 10}).given


@pytest.mark.parametrize("method", ["auto", "hybrid"])
def test_a_time_limit_cuts_the_free_knot_continuation_short_with_a_feasible_motion(method):
    # Unlimited, the paper's problem at e = 4 runs four levels of native solves (0.3-1 s on
    # a 2-core VM); 20 ms leaves the continuation no time for its last levels.
    p = hstraj.paper_problem().with_free_knots(4)
    r = hstraj.solve(p, method=method, time_limit=0.02)
    assert r.status == "time_limit" and r.success and r.feasible
    assert r.problem == p and r.free_positions.shape == (12, 6)
    # Never longer than the motion without free knots the continuation started from (the
    # default's own is the paper's optimum; "hybrid"'s a search's, cut short too).
    base = r.settings["continuation_total_times"][0]
    assert r.total_time <= base * (1 + 1e-9)
    if method == "auto":
        assert base == pytest.approx(PAPER_OPTIMUM, rel=1e-9)
    assert_respects_limits_densely(r)


def test_a_time_limit_the_solve_does_not_reach_changes_nothing_it_returns():
    p = hstraj.paper_problem().with_free_knots(1)
    unlimited = hstraj.solve(p)
    limited = hstraj.solve(p, time_limit=600.0)
    assert limited.status == unlimited.status == "converged"
    assert limited.total_time == pytest.approx(unlimited.total_time, rel=1e-9)


def test_the_native_method_stops_at_the_deadline():
    p = hstraj.paper_problem().with_free_knots(2)
    with _budget.deadline(0.0):
        ((run, converged),) = _native.distinct_runs(p, [p.naive_start()])
    assert not converged and run.status == Status.STOPPED and run.feasible
    assert "time_limit" in run.message and run.nit <= 2


@pytest.mark.skipif(not _ipopt.available(), reason="casadi is not importable")
def test_ipopt_stops_at_the_deadline():
    p = hstraj.paper_problem().with_free_knots(1)
    solver = _ipopt.IpoptSolver(p)
    with _budget.deadline(0.0):
        run = solver.solve(np.asarray(p.naive_start()))
    # The iteration callback asks every `STOP_CHECK_EVERY_FREE` iterations with free knots.
    assert run.status == Status.STOPPED and "time limit" in run.message
    assert run.nit <= _ipopt.STOP_CHECK_EVERY_FREE


def test_the_first_time_limited_solve_of_a_process_does_not_spend_its_limit_on_imports():
    # SciPy's optimizer (0.44 s to import here, on first use otherwise) is loaded before the
    # clock starts: without that, the first solve of a process returned the motion without
    # free knots (8.530954 s) at limits of 0.15 and 0.25 s, its time spent on the import.
    code = textwrap.dedent(
        """
        import hstraj
        r = hstraj.solve(hstraj.paper_problem().with_free_knots(1), time_limit=0.2)
        print(r.total_time)
        """
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert float(out.stdout) < PAPER_OPTIMUM - 0.1


@pytest.mark.slow
def test_a_time_limit_holds_beside_another_solve_on_another_thread():
    # The core's parallel work shared rayon's one global pool, whose workers take every task
    # of a running portfolio before a newly injected one: beside an unlimited free-knot solve
    # the limited one's native solves started only after its deadline, and it returned the
    # motion without free knots (8.530954 s) after 0.9 s. Each call has a pool of its own now.
    limited = hstraj.paper_problem().with_free_knots(1)
    hstraj.solve(limited, time_limit=0.05)  # this process's first solves' imports, out of the way
    other = threading.Thread(target=hstraj.solve, args=(hstraj.paper_problem().with_free_knots(2),))
    other.start()
    time.sleep(0.3)  # the other solve into its last level (42 starts in both variable sets: most of its 0.9 s)
    try:
        result = hstraj.solve(limited, time_limit=0.3)
    finally:
        other.join()
    assert result.total_time < PAPER_OPTIMUM - 0.5  # the e = 1 optimum is 7.874780
    assert_respects_limits_densely(result)
