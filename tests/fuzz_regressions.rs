//! Inputs the fuzzer (fuzz/run.sh) found, kept as regression tests.

use hstraj::{Evaluator, Problem, Score};

/// Tiny via-points with huge intervals: every peak underflows to zero, which made the
/// smallest feasible scale 0 and the total time 0 instead of an unusable candidate. (The
/// fuzzer's via-points were subnormal, 2.5e-317 apart, which `Problem::new` now refuses: a
/// span below 1e-292 leaves f64 too few digits.)
#[test]
fn underflowing_peaks_do_not_make_a_zero_duration() {
    let subnormal = Problem::new(&[2.14627e-319, 2.4772906e-317], 1, &[5.432309223606e-312], &[3.29e-57], &[3.22e-57]);
    assert!(matches!(subnormal, Err(hstraj::HstrajError::Overflow(_))));
    let problem = Problem::new(&[0.0, 1e-291], 1, &[5.432309223606e-312], &[3.29e-57], &[3.22e-57]).unwrap();
    let h = [1.2682207114004776e159, 3.552_447_280_566_37e159, 1.1380139572794514e-85];
    let mut evaluator = Evaluator::new(&problem);
    assert_eq!(evaluator.score(&problem, &h, &[]), Score::WORST);
    assert!(!evaluator.rank(&problem, &h, &[]).key.is_finite());
}
