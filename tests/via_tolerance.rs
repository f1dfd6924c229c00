//! Via-point tolerances: a tolerant via-point's position is a decision variable in its box.
//! A motion of a tolerant problem is the motion of the exact problem through the positions
//! it passes (a second problem built from those positions, whose spline never reads the
//! tolerant entries); the checks refuse what lies outside a box; knot insertion carries the
//! positions; Harmony Search keeps them in their boxes; zero tolerances are exact passage.

use crate::common::{moved_vias, random_problem, with_moving_ends, with_tolerance};
use hstraj::knots::{insert_knots, Insertion, Intervals};
use hstraj::paper::paper_problem;
use hstraj::problem::PositionLimits;
use hstraj::{ConstraintHandling, Control, Evaluator, HarmonyConfig, HstrajError, Index, Problem, Trajectory};

/// The same problem with exact passage through `vias` (the tolerant entries' positions) in
/// place of its via-points: built from its rows, limits and end states anew.
fn exact_through(problem: &Problem, vias: &[f64]) -> Problem {
    let (m, nj) = (problem.n_points(), problem.n_joints());
    let mut rows: Vec<f64> = (0..m * nj).map(|i| problem.joint_waypoints(i % nj)[i / nj]).collect();
    for (&e, &q) in problem.tolerant_entries().iter().zip(vias) {
        rows[e] = q;
    }
    let mut exact =
        Problem::new(&rows, nj, problem.max_velocity(), problem.max_acceleration(), problem.max_jerk()).unwrap();
    if let Some(states) = problem.end_states() {
        exact = exact.with_end_states(states.clone()).unwrap();
    }
    exact.with_free_knots(problem.free_knots()).unwrap()
}

/// Tolerant problems, each with intervals: interior tolerances; tolerant ends of a path of
/// two via-points in motion at both ends; free knots with tolerant ends.
fn cases() -> Vec<(Problem, Vec<f64>)> {
    let (two, _) = random_problem(400, 3, 2);
    let free = paper_problem().with_free_knots(&[1, 0, 2]).unwrap();
    let free_h = (0..free.n_intervals()).map(|i| 0.4 + 0.1 * (i % 4) as f64).collect();
    vec![
        (with_tolerance(paper_problem(), 0.05, false), vec![0.7, 2.1, 3.0, 1.8, 0.9]),
        (with_tolerance(with_moving_ends(two, 1), 2.0, true), vec![0.02, 1.5, 0.02]),
        (with_tolerance(free, 0.03, true), free_h),
    ]
}

#[test]
fn a_tolerant_motion_is_the_exact_motion_through_the_positions_it_passes() {
    for (problem, h) in cases() {
        let vias = moved_vias(&problem);
        let exact = exact_through(&problem, &vias);
        let mut positions = exact.default_free_positions();
        positions.extend_from_slice(&vias);
        let free = exact.default_free_positions();
        let mine = Trajectory::new(&problem, &h, &positions).unwrap();
        let theirs = Trajectory::new(&exact, &h, if free.is_empty() { &[] } else { &free }).unwrap();
        for (a, b) in mine.knot_positions().iter().zip(theirs.knot_positions()) {
            assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()), "{a} against {b}");
        }
        for (a, b) in mine.knot_accelerations().iter().zip(theirs.knot_accelerations()) {
            assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "{a} against {b}");
        }
        // The positions a tolerant via knot passes are the ones given.
        let nj = problem.n_joints();
        for (&e, &q) in problem.tolerant_entries().iter().zip(&vias) {
            assert_eq!(mine.knot_positions()[problem.via_knots()[e / nj] * nj + e % nj], q);
        }
        let (a, b) =
            (Evaluator::new(&problem).score(&problem, &h, &positions), Evaluator::new(&exact).score(&exact, &h, &free));
        assert!(
            (a.total_time - b.total_time).abs() <= 1e-9 * b.total_time,
            "{} against {}",
            a.total_time,
            b.total_time
        );
    }
}

#[test]
fn zero_tolerances_are_exact_passage() {
    let zeros = vec![0.0; 4 * 6];
    assert_eq!(paper_problem().with_via_tolerance(&zeros).unwrap(), paper_problem());
    assert_eq!(paper_problem().with_via_tolerance(&zeros).unwrap().n_variables(), 5);
}

#[test]
fn a_bad_tolerance_or_a_position_outside_its_box_is_refused_by_name() {
    let mut rows = vec![0.0; 24];
    rows[7] = -0.1;
    let err = paper_problem().with_via_tolerance(&rows).unwrap_err();
    assert_eq!((err.quantity(), err.index()), (Some("via_tolerance"), Index::PointJoint { point: 1, joint: 1 }));
    rows[7] = f64::NAN;
    assert!(matches!(paper_problem().with_via_tolerance(&rows), Err(HstrajError::NotFinite { .. })));
    assert!(matches!(paper_problem().with_via_tolerance(&rows[..23]), Err(HstrajError::WrongLength { .. })));
    let problem = with_tolerance(paper_problem(), 0.05, false);
    let mut positions = moved_vias(&problem);
    positions[3] = problem.joint_waypoints(3)[1] + 0.0501;
    let err = problem.check_positions(&positions).unwrap_err();
    assert!(matches!(err, HstrajError::OutsideBox { .. }), "{err}");
    assert_eq!(err.index(), Index::PointJoint { point: 1, joint: 3 });
    assert!(err.to_string().contains("via_positions[point 1, joint 3]"), "{err}");
    assert!(Trajectory::new(&problem, &[1.0; 5], &positions).is_err());
}

#[test]
fn the_bounds_are_the_boxes_cut_to_the_position_limits() {
    let paper = paper_problem();
    // Limits 0.02 outside every via-point of joint 0, unbounded for the rest.
    let lower: Vec<f64> = (0..6).map(|j| if j == 0 { -1e3 } else { -1e9 }).collect();
    let upper: Vec<f64> = (0..6).map(|j| if j == 0 { paper.joint_waypoints(0)[1] + 0.02 } else { 1e9 }).collect();
    let problem = with_tolerance(paper.with_position_limits(&lower, &upper).unwrap(), 0.05, false);
    let PositionLimits { upper: limit, .. } = problem.position_limits().unwrap().clone();
    let (low, high) = problem.position_bounds();
    assert_eq!(low.len(), 12);
    let w = problem.joint_waypoints(0)[1];
    assert_eq!((low[0], high[0]), (w - 0.05, limit[0].min(w + 0.05)));
    assert_eq!(high[0], w + 0.02);
    let w = problem.joint_waypoints(1)[2];
    assert_eq!((low[7], high[7]), (w - 0.05, w + 0.05));
}

#[test]
fn inserted_knots_keep_the_motion_and_where_it_passes_the_via_points() {
    let source = with_tolerance(paper_problem(), 0.05, false);
    let target = source.clone().with_free_knots(&[1, 2, 1]).unwrap();
    let h = [0.7, 2.1, 3.0, 1.8, 0.9];
    let vias = moved_vias(&source);
    let z = insert_knots(&source, &h, &vias, &target, Insertion::Longest, Intervals::Halved).unwrap();
    assert_eq!(z.len(), target.n_variables());
    assert_eq!(&z[z.len() - vias.len()..], &vias[..]);
    let n = target.n_intervals();
    let (before, after) =
        (Trajectory::new(&source, &h, &vias).unwrap(), Trajectory::new(&target, &z[..n], &z[n..]).unwrap());
    let (mut a, mut b) = (vec![Default::default(); 6], vec![Default::default(); 6]);
    for k in 0..=200 {
        let t = before.duration() * k as f64 / 200.0;
        before.at_time(t, &mut a).unwrap();
        after.at_time(t.min(after.duration()), &mut b).unwrap();
        for (x, y) in a.iter().zip(&b) {
            assert!((x.position - y.position).abs() < 1e-9, "t = {t}: {} against {}", x.position, y.position);
        }
    }
    // A target with other tolerances is not the same motion's problem.
    let other = with_tolerance(paper_problem(), 0.04, false).with_free_knots(&[1, 2, 1]).unwrap();
    assert!(insert_knots(&source, &h, &vias, &other, Insertion::Longest, Intervals::Halved).is_err());
}

#[test]
fn harmony_search_keeps_every_via_position_in_its_box_and_the_motion_feasible() {
    let problem = with_tolerance(paper_problem(), 0.05, false);
    let config = HarmonyConfig { iterations: 20_000, ..HarmonyConfig::default() };
    let run = hstraj::harmony_search(&problem, &config, ConstraintHandling::TimeScaling, &Control::default()).unwrap();
    assert_eq!(run.free_positions.len(), 12);
    problem.check_positions(&run.free_positions).unwrap();
    let score = Evaluator::new(&problem).score(&problem, &run.intervals, &run.free_positions);
    assert!((score.scale - 1.0).abs() < 1e-12 && score.violation == 0.0);
    assert!((score.total_time - run.intervals.iter().sum::<f64>()).abs() < 1e-12 * score.total_time);
}
