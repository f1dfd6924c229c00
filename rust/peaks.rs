//! Exact extrema of one joint's spline from its knot positions and accelerations.
//!
//! On interval i acceleration is linear, so |acceleration| peaks at a knot and jerk is the
//! constant `(a[i+1] - a[i]) / h[i]`. Velocity is quadratic: its extremes are at the ends or
//! where acceleration crosses zero, `tau = h a[i] / (a[i] - a[i+1])` into the interval, which
//! exists when `a[i] a[i+1] < 0`. Position is cubic: its extremes are at the ends or at the
//! roots of the velocity quadratic inside the interval.

/// Peaks of one joint over the whole motion.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct JointPeaks {
    pub velocity: f64,
    pub acceleration: f64,
    pub jerk: f64,
    /// Integral of squared jerk over the motion (exact: jerk is piecewise constant).
    pub jerk_squared_integral: f64,
}

/// Velocity at the start and end of interval i.
#[inline]
pub fn interval_end_velocities<T: Real>(h: T, q0: T, q1: T, a0: T, a1: T) -> (T, T) {
    let (two, six) = (T::from(2.0), T::from(6.0));
    let slope = (q1 - q0) / h;
    (slope - h * (two * a0 + a1) / six, slope + h * (a0 + two * a1) / six)
}

use crate::real::{self, Real};

/// `max` without NaN handling, so that it compiles to one `maxsd`: `f64::max` carries NaN
/// checks that lengthen the dependency chain of the running peaks (BENCHMARKS.md has the
/// measurement). NaN is still caught: it reaches
/// `jerk_squared_integral`, which the callers check.
#[inline(always)]
fn fast_max(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// Peaks of every joint, struct-of-arrays so that the inner loop over joints vectorises.
#[derive(Debug, Clone)]
pub struct PeakBuffers {
    pub velocity: Vec<f64>,
    pub acceleration: Vec<f64>,
    pub jerk: Vec<f64>,
    pub jerk_squared_integral: Vec<f64>,
}

impl PeakBuffers {
    pub fn new(n_joints: usize) -> PeakBuffers {
        PeakBuffers {
            velocity: vec![0.0; n_joints],
            acceleration: vec![0.0; n_joints],
            jerk: vec![0.0; n_joints],
            jerk_squared_integral: vec![0.0; n_joints],
        }
    }

    pub fn joint(&self, j: usize) -> JointPeaks {
        JointPeaks {
            velocity: self.velocity[j],
            acceleration: self.acceleration[j],
            jerk: self.jerk[j],
            jerk_squared_integral: self.jerk_squared_integral[j],
        }
    }

    /// Peaks from knot-major positions and accelerations (`spline::SplineSystem::solve`);
    /// `inv_h[i] = 1 / h[i]`.
    pub fn compute(&mut self, h: &[f64], inv_h: &[f64], positions: &[f64], accelerations: &[f64]) {
        self.compute_acceleration_and_jerk(h, inv_h, accelerations);
        self.compute_velocity(h, inv_h, positions, accelerations);
    }

    /// Acceleration and jerk peaks and the squared-jerk integral: the cheap part, which the
    /// search uses to reject most candidates before it computes velocities.
    pub fn compute_acceleration_and_jerk(&mut self, h: &[f64], inv_h: &[f64], accelerations: &[f64]) {
        let nj = self.velocity.len();
        // Slices cut to exactly nj, rows as exact chunks, columns zipped: the loops carry no
        // bounds checks (which doubled the instruction count: BENCHMARKS.md).
        let (acceleration, jerk_peak, jerk_sq) =
            (&mut self.acceleration[..nj], &mut self.jerk[..nj], &mut self.jerk_squared_integral[..nj]);
        acceleration.fill(0.0);
        jerk_peak.fill(0.0);
        jerk_sq.fill(0.0);
        let rows = accelerations.chunks_exact(nj);
        for ((a0s, a1s), (&hi, &ih)) in rows.clone().zip(rows.skip(1)).zip(h.iter().zip(inv_h)) {
            let columns =
                acceleration.iter_mut().zip(jerk_peak.iter_mut()).zip(jerk_sq.iter_mut()).zip(a0s.iter().zip(a1s));
            for (((peak_a, peak_j), sum_j), (a0, a1)) in columns {
                let jerk = (a1 - a0) * ih;
                *peak_a = fast_max(*peak_a, a1.abs());
                *peak_j = fast_max(*peak_j, jerk.abs());
                *sum_j += jerk * jerk * hi;
            }
        }
        // Knot 0 (zero by construction; kept so the peak is the max over every knot).
        for (peak, a) in acceleration.iter_mut().zip(&accelerations[..nj]) {
            *peak = fast_max(*peak, a.abs());
        }
    }

    /// Velocity peaks. Knot velocities are taken at the start of each interval: velocity is
    /// continuous, so the end of interval i is the start of interval i + 1; the last knot is
    /// added at the end. The interior extremum is computed for every interval and kept only
    /// where acceleration changes sign: a select, not a branch, because the sign pattern
    /// changes randomly from one candidate to the next.
    pub fn compute_velocity(&mut self, h: &[f64], inv_h: &[f64], positions: &[f64], accelerations: &[f64]) {
        let nj = self.velocity.len();
        let velocity = &mut self.velocity[..nj];
        velocity.fill(0.0);
        // Rows as exact chunks and zipped columns: no bounds checks in the loops.
        let (q_rows, a_rows) = (positions.chunks_exact(nj), accelerations.chunks_exact(nj));
        let intervals = q_rows.clone().zip(q_rows.skip(1)).zip(a_rows.clone().zip(a_rows.skip(1)));
        for (((q0s, q1s), (a0s, a1s)), (&hi, &ih)) in intervals.zip(h.iter().zip(inv_h)) {
            let columns = velocity.iter_mut().zip(q0s.iter().zip(q1s)).zip(a0s.iter().zip(a1s));
            for ((peak, (q0, q1)), (&a0, &a1)) in columns {
                let slope = (q1 - q0) * ih;
                let v0 = slope - hi * (2.0 * a0 + a1) * (1.0 / 6.0);
                // v(t*) = v0 + a0 tau / 2 with tau = h a0 / (a0 - a1); a0 != a1 where kept.
                let interior = (v0 + hi * a0 * a0 / (2.0 * (a0 - a1))).abs();
                let interior = if a0 * a1 < 0.0 { interior } else { 0.0 };
                *peak = fast_max(*peak, fast_max(v0.abs(), interior));
            }
        }
        let last = h.len() - 1;
        for j in 0..nj {
            let (q0, q1) = (positions[last * nj + j], positions[(last + 1) * nj + j]);
            let (a0, a1) = (accelerations[last * nj + j], accelerations[(last + 1) * nj + j]);
            let (_, v_end) = interval_end_velocities(h[last], q0, q1, a0, a1);
            velocity[j] = fast_max(velocity[j], v_end.abs());
        }
    }
}

/// Lowest and highest position of one joint over the motion. Unchanged by time scaling.
pub fn joint_position_range<T: Real>(h: &[T], positions: &[T], accelerations: &[T]) -> (T, T) {
    let (zero, two) = (T::from(0.0), T::from(2.0));
    let mut low = positions[0];
    let mut high = positions[0];
    for i in 0..h.len() {
        let (hi, q0, q1, a0, a1) = (h[i], positions[i], positions[i + 1], accelerations[i], accelerations[i + 1]);
        low = real::min(low, q1);
        high = real::max(high, q1);
        let (v0, _) = interval_end_velocities(hi, q0, q1, a0, a1);
        // v(tau) = v0 + a0 tau + (a1 - a0) tau^2 / (2 h), tau in (0, h).
        for tau in quadratic_roots((a1 - a0) / (two * hi), a0, v0).into_iter().flatten() {
            if tau > zero && tau < hi {
                let q = position_in_interval(hi, q0, q1, a0, a1, tau);
                low = real::min(low, q);
                high = real::max(high, q);
            }
        }
    }
    (low, high)
}

/// Position `tau` into an interval, the spec's formula with `t - t_i = tau`.
#[inline]
pub fn position_in_interval<T: Real>(h: T, q0: T, q1: T, a0: T, a1: T, tau: T) -> T {
    let six = T::from(6.0);
    let rest = h - tau;
    a0 * rest * rest * rest / (six * h)
        + a1 * tau * tau * tau / (six * h)
        + (q1 / h - h * a1 / six) * tau
        + (q0 / h - h * a0 / six) * rest
}

/// Real roots of `a x^2 + b x + c`, in the numerically stable form; a degenerate quadratic
/// falls back to the linear root.
fn quadratic_roots<T: Real>(a: T, b: T, c: T) -> [Option<T>; 2] {
    let zero = T::from(0.0);
    let finite = |x: T| if x.value().is_finite() { Some(x) } else { None };
    let scale = real::max(real::max(a.abs(), b.abs()), c.abs());
    if scale == zero {
        return [None, None]; // v is identically zero: no interior extremum
    }
    if a.abs() <= T::from(1e-14) * scale {
        return [if b != zero { finite(-c / b) } else { None }, None];
    }
    let disc = b * b - T::from(4.0) * a * c;
    if disc < zero {
        return [None, None];
    }
    let sign = if b.value() < 0.0 { T::from(-1.0) } else { T::from(1.0) };
    let q = T::from(-0.5) * (b + sign * disc.sqrt());
    if q == zero {
        [Some(zero), None]
    } else {
        [finite(q / a), finite(c / q)]
    }
}
