//! A planned motion: knot times, knot positions (the two extra knots included) and knot
//! accelerations of every joint, solved once, and exact sampling of position, velocity,
//! acceleration and jerk at any time (one interval lookup for all joints, as ruckig's
//! `at_time`).

use crate::error::{check_positive, HstrajError, Index, Request, Result};
use crate::peaks::{interval_end_velocities, position_in_interval};
use crate::problem::Problem;
use crate::spline::SplineSystem;

/// Relative tolerance on the end time of a sample: a few ulps of rounding, not a mistake.
const END_TOLERANCE: f64 = 1e-12;

#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    n_joints: usize,
    intervals: Vec<f64>,
    knot_times: Vec<f64>,
    /// Knot-major, `positions[k * N + j]`: one time's joints are contiguous.
    positions: Vec<f64>,
    accelerations: Vec<f64>,
}

/// The state of one joint at one time.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct JointState {
    pub position: f64,
    pub velocity: f64,
    pub acceleration: f64,
    /// Jerk is piecewise constant; at a knot, the value of the interval that starts there.
    pub jerk: f64,
}

impl Trajectory {
    /// The motion at `intervals` with free positions `free` (`(n_free, N)` knot-major; `&[]`
    /// for the paper's spline, or for the default free positions).
    pub fn new(problem: &Problem, intervals: &[f64], free: &[f64]) -> Result<Trajectory> {
        problem.check_intervals(intervals)?;
        let (n, nj) = (problem.n_knots(), problem.n_joints());
        let (mut constants, mut differences) = (vec![0.0; n * nj], vec![0.0; (n - 1) * nj]);
        if !free.is_empty() {
            problem.check_positions(free)?;
        }
        problem.fill_knots(free, intervals, &mut constants, &mut differences);
        let mut system = SplineSystem::new(n);
        system.factor(intervals);
        let (mut positions, mut accelerations) = (vec![0.0; n * nj], vec![0.0; n * nj]);
        problem.solve_spline(&system, (&constants, &differences), intervals, &mut positions, &mut accelerations);
        if positions.iter().chain(&accelerations).any(|v| !v.is_finite()) {
            return Err(HstrajError::Overflow("the spline at these intervals leaves the range of f64".into()));
        }
        let mut knot_times = Vec::with_capacity(n);
        let mut t = 0.0;
        knot_times.push(t);
        for &h in intervals {
            t += h;
            knot_times.push(t);
        }
        Ok(Trajectory { n_joints: nj, intervals: intervals.to_vec(), knot_times, positions, accelerations })
    }

    pub fn n_joints(&self) -> usize {
        self.n_joints
    }
    pub fn n_knots(&self) -> usize {
        self.knot_times.len()
    }
    pub fn duration(&self) -> f64 {
        self.knot_times[self.knot_times.len() - 1]
    }
    pub fn knot_times(&self) -> &[f64] {
        &self.knot_times
    }
    /// Knot positions, knot-major `(n_knots, N)`: every knot in time order (the extra knots
    /// are rows 1 and n - 2; `Problem::knot_kinds` says which row is which).
    pub fn knot_positions(&self) -> &[f64] {
        &self.positions
    }
    /// Knot accelerations, knot-major `(n_knots, N)`.
    pub fn knot_accelerations(&self) -> &[f64] {
        &self.accelerations
    }

    /// Knot positions of joint j (a copy: the storage is knot-major).
    pub fn joint_knot_positions(&self, joint: usize) -> Vec<f64> {
        self.positions.chunks_exact(self.n_joints).map(|row| row[joint]).collect()
    }
    /// Knot accelerations of joint j.
    pub fn joint_knot_accelerations(&self, joint: usize) -> Vec<f64> {
        self.accelerations.chunks_exact(self.n_joints).map(|row| row[joint]).collect()
    }

    /// The interval that holds time t (clamped to the motion), and the time into it.
    fn locate(&self, t: f64) -> (usize, f64) {
        let last = self.intervals.len() - 1;
        let i = self.knot_times.partition_point(|&tk| tk <= t).saturating_sub(1).min(last);
        (i, (t - self.knot_times[i]).clamp(0.0, self.intervals[i]))
    }

    /// The state of every joint at time t, exact, into `out` (`n_joints` long). `t` must lie
    /// in `[0, duration]`: a time outside usually means a unit or offset mistake, so it is
    /// refused rather than clamped.
    pub fn at_time(&self, t: f64, out: &mut [JointState]) -> Result<()> {
        // The end within rounding (a sum of the intervals in another order than the knot
        // times' running sum) counts as the end: `locate` clamps it.
        if !(t >= 0.0 && t <= self.duration() * (1.0 + END_TOLERANCE)) {
            return Err(HstrajError::OutsideTimeRange { index: Index::None, value: t, duration: self.duration() });
        }
        let nj = self.n_joints;
        let (i, tau) = self.locate(t);
        let h = self.intervals[i];
        let (q0s, q1s) = (&self.positions[i * nj..(i + 1) * nj], &self.positions[(i + 1) * nj..(i + 2) * nj]);
        let (a0s, a1s) = (&self.accelerations[i * nj..(i + 1) * nj], &self.accelerations[(i + 1) * nj..(i + 2) * nj]);
        for (j, state) in out.iter_mut().enumerate().take(nj) {
            let (q0, q1, a0, a1) = (q0s[j], q1s[j], a0s[j], a1s[j]);
            let (v0, _) = interval_end_velocities(h, q0, q1, a0, a1);
            let jerk = (a1 - a0) / h;
            *state = JointState {
                position: position_in_interval(h, q0, q1, a0, a1, tau),
                velocity: v0 + a0 * tau + 0.5 * jerk * tau * tau,
                acceleration: a0 + jerk * tau,
                jerk,
            };
        }
        Ok(())
    }

    /// State of joint j at time t (see `at_time`).
    pub fn state(&self, joint: usize, t: f64) -> Result<JointState> {
        let mut states = vec![JointState::default(); self.n_joints];
        self.at_time(t, &mut states)?;
        Ok(states[joint])
    }

    /// Times every `dt` seconds from 0, with the end time always included (a last step
    /// shorter than `dt` rather than a time past the end).
    ///
    /// `bytes_per_sample` is what the caller will spend on each time (at least
    /// `sample_bytes()`, what sampling them takes; more for an export that builds objects
    /// per sample): the count is checked against `MAX_REQUEST_BYTES` before anything is
    /// allocated.
    pub fn uniform_times(&self, dt: f64, bytes_per_sample: f64) -> Result<Vec<f64>> {
        check_positive("dt", Index::None, dt)?;
        let duration = self.duration();
        let steps = (duration / dt + 1e-9).floor();
        let item_bytes = bytes_per_sample.max(self.sample_bytes());
        let mut times: Vec<f64> = Request {
            quantity: "dt",
            value: dt,
            count: steps + 2.0,
            what: "samples",
            item_bytes,
            hint: "use a larger dt",
        }
        .allocate()?;
        times.extend((0..=steps as usize).map(|k| (k as f64 * dt).min(duration)));
        if duration - times[times.len() - 1] > 1e-9 * duration.max(1.0) {
            times.push(duration);
        }
        Ok(times)
    }

    /// The bytes one sample time takes: the time, and a position, velocity, acceleration
    /// and jerk per joint.
    pub fn sample_bytes(&self) -> f64 {
        8.0 * (1.0 + 4.0 * self.n_joints as f64)
    }

    /// Room for the four columns (position, velocity, acceleration, jerk) of `count`
    /// samples, or `TooLarge` (see `budgeted_vec`): each column holds `count * n_joints`
    /// values, and the budget is checked against all four (32 bytes a value).
    pub fn sample_columns(&self, count: usize) -> Result<[Vec<f64>; 4]> {
        let cells = count as f64 * self.n_joints as f64;
        let request = Request {
            quantity: "t",
            value: count as f64,
            count: cells,
            what: "sample values",
            item_bytes: 32.0,
            hint: "sample fewer times at once",
        };
        let column = || request.allocate();
        Ok([column()?, column()?, column()?, column()?])
    }
}
