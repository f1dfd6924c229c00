//! The simultaneous formulation: at the spline of a decision vector its equations hold and
//! its limits read what the exact peaks say; its certificates are exact (a quadratic or cubic
//! is certified if and only if dense sampling finds it nonnegative); its Jacobian and its
//! Hessian of the Lagrangian agree with central differences.

use crate::common::{moved_vias, random_problem, with_moving_ends, with_tolerance};
use hstraj::paper::paper_problem;
use hstraj::simultaneous::{certify_cubic, SimultaneousNlp};
use hstraj::{Evaluator, Objective, Problem};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

fn with_limits(problem: Problem, margin: f64) -> Problem {
    let nj = problem.n_joints();
    let lower: Vec<f64> =
        (0..nj).map(|j| problem.joint_waypoints(j).iter().cloned().fold(f64::INFINITY, f64::min) - margin).collect();
    let upper: Vec<f64> = (0..nj)
        .map(|j| problem.joint_waypoints(j).iter().cloned().fold(f64::NEG_INFINITY, f64::max) + margin)
        .collect();
    problem.with_position_limits(&lower, &upper).unwrap()
}

/// Problems and decision vectors `[h; free]`: without and with free knots, position limits
/// and a jerk weight.
fn cases() -> Vec<(Problem, Vec<f64>)> {
    let paper_h = vec![0.7, 2.1, 3.0, 1.8, 0.9];
    let mut out = vec![(paper_problem(), paper_h.clone()), (with_limits(paper_problem(), 2.0), paper_h.clone())];
    for (seed, (joints, points)) in [(1, 2), (3, 4), (2, 7)].into_iter().enumerate() {
        out.push(random_problem(300 + seed as u64, joints, points));
    }
    let jerk = paper_problem().with_objective(Objective { time_weight: 1.0, jerk_weight: 0.01 }).unwrap();
    out.push((jerk, paper_h.clone()));
    for (problem, counts) in
        [(paper_problem(), vec![1, 2, 1]), (with_limits(random_problem(320, 3, 3).0, 5.0), vec![2, 1])]
    {
        let problem = problem.with_free_knots(&counts).unwrap();
        let mut z: Vec<f64> = (0..problem.n_intervals()).map(|i| 0.5 + 0.1 * (i % 5) as f64).collect();
        z.extend(problem.default_free_positions().iter().enumerate().map(|(i, q)| q + 3.0 * ((i % 7) as f64 - 3.0)));
        out.push((problem, z));
    }
    // In motion at both ends (`ends`): without and with free knots and position limits.
    // Their end intervals short: a long one carries the start velocity past its limit.
    out.push((with_moving_ends(paper_problem(), 1), vec![0.1, 2.1, 3.0, 1.8, 0.1]));
    let problem =
        with_moving_ends(with_limits(random_problem(330, 3, 4).0, 5.0), 2).with_free_knots(&[1, 0, 2]).unwrap();
    let mut z: Vec<f64> = (0..problem.n_intervals()).map(|i| 0.5 + 0.1 * (i % 5) as f64).collect();
    let last = z.len() - 1;
    (z[0], z[last]) = (0.02, 0.02);
    z.extend(problem.default_free_positions().iter().enumerate().map(|(i, q)| q + 3.0 * ((i % 7) as f64 - 3.0)));
    out.push((problem, z));
    // Via tolerances (the positions there are variables): interior ones with position
    // limits; tolerant ends of a path of two via-points in motion (its interval between the
    // extra knots has `MAX_LOCAL` variables); free knots with tolerant ends.
    let problem = with_tolerance(with_limits(paper_problem(), 2.0), 0.05, false);
    out.push((problem.clone(), [paper_h.clone(), moved_vias(&problem)].concat()));
    let problem = with_tolerance(with_limits(with_moving_ends(random_problem(340, 3, 2).0, 3), 40.0), 2.0, true);
    out.push((problem.clone(), [vec![0.02, 1.5, 0.02], moved_vias(&problem)].concat()));
    let problem = with_tolerance(paper_problem().with_free_knots(&[1, 0, 2]).unwrap(), 0.03, true);
    let mut z: Vec<f64> = (0..problem.n_intervals()).map(|i| 0.5 + 0.1 * (i % 5) as f64).collect();
    z.extend(problem.default_free_positions().iter().enumerate().map(|(i, q)| q + 3.0 * ((i % 7) as f64 - 3.0)));
    z.extend(moved_vias(&problem));
    out.push((problem, z));
    out
}

/// `x` moved off the spline a little (so that no equation holds by construction) and away
/// from zero certificates.
fn perturbed(x: &[f64], seed: u64) -> Vec<f64> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    x.iter().map(|&v| v * (1.0 + rng.random_range(-0.05..0.05)) + rng.random_range(-0.01..0.01)).collect()
}

#[test]
fn at_the_spline_the_equations_hold_and_the_limits_read_the_peaks() {
    for (problem, z) in cases() {
        let nlp = SimultaneousNlp::new(&problem);
        let x = nlp.start(&z).unwrap();
        let mut g = vec![0.0; nlp.n_constraints()];
        nlp.constraints(&x, &mut g);
        let (nj, n) = (problem.n_joints(), problem.n_knots());
        let continuity = (n - 2) * nj;
        assert!(g[..continuity].iter().all(|r| r.abs() < 1e-9), "continuity residuals {:?}", &g[..continuity]);
        // The start velocities and jerks, over their limits, against the exact peaks.
        let (h, free) = z.split_at(problem.n_intervals());
        let peaks = Evaluator::new(&problem).peaks_with_positions(&problem, h, free).clone();
        for j in 0..nj {
            let jerk = (0..n - 1).map(|i| g[continuity + (i * nj + j) * 6 + 1].abs()).fold(0.0, f64::max);
            let want = peaks.joints[j].jerk / problem.max_jerk()[j];
            assert!((jerk - want).abs() < 1e-9 * want.max(1.0), "joint {j}: jerk {jerk} vs {want}");
            let knot_velocity = (0..n - 1).map(|i| g[continuity + (i * nj + j) * 6].abs()).fold(0.0, f64::max);
            assert!(knot_velocity <= peaks.joints[j].velocity / problem.max_velocity()[j] + 1e-9);
        }
    }
}

#[test]
fn the_start_certifies_every_limit_of_a_feasible_motion_and_the_objective_is_the_reduced_one() {
    for (problem, z) in cases() {
        let nlp = SimultaneousNlp::new(&problem);
        let (h, free) = z.split_at(problem.n_intervals());
        // Scaled to feasibility for the kinematic limits (times 1.01, so that no limit is
        // active and every certificate has room).
        let score = Evaluator::new(&problem).score(&problem, h, free);
        let mut scaled = z.clone();
        for v in &mut scaled[..problem.n_intervals()] {
            *v *= score.scale * 1.01;
        }
        let x = nlp.start(&scaled).unwrap();
        let mut g = vec![0.0; nlp.n_constraints()];
        nlp.constraints(&x, &mut g);
        let (lower, upper) = nlp.constraint_bounds();
        let position_ok = score.violation == 0.0;
        let (lx, ux) = nlp.variable_bounds(0.0);
        assert!(x.iter().zip(&lx).zip(&ux).all(|((v, lo), hi)| v >= lo && v <= hi));
        let continuity = (problem.n_knots() - 2) * problem.n_joints();
        let kinematic_rows = continuity + 6 * problem.n_intervals() * problem.n_joints();
        for (row, ((&value, &lo), &hi)) in g.iter().zip(lower).zip(upper).enumerate() {
            if row < kinematic_rows || position_ok {
                assert!(value >= lo - 1e-9 && value <= hi + 1e-9, "row {row}: {value} not in [{lo}, {hi}]");
            }
        }
        let reduced = problem.objective().time_weight
            * problem.n_joints() as f64
            * scaled[..problem.n_intervals()].iter().sum::<f64>();
        if problem.objective().is_minimum_time() {
            assert!((nlp.objective(&x) - reduced).abs() < 1e-12 * reduced);
        } else {
            assert!(nlp.objective(&x) > reduced);
        }
    }
}

/// Minimum of `p` over [0, 1] by dense sampling.
fn sampled_min(p: &[f64]) -> f64 {
    (0..=20_000)
        .map(|k| {
            let s = k as f64 / 20_000.0;
            p.iter().rev().fold(0.0, |acc, &c| acc * s + c)
        })
        .fold(f64::INFINITY, f64::min)
}

fn certificate_margin(p: [f64; 4], b1: f64, b2: f64) -> f64 {
    let alpha0 = p[1] + p[0] - 2.0 * b1;
    let alpha2 = p[3] + b2;
    let alpha1 = (p[2] + 2.0 * b1 - b2) / 2.0;
    [p[0], p[0] * b2 - b1 * b1, alpha0, alpha2, alpha0 * alpha2 - alpha1 * alpha1, b2]
        .into_iter()
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn the_cubic_certificate_holds_exactly_where_the_cubic_is_nonnegative() {
    // Lukacs: p >= 0 on [0, 1] iff p = s sigma1 + (1 - s) sigma2 with sums of squares. The
    // grid start finds a certificate for clearly positive cubics; no certificate exists for
    // a cubic that dips below zero (the constraints would then be infeasible).
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let (mut positive, mut negative) = (0, 0);
    for _ in 0..400 {
        let p = [
            rng.random_range(0.0..1.0),
            rng.random_range(-3.0..3.0),
            rng.random_range(-3.0..3.0),
            rng.random_range(-3.0..3.0),
        ];
        let low = sampled_min(&p);
        let (b1, b2) = certify_cubic(p);
        let margin = certificate_margin(p, b1, b2);
        if low > 0.02 {
            positive += 1;
            assert!(margin >= 0.0, "{p:?}: min {low} but margin {margin}");
        }
        if low < -1e-6 {
            negative += 1;
            // Any certificate would prove p >= 0: none of a fine grid, nor the best found, is one.
            assert!(margin < 0.0, "{p:?}: min {low} but certified");
            for i in 0..=40 {
                for k in 0..=40 {
                    let (b1, b2) = (-6.0 + 12.0 * i as f64 / 40.0, 12.0 * k as f64 / 40.0);
                    assert!(certificate_margin(p, b1, b2) < 0.0);
                }
            }
        }
    }
    assert!(positive > 50 && negative > 50, "{positive} positive, {negative} negative");
}

#[test]
fn the_jacobian_agrees_with_central_differences() {
    for (problem, z) in cases() {
        let nlp = SimultaneousNlp::new(&problem);
        let x = perturbed(&nlp.start(&z).unwrap(), 1);
        let (rows, cols) = nlp.jacobian_structure();
        let mut values = vec![0.0; rows.len()];
        nlp.jacobian_values(&x, &mut values);
        let m = nlp.n_constraints();
        let mut dense = vec![0.0; m * nlp.n_variables()];
        for ((&r, &c), &v) in rows.iter().zip(cols).zip(&values) {
            dense[r * nlp.n_variables() + c] += v;
        }
        let (mut plus, mut minus) = (vec![0.0; m], vec![0.0; m]);
        for k in 0..nlp.n_variables() {
            let step = 1e-6 * x[k].abs().max(1e-2);
            let mut xp = x.clone();
            xp[k] += step;
            nlp.constraints(&xp, &mut plus);
            xp[k] -= 2.0 * step;
            nlp.constraints(&xp, &mut minus);
            for r in 0..m {
                let fd = (plus[r] - minus[r]) / (2.0 * step);
                let exact = dense[r * nlp.n_variables() + k];
                assert!((fd - exact).abs() <= 1e-5 * (1.0 + exact.abs()), "row {r}, variable {k}: {exact} vs {fd}");
            }
        }
        // The objective's gradient too.
        let mut gradient = vec![0.0; nlp.n_variables()];
        nlp.objective_gradient(&x, &mut gradient);
        for k in 0..nlp.n_variables() {
            let step = 1e-6 * x[k].abs().max(1e-2);
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[k] += step;
            xm[k] -= step;
            let fd = (nlp.objective(&xp) - nlp.objective(&xm)) / (2.0 * step);
            assert!((fd - gradient[k]).abs() <= 1e-6 * (1.0 + fd.abs()), "variable {k}: {} vs {fd}", gradient[k]);
        }
    }
}

#[test]
fn the_hessian_of_the_lagrangian_agrees_with_central_differences_of_its_gradient() {
    for (problem, z) in cases() {
        let mut nlp = SimultaneousNlp::new(&problem);
        nlp.set_objective_unit(3.7);
        let x = perturbed(&nlp.start(&z).unwrap(), 2);
        let (n, m) = (nlp.n_variables(), nlp.n_constraints());
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let lambda: Vec<f64> = (0..m).map(|_| rng.random_range(-1.0..1.0)).collect();
        let sigma = 0.8;
        let (rows, cols) = nlp.hessian_structure();
        assert!(rows.iter().zip(cols).all(|(r, c)| r >= c), "lower triangle only");
        let mut seen = std::collections::HashSet::new();
        assert!(rows.iter().zip(cols).all(|p| seen.insert(p)), "each entry once");
        let mut values = vec![0.0; rows.len()];
        nlp.hessian_values(&x, sigma, &lambda, &mut values);
        let mut dense = vec![0.0; n * n];
        for ((&r, &c), &v) in rows.iter().zip(cols).zip(&values) {
            dense[r * n + c] = v;
            dense[c * n + r] = v;
        }
        // The gradient of the Lagrangian: sigma grad f + J^T lambda.
        let lagrangian_gradient = |x: &[f64]| {
            let mut out = vec![0.0; n];
            nlp.objective_gradient(x, &mut out);
            for v in &mut out {
                *v *= sigma;
            }
            let (jr, jc) = nlp.jacobian_structure();
            let mut jv = vec![0.0; jr.len()];
            nlp.jacobian_values(x, &mut jv);
            for ((&r, &c), &v) in jr.iter().zip(jc).zip(&jv) {
                out[c] += lambda[r] * v;
            }
            out
        };
        for k in 0..n {
            let step = 1e-6 * x[k].abs().max(1e-2);
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[k] += step;
            xm[k] -= step;
            let (gp, gm) = (lagrangian_gradient(&xp), lagrangian_gradient(&xm));
            for r in 0..n {
                let fd = (gp[r] - gm[r]) / (2.0 * step);
                let exact = dense[r * n + k];
                // Besides the truncation, the rounding of the gradient over the step (large
                // where a short end interval makes the gradient large).
                let rounding = 1e-13 * gp[r].abs().max(gm[r].abs()) / step;
                assert!(
                    (fd - exact).abs() <= 1e-5 * (1.0 + exact.abs()) + rounding,
                    "entry ({r}, {k}): {exact} vs {fd}"
                );
            }
        }
    }
}

#[test]
fn no_certificate_holds_on_an_interval_that_leaves_a_position_limit() {
    // The paper's problem with limits 2 degrees outside the via-points: at these intervals
    // some joints overshoot them between knots. On each interval and side, the element's
    // rows are all >= 0 for some (b1, b2) of a grid exactly where dense sampling of the
    // cubic stays within the limit.
    let problem = with_limits(paper_problem(), 2.0);
    let h = [0.7, 2.1, 3.0, 1.8, 0.9];
    let nlp = SimultaneousNlp::new(&problem);
    let layout = nlp.layout();
    let mut x = nlp.start(&h).unwrap();
    let trajectory = hstraj::Trajectory::new(&problem, &h, &[]).unwrap();
    let (nj, ni) = (problem.n_joints(), problem.n_intervals());
    let first_position_row = (problem.n_knots() - 2) * nj + 6 * ni * nj;
    let limits = problem.position_limits().unwrap().clone();
    let mut g = vec![0.0; nlp.n_constraints()];
    let (mut outside, mut inside) = (0, 0);
    for i in 0..ni {
        let t0 = trajectory.knot_times()[i];
        for j in 0..nj {
            let samples: Vec<f64> =
                (0..=2000).map(|k| trajectory.state(j, t0 + h[i] * k as f64 / 2000.0).unwrap().position).collect();
            for (side, upper) in [(0usize, true), (1, false)] {
                let within = if upper {
                    samples.iter().all(|&q| q <= limits.upper[j] - 1e-6)
                } else {
                    samples.iter().all(|&q| q >= limits.lower[j] + 1e-6)
                };
                let crosses = if upper {
                    samples.iter().any(|&q| q > limits.upper[j] + 1e-6)
                } else {
                    samples.iter().any(|&q| q < limits.lower[j] - 1e-6)
                };
                let b = layout.position_certificates + ((i * nj + j) * 2 + side) * 2;
                let row = first_position_row + ((i * nj + j) * 2 + side) * 5;
                // The grid, and the start's certificate (the grid is too coarse for cubics that
                // come near the limit).
                let start = nlp.start(&h).unwrap();
                x[b] = start[b];
                x[b + 1] = start[b + 1];
                nlp.constraints(&x, &mut g);
                let mut certified = g[row..row + 5].iter().all(|&v| v >= 0.0);
                for a in 0..=60 {
                    for c in 0..=60 {
                        x[b] = -3.0 + 6.0 * a as f64 / 60.0;
                        x[b + 1] = 6.0 * c as f64 / 60.0;
                        nlp.constraints(&x, &mut g);
                        certified |= g[row..row + 5].iter().all(|&v| v >= 0.0);
                    }
                }
                if crosses {
                    outside += 1;
                    assert!(!certified, "interval {i}, joint {j}, upper {upper}: certified but crosses");
                }
                if within {
                    inside += 1;
                    assert!(certified, "interval {i}, joint {j}, upper {upper}: within but not certified");
                }
            }
        }
    }
    assert!(outside >= 1 && inside > 40, "{outside} outside, {inside} inside");
}

#[test]
fn in_scaled_variables_the_derivatives_agree_with_central_differences_too() {
    use hstraj::interior::Nlp;
    use hstraj::simultaneous::BoundedNlp;
    for (problem, z) in cases().into_iter().skip(6) {
        let nlp = SimultaneousNlp::new(&problem);
        let mean = z[..problem.n_intervals()].iter().sum::<f64>() / problem.n_intervals() as f64;
        let bounded = BoundedNlp { nlp: &nlp, interval_floor: 1e-3 * mean, scale: nlp.variable_scale(mean) };
        assert!(bounded.scale.iter().all(|s| s.is_finite() && *s > 0.0));
        let x = perturbed(&nlp.start(&z).unwrap(), 4);
        let y = bounded.scaled(&x);
        let back = bounded.unscaled(&y);
        assert!(back.iter().zip(&x).all(|(a, b)| (a - b).abs() <= 1e-12 * b.abs().max(1.0)));
        let (n, m) = (nlp.n_variables(), nlp.n_constraints());
        let (rows, cols) = Nlp::jacobian_structure(&bounded);
        let mut values = vec![0.0; rows.len()];
        Nlp::jacobian_values(&bounded, &y, &mut values);
        let mut dense = vec![0.0; m * n];
        for ((&r, &c), &v) in rows.iter().zip(&cols).zip(&values) {
            dense[r * n + c] += v;
        }
        let mut gradient = vec![0.0; n];
        Nlp::gradient(&bounded, &y, &mut gradient);
        let (mut plus, mut minus) = (vec![0.0; m], vec![0.0; m]);
        for k in 0..n {
            let step = 1e-6 * y[k].abs().max(1e-2);
            let (mut yp, mut ym) = (y.clone(), y.clone());
            yp[k] += step;
            ym[k] -= step;
            Nlp::constraints(&bounded, &yp, &mut plus);
            Nlp::constraints(&bounded, &ym, &mut minus);
            for r in 0..m {
                let fd = (plus[r] - minus[r]) / (2.0 * step);
                let exact = dense[r * n + k];
                assert!((fd - exact).abs() <= 1e-5 * (1.0 + exact.abs()), "row {r}, variable {k}: {exact} vs {fd}");
            }
            let fd = (Nlp::objective(&bounded, &yp) - Nlp::objective(&bounded, &ym)) / (2.0 * step);
            assert!((fd - gradient[k]).abs() <= 1e-6 * (1.0 + fd.abs()), "variable {k}: {} vs {fd}", gradient[k]);
        }
    }
}
