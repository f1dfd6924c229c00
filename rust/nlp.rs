//! The smooth model a gradient-based solver (SLSQP) sees: the objective, the per-interval
//! constraint vector of the spec, and their exact derivatives (forward-mode dual numbers
//! through the same generic spline code). One set of dual buffers serves both.
//!
//! Every entry is `1 - value / limit >= 0` (position: distance inside the limits over the
//! joint's range), so all entries are on the same scale. One entry per sign for the knot
//! velocities and accelerations and for each interval's jerk keeps those entries smooth in
//! the intervals. The interior velocity extremum exists only when acceleration changes sign
//! on the interval; where it does not, the entry uses the end whose acceleration is smaller
//! in magnitude, which is where the extremum leaves the interval, so the entry stays
//! continuous as the extremum enters or leaves.
//!
//! A solver given only the max over these (one scalar constraint) stalls: the max switches
//! between entries and its gradient jumps. Given the vector it converges in a few steps.

use crate::peaks::{interval_end_velocities, joint_position_range};
use crate::problem::Problem;
use crate::real::{Dual, Real};
use crate::spline::{gather_joint, SplineSystem};

/// The constraint vector's buffers for one number type (`f64` values, `Dual` derivatives).
#[derive(Debug, Clone)]
struct Buffers<T: Real> {
    system: SplineSystem<T>,
    /// Knot constants (free positions included) and their differences.
    constants: Vec<T>,
    differences: Vec<T>,
    /// Knot-major splines of every joint, and one joint's knots gathered from them.
    all_positions: Vec<T>,
    all_accelerations: Vec<T>,
    positions: Vec<T>,
    accelerations: Vec<T>,
}

impl<T: Real> Buffers<T> {
    fn new(problem: &Problem) -> Buffers<T> {
        let n = problem.n_knots();
        let zeros = |len| vec![T::from(0.0); len];
        Buffers {
            system: SplineSystem::new(n),
            constants: zeros(n * problem.n_joints()),
            differences: zeros((n - 1) * problem.n_joints()),
            all_positions: zeros(n * problem.n_joints()),
            all_accelerations: zeros(n * problem.n_joints()),
            positions: zeros(n),
            accelerations: zeros(n),
        }
    }

    /// The splines of every joint at `z = [h; free]`, into `all_positions`, `all_accelerations`.
    fn solve(&mut self, problem: &Problem, z: &[T]) {
        let (h, free) = z.split_at(problem.n_intervals());
        problem.fill_knots(free, h, &mut self.constants, &mut self.differences);
        self.system.factor(h);
        let knots = (&self.constants[..], &self.differences[..]);
        problem.solve_spline(&self.system, knots, h, &mut self.all_positions, &mut self.all_accelerations);
    }

    fn values(&mut self, problem: &Problem, z: &[T], out: &mut [T]) {
        let n = problem.n_knots();
        let (zero, one, two) = (T::from(0.0), T::from(1.0), T::from(2.0));
        self.solve(problem, z);
        let h = &z[..problem.n_intervals()];
        let mut e = 0;
        let mut push = |out: &mut [T], value: T| {
            out[e] = value;
            e += 1;
        };
        for j in 0..problem.n_joints() {
            gather_joint(&self.all_positions, problem.n_joints(), j, &mut self.positions);
            gather_joint(&self.all_accelerations, problem.n_joints(), j, &mut self.accelerations);
            let (q, a) = (&self.positions, &self.accelerations);
            let [vc, ac, jc] = problem.inverse_limits()[j].map(T::from);
            for k in 0..n {
                let v = if k < n - 1 {
                    interval_end_velocities(h[k], q[k], q[k + 1], a[k], a[k + 1]).0
                } else {
                    interval_end_velocities(h[k - 1], q[k - 1], q[k], a[k - 1], a[k]).1
                };
                push(out, one - v * vc);
                push(out, one + v * vc);
                push(out, one - a[k] * ac);
                push(out, one + a[k] * ac);
            }
            for i in 0..n - 1 {
                let (a0, a1) = (a[i], a[i + 1]);
                let (v0, v1) = interval_end_velocities(h[i], q[i], q[i + 1], a0, a1);
                let extremum = if a0 * a1 < zero {
                    v0 + h[i] * a0 * a0 / (two * (a0 - a1))
                } else if a0.abs() <= a1.abs() {
                    v0
                } else {
                    v1
                };
                push(out, one - extremum.abs() * vc);
                let jerk = (a1 - a0) / h[i];
                push(out, one - jerk * jc);
                push(out, one + jerk * jc);
            }
            if let Some(limits) = problem.position_limits() {
                let (upper, lower) = (T::from(limits.upper[j]), T::from(limits.lower[j]));
                let range = upper - lower;
                for i in 0..n - 1 {
                    let (low, high) = joint_position_range(&h[i..i + 1], &q[i..i + 2], &a[i..i + 2]);
                    push(out, (upper - high) / range);
                    push(out, (low - lower) / range);
                }
            }
        }
    }

    /// `sum_j integral(jerk_j^2)` at `z = [h; free]` (jerk is piecewise constant, so the
    /// integral is exact).
    fn jerk_squared_integral(&mut self, problem: &Problem, z: &[T]) -> T {
        let nj = problem.n_joints();
        self.solve(problem, z);
        let h = &z[..problem.n_intervals()];
        let rows = self.all_accelerations.chunks_exact(nj);
        let mut total = T::from(0.0);
        for ((a0, a1), &hi) in rows.clone().zip(rows.skip(1)).zip(h) {
            for (&x0, &x1) in a0.iter().zip(a1) {
                total += (x1 - x0) * (x1 - x0) / hi;
            }
        }
        total
    }
}

/// Reusable buffers for the objective, the constraint vector of one problem and their
/// derivatives.
#[derive(Debug, Clone)]
pub struct NlpEvaluator {
    plain: Buffers<f64>,
    dual: Buffers<Dual>,
    dual_z: Vec<Dual>,
    dual_out: Vec<Dual>,
}

/// Number of constraint entries of a problem.
pub fn constraint_count(problem: &Problem) -> usize {
    let n = problem.n_knots();
    let per_joint = 4 * n + 3 * (n - 1) + if problem.position_limits().is_some() { 2 * (n - 1) } else { 0 };
    per_joint * problem.n_joints()
}

impl NlpEvaluator {
    pub fn new(problem: &Problem) -> NlpEvaluator {
        NlpEvaluator {
            plain: Buffers::new(problem),
            dual: Buffers::new(problem),
            dual_z: vec![Dual::from(0.0); problem.n_variables()],
            dual_out: vec![Dual::from(0.0); constraint_count(problem)],
        }
    }

    /// Writes the constraint vector at `z = [h; free]` (every interval time, then the free
    /// positions knot-major; `problem.n_variables()` long) into `out` (`constraint_count` long).
    pub fn values(&mut self, problem: &Problem, z: &[f64], out: &mut [f64]) {
        self.plain.values(problem, z, out);
    }

    /// The exact Jacobian of `values`, row-major `(constraint_count, n_variables)`:
    /// forward-mode differentiation, one pass of the same code on dual numbers per variable
    /// (exact where the entries are differentiable; `tests/nlp.rs` checks it against finite
    /// differences).
    pub fn jacobian(&mut self, problem: &Problem, z: &[f64], out: &mut [f64]) {
        let dim = z.len();
        for k in 0..dim {
            self.seed_direction(z, k);
            self.dual.values(problem, &self.dual_z, &mut self.dual_out);
            for (c, entry) in self.dual_out.iter().enumerate() {
                out[c * dim + k] = entry.derivative;
            }
        }
    }

    /// The objective `k_T N sum(h) + k_J sum_j integral(jerk_j^2)` at `z = [h; free]` and its
    /// exact gradient into `gradient` (`n_variables` long). The time term is linear in the
    /// intervals and free of the positions; the jerk term is differentiated in forward mode,
    /// one dual pass per variable, only when it is weighted.
    pub fn objective_and_gradient(&mut self, problem: &Problem, z: &[f64], gradient: &mut [f64]) -> f64 {
        let o = problem.objective();
        let n_intervals = problem.n_intervals();
        let time_slope = o.time_weight * problem.n_joints() as f64;
        let time_term = time_slope * z[..n_intervals].iter().sum::<f64>();
        for (k, g) in gradient.iter_mut().enumerate() {
            *g = if k < n_intervals { time_slope } else { 0.0 };
        }
        if o.is_minimum_time() {
            return time_term;
        }
        let value = time_term + o.jerk_weight * self.plain.jerk_squared_integral(problem, z);
        for (k, g) in gradient.iter_mut().enumerate() {
            self.seed_direction(z, k);
            *g += o.jerk_weight * self.dual.jerk_squared_integral(problem, &self.dual_z).derivative;
        }
        value
    }

    /// `z` as dual numbers that carry the derivative along variable k.
    fn seed_direction(&mut self, z: &[f64], k: usize) {
        for (i, (x, &value)) in self.dual_z.iter_mut().zip(z).enumerate() {
            *x = if i == k { Dual::variable(value) } else { Dual::from(value) };
        }
    }
}
