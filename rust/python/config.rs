//! `hstraj.HarmonyConfig`: the Harmony Search settings as one frozen, validated object. Types
//! are checked here (with errors naming the setting), every value rule in the core
//! (`HarmonyConfig::validate`, `ConstraintHandling::from_name`).

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString, PyTuple};

use super::errors::{to_py, wrong_type};
use crate::error::HstrajError;
use crate::harmony::{check_runs, HarmonyConfig, Variant};
use crate::search::ConstraintHandling;

/// A count: an int (not a bool), within `0 .. 2^64`, else the core's range error.
fn count(quantity: &'static str, value: &Bound<'_, PyAny>) -> PyResult<u64> {
    if value.is_instance_of::<PyBool>() || !value.is_instance_of::<PyInt>() && !value.hasattr("__index__")? {
        return Err(wrong_type(quantity, format!("{quantity} must be an integer, got {}", value.repr()?)));
    }
    let wide: i128 = value.call_method0("__index__")?.extract().unwrap_or(i128::MAX);
    u64::try_from(wide).map_err(|_| {
        to_py(HstrajError::IntegerOutOfRange { quantity, range: HarmonyConfig::integer_range(quantity), value: wide })
    })
}

/// A real number (an int or float, not a bool); its range is the core's to check.
fn real(quantity: &'static str, value: &Bound<'_, PyAny>) -> PyResult<f64> {
    let numeric = value.is_instance_of::<PyFloat>() || value.is_instance_of::<PyInt>() || value.hasattr("__float__")?;
    if value.is_instance_of::<PyBool>() || !numeric {
        return Err(wrong_type(quantity, format!("{quantity} must be a real number, got {}", value.repr()?)));
    }
    value.extract::<f64>().map_err(|_| wrong_type(quantity, format!("{quantity} must be a real number")))
}

fn text(quantity: &'static str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    value.extract::<String>().map_err(|_| wrong_type(quantity, format!("{quantity} must be a string")))
}

/// Harmony Search settings, validated at construction.
#[pyclass(module = "hstraj._core", name = "HarmonyConfig", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyHarmonyConfig {
    pub(crate) core: HarmonyConfig,
    pub(crate) constraints: ConstraintHandling,
    pub(crate) runs: usize,
}

/// See `PyHarmonyConfig::fields`; `to_dict` writes exactly these (tested).
const FIELDS: [&str; 14] = [
    "iterations",
    "seed",
    "hms",
    "hmcr",
    "par",
    "par_final",
    "bw",
    "bw_final",
    "variant",
    "constraints",
    "penalty_weight",
    "bounds",
    "runs",
    "history_points",
];

#[pymethods]
impl PyHarmonyConfig {
    /// The settings' names, in the order of the constructor's keywords, as a tuple: the one
    /// list of them (`solve`'s keywords, problem files and the CLI check against it).
    #[classattr]
    #[pyo3(name = "FIELDS")]
    fn fields(py: Python<'_>) -> PyResult<Py<PyTuple>> {
        Ok(PyTuple::new(py, FIELDS)?.unbind())
    }

    #[new]
    #[pyo3(signature = (
        *, iterations=None, seed=None, hms=None, hmcr=None, par=None, par_final=None, bw=None, bw_final=None,
        variant=None, constraints=None, penalty_weight=None, bounds=None, runs=None, history_points=None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        iterations: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
        hms: Option<&Bound<'_, PyAny>>,
        hmcr: Option<&Bound<'_, PyAny>>,
        par: Option<&Bound<'_, PyAny>>,
        par_final: Option<&Bound<'_, PyAny>>,
        bw: Option<&Bound<'_, PyAny>>,
        bw_final: Option<&Bound<'_, PyAny>>,
        variant: Option<&Bound<'_, PyAny>>,
        constraints: Option<&Bound<'_, PyAny>>,
        penalty_weight: Option<&Bound<'_, PyAny>>,
        bounds: Option<&Bound<'_, PyAny>>,
        runs: Option<&Bound<'_, PyAny>>,
        history_points: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut core = HarmonyConfig::default();
        if let Some(v) = iterations {
            core.iterations = count("iterations", v)?;
        }
        if let Some(v) = seed {
            core.seed = count("seed", v)?;
        }
        if let Some(v) = hms {
            core.hms = count("hms", v)?.min(usize::MAX as u64) as usize;
        }
        if let Some(v) = history_points {
            core.history_points = count("history_points", v)?.min(usize::MAX as u64) as usize;
        }
        for (slot, quantity, value) in [
            (&mut core.hmcr, "hmcr", hmcr),
            (&mut core.par, "par", par),
            (&mut core.par_final, "par_final", par_final),
            (&mut core.bw, "bw", bw),
            (&mut core.bw_final, "bw_final", bw_final),
        ] {
            if let Some(v) = value {
                *slot = real(quantity, v)?;
            }
        }
        if let Some(v) = variant {
            core.variant = Variant::from_name(&text("variant", v)?).map_err(to_py)?;
        }
        let name = match constraints {
            Some(v) => text("constraints", v)?,
            None => "scaling".to_string(),
        };
        let weight = penalty_weight.map(|v| real("penalty_weight", v)).transpose()?;
        let constraints = ConstraintHandling::from_name(&name, weight).map_err(to_py)?;
        (core.lower, core.upper) = constraints.default_bounds();
        if let Some(b) = bounds {
            let items: Vec<Bound<'_, PyAny>> = match b.try_iter() {
                Ok(items) if !b.is_instance_of::<PyString>() => items.collect::<PyResult<_>>()?,
                _ => Vec::new(),
            };
            let [lower, upper] = items.as_slice() else {
                return Err(wrong_type("bounds", format!("bounds must be (lower, upper), got {}", b.repr()?)));
            };
            core.lower = real("lower", lower)?;
            core.upper = real("upper", upper)?;
        }
        let runs = match runs {
            Some(v) => count("runs", v)?.min(usize::MAX as u64) as usize,
            None => 1,
        };
        check_runs(runs).map_err(to_py)?;
        core.validate().map_err(to_py)?;
        Ok(PyHarmonyConfig { core, constraints, runs })
    }

    #[getter]
    fn iterations(&self) -> u64 {
        self.core.iterations
    }
    #[getter]
    fn seed(&self) -> u64 {
        self.core.seed
    }
    #[getter]
    fn hms(&self) -> usize {
        self.core.hms
    }
    #[getter]
    fn hmcr(&self) -> f64 {
        self.core.hmcr
    }
    #[getter]
    fn par(&self) -> f64 {
        self.core.par
    }
    #[getter]
    fn par_final(&self) -> f64 {
        self.core.par_final
    }
    #[getter]
    fn bw(&self) -> f64 {
        self.core.bw
    }
    #[getter]
    fn bw_final(&self) -> f64 {
        self.core.bw_final
    }
    #[getter]
    fn variant(&self) -> &'static str {
        self.core.variant.name()
    }
    #[getter]
    fn constraints(&self) -> &'static str {
        self.constraints.name()
    }
    /// The penalty weight, or None under time scaling.
    #[getter]
    fn penalty_weight(&self) -> Option<f64> {
        match self.constraints {
            ConstraintHandling::Penalty { weight } => Some(weight),
            ConstraintHandling::TimeScaling => None,
        }
    }
    #[getter]
    fn bounds(&self) -> (f64, f64) {
        (self.core.lower, self.core.upper)
    }
    #[getter]
    fn runs(&self) -> usize {
        self.runs
    }
    #[getter]
    fn history_points(&self) -> usize {
        self.core.history_points
    }

    /// The settings as keyword arguments of the constructor (for `replace`, JSON, pickle).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        out.set_item("iterations", self.core.iterations)?;
        out.set_item("seed", self.core.seed)?;
        out.set_item("hms", self.core.hms)?;
        out.set_item("hmcr", self.core.hmcr)?;
        out.set_item("par", self.core.par)?;
        out.set_item("par_final", self.core.par_final)?;
        out.set_item("bw", self.core.bw)?;
        out.set_item("bw_final", self.core.bw_final)?;
        out.set_item("variant", self.core.variant.name())?;
        out.set_item("constraints", self.constraints.name())?;
        out.set_item("penalty_weight", self.penalty_weight())?;
        // A list, as JSON reads it back, so that recorded settings compare equal.
        out.set_item("bounds", vec![self.core.lower, self.core.upper])?;
        out.set_item("runs", self.runs)?;
        out.set_item("history_points", self.core.history_points)?;
        Ok(out)
    }

    /// A copy with some settings changed, validated again.
    #[pyo3(signature = (**changes))]
    fn replace<'py>(&self, py: Python<'py>, changes: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        let settings = self.to_dict(py)?;
        if let Some(changes) = changes {
            if changes.contains("penalty_weight")? || changes.contains("constraints")? {
                settings.del_item("penalty_weight")?;
            }
            if changes.contains("constraints")? {
                settings.del_item("bounds")?;
            }
            settings.update(changes.as_mapping())?;
        }
        if settings.get_item("penalty_weight")?.is_some_and(|w| w.is_none()) {
            settings.del_item("penalty_weight")?;
        }
        py.get_type::<PyHarmonyConfig>().call((), Some(&settings))
    }

    fn __getnewargs_ex__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        let settings = self.to_dict(py)?;
        if self.penalty_weight().is_none() {
            settings.del_item("penalty_weight")?;
        }
        Ok((PyTuple::empty(py), settings))
    }

    fn __repr__(&self) -> String {
        let c = &self.core;
        let penalty = match self.constraints {
            ConstraintHandling::Penalty { weight } => format!(", penalty_weight={weight:?}"),
            ConstraintHandling::TimeScaling => String::new(),
        };
        format!(
            "HarmonyConfig(iterations={}, seed={}, hms={}, hmcr={:?}, par={:?}, par_final={:?}, bw={:?}, \
             bw_final={:?}, variant={:?}, constraints={:?}{penalty}, bounds=({:?}, {:?}), runs={}, history_points={})",
            c.iterations,
            c.seed,
            c.hms,
            c.hmcr,
            c.par,
            c.par_final,
            c.bw,
            c.bw_final,
            c.variant.name(),
            self.constraints.name(),
            c.lower,
            c.upper,
            self.runs,
            c.history_points
        )
    }
}
