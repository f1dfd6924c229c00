//! The native interior-point method: on NLPs with known optima (Hock & Schittkowski 71, an
//! equality-constrained quadratic), on the paper's free-knot continuation starts against the
//! reference optima and IPOPT's end points, and its stop and time-limit controls.

use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use hstraj::interior::{solve, Nlp, Options, Status};
use hstraj::native;
use hstraj::paper::paper_problem;
use hstraj::{Control, Trajectory};

/// Hock & Schittkowski problem 71 (IPOPT's tutorial problem): optimum 17.0140173 (rounded) at
/// (1, 4.7429994, 3.8211503, 1.3794082).
struct Hs071;

impl Nlp for Hs071 {
    fn n_variables(&self) -> usize {
        4
    }
    fn n_constraints(&self) -> usize {
        2
    }
    fn variable_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![1.0; 4], vec![5.0; 4])
    }
    fn constraint_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![25.0, 40.0], vec![f64::INFINITY, 40.0])
    }
    fn objective(&self, x: &[f64]) -> f64 {
        x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) {
        g[0] = x[3] * (2.0 * x[0] + x[1] + x[2]);
        g[1] = x[0] * x[3];
        g[2] = x[0] * x[3] + 1.0;
        g[3] = x[0] * (x[0] + x[1] + x[2]);
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        g[0] = x[0] * x[1] * x[2] * x[3];
        g[1] = x.iter().map(|v| v * v).sum();
    }
    fn jacobian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        (vec![0, 0, 0, 0, 1, 1, 1, 1], vec![0, 1, 2, 3, 0, 1, 2, 3])
    }
    fn jacobian_values(&self, x: &[f64], v: &mut [f64]) {
        v[..4].copy_from_slice(&[x[1] * x[2] * x[3], x[0] * x[2] * x[3], x[0] * x[1] * x[3], x[0] * x[1] * x[2]]);
        for i in 0..4 {
            v[4 + i] = 2.0 * x[i];
        }
    }
    fn hessian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        let mut rows = vec![];
        let mut cols = vec![];
        for r in 0..4 {
            for c in 0..=r {
                rows.push(r);
                cols.push(c);
            }
        }
        (rows, cols)
    }
    fn hessian_values(&self, x: &[f64], s: f64, l: &[f64], v: &mut [f64]) {
        // Order: (0,0) (1,0) (1,1) (2,0) (2,1) (2,2) (3,0) (3,1) (3,2) (3,3).
        v.copy_from_slice(&[
            s * 2.0 * x[3] + l[1] * 2.0,
            s * x[3] + l[0] * x[2] * x[3],
            l[1] * 2.0,
            s * x[3] + l[0] * x[1] * x[3],
            l[0] * x[0] * x[3],
            l[1] * 2.0,
            s * (2.0 * x[0] + x[1] + x[2]) + l[0] * x[1] * x[2],
            s * x[0] + l[0] * x[0] * x[2],
            s * x[0] + l[0] * x[0] * x[1],
            l[1] * 2.0,
        ]);
    }
}

#[test]
fn hock_schittkowski_71_reaches_its_optimum() {
    let solution = solve(&Hs071, &[1.0, 5.0, 5.0, 1.0], &Options::default(), &Control::default());
    assert_eq!(solution.status, Status::Converged);
    assert!((solution.objective - 17.0140173).abs() < 1e-6, "{}", solution.objective);
    for (got, want) in solution.x.iter().zip([1.0, 4.742_999_64, 3.821_149_98, 1.379_408_29]) {
        assert!((got - want).abs() < 1e-6, "{:?}", solution.x);
    }
    assert!(solution.constraint_violation < 1e-9);
    assert!(solution.iterations < 30, "{} iterations", solution.iterations);
}

/// min sum (x_i - i)^2 s.t. sum x = 1: x_i = i - (sum i - 1) / n, by Lagrange.
struct Projection(usize);

impl Nlp for Projection {
    fn n_variables(&self) -> usize {
        self.0
    }
    fn n_constraints(&self) -> usize {
        1
    }
    fn variable_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![f64::NEG_INFINITY; self.0], vec![f64::INFINITY; self.0])
    }
    fn constraint_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![1.0], vec![1.0])
    }
    fn objective(&self, x: &[f64]) -> f64 {
        x.iter().enumerate().map(|(i, v)| (v - i as f64).powi(2)).sum()
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) {
        for (i, v) in x.iter().enumerate() {
            g[i] = 2.0 * (v - i as f64);
        }
    }
    fn constraints(&self, x: &[f64], g: &mut [f64]) {
        g[0] = x.iter().sum();
    }
    fn jacobian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        (vec![0; self.0], (0..self.0).collect())
    }
    fn jacobian_values(&self, _: &[f64], v: &mut [f64]) {
        v.fill(1.0);
    }
    fn hessian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        ((0..self.0).collect(), (0..self.0).collect())
    }
    fn hessian_values(&self, _: &[f64], s: f64, _: &[f64], v: &mut [f64]) {
        v.fill(2.0 * s);
    }
}

#[test]
fn an_equality_constrained_quadratic_is_solved_in_a_newton_step_or_two() {
    let n = 7;
    let solution = solve(&Projection(n), &vec![0.0; n], &Options::default(), &Control::default());
    assert_eq!(solution.status, Status::Converged);
    let shift = ((0..n).sum::<usize>() as f64 - 1.0) / n as f64;
    for (i, v) in solution.x.iter().enumerate() {
        // To the primal-dual regularization of the equality rows (1e-10).
        assert!((v - (i as f64 - shift)).abs() < 1e-10);
    }
    assert!(solution.iterations <= 2, "{} iterations", solution.iterations);
}

/// The paper's continuation starts (tests/data): `(e, IPOPT's total time, start)`.
fn continuation_starts() -> Vec<(usize, f64, Vec<f64>)> {
    let text = include_str!("data/paper_continuation_starts.txt");
    text.lines()
        .filter(|line| !line.starts_with('#') && !line.trim().is_empty())
        .map(|line| {
            let mut numbers = line.split_whitespace();
            let e = numbers.next().unwrap().parse().unwrap();
            let ipopt = numbers.next().unwrap().parse().unwrap();
            (e, ipopt, numbers.map(|v| v.parse().unwrap()).collect())
        })
        .collect()
}

/// Every limit holds on a dense sampling of the motion (to 1e-9).
fn assert_feasible_densely(problem: &hstraj::Problem, decision: &[f64]) {
    let (h, free) = decision.split_at(problem.n_intervals());
    let trajectory = Trajectory::new(problem, h, free).unwrap();
    let samples = 200_000;
    for j in 0..problem.n_joints() {
        let (mut v, mut a, mut jerk) = (0.0_f64, 0.0_f64, 0.0_f64);
        for k in 0..=samples {
            let s = trajectory.state(j, trajectory.duration() * k as f64 / samples as f64).unwrap();
            v = v.max(s.velocity.abs());
            a = a.max(s.acceleration.abs());
            jerk = jerk.max(s.jerk.abs());
        }
        assert!(v <= problem.max_velocity()[j] * (1.0 + 1e-9), "joint {j}: velocity {v}");
        assert!(a <= problem.max_acceleration()[j] * (1.0 + 1e-9), "joint {j}: acceleration {a}");
        assert!(jerk <= problem.max_jerk()[j] * (1.0 + 1e-9), "joint {j}: jerk {jerk}");
    }
}

#[test]
fn from_the_paper_continuation_starts_it_reaches_the_reference_optima() {
    // Reference optima of shared/spec/problem.md (IPOPT from many starts). From these starts
    // IPOPT itself reached 7.874780 (e = 1), 7.717532 (e = 2, above the reference), 7.670445
    // (e = 3) and 7.664579 (e = 4).
    let reference = [7.874780, 7.713157, 7.670445, 7.664579];
    for (e, ipopt, start) in continuation_starts() {
        let problem = paper_problem().with_free_knots(&[e, e, e]).unwrap();
        let run =
            native::solve(&problem, &start, &native::default_options(), native::Variables::Raw, &Control::default());
        assert!(matches!(run.status, Status::Converged | Status::Acceptable), "e = {e}: {:?}", run.status);
        assert_feasible_densely(&problem, &run.decision);
        let total = run.score.total_time;
        let best = reference[e - 1];
        // Never worse than its start; at e = 1, 2 and 4 the reference optimum (at e = 2 IPOPT's
        // end point from the same start is 5.7e-4 above it); at e = 3 within 3e-4 (another
        // local optimum).
        let start_time: f64 = start[..problem.n_intervals()].iter().sum();
        assert!(total <= start_time * (1.0 + 1e-12), "e = {e}: {total} above the start {start_time}");
        let allowed = if e == 3 { 3e-4 } else { 1e-6 };
        assert!(
            total <= best * (1.0 + allowed) + 1e-6,
            "e = {e}: {total} against the reference {best} (IPOPT {ipopt})"
        );
    }
}

#[test]
fn in_scaled_variables_it_converges_from_the_same_starts_to_feasible_motions_no_longer_than_them() {
    // The scaled variables' path reaches other local optima (at e = 3 and 4 within 1e-3 of
    // the reference): the portfolio runs both (python/hstraj/_native.py).
    let reference = [7.874780, 7.713157, 7.670445, 7.664579];
    for (e, _, start) in continuation_starts() {
        let problem = paper_problem().with_free_knots(&[e, e, e]).unwrap();
        let run =
            native::solve(&problem, &start, &native::default_options(), native::Variables::Scaled, &Control::default());
        assert!(matches!(run.status, Status::Converged | Status::Acceptable), "e = {e}: {:?}", run.status);
        assert_feasible_densely(&problem, &run.decision);
        let start_time: f64 = start[..problem.n_intervals()].iter().sum();
        assert!(run.score.total_time <= start_time * (1.0 + 1e-12), "e = {e}");
        assert!(run.score.total_time <= reference[e - 1] * (1.0 + 1e-3), "e = {e}: {}", run.score.total_time);
    }
}

#[test]
fn a_stop_request_or_a_past_deadline_ends_the_solve_at_once_with_the_start() {
    let (e, _, start) = continuation_starts().into_iter().nth(1).unwrap();
    let problem = paper_problem().with_free_knots(&[e, e, e]).unwrap();
    let control = Control::default();
    control.stop.store(true, Ordering::Relaxed);
    let run = native::solve(&problem, &start, &native::default_options(), native::Variables::Raw, &control);
    assert_eq!((run.status, run.iterations), (Status::Interrupted, 0));
    let start_time: f64 = start[..problem.n_intervals()].iter().sum();
    assert!((run.score.total_time - start_time).abs() < 1e-9 * start_time);
    let past = Control::with_deadline(Instant::now().checked_sub(Duration::from_millis(1)));
    let run = native::solve(&problem, &start, &native::default_options(), native::Variables::Raw, &past);
    assert_eq!(run.status, Status::TimeLimit);
}

#[test]
fn solves_sharing_one_preparation_reach_the_bits_of_solves_that_prepare_their_own() {
    // A portfolio prepares the formulation and the KKT pattern once for all its starts, in
    // both variable sets, and in any order: each end point must be the one a solve of its
    // own reaches (the pattern is structure only; everything that depends on the start is
    // computed per solve).
    let starts = continuation_starts();
    let (e, _, _) = starts[0];
    let problem = paper_problem().with_free_knots(&[e, e, e]).unwrap();
    let prepared = native::Prepared::new(&problem);
    let (_, _, start) = &starts[0];
    let mut options = native::default_options();
    options.max_iterations = 40;
    for variables in [native::Variables::Scaled, native::Variables::Raw, native::Variables::Scaled] {
        let own = native::solve(&problem, start, &options, variables, &Control::default());
        let shared = native::solve_prepared(&prepared, start, &options, variables, &Control::default());
        let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&own.decision), bits(&shared.decision), "{variables:?}");
        assert_eq!((own.status, own.iterations), (shared.status, shared.iterations));
    }
}
