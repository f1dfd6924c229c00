//! Harmony Search (Geem et al. 2001) over a box `[lower, upper]^d`, as the paper runs it, with
//! the improved (Mahdavi et al. 2007) and global-best (Omran & Mahdavi 2008) variants.
//!
//! This module knows nothing of splines: what it optimises is a `Fitness` (the dimension, an
//! order on candidates, and a full score of the best one). `search` implements it for
//! trajectory timing; `tests/harmony.rs` runs it on analytic functions with known optima.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;

use crate::error::{check_range, HstrajError, Index, Request, Result};

/// How the search orders candidates: feasibility first, then a key monotone in the
/// objective.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rank {
    pub key: f64,
    pub violation: f64,
}

impl Rank {
    pub const WORST: Rank = Rank { key: f64::INFINITY, violation: f64::INFINITY };

    /// Smaller violation wins, then the smaller key (Deb's rules). NaN never wins.
    #[inline]
    pub fn better_than(&self, other: &Rank) -> bool {
        if self.violation != other.violation {
            self.violation < other.violation
        } else {
            self.key < other.key
        }
    }
}

/// What Harmony Search optimises. Implementations own their scratch buffers, so that the
/// search loop does not allocate, and count their evaluations.
pub trait Fitness {
    /// The full evaluation of a candidate, computed for the best member only.
    type Score: Copy;

    /// Number of decision variables.
    fn dimension(&self) -> usize;

    /// The rank of a candidate (the search's inner loop).
    fn rank(&mut self, x: &[f64]) -> Rank;

    /// `Some(rank)` when `x` ranks better than `cutoff` (the memory's worst member), `None`
    /// otherwise. Implementations may turn a candidate away on a cheap lower bound of its
    /// key; the default ranks it fully.
    #[inline]
    fn rank_if_better(&mut self, x: &[f64], cutoff: &Rank) -> Option<Rank> {
        let rank = self.rank(x);
        rank.better_than(cutoff).then_some(rank)
    }

    fn score(&mut self, x: &[f64]) -> Self::Score;

    /// The number recorded along the run for convergence plots (the best total time, for
    /// trajectories).
    fn progress(score: &Self::Score) -> f64;

    /// Candidates evaluated so far (`rank`, `rank_if_better` and `score` calls).
    fn evaluations(&self) -> u64;
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// Fixed PAR and bandwidth (the paper's HS).
    Classic,
    /// PAR rising linearly from `par` to `par_final`, bandwidth falling exponentially from
    /// `bw` to `bw_final` over the run (Mahdavi et al. 2007).
    Improved,
    /// Pitch adjustment copies a random component of the best harmony (Omran & Mahdavi
    /// 2008), with the improved variant's PAR schedule.
    GlobalBest,
}

impl Variant {
    pub const NAMES: &'static str = "'classic', 'improved', 'global-best'";

    pub fn from_name(name: &str) -> Result<Variant> {
        match name {
            "classic" => Ok(Variant::Classic),
            "improved" => Ok(Variant::Improved),
            "global-best" => Ok(Variant::GlobalBest),
            _ => Err(HstrajError::unknown_name("variant", Variant::NAMES, name)),
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Variant::Classic => "classic",
            Variant::Improved => "improved",
            Variant::GlobalBest => "global-best",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct HarmonyConfig {
    pub iterations: u64,
    /// Harmony memory size.
    pub hms: usize,
    /// Harmony memory considering rate.
    pub hmcr: f64,
    /// Pitch adjusting rate (the start value for the improved and global-best variants).
    pub par: f64,
    /// Final PAR of the improved and global-best variants.
    pub par_final: f64,
    /// Bandwidth as a fraction of each variable's range (start value for `Improved`).
    pub bw: f64,
    /// Final bandwidth of the improved variant.
    pub bw_final: f64,
    pub variant: Variant,
    /// Bounds of every decision variable.
    pub lower: f64,
    pub upper: f64,
    pub seed: u64,
    /// Number of (iteration, best progress value) points kept for convergence plots.
    pub history_points: usize,
}

impl Default for HarmonyConfig {
    /// Measured best on the paper's problem over seeds 0..19 (`benches/tune.py`, its table in
    /// BENCHMARKS.md): the improved variant with a small memory, PAR rising from 0.7 and the
    /// bandwidth shrinking from 5% to 1e-7 of the range.
    fn default() -> Self {
        HarmonyConfig {
            iterations: 200_000,
            hms: 10,
            hmcr: 0.95,
            par: 0.7,
            par_final: 0.9,
            bw: 0.05,
            bw_final: 1e-7,
            variant: Variant::Improved,
            lower: 0.01,
            upper: 1.0,
            seed: 0,
            history_points: 500,
        }
    }
}

impl HarmonyConfig {
    /// Largest iteration budget: the loop counter and the progress count are `u64`, and the
    /// schedules divide by the budget as an f64.
    pub const MAX_ITERATIONS: u64 = (1 << 63) - 1;
    pub const MAX_HMS: usize = 100_000;
    pub const MAX_HISTORY_POINTS: usize = 1_000_000;

    /// The allowed range of each integer setting, as errors write it.
    pub fn integer_range(quantity: &str) -> &'static str {
        match quantity {
            "iterations" => "[1, 2^63)",
            "hms" => "[1, 100000]",
            "history_points" => "[1, 1000000]",
            "runs" => "[1, 100000]",
            _ => "[0, 2^64)",
        }
    }

    pub fn validate(&self) -> Result<()> {
        let count = |quantity, value: u64, max: u64| {
            check_range(quantity, Self::integer_range(quantity), value as f64, 1.0..=max as f64)
        };
        count("iterations", self.iterations, Self::MAX_ITERATIONS)?;
        count("hms", self.hms as u64, Self::MAX_HMS as u64)?;
        count("history_points", self.history_points as u64, Self::MAX_HISTORY_POINTS as u64)?;
        for (quantity, value) in [("hmcr", self.hmcr), ("par", self.par), ("par_final", self.par_final)] {
            check_range(quantity, "[0, 1]", value, 0.0..=1.0)?;
        }
        let open = |quantity, label, value: f64, ok: bool| {
            if ok {
                Ok(())
            } else {
                Err(HstrajError::OutOfRange { quantity, index: Index::None, range: label, value })
            }
        };
        open("bw", "(0, 1]", self.bw, self.bw > 0.0 && self.bw <= 1.0)?;
        open("bw_final", "(0, bw]", self.bw_final, self.bw_final > 0.0 && self.bw_final <= self.bw)?;
        open("lower", "(0, upper)", self.lower, self.lower > 0.0 && self.lower < self.upper)?;
        open("upper", "(lower, inf)", self.upper, self.upper.is_finite() && self.upper > self.lower)?;
        Ok(())
    }
}

/// Shared with the caller while a search runs: a stop request (Ctrl-C), an optional
/// deadline, and the iterations done so far (for a progress bar). All are polled every
/// `POLL_EVERY` iterations.
#[derive(Debug, Default)]
pub struct Control {
    pub stop: AtomicBool,
    pub iterations_done: AtomicU64,
    pub deadline: Option<Instant>,
}

impl Control {
    /// A control whose runs stop at `deadline`.
    pub fn with_deadline(deadline: Option<Instant>) -> Control {
        Control { deadline, ..Control::default() }
    }

    /// A control whose runs stop `time_limit` seconds from now (positive; `None`: no limit).
    pub fn with_time_limit(time_limit: Option<f64>) -> Result<Control> {
        let Some(seconds) = time_limit else { return Ok(Control::default()) };
        crate::error::check_positive("time_limit", Index::None, seconds)?;
        // Beyond what `Duration` holds (about 5.8e11 years) is no limit at all.
        Ok(Control::with_deadline(
            std::time::Duration::try_from_secs_f64(seconds).ok().and_then(|d| Instant::now().checked_add(d)),
        ))
    }
}

/// Iterations between two polls of the `Control`: rare enough to cost nothing, frequent
/// enough that a stop request or a deadline is met within a millisecond.
const POLL_EVERY: u64 = 1024;

/// Why a search ended (argmin's `TerminationReason`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// The iteration budget was used.
    Completed,
    /// The caller asked it to stop (`Control::stop`, Ctrl-C in the binding).
    Interrupted,
    /// `Control::deadline` passed.
    TimeLimit,
}

impl Termination {
    pub fn name(self) -> &'static str {
        match self {
            Termination::Completed => "completed",
            Termination::Interrupted => "interrupted",
            Termination::TimeLimit => "time_limit",
        }
    }
}

/// One search: the best member, its score, and the run's record.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchRun<S> {
    pub best: Vec<f64>,
    pub score: S,
    pub iterations: u64,
    /// Candidates evaluated.
    pub evaluations: u64,
    /// `(iteration, progress value of the best member)` along the run.
    pub history: Vec<(u64, f64)>,
    pub seed: u64,
    pub termination: Termination,
}

fn index_of_worst(ranks: &[Rank]) -> usize {
    let mut worst = 0;
    for (i, r) in ranks.iter().enumerate() {
        if ranks[worst].better_than(r) {
            worst = i;
        }
    }
    worst
}

/// One seeded Harmony Search. Allocates its memory once; the loop itself does not allocate
/// (the history is reserved up front). Ends early, with the best member found so far, when
/// `control` asks it to stop or its deadline passes.
pub fn harmony_search<F: Fitness>(
    fitness: &mut F,
    config: &HarmonyConfig,
    control: &Control,
) -> Result<SearchRun<F::Score>> {
    harmony_search_from(fitness, config, control, &[])
}

/// `harmony_search` with known points in its memory: the memory is drawn at random as
/// always (so the run draws the same numbers as without them), then its first members are
/// replaced by `starts` (each `dimension()` long, clamped to the bounds; at most `hms` of
/// them). With no starts it is `harmony_search`, bit for bit.
pub fn harmony_search_from<F: Fitness>(
    fitness: &mut F,
    config: &HarmonyConfig,
    control: &Control,
    starts: &[Vec<f64>],
) -> Result<SearchRun<F::Score>> {
    config.validate()?;
    let dim = fitness.dimension();
    check_starts(starts, dim, config.hms)?;
    let hms = config.hms;
    let (lower, upper) = (config.lower, config.upper);
    let span = upper - lower;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(config.seed);

    let mut memory = vec![0.0; hms * dim];
    let mut ranks = vec![Rank::WORST; hms];
    for (member, rank) in memory.chunks_exact_mut(dim).zip(ranks.iter_mut()) {
        for x in member.iter_mut() {
            *x = lower + span * rng.random::<f64>();
        }
        *rank = fitness.rank(member);
    }
    for ((member, rank), start) in memory.chunks_exact_mut(dim).zip(ranks.iter_mut()).zip(starts) {
        for (x, &v) in member.iter_mut().zip(start) {
            *x = v.clamp(lower, upper);
        }
        *rank = fitness.rank(member);
    }
    let mut worst = index_of_worst(&ranks);
    let mut best = (0..hms).fold(0, |b, i| if ranks[i].better_than(&ranks[b]) { i } else { b });
    // The full score of the best member, recomputed when it changes.
    let mut best_score = fitness.score(&memory[best * dim..(best + 1) * dim]);

    let history_every = (config.iterations / config.history_points.max(1) as u64).max(1);
    let mut history = Vec::with_capacity(config.history_points + 2);
    history.push((0, F::progress(&best_score)));

    let mut candidate = vec![0.0; dim];
    // Schedules as running products and sums rather than an `exp` per iteration; over 2^63
    // steps the drift stays below 1e-9 relative.
    let total = config.iterations as f64;
    let scheduled = config.variant != Variant::Classic;
    let (mut par, par_step) = (config.par, if scheduled { (config.par_final - config.par) / total } else { 0.0 });
    let (mut bw, bw_factor) = (
        config.bw,
        if config.variant == Variant::Improved { ((config.bw_final / config.bw).ln() / total).exp() } else { 1.0 },
    );
    let mut done = 0;
    let mut termination = Termination::Completed;
    for it in 0..config.iterations {
        if it % POLL_EVERY == 0 && it > 0 {
            control.iterations_done.fetch_add(POLL_EVERY, Ordering::Relaxed);
            if control.stop.load(Ordering::Relaxed) {
                termination = Termination::Interrupted;
                break;
            }
            if control.deadline.is_some_and(|deadline| Instant::now() >= deadline) {
                termination = Termination::TimeLimit;
                break;
            }
        }
        let step = bw * span;
        for i in 0..dim {
            let x = if rng.random::<f64>() < config.hmcr {
                let from = rng.random_range(0..hms);
                let mut x = memory[from * dim + i];
                if rng.random::<f64>() < par {
                    x = match config.variant {
                        Variant::GlobalBest => memory[best * dim + rng.random_range(0..dim)],
                        _ => x + step * (2.0 * rng.random::<f64>() - 1.0),
                    };
                }
                x
            } else {
                lower + span * rng.random::<f64>()
            };
            candidate[i] = x.clamp(lower, upper);
        }
        if let Some(rank) = fitness.rank_if_better(&candidate, &ranks[worst]) {
            // Compared before the replacement: the worst member can be the best one too
            // (when the memory has converged to equal members).
            let new_best = rank.better_than(&ranks[best]);
            memory[worst * dim..(worst + 1) * dim].copy_from_slice(&candidate);
            ranks[worst] = rank;
            if new_best {
                best = worst;
                best_score = fitness.score(&candidate);
            }
            worst = index_of_worst(&ranks);
        }
        par += par_step;
        bw *= bw_factor;
        done = it + 1;
        if done % history_every == 0 {
            history.push((done, F::progress(&best_score)));
        }
    }
    control.iterations_done.fetch_add(done % POLL_EVERY, Ordering::Relaxed);
    if history.last().map(|h| h.0) != Some(done) {
        history.push((done, F::progress(&best_score)));
    }
    Ok(SearchRun {
        best: memory[best * dim..(best + 1) * dim].to_vec(),
        score: best_score,
        iterations: done,
        evaluations: fitness.evaluations(),
        history,
        seed: config.seed,
        termination,
    })
}

/// `runs` independent searches in parallel (rayon), each on its own `make_fitness()`; run r
/// uses seed `config.seed + r`, so a run's result does not depend on how many others run
/// beside it. In run order.
pub fn harmony_search_runs<F, M>(
    make_fitness: M,
    config: &HarmonyConfig,
    runs: usize,
    control: &Control,
) -> Result<Vec<SearchRun<F::Score>>>
where
    F: Fitness,
    F::Score: Send,
    M: Fn() -> F + Sync,
{
    harmony_search_runs_from(make_fitness, config, runs, control, &[], false)
}

/// `harmony_search_runs` with every run's memory holding `starts` (see
/// `harmony_search_from`), or, with `fill`, every member of it holding them in turn (one
/// start fills the memory with copies of itself, as `hms` copies of it would, without the
/// caller holding them).
pub fn harmony_search_runs_from<F, M>(
    make_fitness: M,
    config: &HarmonyConfig,
    runs: usize,
    control: &Control,
    starts: &[Vec<f64>],
    fill: bool,
) -> Result<Vec<SearchRun<F::Score>>>
where
    F: Fitness,
    F::Score: Send,
    M: Fn() -> F + Sync,
{
    check_sizes(config, runs, make_fitness().dimension())?;
    let filled: Vec<Vec<f64>>;
    let starts = if fill && !starts.is_empty() {
        filled = (0..config.hms).map(|i| starts[i % starts.len()].clone()).collect();
        &filled[..]
    } else {
        starts
    };
    let run = |r: u64| {
        let config = HarmonyConfig { seed: config.seed.wrapping_add(r), ..config.clone() };
        harmony_search_from(&mut make_fitness(), &config, control, starts)
    };
    // One run on the calling thread: through rayon it waited for a free worker of the pool,
    // behind any other caller's queued tasks (the Python binding's concurrent calls).
    if runs == 1 {
        return std::iter::once(run(0)).collect();
    }
    (0..runs as u64).into_par_iter().map(run).collect()
}

/// Starts for the memory: each as long as the search's variables, finite, at most `hms`.
fn check_starts(starts: &[Vec<f64>], dimension: usize, hms: usize) -> Result<()> {
    if starts.len() > hms {
        return Err(HstrajError::OutOfRange {
            quantity: "starts",
            index: Index::None,
            range: "at most hms of them",
            value: starts.len() as f64,
        });
    }
    for (k, start) in starts.iter().enumerate() {
        if start.len() != dimension {
            return Err(HstrajError::WrongLength {
                quantity: "starts",
                expected: dimension,
                hint: " (one value per variable of the search)",
                got: start.len(),
            });
        }
        for (i, &v) in start.iter().enumerate() {
            if !v.is_finite() {
                return Err(HstrajError::NotFinite {
                    quantity: "starts",
                    index: Index::Entry(k * dimension + i),
                    value: v,
                });
            }
        }
    }
    Ok(())
}

/// The settings of `runs` searches of `config` in `dimension` variables, and the sizes they
/// ask for, checked against the request budget before anything is allocated: each run's
/// memory (hms times the dimension) and every run's best point. (Called by
/// `harmony_search_runs_from` rather than by `harmony_search_from`: there, this code cost the
/// 200k search 3%, by how the loop beside it was compiled; criterion, measured.)
pub fn check_sizes(config: &HarmonyConfig, runs: usize, dimension: usize) -> Result<()> {
    check_runs(runs)?;
    config.validate()?;
    let hms = config.hms as f64;
    let memory = Request {
        quantity: "hms",
        value: hms,
        count: hms * dimension as f64,
        what: "memory values",
        item_bytes: 8.0,
        hint: "use a smaller hms (or fewer free knots)",
    };
    memory.check()?;
    let count = runs as f64 * dimension as f64;
    Request { quantity: "runs", value: runs as f64, count, what: "result values", hint: "use fewer runs", ..memory }
        .check()
}

/// Most independent runs one call takes.
pub const MAX_RUNS: usize = 100_000;

pub fn check_runs(runs: usize) -> Result<()> {
    check_range("runs", HarmonyConfig::integer_range("runs"), runs as f64, 1.0..=MAX_RUNS as f64)
}
