//! Free knots: the core's spline against the spec's conditions solved densely (knot layout
//! written out from the spec, 4 coefficients per interval, nalgebra LU), its peaks against
//! dense sampling, the time scaling with free positions, and a search over them.

use crate::common::{dense_spline_through, dense_state, random_problem, spec_knots};
use hstraj::paper::paper_problem;
use hstraj::{harmony_search, ConstraintHandling, Control, Evaluator, HarmonyConfig, Problem, Trajectory};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// A problem with free knots, its counts, intervals and free positions.
type Case = (Problem, Vec<usize>, Vec<f64>, Vec<f64>);

/// Random problems with free knots, random intervals and random free positions.
fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    let mut seed = 500;
    for joints in [1, 2, 6] {
        for points in [2, 3, 4, 6] {
            let mut layouts: Vec<Vec<usize>> = (0..=3).map(|e| vec![e; points - 1]).collect();
            layouts.push((0..points - 1).map(|i| (i * 2 + 1) % 4).collect()); // uneven counts
            for counts in layouts {
                seed += 1;
                let (problem, _) = random_problem(seed, joints, points);
                let problem = problem.with_free_knots(&counts).unwrap();
                let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
                let h: Vec<f64> = (0..problem.n_intervals()).map(|_| rng.random_range(0.2..2.0)).collect();
                let free: Vec<f64> = (0..problem.n_free() * joints).map(|_| rng.random_range(-180.0..180.0)).collect();
                out.push((problem, counts, h, free));
            }
        }
    }
    out
}

#[test]
fn the_layout_follows_the_spec() {
    let p = paper_problem().with_free_knots(&[2, 2, 2]).unwrap();
    assert_eq!(p.n_knots(), 4 + 2 + 2 * 3);
    assert_eq!(p.n_intervals(), p.n_knots() - 1);
    assert_eq!(p.n_variables(), p.n_intervals() + 6 * 6);
    use hstraj::problem::KnotKind::{Extra as X, Free as F, Via as V};
    assert_eq!(p.knot_kinds(), &[V(0), X, F(0), F(1), V(1), F(2), F(3), V(2), F(4), F(5), X, V(3)]);
    assert!(paper_problem().with_free_knots(&[1, 1]).is_err());
    assert!(paper_problem().with_free_knots(&[1, 1, 1001]).is_err());
}

#[test]
fn knots_and_states_match_the_dense_formulation() {
    for (problem, counts, h, free) in cases() {
        let tr = Trajectory::new(&problem, &h, &free).unwrap();
        for j in 0..problem.n_joints() {
            let knots = spec_knots(&problem, j, &counts, &free);
            assert_eq!(knots.len(), problem.n_knots());
            let pieces = dense_spline_through(&knots, &h);
            let scale = knots.iter().flatten().fold(1.0f64, |m, q| m.max(q.abs()));
            let (q, a) = (tr.joint_knot_positions(j), tr.joint_knot_accelerations(j));
            for (k, piece) in pieces.iter().enumerate() {
                let dense = dense_state(piece, 0.0);
                assert!(
                    close(q[k], dense[0], 1e-8 * scale),
                    "{counts:?} joint {j} knot {k}: q {} vs {}",
                    q[k],
                    dense[0]
                );
                assert!(
                    close(a[k], dense[2], 1e-7 * scale),
                    "{counts:?} joint {j} knot {k}: a {} vs {}",
                    a[k],
                    dense[2]
                );
                if let Some(given) = knots[k] {
                    assert!(close(q[k], given, 1e-10), "{counts:?} joint {j} knot {k} does not pass its position");
                }
                // Inside the interval too, through the core's sampling.
                let tau = 0.37 * h[k];
                let state = tr.state(j, tr.knot_times()[k] + tau).unwrap();
                let dense = dense_state(piece, tau);
                for (got, want) in [state.position, state.velocity, state.acceleration, state.jerk].iter().zip(dense) {
                    assert!(close(*got, want, 1e-7 * scale), "{counts:?} joint {j} interval {k}: {got} vs {want}");
                }
            }
        }
    }
}

#[test]
fn peaks_match_dense_sampling() {
    for (problem, counts, h, free) in cases().into_iter().step_by(3) {
        let peaks = Evaluator::new(&problem).peaks_with_positions(&problem, &h, &free).clone();
        for j in 0..problem.n_joints() {
            let pieces = dense_spline_through(&spec_knots(&problem, j, &counts, &free), &h);
            let mut sampled = [0.0f64; 3];
            for (c, &hi) in pieces.iter().zip(&h) {
                for s in 0..=2000 {
                    let st = dense_state(c, hi * s as f64 / 2000.0);
                    sampled[0] = sampled[0].max(st[1].abs());
                    sampled[1] = sampled[1].max(st[2].abs());
                    sampled[2] = sampled[2].max(st[3].abs());
                }
            }
            let exact = [peaks.joints[j].velocity, peaks.joints[j].acceleration, peaks.joints[j].jerk];
            for (q, (&e, &s)) in exact.iter().zip(&sampled).enumerate() {
                // Sampling never exceeds the exact peak, and comes within its grid's reach.
                assert!(s <= e * (1.0 + 1e-9) + 1e-9, "{counts:?} joint {j} quantity {q}: sampled {s} > exact {e}");
                assert!(s >= e * (1.0 - 1e-4), "{counts:?} joint {j} quantity {q}: sampled {s} << exact {e}");
            }
        }
    }
}

#[test]
fn time_scaling_keeps_free_positions_and_lands_on_a_limit() {
    for (problem, _, h, free) in cases().into_iter().step_by(2) {
        let mut evaluator = Evaluator::new(&problem);
        let score = evaluator.score(&problem, &h, &free);
        let scaled: Vec<f64> = h.iter().map(|x| x * score.scale).collect();
        let peaks = evaluator.peaks(&problem, &scaled, &free).clone();
        let (v, a, j) = peaks.limit_ratios(&problem);
        assert!((v.max(a).max(j) - 1.0).abs() < 1e-9, "worst ratio {}", v.max(a).max(j));
        assert!((score.total_time - scaled.iter().sum::<f64>()).abs() < 1e-9 * score.total_time);
    }
}

#[test]
fn harmony_search_over_free_knots_returns_a_feasible_motion() {
    let problem = paper_problem().with_free_knots(&[1, 1, 1]).unwrap();
    let config = HarmonyConfig { iterations: 50_000, ..HarmonyConfig::default() };
    let r = harmony_search(&problem, &config, ConstraintHandling::TimeScaling, &Control::default()).unwrap();
    assert_eq!(r.intervals.len(), problem.n_intervals());
    assert_eq!(r.free_positions.len(), problem.n_free() * 6);
    let peaks = Evaluator::new(&problem).peaks(&problem, &r.intervals, &r.free_positions).clone();
    assert!(peaks.feasible(&problem), "violation {}", peaks.max_violation(&problem));
    assert!((r.intervals.iter().sum::<f64>() - r.score.total_time).abs() < 1e-12 * r.score.total_time);
}

#[test]
fn the_free_knot_range_states_the_maximum_and_is_the_errors() {
    use hstraj::problem::{FREE_KNOTS_RANGE, MAX_FREE_KNOTS_PER_INTERVAL};
    assert_eq!(FREE_KNOTS_RANGE, format!("[0, {MAX_FREE_KNOTS_PER_INTERVAL}]"));
    let err = paper_problem().with_free_knots(&[0, MAX_FREE_KNOTS_PER_INTERVAL + 1, 0]).unwrap_err();
    assert_eq!(err.to_string(), format!("free_knots[1] must be in {FREE_KNOTS_RANGE}, got 1001"));
}
