//! Motions that start and end in motion (`ends`): the spline meets the given end states and
//! every via-point, checked against the dense formulation (`common::dense_spline_between`,
//! nalgebra's LU on the polynomial coefficients); zero states are the problem at rest, bit
//! for bit; states a limit forbids are refused; the search's numerical time scale lands on a
//! limit.

use crate::common::{dense_spline_between, dense_state, random_problem, spec_knots, with_moving_ends};
use hstraj::ends::EndStates;
use hstraj::paper::paper_problem;
use hstraj::{ErrorKind, Evaluator, Problem, Trajectory};

fn states(problem: &Problem) -> &EndStates {
    problem.end_states().expect("a problem in motion")
}

fn cases() -> Vec<(Problem, Vec<f64>, Vec<f64>)> {
    let mut out = Vec::new();
    for (seed, (joints, points)) in [(2, 2), (3, 3), (6, 4), (4, 7)].into_iter().enumerate() {
        let (problem, h) = random_problem(500 + seed as u64, joints, points);
        out.push((with_moving_ends(problem, seed as u64), h, Vec::new()));
    }
    let paper = with_moving_ends(paper_problem(), 9).with_free_knots(&[1, 2, 1]).unwrap();
    let h: Vec<f64> = (0..paper.n_intervals()).map(|i| 0.4 + 0.15 * (i % 4) as f64).collect();
    let free: Vec<f64> = paper.default_free_positions().iter().enumerate().map(|(i, q)| q + (i % 5) as f64).collect();
    out.push((paper, h, free));
    out
}

#[test]
fn the_spline_meets_the_end_states_and_agrees_with_the_dense_formulation() {
    for (problem, h, free) in cases() {
        let trajectory = Trajectory::new(&problem, &h, &free).unwrap();
        let ends = states(&problem);
        let counts = problem.free_knots().to_vec();
        let times = trajectory.knot_times().to_vec();
        for j in 0..problem.n_joints() {
            let ends_j =
                [ends.start_velocity[j], ends.start_acceleration[j], ends.end_velocity[j], ends.end_acceleration[j]];
            let dense = dense_spline_between(&spec_knots(&problem, j, &counts, &free), &h, ends_j);
            let start = trajectory.state(j, 0.0).unwrap();
            let end = trajectory.state(j, trajectory.duration()).unwrap();
            let tol = |x: f64| 1e-9 * (1.0 + x.abs());
            assert!((start.velocity - ends_j[0]).abs() < tol(ends_j[0]), "joint {j}: {start:?}");
            assert!((start.acceleration - ends_j[1]).abs() < tol(ends_j[1]), "joint {j}: {start:?}");
            assert!((end.velocity - ends_j[2]).abs() < tol(ends_j[2]), "joint {j}: {end:?}");
            assert!((end.acceleration - ends_j[3]).abs() < tol(ends_j[3]), "joint {j}: {end:?}");
            for (i, piece) in dense.iter().enumerate() {
                for step in 0..=8 {
                    let tau = h[i] * step as f64 / 8.0;
                    let want = dense_state(piece, tau);
                    let got = trajectory.state(j, (times[i] + tau).min(trajectory.duration())).unwrap();
                    let scale = 1.0 + want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    for (g, w) in [got.position, got.velocity, got.acceleration].iter().zip(&want) {
                        assert!((g - w).abs() < 1e-7 * scale, "joint {j}, interval {i}, tau {tau}: {g} against {w}");
                    }
                }
            }
        }
    }
}

#[test]
fn zero_end_states_are_the_problem_at_rest_bit_for_bit() {
    let rest = paper_problem();
    let zeros = vec![0.0; rest.n_joints()];
    let moving = rest
        .clone()
        .with_end_states(EndStates {
            start_velocity: zeros.clone(),
            start_acceleration: zeros.clone(),
            end_velocity: zeros.clone(),
            end_acceleration: zeros,
        })
        .unwrap();
    assert_eq!(moving, rest);
    let h = [0.7, 2.1, 3.0, 1.8, 0.9];
    let (a, b) = (Evaluator::new(&rest).score(&rest, &h, &[]), Evaluator::new(&moving).score(&moving, &h, &[]));
    assert_eq!(a.scale.to_bits(), b.scale.to_bits());
}

#[test]
fn a_state_beyond_a_limit_or_one_no_jerk_limited_motion_can_hold_is_refused() {
    let problem = paper_problem();
    let nj = problem.n_joints();
    let (vc, ac, jc) = (problem.max_velocity()[2], problem.max_acceleration()[2], problem.max_jerk()[2]);
    let at = |quantity: usize, value: f64| {
        let mut states = [vec![0.0; nj], vec![0.0; nj], vec![0.0; nj], vec![0.0; nj]];
        states[quantity][2] = value;
        let [start_velocity, start_acceleration, end_velocity, end_acceleration] = states;
        problem.clone().with_end_states(EndStates {
            start_velocity,
            start_acceleration,
            end_velocity,
            end_acceleration,
        })
    };
    for (quantity, value, name) in
        [(0, 1.01 * vc, "start_velocity"), (1, -1.01 * ac, "start_acceleration"), (2, -1.5 * vc, "end_velocity")]
    {
        let error = at(quantity, value).unwrap_err();
        assert_eq!(error.kind(), ErrorKind::InvalidArgument);
        assert_eq!(error.quantity(), Some(name));
        assert_eq!(error.index().joint(), Some(2));
        assert_eq!(error.value(), Some(value));
        assert!(error.to_string().contains("exceeds max_"), "{error}");
    }
    // At the velocity limit, any acceleration onwards carries the velocity past it.
    let mut states = [vec![0.0; nj], vec![0.0; nj], vec![0.0; nj], vec![0.0; nj]];
    states[0][2] = 0.9 * vc;
    states[1][2] = (2.0 * 0.2 * vc * jc).sqrt().min(ac);
    let [start_velocity, start_acceleration, end_velocity, end_acceleration] = states;
    let carried = start_acceleration[2] * start_acceleration[2] / (2.0 * jc);
    let result = problem.clone().with_end_states(EndStates {
        start_velocity,
        start_acceleration,
        end_velocity,
        end_acceleration,
    });
    if 0.9 * vc + carried > vc {
        let error = result.unwrap_err();
        assert_eq!(error.kind(), ErrorKind::Infeasible);
        assert_eq!(error.quantity(), Some("start_velocity"));
        assert!(error.to_string().contains("max_jerk[joint 2]"), "{error}");
    } else {
        panic!("the case does not test the carry (acceleration limited to {ac})");
    }
    // Mirrored at the end: arriving at the limit while decelerating, so faster just before.
    let mut states = [vec![0.0; nj], vec![0.0; nj], vec![0.0; nj], vec![0.0; nj]];
    states[2][2] = vc;
    states[3][2] = -0.5 * ac;
    let [start_velocity, start_acceleration, end_velocity, end_acceleration] = states;
    let error = problem
        .clone()
        .with_end_states(EndStates { start_velocity, start_acceleration, end_velocity, end_acceleration })
        .unwrap_err();
    assert_eq!(error.kind(), ErrorKind::Infeasible);
    assert_eq!(error.quantity(), Some("end_velocity"));
    // Accelerating into it is fine (slower just before).
    let mut states = [vec![0.0; nj], vec![0.0; nj], vec![0.0; nj], vec![0.0; nj]];
    states[2][2] = vc;
    states[3][2] = 0.5 * ac;
    let [start_velocity, start_acceleration, end_velocity, end_acceleration] = states;
    problem.with_end_states(EndStates { start_velocity, start_acceleration, end_velocity, end_acceleration }).unwrap();
}

/// The largest peak-to-limit ratio at intervals `h`.
fn worst_ratio(evaluator: &mut Evaluator, problem: &Problem, h: &[f64], free: &[f64]) -> f64 {
    let (v, a, j) = evaluator.peaks(problem, h, free).limit_ratios(problem);
    v.max(a).max(j)
}

#[test]
fn the_numerical_time_scale_is_feasible_and_a_little_less_is_not() {
    let mut checked = 0;
    for (problem, given, free) in cases() {
        // The shape as drawn, and with short end intervals: a long first interval carries the
        // start velocity too far at every scale (the feasible scales can be none).
        let mut short_ends = given.clone();
        let last = short_ends.len() - 1;
        short_ends[0] *= 0.05;
        short_ends[last] *= 0.05;
        for h in [given, short_ends] {
            let mut evaluator = Evaluator::new(&problem);
            let score = evaluator.score(&problem, &h, &free);
            if !score.scale.is_finite() {
                // Then no scale of a fine grid is feasible either.
                for step in 0..=400 {
                    let s = 10f64.powf(-3.0 + 6.0 * step as f64 / 400.0);
                    let scaled: Vec<f64> = h.iter().map(|d| d * s).collect();
                    assert!(worst_ratio(&mut evaluator, &problem, &scaled, &free) > 1.0, "feasible at scale {s}");
                }
                continue;
            }
            let scaled: Vec<f64> = h.iter().map(|d| d * score.scale).collect();
            let worst = worst_ratio(&mut evaluator, &problem, &scaled, &free);
            assert!(worst <= 1.0 + 1e-12 && worst > 1.0 - 1e-9, "{worst}");
            let shorter: Vec<f64> = h.iter().map(|d| d * score.scale * (1.0 - 1e-6)).collect();
            assert!(worst_ratio(&mut evaluator, &problem, &shorter, &free) > 1.0);
            assert!((score.total_time - scaled.iter().sum::<f64>()).abs() < 1e-12 * score.total_time);
            checked += 1;
        }
    }
    assert!(checked >= 5, "{checked}");
}

#[test]
fn knots_inserted_into_a_motion_in_motion_leave_it_unchanged() {
    let (problem, h, _) = cases().remove(2);
    let target = problem.clone().with_free_knots(&vec![1; problem.n_points() - 1]).unwrap();
    let z = hstraj::knots::insert_knots(
        &problem,
        &h,
        &[],
        &target,
        hstraj::knots::Insertion::Longest,
        hstraj::knots::Intervals::Halved,
    )
    .unwrap();
    let (before, after) = (
        Trajectory::new(&problem, &h, &[]).unwrap(),
        Trajectory::new(&target, &z[..target.n_intervals()], &z[target.n_intervals()..]).unwrap(),
    );
    for step in 0..=50 {
        let t = before.duration() * step as f64 / 50.0;
        for j in 0..problem.n_joints() {
            let (x, y) = (before.state(j, t).unwrap(), after.state(j, t.min(after.duration())).unwrap());
            assert!((x.position - y.position).abs() < 1e-8 * (1.0 + x.position.abs()), "t {t} joint {j}");
            assert!((x.velocity - y.velocity).abs() < 1e-8 * (1.0 + x.velocity.abs()), "t {t} joint {j}");
        }
    }
    let rest = random_problem(502, 6, 4).0;
    let error = hstraj::knots::insert_knots(
        &problem,
        &h,
        &[],
        &rest.with_free_knots(&[1, 1, 1]).unwrap(),
        hstraj::knots::Insertion::Longest,
        hstraj::knots::Intervals::Halved,
    )
    .unwrap_err();
    assert!(error.to_string().contains("end states"), "{error}");
}

/// The brake of `braking_extreme` stepped in time (jerk `-jc` until the acceleration is
/// `-ac`), and the largest position it reaches.
fn stepped_brake(v: f64, a: f64, ac: f64, jc: f64) -> f64 {
    let (mut q, mut v, mut a) = (0.0f64, v, a);
    let dt = 1e-5;
    let mut highest = 0.0f64;
    for _ in 0..10_000_000 {
        let jerk = if a > -ac { -jc } else { 0.0 };
        q += v * dt + a * dt * dt / 2.0 + jerk * dt * dt * dt / 6.0;
        v += a * dt + jerk * dt * dt / 2.0;
        a = (a + jerk * dt).max(-ac);
        highest = highest.max(q);
        if v < 0.0 && a <= 0.0 {
            break;
        }
    }
    highest
}

#[test]
fn the_braking_extreme_is_the_stepped_brakes_and_no_admissible_motion_stops_sooner() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
    for _ in 0..200 {
        let (ac, jc) = (rng.random_range(10.0..200.0), rng.random_range(10.0..200.0));
        let (v, a) = (rng.random_range(-100.0..100.0), rng.random_range(-ac..ac));
        let exact = hstraj::ends::braking_extreme(v, a, ac, jc);
        let stepped = stepped_brake(v, a, ac, jc);
        assert!((exact - stepped).abs() < 1e-3 * (1.0 + stepped.abs()), "v {v} a {a}: {exact} against {stepped}");
        // A random admissible jerk (within the limits, the acceleration kept within its own)
        // never turns back before the brake's extreme.
        let (mut q, mut vel, mut acc, mut highest) = (0.0f64, v, a, 0.0f64);
        let dt = 1e-4;
        for _ in 0..2_000_000 {
            let jerk: f64 = rng.random_range(-jc..jc);
            let jerk = if acc + jerk * dt < -ac || acc + jerk * dt > ac { 0.0 } else { jerk };
            q += vel * dt + acc * dt * dt / 2.0 + jerk * dt * dt * dt / 6.0;
            vel += acc * dt + jerk * dt * dt / 2.0;
            acc += jerk * dt;
            highest = highest.max(q);
            if vel < 0.0 && highest >= exact {
                break;
            }
        }
        assert!(highest >= exact - 1e-6 * (1.0 + exact.abs()), "v {v} a {a}: reached {highest} < {exact}");
    }
}

#[test]
fn a_start_state_that_cannot_stop_within_a_position_limit_is_infeasible() {
    let problem = paper_problem();
    let nj = problem.n_joints();
    let first: Vec<f64> = (0..nj).map(|j| problem.joint_waypoints(j)[0]).collect();
    let lower: Vec<f64> =
        (0..nj).map(|j| problem.joint_waypoints(j).iter().cloned().fold(f64::INFINITY, f64::min) - 5.0).collect();
    let upper: Vec<f64> =
        (0..nj).map(|j| problem.joint_waypoints(j).iter().cloned().fold(f64::NEG_INFINITY, f64::max) + 5.0).collect();
    let states = |v: f64| {
        let mut start_velocity = vec![0.0; nj];
        start_velocity[0] = v;
        EndStates {
            start_velocity,
            start_acceleration: vec![0.0; nj],
            end_velocity: vec![0.0; nj],
            end_acceleration: vec![0.0; nj],
        }
    };
    // Joint 0 starts at -10 deg, 5 deg above its lower limit. Braking from -v deg/s ends
    // within the jerk's ramp here: from 10 deg/s in 3.9 deg, from 15 in 7.1.
    let (ac, jc) = (problem.max_acceleration()[0], problem.max_jerk()[0]);
    let reach = |v: f64| hstraj::ends::braking_extreme(v, 0.0, ac, jc);
    assert!(reach(10.0) < first[0] - lower[0] && reach(15.0) > first[0] - lower[0]);
    let limited = problem.clone().with_position_limits(&lower, &upper).unwrap();
    limited.clone().with_end_states(states(-10.0)).unwrap();
    let error = limited.with_end_states(states(-15.0)).unwrap_err();
    assert_eq!(error.kind(), ErrorKind::Infeasible);
    assert!(error.to_string().contains("min_position[joint 0]"), "{error}");
    // The same in the other order: limits given after the states.
    let error =
        problem.clone().with_end_states(states(-15.0)).unwrap().with_position_limits(&lower, &upper).unwrap_err();
    assert_eq!(error.kind(), ErrorKind::Infeasible);
    // A tolerance at the start lets the motion start higher in its box: braking from 15 deg/s
    // (7.1 deg) fits from 3 deg up (5 + 3 > 7.1), not from 1 deg up (5 + 1 < 7.1).
    let tolerant = |t: f64| {
        let mut rows = vec![0.0; problem.n_points() * nj];
        rows[0] = t;
        problem.clone().with_position_limits(&lower, &upper).unwrap().with_via_tolerance(&rows).unwrap()
    };
    assert!(reach(15.0) < first[0] - lower[0] + 3.0 && reach(15.0) > first[0] - lower[0] + 1.0);
    tolerant(3.0).with_end_states(states(-15.0)).unwrap();
    assert_eq!(tolerant(1.0).with_end_states(states(-15.0)).unwrap_err().kind(), ErrorKind::Infeasible);
}
