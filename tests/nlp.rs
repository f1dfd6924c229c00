//! The per-interval constraint vector for SLSQP: its signs agree with the exact peaks, and
//! its exact Jacobian (forward-mode dual numbers) agrees with finite differences.

use crate::common::{moved_vias, random_problem, with_moving_ends, with_tolerance};
use hstraj::nlp::{constraint_count, NlpEvaluator};
use hstraj::paper::paper_problem;
use hstraj::Evaluator;

fn cases() -> Vec<(hstraj::Problem, Vec<f64>)> {
    let mut out = vec![(paper_problem(), vec![0.7, 2.1, 3.0, 1.8, 0.9])];
    // With position limits the spline overshoots (the paper's optimum passes 2 degrees over).
    let lower: Vec<f64> = (0..6)
        .map(|j| paper_problem().joint_waypoints(j).iter().cloned().fold(f64::INFINITY, f64::min) - 2.0)
        .collect();
    let upper: Vec<f64> = (0..6)
        .map(|j| paper_problem().joint_waypoints(j).iter().cloned().fold(f64::NEG_INFINITY, f64::max) + 2.0)
        .collect();
    out.push((paper_problem().with_position_limits(&lower, &upper).unwrap(), vec![0.7, 2.1, 3.0, 1.8, 0.9]));
    for (seed, (joints, points)) in [(1, 2), (3, 4), (6, 7), (2, 12)].into_iter().enumerate() {
        out.push(random_problem(100 + seed as u64, joints, points));
    }
    // Free knots: the vector is every interval, then the free positions (near the default
    // ones, moved so that the spline is not the default one).
    for (problem, counts) in [(paper_problem(), vec![1, 2, 1]), (random_problem(120, 3, 3).0, vec![2, 1])] {
        let problem = problem.with_free_knots(&counts).unwrap();
        let mut z: Vec<f64> = (0..problem.n_intervals()).map(|i| 0.5 + 0.1 * (i % 5) as f64).collect();
        z.extend(problem.default_free_positions().iter().enumerate().map(|(i, q)| q + 3.0 * ((i % 7) as f64 - 3.0)));
        out.push((problem, z));
    }
    // In motion at both ends (`ends`), without and with free knots.
    out.push((with_moving_ends(paper_problem(), 3), vec![0.3, 2.1, 3.0, 1.8, 0.4]));
    let problem = with_moving_ends(random_problem(130, 3, 4).0, 4).with_free_knots(&[1, 0, 2]).unwrap();
    let mut z: Vec<f64> = (0..problem.n_intervals()).map(|i| 0.5 + 0.1 * (i % 5) as f64).collect();
    z.extend(problem.default_free_positions().iter().enumerate().map(|(i, q)| q + 3.0 * ((i % 7) as f64 - 3.0)));
    out.push((problem, z));
    // Via tolerances, at the intermediate via-points and (with free knots) at the ends.
    let problem = with_tolerance(paper_problem(), 0.05, false);
    out.push((problem.clone(), [vec![0.7, 2.1, 3.0, 1.8, 0.9], moved_vias(&problem)].concat()));
    let problem = with_tolerance(random_problem(140, 3, 4).0.with_free_knots(&[1, 0, 2]).unwrap(), 2.0, true);
    let mut z: Vec<f64> = (0..problem.n_intervals()).map(|i| 0.5 + 0.1 * (i % 5) as f64).collect();
    z.extend(problem.default_free_positions().iter().enumerate().map(|(i, q)| q + 3.0 * ((i % 7) as f64 - 3.0)));
    z.extend(moved_vias(&problem));
    out.push((problem, z));
    out
}

/// A finite-difference step for variable k: relative for intervals, at least 0.1 x that for
/// positions near zero.
fn step(relative: f64, z: &[f64], k: usize) -> f64 {
    relative * z[k].abs().max(0.1)
}

#[test]
fn constraints_are_nonnegative_exactly_when_the_limits_hold() {
    for (problem, z) in cases() {
        let mut constraints = NlpEvaluator::new(&problem);
        let mut evaluator = Evaluator::new(&problem);
        let mut g = vec![0.0; constraint_count(&problem)];
        let (h, free) = z.split_at(problem.n_intervals());
        let scale = evaluator.score(&problem, h, free).scale;
        for factor in [0.97, 1.0, 1.03] {
            let mut x: Vec<f64> = h.iter().map(|v| v * scale * factor).collect();
            let peaks = evaluator.peaks_with_positions(&problem, &x, free).clone();
            x.extend_from_slice(free);
            constraints.values(&problem, &x, &mut g);
            let lowest = g.iter().cloned().fold(f64::INFINITY, f64::min);
            let (v, a, j) = peaks.limit_ratios(&problem);
            // The smallest entry is 1 - the worst kinematic ratio, or the smallest distance
            // inside the position limits relative to the joint's range.
            let position_slack = problem.position_limits().map_or(f64::INFINITY, |limits| {
                (0..problem.n_joints())
                    .map(|j| {
                        let (low, high) = peaks.position_range[j];
                        let range = limits.upper[j] - limits.lower[j];
                        ((limits.upper[j] - high) / range).min((low - limits.lower[j]) / range)
                    })
                    .fold(f64::INFINITY, f64::min)
            });
            let expected = (1.0 - v.max(a).max(j)).min(position_slack);
            assert!((lowest - expected).abs() < 1e-9, "factor {factor}: {lowest} vs {expected}");
        }
    }
}

#[test]
fn jacobian_agrees_with_forward_differences() {
    for (problem, h) in cases() {
        let count = constraint_count(&problem);
        let dim = h.len();
        let mut constraints = NlpEvaluator::new(&problem);
        let mut jacobian = vec![0.0; count * dim];
        constraints.jacobian(&problem, &h, &mut jacobian);
        let (mut base, mut moved) = (vec![0.0; count], vec![0.0; count]);
        constraints.values(&problem, &h, &mut base);
        for k in 0..dim {
            let step = step(1e-7, &h, k);
            let mut x = h.clone();
            x[k] += step;
            constraints.values(&problem, &x, &mut moved);
            for c in 0..count {
                let forward = (moved[c] - base[c]) / step;
                let ours = jacobian[c * dim + k];
                // Entries with a kink (|v| of an interior extremum at a sign change) are rare
                // at random points; a forward difference is accurate to ~1e-6 elsewhere.
                assert!(
                    (forward - ours).abs() <= 1e-5 * (1.0 + ours.abs()),
                    "entry {c}, interval {k}: {ours} vs {forward}"
                );
            }
        }
    }
}

#[test]
fn exact_jacobian_agrees_with_central_differences_closely() {
    for (problem, h) in cases() {
        let (count, dim) = (constraint_count(&problem), h.len());
        let mut constraints = NlpEvaluator::new(&problem);
        let mut jacobian = vec![0.0; count * dim];
        constraints.jacobian(&problem, &h, &mut jacobian);
        let (mut plus, mut minus) = (vec![0.0; count], vec![0.0; count]);
        for k in 0..dim {
            let step = step(1e-5, &h, k);
            let mut x = h.clone();
            x[k] = h[k] + step;
            constraints.values(&problem, &x, &mut plus);
            x[k] = h[k] - step;
            constraints.values(&problem, &x, &mut minus);
            for c in 0..count {
                let central = (plus[c] - minus[c]) / (2.0 * step);
                let exact = jacobian[c * dim + k];
                assert!(
                    (central - exact).abs() <= 1e-7 * (1.0 + exact.abs()),
                    "entry {c}, interval {k}: {exact} vs {central}"
                );
            }
        }
    }
}

#[test]
fn objective_gradient_agrees_with_central_differences() {
    use hstraj::evaluate::objective_at;
    use hstraj::Objective;
    for (problem, z) in cases() {
        let problem = problem.with_objective(Objective { time_weight: 1.0, jerk_weight: 0.03 }).unwrap();
        let n = problem.n_intervals();
        let (h, free) = z.split_at(n);
        // The objective through the peak pass (another formula for the jerk integral).
        let mut evaluator = Evaluator::new(&problem);
        let mut through_peaks = |z: &[f64]| {
            let (h, free) = z.split_at(n);
            objective_at(&problem, &evaluator.peaks(&problem, h, free).clone(), h)
        };
        let mut gradient = vec![0.0; z.len()];
        let value = NlpEvaluator::new(&problem).objective_and_gradient(&problem, &z, &mut gradient);
        let reference = through_peaks(&z);
        assert!((value - reference).abs() <= 1e-12 * reference, "{value} vs {reference} ({} {})", h.len(), free.len());
        for k in 0..z.len() {
            let step = step(1e-5, &z, k);
            let mut x = z.clone();
            x[k] = z[k] + step;
            let plus = through_peaks(&x);
            x[k] = z[k] - step;
            let minus = through_peaks(&x);
            let central = (plus - minus) / (2.0 * step);
            assert!(
                (central - gradient[k]).abs() <= 1e-6 * (1.0 + gradient[k].abs()),
                "variable {k}: {} vs {central}",
                gradient[k]
            );
        }
    }
}
