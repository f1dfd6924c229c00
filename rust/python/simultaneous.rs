//! `SimultaneousModel`: the core's simultaneous formulation (`crate::simultaneous`) as a
//! function oracle for solvers outside the core (IPOPT, through casadi: `hstraj._ipopt`), so
//! that no Python module restates a spline equation. Every call checks its lengths and
//! converts; the values are the core's.

use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;

use super::arrays::{sized, DECISION_HINT};
use super::errors::to_py;
use crate::simultaneous::SimultaneousNlp;

#[pyclass(module = "hstraj._core", name = "SimultaneousModel", frozen)]
pub struct PySimultaneousModel {
    nlp: SimultaneousNlp,
}

impl PySimultaneousModel {
    pub fn new(nlp: SimultaneousNlp) -> PySimultaneousModel {
        PySimultaneousModel { nlp }
    }

    fn point<'a>(&self, x: &'a PyReadonlyArray1<'_, f64>) -> PyResult<&'a [f64]> {
        sized("x", x, self.nlp.n_variables(), " (every variable of the simultaneous formulation)")
    }
}

/// A `(lower, upper)` pair of numpy vectors.
pub(super) type Pair<'py, T> = (Bound<'py, PyArray1<T>>, Bound<'py, PyArray1<T>>);

fn indices<'py>(py: Python<'py>, values: &[usize]) -> Bound<'py, PyArray1<i64>> {
    PyArray1::from_vec(py, values.iter().map(|&v| v as i64).collect())
}

#[pymethods]
impl PySimultaneousModel {
    #[getter]
    fn n_variables(&self) -> usize {
        self.nlp.n_variables()
    }
    #[getter]
    fn n_constraints(&self) -> usize {
        self.nlp.n_constraints()
    }
    /// Length of the decision vector `[h; free]`, the first variables.
    #[getter]
    fn n_decision(&self) -> usize {
        self.nlp.layout().n_decision()
    }

    /// `(lower, upper)` of every variable, with the intervals at least `interval_floor`.
    fn variable_bounds<'py>(&self, py: Python<'py>, interval_floor: f64) -> PyResult<Pair<'py, f64>> {
        crate::error::check_finite("interval_floor", crate::error::Index::None, interval_floor).map_err(to_py)?;
        let (lower, upper) = self.nlp.variable_bounds(interval_floor);
        Ok((PyArray1::from_vec(py, lower), PyArray1::from_vec(py, upper)))
    }

    /// `(lower, upper)` of the constraint vector.
    fn constraint_bounds<'py>(&self, py: Python<'py>) -> Pair<'py, f64> {
        let (lower, upper) = self.nlp.constraint_bounds();
        (PyArray1::from_slice(py, lower), PyArray1::from_slice(py, upper))
    }

    /// `(rows, cols)` of the Jacobian's structural nonzeros, in the order of `jacobian`.
    fn jacobian_structure<'py>(&self, py: Python<'py>) -> Pair<'py, i64> {
        let (rows, cols) = self.nlp.jacobian_structure();
        (indices(py, rows), indices(py, cols))
    }

    /// `(rows, cols)`, `rows >= cols`, of the lower triangle of the Lagrangian's Hessian, in
    /// the order of `hessian`.
    fn hessian_structure<'py>(&self, py: Python<'py>) -> Pair<'py, i64> {
        let (rows, cols) = self.nlp.hessian_structure();
        (indices(py, rows), indices(py, cols))
    }

    /// The full variable vector at the decision vector `z` (accelerations from the spline,
    /// certificate auxiliaries at their best values), or `None` where the spline at `z` is
    /// not finite.
    fn start<'py>(
        &self,
        py: Python<'py>,
        z: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        let z = sized("z", &z, self.nlp.layout().n_decision(), DECISION_HINT)?;
        if z.iter().any(|v| !v.is_finite()) || z[..self.nlp.layout().n_intervals].iter().any(|&h| h <= 0.0) {
            return Ok(None);
        }
        Ok(self.nlp.start(z).map(|x| PyArray1::from_vec(py, x)))
    }

    /// The objective `k_T N sum(h) + k_J sum(jerk^2 integrals)` at `x`.
    fn objective(&self, x: PyReadonlyArray1<'_, f64>) -> PyResult<f64> {
        Ok(self.nlp.objective(self.point(&x)?))
    }

    fn objective_gradient<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut out = vec![0.0; self.nlp.n_variables()];
        self.nlp.objective_gradient(self.point(&x)?, &mut out);
        Ok(PyArray1::from_vec(py, out))
    }

    fn constraints<'py>(&self, py: Python<'py>, x: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut out = vec![0.0; self.nlp.n_constraints()];
        self.nlp.constraints(self.point(&x)?, &mut out);
        Ok(PyArray1::from_vec(py, out))
    }

    /// The Jacobian's values at `x`, in the order of `jacobian_structure`.
    fn jacobian<'py>(&self, py: Python<'py>, x: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut out = vec![0.0; self.nlp.jacobian_structure().0.len()];
        self.nlp.jacobian_values(self.point(&x)?, &mut out);
        Ok(PyArray1::from_vec(py, out))
    }

    /// The lower triangle of `objective_factor * Hessian(objective) + sum_i
    /// multipliers_i Hessian(constraint_i)` at `x`, in the order of `hessian_structure`.
    fn hessian<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<'py, f64>,
        objective_factor: f64,
        multipliers: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = self.point(&x)?;
        let multipliers = sized("multipliers", &multipliers, self.nlp.n_constraints(), " (one per constraint)")?;
        let mut out = vec![0.0; self.nlp.hessian_structure().0.len()];
        self.nlp.hessian_values(x, objective_factor, multipliers, &mut out);
        Ok(PyArray1::from_vec(py, out))
    }
}
