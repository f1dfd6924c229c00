//! Harmony Search on the paper's problem, and the errors of bad input.

use hstraj::paper::{paper_problem, PAPER_HS_200K};
use hstraj::{
    harmony_search, harmony_search_runs, harmony_search_runs_from, ConstraintHandling, Control, ErrorKind, Evaluator,
    HarmonyConfig, HstrajError, Index, Problem, Termination, Variant,
};

#[test]
fn paper_problem_is_solved_feasibly_below_the_papers_time() {
    let problem = paper_problem();
    for seed in 0..3 {
        let config = HarmonyConfig { seed, ..HarmonyConfig::default() };
        let result = harmony_search(&problem, &config, ConstraintHandling::TimeScaling, &Control::default()).unwrap();
        let total: f64 = result.intervals.iter().sum();
        assert!(total < PAPER_HS_200K, "seed {seed}: {total}");
        assert!((total - result.score.total_time).abs() < 1e-12);
        let peaks = Evaluator::new(&problem).peaks(&problem, &result.intervals, &[]).clone();
        let (v, a, j) = peaks.limit_ratios(&problem);
        assert!(v.max(a).max(j) <= 1.0 + 1e-12, "seed {seed}: limit ratio {}", v.max(a).max(j));
        assert_eq!(result.iterations, 200_000);
    }
}

#[test]
fn every_variant_returns_a_feasible_improving_run() {
    let problem = paper_problem();
    for variant in [Variant::Classic, Variant::Improved, Variant::GlobalBest] {
        let config = HarmonyConfig { variant, iterations: 20_000, ..HarmonyConfig::default() };
        let r = harmony_search(&problem, &config, ConstraintHandling::TimeScaling, &Control::default()).unwrap();
        assert!(r.history.windows(2).all(|w| w[1].1 <= w[0].1), "{variant:?}: history got worse");
        assert!(r.score.total_time < 9.0, "{variant:?}: {}", r.score.total_time);
    }
}

#[test]
fn the_result_is_the_best_member_whatever_the_memory_size() {
    // A converged memory has equal members, so the worst can be the best: the returned
    // intervals must still be the best member's, scaled to exactly feasible.
    let problem = paper_problem();
    for variant in [Variant::Classic, Variant::Improved, Variant::GlobalBest] {
        for hms in [1, 2, 5] {
            let config = HarmonyConfig { variant, hms, iterations: 50_000, ..HarmonyConfig::default() };
            let r = harmony_search(&problem, &config, ConstraintHandling::TimeScaling, &Control::default()).unwrap();
            let total: f64 = r.intervals.iter().sum();
            assert!(
                (total - r.score.total_time).abs() <= 1e-12 * total,
                "{variant:?} hms {hms}: {total} vs {}",
                r.score.total_time
            );
            assert!((r.history.last().unwrap().1 - total).abs() <= 1e-12 * total);
            let peaks = Evaluator::new(&problem).peaks(&problem, &r.intervals, &[]).clone();
            let (v, a, j) = peaks.limit_ratios(&problem);
            assert!((v.max(a).max(j) - 1.0).abs() < 1e-12, "{variant:?} hms {hms}: ratio {}", v.max(a).max(j));
        }
    }
}

#[test]
fn runs_are_independent_of_each_other() {
    let problem = paper_problem();
    let config = HarmonyConfig { iterations: 5_000, seed: 11, ..HarmonyConfig::default() };
    let runs = harmony_search_runs(&problem, &config, ConstraintHandling::TimeScaling, 3, &Control::default()).unwrap();
    for (r, run) in runs.iter().enumerate() {
        let config = HarmonyConfig { seed: 11 + r as u64, ..config.clone() };
        let alone = harmony_search(&problem, &config, ConstraintHandling::TimeScaling, &Control::default()).unwrap();
        assert_eq!(run, &alone, "run {r} differs from the same seed run alone");
    }
}

#[test]
fn a_stop_request_ends_the_run_with_its_best_point() {
    let problem = paper_problem();
    let control = Control::default();
    control.stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let r = harmony_search(&problem, &HarmonyConfig::default(), ConstraintHandling::TimeScaling, &control).unwrap();
    assert_eq!(r.termination, Termination::Interrupted);
    // Stopped at the first poll, with a feasible best point of the initial memory.
    assert_eq!(r.iterations, 1024);
    let peaks = Evaluator::new(&problem).peaks(&problem, &r.intervals, &[]).clone();
    assert!(peaks.feasible(&problem), "violation {}", peaks.max_violation(&problem));
    assert!((r.intervals.iter().sum::<f64>() - r.score.total_time).abs() < 1e-12);
}

#[test]
fn a_deadline_ends_the_run_as_a_time_limit() {
    let problem = paper_problem();
    let control = Control::with_deadline(Some(std::time::Instant::now()));
    let config = HarmonyConfig { iterations: 1 << 40, ..HarmonyConfig::default() };
    let r = harmony_search(&problem, &config, ConstraintHandling::TimeScaling, &control).unwrap();
    assert_eq!(r.termination, Termination::TimeLimit);
    assert_eq!(r.iterations, 1024);
    let full = harmony_search(
        &problem,
        &HarmonyConfig { iterations: 3000, ..config },
        ConstraintHandling::TimeScaling,
        &Control::default(),
    )
    .unwrap();
    assert_eq!(full.termination, Termination::Completed);
    // nfev: the memory, the first best's score, then one per iteration and one per new best.
    assert!(full.evaluations > 3000 + 10 && full.evaluations < 2 * 3000 + 11, "{}", full.evaluations);
}

#[test]
fn bad_settings_are_errors_naming_the_setting() {
    let problem = paper_problem();
    let cases: Vec<(HarmonyConfig, &str)> = vec![
        (HarmonyConfig { iterations: 0, ..Default::default() }, "iterations"),
        (HarmonyConfig { hms: 0, ..Default::default() }, "hms"),
        (HarmonyConfig { hmcr: 1.5, ..Default::default() }, "hmcr"),
        (HarmonyConfig { par: -0.1, ..Default::default() }, "par"),
        (HarmonyConfig { bw: 0.0, ..Default::default() }, "bw"),
        (HarmonyConfig { lower: 2.0, upper: 1.0, ..Default::default() }, "lower"),
    ];
    for (config, name) in cases {
        let err = harmony_search(&problem, &config, ConstraintHandling::TimeScaling, &Control::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains(name), "{err:?} should name {name}");
    }
}

#[test]
fn bad_problems_are_errors_naming_the_culprit() {
    let v = [1.0, 1.0];
    let ok = [0.0, 0.0, 1.0, 2.0];
    let err = |r: Result<Problem, HstrajError>| r.unwrap_err().to_string();
    let error = |r: Result<Problem, HstrajError>| r.unwrap_err();
    let e = error(Problem::new(&ok, 2, &[1.0, -3.0], &v, &v));
    assert_eq!(
        (e.kind(), e.quantity(), e.index(), e.value()),
        (ErrorKind::InvalidArgument, Some("max_velocity"), Index::Joint(1), Some(-3.0))
    );
    let e = error(Problem::new(&[1.0, 1.0, 1.0, 1.0], 2, &v, &v, &v));
    assert_eq!((e.kind(), e.quantity()), (ErrorKind::Infeasible, Some("waypoints")));
    let e = error(Problem::new(&[0.0, 0.0, 1e300, -1e300], 2, &v, &v, &v));
    assert_eq!(e.kind(), ErrorKind::NumericalRange);
    let e = Problem::new(&ok, 2, &v, &v, &v).unwrap().with_position_limits(&[-1.0, -1.0], &[0.5, 3.0]).unwrap_err();
    assert_eq!(
        (e.kind(), e.index(), e.value()),
        (ErrorKind::Infeasible, Index::PointJoint { point: 1, joint: 0 }, Some(1.0))
    );
    assert!(err(Problem::new(&[0.0, f64::NAN, 1.0, 2.0], 2, &v, &v, &v)).contains("point 0, joint 1"));
    assert!(err(Problem::new(&ok, 2, &[1.0, -3.0], &v, &v)).contains("max_velocity[joint 1] must be positive, got -3"));
    assert!(err(Problem::new(&ok, 2, &v, &[1.0, 0.0], &v)).contains("max_acceleration[joint 1]"));
    assert!(err(Problem::new(&ok, 2, &v, &v, &[f64::INFINITY, 1.0])).contains("max_jerk[joint 0] must be finite"));
    assert!(err(Problem::new(&[1.0, 2.0], 2, &v, &v, &v)).contains("via-points"));
    assert!(err(Problem::new(&ok, 2, &[1.0], &v, &v)).contains("max_velocity must have length 2"));
    assert!(err(Problem::new(&[1.0, 1.0, 1.0, 1.0], 2, &v, &v, &v)).contains("no joint moves"));
    assert!(err(Problem::new(&[0.0, 0.0, 1e300, -1e300], 2, &v, &v, &v)).contains("overflow"));
    let p = Problem::new(&ok, 2, &v, &v, &v).unwrap();
    assert!(p.check_intervals(&[1.0, 0.0, 1.0]).unwrap_err().to_string().contains("intervals[1] must be positive"));
    assert!(p.check_intervals(&[1.0, 1.0]).unwrap_err().to_string().contains("length 3"));
}

#[test]
fn a_start_in_the_memory_is_never_lost() {
    let problem = paper_problem();
    let long = HarmonyConfig { iterations: 200_000, seed: 0, ..HarmonyConfig::default() };
    let good = harmony_search(&problem, &long, ConstraintHandling::TimeScaling, &Control::default()).unwrap();
    let start: Vec<f64> = good.intervals.clone();
    let short = HarmonyConfig { iterations: 500, seed: 9, ..HarmonyConfig::default() };
    let control = Control::default();
    for constraints in [ConstraintHandling::TimeScaling, ConstraintHandling::Penalty { weight: 1000.0 }] {
        // The penalty's variables are seconds: its bounds must hold the start's intervals.
        let (lower, upper) = constraints.default_bounds();
        let short = HarmonyConfig { lower, upper, ..short.clone() };
        let plain = harmony_search_runs(&problem, &short, constraints, 2, &control).unwrap();
        assert_eq!(plain, harmony_search_runs_from(&problem, &short, constraints, 2, &control, &[], false).unwrap());
        let started =
            harmony_search_runs_from(&problem, &short, constraints, 2, &control, std::slice::from_ref(&start), false)
                .unwrap();
        for (run, alone) in started.iter().zip(&plain) {
            // 500 iterations alone end far above the 200k optimum; from it they stay there
            // (the start is feasible, so its penalised objective is its objective).
            assert!(alone.score.objective > good.score.objective * 1.001, "{constraints:?}: {:?}", alone.score);
            assert!(run.score.objective <= good.score.objective * (1.0 + 1e-12), "{constraints:?}: {:?}", run.score);
        }
    }
    for bad in [vec![1.0; 4], vec![1.0, 1.0, -1.0, 1.0, 1.0]] {
        let err =
            harmony_search_runs_from(&problem, &short, ConstraintHandling::TimeScaling, 1, &control, &[bad], false)
                .unwrap_err();
        assert_eq!(err.quantity(), Some("starts"), "{err}");
    }
}
