//! The spline against its definition and against an independent dense formulation.

use crate::common::{dense_spline, dense_state, random_problem, sampled_peaks};
use hstraj::paper::paper_problem;
use hstraj::{Evaluator, Trajectory};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// Joint-count / via-point-count grid the tests sweep, the paper's size included.
fn cases() -> Vec<(hstraj::Problem, Vec<f64>)> {
    let mut out = vec![(paper_problem(), vec![0.7, 2.1, 3.0, 1.8, 0.9])];
    let mut seed = 1;
    for joints in [1, 2, 6, 7] {
        for points in [2, 3, 4, 5, 8, 20] {
            out.push(random_problem(seed, joints, points));
            seed += 1;
        }
    }
    out
}

#[test]
fn passes_through_every_via_point() {
    for (problem, h) in cases() {
        let tr = Trajectory::new(&problem, &h, &[]).unwrap();
        let n = problem.n_knots();
        let via_knots: Vec<usize> = std::iter::once(0).chain(2..n - 2).chain(std::iter::once(n - 1)).collect();
        for j in 0..problem.n_joints() {
            for (p, &k) in via_knots.iter().enumerate() {
                let q = tr.state(j, tr.knot_times()[k]).unwrap().position;
                assert!(close(q, problem.joint_waypoints(j)[p], 1e-10), "joint {j} point {p}: {q}");
            }
        }
    }
}

#[test]
fn velocity_and_acceleration_are_zero_at_both_ends() {
    for (problem, h) in cases() {
        let tr = Trajectory::new(&problem, &h, &[]).unwrap();
        for j in 0..problem.n_joints() {
            for t in [0.0, tr.duration()] {
                let s = tr.state(j, t).unwrap();
                let scale = problem.joint_waypoints(j).iter().fold(1.0f64, |m, q| m.max(q.abs()));
                assert!(s.velocity.abs() < 1e-10 * scale, "joint {j} t {t}: v {}", s.velocity);
                assert!(s.acceleration.abs() < 1e-10 * scale, "joint {j} t {t}: a {}", s.acceleration);
            }
        }
    }
}

#[test]
fn position_velocity_acceleration_continuous_at_knots() {
    for (problem, h) in cases() {
        let tr = Trajectory::new(&problem, &h, &[]).unwrap();
        for j in 0..problem.n_joints() {
            for k in 1..problem.n_knots() - 1 {
                let t = tr.knot_times()[k];
                let eps = 1e-7 * t;
                let (before, at) = (tr.state(j, t - eps).unwrap(), tr.state(j, t).unwrap());
                // Across eps the position moves by v eps and the velocity by a eps: compare
                // the left state carried forward by its own Taylor step to the right state.
                let moved = before.position + before.velocity * eps + 0.5 * before.acceleration * eps * eps;
                assert!(close(moved, at.position, 1e-9), "position jump at knot {k}");
                assert!(
                    close(before.velocity + before.acceleration * eps, at.velocity, 1e-7),
                    "velocity jump at knot {k}"
                );
                assert!(
                    close(before.acceleration + before.jerk * eps, at.acceleration, 1e-7),
                    "acceleration jump at knot {k}"
                );
            }
        }
    }
}

#[test]
fn agrees_with_the_dense_formulation() {
    for (problem, h) in cases() {
        let tr = Trajectory::new(&problem, &h, &[]).unwrap();
        for j in 0..problem.n_joints() {
            let pieces = dense_spline(&problem, j, &h);
            for (i, c) in pieces.iter().enumerate() {
                for frac in [0.0, 0.3, 0.77] {
                    let tau = frac * h[i];
                    let want = dense_state(c, tau);
                    let got = tr.state(j, tr.knot_times()[i] + tau).unwrap();
                    let scale = 1.0 + want[0].abs();
                    assert!((got.position - want[0]).abs() < 1e-8 * scale, "position, joint {j} interval {i}");
                    assert!((got.velocity - want[1]).abs() < 1e-7 * scale, "velocity, joint {j} interval {i}");
                    assert!((got.acceleration - want[2]).abs() < 1e-7 * scale, "acceleration, joint {j} interval {i}");
                    assert!((got.jerk - want[3]).abs() < 1e-6 * scale, "jerk, joint {j} interval {i}");
                }
            }
        }
    }
}

#[test]
fn exact_peaks_match_dense_sampling() {
    for (problem, h) in cases() {
        let mut evaluator = Evaluator::new(&problem);
        let peaks = evaluator.peaks(&problem, &h, &[]).clone();
        for j in 0..problem.n_joints() {
            let sampled = sampled_peaks(&problem, j, &h, 4000);
            let exact = [peaks.joints[j].velocity, peaks.joints[j].acceleration, peaks.joints[j].jerk];
            for q in 0..3 {
                // The exact peak bounds every sample and is approached by the samples.
                assert!(
                    exact[q] >= sampled[q] * (1.0 - 1e-9) - 1e-9,
                    "quantity {q} joint {j}: {} < {}",
                    exact[q],
                    sampled[q]
                );
                assert!(
                    exact[q] <= sampled[q] * (1.0 + 1e-5) + 1e-9,
                    "quantity {q} joint {j}: {} > {}",
                    exact[q],
                    sampled[q]
                );
            }
        }
    }
}

#[test]
fn sampled_derivatives_match_finite_differences() {
    let problem = paper_problem();
    let h = [0.7, 2.1, 3.0, 1.8, 0.9];
    let tr = Trajectory::new(&problem, &h, &[]).unwrap();
    let d = 1e-5;
    for j in 0..6 {
        for s in 1..200 {
            let t = tr.duration() * s as f64 / 200.0;
            let (lo, mid, hi) = (tr.state(j, t - d).unwrap(), tr.state(j, t).unwrap(), tr.state(j, t + d).unwrap());
            assert!(close((hi.position - lo.position) / (2.0 * d), mid.velocity, 1e-6), "v at {t}");
            assert!(close((hi.velocity - lo.velocity) / (2.0 * d), mid.acceleration, 1e-6), "a at {t}");
        }
    }
}

#[test]
fn time_scaling_law() {
    for (problem, h) in cases() {
        let mut evaluator = Evaluator::new(&problem);
        let base = evaluator.peaks(&problem, &h, &[]).clone();
        let base_knots = Trajectory::new(&problem, &h, &[]).unwrap();
        for s in [0.37, 2.5] {
            let scaled: Vec<f64> = h.iter().map(|x| x * s).collect();
            let peaks = evaluator.peaks(&problem, &scaled, &[]).clone();
            let tr = Trajectory::new(&problem, &scaled, &[]).unwrap();
            for j in 0..problem.n_joints() {
                let (b, p) = (base.joints[j], peaks.joints[j]);
                assert!(close(p.velocity, b.velocity / s, 1e-10));
                assert!(close(p.acceleration, b.acceleration / (s * s), 1e-10));
                assert!(close(p.jerk, b.jerk / (s * s * s), 1e-10));
                // Extra-knot positions do not change.
                for k in [1, problem.n_knots() - 2] {
                    assert!(close(tr.joint_knot_positions(j)[k], base_knots.joint_knot_positions(j)[k], 1e-10));
                }
            }
        }
    }
}

#[test]
fn scaled_shape_is_exactly_at_the_limits() {
    for (problem, h) in cases() {
        let mut evaluator = Evaluator::new(&problem);
        let score = evaluator.score(&problem, &h, &[]);
        let scaled: Vec<f64> = h.iter().map(|x| x * score.scale).collect();
        let peaks = evaluator.peaks(&problem, &scaled, &[]).clone();
        let (v, a, j) = peaks.limit_ratios(&problem);
        let worst = v.max(a).max(j);
        assert!(close(worst, 1.0, 1e-12), "worst ratio {worst}");
        assert!(close(score.total_time, scaled.iter().sum(), 1e-12));
    }
}

#[test]
fn long_splines_whose_minors_leave_the_f64_range_still_agree_with_the_dense_formulation() {
    // 150 via-points: the leading principal minors of the system grow like pivot^150, far
    // beyond 1e308 for long intervals and below 1e-308 for short ones, so the factorisation's
    // rescaling is exercised both ways.
    for interval in [1e-3, 50.0] {
        let (problem, _) = crate::common::random_problem(77, 2, 150);
        let h: Vec<f64> = (0..problem.n_intervals()).map(|i| interval * (1.0 + 0.3 * ((i % 5) as f64))).collect();
        let tr = Trajectory::new(&problem, &h, &[]).unwrap();
        for j in 0..problem.n_joints() {
            let pieces = dense_spline(&problem, j, &h);
            for (i, c) in pieces.iter().enumerate().step_by(7) {
                let want = dense_state(c, 0.5 * h[i]);
                let got = tr.state(j, tr.knot_times()[i] + 0.5 * h[i]).unwrap();
                assert!(
                    (got.position - want[0]).abs() <= 1e-7 * (1.0 + want[0].abs()),
                    "h {interval}, joint {j}, interval {i}"
                );
                assert!(
                    (got.acceleration - want[2]).abs() <= 1e-6 * (1.0 + want[2].abs()),
                    "h {interval}, joint {j}, interval {i}"
                );
            }
        }
    }
}
