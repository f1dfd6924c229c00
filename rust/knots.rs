//! Knot insertion: a motion of one problem as a decision vector of the same via-points with
//! more free knots. A knot inserted into a cubic spline at a time t, at the spline's own
//! position there, leaves the spline unchanged (the old spline satisfies every equation of
//! the new one, and the solution is unique), so the vector describes the same motion, as
//! feasible and as fast: the free-knot continuation's starts (`hstraj._continuation`).
//! Which sub-interval a new knot splits is the caller's rule (`Insertion`); the knot layout
//! is `Problem`'s (`KnotKind`).

use crate::error::{HstrajError, Result};
use crate::problem::{KnotKind, Problem};
use crate::trajectory::{JointState, Trajectory};

/// Which sub-interval of its via-interval a new knot splits, at its middle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Insertion {
    /// The longest (the first of equals).
    Longest,
    /// The first.
    First,
    /// The last.
    Last,
}

impl Insertion {
    pub const NAMES: &'static str = "'longest', 'first', 'last'";
    pub fn from_name(name: &str) -> Result<Insertion> {
        match name {
            "longest" => Ok(Insertion::Longest),
            "first" => Ok(Insertion::First),
            "last" => Ok(Insertion::Last),
            _ => Err(HstrajError::unknown_name("rule", Insertion::NAMES, name)),
        }
    }

    /// The index of the sub-interval to split among a via-interval's `count`, the `k`-th of
    /// length `length(k)`.
    fn choose(self, count: usize, length: impl Fn(usize) -> f64) -> usize {
        match self {
            Insertion::First => 0,
            Insertion::Last => count - 1,
            Insertion::Longest => {
                let mut best = 0;
                for k in 1..count {
                    if length(k) > length(best) {
                        best = k;
                    }
                }
                best
            }
        }
    }
}

/// How the target's intervals are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Intervals {
    /// The source's, each split one in exact halves: the same motion to the bit's worth.
    Halved,
    /// Differences of the knot times (the source's cumulative times, the new knots' at their
    /// sub-interval's middle): each interval within about 1e-12 of `Halved`'s. Where knots
    /// have nearly merged that rounding moves the spline measurably (past a limit by 6.6e-7,
    /// measured), and yet as the free-knot continuation's starts these measured better than
    /// the exact ones (BENCHMARKS.md, "Session 18"), which is why they stay its starts.
    FromKnotTimes,
}

impl Intervals {
    /// The length of sub-interval `k`, between knots `k` and `k + 1` of `times`, whose
    /// exact lengths are `exact`.
    fn length(self, times: &[f64], exact: &[f64], k: usize) -> f64 {
        match self {
            Intervals::Halved => exact[k],
            Intervals::FromKnotTimes => times[k + 1] - times[k],
        }
    }
}

/// A knot of the target: one of the source's (its index), or the `row`-th inserted.
#[derive(Debug, Clone, Copy)]
enum Knot {
    Source(usize),
    Inserted(usize),
}

/// From the knot index of each via-point (`vias`), the span `(first, last)` of
/// knots between which the free knots of via-interval `interval` lie: from its via-point
/// (the extra knot for the first interval) to the next (the extra knot for the last).
fn allowed_span(vias: &[usize], n_knots: usize, interval: usize) -> (usize, usize) {
    let first = if interval > 0 { vias[interval] } else { 1 };
    let last = if interval + 1 < vias.len() - 1 { vias[interval + 1] } else { n_knots - 2 };
    (first, last)
}

/// The decision vector `[h; free]` of `target` that describes the motion of `source` at
/// `intervals` and `free` (its free positions, `&[]` for the defaults): `target` must have
/// the same via-points and joints and at least as many free knots in every via-interval;
/// each knot it has more splits the sub-interval `rule` picks, at the middle, at the
/// motion's position there; the target's intervals as `how` says.
pub fn insert_knots(
    source: &Problem,
    intervals: &[f64],
    free: &[f64],
    target: &Problem,
    rule: Insertion,
    how: Intervals,
) -> Result<Vec<f64>> {
    let mismatch = |reason: &str| HstrajError::Mismatch { quantity: "target", reason: reason.into() };
    if target.n_joints() != source.n_joints()
        || target.n_points() != source.n_points()
        || (0..source.n_joints()).any(|j| target.joint_waypoints(j) != source.joint_waypoints(j))
        || target.end_states() != source.end_states()
        || target.via_tolerance() != source.via_tolerance()
    {
        return Err(mismatch(
            "must have the same via-points, joints, end states and tolerances as the motion's problem",
        ));
    }
    let (have, want) = (source.free_knots(), target.free_knots());
    if have.iter().zip(want).any(|(h, w)| w < h) {
        return Err(mismatch("must have at least as many free knots in every interval as the motion's problem"));
    }
    let trajectory = Trajectory::new(source, intervals, free)?;
    let nj = source.n_joints();
    let (times, positions) = (trajectory.knot_times(), trajectory.knot_positions());
    let kinds = source.knot_kinds();
    let vias: Vec<usize> =
        kinds.iter().enumerate().filter_map(|(k, kind)| matches!(kind, KnotKind::Via(_)).then_some(k)).collect();
    let mut states = vec![JointState::default(); nj];
    // Each via-interval on its own: a new knot splits a sub-interval of its own via-interval
    // only, so the other knots neither move nor matter to it. (Inserting into one vector of
    // every knot made the work grow with the square of the whole path: 0.34 s for 24,000
    // knots, and minutes for the largest targets `Problem` accepts.) Consecutive spans share
    // their via-point, kept once.
    let mut out = vec![how.length(times, intervals, 0)];
    let mut out_knots = vec![Knot::Source(0)];
    let mut inserted: Vec<f64> = Vec::new();
    for interval in 0..want.len() {
        let (first, last) = allowed_span(&vias, kinds.len(), interval);
        let mut local_times = times[first..=last].to_vec();
        let mut local_intervals = intervals[first..last].to_vec();
        let mut local_knots: Vec<Knot> = (first..=last).map(Knot::Source).collect();
        for _ in have[interval]..want[interval] {
            let k = rule.choose(local_intervals.len(), |k| how.length(&local_times, &local_intervals, k));
            let t = 0.5 * (local_times[k] + local_times[k + 1]);
            trajectory.at_time(t, &mut states)?;
            local_times.insert(k + 1, t);
            let half = 0.5 * local_intervals[k];
            local_intervals[k] = half;
            local_intervals.insert(k + 1, half);
            local_knots.insert(k + 1, Knot::Inserted(inserted.len() / nj));
            inserted.extend(states.iter().map(|s| s.position));
        }
        out.extend((0..local_intervals.len()).map(|k| how.length(&local_times, &local_intervals, k)));
        out_knots.extend_from_slice(&local_knots[usize::from(interval > 0)..]);
    }
    let end = kinds.len() - 1;
    out.push(how.length(times, intervals, end - 1));
    out_knots.push(Knot::Source(end));
    let layout_agrees = out_knots.len() == target.knot_kinds().len()
        && out_knots.iter().zip(target.knot_kinds()).all(|(mine, theirs)| match (mine, theirs) {
            (Knot::Inserted(_), KnotKind::Free(_)) => true,
            (Knot::Source(k), KnotKind::Free(_)) => matches!(kinds[*k], KnotKind::Free(_)),
            (Knot::Source(k), kind) => kinds[*k] == *kind,
            (Knot::Inserted(_), _) => false,
        });
    if !layout_agrees {
        return Err(mismatch("its knots do not lay out as the motion's with the new ones inserted (a bug)"));
    }
    for (kind, knot) in target.knot_kinds().iter().zip(&out_knots) {
        if matches!(kind, KnotKind::Free(_)) {
            out.extend_from_slice(match *knot {
                Knot::Source(k) => &positions[k * nj..(k + 1) * nj],
                Knot::Inserted(row) => &inserted[row * nj..(row + 1) * nj],
            });
        }
    }
    // The tolerant via-points where the motion passes them (its knots do not move).
    let via_knots = source.via_knots();
    out.extend(source.tolerant_entries().iter().map(|&e| positions[via_knots[e / nj] * nj + e % nj]));
    target.check_intervals(&out[..target.n_intervals()])?;
    Ok(out)
}
