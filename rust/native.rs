//! The native local solver: the simultaneous formulation (`simultaneous`) solved by the
//! interior-point method (`interior`) from a decision vector, its end point scaled to its
//! smallest feasible duration by the exact time scaling (`evaluate`), as every other local
//! solver's is. No Python in the loop; the binding releases the GIL around it.

use crate::evaluate::{Evaluator, Score};
use crate::harmony::Control;
use crate::interior::{self, Options, Status};
use crate::kkt::InertiaTest;
use crate::problem::Problem;
use crate::simultaneous::{BoundedNlp, SimultaneousNlp};

/// Smallest interval, relative to the start's mean interval: where two knots merge the
/// spline system is so ill-conditioned that the exact time scaling of the result misses
/// (the IPOPT path's floor, measured there).
pub const INTERVAL_FLOOR: f64 = 1e-3;

/// The options the free-knot continuation's starts were measured with: the barrier starts
/// at IPOPT's default and a start on a bound is pushed 1% inside. (A smaller first barrier
/// parameter, 1e-3 with a push of 1e-6, reached worse local optima from the same starts at
/// two and four free knots per interval; BENCHMARKS.md, "Native solver".)
pub fn default_options() -> Options {
    Options {
        tol: 1e-10,
        constraint_tol: 1e-10,
        max_iterations: 150,
        mu_init: 0.1,
        bound_push: 1e-2,
        theta_max_factor: 10.0,
        inertia: InertiaTest::Signs,
        print: false,
    }
}

/// The long-path solve without free knots (the default's beyond
/// `_solve.AUTO_HS_UP_TO` via-points, `_strategies.solve_long_path`, which reads these two
/// values from here, as `benches/core.rs` does): in scaled variables, from the naive start.
/// With a tolerance of 1e-10 the end point's total time is above the optimum by about
/// 6e-12 per via-point (the last barrier parameter times the number of active limits:
/// 1.6e-9 at 256 x 6); with 1e-12 below IPOPT's by 1e-11 to 1.4e-10 for two more
/// iterations. IPOPT's `theta_max_fact` of 1e4 instead of the default's 10 lets the first
/// steps from the feasible naive start go further: 31 iterations at 256 x 7 instead of 106,
/// the same end points (BENCHMARKS.md, "Long paths on the native method").
pub fn long_path_options() -> Options {
    Options { tol: 1e-12, theta_max_factor: 1e4, ..default_options() }
}

/// The variables the interior-point method iterates on. Which local optimum a solve reaches
/// depends on its path, and the two paths reach different ones (BENCHMARKS.md, "Native
/// solver"): the free-knot portfolio runs both from every start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variables {
    /// As the formulation states them (seconds, joint units, joint units per second squared).
    Raw,
    /// Each divided by its natural size (`SimultaneousNlp::variable_scale`), so of order one.
    Scaled,
}

impl Variables {
    pub const NAMES: &'static str = "'raw', 'scaled'";
    pub fn from_name(name: &str) -> crate::Result<Variables> {
        match name {
            "raw" => Ok(Variables::Raw),
            "scaled" => Ok(Variables::Scaled),
            _ => Err(crate::HstrajError::unknown_name("variables", Variables::NAMES, name)),
        }
    }
}

#[derive(Debug, Clone)]
pub struct NativeRun {
    /// The decision vector `[h; free]` reached, scaled to feasibility (the start where the
    /// end point is not finite).
    pub decision: Vec<f64>,
    pub score: Score,
    pub status: Status,
    pub iterations: usize,
}

/// What every solve of one problem shares: its formulation (structure found once) and the
/// analysed pattern of its KKT matrices (the same in both variable sets: scaling changes
/// values, not sparsity). Built once per portfolio, not once per start.
pub struct Prepared {
    nlp: SimultaneousNlp,
    analysis: Option<interior::Analysis>,
}

impl Prepared {
    pub fn new(problem: &Problem) -> Prepared {
        let nlp = SimultaneousNlp::new(problem);
        let unit = vec![1.0; nlp.n_variables()];
        let analysis = interior::Analysis::new(&BoundedNlp { nlp: &nlp, interval_floor: 0.0, scale: unit });
        Prepared { nlp, analysis }
    }
}

/// The local optimum near the decision vector `start` (`problem.n_variables()` long).
pub fn solve(
    problem: &Problem,
    start: &[f64],
    options: &Options,
    variables: Variables,
    control: &Control,
) -> NativeRun {
    solve_prepared(&Prepared::new(problem), start, options, variables, control)
}

/// `solve` of the problem `prepared` was made for.
pub fn solve_prepared(
    prepared: &Prepared,
    start: &[f64],
    options: &Options,
    variables: Variables,
    control: &Control,
) -> NativeRun {
    let problem = prepared.nlp.problem();
    let mut evaluator = Evaluator::new(problem);
    let n_intervals = problem.n_intervals();
    // The interval floor is the method's bound already: nothing to raise.
    let scaled = |z: &[f64], evaluator: &mut Evaluator| {
        evaluator.rescale_to_limits(problem, z, 0.0).unwrap_or_else(|| (z.to_vec(), Score::WORST))
    };
    let fallback = |status: Status, evaluator: &mut Evaluator| {
        let (decision, score) = scaled(start, evaluator);
        NativeRun { decision, score, status, iterations: 0 }
    };
    // Stopped before it began (a Ctrl-C during a portfolio, or its deadline passed): the
    // start, at once. A portfolio's solves that start after the deadline would each pay
    // their start's multipliers (a factorization) first: 17 ms over a 100 ms time limit for
    // the 76 random starts of a 7 x 6 problem at one free knot per interval, measured.
    if control.stop.load(std::sync::atomic::Ordering::Relaxed) {
        return fallback(Status::Interrupted, &mut evaluator);
    }
    if control.deadline.is_some_and(|deadline| std::time::Instant::now() >= deadline) {
        return fallback(Status::TimeLimit, &mut evaluator);
    }
    let mut nlp = prepared.nlp.clone();
    let Some(x0) = nlp.start(start) else { return fallback(Status::InvalidStart, &mut evaluator) };
    // The objective in units of its value at the start, so that it is of order one.
    nlp.set_objective_unit(nlp.objective(&x0).max(f64::MIN_POSITIVE));
    let mean = start[..n_intervals].iter().sum::<f64>() / n_intervals as f64;
    let scale = match variables {
        Variables::Raw => vec![1.0; nlp.n_variables()],
        Variables::Scaled => nlp.variable_scale(mean),
    };
    let bounded = BoundedNlp { nlp: &nlp, interval_floor: INTERVAL_FLOOR * mean, scale };
    let solution =
        interior::solve_analysed(&bounded, prepared.analysis.as_ref(), &bounded.scaled(&x0), options, control);
    let end = &bounded.unscaled(&solution.x)[..nlp.layout().n_decision()];
    let (decision, score) = scaled(end, &mut evaluator);
    let run = NativeRun { decision, score, status: solution.status, iterations: solution.iterations };
    // Never worse than the start (a solve that did not converge can end anywhere): the
    // start, rescaled, where it ranks better (less violation, then the shorter).
    let start_run = fallback(solution.status, &mut evaluator);
    if !run.score.total_time.is_finite() || start_run.score.rank_key() < run.score.rank_key() {
        return NativeRun { iterations: solution.iterations, ..start_run };
    }
    run
}
