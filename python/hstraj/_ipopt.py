"""The interior-point method: IPOPT (through casadi, which bundles it) on the core's
simultaneous formulation of the timing problem (`rust/simultaneous.rs`).

SLSQP sees the reduced problem (intervals and free positions only, accelerations solved
inside every evaluation): its Jacobian is dense and its QP has every constraint of every
knot, so its cost grows with the cube of the problem and it stalls where many limits are
active together (measured: BENCHMARKS.md). Here the knot accelerations are variables too and
the spline equations are equality constraints, so every constraint involves a few
neighbouring variables, and interior-point iterations do not care how many constraints are
active. The core owns that formulation (variables, constraints, exact sparse Jacobian and
Hessian of the Lagrangian; its velocity and position limits are exact certificates, so they
hold between knots too); this module only hands it to IPOPT through casadi callbacks
(`_Model`) and turns IPOPT's end point into a `Run`. It writes no spline equation: it is
the reference the core's own interior-point method (`_native`) is tested and measured
against, on the same formulation.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import signal
import threading
import time
from typing import Iterator, List, Optional

import numpy as np

from . import _budget
from ._errors import NumericalRangeError
from ._problem import Problem
from ._run import Run, Status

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
#: With position limits the constraints' tolerance is what the end point may lie outside
#: them (the time scaling fixes the kinematic limits, not the positions): at `TOL` IPOPT
#: ended the Panda problem of tests/test_position_limits.py 6.8e-9 outside between knots,
#: beyond the package's 1e-9 (so the guard had to polish it), at 1e-12 6.7e-11 outside, for
#: three more iterations (116 against 119), the same 9.3743 s.
POSITION_LIMIT_CONSTRAINT_TOL = 1e-12
#: Without free knots the start (equal intervals scaled to feasibility, or the caller's x0
#: scaled so) is feasible, so the barrier can start small and the start need not be pushed
#: off its bounds: at 256 via-points x 7 joints 25 iterations instead of 113 (1.5 s instead of
#: 6.9 s), the same optimum to 5e-15 (BENCHMARKS.md).
#:
#: The rest is where the time of one solve went at 128 x 6 (BENCHMARKS.md, "Scale"): MUMPS
#: with its automatic ordering spent 0.39 s of IPOPT's 0.49 s in the linear solves;
#: approximate minimum degree (pivot order 0) without MUMPS's scaling needs 0.15 s for the
#: same optimum (to 1e-14).
FEASIBLE_START_OPTIONS = {
    "ipopt.mu_init": 1e-3,
    "ipopt.bound_push": 1e-6,
    "ipopt.bound_frac": 1e-6,
    "ipopt.mumps_pivot_order": 0,
    "ipopt.mumps_permuting_scaling": 0,
    "ipopt.mumps_scaling": 0,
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


class _Pattern:
    """A structure of the core (triplets, as `SimultaneousModel` gives them) as casadi's
    compressed-column sparsity, and the map of the core's values onto its nonzeros (entries
    the core lists twice are summed)."""

    def __init__(self, n_rows: int, n_cols: int, rows: np.ndarray, cols: np.ndarray) -> None:
        ca = _casadi()
        keys, self._slot = np.unique(np.asarray(cols) * n_rows + np.asarray(rows), return_inverse=True)
        self.sparsity = ca.Sparsity.triplet(n_rows, n_cols, (keys % n_rows).tolist(), (keys // n_rows).tolist())
        self._count = len(keys)

    def nonzeros(self, values: np.ndarray) -> np.ndarray:
        return np.bincount(self._slot, weights=values, minlength=self._count)


def _oracle(name: str, inputs, outputs, function):
    """A casadi function evaluated by `function` (the nonzeros of each input in, those of
    each output out, as numpy vectors): how IPOPT reaches the core. `inputs` and `outputs`
    are `(name, sparsity)` pairs. casadi's buffer protocol hands over its own memory:
    converting to and from casadi matrices instead cost 100-180 us per vector of 3,000
    values, as much as the core's evaluations (measured)."""
    import casadi as ca  # as in `_stop_request`: a class needs the module by name

    class Oracle(ca.Callback):
        def __init__(self) -> None:
            ca.Callback.__init__(self)
            self.construct(name, {})

        def get_n_in(self):
            return len(inputs)

        def get_n_out(self):
            return len(outputs)

        def get_name_in(self, i):
            return inputs[i][0]

        def get_name_out(self, i):
            return outputs[i][0]

        def get_sparsity_in(self, i):
            return inputs[i][1]

        def get_sparsity_out(self, i):
            return outputs[i][1]

        def has_eval_buffer(self):
            return True

        def eval_buffer(self, arg, res):
            values = function(*(np.frombuffer(a, dtype=float) for a in arg))
            for out, value in zip(res, values):
                if out is not None:  # an output casadi does not ask for this time
                    np.frombuffer(out, dtype=float)[:] = value
            return 0

    return Oracle()


class _Model:
    """IPOPT's view of the core's simultaneous formulation (`SimultaneousModel`: the
    variables, constraints, exact sparse Jacobian and Hessian of `rust/simultaneous.rs`),
    with the objective divided by the parameter `p` (its value at the start, so that it is
    of order one). Every function IPOPT calls is the core's, through casadi callbacks: no
    spline equation is written here. The position limits are the core's certificates, so
    they hold between knots too."""

    def __init__(self, problem: Problem) -> None:
        ca = _casadi()
        self.problem = problem
        core = self.core = problem._core.simultaneous_model()
        n, m = core.n_variables, core.n_constraints
        jacobian = _Pattern(m, n, *core.jacobian_structure())
        rows, cols = core.hessian_structure()
        hessian = _Pattern(n, n, cols, rows)  # the core's lower triangle, transposed: IPOPT's upper
        dense = ca.Sparsity.dense
        x, p = ("x", dense(n, 1)), ("p", dense(1, 1))
        self.oracles = (
            _oracle("hstraj_f", [x, p], [("f", dense(1, 1))], lambda x, p: [core.objective(x) / p[0]]),
            _oracle("hstraj_g", [x, p], [("g", dense(m, 1))], lambda x, p: [core.constraints(x)]),
            _oracle(
                "hstraj_grad_f",
                [x, p],
                [("f", dense(1, 1)), ("grad_f_x", dense(n, 1))],
                lambda x, p: [core.objective(x) / p[0], core.objective_gradient(x) / p[0]],
            ),
            _oracle(
                "hstraj_jac_g",
                [x, p],
                [("g", dense(m, 1)), ("jac_g_x", jacobian.sparsity)],
                lambda x, p: [core.constraints(x), jacobian.nonzeros(core.jacobian(x))],
            ),
            _oracle(
                "hstraj_hess_lag",
                [x, p, ("lam_f", dense(1, 1)), ("lam_g", dense(m, 1))],
                [("hess_gamma_x_x", hessian.sparsity)],
                lambda x, p, lam_f, lam_g: [hessian.nonzeros(core.hessian(x, lam_f[0] / p[0], lam_g))],
            ),
        )
        self.x, self.p = ca.MX.sym("x", n), ca.MX.sym("p")
        f, g, grad_f, jac_g, hess_lag = self.oracles
        self.f, self.g = f(self.x, self.p), g(self.x, self.p)
        self.derivatives = {"grad_f": grad_f, "jac_g": jac_g, "hess_lag": hess_lag}
        self.lbg, self.ubg = core.constraint_bounds()

    def bounds(self, h_floor: float):
        return self.core.variable_bounds(h_floor)

    def start(self, z: np.ndarray) -> Optional[np.ndarray]:
        """The full variable vector at the decision vector `z` (the core's: accelerations
        from the spline, each certificate at its best value), or None where the spline at
        `z` is not finite."""
        return self.core.start(np.ascontiguousarray(z, dtype=float))


@contextlib.contextmanager
def _interrupts(flag: List[bool]) -> Iterator[None]:
    """Notes a Ctrl-C during an IPOPT solve, without raising: `_stop_request` asks IPOPT to
    stop at its next iteration, and casadi returns the point reached normally, which the
    solve returns as interrupted. (Raising in the handler, casadi's own way,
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
    noted in `flag`, or the solve's deadline passed: `_budget`) makes IPOPT stop there
    ("User_Requested_Stop") and return its point. Python runs pending signal handlers
    before this callback's code, so a Ctrl-C during an iteration is seen at its end."""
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
            return [1 if flag[0] or _budget.passed() else 0]

    return StopRequest()


@dataclasses.dataclass(frozen=True)
class IpoptOptions:
    """IPOPT's caps per solve: iterations, and wall time (`max_wall_time` seconds plus
    `wall_time_per_variable` per variable). Its tolerances are set by the kind of problem
    (`TOL`, `FREE_KNOT_TOL`, `POSITION_LIMIT_CONSTRAINT_TOL`), not by the caller."""

    max_iter: int = MAX_ITER
    max_wall_time: float = MAX_WALL_TIME
    wall_time_per_variable: float = WALL_TIME_PER_VARIABLE


def interval_floor(problem: Problem, z0: np.ndarray) -> float:
    """The smallest interval IPOPT may take from the start `z0`: `INTERVAL_FLOOR` times its
    mean interval."""
    return INTERVAL_FLOOR * float(np.mean(z0[: problem.n_intervals]))


class IpoptSolver:
    """IPOPT on the simultaneous formulation of one problem, built once for many starts,
    with `options`."""

    def __init__(self, problem: Problem, options: IpoptOptions = IpoptOptions()) -> None:
        ca = _casadi()
        self.problem = problem
        self.model = _Model(problem)
        # Set by `_interrupts` during a solve; the callback must live as long as the solver.
        self._interrupted = [False]
        self._stop_request = _stop_request(self.model.x.numel(), self.model.g.numel(), 1, self._interrupted)
        tol, complementarity = (FREE_KNOT_TOL, FREE_KNOT_TOL) if problem.n_free else (TOL, COMPLEMENTARITY_TOL)
        constraint_tol = POSITION_LIMIT_CONSTRAINT_TOL if problem.min_position is not None else tol
        self.solver = ca.nlpsol(
            "hstraj",
            "ipopt",
            {"x": self.model.x, "p": self.model.p, "f": self.model.f, "g": self.model.g},
            {
                "ipopt.print_level": 0,
                "ipopt.sb": "yes",
                "print_time": False,
                "ipopt.tol": tol,
                # IPOPT's default lets constraints be violated by 1e-4; the exact time scaling
                # of the end point then costs that much time (1.5e-9 relative, measured).
                "ipopt.constr_viol_tol": min(tol, constraint_tol),
                "ipopt.compl_inf_tol": complementarity,
                "ipopt.max_iter": options.max_iter,
                "ipopt.max_wall_time": options.max_wall_time + options.wall_time_per_variable * self.model.x.numel(),
                # The core's derivatives (`_Model`); casadi is asked for none of its own.
                **self.model.derivatives,
                "no_nlp_grad": True,
                "calc_lam_p": False,
                "calc_lam_x": False,
                "iteration_callback": self._stop_request,
                "iteration_callback_step": STOP_CHECK_EVERY_FREE if problem.n_free else 1,
                **({} if problem.n_free else FEASIBLE_START_OPTIONS),
            },
        )

    def solve(self, z0: np.ndarray, *, nit: int = 0, nfev: int = 0, seed: Optional[int] = None) -> Run:
        """IPOPT from the decision vector `z0` (intervals, then free positions); the end
        point is scaled by the core's exact best scale, so that it is feasible to rounding.
        A Ctrl-C stops IPOPT at its next iteration: the point it reached, interrupted."""
        problem, model = self.problem, self.model
        began = time.perf_counter()
        nh = problem.n_intervals
        start = model.start(z0)
        if start is None:
            raise NumericalRangeError("x0: the spline at this start is not finite", quantity="x0")
        floor = interval_floor(problem, z0)
        lbx, ubx = model.bounds(floor)
        start[:nh] = np.maximum(start[:nh], floor)
        unit = float(problem._core.objective(z0))
        # The handler sets the flag the iteration callback reads.
        with _interrupts(self._interrupted):
            solution = self.solver(x0=start, p=unit, lbx=lbx, ubx=ubx, lbg=model.lbg, ubg=model.ubg)
        stats = self.solver.stats()
        x = np.array(solution["x"]).ravel()
        # The core's exact rescaling makes the end point feasible to rounding; where IPOPT
        # diverged there is nothing better than the start.
        z = problem._core.rescale_to_limits(np.ascontiguousarray(x[: model.core.n_decision]), floor)
        if z is None:
            z = np.asarray(z0, dtype=float).copy()
        if self._interrupted[0]:
            status, message = Status.INTERRUPTED, "IPOPT: interrupted (Ctrl-C); the point reached"
        elif stats["return_status"] == "User_Requested_Stop":
            status, message = Status.STOPPED, "IPOPT: stopped at the solve's time limit; the point reached"
        elif stats["success"]:
            status, message = Status.CONVERGED, f"IPOPT: {stats['return_status']}"
        else:
            status, message = Status.STOPPED, f"IPOPT: {stats['return_status']}"
        return Run(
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


def solve_ipopt(problem: Problem, x0, **counts) -> Run:
    """IPOPT from `x0`: the intervals, or the intervals then the free positions (see
    `IpoptSolver.solve`). A Ctrl-C while casadi builds the model (up to 0.07 s at 256
    via-points x 7 joints; it arrives when the build ends) gives the start, scaled to
    feasibility, interrupted."""
    z0 = problem.decision_vector(x0)
    began = time.perf_counter()
    try:
        solver = IpoptSolver(problem)
    except KeyboardInterrupt:
        floor = interval_floor(problem, z0)
        z = problem._core.rescale_to_limits(np.ascontiguousarray(z0), floor)
        return Run(
            problem,
            z0 if z is None else z,
            method="ipopt",
            status=Status.INTERRUPTED,
            message="IPOPT: interrupted (Ctrl-C) while its model was built; the start",
            nit=counts.get("nit", 0),
            nfev=counts.get("nfev", 0),
            seed=counts.get("seed"),
            wall_time=time.perf_counter() - began,
        )
    return solver.solve(z0, **counts)
