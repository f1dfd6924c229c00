"""The core's native interior-point method (`CoreProblem.native_solve`) through Python: its
end points are feasible under dense sampling, each solver's optimum is a fixed point of the
other (IPOPT and the native method from each other's end point find nothing better), the
continuation on it reaches the paper's reference optima, and bad starts are refused."""

import numpy as np
import pytest

import hstraj
from helpers import assert_respects_limits_densely, random_problem, with_limits
from hstraj._continuation import continuation
from hstraj._ipopt import IpoptSolver
from hstraj._result import Result


def native(problem, z, variables="raw"):
    x, status, iterations = problem._core.native_solve(np.array([z]), variables=[variables])[0]
    return Result(problem, x, method="native", status="converged"), status, iterations


CASES = [
    random_problem(41, 2, 3),
    random_problem(42, 3, 5),
    random_problem(43, 1, 4).with_free_knots(1),
    random_problem(44, 3, 3).with_free_knots(2),
    with_limits(random_problem(45, 2, 4), 3.0),
    with_limits(random_problem(46, 3, 3).with_free_knots(1), 5.0),
]


#: Cases the native method does not converge on from the naive start yet, in each variable
#: set (it crawls along the constraints; IPOPT's restoration phase is what it lacks): its
#: motion there must still be feasible and no longer than the start's.
NOT_CONVERGING = {"raw": {2}, "scaled": set()}


@pytest.mark.parametrize("variables", ["raw", "scaled"])
@pytest.mark.parametrize("case", range(len(CASES)))
def test_native_and_ipopt_agree(case, variables):
    problem = CASES[case]
    start = problem.naive_start()
    mine, status, _ = native(problem, start, variables)
    assert mine.feasible
    assert_respects_limits_densely(mine)
    # Never slower than the start.
    assert mine.total_time <= hstraj.Result(problem, start, method="sqp", status="stopped").total_time * (1 + 1e-12)
    if case in NOT_CONVERGING[variables]:
        assert status == "max_iterations"
        return
    assert status in ("converged", "acceptable"), status
    ipopt = IpoptSolver(problem)
    theirs = ipopt.solve(start)
    # Each end point is a local optimum for the other solver: from it the other finds no
    # feasible motion shorter by more than 1e-6.
    again = ipopt.solve(mine.x)
    if again.feasible:
        assert again.total_time >= mine.total_time * (1 - 1e-6), (again.total_time, mine.total_time)
    if theirs.feasible:
        back, _, _ = native(problem, theirs.x, variables)
        assert back.feasible
        assert back.total_time >= theirs.total_time * (1 - 1e-6) or theirs.total_time > mine.total_time
        assert back.total_time <= theirs.total_time * (1 + 1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("e, reference", [(1, 7.874780), (2, 7.713157)])
def test_the_continuation_on_the_native_method_reaches_the_reference_optima(e, reference):
    problem = hstraj.paper_problem().with_free_knots(e)
    base = hstraj.solve(hstraj.paper_problem(), method="sqp")
    r = continuation(problem, base, "hybrid", local="native")
    assert r.feasible and r.settings["local_solver"] == "native"
    assert r.total_time == pytest.approx(reference, rel=1e-6)
    assert_respects_limits_densely(r)


def test_bad_starts_are_refused():
    p = hstraj.paper_problem().with_free_knots(1)
    core = p._core
    good = p.naive_start()
    with pytest.raises(hstraj.InvalidArgumentError, match="starts must have length"):
        core.native_solve(np.array([good[:-1]]))
    bad = good.copy()
    bad[0] = -1.0
    with pytest.raises(hstraj.InvalidArgumentError, match="starts"):
        core.native_solve(np.array([bad]))
    bad = good.copy()
    bad[-1] = np.nan
    with pytest.raises(hstraj.InvalidArgumentError):
        core.native_solve(np.array([bad]))
    assert core.native_solve(np.zeros((0, p.n_variables))) == []


@pytest.mark.parametrize("option", ["tolerance", "theta_max_factor"])
@pytest.mark.parametrize("value", [0.0, -1e-12, float("nan"), float("inf")])
def test_the_options_must_be_positive_and_finite(option, value):
    p = hstraj.paper_problem().with_free_knots(1)
    with pytest.raises(hstraj.InvalidArgumentError, match=option):
        p._core.native_solve(np.array([p.naive_start()]), **{option: value})


def test_a_tighter_tolerance_takes_the_end_point_closer_to_the_optimum():
    # The last barrier parameter is a tenth of the tolerance, and the end point's total time
    # lies above the optimum by about that times the active limits.
    p = random_problem(47, 3, 30)
    z = p.naive_start()
    loose, tight = (
        hstraj.Result(
            p,
            p._core.native_solve(np.array([z]), variables=["scaled"], tolerance=t)[0][0],
            method="native",
            status="converged",
        )
        for t in (1e-8, 1e-12)
    )
    reference = hstraj.solve(p, method="ipopt").total_time
    assert tight.total_time < loose.total_time
    assert tight.total_time <= reference * (1 + 1e-11) < loose.total_time


def test_an_iteration_cap_stops_a_solve_where_the_full_one_would_go_on():
    # Solves are deterministic: capped at k iterations, a solve ends after exactly k of the
    # full solve's, with a motion no slower than its start (the cap is how one measures where
    # a solve stands after k iterations: BENCHMARKS.md, "Racing the portfolio's starts").
    p = hstraj.paper_problem().with_free_knots(1)
    z = p.naive_start()
    (_, status, full), (x, capped, iterations) = (
        p._core.native_solve(np.array([z]), max_iterations=cap)[0] for cap in (None, 5)
    )
    assert full > 5 and status in ("converged", "acceptable")
    assert (capped, iterations) == ("max_iterations", 5)
    assert Result(p, x, method="native", status="stopped").total_time <= Result(
        p, z, method="native", status="stopped"
    ).total_time * (1 + 1e-12)


def test_the_variable_sets_and_inertia_tests_are_checked():
    p = hstraj.paper_problem().with_free_knots(1)
    starts = np.array([p.naive_start()] * 2)
    with pytest.raises(hstraj.InvalidArgumentError, match="variables must be one of 'raw', 'scaled', got 'unit'"):
        p._core.native_solve(starts, variables=["raw", "unit"])
    with pytest.raises(hstraj.InvalidArgumentError, match="variables must have length 2"):
        p._core.native_solve(starts, variables=["raw"])
    with pytest.raises(hstraj.InvalidArgumentError, match="inertia must be one of 'signs', 'count', got 'sign'"):
        p._core.native_solve(starts, inertia=["count", "sign"])
    with pytest.raises(hstraj.InvalidArgumentError, match="inertia must have length 2"):
        p._core.native_solve(starts, inertia=["count"] * 3)
    # A long wrong name is cut in the message.
    with pytest.raises(hstraj.InvalidArgumentError) as caught:
        p._core.native_solve(starts, variables=["raw", "x" * 10_000])
    assert len(str(caught.value)) < 300


WITHOUT_CASADI = """
import sys
sys.modules["casadi"] = None  # import casadi now raises ImportError
import numpy as np
import hstraj
r = hstraj.solve(hstraj.paper_problem().with_free_knots(1))
print(r.settings["local_solver"], r.feasible, repr(r.total_time))
rng = np.random.default_rng(0)
long = hstraj.Problem(np.cumsum(rng.uniform(-30, 30, (48, 3)), axis=0), [100] * 3, [60] * 3, [70] * 3)
r = hstraj.solve(long)
print(r.method, r.feasible, r.message.split(":")[0])
try:
    hstraj.solve(long, method="ipopt")
except ImportError as err:
    print("ipopt:", err)
"""


def test_the_default_needs_no_casadi():
    """Where casadi cannot be imported (it has no wheel for every platform) the default
    still solves free knots and long paths, on the native method; method="ipopt" says what
    it needs."""
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", WITHOUT_CASADI], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    free, long, ipopt = out.stdout.splitlines()
    local, feasible, total = free.split()
    assert (local, feasible) == ("native", "True")
    assert float(total) == pytest.approx(7.874780, rel=1e-6)
    assert long.split()[:3] == ["native", "True", "native"]
    assert ipopt == 'ipopt: method="ipopt" needs casadi: pip install casadi'


def test_a_start_given_twice_is_solved_once_and_shares_its_end_point():
    from hstraj._native import native_runs

    problem = hstraj.paper_problem().with_free_knots(1)
    a, b = problem.naive_start(), continuation_start_of(problem)
    runs = native_runs(problem, [a, b, a.copy(), b])
    alone = native_runs(problem, [a, b])
    for (copy, _), (first, _) in zip(runs[2:], runs[:2]):
        np.testing.assert_array_equal(copy.x, first.x)
        assert (copy.nit, copy.nfev) == (0, 0)  # no iterations of its own
    for (shared, converged), (own, own_converged) in zip(runs[:2], alone):
        np.testing.assert_array_equal(shared.x, own.x)
        assert shared.nit == own.nit > 0 and converged == own_converged


def continuation_start_of(problem):
    """The paper's optimum without free knots with `problem`'s knots inserted on it."""
    from hstraj._continuation import insert_knots

    base = hstraj.solve(problem.with_free_knots(0))
    return insert_knots(base, problem)


@pytest.mark.parametrize(
    "e, moving, counted_converges",
    [(2, False, True), (3, False, True), (3, False, False), (2, True, True), (3, True, True)],
)
def test_the_inertia_by_count_follows_where_the_default_did_not_converge(e, moving, counted_converges, monkeypatch):
    """A level's starts that no native solve converged from are solved again with the inertia
    judged by count (`_continuation.COUNTED`): at rest at every free-knot count, in motion up
    to `RANDOM_UP_TO` per interval (`counted_follows`; measured, beyond it cost optima in
    motion); IPOPT follows from those that still did not converge."""
    from hstraj import _continuation, _ipopt

    paper = hstraj.paper_problem()
    start = {"start_velocity": 0.1 * paper.max_velocity} if moving else {}
    level = hstraj.Problem(
        paper.waypoints, paper.max_velocity, paper.max_acceleration, paper.max_jerk, free_knots=e, **start
    )
    starts = [level.naive_start(), level.naive_start() * 1.1]
    calls, ipopt_starts = [], []
    real = _continuation.native_runs

    def native_runs(problem, zs, options=None):
        options = options or _continuation.NativeOptions()
        calls.append((options.inertia, len(zs), options.max_iterations))
        runs = real(problem, zs, options)
        # The first start "did not converge" with the signs; with the count as given.
        if options.inertia == "count":
            return [(r, counted_converges) for r, _ in runs]
        return [(r, converged and k != 0) for k, (r, converged) in enumerate(runs)]

    monkeypatch.setattr(_continuation, "native_runs", native_runs)
    monkeypatch.setattr(_continuation, "_ipopt_from_each", lambda solver, zs: ipopt_starts.extend(zs) or [])
    monkeypatch.setattr(_ipopt, "available", lambda: True)
    runs = _continuation.solve_level(level, starts, "native")
    if moving and e > _continuation.RANDOM_UP_TO:
        assert calls == [("signs", 2, None)] and len(runs) == 2
        assert [list(z) for z in ipopt_starts] == [list(starts[0])]
        return
    # With IPOPT's iteration cap: measured, a native iteration costs a tenth of IPOPT's.
    counted = ("count", 1, _continuation.FALLBACK_MAX_ITER)
    assert calls == [("signs", 2, None), counted] and len(runs) == 3
    assert "inertia by count" in runs[2].message
    assert [list(z) for z in ipopt_starts] == ([] if counted_converges else [list(starts[0])])
