"""The interior-point method: IPOPT (through casadi, which bundles it) on the simultaneous
formulation of the timing problem.

SLSQP sees the reduced problem (intervals and free positions only, accelerations solved
inside every evaluation): its Jacobian is dense and its QP has every constraint of every
knot, so its cost grows with the cube of the problem and it stalls where many limits are
active together (measured: BENCHMARKS.md). Here the knot accelerations are variables too and
the spline equations are equality constraints, so every constraint involves a few
neighbouring variables, casadi gives IPOPT exact sparse first and second derivatives, and
interior-point iterations do not care how many constraints are active.

Velocity on an interval is the quadratic ``v(s)``, ``s`` in [0, 1]; its limit must hold at
the interior extremum too, which exists only where acceleration changes sign. That case
split is not smooth, so each side of the limit is written as an exact smooth certificate
instead (Lukacs: a quadratic ``p`` is >= 0 on [0, 1] if and only if ``p(s) - lam s (1 - s)`` is
a nonnegative quadratic for some ``lam >= 0``), with one auxiliary ``lam`` per interval,
joint and side. The acceleration limits are bounds, the jerk limits linear in the
accelerations over the interval. Position limits are enforced at the knots here; the exact
check between knots is the core's (`solve` polishes with SLSQP when it fails).
"""

from __future__ import annotations

import time
from typing import Optional

import numpy as np

from ._problem import Problem
from ._result import Result, Status

#: IPOPT's tolerance on the scaled KKT conditions, its iteration cap, and its wall-time cap
#: per solve (s): a start that leads nowhere (some do, on free-knot problems) costs little.
TOL, MAX_ITER, MAX_WALL_TIME = 1e-12, 1000, 2.0
#: Smallest interval, relative to the start's mean interval. Where IPOPT would let two knots
#: merge (intervals of 1e-6 s), the spline system is so ill-conditioned that the exact time
#: scaling of the result misses by 1e-5 (measured on the paper's problem with 4 free knots);
#: at this floor the optimum is the same to 1e-8 and the scaling exact.
INTERVAL_FLOOR = 1e-3


def _casadi():
    try:
        import casadi
    except ImportError as err:  # pragma: no cover - a dependency, present unless removed
        raise ImportError('method="ipopt" needs casadi: pip install casadi') from err
    return casadi


class _Model:
    """The symbolic NLP of one problem: variables, constraints and their bounds."""

    def __init__(self, problem: Problem) -> None:
        ca = _casadi()
        self.problem = problem
        n, nj, nf = problem.n_knots, problem.n_joints, problem.n_free
        kinds = list(problem.knot_kinds)
        self.n, self.nj = n, nj
        h = ca.SX.sym("h", n - 1)
        free = ca.SX.sym("free", nf * nj)
        inner = ca.SX.sym("a", (n - 2) * nj)
        lam = ca.SX.sym("lam", 2 * (n - 1) * nj)
        self.sizes = (n - 1, nf * nj, (n - 2) * nj, 2 * (n - 1) * nj)
        w = problem.waypoints
        vc, ac, jc = problem.max_velocity, problem.max_acceleration, problem.max_jerk

        def a(k, j):
            return 0 if k in (0, n - 1) else inner[(k - 1) * nj + j]

        via = iter(range(problem.n_points))
        free_index = iter(range(nf))
        position = []
        for k, kind in enumerate(kinds):
            if kind == "via":
                p = next(via)
                position.append([float(w[p, j]) for j in range(nj)])
            elif kind == "free":
                f = next(free_index)
                position.append([free[f * nj + j] for j in range(nj)])
            elif k == 1:
                position.append([w[0, j] + h[0] ** 2 * a(1, j) / 6 for j in range(nj)])
            else:
                position.append([w[-1, j] + h[n - 2] ** 2 * a(n - 2, j) / 6 for j in range(nj)])
        g, lower, upper = [], [], []

        def add(expression, low, high):
            g.append(expression)
            lower.append(low)
            upper.append(high)

        for j in range(nj):
            scale = 1.0 / float(ac[j])
            for k in range(1, n - 1):
                # Velocity continuity at knot k, in units of the acceleration limit.
                residual = (
                    h[k - 1] * a(k - 1, j)
                    + 2 * (h[k - 1] + h[k]) * a(k, j)
                    + h[k] * a(k + 1, j)
                    - 6
                    * ((position[k + 1][j] - position[k][j]) / h[k] - (position[k][j] - position[k - 1][j]) / h[k - 1])
                )
                add(residual * scale, 0.0, 0.0)
            for i in range(n - 1):
                a0, a1, hi = a(i, j), a(i + 1, j), h[i]
                v0 = (position[i + 1][j] - position[i][j]) / hi - hi * (2 * a0 + a1) / 6
                if i > 0:
                    add(v0 / float(vc[j]), -1.0, 1.0)
                add((a1 - a0) / (hi * float(jc[j])), -1.0, 1.0)
                for side, sign in enumerate((1.0, -1.0)):
                    # p(s) = 1 - sign v(s) / VC >= 0 on [0, 1], v(s) = v0 + a0 h s + (a1 - a0) h s^2 / 2.
                    c0 = 1 - sign * v0 / float(vc[j])
                    c1 = -sign * a0 * hi / float(vc[j])
                    c2 = -sign * (a1 - a0) * hi / (2 * float(vc[j]))
                    lam_ = lam[(2 * i + side) * nj + j]
                    add(4 * c0 * (c2 + lam_) - (c1 - lam_) ** 2, 0.0, ca.inf)
                    add(c2 + lam_, 0.0, ca.inf)
            if problem.min_position is not None:
                low, high = float(problem.min_position[j]), float(problem.max_position[j])
                for k, kind in enumerate(kinds):
                    if kind != "via":
                        add((position[k][j] - low) / (high - low), 0.0, 1.0)
        objective = problem.time_weight * nj * ca.sum1(h)
        if problem.jerk_weight:
            jerk = sum((a(i + 1, j) - a(i, j)) ** 2 / h[i] for j in range(nj) for i in range(n - 1))
            objective = objective + problem.jerk_weight * jerk
        self.x = ca.vertcat(h, free, inner, lam)
        self.f = objective
        self.g = ca.vertcat(*g)
        self.lbg, self.ubg = np.array(lower, dtype=float), np.array(upper, dtype=float)
        self.velocity_limits = np.asarray(vc, dtype=float)

    def bounds(self, h_floor: float):
        nh, nfree, na, nlam = self.sizes
        ac = np.tile(np.asarray(self.problem.max_acceleration, dtype=float), self.n - 2)
        lbx = np.concatenate([np.full(nh, h_floor), np.full(nfree, -np.inf), -ac, np.zeros(nlam)])
        ubx = np.concatenate([np.full(nh, np.inf), np.full(nfree, np.inf), ac, np.full(nlam, np.inf)])
        return lbx, ubx

    def start(self, z: np.ndarray) -> np.ndarray:
        """The full variable vector at the decision vector `z`: accelerations from the core's
        spline, and each certificate's `lam` at the value that best certifies it."""
        problem = self.problem
        nh = problem.n_intervals
        tr = problem.trajectory(z[:nh], z[nh:].reshape(problem.n_free, problem.n_joints) if problem.n_free else None)
        q, a, h = tr.knot_positions, tr.knot_accelerations, np.diff(tr.knot_times)
        vc = self.velocity_limits
        v0 = (q[1:] - q[:-1]) / h[:, None] - h[:, None] * (2 * a[:-1] + a[1:]) / 6
        lam = np.empty((len(h), 2, self.nj))
        for side, sign in enumerate((1.0, -1.0)):
            c0 = 1 - sign * v0 / vc
            c1 = -sign * a[:-1] * h[:, None] / vc
            lam[:, side, :] = np.maximum(0.0, c1 + 2 * c0)
        return np.concatenate([z, a[1:-1].ravel(), lam.ravel()])


class IpoptSolver:
    """IPOPT on the simultaneous formulation of one problem, built once for many starts."""

    def __init__(self, problem: Problem) -> None:
        ca = _casadi()
        self.problem = problem
        self.model = _Model(problem)
        self._objective_unit = ca.SX.sym("unit")
        self.solver = ca.nlpsol(
            "hstraj",
            "ipopt",
            {"x": self.model.x, "p": self._objective_unit, "f": self.model.f / self._objective_unit, "g": self.model.g},
            {
                "ipopt.print_level": 0,
                "ipopt.sb": "yes",
                "print_time": False,
                "ipopt.tol": TOL,
                "ipopt.max_iter": MAX_ITER,
                "ipopt.max_wall_time": MAX_WALL_TIME,
            },
        )

    def solve(self, z0: np.ndarray, *, nit: int = 0, nfev: int = 0, seed: Optional[int] = None) -> Result:
        """IPOPT from the decision vector `z0` (intervals, then free positions); the result
        is scaled by the core's exact best scale, so that it is feasible to rounding."""
        problem, model = self.problem, self.model
        began = time.perf_counter()
        nh = problem.n_intervals
        lbx, ubx = model.bounds(INTERVAL_FLOOR * float(np.mean(z0[:nh])))
        start = model.start(z0)
        start[:nh] = np.maximum(start[:nh], lbx[:nh])
        unit = float(problem._core.objective(z0))
        solution = self.solver(x0=start, p=unit, lbx=lbx, ubx=ubx, lbg=model.lbg, ubg=model.ubg)
        stats = self.solver.stats()
        x = np.array(solution["x"]).ravel()
        z = x[: nh + problem.n_free * problem.n_joints].copy()
        z[:nh] = np.maximum(z[:nh], lbx[:nh])
        free = z[nh:].reshape(problem.n_free, problem.n_joints) if problem.n_free else None
        score = problem._core.score(z[:nh], free)
        if not np.isfinite(score.scale):
            z = np.asarray(z0, dtype=float).copy()  # IPOPT diverged: nothing better than the start
        else:
            z[:nh] *= score.scale
        return Result(
            problem,
            z,
            method="ipopt",
            status=Status.CONVERGED if stats["success"] else Status.STOPPED,
            message=f"IPOPT: {stats['return_status']}",
            nit=nit + int(stats["iter_count"]),
            nfev=nfev + int(stats["iter_count"]),
            seed=seed,
            wall_time=time.perf_counter() - began,
            settings={"x0": np.asarray(z0).tolist()},
        )


def solve_ipopt(problem: Problem, x0, **counts) -> Result:
    """IPOPT from `x0`: the intervals, or the intervals then the free positions (see
    `IpoptSolver.solve`)."""
    from ._sqp import _start

    return IpoptSolver(problem).solve(_start(problem, x0), **counts)
