//! Frozen result types that wrap the core's own (the tokenizers pattern: getters over a
//! Rust value, no dicts or positional tuples across the boundary).

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use super::arrays::{counts, slice, vector};
use super::errors::{internal_error, to_py};
use crate::error::HstrajError;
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
    /// `(violation beyond FEASIBILITY_TOLERANCE, else 0; objective)`: the package's order of
    /// finished motions, smaller first (`evaluate::rank_key`).
    #[getter]
    fn rank_key(&self) -> (f64, f64) {
        crate::evaluate::rank_key(self.max_violation, self.objective)
    }

    /// An evaluation from its fields: what unpickling calls (an evaluation is made by
    /// `Problem.evaluate`, not by hand). Per-joint arrays must have one length.
    #[new]
    #[pyo3(signature = (*, intervals, peak_velocity, peak_acceleration, peak_jerk, lowest_position, highest_position,
        jerk_squared_integral, objective, max_violation, feasible, total_time))]
    #[allow(clippy::too_many_arguments)]
    fn from_fields(
        py: Python<'_>,
        intervals: PyReadonlyArray1<'_, f64>,
        peak_velocity: PyReadonlyArray1<'_, f64>,
        peak_acceleration: PyReadonlyArray1<'_, f64>,
        peak_jerk: PyReadonlyArray1<'_, f64>,
        lowest_position: PyReadonlyArray1<'_, f64>,
        highest_position: PyReadonlyArray1<'_, f64>,
        jerk_squared_integral: PyReadonlyArray1<'_, f64>,
        objective: f64,
        max_violation: f64,
        feasible: bool,
        total_time: f64,
    ) -> PyResult<PyEvaluation> {
        let per_joint = [
            ("peak_velocity", &peak_velocity),
            ("peak_acceleration", &peak_acceleration),
            ("peak_jerk", &peak_jerk),
            ("lowest_position", &lowest_position),
            ("highest_position", &highest_position),
            ("jerk_squared_integral", &jerk_squared_integral),
        ];
        let joints = peak_velocity.len()?;
        let mut copies = Vec::with_capacity(per_joint.len());
        for (name, array) in per_joint {
            let values = slice(name, array)?;
            if values.len() != joints {
                let hint = " (one per joint, as peak_velocity)";
                return Err(to_py(HstrajError::WrongLength {
                    quantity: name,
                    expected: joints,
                    hint,
                    got: values.len(),
                }));
            }
            copies.push(vector(py, values)?);
        }
        let [peak_velocity, peak_acceleration, peak_jerk, lowest_position, highest_position, jerk_squared_integral]: [_;
            6] = copies.try_into().map_err(|_| internal_error("six per-joint arrays"))?;
        Ok(PyEvaluation {
            intervals: vector(py, slice("intervals", &intervals)?)?,
            peak_velocity,
            peak_acceleration,
            peak_jerk,
            lowest_position,
            highest_position,
            jerk_squared_integral,
            objective,
            max_violation,
            feasible,
            total_time,
        })
    }

    /// Pickle through the keyword constructor.
    fn __getnewargs_ex__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        let fields = PyDict::new(py);
        for (name, array) in [
            ("intervals", &self.intervals),
            ("peak_velocity", &self.peak_velocity),
            ("peak_acceleration", &self.peak_acceleration),
            ("peak_jerk", &self.peak_jerk),
            ("lowest_position", &self.lowest_position),
            ("highest_position", &self.highest_position),
            ("jerk_squared_integral", &self.jerk_squared_integral),
        ] {
            fields.set_item(name, array.clone_ref(py))?;
        }
        fields.set_item("objective", self.objective)?;
        fields.set_item("max_violation", self.max_violation)?;
        fields.set_item("feasible", self.feasible)?;
        fields.set_item("total_time", self.total_time)?;
        Ok((PyTuple::empty(py), fields))
    }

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
    /// A score from its fields: what unpickling calls (`Problem.score` makes them).
    #[new]
    #[pyo3(signature = (*, scale, total_time, objective, violation))]
    fn from_fields(scale: f64, total_time: f64, objective: f64, violation: f64) -> PyScore {
        PyScore { scale, total_time, objective, violation }
    }

    /// `(violation beyond FEASIBILITY_TOLERANCE, else 0; objective)` (`evaluate::rank_key`).
    #[getter]
    fn rank_key(&self) -> (f64, f64) {
        crate::evaluate::rank_key(self.violation, self.objective)
    }

    /// Pickle through the keyword constructor.
    fn __getnewargs_ex__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        let fields = PyDict::new(py);
        fields.set_item("scale", self.scale)?;
        fields.set_item("total_time", self.total_time)?;
        fields.set_item("objective", self.objective)?;
        fields.set_item("violation", self.violation)?;
        Ok((PyTuple::empty(py), fields))
    }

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
    positions: Py<PyArray1<f64>>,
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
    pub fn new(py: Python<'_>, run: SearchResult) -> PyResult<PySearchRun> {
        let (its, best): (Vec<u64>, Vec<f64>) = run.history.into_iter().unzip();
        Ok(PySearchRun {
            intervals: vector(py, &run.intervals)?,
            positions: vector(py, &run.free_positions)?,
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
    /// The positions of the best point (`Problem::n_positions`: the free knots' knot-major,
    /// then the tolerant via-points').
    #[getter]
    fn positions(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.positions.clone_ref(py)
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
