//! numpy arrays in and out: contiguous float64 slices from the caller, read-only arrays back.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;

use super::errors::wrong_type;

/// A C-contiguous 1-D float64 array as a slice (the Python layer coerces to that).
pub fn slice<'a>(name: &str, array: &'a PyReadonlyArray1<'_, f64>) -> PyResult<&'a [f64]> {
    array.as_slice().map_err(|_| wrong_type(name, format!("{name} must be a contiguous 1-D float64 array")))
}

/// `array` as a slice of exactly `expected` values (`hint` says what they are), else the
/// core's `WrongLength` naming `name`.
pub fn sized<'a>(
    name: &'static str,
    array: &'a PyReadonlyArray1<'_, f64>,
    expected: usize,
    hint: &'static str,
) -> PyResult<&'a [f64]> {
    let values = slice(name, array)?;
    if values.len() != expected {
        return Err(super::errors::to_py(crate::error::HstrajError::WrongLength {
            quantity: name,
            expected,
            hint,
            got: values.len(),
        }));
    }
    Ok(values)
}

/// What the binding's errors say a decision vector is.
pub const DECISION_HINT: &str = " (the intervals, then the free positions)";

fn freeze<T>(array: Bound<'_, T>) -> PyResult<Py<T>> {
    array.as_any().getattr("flags")?.setattr("writeable", false)?;
    Ok(array.unbind())
}

/// A read-only copy of `values` as a numpy vector.
pub fn vector(py: Python<'_>, values: &[f64]) -> PyResult<Py<PyArray1<f64>>> {
    freeze(PyArray1::from_slice(py, values))
}

/// A read-only `(rows, columns)` numpy matrix from row-major `values`.
pub fn matrix(py: Python<'_>, rows: usize, columns: usize, values: Vec<f64>) -> PyResult<Py<PyArray2<f64>>> {
    let array = Array2::from_shape_vec((rows, columns), values)
        .map_err(|err| super::errors::internal_error(&format!("matrix of shape ({rows}, {columns}): {err}")))?;
    freeze(array.into_pyarray(py))
}

/// Read-only int64 vector (iteration counts).
pub fn counts(py: Python<'_>, values: &[u64]) -> PyResult<Py<PyArray1<i64>>> {
    let values: Vec<i64> = values.iter().map(|&v| v.min(i64::MAX as u64) as i64).collect();
    freeze(PyArray1::from_vec(py, values))
}
