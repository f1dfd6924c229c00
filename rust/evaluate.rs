//! Evaluation of a candidate: build every joint's spline for one set of intervals, take its
//! exact peaks, and (for the search) the time scale that makes the shape just feasible.
//!
//! Time scaling (spec): with `h -> s h`, velocity scales by `1/s`, acceleration by `1/s^2`,
//! jerk by `1/s^3`, positions not at all. So the smallest feasible scale of a shape is
//! `max(V/VC, sqrt(A/AC), cbrt(J/JC))` over joints, and the max over joints can be taken
//! before the roots: one `sqrt` and one `cbrt` per candidate, not one per joint.

use crate::harmony::Rank;
use crate::peaks::{joint_position_range, JointPeaks, PeakBuffers};
use crate::problem::{PositionLimits, Problem};
use crate::spline::{gather_joint, knot_positions, SplineSystem};

/// How far past a limit a peak may lie, relative to the limit, and still count as feasible:
/// the exact time scaling lands on an active limit to within a few ulps, on either side.
/// The one tolerance of the package (the binding exports it as `FEASIBILITY_TOLERANCE`).
pub const FEASIBILITY_TOLERANCE: f64 = 1e-9;

/// Peaks of every joint for one set of intervals.
#[derive(Debug, Clone, PartialEq)]
pub struct Peaks {
    pub joints: Vec<JointPeaks>,
    /// `(lowest, highest)` position of each joint over the motion.
    pub position_range: Vec<(f64, f64)>,
}

impl Peaks {
    /// Largest of peak/limit over joints, per quantity: (velocity, acceleration, jerk).
    pub fn limit_ratios(&self, problem: &Problem) -> (f64, f64, f64) {
        let mut r = (0.0f64, 0.0f64, 0.0f64);
        for (j, p) in self.joints.iter().enumerate() {
            r.0 = r.0.max(p.velocity / problem.max_velocity()[j]);
            r.1 = r.1.max(p.acceleration / problem.max_acceleration()[j]);
            r.2 = r.2.max(p.jerk / problem.max_jerk()[j]);
        }
        r
    }

    /// Smallest `s` such that the intervals `s h` respect every kinematic limit.
    pub fn min_feasible_scale(&self, problem: &Problem) -> f64 {
        let (v, a, j) = self.limit_ratios(problem);
        v.max(a.sqrt()).max(j.cbrt())
    }

    /// Largest violation of a position limit, relative to the joint's range (0 if none).
    pub fn position_violation(&self, problem: &Problem) -> f64 {
        let Some(limits) = problem.position_limits() else { return 0.0 };
        self.position_range.iter().enumerate().fold(0.0f64, |worst, (j, &range)| worst.max(overshoot(limits, j, range)))
    }

    /// The violation measure of the package: the largest of peak / limit - 1 over joints and
    /// quantities, and of the position overshoot relative to the joint's range (negative
    /// when every limit holds with room to spare). Needs the position range
    /// (`Evaluator::peaks_with_positions`) when the problem has position limits.
    pub fn max_violation(&self, problem: &Problem) -> f64 {
        let (v, a, j) = self.limit_ratios(problem);
        let kinematic = v.max(a).max(j) - 1.0;
        match problem.position_limits() {
            None => kinematic,
            Some(limits) => self
                .position_range
                .iter()
                .enumerate()
                .fold(kinematic, |worst, (joint, &range)| worst.max(overshoot(limits, joint, range))),
        }
    }

    /// Every limit holds within `FEASIBILITY_TOLERANCE`.
    pub fn feasible(&self, problem: &Problem) -> bool {
        self.max_violation(problem) <= FEASIBILITY_TOLERANCE
    }

    /// The kinematic peaks are finite (NaN reaches the jerk integral).
    pub fn all_finite_kinematics(&self) -> bool {
        self.joints.iter().all(|p| p.jerk_squared_integral.is_finite() && p.velocity.is_finite() && p.jerk.is_finite())
    }

    pub fn all_finite(&self) -> bool {
        self.joints.iter().all(|p| {
            p.velocity.is_finite()
                && p.acceleration.is_finite()
                && p.jerk.is_finite()
                && p.jerk_squared_integral.is_finite()
        }) && self.position_range.iter().all(|r| r.0.is_finite() && r.1.is_finite())
    }
}

/// How far joint j's `(lowest, highest)` position leaves its limits, relative to the joint's
/// range (negative when inside).
#[inline]
fn overshoot(limits: &PositionLimits, j: usize, (low, high): (f64, f64)) -> f64 {
    let range = limits.upper[j] - limits.lower[j];
    ((limits.lower[j] - low) / range).max((high - limits.upper[j]) / range)
}

/// Largest peak-to-limit ratio over joints of velocity (0 when `with_velocity` is false,
/// before the velocity peaks are computed), acceleration and jerk. One pass over the joints
/// (three passes cost more instructions a candidate: BENCHMARKS.md).
#[inline(always)]
fn max_ratios(problem: &Problem, peaks: &PeakBuffers, with_velocity: bool) -> [f64; 3] {
    let mut worst = [0.0f64; 3];
    for (j, inverse) in problem.inverse_limits().iter().enumerate() {
        if with_velocity {
            worst[0] = worst[0].max(peaks.velocity[j] * inverse[0]);
        }
        worst[1] = worst[1].max(peaks.acceleration[j] * inverse[1]);
        worst[2] = worst[2].max(peaks.jerk[j] * inverse[2]);
    }
    worst
}

/// `(D s)^3 = D^3 max(V^3, A^(3/2), J)` for peak-to-limit ratios V, A, J: monotone in the
/// total time `D s` of the scaled shape, without the `cbrt`.
#[inline(always)]
fn cubed_time(duration: f64, velocity: f64, acceleration: f64, jerk: f64) -> f64 {
    duration * duration * duration * (velocity * velocity * velocity).max(acceleration * acceleration.sqrt()).max(jerk)
}

/// A candidate as the search sees it: a shape, scaled to its best feasible duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Score {
    /// Multiply the shape by this to get the intervals.
    pub scale: f64,
    pub total_time: f64,
    /// The objective at the scaled intervals (for minimum time: `N * total_time * k_T`).
    pub objective: f64,
    /// Position-limit violation of the shape (0 when feasible); not fixable by scaling.
    pub violation: f64,
}

impl Score {
    pub const WORST: Score =
        Score { scale: f64::INFINITY, total_time: f64::INFINITY, objective: f64::INFINITY, violation: f64::INFINITY };

    /// `rank_key` of this score.
    pub fn rank_key(&self) -> (f64, f64) {
        rank_key(self.violation, self.objective)
    }
}

/// The order of finished candidates (local solvers' end points, portfolios, the best of
/// runs), smaller first, the one rule of the package: the violation beyond
/// `FEASIBILITY_TOLERANCE` (every feasible point equal on it), then the objective. So of two
/// motions outside a limit the one nearer to feasible wins, not the shorter (Deb's rules, as
/// the search's `Rank` orders candidates; the search compares raw violations, which its
/// time scaling makes exactly 0 for the kinematic limits).
pub fn rank_key(violation: f64, objective: f64) -> (f64, f64) {
    (if violation > FEASIBILITY_TOLERANCE { violation } else { 0.0 }, objective)
}

/// The knot constants and differences of a candidate at intervals `h`: the problem's own
/// when `free` is empty (the paper's spline, or the default free positions) and the motion
/// starts and ends at rest, else filled into the buffers (`Problem::fill_knots`).
#[inline]
fn select_knots<'a>(
    problem: &'a Problem,
    free: &[f64],
    h: &[f64],
    constants: &'a mut [f64],
    differences: &'a mut [f64],
) -> (&'a [f64], &'a [f64]) {
    if free.is_empty() && problem.end_states().is_none() {
        problem.knots()
    } else {
        problem.fill_knots(free, h, constants, differences);
        (constants, differences)
    }
}

/// Reusable buffers for evaluating candidates of one problem. Allocates once, in `new`.
///
/// Every method takes the candidate's free positions `free` (`(n_free, N)` knot-major, see
/// `Problem::fill_knots`); pass `&[]` for the paper's spline (or the default positions).
#[derive(Debug, Clone)]
pub struct Evaluator {
    system: SplineSystem,
    /// Knot constants and differences of the last candidate with free positions.
    constants: Vec<f64>,
    differences: Vec<f64>,
    /// Knot-major, `n_knots * N`.
    positions: Vec<f64>,
    accelerations: Vec<f64>,
    buffers: PeakBuffers,
    /// One joint's knots, for the position range.
    joint_positions: Vec<f64>,
    joint_accelerations: Vec<f64>,
    /// A shape times a trial scale (end states: `scale_numerically`).
    scaled: Vec<f64>,
    peaks: Peaks,
}

impl Evaluator {
    pub fn new(problem: &Problem) -> Evaluator {
        let (n, nj) = (problem.n_knots(), problem.n_joints());
        let own_knots = problem.n_positions() > 0 || problem.end_states().is_some();
        Evaluator {
            system: SplineSystem::new(n),
            constants: vec![0.0; if own_knots { n * nj } else { 0 }],
            differences: vec![0.0; if own_knots { (n - 1) * nj } else { 0 }],
            positions: vec![0.0; n * problem.n_joints()],
            accelerations: vec![0.0; n * problem.n_joints()],
            buffers: PeakBuffers::new(problem.n_joints()),
            joint_positions: vec![0.0; n],
            joint_accelerations: vec![0.0; n],
            scaled: vec![0.0; if problem.end_states().is_some() { n - 1 } else { 0 }],
            peaks: Peaks {
                joints: vec![JointPeaks::default(); problem.n_joints()],
                position_range: vec![(0.0, 0.0); problem.n_joints()],
            },
        }
    }

    /// Exact peaks of every joint at intervals `h` (assumed validated). The position range
    /// is computed only when the problem has position limits.
    pub fn peaks(&mut self, problem: &Problem, h: &[f64], free: &[f64]) -> &Peaks {
        self.fill(problem, h, free, problem.position_limits().is_some())
    }

    /// Same as `peaks`, but always computes the position range (for reporting).
    pub fn peaks_with_positions(&mut self, problem: &Problem, h: &[f64], free: &[f64]) -> &Peaks {
        self.fill(problem, h, free, true)
    }

    fn fill(&mut self, problem: &Problem, h: &[f64], free: &[f64], with_positions: bool) -> &Peaks {
        self.solve(problem, h, free);
        for j in 0..problem.n_joints() {
            self.peaks.joints[j] = self.buffers.joint(j);
            self.peaks.position_range[j] =
                if with_positions { self.position_range(problem, j, h) } else { (f64::NAN, f64::NAN) };
        }
        &self.peaks
    }

    /// Splines of every joint and their peaks, into the buffers.
    #[inline]
    fn solve(&mut self, problem: &Problem, h: &[f64], free: &[f64]) {
        self.system.factor(h);
        let knots = select_knots(problem, free, h, &mut self.constants, &mut self.differences);
        // `Problem::solve_spline` written out: through it a candidate took 5% longer (criterion
        // side by side, 216 against 204 ns; BENCHMARKS.md, "Motions in motion").
        self.system.solve(problem.n_joints(), knots, h, &mut self.positions, &mut self.accelerations);
        if let Some(ends) = problem.end_states() {
            ends.set_accelerations(problem.n_joints(), &mut self.accelerations);
        }
        self.buffers.compute(h, self.system.inverse_intervals(), &self.positions, &self.accelerations);
    }

    fn position_range(&mut self, problem: &Problem, joint: usize, h: &[f64]) -> (f64, f64) {
        gather_joint(&self.positions, problem.n_joints(), joint, &mut self.joint_positions);
        gather_joint(&self.accelerations, problem.n_joints(), joint, &mut self.joint_accelerations);
        joint_position_range(h, &self.joint_positions, &self.joint_accelerations)
    }

    /// Ratios of the peaks to the limits (max over joints) and the other sums a score needs.
    #[inline]
    fn summary(&mut self, problem: &Problem, shape: &[f64], free: &[f64]) -> Summary {
        self.solve(problem, shape, free);
        let nj = problem.n_joints();
        let [velocity, acceleration, jerk] = max_ratios(problem, &self.buffers, true);
        let mut out = Summary {
            velocity,
            acceleration,
            jerk,
            jerk_squared_integral: self.buffers.jerk_squared_integral[..nj].iter().sum(),
            violation: 0.0,
            duration: shape.iter().sum(),
        };
        if let Some(limits) = problem.position_limits() {
            for j in 0..nj {
                let range = self.position_range(problem, j, shape);
                out.violation = out.violation.max(overshoot(limits, j, range));
            }
        }
        out
    }

    /// The shape `d` scaled to its best feasible duration, and its objective.
    pub fn score(&mut self, problem: &Problem, shape: &[f64], free: &[f64]) -> Score {
        if problem.end_states().is_some() {
            return self.scale_numerically(problem, shape, free);
        }
        let summary = self.summary(problem, shape, free);
        let scale = summary.velocity.max(summary.acceleration.sqrt()).max(summary.jerk.cbrt());
        let objective = problem.objective();
        let n = problem.n_joints() as f64;
        let (scale, value) = if objective.is_minimum_time() {
            (scale, objective.time_weight * n * summary.duration * scale)
        } else {
            // F(s) = A s + B s^-5: minimum at s0 = (5B/A)^(1/6), bounded below by the
            // feasibility scale.
            let a = objective.time_weight * n * summary.duration;
            let b = objective.jerk_weight * summary.jerk_squared_integral;
            let best = scale.max((5.0 * b / a).powf(1.0 / 6.0));
            (best, a * best + b * best.powi(-5))
        };
        let total_time = summary.duration * scale;
        // Scale 0 only from underflow (some joint moves): as unusable as an overflow.
        if total_time.is_finite() && scale > 0.0 && value.is_finite() && summary.is_finite() {
            Score { scale, total_time, objective: value, violation: summary.violation }
        } else {
            Score::WORST
        }
    }

    /// The largest peak-to-limit ratio (over joints, velocity, acceleration and jerk) of
    /// the shape times `scale`, with the spline left in the buffers; NaN counts as infinite.
    fn kinematic_ratio(&mut self, problem: &Problem, shape: &[f64], free: &[f64], scale: f64) -> f64 {
        let mut scaled = std::mem::take(&mut self.scaled);
        for (out, &d) in scaled.iter_mut().zip(shape) {
            *out = d * scale;
        }
        self.solve(problem, &scaled, free);
        self.scaled = scaled;
        let [velocity, acceleration, jerk] = max_ratios(problem, &self.buffers, true);
        let ratio = velocity.max(acceleration).max(jerk);
        if ratio.is_nan() {
            f64::INFINITY
        } else {
            ratio
        }
    }

    /// `score` for a motion with given end states, where time scaling does not hold (`ends`):
    /// the smallest scale at which the shape keeps every kinematic limit, found by bracketing
    /// and regula falsi (Illinois) in the logarithm of the scale. The bracket starts from the
    /// scale time scaling would give (`max(V, sqrt A, cbrt J)` of the shape itself) and
    /// steps down or up by constant factors; of the scales at which the shape is feasible
    /// it finds the lower end of the range that the steps reached first (the feasible scales
    /// of a moving end need not be one range: too long a first interval carries the start
    /// velocity too far). With a jerk weight, the feasible scale that is best on the
    /// objective among it and its multiples by 1.1 while they improve. Position limits are
    /// checked at that scale (positions move with it here).
    fn scale_numerically(&mut self, problem: &Problem, shape: &[f64], free: &[f64]) -> Score {
        const STEPS: usize = 80;
        // The guess needs the ratios alone (not `summary`, whose position range at the
        // unscaled shape this score does not use: positions move with the scale here).
        self.solve(problem, shape, free);
        let [velocity, acceleration, jerk] = max_ratios(problem, &self.buffers, true);
        let guess = velocity.max(acceleration.sqrt()).max(jerk.cbrt());
        let duration: f64 = shape.iter().sum();
        if !(guess.is_finite() && guess > 0.0) {
            return Score::WORST;
        }
        let excess =
            |evaluator: &mut Evaluator, scale: f64| evaluator.kinematic_ratio(problem, shape, free, scale) - 1.0;
        // (log scale, excess) at an infeasible and at a feasible end of the bracket.
        let mut scale = guess;
        let mut value = excess(self, scale);
        let (mut infeasible, mut feasible);
        // The scale itself beside its logarithm: `exp(ln(s))` can miss `s` by an ulp, and
        // with it the limit it lands on.
        let mut feasible_scale = scale;
        if value <= 0.0 {
            feasible = (scale.ln(), value);
            infeasible = feasible;
            for _ in 0..STEPS {
                scale *= 0.7;
                value = excess(self, scale);
                if value > 0.0 {
                    infeasible = (scale.ln(), value);
                    break;
                }
                (feasible, feasible_scale) = ((scale.ln(), value), scale);
            }
        } else {
            infeasible = (scale.ln(), value);
            feasible = infeasible;
            for _ in 0..STEPS {
                scale *= 1.5;
                value = excess(self, scale);
                if value <= 0.0 {
                    (feasible, feasible_scale) = ((scale.ln(), value), scale);
                    break;
                }
                infeasible = (scale.ln(), value);
            }
            if feasible.1 > 0.0 || !value.is_finite() {
                return Score::WORST;
            }
        }
        if infeasible.1 > 0.0 {
            // (An infinite excess makes the secant the feasible end: the middle is taken then.)
            // Illinois: the end kept twice in a row has its value halved.
            let mut kept = 0i8;
            for _ in 0..STEPS {
                if feasible.1 > -1e-12 || feasible.0 - infeasible.0 < 1e-13 {
                    break;
                }
                let secant = feasible.0 - feasible.1 * (feasible.0 - infeasible.0) / (feasible.1 - infeasible.1);
                let middle = 0.5 * (feasible.0 + infeasible.0);
                let u =
                    if secant.is_finite() && secant > infeasible.0 && secant < feasible.0 { secant } else { middle };
                let trial = u.exp();
                let v = excess(self, trial);
                if v <= 0.0 {
                    (feasible, feasible_scale) = ((u, v), trial);
                    infeasible.1 *= if kept == 1 { 0.5 } else { 1.0 };
                    kept = 1;
                } else {
                    infeasible = (u, v);
                    feasible.1 *= if kept == -1 { 0.5 } else { 1.0 };
                    kept = -1;
                }
            }
        }
        // At `feasible_scale` every kinematic limit holds (its excess was evaluated there):
        // for minimum time the objective needs no other spline, only position limits do.
        let mut scale = feasible_scale;
        let objective = problem.objective();
        let minimum_time = objective.is_minimum_time();
        let mut value = if minimum_time {
            objective.time_weight * problem.n_joints() as f64 * duration * scale
        } else {
            self.objective_at_scale(problem, shape, free, scale)
        };
        if !minimum_time {
            for _ in 0..STEPS {
                let longer = scale * 1.1;
                let longer_value = self.objective_at_scale(problem, shape, free, longer);
                // (`>=` would keep a NaN going.)
                if longer_value.partial_cmp(&value) != Some(std::cmp::Ordering::Less) {
                    break;
                }
                (scale, value) = (longer, longer_value);
            }
        }
        let mut violation = 0.0f64;
        if let Some(limits) = problem.position_limits() {
            // The spline at the scale taken, for its positions.
            self.kinematic_ratio(problem, shape, free, scale);
            let scaled = std::mem::take(&mut self.scaled);
            for j in 0..problem.n_joints() {
                let range = self.position_range(problem, j, &scaled);
                violation = violation.max(overshoot(limits, j, range));
            }
            self.scaled = scaled;
        }
        let total_time = duration * scale;
        if total_time.is_finite() && value.is_finite() && violation.is_finite() {
            Score { scale, total_time, objective: value, violation }
        } else {
            Score::WORST
        }
    }

    /// The objective at the shape times `scale` (`objective_at`), the spline in the buffers;
    /// infinite where a kinematic limit does not hold there.
    fn objective_at_scale(&mut self, problem: &Problem, shape: &[f64], free: &[f64], scale: f64) -> f64 {
        let o = problem.objective();
        let ratio = self.kinematic_ratio(problem, shape, free, scale);
        let jerk: f64 = self.buffers.jerk_squared_integral[..problem.n_joints()].iter().sum();
        let time = o.time_weight * problem.n_joints() as f64 * self.scaled.iter().sum::<f64>();
        if ratio <= 1.0 {
            time + o.jerk_weight * jerk
        } else {
            f64::INFINITY
        }
    }

    /// The decision vector `z = [h; free]` made exactly feasible for the kinematic limits,
    /// as every local solver's end point is (they end within their tolerance of a limit, on
    /// either side): each interval raised to `floor`, then all scaled by their best scale
    /// (`score`; positions do not scale). With the score there. `None` where that scale is
    /// not finite (a solver that diverged).
    pub fn rescale_to_limits(&mut self, problem: &Problem, z: &[f64], floor: f64) -> Option<(Vec<f64>, Score)> {
        let n = problem.n_intervals();
        let mut out = z.to_vec();
        problem.clamp_positions(&mut out[n..]);
        for h in &mut out[..n] {
            // Not `max`: a NaN interval stays NaN (and the scale with it), where `max` made it
            // the floor.
            if *h < floor {
                *h = floor;
            }
        }
        let scale = self.score(problem, &out[..n], &out[n..]).scale;
        if !scale.is_finite() {
            return None;
        }
        for h in &mut out[..n] {
            *h *= scale;
        }
        let score = self.score(problem, &out[..n], &out[n..]);
        Some((out, score))
    }

    /// `Some(rank)` when the shape ranks better than `cutoff` (the worst member of the
    /// search's memory), `None` otherwise. For minimum time without position limits the
    /// acceleration and jerk peaks, which cost a fraction of the velocity peaks, bound the
    /// key from below, so most losing candidates are turned away before their velocities
    /// are computed.
    #[inline]
    pub fn rank_if_better(&mut self, problem: &Problem, shape: &[f64], free: &[f64], cutoff: &Rank) -> Option<Rank> {
        if !problem.objective().is_minimum_time()
            || problem.position_limits().is_some()
            || problem.end_states().is_some()
            || cutoff.violation != 0.0
        {
            let rank = self.rank(problem, shape, free);
            return rank.better_than(cutoff).then_some(rank);
        }
        self.system.factor(shape);
        let (constants, differences) = select_knots(problem, free, shape, &mut self.constants, &mut self.differences);
        self.system.solve_accelerations(problem.n_joints(), differences, &mut self.accelerations);
        let inv_h = self.system.inverse_intervals();
        self.buffers.compute_acceleration_and_jerk(shape, inv_h, &self.accelerations);
        let [_, acceleration, jerk] = max_ratios(problem, &self.buffers, false);
        let duration: f64 = shape.iter().sum();
        // The key with velocity left out bounds it from below.
        if cubed_time(duration, 0.0, acceleration, jerk) >= cutoff.key {
            return None;
        }
        knot_positions(problem.n_joints(), constants, shape, &self.accelerations, &mut self.positions);
        self.buffers.compute_velocity(shape, inv_h, &self.positions, &self.accelerations);
        let velocity = max_ratios(problem, &self.buffers, true)[0];
        let jerk_squared_integral: f64 = self.buffers.jerk_squared_integral[..problem.n_joints()].iter().sum();
        let key = cubed_time(duration, velocity, acceleration, jerk);
        let rank = if key.is_finite() && key > 0.0 && jerk_squared_integral.is_finite() {
            Rank { key, violation: 0.0 }
        } else {
            Rank::WORST
        };
        rank.better_than(cutoff).then_some(rank)
    }

    /// A key that orders shapes as `score` does, for the search's inner loop. For minimum
    /// time it is `cubed_time`, which spares the `cbrt` (a software routine, a large share of
    /// a candidate's time).
    #[inline]
    pub fn rank(&mut self, problem: &Problem, shape: &[f64], free: &[f64]) -> Rank {
        if !problem.objective().is_minimum_time() || problem.end_states().is_some() {
            let s = self.score(problem, shape, free);
            return Rank { key: s.objective, violation: s.violation };
        }
        let summary = self.summary(problem, shape, free);
        let key = cubed_time(summary.duration, summary.velocity, summary.acceleration, summary.jerk);
        if key.is_finite() && key > 0.0 && summary.is_finite() {
            Rank { key, violation: summary.violation }
        } else {
            Rank::WORST
        }
    }
}

/// Peak-to-limit ratios (max over joints) of a shape, and what else a score is made of.
#[derive(Debug, Clone, Copy)]
struct Summary {
    velocity: f64,
    acceleration: f64,
    jerk: f64,
    jerk_squared_integral: f64,
    violation: f64,
    duration: f64,
}

impl Summary {
    /// A NaN anywhere in a spline reaches its jerk integral (see `PeakBuffers::compute`).
    fn is_finite(&self) -> bool {
        self.jerk_squared_integral.is_finite() && self.violation.is_finite()
    }
}

/// The objective at given intervals (not rescaled): `k_T N sum(h) + k_J sum_j int jerk^2`.
pub fn objective_at(problem: &Problem, peaks: &Peaks, h: &[f64]) -> f64 {
    let o = problem.objective();
    let jerk: f64 = peaks.joints.iter().map(|p| p.jerk_squared_integral).sum();
    o.time_weight * problem.n_joints() as f64 * h.iter().sum::<f64>() + o.jerk_weight * jerk
}
