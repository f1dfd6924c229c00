//! Core errors as the Python exceptions of `hstraj._errors`, with the quantity, index, joint
//! and value as attributes. The messages are the core's; this module only picks the class.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyType};

use crate::error::{ErrorKind, HstrajError, Index};

static INVALID_ARGUMENT: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static ARGUMENT_TYPE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static INFEASIBLE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static NUMERICAL_RANGE: PyOnceLock<Py<PyType>> = PyOnceLock::new();

fn class<'py>(py: Python<'py>, cell: &'static PyOnceLock<Py<PyType>>, name: &str) -> PyResult<&'py Bound<'py, PyType>> {
    cell.import(py, "hstraj._errors", name)
}

fn index_object<'py>(py: Python<'py>, index: Index) -> PyResult<Bound<'py, PyAny>> {
    Ok(match index {
        Index::None => py.None().into_bound(py),
        Index::Entry(i) | Index::Joint(i) => i.into_pyobject(py)?.into_any(),
        Index::PointJoint { point, joint } => (point, joint).into_pyobject(py)?.into_any(),
    })
}

fn build(py: Python<'_>, err: &HstrajError) -> PyResult<PyErr> {
    let cls = match err.kind() {
        ErrorKind::InvalidArgument => class(py, &INVALID_ARGUMENT, "InvalidArgumentError")?,
        ErrorKind::Infeasible => class(py, &INFEASIBLE, "InfeasibleProblemError")?,
        ErrorKind::NumericalRange => class(py, &NUMERICAL_RANGE, "NumericalRangeError")?,
    };
    let kwargs = PyDict::new(py);
    kwargs.set_item("quantity", err.quantity())?;
    kwargs.set_item("index", index_object(py, err.index())?)?;
    kwargs.set_item("joint", err.index().joint())?;
    match err {
        HstrajError::UnknownName { got, .. } => kwargs.set_item("value", got)?,
        // Lengths as ints, not as the f64 the core carries for every value.
        HstrajError::WrongLength { got, .. } | HstrajError::TooFew { got, .. } => kwargs.set_item("value", got)?,
        HstrajError::IntegerOutOfRange { value, .. } => kwargs.set_item("value", value)?,
        other => kwargs.set_item("value", other.value())?,
    }
    Ok(PyErr::from_value(cls.call((err.to_string(),), Some(&kwargs))?))
}

/// The Python exception for a core error.
pub fn to_py(err: HstrajError) -> PyErr {
    Python::attach(|py| build(py, &err).unwrap_or_else(|failed| failed))
}

/// An `ArgumentTypeError` naming the argument (for values the binding cannot convert).
pub fn wrong_type(quantity: &str, message: String) -> PyErr {
    Python::attach(|py| {
        let made = class(py, &ARGUMENT_TYPE, "ArgumentTypeError").and_then(|cls| {
            let kwargs = PyDict::new(py);
            kwargs.set_item("quantity", quantity)?;
            cls.call((message,), Some(&kwargs))
        });
        match made {
            Ok(instance) => PyErr::from_value(instance),
            Err(failed) => failed,
        }
    })
}

/// A panic in the core is a bug: a `RuntimeError` that says so, never a `PanicException`.
pub fn internal_error(detail: &str) -> PyErr {
    PyRuntimeError::new_err(format!("internal error in hstraj's core (a bug, please report it): {detail}"))
}
