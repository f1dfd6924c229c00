//! Harmony Search on analytic functions with known optima: the search is generic over a
//! `Fitness` and knows nothing of splines.

use hstraj::harmony::{
    harmony_search, harmony_search_runs, Control, Fitness, HarmonyConfig, Rank, Termination, Variant,
};

/// `f(x) = sum_i (x_i - c_i)^2` on `[0.01, 1]^d`, minimum 0 at `c`.
struct ShiftedSphere {
    centre: Vec<f64>,
    evaluations: u64,
}

impl Fitness for ShiftedSphere {
    type Score = f64;
    fn dimension(&self) -> usize {
        self.centre.len()
    }
    fn rank(&mut self, x: &[f64]) -> Rank {
        Rank { key: self.score(x), violation: 0.0 }
    }
    fn score(&mut self, x: &[f64]) -> f64 {
        self.evaluations += 1;
        x.iter().zip(&self.centre).map(|(a, c)| (a - c) * (a - c)).sum()
    }
    fn progress(score: &f64) -> f64 {
        *score
    }
    fn evaluations(&self) -> u64 {
        self.evaluations
    }
}

/// Minimise `x0 + x1` subject to `x0 * x1 >= 0.25` (violation: how far below): the optimum
/// is `x0 = x1 = 0.5`, value 1, on the constraint's boundary. Exercises Deb's rules.
struct ConstrainedSum {
    evaluations: u64,
}

impl Fitness for ConstrainedSum {
    type Score = Rank;
    fn dimension(&self) -> usize {
        2
    }
    fn rank(&mut self, x: &[f64]) -> Rank {
        self.score(x)
    }
    fn score(&mut self, x: &[f64]) -> Rank {
        self.evaluations += 1;
        Rank { key: x[0] + x[1], violation: (0.25 - x[0] * x[1]).max(0.0) }
    }
    fn progress(score: &Rank) -> f64 {
        score.key
    }
    fn evaluations(&self) -> u64 {
        self.evaluations
    }
}

fn sphere(d: usize) -> ShiftedSphere {
    ShiftedSphere { centre: (0..d).map(|i| 0.2 + 0.6 * i as f64 / d as f64).collect(), evaluations: 0 }
}

#[test]
fn every_variant_finds_the_minimum_of_a_shifted_sphere() {
    for variant in [Variant::Classic, Variant::Improved, Variant::GlobalBest] {
        let mut f = sphere(5);
        let config = HarmonyConfig { variant, iterations: 100_000, ..HarmonyConfig::default() };
        let run = harmony_search(&mut f, &config, &Control::default()).unwrap();
        // Only the improved variant's shrinking bandwidth fine-tunes: classic keeps a 5%
        // bandwidth and global-best copies components of the best, so they only get near.
        let tolerance = if variant == Variant::Improved { 1e-10 } else { 1e-3 };
        assert!(run.score < tolerance, "{variant:?}: f = {}", run.score);
        for (x, c) in run.best.iter().zip(&f.centre) {
            assert!((x - c).abs() < tolerance.sqrt(), "{variant:?}: {x} vs {c}");
        }
        assert_eq!(run.termination, Termination::Completed);
        assert_eq!(run.iterations, 100_000);
        assert_eq!(run.evaluations, f.evaluations);
        assert!(run.history.windows(2).all(|w| w[1].1 <= w[0].1), "{variant:?}: the best got worse");
        assert_eq!(run.history.last().unwrap(), &(100_000, run.score));
    }
}

#[test]
fn feasibility_comes_first_and_the_constrained_optimum_is_found() {
    let mut f = ConstrainedSum { evaluations: 0 };
    let run =
        harmony_search(&mut f, &HarmonyConfig { iterations: 200_000, ..HarmonyConfig::default() }, &Control::default())
            .unwrap();
    assert_eq!(run.score.violation, 0.0, "{:?}", run.score);
    assert!((run.score.key - 1.0).abs() < 1e-6, "{:?} at {:?}", run.score, run.best);
}

#[test]
fn parallel_runs_equal_runs_alone_and_count_their_evaluations() {
    let config = HarmonyConfig { iterations: 5_000, seed: 3, ..HarmonyConfig::default() };
    let runs = harmony_search_runs(|| sphere(3), &config, 4, &Control::default()).unwrap();
    for (r, run) in runs.iter().enumerate() {
        let alone = harmony_search(
            &mut sphere(3),
            &HarmonyConfig { seed: 3 + r as u64, ..config.clone() },
            &Control::default(),
        )
        .unwrap();
        assert_eq!(run, &alone);
        // The memory (10), the first best's score, one per iteration, one per new best.
        assert!(run.evaluations >= 5_011 && run.evaluations <= 10_011, "{}", run.evaluations);
    }
    assert!(harmony_search_runs(|| sphere(3), &config, 0, &Control::default()).is_err());
}
