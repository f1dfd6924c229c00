//! A primal-dual interior-point method for smooth NLPs with exact sparse derivatives,
//! after Wachter & Biegler (IPOPT, 2006): slacks for the inequality rows, a log barrier on
//! every bound, the Newton step of the barrier problem's KKT conditions from one sparse
//! LDL^T (`kkt`) with inertia correction, a fraction-to-the-boundary rule, and a
//! backtracking line search on the l1 exact penalty of the barrier function with one
//! second-order correction. The barrier parameter decreases monotonically (Fiacco-McCormick).
//!
//! Why not IPOPT itself or `ripopt`: IPOPT through casadi spent 92% of a free-knot solve
//! inside IPOPT and MUMPS (about 1.5 ms an iteration at 389 variables, with Python in the
//! loop); `ripopt` 0.8.2, given the same derivatives (`simultaneous`), took 77 ms against
//! IPOPT's 41 ms at one free knot per interval of the paper's problem and did not converge
//! at three and four (BENCHMARKS.md, "Native solver"). This method is measured against
//! IPOPT side by side in `benches/free_knots.py` and tested against it on random problems.

// The method works on parallel arrays (values, steps, bounds) indexed together, as its
// formulas are written.
#![allow(clippy::needless_range_loop)]

use std::sync::atomic::Ordering;
use std::time::Instant;

use crate::harmony::Control;
use crate::kkt::{Inertia, InertiaTest, KktFactor};

/// A smooth NLP `min f(x)` s.t. `gl <= g(x) <= gu`, `xl <= x <= xu`, with the Lagrangian
/// `f + lambda^T g` (IPOPT's convention).
pub trait Nlp {
    fn n_variables(&self) -> usize;
    fn n_constraints(&self) -> usize;
    fn variable_bounds(&self) -> (Vec<f64>, Vec<f64>);
    fn constraint_bounds(&self) -> (Vec<f64>, Vec<f64>);
    fn objective(&self, x: &[f64]) -> f64;
    fn gradient(&self, x: &[f64], out: &mut [f64]);
    fn constraints(&self, x: &[f64], out: &mut [f64]);
    /// `(rows, cols)` of the Jacobian's nonzeros.
    fn jacobian_structure(&self) -> (Vec<usize>, Vec<usize>);
    fn jacobian_values(&self, x: &[f64], out: &mut [f64]);
    /// `(rows, cols)`, `row >= col`, of the lower triangle of the Lagrangian's Hessian.
    fn hessian_structure(&self) -> (Vec<usize>, Vec<usize>);
    fn hessian_values(&self, x: &[f64], obj_factor: f64, lambda: &[f64], out: &mut [f64]);
}

#[derive(Debug, Clone)]
pub struct Options {
    /// Tolerance on the scaled KKT error (IPOPT's `tol`).
    pub tol: f64,
    /// Tolerance on the largest constraint violation at the end.
    pub constraint_tol: f64,
    pub max_iterations: usize,
    /// The first barrier parameter: small for a start that is already feasible and near the
    /// optimum (a continuation's), so that the barrier does not first push it away.
    pub mu_init: f64,
    /// How far a start on a bound is pushed inside (IPOPT's `bound_push`, `bound_frac`).
    pub bound_push: f64,
    /// The largest constraint violation (l1) the filter accepts, in units of the start's (at
    /// least 1): IPOPT's `theta_max_fact`. IPOPT's 1e4 lets the naive starts of random
    /// free-knot problems run off to violations of 5e3 and stall there (no restoration phase
    /// here): 3 of 6 converged with it, 5 of 6 with 10 (tests/test_native.py). On long paths
    /// without free knots 10 holds the steps back instead: 106 iterations at 256 x 7 against
    /// 31 with 1e4 (the same end point; BENCHMARKS.md, "Long paths on the native method").
    pub theta_max_factor: f64,
    /// How a KKT factorization's inertia is judged (`kkt::InertiaTest`): which one a solve
    /// uses changes its path (the rows' signs ask for regularization more often), and so
    /// which local optimum it reaches.
    pub inertia: InertiaTest,
    /// One line per iteration on stderr (for development).
    pub print: bool,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            tol: 1e-10,
            constraint_tol: 1e-10,
            max_iterations: 1000,
            mu_init: 0.1,
            bound_push: 1e-2,
            theta_max_factor: 10.0,
            inertia: InertiaTest::Signs,
            print: false,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// The KKT error is within `tol` and the constraints within `constraint_tol`.
    Converged,
    /// `ACCEPTABLE_ITERATIONS` iterations in a row within `ACCEPTABLE_TOL` (IPOPT's
    /// "Solved_To_Acceptable_Level"): where rounding keeps the error from the tolerance.
    Acceptable,
    MaxIterations,
    TimeLimit,
    Interrupted,
    /// The line search or the inertia correction could not make progress.
    Stalled,
    /// The functions were not finite at the start.
    InvalidStart,
}

impl Status {
    /// The status as the Python layer names it.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Converged => "converged",
            Status::Acceptable => "acceptable",
            Status::MaxIterations => "max_iterations",
            Status::TimeLimit => "time_limit",
            Status::Interrupted => "interrupted",
            Status::Stalled => "stalled",
            Status::InvalidStart => "invalid_start",
        }
    }
}

#[derive(Debug, Clone)]
pub struct Solution {
    pub x: Vec<f64>,
    /// The constraint multipliers.
    pub lambda: Vec<f64>,
    pub status: Status,
    pub iterations: usize,
    pub objective: f64,
    /// The largest violation of a constraint or bound.
    pub constraint_violation: f64,
    pub kkt_error: f64,
}

// IPOPT's constants (Wachter & Biegler 2006, section 3; IPOPT's option defaults).
const KAPPA_EPSILON: f64 = 10.0;
const KAPPA_MU: f64 = 0.2;
const THETA_MU: f64 = 1.5;
const TAU_MIN: f64 = 0.99;
const KAPPA_SIGMA: f64 = 1e10;
const S_MAX: f64 = 100.0;
const DELTA_W_FIRST: f64 = 1e-4;
const DELTA_W_MIN: f64 = 1e-20;
const DELTA_W_MAX: f64 = 1e40;
/// The constraint rows' regularization (IPOPT's delta_c, applied always here: the LDL^T has
/// no pivoting, and rows of the certificates become dependent where a limit is active).
/// Measured on the paper's continuation start at e = 4: 1e-10 never converged; 1e-8 reached
/// the reference optimum (acceptable, 127 iterations); IPOPT's `1e-8 mu^(1/4)` ended at
/// another local optimum, 5.7e-4 above it.
const DELTA_C: f64 = 1e-8;
const ARMIJO: f64 = 1e-4;
const GAMMA_THETA: f64 = 1e-5;
const GAMMA_PHI: f64 = 1e-8;
const GAMMA_ALPHA: f64 = 0.05;
const DELTA: f64 = 1.0;
const S_THETA: f64 = 1.1;
const S_PHI: f64 = 2.3;
const MIN_STEP: f64 = 1e-14;
const MULTIPLIER_INIT_MAX: f64 = 1e3;
/// IPOPT's acceptable_tol and acceptable_iter (its acceptable_constr_viol_tol is 1e-2; here
/// the constraints too must hold to the same 1e-6).
const ACCEPTABLE_TOL: f64 = 1e-6;
const ACCEPTABLE_ITERATIONS: usize = 15;

/// Row kinds: an equality (no slack) or an inequality with a slack in `[gl, gu]`.
#[derive(Debug, Clone, Copy)]
enum Row {
    Equality(f64),
    Inequality,
}

struct Workspace {
    n: usize,
    m: usize,
    rows: Vec<Row>,
    xl: Vec<f64>,
    xu: Vec<f64>,
    sl: Vec<f64>,
    su: Vec<f64>,
    jac_rows: Vec<usize>,
    jac_cols: Vec<usize>,
    hess_rows: Vec<usize>,
    hess_cols: Vec<usize>,
    kkt: KktFactor,
    /// KKT input values: the Hessian's entries, the Jacobian's, then one diagonal entry per
    /// row of the system.
    kkt_values: Vec<f64>,
    jac: Vec<f64>,
    hess: Vec<f64>,
}

/// The iterate.
#[derive(Clone)]
struct Point {
    x: Vec<f64>,
    s: Vec<f64>,
    y: Vec<f64>,
    zl: Vec<f64>,
    zu: Vec<f64>,
    vl: Vec<f64>,
    vu: Vec<f64>,
}

/// The ordered and analysed pattern of an NLP's KKT matrices (the approximate minimum
/// degree ordering and the symbolic factorization), which depend on its sparsity structure
/// alone: computed once and shared by every solve of NLPs of that structure (a portfolio's
/// starts), instead of once per solve (1.5 ms of a 0-iteration solve at four free knots per
/// interval of the paper's problem, measured).
#[derive(Clone)]
pub struct Analysis {
    n: usize,
    m: usize,
    n_entries: usize,
    kkt: KktFactor,
}

impl Analysis {
    /// `None` where the factorization refuses the pattern (too large for its index type).
    pub fn new(nlp: &impl Nlp) -> Option<Analysis> {
        let (n, m) = (nlp.n_variables(), nlp.n_constraints());
        let (jac_rows, jac_cols) = nlp.jacobian_structure();
        let (hess_rows, hess_cols) = nlp.hessian_structure();
        // Upper triangle of [[W, J^T], [J, -D]]: W's lower entries (r >= c) go to (c, r); a
        // Jacobian entry (row, col) to (col, n + row); then the whole diagonal.
        let mut entries: Vec<(usize, usize)> = hess_rows.iter().zip(&hess_cols).map(|(&r, &c)| (c, r)).collect();
        entries.extend(jac_rows.iter().zip(&jac_cols).map(|(&r, &c)| (c, n + r)));
        entries.extend((0..n + m).map(|i| (i, i)));
        let kkt = KktFactor::new(n + m, &entries, n)?;
        Some(Analysis { n, m, n_entries: entries.len(), kkt })
    }

    /// The ordered and analysed KKT pattern: its input entries are the Hessian's (the NLP's
    /// `hessian_structure`, transposed into the upper triangle), the Jacobian's, then one
    /// per diagonal entry of the `n + m` rows.
    pub fn kkt(&self) -> &KktFactor {
        &self.kkt
    }

    /// Whether `nlp` has the sizes this analysis was made for (the structure itself is the
    /// caller's promise: `solve_analysed`).
    fn fits(&self, nlp: &impl Nlp, n_jacobian: usize, n_hessian: usize) -> bool {
        self.n == nlp.n_variables()
            && self.m == nlp.n_constraints()
            && self.n_entries == n_hessian + n_jacobian + self.n + self.m
    }
}

impl Workspace {
    fn new(nlp: &impl Nlp, analysis: &Analysis) -> Option<Workspace> {
        let (n, m) = (nlp.n_variables(), nlp.n_constraints());
        let (xl, xu) = nlp.variable_bounds();
        let (gl, gu) = nlp.constraint_bounds();
        let rows: Vec<Row> =
            gl.iter().zip(&gu).map(|(&l, &u)| if l == u { Row::Equality(l) } else { Row::Inequality }).collect();
        let (jac_rows, jac_cols) = nlp.jacobian_structure();
        let (hess_rows, hess_cols) = nlp.hessian_structure();
        if !analysis.fits(nlp, jac_rows.len(), hess_rows.len()) {
            return None;
        }
        Some(Workspace {
            n,
            m,
            rows,
            xl,
            xu,
            sl: gl,
            su: gu,
            kkt_values: vec![0.0; analysis.n_entries],
            jac: vec![0.0; jac_rows.len()],
            hess: vec![0.0; hess_rows.len()],
            jac_rows,
            jac_cols,
            hess_rows,
            hess_cols,
            kkt: analysis.kkt.clone(),
        })
    }

    /// `J^T y` into `out`.
    fn jacobian_transpose_times(&self, y: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for ((&r, &c), &v) in self.jac_rows.iter().zip(&self.jac_cols).zip(&self.jac) {
            out[c] += v * y[r];
        }
    }
}

/// The largest `alpha` in (0, 1] with `value + alpha * step >= bound + (1 - tau)(value - bound)`
/// for a lower bound (`sign = 1`) or the mirror for an upper bound (`sign = -1`).
fn boundary_step(alpha: f64, value: f64, step: f64, bound: f64, sign: f64, tau: f64) -> f64 {
    if !bound.is_finite() {
        return alpha;
    }
    let gap = sign * (value - bound);
    let change = sign * step;
    if change < 0.0 {
        alpha.min(-tau * gap / change)
    } else {
        alpha
    }
}

/// The slacks' step from a solution `step = [dx; dy]` of the reduced system:
/// `ds = (dy - r_s) / (Sigma_s + delta_w)` on the inequality rows.
fn slack_step(w: &Workspace, step: &[f64], r_s: &[f64], d_s: &[f64]) -> Vec<f64> {
    (0..w.m)
        .map(|r| if matches!(w.rows[r], Row::Inequality) { (step[w.n + r] - r_s[r]) / d_s[r] } else { 0.0 })
        .collect()
}

/// The largest primal step in (0, 1] along `(dx, ds)` that keeps every variable and slack
/// the fraction `tau` of its gap inside its bounds (the fraction to the boundary).
fn primal_step_limit(w: &Workspace, p: &Point, dx: &[f64], ds: &[f64], tau: f64) -> f64 {
    let mut alpha = 1.0;
    for i in 0..w.n {
        alpha = boundary_step(alpha, p.x[i], dx[i], w.xl[i], 1.0, tau);
        alpha = boundary_step(alpha, p.x[i], dx[i], w.xu[i], -1.0, tau);
    }
    for r in 0..w.m {
        if matches!(w.rows[r], Row::Inequality) {
            alpha = boundary_step(alpha, p.s[r], ds[r], w.sl[r], 1.0, tau);
            alpha = boundary_step(alpha, p.s[r], ds[r], w.su[r], -1.0, tau);
        }
    }
    alpha
}

/// `value` pushed inside `[lower, upper]` (IPOPT's bound push and bound fraction).
fn push_inside(value: f64, lower: f64, upper: f64, push: f64) -> f64 {
    let mut v = value;
    let width = upper - lower;
    if lower.is_finite() {
        let p = (push * lower.abs().max(1.0)).min(if width.is_finite() { push * width } else { f64::INFINITY });
        v = v.max(lower + p);
    }
    if upper.is_finite() {
        let p = (push * upper.abs().max(1.0)).min(if width.is_finite() { push * width } else { f64::INFINITY });
        v = v.min(upper - p);
    }
    if lower.is_finite() && upper.is_finite() && v <= lower {
        v = 0.5 * (lower + upper);
    }
    v
}

/// Values of one iterate the line search and the error measures need.
struct Evaluation {
    objective: f64,
    g: Vec<f64>,
}

/// A point of the line search that the filter accepted: the step length, the point, and
/// its constraint violation and barrier function at the barrier parameter `mu` (the next
/// iteration's own where that parameter has not changed: the same functions of the same
/// values, so not computed again).
struct Trial {
    alpha: f64,
    x: Vec<f64>,
    s: Vec<f64>,
    eval: Evaluation,
    theta: f64,
    phi: f64,
    mu: f64,
    /// Whether the filter's switching condition held (an f-type step: no filter entry).
    f_type: bool,
}

/// Solves `nlp` from `x0` with `options`, stopping early on `control`.
pub fn solve(nlp: &impl Nlp, x0: &[f64], options: &Options, control: &Control) -> Solution {
    solve_analysed(nlp, Analysis::new(nlp).as_ref(), x0, options, control)
}

/// `solve` with the KKT pattern analysed already (`Analysis::new` of an NLP with the same
/// sparsity structure as `nlp`; `None` where that refused it).
pub fn solve_analysed(
    nlp: &impl Nlp,
    analysis: Option<&Analysis>,
    x0: &[f64],
    options: &Options,
    control: &Control,
) -> Solution {
    let Some(mut w) = analysis.and_then(|analysis| Workspace::new(nlp, analysis)) else {
        return Solution {
            x: x0.to_vec(),
            lambda: vec![0.0; nlp.n_constraints()],
            status: Status::InvalidStart,
            iterations: 0,
            objective: f64::NAN,
            constraint_violation: f64::INFINITY,
            kkt_error: f64::INFINITY,
        };
    };
    let (n, m) = (w.n, w.m);
    let mut mu = options.mu_init;
    let x: Vec<f64> = (0..n).map(|i| push_inside(x0[i], w.xl[i], w.xu[i], options.bound_push)).collect();
    let mut g = vec![0.0; m];
    nlp.constraints(&x, &mut g);
    let s: Vec<f64> = (0..m)
        .map(|r| match w.rows[r] {
            Row::Equality(v) => v,
            Row::Inequality => push_inside(g[r], w.sl[r], w.su[r], options.bound_push),
        })
        .collect();
    let centred =
        |value: f64, bound: f64, sign: f64| if bound.is_finite() { mu / (sign * (value - bound)) } else { 0.0 };
    let mut p = Point {
        zl: (0..n).map(|i| centred(x[i], w.xl[i], 1.0)).collect(),
        zu: (0..n).map(|i| centred(x[i], w.xu[i], -1.0)).collect(),
        vl: (0..m)
            .map(|r| if matches!(w.rows[r], Row::Inequality) { centred(s[r], w.sl[r], 1.0) } else { 0.0 })
            .collect(),
        vu: (0..m)
            .map(|r| if matches!(w.rows[r], Row::Inequality) { centred(s[r], w.su[r], -1.0) } else { 0.0 })
            .collect(),
        y: vec![0.0; m],
        x,
        s,
    };
    // The slack rows' stationarity (-y - vl + vu = 0) fixes their first multipliers.
    for r in 0..m {
        if matches!(w.rows[r], Row::Inequality) {
            p.y[r] = p.vu[r] - p.vl[r];
        }
    }
    let mut gradient = vec![0.0; n];
    let mut jty = vec![0.0; n];
    let mut eval = Evaluation { objective: nlp.objective(&p.x), g };
    if !eval.objective.is_finite() || eval.g.iter().any(|v| !v.is_finite()) {
        return finish(nlp, &w, p, Status::InvalidStart, 0);
    }
    least_squares_multipliers(nlp, &mut w, &mut p);
    let theta_start = infeasibility_l1(&w, &p.s, &eval.g);
    let mut filter: Vec<(f64, f64)> = Vec::new();
    let mut filter_mu = mu;
    let mut acceptable_run = 0usize;
    let mut delta_w_last = 0.0;
    // The current point's constraint violation and barrier function (at its `mu`), from the
    // line search that accepted it.
    let mut measured: Option<(f64, f64, f64)> = None;
    let (mut rhs, mut step) = (vec![0.0; n + m], vec![0.0; n + m]);
    for iteration in 0..options.max_iterations {
        if control.stop.load(Ordering::Relaxed) {
            return finish(nlp, &w, p, Status::Interrupted, iteration);
        }
        if control.deadline.is_some_and(|d| Instant::now() >= d) {
            return finish(nlp, &w, p, Status::TimeLimit, iteration);
        }
        nlp.gradient(&p.x, &mut gradient);
        nlp.jacobian_values(&p.x, &mut w.jac);
        w.jacobian_transpose_times(&p.y, &mut jty);
        // Error measures (IPOPT's E_mu, section 2.1).
        let error = |mu: f64, jty: &[f64]| kkt_error(&w, &p, &eval, &gradient, jty, mu);
        let (e0, violation) = error(0.0, &jty);
        if e0 <= options.tol && violation <= options.constraint_tol {
            return finish(nlp, &w, p, Status::Converged, iteration);
        }
        acceptable_run = if e0 <= ACCEPTABLE_TOL && violation <= ACCEPTABLE_TOL { acceptable_run + 1 } else { 0 };
        if acceptable_run >= ACCEPTABLE_ITERATIONS {
            return finish(nlp, &w, p, Status::Acceptable, iteration);
        }
        while mu > options.tol / 10.0 && error(mu, &jty).0 <= KAPPA_EPSILON * mu {
            mu = (options.tol / 10.0).max((KAPPA_MU * mu).min(mu.powf(THETA_MU)));
        }
        let tau = TAU_MIN.max(1.0 - mu);
        nlp.hessian_values(&p.x, 1.0, &p.y, &mut w.hess);
        // Diagonals of the bound terms.
        let sigma_x: Vec<f64> = (0..n)
            .map(|i| {
                let mut v = 0.0;
                if w.xl[i].is_finite() {
                    v += p.zl[i] / (p.x[i] - w.xl[i]);
                }
                if w.xu[i].is_finite() {
                    v += p.zu[i] / (w.xu[i] - p.x[i]);
                }
                v
            })
            .collect();
        let sigma_s: Vec<f64> = (0..m)
            .map(|r| {
                let mut v = 0.0;
                if matches!(w.rows[r], Row::Inequality) {
                    if w.sl[r].is_finite() {
                        v += p.vl[r] / (p.s[r] - w.sl[r]);
                    }
                    if w.su[r].is_finite() {
                        v += p.vu[r] / (w.su[r] - p.s[r]);
                    }
                }
                v
            })
            .collect();
        // Inertia correction (IPOPT's Algorithm IC): no regularization first, then from
        // the last one used (or a first guess), growing until the inertia is (n, m, 0).
        let mut delta_w = 0.0;
        let mut factored = false;
        for _ in 0..60 {
            fill_kkt(&mut w, &sigma_x, &sigma_s, delta_w, DELTA_C);
            if w.kkt.factor(&w.kkt_values, options.inertia) == Inertia::Correct {
                factored = true;
                break;
            }
            delta_w = if delta_w == 0.0 {
                if delta_w_last == 0.0 {
                    DELTA_W_FIRST
                } else {
                    DELTA_W_MIN.max(delta_w_last / 3.0)
                }
            } else if delta_w_last == 0.0 {
                delta_w * 100.0
            } else {
                delta_w * 8.0
            };
            if delta_w > DELTA_W_MAX {
                break;
            }
        }
        if !factored {
            return finish(nlp, &w, p, Status::Stalled, iteration);
        }
        if delta_w > 0.0 {
            delta_w_last = delta_w;
        }
        let d_s: Vec<f64> = sigma_s.iter().map(|&v| v + delta_w).collect();
        // Right-hand side: the barrier problem's residuals (primal-dual, with mu in place of
        // the bound multipliers in the stationarity rows).
        let (r_x, r_s, r_c) = residuals(&w, &p, &eval, &gradient, &jty, mu);
        for i in 0..n {
            rhs[i] = -r_x[i];
        }
        for r in 0..m {
            rhs[n + r] = match w.rows[r] {
                Row::Equality(_) => -r_c[r],
                Row::Inequality => -r_c[r] - r_s[r] / d_s[r],
            };
        }
        solve_refined(&mut w, &rhs, &mut step);
        let mut dx = step[..n].to_vec();
        let dy = step[n..].to_vec();
        let mut ds = slack_step(&w, &step, &r_s, &d_s);
        let alpha_max = primal_step_limit(&w, &p, &dx, &ds, tau);
        // Filter line search (Wachter & Biegler 2006, section 2.3) on the constraint
        // violation theta and the barrier function phi.
        if mu != filter_mu {
            filter.clear();
            filter_mu = mu;
        }
        let theta = measured.map_or_else(|| infeasibility_l1(&w, &p.s, &eval.g), |(theta, _, _)| theta);
        let phi = match measured {
            Some((_, phi, at)) if at == mu => phi,
            _ => barrier_value(&w, &p.x, &p.s, &eval, mu),
        };
        // The largest constraint violation the filter accepts (`Options::theta_max_factor`).
        let theta_max = options.theta_max_factor * theta_start.max(1.0);
        let theta_min = 1e-4 * theta_start.max(1.0);
        let slope = barrier_slope(&w, &p, &gradient, &dx, &ds, mu);
        let accept = |trial_theta: f64, trial_phi: f64, alpha: f64, filter: &[(f64, f64)]| -> Option<bool> {
            if !trial_theta.is_finite() || !trial_phi.is_finite() || trial_theta > theta_max {
                return None;
            }
            if filter.iter().any(|&(ft, fp)| trial_theta >= ft && trial_phi >= fp) {
                return None;
            }
            let switching = slope < 0.0 && alpha * (-slope).powf(S_PHI) > DELTA * theta.powf(S_THETA);
            if switching && theta <= theta_min {
                (trial_phi <= phi + ARMIJO * alpha * slope).then_some(true)
            } else {
                (trial_theta <= (1.0 - GAMMA_THETA) * theta || trial_phi <= phi - GAMMA_PHI * theta).then_some(false)
            }
        };
        let alpha_min = if slope < 0.0 {
            GAMMA_ALPHA
                * GAMMA_THETA.min(GAMMA_PHI * theta / -slope).min(DELTA * theta.powf(S_THETA) / (-slope).powf(S_PHI))
        } else {
            GAMMA_ALPHA * GAMMA_THETA
        }
        .max(MIN_STEP);
        let mut alpha = alpha_max;
        let mut accepted = None;
        let mut corrected = false;
        while alpha >= alpha_min {
            let trial_x: Vec<f64> = (0..n).map(|i| p.x[i] + alpha * dx[i]).collect();
            let trial_s: Vec<f64> = (0..m).map(|r| p.s[r] + alpha * ds[r]).collect();
            let mut trial_g = vec![0.0; m];
            nlp.constraints(&trial_x, &mut trial_g);
            let trial = Evaluation { objective: nlp.objective(&trial_x), g: trial_g };
            let trial_theta = infeasibility_l1(&w, &trial_s, &trial.g);
            let trial_phi = barrier_value(&w, &trial_x, &trial_s, &trial, mu);
            if let Some(f_type) = accept(trial_theta, trial_phi, alpha, &filter) {
                accepted = Some(Trial {
                    alpha,
                    x: trial_x,
                    s: trial_s,
                    eval: trial,
                    theta: trial_theta,
                    phi: trial_phi,
                    mu,
                    f_type,
                });
                break;
            }
            // One second-order correction of the first trial (Maratos): the constraints'
            // curvature, seen at the trial point, added to the linearized ones.
            if !corrected && alpha == alpha_max && trial_theta >= theta {
                corrected = true;
                let mut soc = rhs.clone();
                for r in 0..m {
                    let c_trial = match w.rows[r] {
                        Row::Equality(v) => trial.g[r] - v,
                        Row::Inequality => trial.g[r] - trial_s[r],
                    };
                    let combined = alpha * r_c[r] + c_trial;
                    soc[n + r] = match w.rows[r] {
                        Row::Equality(_) => -combined,
                        Row::Inequality => -combined - r_s[r] / d_s[r],
                    };
                }
                let mut soc_step = vec![0.0; n + m];
                solve_refined(&mut w, &soc, &mut soc_step);
                let soc_ds = slack_step(&w, &soc_step, &r_s, &d_s);
                let soc_alpha = primal_step_limit(&w, &p, &soc_step[..n], &soc_ds, tau);
                let soc_x: Vec<f64> = (0..n).map(|i| p.x[i] + soc_alpha * soc_step[i]).collect();
                let soc_s: Vec<f64> = (0..m).map(|r| p.s[r] + soc_alpha * soc_ds[r]).collect();
                let mut soc_g = vec![0.0; m];
                nlp.constraints(&soc_x, &mut soc_g);
                let soc_eval = Evaluation { objective: nlp.objective(&soc_x), g: soc_g };
                let soc_theta = infeasibility_l1(&w, &soc_s, &soc_eval.g);
                let soc_phi = barrier_value(&w, &soc_x, &soc_s, &soc_eval, mu);
                if let Some(f_type) = accept(soc_theta, soc_phi, alpha, &filter) {
                    dx = soc_step[..n].iter().map(|v| v * soc_alpha).collect();
                    ds = soc_ds.iter().map(|v| v * soc_alpha).collect();
                    accepted = Some(Trial {
                        alpha: 1.0,
                        x: soc_x,
                        s: soc_s,
                        eval: soc_eval,
                        theta: soc_theta,
                        phi: soc_phi,
                        mu,
                        f_type,
                    });
                    break;
                }
            }
            alpha *= 0.5;
        }
        if accepted.as_ref().is_some_and(|trial| !trial.f_type) {
            filter.push(((1.0 - GAMMA_THETA) * theta, phi - GAMMA_PHI * theta));
        }
        if options.print {
            eprintln!(
                "{iteration:4} f {:.10e} mu {mu:.1e} error {e0:.2e} violation {violation:.1e} delta_w {delta_w:.1e} alpha {:.2e}/{alpha_max:.2e}",
                eval.objective,
                accepted.as_ref().map_or(0.0, |trial| trial.alpha)
            );
        }
        let Some(Trial {
            alpha, x: x_new, s: s_new, eval: eval_new, theta: theta_new, phi: phi_new, mu: mu_new, ..
        }) = accepted
        else {
            return finish(nlp, &w, p, Status::Stalled, iteration);
        };
        // Dual steps: the bound multipliers' Newton steps, with their own fraction to the
        // boundary; the constraint multipliers move with the primal step.
        let dzl: Vec<f64> = (0..n)
            .map(|i| if w.xl[i].is_finite() { (mu - p.zl[i] * dx[i]) / (p.x[i] - w.xl[i]) - p.zl[i] } else { 0.0 })
            .collect();
        let dzu: Vec<f64> = (0..n)
            .map(|i| if w.xu[i].is_finite() { (mu + p.zu[i] * dx[i]) / (w.xu[i] - p.x[i]) - p.zu[i] } else { 0.0 })
            .collect();
        let inequality = |r: usize| matches!(w.rows[r], Row::Inequality);
        let dvl: Vec<f64> = (0..m)
            .map(|r| {
                if inequality(r) && w.sl[r].is_finite() {
                    (mu - p.vl[r] * ds[r]) / (p.s[r] - w.sl[r]) - p.vl[r]
                } else {
                    0.0
                }
            })
            .collect();
        let dvu: Vec<f64> = (0..m)
            .map(|r| {
                if inequality(r) && w.su[r].is_finite() {
                    (mu + p.vu[r] * ds[r]) / (w.su[r] - p.s[r]) - p.vu[r]
                } else {
                    0.0
                }
            })
            .collect();
        let mut alpha_z = 1.0;
        for (z, dz) in [(&p.zl, &dzl), (&p.zu, &dzu), (&p.vl, &dvl), (&p.vu, &dvu)] {
            for (v, d) in z.iter().zip(dz.iter()) {
                if *d < 0.0 {
                    alpha_z = f64::min(alpha_z, -tau * v / d);
                }
            }
        }
        for i in 0..n {
            p.zl[i] += alpha_z * dzl[i];
            p.zu[i] += alpha_z * dzu[i];
        }
        for r in 0..m {
            p.y[r] += alpha * dy[r];
            p.vl[r] += alpha_z * dvl[r];
            p.vu[r] += alpha_z * dvu[r];
        }
        p.x = x_new;
        p.s = s_new;
        eval = eval_new;
        measured = Some((theta_new, phi_new, mu_new));
        // Keep every bound multiplier within a factor KAPPA_SIGMA of its centred value.
        let clamp = |z: &mut f64, gap: f64| {
            if gap.is_finite() && gap > 0.0 {
                *z = z.clamp(mu / (KAPPA_SIGMA * gap), KAPPA_SIGMA * mu / gap);
            }
        };
        for i in 0..n {
            if w.xl[i].is_finite() {
                clamp(&mut p.zl[i], p.x[i] - w.xl[i]);
            }
            if w.xu[i].is_finite() {
                clamp(&mut p.zu[i], w.xu[i] - p.x[i]);
            }
        }
        for r in 0..m {
            if inequality(r) {
                if w.sl[r].is_finite() {
                    clamp(&mut p.vl[r], p.s[r] - w.sl[r]);
                }
                if w.su[r].is_finite() {
                    clamp(&mut p.vu[r], w.su[r] - p.s[r]);
                }
            }
        }
    }
    let iterations = options.max_iterations;
    finish(nlp, &w, p, Status::MaxIterations, iterations)
}

/// IPOPT's least-squares estimate of the first constraint multipliers: those that minimize
/// the dual infeasibility at the start, from `[[I, J^T], [J, -E E^T]]` (`E` picks the slack
/// rows); kept only when no larger than `MULTIPLIER_INIT_MAX` (else the slack rows' own).
fn least_squares_multipliers(nlp: &impl Nlp, w: &mut Workspace, p: &mut Point) {
    let (n, m) = (w.n, w.m);
    let mut gradient = vec![0.0; n];
    nlp.gradient(&p.x, &mut gradient);
    nlp.jacobian_values(&p.x, &mut w.jac);
    let zeros = vec![0.0; w.hess.len()];
    let saved = std::mem::replace(&mut w.hess, zeros);
    let ones = vec![1.0; n];
    let slack = vec![1.0; m];
    fill_kkt(w, &ones, &slack, 0.0, DELTA_C);
    w.hess = saved;
    // fill_kkt puts -(1/sigma + delta_c) on slack rows: with sigma = 1 that is the -E E^T
    // block (and -delta_c on equality rows).
    // Quasi-definite by construction (the identity, and -E E^T - delta_c): the signs hold.
    if w.kkt.factor(&w.kkt_values, InertiaTest::Signs) != Inertia::Correct {
        return;
    }
    let mut rhs = vec![0.0; n + m];
    for i in 0..n {
        rhs[i] = -(gradient[i] - p.zl[i] + p.zu[i]);
    }
    for r in 0..m {
        if matches!(w.rows[r], Row::Inequality) {
            rhs[n + r] = p.vl[r] - p.vu[r];
        }
    }
    w.kkt.solve(&mut rhs);
    let y = &rhs[n..];
    if y.iter().all(|v| v.abs() <= MULTIPLIER_INIT_MAX) {
        p.y.copy_from_slice(y);
    }
}

/// The KKT matrix's input values at this iterate and primal regularization.
fn fill_kkt(w: &mut Workspace, sigma_x: &[f64], sigma_s: &[f64], delta_w: f64, delta_c: f64) {
    let (n, nh, nj) = (w.n, w.hess.len(), w.jac.len());
    w.kkt_values[..nh].copy_from_slice(&w.hess);
    w.kkt_values[nh..nh + nj].copy_from_slice(&w.jac);
    let diagonal = &mut w.kkt_values[nh + nj..];
    for i in 0..n {
        diagonal[i] = sigma_x[i] + delta_w;
    }
    for (r, row) in w.rows.iter().enumerate() {
        diagonal[n + r] = match row {
            Row::Equality(_) => -delta_c,
            Row::Inequality => -(1.0 / (sigma_s[r] + delta_w) + delta_c),
        };
    }
}

/// Solves the factored system, with two steps of iterative refinement against the matrix
/// actually factored (the regularized one).
fn solve_refined(w: &mut Workspace, rhs: &[f64], out: &mut [f64]) {
    out.copy_from_slice(rhs);
    w.kkt.solve(out);
    for _ in 0..2 {
        let mut residual = rhs.to_vec();
        kkt_times(w, out, &mut residual);
        let mut correction = residual;
        w.kkt.solve(&mut correction);
        for (o, c) in out.iter_mut().zip(&correction) {
            *o += c;
        }
    }
}

/// `residual -= K v` for the KKT matrix whose input values are `w.kkt_values`.
fn kkt_times(w: &Workspace, v: &[f64], residual: &mut [f64]) {
    let n = w.n;
    let (nh, nj) = (w.hess.len(), w.jac.len());
    for (k, (&r, &c)) in w.hess_rows.iter().zip(&w.hess_cols).enumerate() {
        let value = w.kkt_values[k];
        residual[r] -= value * v[c];
        if r != c {
            residual[c] -= value * v[r];
        }
    }
    for (k, (&r, &c)) in w.jac_rows.iter().zip(&w.jac_cols).enumerate() {
        let value = w.kkt_values[nh + k];
        residual[n + r] -= value * v[c];
        residual[c] -= value * v[n + r];
    }
    for (i, d) in w.kkt_values[nh + nj..].iter().enumerate() {
        residual[i] -= d * v[i];
    }
}

/// The barrier problem's residuals: stationarity in x (with `mu / gap` for the bound
/// multipliers), stationarity in the slacks, and the constraints.
fn residuals(
    w: &Workspace,
    p: &Point,
    eval: &Evaluation,
    gradient: &[f64],
    jty: &[f64],
    mu: f64,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (n, m) = (w.n, w.m);
    let r_x: Vec<f64> = (0..n)
        .map(|i| {
            let mut v = gradient[i] + jty[i];
            if w.xl[i].is_finite() {
                v -= mu / (p.x[i] - w.xl[i]);
            }
            if w.xu[i].is_finite() {
                v += mu / (w.xu[i] - p.x[i]);
            }
            v
        })
        .collect();
    let r_s: Vec<f64> = (0..m)
        .map(|r| {
            if !matches!(w.rows[r], Row::Inequality) {
                return 0.0;
            }
            let mut v = -p.y[r];
            if w.sl[r].is_finite() {
                v -= mu / (p.s[r] - w.sl[r]);
            }
            if w.su[r].is_finite() {
                v += mu / (w.su[r] - p.s[r]);
            }
            v
        })
        .collect();
    let r_c: Vec<f64> = (0..m)
        .map(|r| match w.rows[r] {
            Row::Equality(v) => eval.g[r] - v,
            Row::Inequality => eval.g[r] - p.s[r],
        })
        .collect();
    (r_x, r_s, r_c)
}

/// IPOPT's scaled optimality error at barrier parameter `mu`, and the constraint violation.
fn kkt_error(w: &Workspace, p: &Point, eval: &Evaluation, gradient: &[f64], jty: &[f64], mu: f64) -> (f64, f64) {
    let (n, m) = (w.n, w.m);
    let mut dual: f64 = 0.0;
    for i in 0..n {
        dual = dual.max((gradient[i] + jty[i] - p.zl[i] + p.zu[i]).abs());
    }
    let mut complementarity: f64 = 0.0;
    let mut multipliers = 0.0;
    let mut count = 0usize;
    for i in 0..n {
        if w.xl[i].is_finite() {
            complementarity = complementarity.max(((p.x[i] - w.xl[i]) * p.zl[i] - mu).abs());
            multipliers += p.zl[i].abs();
            count += 1;
        }
        if w.xu[i].is_finite() {
            complementarity = complementarity.max(((w.xu[i] - p.x[i]) * p.zu[i] - mu).abs());
            multipliers += p.zu[i].abs();
            count += 1;
        }
    }
    for r in 0..m {
        if let Row::Inequality = w.rows[r] {
            dual = dual.max((-p.y[r] - p.vl[r] + p.vu[r]).abs());
            if w.sl[r].is_finite() {
                complementarity = complementarity.max(((p.s[r] - w.sl[r]) * p.vl[r] - mu).abs());
                multipliers += p.vl[r].abs();
                count += 1;
            }
            if w.su[r].is_finite() {
                complementarity = complementarity.max(((w.su[r] - p.s[r]) * p.vu[r] - mu).abs());
                multipliers += p.vu[r].abs();
                count += 1;
            }
        }
    }
    let violation = infeasibility(w, &p.s, &eval.g);
    let y_sum: f64 = p.y.iter().map(|v| v.abs()).sum();
    let s_d = S_MAX.max((y_sum + multipliers) / (m + count).max(1) as f64) / S_MAX;
    let s_c = S_MAX.max(multipliers / count.max(1) as f64) / S_MAX;
    let largest = (dual / s_d).max(violation).max(complementarity / s_c);
    (largest, violation)
}

/// The largest violation of the constraints `g(x) = s` (equalities: `g(x) = value`).
fn infeasibility(w: &Workspace, s: &[f64], g: &[f64]) -> f64 {
    let mut out: f64 = 0.0;
    for (r, row) in w.rows.iter().enumerate() {
        out = out.max(match row {
            Row::Equality(v) => (g[r] - v).abs(),
            Row::Inequality => (g[r] - s[r]).abs(),
        });
    }
    out
}

/// The barrier function: the objective minus `mu` times the logs of every bound's gap.
fn barrier_value(w: &Workspace, x: &[f64], s: &[f64], eval: &Evaluation, mu: f64) -> f64 {
    let mut value = eval.objective;
    for i in 0..w.n {
        if w.xl[i].is_finite() {
            value -= mu * (x[i] - w.xl[i]).ln();
        }
        if w.xu[i].is_finite() {
            value -= mu * (w.xu[i] - x[i]).ln();
        }
    }
    for (r, row) in w.rows.iter().enumerate() {
        if let Row::Inequality = row {
            if w.sl[r].is_finite() {
                value -= mu * (s[r] - w.sl[r]).ln();
            }
            if w.su[r].is_finite() {
                value -= mu * (w.su[r] - s[r]).ln();
            }
        }
    }
    if value.is_nan() {
        f64::INFINITY
    } else {
        value
    }
}

/// The l1 norm of the constraint residuals `g(x) - s` (equalities: `g(x) - value`).
fn infeasibility_l1(w: &Workspace, s: &[f64], g: &[f64]) -> f64 {
    w.rows
        .iter()
        .enumerate()
        .map(|(r, row)| match row {
            Row::Equality(v) => (g[r] - v).abs(),
            Row::Inequality => (g[r] - s[r]).abs(),
        })
        .sum()
}

/// The directional derivative of the barrier function (without the penalty) along the step.
fn barrier_slope(w: &Workspace, p: &Point, gradient: &[f64], dx: &[f64], ds: &[f64], mu: f64) -> f64 {
    let mut slope = 0.0;
    for i in 0..w.n {
        let mut gi = gradient[i];
        if w.xl[i].is_finite() {
            gi -= mu / (p.x[i] - w.xl[i]);
        }
        if w.xu[i].is_finite() {
            gi += mu / (w.xu[i] - p.x[i]);
        }
        slope += gi * dx[i];
    }
    for r in 0..w.m {
        if matches!(w.rows[r], Row::Inequality) {
            let mut gs = 0.0;
            if w.sl[r].is_finite() {
                gs -= mu / (p.s[r] - w.sl[r]);
            }
            if w.su[r].is_finite() {
                gs += mu / (w.su[r] - p.s[r]);
            }
            slope += gs * ds[r];
        }
    }
    slope
}

fn finish(nlp: &impl Nlp, w: &Workspace, p: Point, status: Status, iterations: usize) -> Solution {
    let mut g = vec![0.0; w.m];
    nlp.constraints(&p.x, &mut g);
    let (gl, gu) = (&w.sl, &w.su);
    let mut violation: f64 = 0.0;
    for r in 0..w.m {
        violation = violation.max(gl[r] - g[r]).max(g[r] - gu[r]);
    }
    for i in 0..w.n {
        violation = violation.max(w.xl[i] - p.x[i]).max(p.x[i] - w.xu[i]);
    }
    let objective = nlp.objective(&p.x);
    Solution {
        x: p.x,
        lambda: p.y,
        status,
        iterations,
        objective,
        constraint_violation: violation,
        kkt_error: f64::NAN,
    }
}
