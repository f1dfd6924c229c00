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
            // At most 100 characters of a wrong name in the message.
            _ => Err(HstrajError::UnknownName {
                quantity: "rule",
                choices: Insertion::NAMES,
                got: name.chars().take(100).collect(),
            }),
        }
    }

    /// The knot index `k` of the sub-interval `[k, k + 1]` to split, between knots `first`
    /// and `last` of `times`.
    fn choose(self, times: &[f64], first: usize, last: usize) -> usize {
        match self {
            Insertion::First => first,
            Insertion::Last => last - 1,
            Insertion::Longest => {
                let mut best = first;
                for k in first + 1..last {
                    if times[k + 1] - times[k] > times[best + 1] - times[best] {
                        best = k;
                    }
                }
                best
            }
        }
    }
}

/// Knot indices `(first, last)` between which the free knots of via-interval `interval` lie:
/// from its via-point (the extra knot for the first interval) to the next (the extra knot
/// for the last).
fn allowed_span(kinds: &[Option<KnotKind>], interval: usize) -> (usize, usize) {
    let vias: Vec<usize> =
        kinds.iter().enumerate().filter_map(|(k, kind)| matches!(kind, Some(KnotKind::Via(_))).then_some(k)).collect();
    let first = if interval > 0 { vias[interval] } else { 1 };
    let last = if interval + 1 < vias.len() - 1 { vias[interval + 1] } else { kinds.len() - 2 };
    (first, last)
}

/// The decision vector `[h; free]` of `target` that describes the motion of `source` at
/// `intervals` and `free` (its free positions, `&[]` for the defaults): `target` must have
/// the same via-points and joints and at least as many free knots in every via-interval;
/// each knot it has more splits the sub-interval `rule` picks, at the middle, at the
/// motion's position there.
pub fn insert_knots(
    source: &Problem,
    intervals: &[f64],
    free: &[f64],
    target: &Problem,
    rule: Insertion,
) -> Result<Vec<f64>> {
    let mismatch = |reason: &str| HstrajError::Mismatch { quantity: "target", reason: reason.into() };
    if target.n_joints() != source.n_joints()
        || target.n_points() != source.n_points()
        || (0..source.n_joints()).any(|j| target.joint_waypoints(j) != source.joint_waypoints(j))
    {
        return Err(mismatch("must have the same via-points and joints as the motion's problem"));
    }
    let (have, want) = (source.free_knots(), target.free_knots());
    if have.iter().zip(want).any(|(h, w)| w < h) {
        return Err(mismatch("must have at least as many free knots in every interval as the motion's problem"));
    }
    let trajectory = Trajectory::new(source, intervals, free)?;
    let nj = source.n_joints();
    let mut times = trajectory.knot_times().to_vec();
    let mut positions: Vec<Vec<f64>> = trajectory.knot_positions().chunks(nj).map(<[f64]>::to_vec).collect();
    // `None` marks an inserted knot (a free knot of the target, numbered by the layout).
    let mut kinds: Vec<Option<KnotKind>> = source.knot_kinds().iter().copied().map(Some).collect();
    let mut states = vec![JointState::default(); nj];
    // Right to left, so that inserting does not move the knots still to be found.
    for interval in (0..want.len()).rev() {
        for _ in have[interval]..want[interval] {
            let (first, last) = allowed_span(&kinds, interval);
            let k = rule.choose(&times, first, last);
            let t = 0.5 * (times[k] + times[k + 1]);
            trajectory.at_time(t, &mut states)?;
            times.insert(k + 1, t);
            positions.insert(k + 1, states.iter().map(|s| s.position).collect());
            kinds.insert(k + 1, None);
        }
    }
    let layout_agrees = kinds.len() == target.knot_kinds().len()
        && kinds.iter().zip(target.knot_kinds()).all(|(mine, theirs)| match (mine, theirs) {
            (None, KnotKind::Free(_)) => true,
            (Some(KnotKind::Free(_)), KnotKind::Free(_)) => true,
            (Some(a), b) => a == b,
            (None, _) => false,
        });
    if !layout_agrees {
        return Err(mismatch("its knots do not lay out as the motion's with the new ones inserted (a bug)"));
    }
    let mut out: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    for (kind, row) in target.knot_kinds().iter().zip(&positions) {
        if matches!(kind, KnotKind::Free(_)) {
            out.extend_from_slice(row);
        }
    }
    target.check_intervals(&out[..target.n_intervals()])?;
    Ok(out)
}
