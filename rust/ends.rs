//! Motions that start and end in motion: given velocity and acceleration at the two ends.
//!
//! The paper's spline gets zero end velocity and acceleration from its two extra knots: the
//! end knots' accelerations are zero, and each extra knot's position is solved from the end
//! velocity, `q[1] = q[0] + h[0]^2 a[1] / 6` (`spline`). Given end states change only the
//! constants of that solution. On the first interval the cubic through `q[0]` with velocity
//! `v0` and acceleration `a0` at its start, and acceleration `a[1]` at its end, reaches
//!
//! `q[1] = q[0] + v0 h[0] + a0 h[0]^2 / 3 + h[0]^2 a[1] / 6`,
//!
//! and mirrored on the last interval (time reversed: the velocity changes sign)
//!
//! `q[n-2] = q[n-1] - ve h[n-2] + ae h[n-2]^2 / 3 + h[n-2]^2 a[n-2] / 6`.
//!
//! So the extra knots keep their `g[k] = h^2 / 6` (the spline system's matrix is unchanged,
//! and one factorisation still serves every joint) and their constant parts gain a term
//! that depends on the interval. The known end accelerations move to the right-hand side of
//! the first and last continuity equations (`h[0] a0` and `h[n-2] ae`), which is the same as
//! adding `h[0]^2 a0 / 6` to the first difference and `-h[n-2]^2 ae / 6` to the last: the
//! difference `d[0]` (and `d[n-2]`) enters no other equation. With zero states both terms
//! vanish, and a problem at rest carries no `EndStates` at all (its arithmetic is the
//! paper's, bit for bit).
//!
//! Time scaling does not hold for a motion with given end states (scaling the intervals
//! would scale the end velocity too): the search's scale is found numerically
//! (`evaluate::Evaluator::score`).

use crate::error::{check_finite, HstrajError, Index, Result};
use crate::real::Real;

/// Velocity and acceleration per joint at the start and at the end.
#[derive(Debug, Clone, PartialEq)]
pub struct EndStates {
    pub start_velocity: Vec<f64>,
    pub start_acceleration: Vec<f64>,
    pub end_velocity: Vec<f64>,
    pub end_acceleration: Vec<f64>,
}

impl EndStates {
    /// Every state zero: the paper's motion, from rest to rest.
    pub fn is_rest(&self) -> bool {
        [&self.start_velocity, &self.start_acceleration, &self.end_velocity, &self.end_acceleration]
            .iter()
            .all(|values| values.iter().all(|&v| v == 0.0))
    }

    /// Checks the states against the limits of each joint: each value within its limit, and
    /// a velocity a jerk-limited motion can hold within the velocity limit. At the start an
    /// acceleration `a0` towards the limit carries the velocity on by at least
    /// `a0 |a0| / (2 JC)` before the jerk can bring the acceleration to zero (and the end,
    /// run backwards, by `-ae |ae| / (2 JC)`): beyond the limit, no motion from this state
    /// satisfies it (`Infeasible`).
    pub fn check(&self, max_velocity: &[f64], max_acceleration: &[f64], max_jerk: &[f64]) -> Result<()> {
        let n_joints = max_velocity.len();
        let entries: [(&'static str, &[f64], &'static str, &[f64]); 4] = [
            ("start_velocity", &self.start_velocity, "max_velocity", max_velocity),
            ("start_acceleration", &self.start_acceleration, "max_acceleration", max_acceleration),
            ("end_velocity", &self.end_velocity, "max_velocity", max_velocity),
            ("end_acceleration", &self.end_acceleration, "max_acceleration", max_acceleration),
        ];
        for (quantity, values, limit_quantity, limits) in entries {
            if values.len() != n_joints {
                return Err(HstrajError::WrongLength {
                    quantity,
                    expected: n_joints,
                    hint: " (one per joint)",
                    got: values.len(),
                });
            }
            for (j, (&value, &limit)) in values.iter().zip(limits).enumerate() {
                check_finite(quantity, Index::Joint(j), value)?;
                if value.abs() > limit {
                    return Err(HstrajError::AboveLimit {
                        quantity,
                        index: Index::Joint(j),
                        value,
                        limit_quantity,
                        limit,
                    });
                }
            }
        }
        for j in 0..n_joints {
            let ends = [
                ("start", self.start_velocity[j], self.start_acceleration[j]),
                ("end", self.end_velocity[j], -self.end_acceleration[j]),
            ];
            for (side, velocity, outward_acceleration) in ends {
                let carried = velocity + outward_acceleration * outward_acceleration.abs() / (2.0 * max_jerk[j]);
                if carried.abs() > max_velocity[j] {
                    let index = Index::Joint(j);
                    return Err(HstrajError::Infeasible {
                        quantity: if side == "start" { "start_velocity" } else { "end_velocity" },
                        index,
                        value: Some(velocity),
                        reason: format!(
                            "{side}_velocity{index} = {velocity} with {side}_acceleration{index} = {} reaches a velocity \
                             of {carried} before max_jerk{index} = {} can stop the acceleration, beyond \
                             max_velocity{index} = {}: no motion {} this state stays within the limits",
                            if side == "start" { outward_acceleration } else { -outward_acceleration },
                            max_jerk[j],
                            max_velocity[j],
                            if side == "start" { "from" } else { "to" },
                        ),
                    });
                }
            }
        }
        Ok(())
    }

    /// Checks the states against position limits `[lower, upper]` per joint, with the start
    /// anywhere in `first` and the end anywhere in `last` (`[low, high]` per joint: the
    /// first and last via-points, or their tolerance boxes): no motion stays within a limit
    /// that even the hardest braking from the start state passes from the start position
    /// furthest from that limit (`braking_extreme`), unless the motion could end before it
    /// stops, moving on in that direction (an end velocity that way); the same for the end
    /// state, run backwards.
    pub fn check_positions(
        &self,
        lower: &[f64],
        upper: &[f64],
        first: &[[f64; 2]],
        last: &[[f64; 2]],
        limits: [&[f64]; 2],
    ) -> Result<()> {
        let [max_acceleration, max_jerk] = limits;
        for j in 0..lower.len() {
            let (ac, jc) = (max_acceleration[j], max_jerk[j]);
            // (side, positions, velocity, acceleration, the other end's velocity), the end
            // run backwards in time (velocity turned, acceleration kept).
            let ends = [
                ("start", first[j], self.start_velocity[j], self.start_acceleration[j], self.end_velocity[j]),
                ("end", last[j], -self.end_velocity[j], self.end_acceleration[j], -self.start_velocity[j]),
            ];
            for (side, [low, high], v, a, onwards) in ends {
                for sign in [1.0, -1.0] {
                    let q = if sign > 0.0 { low } else { high };
                    let reach = q + sign * braking_extreme(sign * v, sign * a, ac, jc);
                    let (limit, name) =
                        if sign > 0.0 { (upper[j], "max_position") } else { (lower[j], "min_position") };
                    let beyond = if sign > 0.0 { reach > limit } else { reach < limit };
                    if beyond && sign * onwards <= 0.0 {
                        let index = Index::Joint(j);
                        return Err(HstrajError::Infeasible {
                            quantity: if side == "start" { "start_velocity" } else { "end_velocity" },
                            index,
                            value: Some(if side == "start" { v } else { -v }),
                            reason: format!(
                                "the {side} state{index} (velocity {}, acceleration {a}) at position {q} cannot \
                                 {} within {name}{index} = {limit}: braking as hard as max_acceleration{index} = {ac} \
                                 and max_jerk{index} = {jc} allow, reaches {reach}",
                                if side == "start" { v } else { -v },
                                if side == "start" { "stop" } else { "be reached" },
                            ),
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// Adds the end states' terms to knot-major constants and differences of a spline with
    /// intervals `h` (their rest values in, the values with these states out; `spline`).
    pub fn apply<T: Real>(&self, n_joints: usize, h: &[T], constants: &mut [T], differences: &mut [T]) {
        let nj = n_joints;
        let n = h.len() + 1;
        let (first, last) = (h[0], h[n - 2]);
        let (first_squared, last_squared) = (first * first, last * last);
        for j in 0..nj {
            let (v0, a0) = (self.start_velocity[j], self.start_acceleration[j]);
            let (ve, ae) = (self.end_velocity[j], self.end_acceleration[j]);
            let start = first.scale(v0) + first_squared.scale(a0 / 3.0);
            let end = last.scale(-ve) + last_squared.scale(ae / 3.0);
            constants[nj + j] += start;
            constants[(n - 2) * nj + j] += end;
            differences[j] += start + first_squared.scale(a0 / 6.0);
            differences[nj + j] += -start;
            differences[(n - 3) * nj + j] += end;
            differences[(n - 2) * nj + j] += -(end + last_squared.scale(ae / 6.0));
        }
    }

    /// The end knots' accelerations into knot-major `accelerations` (the spline solve leaves
    /// them zero).
    pub fn set_accelerations<T: Real>(&self, n_joints: usize, accelerations: &mut [T]) {
        let last = accelerations.len() - n_joints;
        for j in 0..n_joints {
            accelerations[j] = T::from(self.start_acceleration[j]);
            accelerations[last + j] = T::from(self.end_acceleration[j]);
        }
    }
}

/// How far forward (in the direction of positive velocity) a motion from velocity `v` and
/// acceleration `a` gets at least, with `|acceleration| <= ac` and `|jerk| <= jc`: the
/// position, relative to the start, where the hardest brake (jerk `-jc` until the
/// acceleration is `-ac`, then `-ac`) brings the velocity back to zero; 0 where the velocity
/// never turns positive. Any admissible motion's acceleration stays at or above the brake's
/// at every time, so its velocity and position do too (`check_positions`).
pub fn braking_extreme(v: f64, a: f64, ac: f64, jc: f64) -> f64 {
    // Jerk -jc from a to -ac takes t1; v(t) = v + a t - jc t^2 / 2 on it.
    let t1 = (a + ac) / jc;
    let peak_velocity = if a > 0.0 { v + a * a / (2.0 * jc) } else { v };
    if peak_velocity <= 0.0 {
        return 0.0;
    }
    let position = |t: f64| v * t + a * t * t / 2.0 - jc * t * t * t / 6.0;
    // The downward zero of v on the first phase: jc t^2 / 2 - a t - v = 0, the larger root.
    let disc = a * a + 2.0 * jc * v;
    let t_zero = (a + disc.max(0.0).sqrt()) / jc;
    if t_zero <= t1 {
        return position(t_zero);
    }
    let v1 = v + a * t1 - jc * t1 * t1 / 2.0;
    position(t1) + v1 * v1 / (2.0 * ac)
}
