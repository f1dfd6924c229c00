//! Helpers shared by the integration tests: random problems and an independent, dense
//! formulation of the clamped spline (4 polynomial coefficients per interval, solved by
//! nalgebra's LU), which never touches the tridiagonal code under test.
#![allow(dead_code)]

use hstraj::Problem;
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

pub fn random_problem(seed: u64, n_joints: usize, n_points: usize) -> (Problem, Vec<f64>) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let rows: Vec<f64> = (0..n_joints * n_points).map(|_| rng.random_range(-180.0..180.0)).collect();
    let lim = |rng: &mut Xoshiro256PlusPlus, lo: f64, hi: f64| {
        (0..n_joints).map(|_| rng.random_range(lo..hi)).collect::<Vec<_>>()
    };
    let (v, a, j) = (lim(&mut rng, 20.0, 200.0), lim(&mut rng, 20.0, 200.0), lim(&mut rng, 20.0, 200.0));
    let problem = Problem::new(&rows, n_joints, &v, &a, &j).unwrap();
    let intervals = (0..n_points + 1).map(|_| rng.random_range(0.2..3.0)).collect();
    (problem, intervals)
}

/// `problem` with random end states each joint can hold (within a fraction of its limits,
/// the velocity leaving room for the acceleration to stop: `ends::EndStates::check`).
#[allow(clippy::needless_range_loop)] // joint j of four per-joint arrays
pub fn with_moving_ends(problem: Problem, seed: u64) -> Problem {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let nj = problem.n_joints();
    let mut states = [vec![0.0; nj], vec![0.0; nj], vec![0.0; nj], vec![0.0; nj]];
    for j in 0..nj {
        let (vc, ac, jc) = (problem.max_velocity()[j], problem.max_acceleration()[j], problem.max_jerk()[j]);
        for side in 0..2 {
            let a = rng.random_range(-0.6..0.6) * ac.min((vc * jc).sqrt());
            let room = vc - a * a / (2.0 * jc);
            let v = rng.random_range(-0.6..0.6) * room;
            states[2 * side][j] = v;
            states[2 * side + 1][j] = a;
        }
    }
    let [start_velocity, start_acceleration, end_velocity, end_acceleration] = states;
    problem
        .with_end_states(hstraj::ends::EndStates { start_velocity, start_acceleration, end_velocity, end_acceleration })
        .unwrap()
}

/// Coefficients `[c0, c1, c2, c3]` of `p(tau) = c0 + c1 tau + c2 tau^2 + c3 tau^3` on every
/// interval of joint j, from the conditions stated in the spec: via-points at their knots,
/// position, velocity and acceleration continuous at the interior knots, velocity and
/// acceleration zero at both ends.
pub fn dense_spline(problem: &Problem, joint: usize, h: &[f64]) -> Vec<[f64; 4]> {
    let m = problem.n_points();
    let via = problem.joint_waypoints(joint);
    // Via-point knots: 0, 2, 3, ..., n-3, n-1 (knots 1 and n-2 are the extra ones).
    let mut knots: Vec<Option<f64>> = vec![None; m + 2];
    knots[0] = Some(via[0]);
    for p in 1..m - 1 {
        knots[p + 1] = Some(via[p]);
    }
    knots[m + 1] = Some(via[m - 1]);
    dense_spline_through(&knots, h)
}

/// The spec's knot layout with free knots, written out independently of the core:
/// `via_1, X, F (counts[0]), via_2, F (counts[1]), ..., F (counts[m-2]), X, via_m`. Each entry
/// is `Some(value)` for a knot with a given position (a via-point of joint j, or the free
/// position from `free`, `(n_free, N)` knot-major) and `None` for the two extra knots.
pub fn spec_knots(problem: &Problem, joint: usize, counts: &[usize], free: &[f64]) -> Vec<Option<f64>> {
    let via = problem.joint_waypoints(joint);
    let m = via.len();
    let nj = problem.n_joints();
    let mut knots = vec![Some(via[0]), None];
    let mut f = 0;
    for (interval, &count) in counts.iter().enumerate() {
        for _ in 0..count {
            knots.push(Some(free[f * nj + joint]));
            f += 1;
        }
        if interval + 2 < m {
            knots.push(Some(via[interval + 1]));
        }
    }
    knots.push(None);
    knots.push(Some(via[m - 1]));
    knots
}

/// The dense formulation through knots with given positions (`None`: an extra knot, whose
/// position the end conditions fix): positions at the given knots, position, velocity and
/// acceleration continuous at the interior knots, velocity and acceleration zero at both ends.
pub fn dense_spline_through(knots: &[Option<f64>], h: &[f64]) -> Vec<[f64; 4]> {
    dense_spline_between(knots, h, [0.0; 4])
}

/// `dense_spline_through` with the end states `[v0, a0, ve, ae]` instead of rest.
pub fn dense_spline_between(knots: &[Option<f64>], h: &[f64], ends: [f64; 4]) -> Vec<[f64; 4]> {
    let intervals = knots.len() - 1;
    assert_eq!(h.len(), intervals);
    let size = 4 * intervals;
    let mut a = DMatrix::<f64>::zeros(size, size);
    let mut b = DVector::<f64>::zeros(size);
    let mut row = 0;
    let mut put = |a: &mut DMatrix<f64>, b: &mut DVector<f64>, coeffs: &[(usize, f64)], rhs: f64| {
        for &(col, v) in coeffs {
            a[(row, col)] += v;
        }
        b[row] = rhs;
        row += 1;
    };
    for (k, value) in knots.iter().enumerate() {
        let Some(q) = *value else { continue };
        if k < intervals {
            put(&mut a, &mut b, &[(4 * k, 1.0)], q);
        } else {
            let i = intervals - 1;
            let t = h[i];
            put(&mut a, &mut b, &[(4 * i, 1.0), (4 * i + 1, t), (4 * i + 2, t * t), (4 * i + 3, t * t * t)], q);
        }
    }
    for (i, &t) in h.iter().enumerate().take(intervals - 1) {
        let (l, r) = (4 * i, 4 * (i + 1));
        put(&mut a, &mut b, &[(l, 1.0), (l + 1, t), (l + 2, t * t), (l + 3, t * t * t), (r, -1.0)], 0.0);
        put(&mut a, &mut b, &[(l + 1, 1.0), (l + 2, 2.0 * t), (l + 3, 3.0 * t * t), (r + 1, -1.0)], 0.0);
        put(&mut a, &mut b, &[(l + 2, 2.0), (l + 3, 6.0 * t), (r + 2, -2.0)], 0.0);
    }
    put(&mut a, &mut b, &[(1, 1.0)], ends[0]);
    put(&mut a, &mut b, &[(2, 2.0)], ends[1]);
    let i = intervals - 1;
    let t = h[i];
    put(&mut a, &mut b, &[(4 * i + 1, 1.0), (4 * i + 2, 2.0 * t), (4 * i + 3, 3.0 * t * t)], ends[2]);
    put(&mut a, &mut b, &[(4 * i + 2, 2.0), (4 * i + 3, 6.0 * t)], ends[3]);
    assert_eq!(row, size);
    let x = a.lu().solve(&b).expect("the dense spline system is non-singular");
    (0..intervals).map(|i| [x[4 * i], x[4 * i + 1], x[4 * i + 2], x[4 * i + 3]]).collect()
}

/// (position, velocity, acceleration, jerk) of a dense polynomial piece at tau.
pub fn dense_state(c: &[f64; 4], tau: f64) -> [f64; 4] {
    [
        c[0] + tau * (c[1] + tau * (c[2] + tau * c[3])),
        c[1] + tau * (2.0 * c[2] + 3.0 * tau * c[3]),
        2.0 * c[2] + 6.0 * tau * c[3],
        6.0 * c[3],
    ]
}

/// Peaks of |v|, |a|, |jerk| of joint j by dense sampling of the dense formulation.
pub fn sampled_peaks(problem: &Problem, joint: usize, h: &[f64], per_interval: usize) -> [f64; 3] {
    let pieces = dense_spline(problem, joint, h);
    let mut peaks = [0.0f64; 3];
    for (c, &hi) in pieces.iter().zip(h) {
        for s in 0..=per_interval {
            let st = dense_state(c, hi * s as f64 / per_interval as f64);
            peaks[0] = peaks[0].max(st[1].abs());
            peaks[1] = peaks[1].max(st[2].abs());
            peaks[2] = peaks[2].max(st[3].abs());
        }
    }
    peaks
}

/// `problem` with `tolerance` at every joint of the intermediate via-points, and of the first
/// and last ones too with `ends` (`Problem::with_via_tolerance`, row-major `(m, N)`).
pub fn with_tolerance(problem: Problem, tolerance: f64, ends: bool) -> Problem {
    let (m, nj) = (problem.n_points(), problem.n_joints());
    let rows: Vec<f64> =
        (0..m * nj).map(|i| if ends || (i / nj > 0 && i / nj < m - 1) { tolerance } else { 0.0 }).collect();
    problem.with_via_tolerance(&rows).unwrap()
}

/// Positions of the tolerant via-points (`Problem::tolerant_entries`), each moved off its
/// via-point by a fixed fraction of its tolerance in [-0.6, 0.6]: inside its box.
pub fn moved_vias(problem: &Problem) -> Vec<f64> {
    let (nj, tolerance) = (problem.n_joints(), problem.via_tolerance().unwrap());
    problem
        .tolerant_entries()
        .iter()
        .map(|&e| problem.joint_waypoints(e % nj)[e / nj] + tolerance[e] * 0.3 * ((e % 5) as f64 - 2.0))
        .collect()
}
