//! hstraj: minimum-time joint trajectories through via-points, as clamped cubic splines with
//! two extra knots, timed by Harmony Search (Tangpattanakul & Artrit 2009).
//!
//! Layers, each using only those above it:
//!
//! - `real`, `error`: the number type (f64 or a dual number) and the typed errors;
//! - `spline`, `peaks`: leaf kernels over slices (the tridiagonal spline solve, exact peaks);
//! - `ends`: given velocity and acceleration at the two ends (the extra knots' constants);
//! - `problem`: validated via-points, limits, end states and objective;
//! - `evaluate`: the allocation-free evaluator of a candidate (peaks, time scaling, rank);
//! - `nlp`: the objective, constraint vector and their exact derivatives, for SLSQP;
//! - `harmony`: generic Harmony Search over any `Fitness` (it knows nothing of splines);
//! - `search`: the time-scaling and penalty fitnesses, and the problem-level searches;
//! - `trajectory`: a solved motion and its exact sampling; `paper`: the benchmark data.
//!
//! The core is pure Rust (no Python needed for `cargo test` / `cargo bench`); the pyo3
//! binding lives behind the `python` feature in `python/`.

pub mod ends;
pub mod error;
pub mod evaluate;
pub mod harmony;
pub mod hyper;
pub mod interior;
pub mod kkt;
pub mod knots;
pub mod native;
pub mod nlp;
pub mod paper;
pub mod peaks;
pub mod problem;
pub mod real;
pub mod search;
pub mod simultaneous;
pub mod spline;
pub mod trajectory;

#[cfg(feature = "python")]
mod python;

pub use error::{ErrorKind, HstrajError, Index, Result};
pub use evaluate::{Evaluator, Peaks, Score, FEASIBILITY_TOLERANCE};
pub use harmony::{Control, Fitness, HarmonyConfig, Rank, SearchRun, Termination, Variant};
pub use problem::{Objective, Problem};
pub use search::{harmony_search, harmony_search_runs, harmony_search_runs_from, ConstraintHandling, SearchResult};
pub use trajectory::{JointState, Trajectory};
