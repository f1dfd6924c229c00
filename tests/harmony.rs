//! Harmony Search on analytic functions with known optima: the search is generic over a
//! `Fitness` and knows nothing of splines.

use hstraj::harmony::{
    harmony_search, harmony_search_from, harmony_search_runs, harmony_search_runs_from, Control, Fitness,
    HarmonyConfig, Rank, Termination, Variant,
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

#[test]
fn starts_in_the_memory_are_kept_until_something_better_comes() {
    let config = HarmonyConfig { iterations: 300, seed: 5, ..HarmonyConfig::default() };
    // No starts: the same run, bit for bit.
    let plain = harmony_search(&mut sphere(4), &config, &Control::default()).unwrap();
    let none = harmony_search_from(&mut sphere(4), &config, &Control::default(), &[]).unwrap();
    assert_eq!(plain, none);
    // The minimum as a start: 300 iterations cannot lose it, and nothing beats it.
    let centre = sphere(4).centre;
    let run = harmony_search_from(&mut sphere(4), &config, &Control::default(), std::slice::from_ref(&centre)).unwrap();
    assert_eq!(run.score, 0.0);
    assert_eq!(run.best, centre);
    assert!(plain.score > 1e-4, "300 iterations alone get only near: {}", plain.score);
    // A start near the minimum, off the bounds in one coordinate: clamped, then improved on.
    let mut near = centre.clone();
    near[0] = -5.0;
    let clamped = harmony_search_from(&mut sphere(4), &config, &Control::default(), &[near]).unwrap();
    assert!(clamped.score <= (0.01 - centre[0]).powi(2), "{}", clamped.score);
    // Wrong lengths, too many starts, non-finite values.
    let control = Control::default();
    assert!(harmony_search_from(&mut sphere(4), &config, &control, &[vec![0.5; 3]]).is_err());
    assert!(harmony_search_from(&mut sphere(4), &config, &control, &vec![centre.clone(); 11]).is_err());
    assert!(harmony_search_from(&mut sphere(4), &config, &control, &[vec![f64::NAN; 4]]).is_err());
}

#[test]
fn one_start_filling_the_memory_is_hms_copies_of_it_bit_for_bit() {
    let config = HarmonyConfig { iterations: 2_000, hms: 10, seed: 3, ..HarmonyConfig::default() };
    let start = vec![0.3, 0.7, 0.2, 0.9];
    let control = Control::default();
    let copies = harmony_search_runs_from(|| sphere(4), &config, 2, &control, &vec![start.clone(); 10], false).unwrap();
    let filled =
        harmony_search_runs_from(|| sphere(4), &config, 2, &control, std::slice::from_ref(&start), true).unwrap();
    for (a, b) in copies.iter().zip(&filled) {
        assert_eq!(a.best, b.best);
        assert_eq!(a.score.to_bits(), b.score.to_bits());
    }
}
