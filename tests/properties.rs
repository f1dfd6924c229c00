//! Property-based tests over random problems (1 to 8 joints, 2 to 20 via-points, random
//! limits and intervals), against the dense nalgebra formulation in `common`.

use crate::common::{dense_spline, dense_state, sampled_peaks};
use hstraj::{harmony_search, ConstraintHandling, Control, Evaluator, HarmonyConfig, Problem, Trajectory};
use proptest::prelude::*;

fn problems() -> impl Strategy<Value = (Problem, Vec<f64>)> {
    (1usize..=8, 2usize..=20)
        .prop_flat_map(|(joints, points)| {
            (
                prop::collection::vec(-180.0f64..180.0, joints * points),
                prop::collection::vec(1.0f64..500.0, 3 * joints),
                prop::collection::vec(0.05f64..5.0, points + 1),
                Just(joints),
            )
        })
        .prop_filter_map("a problem in which some joint moves", |(rows, limits, h, joints)| {
            let (v, rest) = limits.split_at(joints);
            let (a, j) = rest.split_at(joints);
            Problem::new(&rows, joints, v, a, j).ok().map(|p| (p, h))
        })
}

fn scale_of(values: &[f64]) -> f64 {
    values.iter().fold(1.0f64, |m, v| m.max(v.abs()))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn spline_interpolates_is_clamped_and_continuous((problem, h) in problems()) {
        let tr = Trajectory::new(&problem, &h, &[]).unwrap();
        let n = problem.n_knots();
        let via_knots: Vec<usize> = std::iter::once(0).chain(2..n - 2).chain(std::iter::once(n - 1)).collect();
        for j in 0..problem.n_joints() {
            let q = problem.joint_waypoints(j);
            let tol = 1e-9 * scale_of(&tr.joint_knot_positions(j)).max(scale_of(&tr.joint_knot_accelerations(j)));
            for (p, &k) in via_knots.iter().enumerate() {
                let at = tr.state(j, tr.knot_times()[k]).unwrap().position;
                prop_assert!((at - q[p]).abs() <= 1e-9 * scale_of(q), "joint {} point {}", j, p);
            }
            for t in [0.0, tr.duration()] {
                let s = tr.state(j, t).unwrap();
                prop_assert!(s.velocity.abs() <= tol && s.acceleration.abs() <= tol);
            }
            // Continuity: the dense reference's pieces meet, and ours equals the reference.
            let pieces = dense_spline(&problem, j, &h);
            for (i, c) in pieces.iter().enumerate() {
                let mid = dense_state(c, 0.5 * h[i]);
                let ours = tr.state(j, tr.knot_times()[i] + 0.5 * h[i]).unwrap();
                prop_assert!((ours.position - mid[0]).abs() <= 1e-7 * (1.0 + mid[0].abs()));
                prop_assert!((ours.velocity - mid[1]).abs() <= 1e-6 * (1.0 + mid[1].abs()));
                if i + 1 < pieces.len() {
                    let (end, start) = (dense_state(c, h[i]), dense_state(&pieces[i + 1], 0.0));
                    for d in 0..3 {
                        prop_assert!((end[d] - start[d]).abs() <= 1e-6 * (1.0 + end[d].abs()), "derivative {} at knot {}", d, i + 1);
                    }
                }
            }
        }
    }

    #[test]
    fn exact_peaks_match_dense_sampling_and_scale((problem, h) in problems(), s in 0.2f64..5.0) {
        let mut evaluator = Evaluator::new(&problem);
        let peaks = evaluator.peaks(&problem, &h, &[]).clone();
        let scaled: Vec<f64> = h.iter().map(|x| x * s).collect();
        let peaks_scaled = evaluator.peaks(&problem, &scaled, &[]).clone();
        for j in 0..problem.n_joints() {
            let sampled = sampled_peaks(&problem, j, &h, 400);
            let exact = [peaks.joints[j].velocity, peaks.joints[j].acceleration, peaks.joints[j].jerk];
            for q in 0..3 {
                prop_assert!(exact[q] >= sampled[q] * (1.0 - 1e-7) - 1e-9, "quantity {} joint {}", q, j);
                prop_assert!(exact[q] <= sampled[q] * (1.0 + 1e-3) + 1e-9, "quantity {} joint {}: {} vs {}", q, j, exact[q], sampled[q]);
            }
            let (b, p) = (peaks.joints[j], peaks_scaled.joints[j]);
            prop_assert!((p.velocity * s - b.velocity).abs() <= 1e-9 * (1.0 + b.velocity));
            prop_assert!((p.acceleration * s * s - b.acceleration).abs() <= 1e-9 * (1.0 + b.acceleration));
            prop_assert!((p.jerk * s * s * s - b.jerk).abs() <= 1e-9 * (1.0 + b.jerk));
        }
    }

    #[test]
    fn every_search_result_is_feasible((problem, _h) in problems(), seed in 0u64..1000) {
        let config = HarmonyConfig { iterations: 1_000, seed, ..HarmonyConfig::default() };
        let r = harmony_search(&problem, &config, ConstraintHandling::TimeScaling, &Control::default()).unwrap();
        let mut evaluator = Evaluator::new(&problem);
        let (v, a, j) = evaluator.peaks(&problem, &r.intervals, &[]).limit_ratios(&problem);
        prop_assert!(v.max(a).max(j) <= 1.0 + 1e-12);
        for joint in 0..problem.n_joints() {
            let sampled = sampled_peaks(&problem, joint, &r.intervals, 200);
            let limits = [problem.max_velocity()[joint], problem.max_acceleration()[joint], problem.max_jerk()[joint]];
            for q in 0..3 {
                prop_assert!(sampled[q] <= limits[q] * (1.0 + 1e-9), "joint {} quantity {}", joint, q);
            }
        }
    }
}
