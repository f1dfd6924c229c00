//! Harmony Search applied to trajectory timing: the two `Fitness` implementations, and the
//! problem-level entry points that turn the best member into interval times.
//!
//! With `ConstraintHandling::TimeScaling` (the default) every candidate shape is scaled to its
//! smallest feasible duration before it is scored (see `evaluate`), so every improvisation is
//! a feasible trajectory and the search is over shapes only. With `ConstraintHandling::Penalty` the
//! decision variables are the interval times themselves, within fixed bounds, and limit
//! violations are added to the objective: the paper's way, kept for comparison.

use crate::error::{HstrajError, Index, Result};
use crate::evaluate::{objective_at, Evaluator, Score};
use crate::harmony::{self, Control, Fitness, HarmonyConfig, Rank, SearchRun, Termination};
use crate::problem::Problem;

/// How Harmony Search handles the limits (the `constraints` setting of `HarmonyConfig`):
/// named apart from the NLP formulations' constraint vectors (`nlp`, `simultaneous`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ConstraintHandling {
    /// Scale each shape to feasibility (exact, the default). Shapes live in `[lower, upper]`.
    TimeScaling,
    /// The paper's way: intervals in seconds within `[lower, upper]`, objective plus
    /// `weight * sum of relative limit violations`.
    Penalty { weight: f64 },
}

impl ConstraintHandling {
    pub const NAMES: &'static str = "'scaling', 'penalty'";
    /// The penalty weight when none is given.
    pub const DEFAULT_PENALTY_WEIGHT: f64 = 1000.0;

    /// From the binding's names; `weight` only with `"penalty"` (default
    /// `DEFAULT_PENALTY_WEIGHT`).
    pub fn from_name(name: &str, weight: Option<f64>) -> Result<ConstraintHandling> {
        match (name, weight) {
            ("scaling", None) => Ok(ConstraintHandling::TimeScaling),
            ("scaling", Some(value)) => Err(HstrajError::OutOfRange {
                quantity: "penalty_weight",
                index: Index::None,
                range: "None (it applies to constraints='penalty' only)",
                value,
            }),
            ("penalty", weight) => {
                let weight = weight.unwrap_or(ConstraintHandling::DEFAULT_PENALTY_WEIGHT);
                if !(weight.is_finite() && weight > 0.0) {
                    return Err(HstrajError::OutOfRange {
                        quantity: "penalty_weight",
                        index: Index::None,
                        range: "(0, inf)",
                        value: weight,
                    });
                }
                Ok(ConstraintHandling::Penalty { weight })
            }
            _ => Err(HstrajError::unknown_name("constraints", ConstraintHandling::NAMES, name)),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            ConstraintHandling::TimeScaling => "scaling",
            ConstraintHandling::Penalty { .. } => "penalty",
        }
    }

    /// Default variable bounds: of the shape for time scaling (any positive range works, the
    /// scale is exact), of the intervals in seconds for the penalty (the paper's problem
    /// has intervals of 0.7 to 3 s).
    pub fn default_bounds(self) -> (f64, f64) {
        match self {
            ConstraintHandling::TimeScaling => {
                let defaults = HarmonyConfig::default();
                (defaults.lower, defaults.upper)
            }
            ConstraintHandling::Penalty { .. } => (0.1, 5.0),
        }
    }
}

/// How the search's variables beyond the intervals map to free positions: variable `x` in
/// `[lower, upper]` is the position `low_j + (high_j - low_j) (x - lower) / (upper - lower)`
/// of its joint j. A free position's window is the joint's via-point range widened by a
/// quarter of it on each side (optimal motions overshoot their via-points a little), cut to
/// the position limits when there are any; a tolerant via-point's is its box
/// (`Problem::position_bounds`) cut to its joint's window (a box of a huge tolerance is no
/// window to search, and its width can overflow).
#[derive(Debug, Clone)]
pub struct PositionMap {
    lower: f64,
    span: f64,
    /// One window per position of the decision vector.
    windows: Vec<(f64, f64)>,
    /// The positions of the last candidate (`Problem::n_positions`; empty without free knots
    /// and tolerances, so that the paper's spline takes the problem's own tables).
    free: Vec<f64>,
}

impl PositionMap {
    pub fn new(problem: &Problem, (lower, upper): (f64, f64)) -> PositionMap {
        let nj = problem.n_joints();
        let joint_windows: Vec<(f64, f64)> = (0..nj)
            .map(|j| {
                let w = problem.joint_waypoints(j);
                let (low, high) = w.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &q| (l.min(q), h.max(q)));
                let margin = 0.25 * (high - low);
                match problem.position_limits() {
                    Some(limits) => ((low - margin).max(limits.lower[j]), (high + margin).min(limits.upper[j])),
                    None => (low - margin, high + margin),
                }
            })
            .collect();
        let mut windows: Vec<(f64, f64)> = (0..problem.n_free() * nj).map(|i| joint_windows[i % nj]).collect();
        let (low, high) = problem.position_bounds();
        let boxes = low.into_iter().zip(high).skip(problem.n_free() * nj);
        windows.extend(problem.tolerant_entries().iter().zip(boxes).map(|(&e, (low, high))| {
            let (window_low, window_high) = joint_windows[e % nj];
            (low.max(window_low), high.min(window_high))
        }));
        PositionMap { lower, span: upper - lower, free: vec![0.0; windows.len()], windows }
    }

    /// The variables of free positions `q` (the inverse of `map`), clamped to the windows.
    pub fn unmap(&self, q: &[f64]) -> Vec<f64> {
        q.iter()
            .enumerate()
            .map(|(i, &v)| {
                let (low, high) = self.windows[i];
                let fraction = if high > low { ((v - low) / (high - low)).clamp(0.0, 1.0) } else { 0.5 };
                self.lower + self.span * fraction
            })
            .collect()
    }

    /// The free positions of variables `x` (the part after the intervals).
    #[inline]
    pub fn map(&mut self, x: &[f64]) -> &[f64] {
        for ((q, &v), &(low, high)) in self.free.iter_mut().zip(x).zip(&self.windows) {
            // `min`: at the top of its range a position must not round past its box.
            *q = (low + (high - low) * ((v - self.lower) / self.span)).min(high);
        }
        &self.free
    }
}

/// Shapes scaled to their best feasible duration (`Evaluator::rank`, `score`); with free
/// knots, the free positions are variables too (scaling leaves them unchanged).
#[derive(Debug, Clone)]
pub struct TimeScaling<'a> {
    problem: &'a Problem,
    evaluator: Evaluator,
    positions: PositionMap,
    evaluations: u64,
}

impl<'a> TimeScaling<'a> {
    pub fn new(problem: &'a Problem, bounds: (f64, f64)) -> TimeScaling<'a> {
        let positions = PositionMap::new(problem, bounds);
        TimeScaling { problem, evaluator: Evaluator::new(problem), positions, evaluations: 0 }
    }
}

impl Fitness for TimeScaling<'_> {
    type Score = Score;

    fn dimension(&self) -> usize {
        self.problem.n_variables()
    }
    #[inline]
    fn rank(&mut self, x: &[f64]) -> Rank {
        self.evaluations += 1;
        let (shape, rest) = x.split_at(self.problem.n_intervals());
        self.evaluator.rank(self.problem, shape, self.positions.map(rest))
    }
    #[inline]
    fn rank_if_better(&mut self, x: &[f64], cutoff: &Rank) -> Option<Rank> {
        self.evaluations += 1;
        let (shape, rest) = x.split_at(self.problem.n_intervals());
        self.evaluator.rank_if_better(self.problem, shape, self.positions.map(rest), cutoff)
    }
    fn score(&mut self, x: &[f64]) -> Score {
        self.evaluations += 1;
        let (shape, rest) = x.split_at(self.problem.n_intervals());
        self.evaluator.score(self.problem, shape, self.positions.map(rest))
    }
    fn progress(score: &Score) -> f64 {
        score.total_time
    }
    fn evaluations(&self) -> u64 {
        self.evaluations
    }
}

/// Interval times in seconds, limit violations added to the objective (the paper's way).
#[derive(Debug, Clone)]
pub struct Penalty<'a> {
    problem: &'a Problem,
    evaluator: Evaluator,
    positions: PositionMap,
    weight: f64,
    evaluations: u64,
}

impl<'a> Penalty<'a> {
    pub fn new(problem: &'a Problem, bounds: (f64, f64), weight: f64) -> Penalty<'a> {
        let positions = PositionMap::new(problem, bounds);
        Penalty { problem, evaluator: Evaluator::new(problem), positions, weight, evaluations: 0 }
    }
}

impl Fitness for Penalty<'_> {
    type Score = Score;

    fn dimension(&self) -> usize {
        self.problem.n_variables()
    }
    fn rank(&mut self, x: &[f64]) -> Rank {
        let s = self.score(x);
        Rank { key: s.objective, violation: s.violation }
    }
    fn score(&mut self, x: &[f64]) -> Score {
        self.evaluations += 1;
        let problem = self.problem;
        let (h, rest) = x.split_at(problem.n_intervals());
        let peaks = self.evaluator.peaks(problem, h, self.positions.map(rest));
        let (v, a, j) = peaks.limit_ratios(problem);
        let excess = (v - 1.0).max(0.0) + (a - 1.0).max(0.0) + (j - 1.0).max(0.0) + peaks.position_violation(problem);
        let value = objective_at(problem, peaks, h) + self.weight * excess;
        let total_time: f64 = h.iter().sum();
        if value.is_finite() && peaks.all_finite_kinematics() {
            Score { scale: 1.0, total_time, objective: value, violation: 0.0 }
        } else {
            Score::WORST
        }
    }
    fn progress(score: &Score) -> f64 {
        score.total_time
    }
    fn evaluations(&self) -> u64 {
        self.evaluations
    }
}

/// A search on a problem: the best interval times and the run's record.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchResult {
    /// The best intervals found (scaled to feasibility under time scaling).
    pub intervals: Vec<f64>,
    /// Their positions (`Problem::n_positions`: the free knots' `(n_free, N)` knot-major,
    /// then the tolerant via-points'; empty without either).
    pub free_positions: Vec<f64>,
    pub score: Score,
    pub iterations: u64,
    pub evaluations: u64,
    /// `(iteration, best total time)` along the run.
    pub history: Vec<(u64, f64)>,
    pub seed: u64,
    pub termination: Termination,
}

impl SearchResult {
    fn from_run(problem: &Problem, config: &HarmonyConfig, run: SearchRun<Score>) -> Result<SearchResult> {
        let score = run.score;
        if !(score.total_time.is_finite() && score.total_time > 0.0) {
            return Err(HstrajError::Overflow(format!(
                "no candidate had a representable duration (best {})",
                score.total_time
            )));
        }
        let (shape, rest) = run.best.split_at(problem.n_intervals());
        Ok(SearchResult {
            // The penalty's scale is 1.0, which leaves its intervals exactly as they are.
            intervals: shape.iter().map(|&d| d * score.scale).collect(),
            free_positions: PositionMap::new(problem, (config.lower, config.upper)).map(rest).to_vec(),
            score,
            iterations: run.iterations,
            evaluations: run.evaluations,
            history: run.history,
            seed: run.seed,
            termination: run.termination,
        })
    }
}

/// One seeded Harmony Search for the timing of `problem`.
pub fn harmony_search(
    problem: &Problem,
    config: &HarmonyConfig,
    constraints: ConstraintHandling,
    control: &Control,
) -> Result<SearchResult> {
    let bounds = (config.lower, config.upper);
    let run = match constraints {
        ConstraintHandling::TimeScaling => {
            harmony::harmony_search(&mut TimeScaling::new(problem, bounds), config, control)?
        }
        ConstraintHandling::Penalty { weight } => {
            harmony::harmony_search(&mut Penalty::new(problem, bounds, weight), config, control)?
        }
    };
    SearchResult::from_run(problem, config, run)
}

/// `runs` independent searches in parallel (see `harmony::harmony_search_runs`), in run order.
pub fn harmony_search_runs(
    problem: &Problem,
    config: &HarmonyConfig,
    constraints: ConstraintHandling,
    runs: usize,
    control: &Control,
) -> Result<Vec<SearchResult>> {
    harmony_search_runs_from(problem, config, constraints, runs, control, &[], false)
}

/// `harmony_search_runs` with known motions in every run's memory: `starts` are decision
/// vectors (the intervals, then the free positions, `problem.n_variables()` long), mapped to
/// the search's variables (a shape scaled so that its longest interval is the upper bound,
/// positions into their windows; both clamped to the bounds), filling each memory when
/// `fill` (`harmony::harmony_search_from`). With none, the same bits as
/// `harmony_search_runs`.
pub fn harmony_search_runs_from(
    problem: &Problem,
    config: &HarmonyConfig,
    constraints: ConstraintHandling,
    runs: usize,
    control: &Control,
    starts: &[Vec<f64>],
    fill: bool,
) -> Result<Vec<SearchResult>> {
    let bounds = (config.lower, config.upper);
    let starts =
        starts.iter().map(|z| search_variables(problem, bounds, constraints, z)).collect::<Result<Vec<_>>>()?;
    let runs = match constraints {
        ConstraintHandling::TimeScaling => harmony::harmony_search_runs_from(
            || TimeScaling::new(problem, bounds),
            config,
            runs,
            control,
            &starts,
            fill,
        )?,
        ConstraintHandling::Penalty { weight } => harmony::harmony_search_runs_from(
            || Penalty::new(problem, bounds, weight),
            config,
            runs,
            control,
            &starts,
            fill,
        )?,
    };
    runs.into_iter().map(|run| SearchResult::from_run(problem, config, run)).collect()
}

/// The error `harmony_search_runs` would raise for the settings and sizes of `runs` searches
/// of `config` on `problem`, without searching: for a caller that searches another problem
/// first (Harmony Search with free knots searches the spline without them), so that a size
/// too large is refused before that work, not after it.
pub fn check_search_sizes(problem: &Problem, config: &HarmonyConfig, runs: usize) -> Result<()> {
    // Both fitnesses (`TimeScaling`, `Penalty`) search the decision vector's variables.
    harmony::check_sizes(config, runs, problem.n_variables())
}

/// The search's variables of the decision vector `z` (see `harmony_search_runs_from`).
fn search_variables(
    problem: &Problem,
    bounds: (f64, f64),
    constraints: ConstraintHandling,
    z: &[f64],
) -> Result<Vec<f64>> {
    if z.len() != problem.n_variables() {
        return Err(HstrajError::WrongLength {
            quantity: "starts",
            expected: problem.n_variables(),
            hint: " (the intervals, then the free positions)",
            got: z.len(),
        });
    }
    let (h, free) = z.split_at(problem.n_intervals());
    problem.check_intervals_named("starts", h)?;
    problem.check_positions(free)?;
    let factor = match constraints {
        ConstraintHandling::TimeScaling => bounds.1 / h.iter().fold(0.0, |m: f64, &v| m.max(v)),
        ConstraintHandling::Penalty { .. } => 1.0,
    };
    let mut x: Vec<f64> = h.iter().map(|&v| (v * factor).clamp(bounds.0, bounds.1)).collect();
    x.extend(PositionMap::new(problem, bounds).unmap(free));
    Ok(x)
}
