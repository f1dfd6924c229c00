"""IPOPT's view of the core's simultaneous formulation (`_ipopt._Model`, through
`CoreProblem.simultaneous_model`): what casadi hands IPOPT (the objective over its unit, the
sparse Jacobian, the upper triangle of the Lagrangian's Hessian) matches central differences
of the core's own values, and the model refuses wrong lengths with hstraj's errors."""

import numpy as np
import pytest

import hstraj
from helpers import random_problem, with_limits
from hstraj import _ipopt

pytest.importorskip("casadi")


CASES = [
    random_problem(51, 2, 4),
    random_problem(52, 3, 3).with_free_knots(1),
    with_limits(random_problem(53, 2, 3), 4.0, jerk_weight=0.01),
]


def dense(value) -> np.ndarray:
    return np.array(value.full())


def central_differences(function, x, step=1e-6):
    columns = []
    for i in range(len(x)):
        up, down = x.copy(), x.copy()
        up[i] += step
        down[i] -= step
        columns.append((function(up) - function(down)) / (2 * step))
    return np.array(columns).T


@pytest.mark.parametrize("case", range(len(CASES)))
def test_what_ipopt_sees_matches_central_differences(case):
    problem = CASES[case]
    model = _ipopt._Model(problem)
    core = model.core
    rng = np.random.default_rng(case)
    x = model.start(problem.naive_start())
    x = x + rng.uniform(-1e-2, 1e-2, x.size) * np.maximum(np.abs(x), 1e-2)  # off the start's special values
    unit = 7.0
    f, g, grad_f, jac_g, hess_lag = model.oracles
    assert float(f(x, unit)) == pytest.approx(core.objective(x) / unit, rel=1e-14)
    np.testing.assert_array_equal(dense(g(x, unit)).ravel(), core.constraints(x))
    gradient = dense(grad_f(x, unit)[1]).ravel()
    np.testing.assert_allclose(
        gradient, central_differences(lambda y: np.array([core.objective(y)]), x)[0] / unit, rtol=1e-5, atol=1e-7
    )
    jacobian = dense(jac_g(x, unit)[1])
    expected = central_differences(core.constraints, x)
    np.testing.assert_allclose(jacobian, expected, rtol=1e-5, atol=1e-6 * np.abs(expected).max())
    lam_f, lam_g = 0.5, rng.normal(size=core.n_constraints)
    upper = dense(hess_lag(x, unit, lam_f, lam_g))
    assert np.all(np.tril(upper, -1) == 0), "IPOPT takes the upper triangle"
    full = upper + np.triu(upper, 1).T

    rows, cols = core.jacobian_structure()

    def lagrangian_gradient(y):
        # From the core's Jacobian, itself checked against the constraints' differences above.
        jacobian = np.zeros((core.n_constraints, core.n_variables))
        np.add.at(jacobian, (rows, cols), core.jacobian(y))
        return lam_f * core.objective_gradient(y) / unit + jacobian.T @ lam_g

    expected = central_differences(lagrangian_gradient, x)
    np.testing.assert_allclose(full, expected, rtol=1e-5, atol=1e-6 * np.abs(expected).max())


def test_the_model_refuses_wrong_lengths():
    problem = CASES[1]
    core = problem._core.simultaneous_model()
    x = np.zeros(core.n_variables)
    with pytest.raises(hstraj.InvalidArgumentError, match="x must have length"):
        core.constraints(x[:-1])
    with pytest.raises(hstraj.InvalidArgumentError, match="multipliers must have length"):
        core.hessian(x, 1.0, np.zeros(core.n_constraints + 1))
    with pytest.raises(hstraj.InvalidArgumentError, match="z must have length"):
        core.start(np.ones(core.n_decision + 1))
    bad = problem.naive_start()
    bad[0] = np.nan
    assert core.start(bad) is None
    with pytest.raises(hstraj.NumericalRangeError, match="not finite"):
        _ipopt.IpoptSolver(problem).solve(bad)
