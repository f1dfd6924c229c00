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

import contextlib
import functools
import signal
import threading
import time
from typing import Iterator, List, Optional

import numpy as np

from ._problem import Problem
from ._result import Result, Status

#: IPOPT's tolerance on the scaled KKT conditions, its iteration cap, and its wall-time cap
#: per solve: 2 s plus 5 ms per variable, so that a start that leads nowhere (some do, on
#: free-knot problems) costs little, and a large problem has the time it needs.
TOL, MAX_ITER, MAX_WALL_TIME, WALL_TIME_PER_VARIABLE = 1e-10, 1000, 2.0, 5e-3
#: Complementarity tolerance: the gap of the end point's total time to the optimum follows it
#: (about 6x it at 128 via-points, 13x at 256, measured), so it is set a decade below the
#: 1e-9 target. At 1e-12 everywhere IPOPT needs 2.6 times the iterations at 128 via-points.
COMPLEMENTARITY_TOL = 1e-11
#: Free-knot problems are small and solved from many starts, and where each solve stops seeds
#: the next level: with the tolerances above the portfolio missed the best known optimum of
#: one random problem by 2.7e-3, at 1e-12 on none (BENCHMARKS.md). They take 1e-12.
FREE_KNOT_TOL = 1e-12
#: Without free knots the start (equal intervals scaled to feasibility, or the caller's x0
#: scaled so) is feasible, so the barrier can start small and the start need not be pushed
#: off its bounds: at 256 via-points x 7 joints 25 iterations instead of 113 (1.5 s instead of
#: 6.9 s), the same optimum to 5e-15 (BENCHMARKS.md).
#:
#: The rest is where the time of one solve went at 128 x 6 (BENCHMARKS.md, "Scale"): MUMPS
#: with its automatic ordering spent 0.39 s of IPOPT's 0.49 s in the linear solves;
#: approximate minimum degree (pivot order 0) without MUMPS's scaling needs 0.15 s for the
#: same optimum (to 1e-14). Expanding the MX model to one SX graph makes an iteration cheaper,
#: but casadi's SX derivatives of that graph cost more than the iterations save, and grow
#: faster than the problem (0.07 s at 16 via-points, 0.7 s at 128, 1.8 s at 256 x 7); the MX
#: model of mapped SX functions is differentiated per interval instead. Both together, side by
#: side: 1.24 -> 0.54 s at 128 x 6, 4.3 -> 2.3 s at 256 x 7, 0.17 -> 0.12 s at 32 x 6.
#: Free-knot problems keep IPOPT's defaults and the expanded model: their portfolio was
#: measured under them, and it solves one model from many starts.
FEASIBLE_START_OPTIONS = {
    "ipopt.mu_init": 1e-3,
    "ipopt.bound_push": 1e-6,
    "ipopt.bound_frac": 1e-6,
    "ipopt.mumps_pivot_order": 0,
    "ipopt.mumps_permuting_scaling": 0,
    "ipopt.mumps_scaling": 0,
    "expand": False,
}
#: Smallest interval, relative to the start's mean interval. Where IPOPT would let two knots
#: merge (intervals of 1e-6 s), the spline system is so ill-conditioned that the exact time
#: scaling of the result misses by 1e-5 (measured on the paper's problem with 4 free knots);
#: at this floor the optimum is the same to 1e-8 and the scaling exact.
INTERVAL_FLOOR = 1e-3
#: How often a free-knot solve asks whether Ctrl-C came (every that many IPOPT iterations).
#: Its iterations take about a millisecond and its portfolio makes hundreds, so asking at each
#: cost 8% of the paper's e = 1 solve (527 against 488 ms, medians of 11, side by side);
#: without free knots an iteration takes 10-30 ms at the sizes where a Ctrl-C matters, and
#: asking at each costs nothing measurable (507 against 505 ms at 128 x 6).
STOP_CHECK_EVERY_FREE = 10


def _casadi():
    try:
        import casadi
    except ImportError as err:
        raise ImportError('method="ipopt" needs casadi: pip install casadi') from err
    return casadi


@functools.lru_cache(maxsize=None)
def available() -> bool:
    """Whether casadi (and so IPOPT) can be imported here. It is a dependency, but it has no
    wheel for every platform, and the default solve works without it (`_continuation`).
    Asked once: a failed import searches the whole path again each time, and every
    continuation level asks."""
    try:
        _casadi()
    except ImportError:
        return False
    return True


def _interval_function():
    """The constraints of one interval of one joint, as a small SX function that the model
    maps over every interval and joint (casadi differentiates it once, not once per use):
    start velocity and jerk as fractions of their limits, and for each side of the velocity
    limit its certificate ``4 c0 (c2 + lam) - (c1 - lam)^2 >= 0`` and ``c2 + lam >= 0``, where
    ``p(s) = c0 + c1 s + c2 s^2 = 1 -+ v(s) / VC`` on [0, 1]."""
    ca = _casadi()
    h, q0, q1, a0, a1, lam_up, lam_down, vc, jc = (ca.SX.sym(name) for name in "h q0 q1 a0 a1 lu ld vc jc".split())
    v0 = (q1 - q0) / h - h * (2 * a0 + a1) / 6
    out = [v0 / vc, (a1 - a0) / (h * jc)]
    for sign, lam in ((1.0, lam_up), (-1.0, lam_down)):
        c0 = 1 - sign * v0 / vc
        c1 = -sign * a0 * h / vc
        c2 = -sign * (a1 - a0) * h / (2 * vc)
        out += [4 * c0 * (c2 + lam) - (c1 - lam) ** 2, c2 + lam]
    return ca.Function("interval", [h, q0, q1, a0, a1, lam_up, lam_down, vc, jc], [ca.vertcat(*out)])


def _continuity_function():
    """Velocity continuity at one interior knot of one joint, in units of its acceleration
    limit, as a small SX function the model maps over every knot and joint."""
    ca = _casadi()
    hl, hr, ql, q, qr, al, a, ar, ac = (ca.SX.sym(name) for name in "hl hr ql q qr al a ar ac".split())
    residual = hl * al + 2 * (hl + hr) * a + hr * ar - 6 * ((qr - q) / hr - (q - ql) / hl)
    return ca.Function("continuity", [hl, hr, ql, q, qr, al, a, ar, ac], [residual / ac])


class _Model:
    """The NLP of one problem: variables ``[h, free, a, lam_up, lam_down]`` (the free
    positions, the interior knot accelerations and the certificates as column-major
    (N, count) matrices), the constraints ``g`` and their bounds. Built from mapped small
    functions in an MX graph: Python work and casadi's derivative work grow with the number
    of distinct operations, not with the problem's size."""

    def __init__(self, problem: Problem) -> None:
        ca = _casadi()
        self.problem = problem
        n, nj, nf = problem.n_knots, problem.n_joints, problem.n_free
        kinds = list(problem.knot_kinds)
        self.n, self.nj = n, nj
        h = ca.MX.sym("h", n - 1)
        free = ca.MX.sym("free", nj, nf)
        inner = ca.MX.sym("a", nj, n - 2)
        lam_up, lam_down = ca.MX.sym("lam_up", nj, n - 1), ca.MX.sym("lam_down", nj, n - 1)
        self.sizes = (n - 1, nf * nj, (n - 2) * nj, 2 * (n - 1) * nj)
        w = np.asarray(problem.waypoints, dtype=float)
        zeros = ca.DM.zeros(nj, 1)
        accelerations = ca.horzcat(zeros, inner, zeros)
        via, f, columns = 0, 0, []
        for k, kind in enumerate(kinds):
            if kind == "via":
                columns.append(ca.DM(w[via]))
                via += 1
            elif kind == "free":
                columns.append(free[:, f])
                f += 1
            elif k == 1:
                columns.append(ca.DM(w[0]) + h[0] ** 2 * inner[:, 0] / 6)
            else:
                columns.append(ca.DM(w[-1]) + h[n - 2] ** 2 * inner[:, n - 3] / 6)
        positions = ca.horzcat(*columns)  # (N, n)
        count = nj * (n - 1)

        def row(matrix):
            return ca.reshape(matrix, 1, matrix.numel())

        intervals = ca.repmat(h.T, nj, 1)  # (N, n - 1)
        limits = [
            np.repeat(np.asarray(v, dtype=float)[:, None], n - 1, axis=1)
            for v in (problem.max_velocity, problem.max_jerk)
        ]
        per_interval = _interval_function().map(count)(
            row(intervals),
            row(positions[:, :-1]),
            row(positions[:, 1:]),
            row(accelerations[:, :-1]),
            row(accelerations[:, 1:]),
            row(lam_up),
            row(lam_down),
            ca.DM(limits[0]).reshape((1, count)),
            ca.DM(limits[1]).reshape((1, count)),
        )  # (6, count), column i * N + j
        knots = nj * (n - 2)
        ac = np.repeat(np.asarray(problem.max_acceleration, dtype=float)[:, None], n - 2, axis=1)
        continuity = _continuity_function().map(knots)(
            row(intervals[:, :-1]),
            row(intervals[:, 1:]),
            row(positions[:, :-2]),
            row(positions[:, 1:-1]),
            row(positions[:, 2:]),
            row(accelerations[:, :-2]),
            row(accelerations[:, 1:-1]),
            row(accelerations[:, 2:]),
            ca.DM(ac).reshape((1, knots)),
        )
        # Grouped by kind: every start velocity, every jerk, then the certificates.
        g = [continuity.T, ca.reshape(per_interval.T, -1, 1)]
        # Bounds, in the order of `g`: continuity 0; per interval (column-major over the six
        # rows): start velocity in [-1, 1] (the first interval starts at rest, so any value
        # it has is 0), jerk in [-1, 1], certificates >= 0.
        lower = [np.zeros(knots), np.concatenate([np.full(count, -1.0), np.full(count, -1.0), np.zeros(4 * count)])]
        upper = [np.zeros(knots), np.concatenate([np.ones(count), np.ones(count), np.full(4 * count, np.inf)])]
        if problem.min_position is not None:
            low, high = np.asarray(problem.min_position, dtype=float), np.asarray(problem.max_position, dtype=float)
            chosen = [k for k, kind in enumerate(kinds) if kind != "via"]
            span = ca.DM(np.repeat((high - low)[:, None], len(chosen), axis=1))
            base = ca.DM(np.repeat(low[:, None], len(chosen), axis=1))
            g.append(ca.reshape((positions[:, chosen] - base) / span, -1, 1))
            lower.append(np.zeros(nj * len(chosen)))
            upper.append(np.ones(nj * len(chosen)))
        objective = problem.time_weight * nj * ca.sum1(h)
        if problem.jerk_weight:
            jumps = accelerations[:, 1:] - accelerations[:, :-1]
            objective = objective + problem.jerk_weight * ca.sum2(ca.sum1(jumps**2 / intervals))
        self.x = ca.vertcat(h, ca.vec(free), ca.vec(inner), ca.vec(lam_up), ca.vec(lam_down))
        self.f = objective
        self.g = ca.vertcat(*g)
        self.lbg, self.ubg = np.concatenate(lower), np.concatenate(upper)
        self.velocity_limits = np.asarray(problem.max_velocity, dtype=float)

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
        lam = []
        for sign in (1.0, -1.0):
            c0 = 1 - sign * v0 / vc
            c1 = -sign * a[:-1] * h[:, None] / vc
            lam.append(np.maximum(0.0, c1 + 2 * c0).ravel())  # (interval, joint): column-major (N, n - 1)
        return np.concatenate([z, a[1:-1].ravel(), *lam])


@contextlib.contextmanager
def _interrupts(flag: List[bool]) -> Iterator[None]:
    """Notes a Ctrl-C during an IPOPT solve, without raising: `_stop_request` asks IPOPT to
    stop at its next iteration, and casadi returns the point reached normally; the caller
    then raises `KeyboardInterrupt` with it. (Raising in the handler, casadi's own way,
    printed casadi WARNING lines and, on Python 3.13, lost the point: the call came back
    with the exception still set, a SystemError.) Only where the default handler is
    installed, in the main thread (signals go there); elsewhere a Ctrl-C is not ours.
    `flag[0]` is cleared on entry and set by a Ctrl-C."""
    flag[0] = False
    if (
        threading.current_thread() is not threading.main_thread()
        or signal.getsignal(signal.SIGINT) is not signal.default_int_handler
    ):
        yield
        return

    def handler(signum, frame):
        flag[0] = True

    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _stop_request(n_x: int, n_g: int, n_p: int, flag: List[bool]):
    """casadi's iteration callback, called by IPOPT after every iteration: nonzero (a Ctrl-C
    noted in `flag`) makes IPOPT stop there ("User_Requested_Stop") and return its point.
    Python runs pending signal handlers before this callback's code, so a Ctrl-C during an
    iteration is seen at its end."""
    import casadi as ca  # a dependency: imported here, as everywhere in this module, on first use

    class StopRequest(ca.Callback):
        def __init__(self) -> None:
            ca.Callback.__init__(self)
            self.construct("stop_request", {})

        def get_n_in(self):
            return ca.nlpsol_n_out()

        def get_n_out(self):
            return 1

        def get_name_in(self, i):
            return ca.nlpsol_out(i)

        def get_name_out(self, i):
            return "stop"

        def get_sparsity_in(self, i):
            sizes = {"x": n_x, "lam_x": n_x, "g": n_g, "lam_g": n_g, "f": 1, "lam_p": n_p}
            return ca.Sparsity.dense(sizes[ca.nlpsol_out(i)], 1)

        def eval(self, arg):
            return [1 if flag[0] else 0]

    return StopRequest()


class IpoptSolver:
    """IPOPT on the simultaneous formulation of one problem, built once for many starts."""

    def __init__(self, problem: Problem) -> None:
        ca = _casadi()
        self.problem = problem
        self.model = _Model(problem)
        self._objective_unit = ca.MX.sym("unit")
        # Set by `_interrupts` during a solve; the callback must live as long as the solver.
        self._interrupted = [False]
        self._stop_request = _stop_request(self.model.x.numel(), self.model.g.numel(), 1, self._interrupted)
        tol, complementarity = (FREE_KNOT_TOL, FREE_KNOT_TOL) if problem.n_free else (TOL, COMPLEMENTARITY_TOL)
        self.solver = ca.nlpsol(
            "hstraj",
            "ipopt",
            {"x": self.model.x, "p": self._objective_unit, "f": self.model.f / self._objective_unit, "g": self.model.g},
            {
                "ipopt.print_level": 0,
                "ipopt.sb": "yes",
                "print_time": False,
                "ipopt.tol": tol,
                # IPOPT's default lets constraints be violated by 1e-4; the exact time scaling
                # of the end point then costs that much time (1.5e-9 relative, measured).
                "ipopt.constr_viol_tol": tol,
                "ipopt.compl_inf_tol": complementarity,
                "ipopt.max_iter": MAX_ITER,
                "ipopt.max_wall_time": MAX_WALL_TIME + WALL_TIME_PER_VARIABLE * self.model.x.numel(),
                # Built as MX (cheap to build and differentiate), evaluated as SX (fast per
                # iteration), unless FEASIBLE_START_OPTIONS say otherwise.
                "expand": True,
                "iteration_callback": self._stop_request,
                "iteration_callback_step": STOP_CHECK_EVERY_FREE if problem.n_free else 1,
                **({} if problem.n_free else FEASIBLE_START_OPTIONS),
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
        # The handler sets the flag the iteration callback reads.
        with _interrupts(self._interrupted):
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
        if self._interrupted[0]:
            status, message = Status.INTERRUPTED, "IPOPT: interrupted (Ctrl-C); the point reached"
        elif stats["success"]:
            status, message = Status.CONVERGED, f"IPOPT: {stats['return_status']}"
        else:
            status, message = Status.STOPPED, f"IPOPT: {stats['return_status']}"
        result = Result(
            problem,
            z,
            method="ipopt",
            status=status,
            message=message,
            nit=nit + int(stats["iter_count"]),
            nfev=nfev + int(stats["iter_count"]),
            seed=seed,
            wall_time=time.perf_counter() - began,
            settings={"x0": np.asarray(z0).tolist()},
        )
        if self._interrupted[0]:
            error = KeyboardInterrupt("hstraj.solve interrupted; the point IPOPT reached is in .result")
            error.result = result  # type: ignore[attr-defined]
            raise error
        return result


def solve_ipopt(problem: Problem, x0, **counts) -> Result:
    """IPOPT from `x0`: the intervals, or the intervals then the free positions (see
    `IpoptSolver.solve`)."""
    from ._sqp import _start

    return IpoptSolver(problem).solve(_start(problem, x0), **counts)
