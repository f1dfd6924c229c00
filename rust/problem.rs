//! The planning problem: via-points, kinematic limits, optional position limits, and the
//! objective weights. A `Problem` is validated once, at construction, so that everything
//! downstream (spline, peaks, search) can assume finite, positive, well-shaped data.

use crate::ends::EndStates;
use crate::error::{check_finite, check_positive, HstrajError, Index, Result};
use crate::peaks::{joint_position_range, PeakBuffers};
use crate::real::Real;
use crate::spline::{gather_joint, knot_differences, SplineSystem};

/// Weights of the time-jerk objective of Gasparetto & Zanotto:
/// `F = time_weight * N * sum(h) + jerk_weight * sum_j integral(jerk_j^2)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Objective {
    pub time_weight: f64,
    pub jerk_weight: f64,
}

impl Default for Objective {
    /// Minimum time (`k_T = 1, k_J = 0`), the paper's setting.
    fn default() -> Self {
        Objective { time_weight: 1.0, jerk_weight: 0.0 }
    }
}

impl Objective {
    pub fn is_minimum_time(&self) -> bool {
        self.jerk_weight == 0.0
    }
}

/// Position limits per joint, `lower[j] < upper[j]`.
#[derive(Debug, Clone, PartialEq)]
pub struct PositionLimits {
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
}

/// What a knot of the spline carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KnotKind {
    /// Via-point k, given.
    Via(usize),
    /// One of the two knots next to the ends, its position solved from the end conditions.
    Extra,
    /// Free knot f: its position (per joint) is a decision variable.
    Free(usize),
}

/// Most free knots one via-interval takes (beyond it the problem is a mistake, not a plan).
pub const MAX_FREE_KNOTS_PER_INTERVAL: usize = 1000;
/// `MAX_FREE_KNOTS_PER_INTERVAL` as the range errors state it.
pub const FREE_KNOTS_RANGE: &str = "[0, 1000]";

#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    n_joints: usize,
    n_points: usize,
    /// Joint-major: `waypoints[j * n_points + k]` is via-point k of joint j, so that the
    /// spline of one joint reads contiguous memory.
    waypoints: Vec<f64>,
    max_velocity: Vec<f64>,
    max_acceleration: Vec<f64>,
    max_jerk: Vec<f64>,
    /// Free knots in each interval between consecutive via-points (`n_points - 1` counts).
    free_knots: Vec<usize>,
    /// Every knot in time order: via-points, the two extra knots, free knots.
    knot_kinds: Vec<KnotKind>,
    /// Knot index of each free knot.
    free_knot_indices: Vec<usize>,
    /// Knot index of each via-point.
    via_knots: Vec<usize>,
    /// How far each via-point's position may be from the given one, row-major `(m, N)`
    /// (`with_via_tolerance`); `None` for exact passage (the paper's), which keeps its
    /// arithmetic bit for bit.
    via_tolerance: Option<Vec<f64>>,
    /// The entries `point * N + joint` with a tolerance: each one's position is a decision
    /// variable, after the free positions.
    tolerant: Vec<usize>,
    /// Knot-major constant parts of the knot positions, `c[k * N + j]` (see `spline`), and
    /// their differences `c[k+1] - c[k]`: the right-hand side of the spline system is made of
    /// these, and they do not depend on the intervals. With free knots these hold the
    /// default free positions (`default_free_positions`); candidates bring their own.
    knot_constants: Vec<f64>,
    knot_differences: Vec<f64>,
    /// `1 / limit` per joint, so the search multiplies instead of dividing.
    inverse_limits: Vec<[f64; 3]>,
    position_limits: Option<PositionLimits>,
    /// Given end velocities and accelerations; `None` at rest (the paper's motion), which
    /// keeps its arithmetic bit for bit.
    end_states: Option<EndStates>,
    objective: Objective,
}

impl Problem {
    /// `waypoints_rows` is row-major `(n_points, n_joints)`: row k is via-point k (numpy's
    /// and toppra's order). Limits have one entry per joint.
    pub fn new(
        waypoints_rows: &[f64],
        n_joints: usize,
        max_velocity: &[f64],
        max_acceleration: &[f64],
        max_jerk: &[f64],
    ) -> Result<Problem> {
        if n_joints == 0 {
            return Err(HstrajError::TooFew { quantity: "waypoints", what: "joints (columns)", minimum: 1, got: 0 });
        }
        if waypoints_rows.len() % n_joints != 0 {
            return Err(HstrajError::WrongLength {
                quantity: "waypoints",
                expected: (waypoints_rows.len() / n_joints + 1) * n_joints,
                hint: " (a multiple of the number of joints)",
                got: waypoints_rows.len(),
            });
        }
        let n_points = waypoints_rows.len() / n_joints;
        if n_points < 2 {
            return Err(HstrajError::TooFew {
                quantity: "waypoints",
                what: "via-points (rows)",
                minimum: 2,
                got: n_points,
            });
        }
        for (quantity, limits) in
            [("max_velocity", max_velocity), ("max_acceleration", max_acceleration), ("max_jerk", max_jerk)]
        {
            if limits.len() != n_joints {
                return Err(HstrajError::WrongLength {
                    quantity,
                    expected: n_joints,
                    hint: " (one per joint)",
                    got: limits.len(),
                });
            }
            for (j, &v) in limits.iter().enumerate() {
                check_positive(quantity, Index::Joint(j), v)?;
            }
        }
        let mut waypoints = vec![0.0; n_points * n_joints];
        for k in 0..n_points {
            for j in 0..n_joints {
                let v = waypoints_rows[k * n_joints + j];
                check_finite("waypoints", Index::PointJoint { point: k, joint: j }, v)?;
                waypoints[j * n_points + k] = v;
            }
        }
        // A joint whose via-points differ by less than this moves in numbers below f64's normal
        // range, which carry fewer digits (down to one at 5e-324): its spline's positions are
        // rounded to multiples of 5e-324, and a motion it times broke its jerk limit by 12%.
        let smallest_span = f64::MIN_POSITIVE / f64::EPSILON;
        let mut moves = false;
        for j in 0..n_joints {
            let w = &waypoints[j * n_points..(j + 1) * n_points];
            let (low, high) = w.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &q| (l.min(q), h.max(q)));
            moves |= high > low;
            if high > low && high - low < smallest_span {
                return Err(HstrajError::Overflow(format!(
                    "the via-points of joint {j} span only {:e}, too little for f64's precision (at least {smallest_span:e})",
                    high - low
                )));
            }
        }
        if !moves {
            return Err(HstrajError::Infeasible {
                quantity: "waypoints",
                index: Index::None,
                value: None,
                reason: "waypoints: no joint moves (every via-point is the same), so there is no motion to time".into(),
            });
        }
        let mut problem = Problem {
            free_knots: vec![0; n_points - 1],
            knot_kinds: Vec::new(),
            free_knot_indices: Vec::new(),
            via_knots: Vec::new(),
            via_tolerance: None,
            tolerant: Vec::new(),
            knot_constants: Vec::new(),
            knot_differences: Vec::new(),
            n_joints,
            n_points,
            waypoints,
            max_velocity: max_velocity.to_vec(),
            max_acceleration: max_acceleration.to_vec(),
            max_jerk: max_jerk.to_vec(),
            inverse_limits: (0..n_joints)
                .map(|j| [1.0 / max_velocity[j], 1.0 / max_acceleration[j], 1.0 / max_jerk[j]])
                .collect(),
            position_limits: None,
            end_states: None,
            objective: Objective::default(),
        };
        problem.lay_out_knots();
        problem.check_arithmetic()?;
        Ok(problem)
    }

    /// What the core keeps per knot and joint, over the problem and one evaluator (the knot
    /// tables, the spline system's bands, the peaks' scratch), for the memory check of
    /// `with_free_knots`: an upper estimate, not a measurement to the byte.
    const KNOT_VALUE_BYTES: f64 = 8.0 * 16.0;

    /// Adds `counts[i]` free knots between via-points i and i + 1 (`n_points - 1` counts;
    /// all zero is the paper's spline). The free knots' positions become decision variables.
    pub fn with_free_knots(mut self, counts: &[usize]) -> Result<Problem> {
        if counts.len() != self.n_points - 1 {
            return Err(HstrajError::WrongLength {
                quantity: "free_knots",
                expected: self.n_points - 1,
                hint: " (one count per interval between consecutive via-points)",
                got: counts.len(),
            });
        }
        for (i, &e) in counts.iter().enumerate() {
            if e > MAX_FREE_KNOTS_PER_INTERVAL {
                return Err(HstrajError::OutOfRange {
                    quantity: "free_knots",
                    index: Index::Entry(i),
                    range: FREE_KNOTS_RANGE,
                    value: e as f64,
                });
            }
        }
        // The knots' tables (positions, constants, differences, the spline's bands) grow with
        // the knots times the joints: checked before they are laid out, so that a count given
        // by mistake raises instead of exhausting memory.
        let knots = (self.n_points + 2 + counts.iter().sum::<usize>()) as f64;
        let total = counts.iter().sum::<usize>() as f64;
        crate::error::Request {
            quantity: "free_knots",
            value: total,
            count: knots * self.n_joints as f64,
            what: "knot values",
            item_bytes: Self::KNOT_VALUE_BYTES,
            hint: "use fewer free knots",
        }
        .check()?;
        self.free_knots = counts.to_vec();
        self.lay_out_knots();
        self.check_arithmetic()?;
        Ok(self)
    }

    /// Knot kinds in time order, `via_1, X, F.., via_2, F.., ..., F.., X, via_m`, and the
    /// constants with the default free positions.
    fn lay_out_knots(&mut self) {
        let m = self.n_points;
        let mut kinds = vec![KnotKind::Via(0), KnotKind::Extra];
        let mut free = 0;
        for (interval, &count) in self.free_knots.iter().enumerate() {
            for _ in 0..count {
                kinds.push(KnotKind::Free(free));
                free += 1;
            }
            if interval + 2 < m {
                kinds.push(KnotKind::Via(interval + 1));
            }
        }
        kinds.extend([KnotKind::Extra, KnotKind::Via(m - 1)]);
        self.free_knot_indices =
            kinds.iter().enumerate().filter_map(|(k, kind)| matches!(kind, KnotKind::Free(_)).then_some(k)).collect();
        self.via_knots =
            kinds.iter().enumerate().filter_map(|(k, kind)| matches!(kind, KnotKind::Via(_)).then_some(k)).collect();
        self.knot_kinds = kinds;
        let nj = self.n_joints;
        let n = self.knot_kinds.len();
        let mut constants = vec![0.0; n * nj];
        let defaults = self.default_free_positions();
        for (k, kind) in self.knot_kinds.iter().enumerate() {
            for j in 0..nj {
                constants[k * nj + j] = match *kind {
                    KnotKind::Via(p) => self.waypoints[j * m + p],
                    KnotKind::Extra if k == 1 => self.waypoints[j * m],
                    KnotKind::Extra => self.waypoints[j * m + m - 1],
                    KnotKind::Free(f) => defaults[f * nj + j],
                };
            }
        }
        let mut differences = vec![0.0; (n - 1) * nj];
        knot_differences(nj, &constants, &mut differences);
        self.knot_constants = constants;
        self.knot_differences = differences;
    }

    /// Free positions on the straight line between the via-points around them, equally
    /// spaced: `(n_free, N)` knot-major. A neutral start, inside any position limits.
    pub fn default_free_positions(&self) -> Vec<f64> {
        let (m, nj) = (self.n_points, self.n_joints);
        let mut out = Vec::with_capacity(self.n_free() * nj);
        for (interval, &count) in self.free_knots.iter().enumerate() {
            for f in 0..count {
                let fraction = (f + 1) as f64 / (count + 1) as f64;
                for j in 0..nj {
                    let (a, b) = (self.waypoints[j * m + interval], self.waypoints[j * m + interval + 1]);
                    out.push(a + (b - a) * fraction);
                }
            }
        }
        out
    }

    /// Knot-major constants and differences of a candidate with intervals `h` and
    /// positions `free` (the decision vector after the intervals, `n_positions` long: the
    /// free positions `(n_free, N)` knot-major, then the tolerant via-points' positions;
    /// empty for the defaults) into `constants` and `differences` (`n_knots * N` and one row
    /// less), the end states' terms included (`ends`). Generic so that dual numbers carry
    /// derivatives along the intervals and the positions. A problem at rest without free
    /// knots or tolerances needs none of this: its constants are `knots()`.
    pub fn fill_knots<T: Real>(&self, free: &[T], h: &[T], constants: &mut [T], differences: &mut [T]) {
        let nj = self.n_joints;
        for (c, &value) in constants.iter_mut().zip(&self.knot_constants) {
            *c = T::from(value);
        }
        if !free.is_empty() {
            for (f, &k) in self.free_knot_indices.iter().enumerate() {
                constants[k * nj..(k + 1) * nj].copy_from_slice(&free[f * nj..(f + 1) * nj]);
            }
            let vias = &free[self.free_knot_indices.len() * nj..];
            let last = self.knot_kinds.len() - 1;
            for (&entry, &q) in self.tolerant.iter().zip(vias) {
                let (k, j) = (self.via_knots[entry / nj], entry % nj);
                constants[k * nj + j] = q;
                // An extra knot's constant is its end's position (`lay_out_knots`).
                if k == 0 {
                    constants[nj + j] = q;
                } else if k == last {
                    constants[(last - 1) * nj + j] = q;
                }
            }
        }
        knot_differences(nj, constants, differences);
        if let Some(ends) = &self.end_states {
            ends.apply(nj, h, constants, differences);
        }
    }

    /// Every joint's spline at intervals `h` from its knot constants (`fill_knots`, or
    /// `knots()` at rest): `system.solve`, and the end knots' accelerations of the end
    /// states. `system` must be factorised at `h`.
    #[inline]
    pub fn solve_spline<T: Real>(
        &self,
        system: &SplineSystem<T>,
        knots: (&[T], &[T]),
        h: &[T],
        positions: &mut [T],
        accelerations: &mut [T],
    ) {
        system.solve(self.n_joints, knots, h, positions, accelerations);
        if let Some(ends) = &self.end_states {
            ends.set_accelerations(self.n_joints, accelerations);
        }
    }

    /// Sets the velocity and acceleration of every joint at the start and at the end (one
    /// per joint each; the default is rest). Each must lie within its joint's limit
    /// (`AboveLimit`), and a jerk-limited motion must be able to keep the velocity within
    /// its limit from the start state and into the end state (`Infeasible`; `EndStates::check`).
    /// All zero is the problem at rest, the same bits as without.
    pub fn with_end_states(mut self, states: EndStates) -> Result<Problem> {
        states.check(&self.max_velocity, &self.max_acceleration, &self.max_jerk)?;
        self.end_states = if states.is_rest() { None } else { Some(states) };
        self.check_end_positions()?;
        self.check_arithmetic()?;
        Ok(self)
    }

    /// With both end states and position limits, `EndStates::check_positions`, the ends'
    /// positions anywhere in their tolerance boxes (cut to the limits).
    fn check_end_positions(&self) -> Result<()> {
        let (Some(ends), Some(limits)) = (&self.end_states, &self.position_limits) else { return Ok(()) };
        let (m, nj) = (self.n_points, self.n_joints);
        let range = |point: usize, j: usize| {
            let q = self.waypoints[j * m + point];
            let t = self.via_tolerance.as_ref().map_or(0.0, |t| t[point * nj + j]);
            [(q - t).max(limits.lower[j]), (q + t).min(limits.upper[j])]
        };
        let first: Vec<[f64; 2]> = (0..nj).map(|j| range(0, j)).collect();
        let last: Vec<[f64; 2]> = (0..nj).map(|j| range(m - 1, j)).collect();
        ends.check_positions(&limits.lower, &limits.upper, &first, &last, [&self.max_acceleration, &self.max_jerk])
    }

    /// The given end states; `None` at rest.
    #[inline]
    pub fn end_states(&self) -> Option<&EndStates> {
        self.end_states.as_ref()
    }

    /// Lets the motion pass via-point k of joint j anywhere within `tolerance[k * N + j]` of
    /// it (row-major `(m, N)`, each finite and `>= 0`): the position there becomes a decision
    /// variable bounded by that box (and by the position limits), after the free positions.
    /// Time scaling still holds (positions do not scale). All zero is exact passage, the
    /// same bits as without.
    pub fn with_via_tolerance(mut self, tolerance: &[f64]) -> Result<Problem> {
        let (m, nj) = (self.n_points, self.n_joints);
        if tolerance.len() != m * nj {
            return Err(HstrajError::WrongLength {
                quantity: "via_tolerance",
                expected: m * nj,
                hint: " (one per via-point and joint)",
                got: tolerance.len(),
            });
        }
        for (i, &t) in tolerance.iter().enumerate() {
            let index = Index::PointJoint { point: i / nj, joint: i % nj };
            check_finite("via_tolerance", index, t)?;
            if t < 0.0 {
                return Err(HstrajError::OutOfRange { quantity: "via_tolerance", index, range: "[0, inf)", value: t });
            }
        }
        self.tolerant = (0..m * nj).filter(|&i| tolerance[i] > 0.0).collect();
        self.via_tolerance = (!self.tolerant.is_empty()).then(|| tolerance.to_vec());
        self.check_end_positions()?;
        Ok(self)
    }

    /// The via-points' tolerances, row-major `(m, N)`; `None` for exact passage.
    pub fn via_tolerance(&self) -> Option<&[f64]> {
        self.via_tolerance.as_deref()
    }

    /// The entries `point * N + joint` whose position is a decision variable, in the order
    /// of the decision vector.
    pub fn tolerant_entries(&self) -> &[usize] {
        &self.tolerant
    }

    /// Knot index of each via-point.
    pub fn via_knots(&self) -> &[usize] {
        &self.via_knots
    }

    /// The bounds of the positions in the decision vector (`n_positions` each): a free
    /// position within the position limits (unbounded without), a tolerant via-point's
    /// within its box cut to them.
    pub fn position_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let nj = self.n_joints;
        let limit = |j: usize| match &self.position_limits {
            Some(limits) => (limits.lower[j], limits.upper[j]),
            None => (f64::NEG_INFINITY, f64::INFINITY),
        };
        let mut bounds: Vec<(f64, f64)> = (0..self.n_free() * nj).map(|i| limit(i % nj)).collect();
        if let Some(tolerance) = &self.via_tolerance {
            for &entry in &self.tolerant {
                let (low, high) = limit(entry % nj);
                let centre = self.waypoints[(entry % nj) * self.n_points + entry / nj];
                bounds.push(((centre - tolerance[entry]).max(low), (centre + tolerance[entry]).min(high)));
            }
        }
        bounds.into_iter().unzip()
    }

    /// The default positions of the decision vector: the free knots' on the straight line
    /// (`default_free_positions`), the tolerant via-points' at the via-points.
    pub fn default_positions(&self) -> Vec<f64> {
        let mut out = self.default_free_positions();
        let m = self.n_points;
        out.extend(self.tolerant.iter().map(|&e| self.waypoints[(e % self.n_joints) * m + e / self.n_joints]));
        out
    }

    /// Positions `free` (`n_positions`) moved into their bounds: a solver's end point may
    /// lie outside a tolerance box by its bound tolerance.
    pub fn clamp_positions(&self, free: &mut [f64]) {
        if self.tolerant.is_empty() {
            return;
        }
        let (lower, upper) = self.position_bounds();
        let start = self.n_free() * self.n_joints;
        for i in start..free.len().min(lower.len()) {
            if free[i] < lower[i] {
                free[i] = lower[i];
            } else if free[i] > upper[i] {
                free[i] = upper[i];
            }
        }
    }

    /// Adds joint position limits. Every via-point must lie within them.
    pub fn with_position_limits(mut self, lower: &[f64], upper: &[f64]) -> Result<Problem> {
        for (quantity, limits) in [("min_position", lower), ("max_position", upper)] {
            if limits.len() != self.n_joints {
                return Err(HstrajError::WrongLength {
                    quantity,
                    expected: self.n_joints,
                    hint: " (one per joint)",
                    got: limits.len(),
                });
            }
            for (j, &v) in limits.iter().enumerate() {
                check_finite(quantity, Index::Joint(j), v)?;
            }
        }
        for j in 0..self.n_joints {
            if lower[j] >= upper[j] {
                return Err(HstrajError::NotBelow {
                    quantity: "min_position",
                    index: Index::Joint(j),
                    value: lower[j],
                    upper_quantity: "max_position",
                    upper: upper[j],
                });
            }
            for (k, &q) in self.joint_waypoints(j).iter().enumerate() {
                if q < lower[j] || q > upper[j] {
                    let index = Index::PointJoint { point: k, joint: j };
                    return Err(HstrajError::Infeasible {
                        quantity: "waypoints",
                        index,
                        value: Some(q),
                        reason: format!(
                            "waypoints{index} = {q} lies outside the position limits [{}, {}]",
                            lower[j], upper[j]
                        ),
                    });
                }
            }
        }
        self.position_limits = Some(PositionLimits { lower: lower.to_vec(), upper: upper.to_vec() });
        self.check_end_positions()?;
        Ok(self)
    }

    /// Sets the objective weights; `time_weight > 0` (without it the best motion is an
    /// infinitely slow one) and `jerk_weight >= 0`.
    pub fn with_objective(mut self, objective: Objective) -> Result<Problem> {
        check_positive("time_weight", Index::None, objective.time_weight)?;
        check_finite("jerk_weight", Index::None, objective.jerk_weight)?;
        crate::error::check_range("jerk_weight", "[0, inf)", objective.jerk_weight, 0.0..=f64::INFINITY)?;
        self.objective = objective;
        Ok(self)
    }

    pub fn n_joints(&self) -> usize {
        self.n_joints
    }
    pub fn n_points(&self) -> usize {
        self.n_points
    }
    /// Knots of each joint's spline: the via-points, the two extra knots, the free knots.
    pub fn n_knots(&self) -> usize {
        self.knot_kinds.len()
    }
    /// Number of interval times.
    pub fn n_intervals(&self) -> usize {
        self.knot_kinds.len() - 1
    }
    /// Number of free knots (each has one position per joint).
    pub fn n_free(&self) -> usize {
        self.free_knot_indices.len()
    }
    /// Positions in a candidate's decision vector: the free knots' (`n_free * N`), then the
    /// tolerant via-points'.
    pub fn n_positions(&self) -> usize {
        self.n_free() * self.n_joints + self.tolerant.len()
    }
    /// Decision variables of a candidate: every interval time and every position
    /// (`n_positions`).
    pub fn n_variables(&self) -> usize {
        self.n_intervals() + self.n_positions()
    }
    /// Free knots per interval between consecutive via-points.
    pub fn free_knots(&self) -> &[usize] {
        &self.free_knots
    }
    pub fn knot_kinds(&self) -> &[KnotKind] {
        &self.knot_kinds
    }
    /// Knot index of each free knot.
    pub fn free_knot_indices(&self) -> &[usize] {
        &self.free_knot_indices
    }
    pub fn joint_waypoints(&self, joint: usize) -> &[f64] {
        &self.waypoints[joint * self.n_points..(joint + 1) * self.n_points]
    }
    pub fn max_velocity(&self) -> &[f64] {
        &self.max_velocity
    }
    pub fn max_acceleration(&self) -> &[f64] {
        &self.max_acceleration
    }
    pub fn max_jerk(&self) -> &[f64] {
        &self.max_jerk
    }
    /// The knot-major constant parts of the knot positions and their differences
    /// (`spline::knot_constants`), what the spline kernels take.
    #[inline]
    pub fn knots(&self) -> (&[f64], &[f64]) {
        (&self.knot_constants, &self.knot_differences)
    }
    /// The differences alone (all the acceleration solve needs).
    #[inline]
    pub fn knot_differences(&self) -> &[f64] {
        &self.knot_differences
    }
    /// `[1/VC, 1/AC, 1/JC]` of each joint.
    pub fn inverse_limits(&self) -> &[[f64; 3]] {
        &self.inverse_limits
    }
    pub fn position_limits(&self) -> Option<&PositionLimits> {
        self.position_limits.as_ref()
    }
    pub fn objective(&self) -> Objective {
        self.objective
    }

    /// Checks that `free` are `n_positions` finite positions: the free knots', then the
    /// tolerant via-points', each of those within its box (`position_bounds`).
    pub fn check_positions(&self, free: &[f64]) -> Result<()> {
        let expected = self.n_positions();
        if free.len() != expected {
            return Err(HstrajError::WrongLength {
                quantity: if self.tolerant.is_empty() { "free_positions" } else { "positions" },
                expected,
                hint: if self.tolerant.is_empty() {
                    " (number of free knots x number of joints)"
                } else {
                    " (free knots x joints, then one per via-point entry with a tolerance)"
                },
                got: free.len(),
            });
        }
        let n_free = self.n_free() * self.n_joints;
        for (i, &q) in free[..n_free].iter().enumerate() {
            let index = Index::PointJoint { point: i / self.n_joints, joint: i % self.n_joints };
            check_finite("free_positions", index, q)?;
        }
        if !self.tolerant.is_empty() {
            let (lower, upper) = self.position_bounds();
            for (e, &entry) in self.tolerant.iter().enumerate() {
                let (q, i) = (free[n_free + e], n_free + e);
                let index = Index::PointJoint { point: entry / self.n_joints, joint: entry % self.n_joints };
                check_finite("via_positions", index, q)?;
                if q < lower[i] || q > upper[i] {
                    return Err(HstrajError::OutsideBox {
                        quantity: "via_positions",
                        index,
                        value: q,
                        lower: lower[i],
                        upper: upper[i],
                    });
                }
            }
        }
        Ok(())
    }

    /// Checks that the intervals are `n_intervals` positive finite numbers.
    pub fn check_intervals(&self, intervals: &[f64]) -> Result<()> {
        self.check_intervals_named("intervals", intervals)
    }

    /// `check_intervals` for an input of another name (a shape, a start point).
    pub fn check_intervals_named(&self, quantity: &'static str, intervals: &[f64]) -> Result<()> {
        if intervals.len() != self.n_intervals() {
            return Err(HstrajError::WrongLength {
                quantity,
                expected: self.n_intervals(),
                hint: " (number of via-points + 1)",
                got: intervals.len(),
            });
        }
        for (i, &h) in intervals.iter().enumerate() {
            check_positive(quantity, Index::Entry(i), h)?;
        }
        Ok(())
    }

    /// Rejects data whose spline arithmetic overflows f64 (huge via-points or limits whose
    /// ratios leave the f64 range), so that no result can silently carry inf or NaN. Calls
    /// the spline and peak kernels directly (this module sits below the evaluator).
    fn check_arithmetic(&self) -> Result<()> {
        let equal = vec![1.0; self.n_intervals()];
        let (scale, finite) = self.probe(&equal);
        if !(scale.is_finite() && scale > 0.0 && finite) {
            return Err(HstrajError::Overflow(format!(
                "the spline through these waypoints leaves the range of f64 (time scale {scale:e})"
            )));
        }
        // The motion at its feasible scale must be representable too (huge or tiny limits).
        let scaled: Vec<f64> = equal.iter().map(|h| h * scale).collect();
        let total: f64 = scaled.iter().sum();
        if !(total.is_finite() && total > 0.0 && self.probe(&scaled).1) {
            return Err(HstrajError::Overflow(format!(
                "the motion within these limits leaves the range of f64 (duration {total:e} s)"
            )));
        }
        Ok(())
    }

    /// The smallest feasible time scale of intervals `h`, and whether every peak and
    /// position extreme of the spline there is finite.
    fn probe(&self, h: &[f64]) -> (f64, bool) {
        let (n, nj) = (self.n_knots(), self.n_joints);
        let mut system = SplineSystem::new(n);
        let (mut positions, mut accelerations) = (vec![0.0; n * nj], vec![0.0; n * nj]);
        system.factor(h);
        let (mut constants, mut differences) = (vec![0.0; n * nj], vec![0.0; (n - 1) * nj]);
        self.fill_knots(&[], h, &mut constants, &mut differences);
        self.solve_spline(&system, (&constants, &differences), h, &mut positions, &mut accelerations);
        let mut peaks = PeakBuffers::new(nj);
        peaks.compute(h, system.inverse_intervals(), &positions, &accelerations);
        let (mut q, mut a) = (vec![0.0; n], vec![0.0; n]);
        let mut finite = true;
        let mut ratios = [0.0f64; 3];
        // Divisions, not the reciprocals of `inverse_limits`: a subnormal limit has an
        // infinite reciprocal, though the data are representable.
        for j in 0..nj {
            let joint = peaks.joint(j);
            gather_joint(&positions, nj, j, &mut q);
            gather_joint(&accelerations, nj, j, &mut a);
            let (low, high) = joint_position_range(h, &q, &a);
            finite &= [joint.velocity, joint.acceleration, joint.jerk, joint.jerk_squared_integral, low, high]
                .iter()
                .all(|v| v.is_finite());
            ratios[0] = ratios[0].max(joint.velocity / self.max_velocity[j]);
            ratios[1] = ratios[1].max(joint.acceleration / self.max_acceleration[j]);
            ratios[2] = ratios[2].max(joint.jerk / self.max_jerk[j]);
        }
        (ratios[0].max(ratios[1].sqrt()).max(ratios[2].cbrt()), finite)
    }
}
