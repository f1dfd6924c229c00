//! Knot insertion (`knots::insert_knots`): the motion with the new knots on it is the same
//! motion (every state at every time, to rounding), for every rule, from the paper's spline
//! and from one with free knots already; a target that is not the same via-points with more
//! free knots is refused.

use crate::common::random_problem;
use hstraj::knots::{insert_knots, Insertion, Intervals};
use hstraj::paper::paper_problem;
use hstraj::{HstrajError, JointState, Problem, Trajectory};

const RULES: [Insertion; 3] = [Insertion::Longest, Insertion::First, Insertion::Last];

fn states(trajectory: &Trajectory, t: f64) -> Vec<JointState> {
    let mut out = vec![JointState::default(); trajectory.n_joints()];
    trajectory.at_time(t.min(trajectory.duration()), &mut out).unwrap();
    out
}

/// `z` of `target` moves as `source` at `(h, free)` does, at 1,001 times.
fn assert_same_motion(source: &Problem, h: &[f64], free: &[f64], target: &Problem, z: &[f64]) {
    let before = Trajectory::new(source, h, free).unwrap();
    let (h2, free2) = z.split_at(target.n_intervals());
    let after = Trajectory::new(target, h2, free2).unwrap();
    assert!((after.duration() - before.duration()).abs() <= 1e-12 * before.duration());
    for i in 0..=1000 {
        let t = before.duration() * i as f64 / 1000.0;
        for (a, b) in states(&before, t).iter().zip(states(&after, t)) {
            let scale = 1.0 + a.position.abs() + a.velocity.abs() + a.acceleration.abs();
            assert!((a.position - b.position).abs() <= 1e-9 * scale, "position at {t}: {a:?} {b:?}");
            assert!((a.velocity - b.velocity).abs() <= 1e-9 * scale, "velocity at {t}");
            assert!((a.acceleration - b.acceleration).abs() <= 1e-8 * scale, "acceleration at {t}");
        }
    }
}

#[test]
fn inserted_knots_leave_the_motion_unchanged() {
    let mut cases = vec![(paper_problem(), vec![0.7, 2.1, 3.0, 1.8, 0.9])];
    for (seed, joints, points) in [(71, 1, 2), (72, 3, 4), (73, 2, 6)] {
        let (problem, _) = random_problem(seed, joints, points);
        let h = (0..problem.n_intervals()).map(|i| 0.4 + 0.3 * ((i * 7 + seed as usize) % 5) as f64).collect();
        cases.push((problem, h));
    }
    for (base, h) in cases {
        let m = base.n_points() - 1;
        for (rule, how) in
            RULES.into_iter().flat_map(|rule| [(rule, Intervals::Halved), (rule, Intervals::FromKnotTimes)])
        {
            let one = base.clone().with_free_knots(&vec![1; m]).unwrap();
            let z1 = insert_knots(&base, &h, &[], &one, rule, how).unwrap();
            assert_same_motion(&base, &h, &[], &one, &z1);
            // From free knots to more, uneven counts.
            let counts: Vec<usize> = (0..m).map(|i| 1 + (i % 3)).collect();
            let more = base.clone().with_free_knots(&counts).unwrap();
            let (h1, free1) = z1.split_at(one.n_intervals());
            let z2 = insert_knots(&one, h1, free1, &more, rule, how).unwrap();
            assert_same_motion(&one, h1, free1, &more, &z2);
            // As many knots as the source: the same vector (with the knot times' rounding).
            let same = insert_knots(&one, h1, free1, &one, rule, how).unwrap();
            assert!(same.iter().zip(&z1).all(|(a, b)| (a - b).abs() <= 1e-12 * b.abs().max(1.0)));
            if how == Intervals::Halved {
                assert_eq!(same, z1);
            }
        }
    }
}

/// The split intervals are exact halves of the source's (`split_intervals_are_exact_halves`).
fn assert_intervals(got: &[f64], expected: &[f64]) {
    assert_eq!(got, expected);
}

/// Every interval of the target is one of the source's, or a piece of one halved exactly
/// (`h / 2^k`), the pieces in order and making it up exactly (their `2^-k` sum to one): not
/// differences of knot times, whose rounding (5.7e-13 of an interval) moved a spline whose
/// knots had nearly merged past a limit by 6.6e-7 (the free-knot continuation's carried
/// optimum then ranked below a longer motion).
#[test]
fn split_intervals_are_exact_halves() {
    let base = paper_problem();
    // Cumulative sums of these round (0.1 + 0.7 is not 0.8), and one is nearly merged.
    let h = [0.1, 0.7, 0.3, 7.39e-4, 0.6];
    const WHOLE: u64 = 1 << 32;
    for rule in RULES {
        for counts in [[1, 1, 1], [2, 1, 3], [0, 4, 1]] {
            let target = base.clone().with_free_knots(&counts).unwrap();
            let z = insert_knots(&base, &h, &[], &target, rule, Intervals::Halved).unwrap();
            let mut pieces = z[..target.n_intervals()].iter().copied();
            for &source in &h {
                let mut share = 0;
                while share < WHOLE {
                    let piece = pieces.next().expect("as many pieces as the source's intervals");
                    let halvings = (source / piece).log2().round() as i32;
                    assert_eq!(piece, source / 2f64.powi(halvings), "{rule:?} {counts:?}: {piece} of {source}");
                    share += WHOLE >> halvings;
                }
                assert_eq!(share, WHOLE, "{rule:?} {counts:?}: the pieces of {source}");
            }
            assert!(pieces.next().is_none());
        }
    }
}

#[test]
fn each_rule_splits_its_sub_interval() {
    let base = paper_problem();
    let h = [0.7, 2.1, 3.0, 1.8, 0.9]; // the longest of the middle via-interval is 3.0
    let one = base.clone().with_free_knots(&[0, 1, 0]).unwrap();
    let split =
        |rule| insert_knots(&base, &h, &[], &one, rule, Intervals::Halved).unwrap()[..one.n_intervals()].to_vec();
    assert_intervals(&split(Insertion::Longest), &[0.7, 2.1, 1.5, 1.5, 1.8, 0.9]);
    // The first via-interval runs from the start's extra knot: its sub-intervals are 2.1.
    let first = base.clone().with_free_knots(&[1, 0, 0]).unwrap();
    let h_first = insert_knots(&base, &h, &[], &first, Insertion::First, Intervals::Halved).unwrap();
    assert_intervals(&h_first[..first.n_intervals()], &[0.7, 1.05, 1.05, 3.0, 1.8, 0.9]);
    let last = base.clone().with_free_knots(&[0, 0, 1]).unwrap();
    let h_last = insert_knots(&base, &h, &[], &last, Insertion::Last, Intervals::Halved).unwrap();
    assert_intervals(&h_last[..last.n_intervals()], &[0.7, 2.1, 3.0, 0.9, 0.9, 0.9]);
}

#[test]
fn a_target_of_other_via_points_or_fewer_knots_is_refused() {
    let base = paper_problem();
    let h = [0.7, 2.1, 3.0, 1.8, 0.9];
    let two = base.clone().with_free_knots(&[2, 2, 2]).unwrap();
    let z = insert_knots(&base, &h, &[], &two, Insertion::Longest, Intervals::Halved).unwrap();
    let (h2, free2) = z.split_at(two.n_intervals());
    let one = base.clone().with_free_knots(&[1, 1, 1]).unwrap();
    let fewer = insert_knots(&two, h2, free2, &one, Insertion::Longest, Intervals::Halved).unwrap_err();
    assert!(matches!(fewer, HstrajError::Mismatch { quantity: "target", .. }), "{fewer}");
    let (other, _) = random_problem(74, 6, 4);
    let elsewhere = insert_knots(&base, &h, &[], &other, Insertion::First, Intervals::Halved).unwrap_err();
    assert!(elsewhere.to_string().contains("same via-points"), "{elsewhere}");
    assert!(Insertion::from_name("middle").unwrap_err().to_string().contains("'longest', 'first', 'last'"));
}
