"""Each back end through the table (`_backends.BACKENDS[name].run`) on the paper's problem:
it returns a `Run` (never a `Result`, never raising for a Ctrl-C), feasible when sampled
densely, at the formulation's optimum for the local solvers; and its options are a frozen
type of its own."""

import dataclasses

import numpy as np
import pytest

import hstraj
from helpers import PAPER_OPTIMUM, assert_respects_limits_densely
from hstraj._backends import BACKENDS
from hstraj._result import Result
from hstraj._run import Run


def test_the_table_is_read_only_and_names_every_back_end():
    assert sorted(BACKENDS) == ["hs", "ipopt", "native", "slsqp"]
    with pytest.raises(TypeError):
        BACKENDS["mine"] = BACKENDS["hs"]  # type: ignore[index]
    for name, backend in BACKENDS.items():
        assert backend.name == name
        options = backend.options()
        assert dataclasses.is_dataclass(options)
        field = dataclasses.fields(options)[0].name
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(options, field, None)


@pytest.mark.parametrize("name", ["slsqp", "ipopt", "native"])
def test_each_local_back_end_reaches_the_paper_optimum_from_the_naive_start(name):
    problem = hstraj.paper_problem()
    backend = BACKENDS[name]
    run = backend.run(problem, None, backend.options())
    assert type(run) is Run and run.status == "converged", run.message
    assert run.total_time == pytest.approx(PAPER_OPTIMUM, rel=1e-9)
    assert_respects_limits_densely(run)


#: Each local back end's options for a single iteration.
ONE_ITERATION = {"slsqp": dict(maxiter=1, restarts=0), "ipopt": dict(max_iter=1), "native": dict(max_iterations=1)}


@pytest.mark.parametrize("name", ["slsqp", "ipopt", "native"])
def test_each_local_back_end_starts_where_it_is_told(name):
    # One iteration from a start 0.1% above the optimum ends near it; from the naive start
    # (11.1 s) it does not.
    problem = hstraj.paper_problem()
    backend = BACKENDS[name]
    options = backend.options(**ONE_ITERATION[name])
    near = backend.run(problem, None, backend.options()).intervals * (1 + 1e-3)
    assert abs(backend.run(problem, near, options).total_time - PAPER_OPTIMUM) < 0.01
    assert abs(backend.run(problem, None, options).total_time - PAPER_OPTIMUM) > 0.1


def test_harmony_search_through_the_table_gives_the_bits_of_solve():
    problem = hstraj.paper_problem()
    backend = BACKENDS["hs"]
    options = backend.options(settings=hstraj.HarmonyConfig(iterations=5_000, seed=3))
    run = backend.run(problem, None, options)
    solved = hstraj.solve(problem, method="hs", iterations=5_000, seed=3)
    assert type(run) is Run and not isinstance(run, Result)
    assert np.array_equal(run.x, solved.x) and run.nit == solved.nit == 5_000


def test_a_prepared_back_end_solves_many_starts_as_one_run_each():
    problem = hstraj.paper_problem().with_free_knots(1)
    solve = BACKENDS["ipopt"].prepare(problem, BACKENDS["ipopt"].options())
    first, again = solve(None), solve(None)
    assert np.array_equal(first.x, again.x) and first.nit == again.nit


def test_the_back_ends_options_are_theirs():
    problem = hstraj.paper_problem()
    capped = BACKENDS["ipopt"].run(problem, None, BACKENDS["ipopt"].options(max_iter=2))
    assert capped.nit == 2 and capped.status == "stopped"
    one_pass = BACKENDS["slsqp"].run(problem, None, BACKENDS["slsqp"].options(maxiter=1, restarts=0))
    assert one_pass.nit == 1 and one_pass.settings["passes"] == 1
    native = BACKENDS["native"].run(problem, None, BACKENDS["native"].options(variables=("scaled",), max_iterations=3))
    assert native.nit == 3 and "scaled" in native.message
    with pytest.raises(TypeError):
        BACKENDS["slsqp"].options(max_iter=3)  # IPOPT's name, not SLSQP's
