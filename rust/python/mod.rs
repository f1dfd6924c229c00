//! The pyo3 binding: converts numpy arrays to slices, calls the core, wraps its results in
//! frozen classes and maps its errors to the exceptions of `hstraj._errors`. No numerics.

mod arrays;
mod config;
mod errors;
mod pools;
mod problem;
mod reduced;
mod results;
mod simultaneous;
mod trajectory;

use pyo3::prelude::*;

use crate::paper;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<problem::CoreProblem>()?;
    m.add_class::<config::PyHarmonyConfig>()?;
    m.add_class::<results::PyEvaluation>()?;
    m.add_class::<results::PyScore>()?;
    m.add_class::<results::PySearchRun>()?;
    m.add_class::<reduced::PyReducedNlp>()?;
    m.add_class::<simultaneous::PySimultaneousModel>()?;
    m.add_class::<trajectory::PyTrajectory>()?;
    m.add_class::<trajectory::PySamples>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("FEASIBILITY_TOLERANCE", crate::evaluate::FEASIBILITY_TOLERANCE)?;
    let long_path = crate::native::long_path_options();
    m.add("LONG_PATH_TOLERANCE", long_path.tol)?;
    m.add("LONG_PATH_THETA_MAX_FACTOR", long_path.theta_max_factor)?;
    // The paper's benchmark, served from the one copy in the core.
    let rows: Vec<f64> = paper::WAYPOINTS.iter().flatten().copied().collect();
    m.add("PAPER_WAYPOINTS", arrays::matrix(py, paper::WAYPOINTS.len(), paper::WAYPOINTS[0].len(), rows)?)?;
    m.add("PAPER_MAX_VELOCITY", arrays::vector(py, &paper::MAX_VELOCITY)?)?;
    m.add("PAPER_MAX_ACCELERATION", arrays::vector(py, &paper::MAX_ACCELERATION)?)?;
    m.add("PAPER_MAX_JERK", arrays::vector(py, &paper::MAX_JERK)?)?;
    m.add("PAPER_SQP", paper::PAPER_SQP)?;
    m.add("PAPER_HS_10K", paper::PAPER_HS_10K)?;
    m.add("PAPER_HS_200K", paper::PAPER_HS_200K)?;
    Ok(())
}
