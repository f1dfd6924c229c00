//! A solved motion held on the Rust side: its knots are solved once, and `sample` locates
//! each time once for all joints.

use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;

use super::arrays::{matrix, slice, vector};
use super::errors::to_py;
use crate::error::{HstrajError, Index};
use crate::trajectory::{JointState, Trajectory};

#[pyclass(module = "hstraj._core", name = "CoreTrajectory", frozen)]
pub struct PyTrajectory {
    trajectory: Trajectory,
}

impl PyTrajectory {
    pub fn new(trajectory: Trajectory) -> PyTrajectory {
        PyTrajectory { trajectory }
    }
}

/// States at sample times; each array is `(len(time), n_joints)`.
#[pyclass(module = "hstraj._core", name = "Samples", frozen)]
pub struct PySamples {
    time: Py<PyArray1<f64>>,
    position: Py<PyArray2<f64>>,
    velocity: Py<PyArray2<f64>>,
    acceleration: Py<PyArray2<f64>>,
    jerk: Py<PyArray2<f64>>,
    count: usize,
    n_joints: usize,
}

#[pymethods]
impl PySamples {
    #[getter]
    fn time(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.time.clone_ref(py)
    }
    #[getter]
    fn position(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.position.clone_ref(py)
    }
    #[getter]
    fn velocity(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.velocity.clone_ref(py)
    }
    #[getter]
    fn acceleration(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.acceleration.clone_ref(py)
    }
    /// Jerk is piecewise constant; at a knot, the value of the interval that starts there.
    #[getter]
    fn jerk(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.jerk.clone_ref(py)
    }
    fn __len__(&self) -> usize {
        self.count
    }
    fn __repr__(&self) -> String {
        format!("Samples({} times, {} joints)", self.count, self.n_joints)
    }
}

#[pymethods]
impl PyTrajectory {
    #[getter]
    fn duration(&self) -> f64 {
        self.trajectory.duration()
    }
    #[getter]
    fn knot_times(&self, py: Python<'_>) -> PyResult<Py<PyArray1<f64>>> {
        vector(py, self.trajectory.knot_times())
    }
    #[getter]
    fn knot_positions(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f64>>> {
        let t = &self.trajectory;
        matrix(py, t.n_knots(), t.n_joints(), t.knot_positions().to_vec())
    }
    #[getter]
    fn knot_accelerations(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f64>>> {
        let t = &self.trajectory;
        matrix(py, t.n_knots(), t.n_joints(), t.knot_accelerations().to_vec())
    }

    /// Exact states at `times` (each in [0, duration]).
    fn sample(&self, py: Python<'_>, times: PyReadonlyArray1<'_, f64>) -> PyResult<PySamples> {
        let t = slice("t", &times)?;
        let nj = self.trajectory.n_joints();
        let mut columns = self.trajectory.sample_columns(t.len()).map_err(to_py)?;
        let mut states = vec![JointState::default(); nj];
        for (row, &time) in t.iter().enumerate() {
            self.trajectory.at_time(time, &mut states).map_err(|_| {
                to_py(HstrajError::OutsideTimeRange {
                    index: Index::Entry(row),
                    value: time,
                    duration: self.trajectory.duration(),
                })
            })?;
            for s in &states {
                columns[0].push(s.position);
                columns[1].push(s.velocity);
                columns[2].push(s.acceleration);
                columns[3].push(s.jerk);
            }
        }
        let [position, velocity, acceleration, jerk] = columns;
        Ok(PySamples {
            time: vector(py, t)?,
            position: matrix(py, t.len(), nj, position)?,
            velocity: matrix(py, t.len(), nj, velocity)?,
            acceleration: matrix(py, t.len(), nj, acceleration)?,
            jerk: matrix(py, t.len(), nj, jerk)?,
            count: t.len(),
            n_joints: nj,
        })
    }

    /// Times every `dt` seconds from 0, the end time included; `bytes_per_sample` is what
    /// the caller spends per time (the count is refused above the core's request budget).
    #[pyo3(signature = (dt, bytes_per_sample = 0.0))]
    fn uniform_times(&self, py: Python<'_>, dt: f64, bytes_per_sample: f64) -> PyResult<Py<PyArray1<f64>>> {
        vector(py, &self.trajectory.uniform_times(dt, bytes_per_sample).map_err(to_py)?)
    }
}
