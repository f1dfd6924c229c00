//! Frozen result types that wrap the core's own (the tokenizers pattern: getters over a
//! Rust value, no dicts or positional tuples across the boundary).

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;

use super::arrays::{counts, matrix, vector};
use crate::evaluate::{objective_at, Peaks, Score};
use crate::problem::Problem;
use crate::search::SearchResult;

/// Exact peaks of a motion at given interval times (arrays are per joint).
#[pyclass(module = "hstraj._core", name = "Evaluation", frozen)]
pub struct PyEvaluation {
    intervals: Py<PyArray1<f64>>,
    peak_velocity: Py<PyArray1<f64>>,
    peak_acceleration: Py<PyArray1<f64>>,
    peak_jerk: Py<PyArray1<f64>>,
    lowest_position: Py<PyArray1<f64>>,
    highest_position: Py<PyArray1<f64>>,
    jerk_squared_integral: Py<PyArray1<f64>>,
    #[pyo3(get)]
    objective: f64,
    #[pyo3(get)]
    max_violation: f64,
    #[pyo3(get)]
    feasible: bool,
    #[pyo3(get)]
    total_time: f64,
}

impl PyEvaluation {
    /// `peaks` must include the position range (`Evaluator::peaks_with_positions`).
    pub fn new(py: Python<'_>, problem: &Problem, peaks: &Peaks, h: &[f64]) -> PyResult<PyEvaluation> {
        let column = |f: &dyn Fn(usize) -> f64| vector(py, &(0..problem.n_joints()).map(f).collect::<Vec<f64>>());
        Ok(PyEvaluation {
            intervals: vector(py, h)?,
            peak_velocity: column(&|j| peaks.joints[j].velocity)?,
            peak_acceleration: column(&|j| peaks.joints[j].acceleration)?,
            peak_jerk: column(&|j| peaks.joints[j].jerk)?,
            lowest_position: column(&|j| peaks.position_range[j].0)?,
            highest_position: column(&|j| peaks.position_range[j].1)?,
            jerk_squared_integral: column(&|j| peaks.joints[j].jerk_squared_integral)?,
            objective: objective_at(problem, peaks, h),
            max_violation: peaks.max_violation(problem),
            feasible: peaks.feasible(problem),
            total_time: h.iter().sum(),
        })
    }
}

#[pymethods]
impl PyEvaluation {
    /// The interval times evaluated.
    #[getter]
    fn intervals(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.intervals.clone_ref(py)
    }
    /// Largest |velocity| of each joint over the motion.
    #[getter]
    fn peak_velocity(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.peak_velocity.clone_ref(py)
    }
    #[getter]
    fn peak_acceleration(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.peak_acceleration.clone_ref(py)
    }
    #[getter]
    fn peak_jerk(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.peak_jerk.clone_ref(py)
    }
    /// Lowest position each joint reaches (the spline may overshoot its via-points).
    #[getter]
    fn lowest_position(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.lowest_position.clone_ref(py)
    }
    #[getter]
    fn highest_position(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.highest_position.clone_ref(py)
    }
    /// Integral of squared jerk of each joint (exact: jerk is piecewise constant).
    #[getter]
    fn jerk_squared_integral(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.jerk_squared_integral.clone_ref(py)
    }

    fn __repr__(&self) -> String {
        format!(
            "Evaluation(total_time={:.6}, feasible={}, max_violation={:.3e})",
            self.total_time,
            if self.feasible { "True" } else { "False" },
            self.max_violation
        )
    }
}

/// A shape scaled to its best feasible duration.
#[pyclass(module = "hstraj._core", name = "Score", frozen)]
pub struct PyScore {
    /// Multiply the shape by this to get the intervals.
    #[pyo3(get)]
    scale: f64,
    #[pyo3(get)]
    total_time: f64,
    /// The objective at the scaled intervals.
    #[pyo3(get)]
    objective: f64,
    /// Position-limit violation of the shape (0 when feasible); scaling cannot fix it.
    #[pyo3(get)]
    violation: f64,
}

impl From<Score> for PyScore {
    fn from(s: Score) -> PyScore {
        PyScore { scale: s.scale, total_time: s.total_time, objective: s.objective, violation: s.violation }
    }
}

#[pymethods]
impl PyScore {
    fn __repr__(&self) -> String {
        format!(
            "Score(scale={:?}, total_time={:?}, objective={:?}, violation={:?})",
            self.scale, self.total_time, self.objective, self.violation
        )
    }
}

/// One Harmony Search run as the core ended it.
#[pyclass(module = "hstraj._core", name = "SearchRun", frozen)]
pub struct PySearchRun {
    intervals: Py<PyArray1<f64>>,
    free_positions: Py<PyArray2<f64>>,
    history: Py<PyArray1<f64>>,
    history_iterations: Py<PyArray1<i64>>,
    #[pyo3(get)]
    total_time: f64,
    #[pyo3(get)]
    objective: f64,
    #[pyo3(get)]
    violation: f64,
    #[pyo3(get)]
    iterations: u64,
    /// Candidates evaluated.
    #[pyo3(get)]
    evaluations: u64,
    #[pyo3(get)]
    seed: u64,
    /// "completed", "interrupted" or "time_limit".
    #[pyo3(get)]
    status: &'static str,
}

impl PySearchRun {
    pub fn new(py: Python<'_>, problem: &Problem, run: SearchResult) -> PyResult<PySearchRun> {
        let (its, best): (Vec<u64>, Vec<f64>) = run.history.into_iter().unzip();
        Ok(PySearchRun {
            intervals: vector(py, &run.intervals)?,
            free_positions: matrix(py, problem.n_free(), problem.n_joints(), run.free_positions)?,
            history: vector(py, &best)?,
            history_iterations: counts(py, &its)?,
            total_time: run.score.total_time,
            objective: run.score.objective,
            violation: run.score.violation,
            iterations: run.iterations,
            evaluations: run.evaluations,
            seed: run.seed,
            status: run.termination.name(),
        })
    }
}

#[pymethods]
impl PySearchRun {
    /// The best interval times found (scaled to feasibility under time scaling).
    #[getter]
    fn intervals(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.intervals.clone_ref(py)
    }
    /// Free positions of the best point, `(n_free, N)`.
    #[getter]
    fn free_positions(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.free_positions.clone_ref(py)
    }
    /// Best total time along the run, at `history_iterations`.
    #[getter]
    fn history(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.history.clone_ref(py)
    }
    #[getter]
    fn history_iterations(&self, py: Python<'_>) -> Py<PyArray1<i64>> {
        self.history_iterations.clone_ref(py)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "SearchRun(status={:?}, total_time={:?}, iterations={}, seed={}, intervals={})",
            self.status,
            self.total_time,
            self.iterations,
            self.seed,
            self.intervals.bind(py).to_vec()?.iter().map(|h| format!("{h:.6}")).collect::<Vec<_>>().join(", ")
        ))
    }
}
