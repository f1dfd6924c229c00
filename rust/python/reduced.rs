//! `ReducedNlp`: the reduced formulation (`crate::nlp`: intervals and free positions only,
//! the spline solved inside every evaluation) as SLSQP consumes it, one handle per solve.
//! It keeps its evaluator's buffers between calls (a new evaluator per call allocated them
//! every time) and gives the objective with its gradient in one evaluation (SLSQP asks for
//! both at once; computing them apart evaluated the objective twice).

use std::sync::Mutex;

use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;

use super::arrays::{matrix, sized, vector, DECISION_HINT};
use super::errors::internal_error;
use crate::nlp::{constraint_count, NlpEvaluator};
use crate::problem::Problem;

#[pyclass(module = "hstraj._core", name = "ReducedNlp", frozen)]
pub struct PyReducedNlp {
    problem: Problem,
    // The buffers of one evaluation; SLSQP calls from one thread, the lock is for safety.
    evaluator: Mutex<NlpEvaluator>,
}

impl PyReducedNlp {
    pub fn new(problem: &Problem) -> PyReducedNlp {
        PyReducedNlp { problem: problem.clone(), evaluator: Mutex::new(NlpEvaluator::new(problem)) }
    }

    /// `z` as the decision vector `[h; free]`, its length checked (its values are SLSQP's
    /// iterates: whatever they are, the evaluation is defined, NaN in, NaN out).
    fn decision<'a>(&self, z: &'a PyReadonlyArray1<'_, f64>) -> PyResult<&'a [f64]> {
        sized("z", z, self.problem.n_variables(), DECISION_HINT)
    }

    fn with_evaluator<T>(&self, work: impl FnOnce(&mut NlpEvaluator) -> T) -> PyResult<T> {
        let mut evaluator = self.evaluator.lock().map_err(|_| internal_error("a ReducedNlp evaluation panicked"))?;
        Ok(work(&mut evaluator))
    }
}

#[pymethods]
impl PyReducedNlp {
    /// Length of the constraint vector (every entry >= 0 when feasible).
    #[getter]
    fn n_constraints(&self) -> usize {
        constraint_count(&self.problem)
    }

    /// The objective at `z` (not rescaled) and its gradient, from one evaluation.
    fn objective_and_gradient<'py>(
        &self,
        py: Python<'py>,
        z: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(f64, Py<PyArray1<f64>>)> {
        let z = self.decision(&z)?;
        let mut gradient = vec![0.0; z.len()];
        let value = self.with_evaluator(|e| e.objective_and_gradient(&self.problem, z, &mut gradient))?;
        Ok((value, vector(py, &gradient)?))
    }

    /// The per-interval constraint vector at `z` (all entries >= 0 when feasible).
    fn constraints(&self, py: Python<'_>, z: PyReadonlyArray1<'_, f64>) -> PyResult<Py<PyArray1<f64>>> {
        let z = self.decision(&z)?;
        let mut out = vec![0.0; constraint_count(&self.problem)];
        self.with_evaluator(|e| e.values(&self.problem, z, &mut out))?;
        vector(py, &out)
    }

    /// Jacobian of `constraints`, shape `(n_constraints, len(z))`.
    fn jacobian(&self, py: Python<'_>, z: PyReadonlyArray1<'_, f64>) -> PyResult<Py<PyArray2<f64>>> {
        let z = self.decision(&z)?;
        let rows = constraint_count(&self.problem);
        let mut out = vec![0.0; rows * z.len()];
        self.with_evaluator(|e| e.jacobian(&self.problem, z, &mut out))?;
        matrix(py, rows, z.len(), out)
    }
}
