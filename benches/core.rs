//! criterion benches of the core: one candidate evaluation on the paper's problem (at rest
//! and in motion at its ends), a full
//! 200,000-iteration search, the cost per iteration against problem size, and one native
//! local solve of the free-knot formulation from each of the paper's continuation starts,
//! the long-path solve of two random walks, and one factorization of a long path's KKT
//! matrix by the core's LDL^T and by faer's.

use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion, Throughput};
use hstraj::paper::paper_problem;
use hstraj::{harmony_search, native, ConstraintHandling, Control, Evaluator, HarmonyConfig, Problem};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::hint::black_box;

/// A reproducible problem of any size: uniform random via-points in [-90, 90), paper-like limits.
fn sized_problem(n_joints: usize, n_points: usize) -> Problem {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x9e37_79b9_7f4a_7c15);
    let rows: Vec<f64> = (0..n_points * n_joints).map(|_| rng.random_range(-90.0..90.0)).collect();
    let limits = |base: f64| (0..n_joints).map(|j| base + 10.0 * j as f64).collect::<Vec<_>>();
    Problem::new(&rows, n_joints, &limits(100.0), &limits(60.0), &limits(70.0)).unwrap()
}

fn candidate_evaluation(c: &mut Criterion) {
    let problem = paper_problem();
    let mut evaluator = Evaluator::new(&problem);
    let shape = [0.24, 0.71, 0.97, 0.59, 0.29];
    // `rank` is what the search calls per candidate; `score` adds the cbrt of the scale.
    c.bench_function("evaluate/paper rank (spline + peaks + time scaling)", |b| {
        b.iter(|| evaluator.rank(&problem, black_box(&shape), &[]))
    });
    c.bench_function("evaluate/paper score (rank + exact scale)", |b| {
        b.iter(|| evaluator.score(&problem, black_box(&shape), &[]))
    });
    // As the search meets most candidates late in a run: worse than the memory's worst, and
    // turned away on the acceleration and jerk peaks alone.
    let cutoff = hstraj::Rank { key: 1e-3 * evaluator.rank(&problem, &shape, &[]).key, violation: 0.0 };
    c.bench_function("evaluate/paper rank_if_better, rejected early", |b| {
        b.iter(|| evaluator.rank_if_better(&problem, black_box(&shape), &[], &cutoff))
    });
    // In motion at both ends (the README's example states): the scale found numerically.
    let nj = problem.n_joints();
    let moving = problem
        .clone()
        .with_end_states(hstraj::ends::EndStates {
            start_velocity: vec![30.0, -20.0, 0.0, 10.0, 0.0, 5.0],
            start_acceleration: vec![10.0; nj],
            end_velocity: vec![0.0, 0.0, -15.0, 0.0, 20.0, 0.0],
            end_acceleration: vec![0.0; nj],
        })
        .unwrap();
    let mut in_motion = Evaluator::new(&moving);
    let short_ends = [0.05, 0.71, 0.97, 0.59, 0.05];
    c.bench_function("evaluate/paper in motion score (numerical scale)", |b| {
        b.iter(|| in_motion.score(&moving, black_box(&short_ends), &[]))
    });
}

fn full_search(c: &mut Criterion) {
    let problem = paper_problem();
    let mut group = c.benchmark_group("search");
    group.sample_size(20);
    group.bench_function("paper/200k iterations", |b| {
        b.iter_batched(
            Control::default,
            |control| {
                harmony_search(&problem, &HarmonyConfig::default(), ConstraintHandling::TimeScaling, &control).unwrap()
            },
            BatchSize::SmallInput,
        )
    });
    group.finish();
}

fn scaling(c: &mut Criterion) {
    let mut group = c.benchmark_group("iteration-cost");
    group.sample_size(15);
    const ITERATIONS: u64 = 20_000;
    for &joints in &[1usize, 6, 7, 12] {
        for &points in &[4usize, 16, 64, 256] {
            let problem = sized_problem(joints, points);
            let config = HarmonyConfig { iterations: ITERATIONS, ..HarmonyConfig::default() };
            group.throughput(Throughput::Elements(ITERATIONS));
            group.bench_with_input(BenchmarkId::new(format!("joints={joints}"), points), &problem, |b, problem| {
                b.iter(|| {
                    harmony_search(problem, &config, ConstraintHandling::TimeScaling, &Control::default()).unwrap()
                })
            });
        }
    }
    group.finish();
}

/// One native solve from the start the continuation gives level `e` of the paper's problem
/// (tests/data/paper_continuation_starts.txt, IPOPT's end points of the level below).
fn native_solve(c: &mut Criterion) {
    let text = include_str!("../tests/data/paper_continuation_starts.txt");
    let mut group = c.benchmark_group("native");
    group.sample_size(10);
    for line in text.lines().filter(|line| !line.starts_with('#') && !line.trim().is_empty()) {
        let mut numbers = line.split_whitespace();
        let e: usize = numbers.next().unwrap().parse().unwrap();
        let start: Vec<f64> = numbers.skip(1).map(|v| v.parse().unwrap()).collect();
        let problem = paper_problem().with_free_knots(&[e, e, e]).unwrap();
        group.bench_with_input(BenchmarkId::new("paper solve, free knots", e), &start, |b, start| {
            b.iter(|| {
                native::solve(&problem, start, &native::default_options(), native::Variables::Raw, &Control::default())
            })
        });
    }
    group.finish();
}

/// A random walk of `n_points` via-points (steps uniform in [-30, 30) degrees) with the
/// paper's limits cycled over `n_joints` joints: the long paths of `benches/scale.py`, from
/// another generator (so other walks, and other times, than that script's).
fn walk_problem(n_points: usize, n_joints: usize) -> Problem {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0);
    let mut position = vec![0.0; n_joints];
    let mut rows = Vec::with_capacity(n_points * n_joints);
    for _ in 0..n_points {
        for q in position.iter_mut() {
            *q += rng.random_range(-30.0..30.0);
            rows.push(*q);
        }
    }
    let cycled = |limits: &[f64]| (0..n_joints).map(|j| limits[j % limits.len()]).collect::<Vec<_>>();
    use hstraj::paper::{MAX_ACCELERATION, MAX_JERK, MAX_VELOCITY};
    Problem::new(&rows, n_joints, &cycled(&MAX_VELOCITY), &cycled(&MAX_ACCELERATION), &cycled(&MAX_JERK)).unwrap()
}

/// Equal intervals scaled to the limits (the naive start of `Problem.naive_start`).
fn equal_intervals(problem: &Problem) -> Vec<f64> {
    let ones = vec![1.0; problem.n_intervals()];
    let scale = Evaluator::new(problem).score(problem, &ones, &[]).scale;
    ones.iter().map(|h| h * scale).collect()
}

/// The long-path solve of the default (`_strategies.solve_long_path`: scaled variables,
/// `native::long_path_options`) from equal intervals scaled to the limits, its analysis
/// included.
fn long_path(c: &mut Criterion) {
    let mut group = c.benchmark_group("native long path");
    group.sample_size(10);
    let options = native::long_path_options();
    for (points, joints) in [(128, 6), (256, 7)] {
        let problem = walk_problem(points, joints);
        let start = equal_intervals(&problem);
        group.bench_function(format!("{points} x {joints}"), |b| {
            b.iter(|| native::solve(&problem, &start, &options, native::Variables::Scaled, &Control::default()))
        });
    }
    group.finish();
}

/// One numeric factorization of the KKT matrix of the 256 x 7 long path at its start (the
/// Hessian of the objective alone, unit bound terms), by the core's LDL^T (`kkt`) and by
/// faer's simplicial one, which it replaces and must match to the bit.
fn kkt_factor(c: &mut Criterion) {
    use hstraj::interior::{Analysis, Nlp};
    use hstraj::kkt::InertiaTest;
    use hstraj::simultaneous::{BoundedNlp, SimultaneousNlp};
    let problem = walk_problem(256, 7);
    let simultaneous = SimultaneousNlp::new(&problem);
    let nlp = BoundedNlp { nlp: &simultaneous, interval_floor: 0.0, scale: vec![1.0; simultaneous.n_variables()] };
    let x = simultaneous.start(&equal_intervals(&problem)).unwrap();
    let (n, m) = (nlp.n_variables(), nlp.n_constraints());
    let mut hessian = vec![0.0; nlp.hessian_structure().0.len()];
    nlp.hessian_values(&x, 1.0, &vec![0.0; m], &mut hessian);
    let mut jacobian = vec![0.0; nlp.jacobian_structure().0.len()];
    nlp.jacobian_values(&x, &mut jacobian);
    let mut values = hessian;
    values.extend(jacobian);
    values.extend((0..n + m).map(|i| if i < n { 1.0 } else { -1.0 }));
    let mut factor = Analysis::new(&nlp).unwrap().kkt().clone();
    let mut group = c.benchmark_group("kkt factor");
    group.sample_size(20);
    group.bench_function("256 x 7 long path, core", |b| {
        b.iter(|| factor.factor(black_box(&values), InertiaTest::Signs))
    });
    group.bench_function("256 x 7 long path, faer", |b| b.iter(|| factor.factor_with_faer(black_box(&values))));
    group.finish();
}

criterion_group!(benches, candidate_evaluation, full_search, scaling, native_solve, long_path, kkt_factor);
criterion_main!(benches);
