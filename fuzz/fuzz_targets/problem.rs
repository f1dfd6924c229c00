//! Problem construction, evaluation, trajectory sampling, the constraint vector and a short
//! search, from raw bytes: any f64 bit pattern (NaN, infinities, subnormals, huge values)
//! for via-points, limits and intervals. The core must answer every input with a value or
//! an error, never a panic, and never a NaN in a result it calls valid.
#![no_main]

use hstraj::nlp::{constraint_count, NlpEvaluator};
use hstraj::{harmony_search, ConstraintHandling, Control, Evaluator, HarmonyConfig, Problem, Trajectory};
use libfuzzer_sys::fuzz_target;

struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn byte(&mut self) -> u8 {
        let (first, rest) = self.0.split_first().map(|(f, r)| (*f, r)).unwrap_or((0, &[]));
        self.0 = rest;
        first
    }
    fn f64(&mut self) -> f64 {
        let mut raw = [0u8; 8];
        for b in raw.iter_mut() {
            *b = self.byte();
        }
        // Half the time a "tame" value, so that the fuzzer also reaches the deep paths.
        if raw[7] & 1 == 0 {
            f64::from_le_bytes(raw)
        } else {
            (i32::from_le_bytes([raw[0], raw[1], raw[2], raw[3]]) as f64) / 1000.0
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let mut bytes = Bytes(data);
    let joints = 1 + (bytes.byte() % 8) as usize;
    let points = (bytes.byte() % 22) as usize; // 0 and 1 are invalid on purpose
    let rows: Vec<f64> = (0..joints * points).map(|_| bytes.f64()).collect();
    let limits: Vec<Vec<f64>> = (0..3).map(|_| (0..joints).map(|_| bytes.f64()).collect()).collect();
    let Ok(problem) = Problem::new(&rows, joints, &limits[0], &limits[1], &limits[2]) else { return };
    let intervals: Vec<f64> = (0..problem.n_intervals()).map(|_| bytes.f64()).collect();
    if problem.check_intervals(&intervals).is_err() {
        return;
    }
    let mut evaluator = Evaluator::new(&problem);
    let score = evaluator.score(&problem, &intervals, &[]);
    assert!(score.total_time.is_nan() == false, "NaN total time");
    if score.total_time.is_finite() {
        assert!(
            score.scale > 0.0 && score.objective.is_finite(),
            "{score:?} rows {rows:?} limits {limits:?} h {intervals:?}"
        );
    }
    let _ = evaluator.peaks_with_positions(&problem, &intervals, &[]).all_finite();
    if let Ok(trajectory) = Trajectory::new(&problem, &intervals, &[]) {
        for k in 0..=4 {
            let t = trajectory.duration() * k as f64 / 4.0;
            for j in 0..problem.n_joints() {
                let _ = trajectory.state(j, t);
            }
        }
        assert!(trajectory.state(0, -1.0).is_err());
    }
    let mut out = vec![0.0; constraint_count(&problem)];
    let mut constraints = NlpEvaluator::new(&problem);
    constraints.values(&problem, &intervals, &mut out);
    let mut jacobian = vec![0.0; out.len() * intervals.len()];
    constraints.jacobian(&problem, &intervals, &mut jacobian);
    let mut gradient = vec![0.0; intervals.len()];
    let _ = constraints.objective_and_gradient(&problem, &intervals, &mut gradient);
    let config = HarmonyConfig {
        iterations: 64,
        hms: 1 + (bytes.byte() % 8) as usize,
        seed: bytes.byte() as u64,
        ..HarmonyConfig::default()
    };
    if let Ok(result) = harmony_search(&problem, &config, ConstraintHandling::TimeScaling, &Control::default()) {
        assert!(result.intervals.iter().all(|h| h.is_finite() && *h > 0.0), "bad intervals {:?}", result.intervals);
    }
});
