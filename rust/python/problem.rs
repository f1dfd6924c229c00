//! `CoreProblem`: a validated problem, owned by the Python `hstraj.Problem`. Converts arrays,
//! calls the core, returns the core's types wrapped (see `results`).

use std::sync::atomic::Ordering;
use std::sync::mpsc;
use std::time::Duration;

use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyList;

use super::arrays::{matrix, sized, slice, vector, DECISION_HINT};
use super::config::PyHarmonyConfig;
use super::errors::{internal_error, to_py, wrong_type};
use super::pools::Lease;
use super::reduced::PyReducedNlp;
use super::results::{PyEvaluation, PyScore, PySearchRun};
use super::simultaneous::{Pair, PySimultaneousModel};
use super::trajectory::PyTrajectory;
use crate::ends::EndStates;
use crate::error::HstrajError;
use crate::evaluate::Evaluator;
use crate::harmony::Control;
use crate::interior::Options;
use crate::kkt::InertiaTest;
use crate::knots::{insert_knots, Insertion, Intervals};
use crate::native;
use crate::nlp::NlpEvaluator;
use crate::problem::{KnotKind, Objective, Problem};
use crate::search::{check_search_sizes, harmony_search_runs_from};
use crate::trajectory::Trajectory;

#[pyclass(module = "hstraj._core", name = "CoreProblem", frozen)]
pub struct CoreProblem {
    problem: Problem,
}

impl CoreProblem {
    /// The positions of a decision vector (`Problem::n_positions`: the free positions
    /// knot-major, then the tolerant via-points'), checked; `None` is the default positions
    /// (an empty slice).
    fn free<'a>(&self, array: &'a Option<PyReadonlyArray1<'_, f64>>) -> PyResult<&'a [f64]> {
        let Some(array) = array else { return Ok(&[]) };
        let free = array
            .as_slice()
            .map_err(|_| wrong_type("positions", "positions must be a C-contiguous 1-D float64 array".into()))?;
        self.problem.check_positions(free).map_err(to_py)?;
        Ok(free)
    }

    /// A full decision vector `[intervals; free positions]` (`n_variables` long), checked.
    fn variables<'a>(&self, array: &'a PyReadonlyArray1<'_, f64>) -> PyResult<&'a [f64]> {
        let z = sized("x", array, self.problem.n_variables(), DECISION_HINT)?;
        let n = self.problem.n_intervals();
        self.problem.check_intervals_named("x", &z[..n]).map_err(to_py)?;
        self.problem.check_positions(&z[n..]).map_err(to_py)?;
        Ok(z)
    }

    /// `array` as `n_points + 1` positive finite interval times, or the core's error.
    fn intervals<'a>(&self, name: &'static str, array: &'a PyReadonlyArray1<'_, f64>) -> PyResult<&'a [f64]> {
        let h = slice(name, array)?;
        self.problem.check_intervals_named(name, h).map_err(to_py)?;
        Ok(h)
    }
}

/// One native solve as Python sees it: the decision vector, the status, the iterations.
type NativeRunTuple<'py> = (Bound<'py, PyArray1<f64>>, &'static str, usize);

/// One entry of `free_knots` (an int; `hstraj.Problem` checked the type) as a count, else the
/// core's range error with the value given: an int beyond 64 bits (`2**70`) is out of range,
/// not an `OverflowError`.
fn free_knot_count(entry: usize, value: &Bound<'_, PyAny>) -> PyResult<usize> {
    let out_of_range = |shown: f64| {
        to_py(HstrajError::OutOfRange {
            quantity: "free_knots",
            index: crate::error::Index::Entry(entry),
            range: crate::problem::FREE_KNOTS_RANGE,
            value: shown,
        })
    };
    if value.is_instance_of::<pyo3::types::PyBool>() || !value.is_instance_of::<pyo3::types::PyInt>() {
        return Err(wrong_type("free_knots", format!("free_knots[{entry}] must be an integer, got {}", value.repr()?)));
    }
    match value.extract::<i64>() {
        Ok(count) => usize::try_from(count).map_err(|_| out_of_range(count as f64)),
        // Beyond 64 bits: shown as the nearest float (an int beyond 1e308 as infinite).
        Err(_) => Err(out_of_range(value.extract::<f64>().unwrap_or(if value.lt(0)? {
            f64::NEG_INFINITY
        } else {
            f64::INFINITY
        }))),
    }
}

#[pymethods]
impl CoreProblem {
    #[new]
    #[pyo3(signature = (waypoints, max_velocity, max_acceleration, max_jerk, min_position=None, max_position=None, time_weight=1.0, jerk_weight=0.0, free_knots=None, end_states=None, via_tolerance=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        waypoints: PyReadonlyArray2<'_, f64>,
        max_velocity: PyReadonlyArray1<'_, f64>,
        max_acceleration: PyReadonlyArray1<'_, f64>,
        max_jerk: PyReadonlyArray1<'_, f64>,
        min_position: Option<PyReadonlyArray1<'_, f64>>,
        max_position: Option<PyReadonlyArray1<'_, f64>>,
        time_weight: f64,
        jerk_weight: f64,
        free_knots: Option<Vec<Bound<'_, PyAny>>>,
        end_states: Option<[PyReadonlyArray1<'_, f64>; 4]>,
        via_tolerance: Option<PyReadonlyArray2<'_, f64>>,
    ) -> PyResult<Self> {
        let n_joints = waypoints.shape()[1];
        let rows = waypoints
            .as_slice()
            .map_err(|_| wrong_type("waypoints", "waypoints must be a C-contiguous 2-D float64 array".into()))?;
        let mut problem = Problem::new(
            rows,
            n_joints,
            slice("max_velocity", &max_velocity)?,
            slice("max_acceleration", &max_acceleration)?,
            slice("max_jerk", &max_jerk)?,
        )
        .map_err(to_py)?;
        match (&min_position, &max_position) {
            (Some(lower), Some(upper)) => {
                problem = problem
                    .with_position_limits(slice("min_position", lower)?, slice("max_position", upper)?)
                    .map_err(to_py)?;
            }
            (None, None) => {}
            (Some(_), None) | (None, Some(_)) => {
                let missing = if min_position.is_none() { "min_position" } else { "max_position" };
                return Err(to_py(HstrajError::UnknownName {
                    quantity: missing,
                    choices: "an array (min_position and max_position are given together)",
                    got: "None".into(),
                }));
            }
        }
        problem = problem.with_objective(Objective { time_weight, jerk_weight }).map_err(to_py)?;
        if let Some([v0, a0, ve, ae]) = &end_states {
            let states = EndStates {
                start_velocity: slice("start_velocity", v0)?.to_vec(),
                start_acceleration: slice("start_acceleration", a0)?.to_vec(),
                end_velocity: slice("end_velocity", ve)?.to_vec(),
                end_acceleration: slice("end_acceleration", ae)?.to_vec(),
            };
            problem = problem.with_end_states(states).map_err(to_py)?;
        }
        if let Some(counts) = free_knots {
            let counts =
                counts.iter().enumerate().map(|(i, e)| free_knot_count(i, e)).collect::<PyResult<Vec<usize>>>()?;
            problem = problem.with_free_knots(&counts).map_err(to_py)?;
        }
        if let Some(tolerance) = &via_tolerance {
            let rows = tolerance.as_slice().map_err(|_| {
                wrong_type("via_tolerance", "via_tolerance must be a C-contiguous 2-D float64 array".into())
            })?;
            problem = problem.with_via_tolerance(rows).map_err(to_py)?;
        }
        Ok(CoreProblem { problem })
    }

    #[getter]
    fn waypoints(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f64>>> {
        let p = &self.problem;
        let (m, nj) = (p.n_points(), p.n_joints());
        let rows = (0..m * nj).map(|i| p.joint_waypoints(i % nj)[i / nj]).collect();
        matrix(py, m, nj, rows)
    }
    #[getter]
    fn max_velocity(&self, py: Python<'_>) -> PyResult<Py<PyArray1<f64>>> {
        vector(py, self.problem.max_velocity())
    }
    #[getter]
    fn max_acceleration(&self, py: Python<'_>) -> PyResult<Py<PyArray1<f64>>> {
        vector(py, self.problem.max_acceleration())
    }
    #[getter]
    fn max_jerk(&self, py: Python<'_>) -> PyResult<Py<PyArray1<f64>>> {
        vector(py, self.problem.max_jerk())
    }
    #[getter]
    fn min_position(&self, py: Python<'_>) -> PyResult<Option<Py<PyArray1<f64>>>> {
        self.problem.position_limits().map(|l| vector(py, &l.lower)).transpose()
    }
    #[getter]
    fn max_position(&self, py: Python<'_>) -> PyResult<Option<Py<PyArray1<f64>>>> {
        self.problem.position_limits().map(|l| vector(py, &l.upper)).transpose()
    }
    /// `(start_velocity, start_acceleration, end_velocity, end_acceleration)`, one value per
    /// joint each; `None` at rest.
    #[getter]
    #[allow(clippy::type_complexity)]
    fn end_states(
        &self,
        py: Python<'_>,
    ) -> PyResult<Option<(Py<PyArray1<f64>>, Py<PyArray1<f64>>, Py<PyArray1<f64>>, Py<PyArray1<f64>>)>> {
        let Some(s) = self.problem.end_states() else { return Ok(None) };
        Ok(Some((
            vector(py, &s.start_velocity)?,
            vector(py, &s.start_acceleration)?,
            vector(py, &s.end_velocity)?,
            vector(py, &s.end_acceleration)?,
        )))
    }
    #[getter]
    fn time_weight(&self) -> f64 {
        self.problem.objective().time_weight
    }
    #[getter]
    fn jerk_weight(&self) -> f64 {
        self.problem.objective().jerk_weight
    }
    #[getter]
    fn n_intervals(&self) -> usize {
        self.problem.n_intervals()
    }
    #[getter]
    fn n_free(&self) -> usize {
        self.problem.n_free()
    }
    #[getter]
    fn n_variables(&self) -> usize {
        self.problem.n_variables()
    }
    /// Free knots per interval between consecutive via-points.
    #[getter]
    fn free_knots(&self) -> Vec<usize> {
        self.problem.free_knots().to_vec()
    }
    /// Kind of every knot in time order: "via", "extra" or "free".
    #[getter]
    fn knot_kinds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let names = self.problem.knot_kinds().iter().map(|kind| match kind {
            KnotKind::Via(_) => "via",
            KnotKind::Extra => "extra",
            KnotKind::Free(_) => "free",
        });
        PyList::new(py, names)
    }
    /// The via-points' tolerances `(m, N)`; `None` for exact passage.
    #[getter]
    fn via_tolerance(&self, py: Python<'_>) -> PyResult<Option<Py<PyArray2<f64>>>> {
        let p = &self.problem;
        p.via_tolerance().map(|t| matrix(py, p.n_points(), p.n_joints(), t.to_vec())).transpose()
    }
    /// The entries `point * N + joint` whose positions are decision variables, in order.
    #[getter]
    fn tolerant_entries(&self) -> Vec<usize> {
        self.problem.tolerant_entries().to_vec()
    }
    /// Positions in a decision vector (free, then tolerant via-points').
    #[getter]
    fn n_positions(&self) -> usize {
        self.problem.n_positions()
    }
    /// `(lower, upper)` of the positions of a decision vector (`Problem::position_bounds`).
    #[getter]
    fn position_bounds<'py>(&self, py: Python<'py>) -> Pair<'py, f64> {
        let (lower, upper) = self.problem.position_bounds();
        (PyArray1::from_vec(py, lower), PyArray1::from_vec(py, upper))
    }
    /// The straight-line free positions `(n_free, N)` (`Problem::default_free_positions`).
    #[getter]
    fn default_free_positions(&self, py: Python<'_>) -> PyResult<Py<PyArray2<f64>>> {
        let p = &self.problem;
        matrix(py, p.n_free(), p.n_joints(), p.default_free_positions())
    }

    /// The decision vector `z` (`n_variables` long) made exactly feasible for the kinematic
    /// limits, as every local solver's end point is: its intervals raised to `floor`, then
    /// scaled by their best scale (`evaluate::Evaluator::rescale_to_limits`). `None` where
    /// that scale is not finite (a solver that diverged; `z` may hold anything then).
    fn rescale_to_limits<'py>(
        &self,
        py: Python<'py>,
        z: PyReadonlyArray1<'py, f64>,
        floor: f64,
    ) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        let z = sized("z", &z, self.problem.n_variables(), DECISION_HINT)?;
        crate::error::check_finite("floor", crate::error::Index::None, floor).map_err(to_py)?;
        let rescaled = Evaluator::new(&self.problem).rescale_to_limits(&self.problem, z, floor);
        Ok(rescaled.map(|(z, _)| PyArray1::from_vec(py, z)))
    }

    /// The simultaneous formulation of this problem (`SimultaneousModel`), its structure
    /// computed once: what IPOPT solves (`hstraj._ipopt`).
    fn simultaneous_model(&self) -> PySimultaneousModel {
        PySimultaneousModel::new(crate::simultaneous::SimultaneousNlp::new(&self.problem))
    }

    /// Raises the core's error unless `intervals` are `n_points + 1` positive finite numbers;
    /// the error calls them `name` ("intervals", "x0" or "shape").
    #[pyo3(signature = (intervals, name="intervals"))]
    fn check_intervals(&self, intervals: PyReadonlyArray1<'_, f64>, name: &str) -> PyResult<()> {
        let name = match name {
            "x0" => "x0",
            "shape" => "shape",
            _ => "intervals",
        };
        self.intervals(name, &intervals).map(|_| ())
    }

    /// Raises the core's error unless `x` is a decision vector: `n_intervals` positive
    /// finite intervals, then `n_free * N` finite free positions.
    fn check_variables(&self, x: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        self.variables(&x).map(|_| ())
    }

    /// Exact peaks, objective and feasibility at `intervals` (and free positions).
    #[pyo3(signature = (intervals, positions=None))]
    fn evaluate(
        &self,
        py: Python<'_>,
        intervals: PyReadonlyArray1<'_, f64>,
        positions: Option<PyReadonlyArray1<'_, f64>>,
    ) -> PyResult<PyEvaluation> {
        let h = self.intervals("intervals", &intervals)?;
        let free = self.free(&positions)?;
        let mut evaluator = Evaluator::new(&self.problem);
        let peaks = evaluator.peaks_with_positions(&self.problem, h, free);
        if !peaks.all_finite() {
            return Err(to_py(HstrajError::Overflow("the peaks at these intervals leave the range of f64".into())));
        }
        PyEvaluation::new(py, &self.problem, peaks, h)
    }

    /// The shape scaled to its best feasible duration (for either objective); free positions
    /// do not scale.
    #[pyo3(signature = (shape, positions=None))]
    fn score(
        &self,
        shape: PyReadonlyArray1<'_, f64>,
        positions: Option<PyReadonlyArray1<'_, f64>>,
    ) -> PyResult<PyScore> {
        let d = self.intervals("shape", &shape)?;
        let free = self.free(&positions)?;
        Ok(Evaluator::new(&self.problem).score(&self.problem, d, free).into())
    }

    /// The spline motion at `intervals` (and free positions), solved once.
    #[pyo3(signature = (intervals, positions=None))]
    fn trajectory(
        &self,
        intervals: PyReadonlyArray1<'_, f64>,
        positions: Option<PyReadonlyArray1<'_, f64>>,
    ) -> PyResult<PyTrajectory> {
        let free = self.free(&positions)?;
        let trajectory = Trajectory::new(&self.problem, slice("intervals", &intervals)?, free).map_err(to_py)?;
        Ok(PyTrajectory::new(trajectory))
    }

    /// The decision vector of `target` (the same via-points with at least as many free knots
    /// per interval) describing this problem's motion at `intervals` and `free_positions`:
    /// each knot `target` has more splits the sub-interval `rule` picks ("longest", "first"
    /// or "last" of its via-interval), at the middle, at the motion's position there
    /// (`knots::insert_knots`); its intervals the source's halved exactly, or with `exact`
    /// false the differences of the knot times (`knots::Intervals`).
    #[pyo3(signature = (intervals, positions, target, rule, exact = true))]
    fn insert_knots<'py>(
        &self,
        py: Python<'py>,
        intervals: PyReadonlyArray1<'py, f64>,
        positions: Option<PyReadonlyArray1<'py, f64>>,
        target: &CoreProblem,
        rule: &str,
        exact: bool,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let rule = Insertion::from_name(rule).map_err(to_py)?;
        let free = self.free(&positions)?;
        let h = self.intervals("intervals", &intervals)?;
        let how = if exact { Intervals::Halved } else { Intervals::FromKnotTimes };
        let z = insert_knots(&self.problem, h, free, &target.problem, rule, how).map_err(to_py)?;
        Ok(PyArray1::from_vec(py, z))
    }

    /// The reduced formulation of this problem, as SLSQP consumes it (`ReducedNlp`).
    fn reduced_nlp(&self) -> PyReducedNlp {
        PyReducedNlp::new(&self.problem)
    }

    /// The objective at the decision vector `x` (not rescaled).
    fn objective(&self, x: PyReadonlyArray1<'_, f64>) -> PyResult<f64> {
        let h = self.variables(&x)?;
        let mut gradient = vec![0.0; h.len()];
        Ok(NlpEvaluator::new(&self.problem).objective_and_gradient(&self.problem, h, &mut gradient))
    }

    /// Raises the error `harmony_search(config)` would raise for its settings and sizes,
    /// without searching: for a caller that searches another problem first.
    fn check_harmony_search(&self, config: &PyHarmonyConfig) -> PyResult<()> {
        check_search_sizes(&self.problem, &config.core, config.runs).map_err(to_py)
    }

    /// Harmony Search runs with the GIL released, one `SearchRun` each, in run order.
    /// `progress`, if given, is called with the total iterations done so far, from this
    /// thread. On Ctrl-C the runs stop and return their best points with status
    /// "interrupted" (the caller raises `KeyboardInterrupt`); any other exception raised by
    /// a signal handler or by `progress` stops them and propagates. `starts`, a
    /// `(k, n_variables)` array of decision vectors (k <= hms), are put in every run's memory
    /// (`fill_memory`: in turn in every member of it).
    #[pyo3(signature = (config, *, time_limit=None, progress=None, starts=None, fill_memory=false))]
    fn harmony_search(
        &self,
        py: Python<'_>,
        config: &PyHarmonyConfig,
        time_limit: Option<f64>,
        progress: Option<Bound<'_, PyAny>>,
        starts: Option<PyReadonlyArray2<'_, f64>>,
        fill_memory: bool,
    ) -> PyResult<Vec<PySearchRun>> {
        let control = Control::with_time_limit(time_limit).map_err(to_py)?;
        let problem = &self.problem;
        let starts: Vec<Vec<f64>> = match &starts {
            None => Vec::new(),
            Some(array) => {
                let (rows, width) = (array.shape()[0], array.shape()[1]);
                let values = array
                    .as_slice()
                    .map_err(|_| wrong_type("starts", "starts must be a C-contiguous 2-D float64 array".into()))?;
                // One row per start, each checked by the core (a row of the wrong width too).
                (0..rows).map(|r| values[r * width..(r + 1) * width].to_vec()).collect()
            }
        };
        let progress: Option<Py<PyAny>> = progress.map(Bound::unbind);
        let (harmony, constraints, runs) = (&config.core, config.constraints, config.runs);
        let outcome = run_detached(py, &control, progress.as_ref(), runs, || {
            harmony_search_runs_from(problem, harmony, constraints, runs, &control, &starts, fill_memory)
        });
        let results = match outcome {
            (Err(panic), _) => return Err(internal_error(&panic)),
            (Ok(result), Some(err)) => {
                // Ctrl-C: the runs are the partial result; anything else propagates.
                if !err.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) {
                    return Err(err);
                }
                result.map_err(to_py)?
            }
            (Ok(result), None) => result.map_err(to_py)?,
        };
        results.into_iter().map(|run| PySearchRun::new(py, run)).collect()
    }

    /// The native interior-point method (`native`) from every row of `starts` (decision
    /// vectors), in parallel on every core, without the GIL. One `(decision, status,
    /// iterations)` per start, in order: the end point scaled to its smallest feasible
    /// duration, and why it ended ("converged", "acceptable", "max_iterations", "time_limit",
    /// "interrupted", "stalled", "invalid_start"). On Ctrl-C every solve stops at its next
    /// iteration with its point ("interrupted"; the caller raises `KeyboardInterrupt`).
    /// `variables` says, per start, which variables the method iterates on: "raw" (the
    /// default) or "scaled" (`native::Variables`), and `inertia` how its KKT factorizations'
    /// inertia is judged: "signs" (the default) or "count" (`kkt::InertiaTest`).
    /// `tolerance` replaces the method's tolerance on the scaled KKT error
    /// (`native::default_options`, 1e-10), which also sets its last barrier parameter (a
    /// tenth of it); `max_iterations` its iteration cap (150); `theta_max_factor` the largest
    /// constraint violation its filter accepts, in units of the start's
    /// (`interior::Options`, 10).
    #[pyo3(signature = (starts, *, variables=None, inertia=None, time_limit=None, tolerance=None, theta_max_factor=None, max_iterations=None))]
    #[allow(clippy::too_many_arguments)]
    fn native_solve<'py>(
        &self,
        py: Python<'py>,
        starts: PyReadonlyArray2<'py, f64>,
        variables: Option<Vec<String>>,
        inertia: Option<Vec<String>>,
        time_limit: Option<f64>,
        tolerance: Option<f64>,
        theta_max_factor: Option<f64>,
        max_iterations: Option<usize>,
    ) -> PyResult<Vec<NativeRunTuple<'py>>> {
        use crate::error::{check_positive, Index};
        use rayon::prelude::*;
        let control = Control::with_time_limit(time_limit).map_err(to_py)?;
        let mut options = native::default_options();
        if let Some(tolerance) = tolerance {
            check_positive("tolerance", Index::None, tolerance).map_err(to_py)?;
            options.tol = tolerance;
        }
        if let Some(factor) = theta_max_factor {
            check_positive("theta_max_factor", Index::None, factor).map_err(to_py)?;
            options.theta_max_factor = factor;
        }
        if let Some(cap) = max_iterations {
            options.max_iterations = cap;
        }
        let (rows, width) = (starts.shape()[0], starts.shape()[1]);
        let values = starts
            .as_slice()
            .map_err(|_| wrong_type("starts", "starts must be a C-contiguous 2-D float64 array".into()))?;
        if width != self.problem.n_variables() {
            return Err(to_py(HstrajError::WrongLength {
                quantity: "starts",
                expected: self.problem.n_variables(),
                hint: " (per row: the intervals, then the free positions)",
                got: width,
            }));
        }
        let n = self.problem.n_intervals();
        let starts: Vec<&[f64]> = (0..rows).map(|r| &values[r * width..(r + 1) * width]).collect();
        for z in &starts {
            self.problem.check_intervals_named("starts", &z[..n]).map_err(to_py)?;
            self.problem.check_positions(&z[n..]).map_err(to_py)?;
        }
        let variables = per_start("variables", variables, rows, native::Variables::Raw, native::Variables::from_name)?;
        let inertia = per_start("inertia", inertia, rows, InertiaTest::Signs, InertiaTest::from_name)?;
        let outcome = run_detached(py, &control, None, rows, || {
            let prepared = native::Prepared::new(&self.problem);
            let solve = |((z, &variables), &inertia): ((&&[f64], &native::Variables), &InertiaTest)| {
                let options = Options { inertia, ..options.clone() };
                native::solve_prepared(&prepared, z, &options, variables, &control)
            };
            if rows == 1 {
                // On this thread (`run_detached` gives a single task no pool).
                return starts.iter().zip(&variables).zip(&inertia).map(solve).collect::<Vec<_>>();
            }
            starts.par_iter().zip(&variables).zip(&inertia).map(solve).collect::<Vec<_>>()
        });
        let runs = match outcome {
            (Err(panic), _) => return Err(internal_error(&panic)),
            (Ok(_), Some(err)) if !err.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) => return Err(err),
            (Ok(runs), _) => runs,
        };
        Ok(runs
            .into_iter()
            .map(|run| {
                let status = run.status.as_str();
                (PyArray1::from_vec(py, run.decision), status, run.iterations)
            })
            .collect())
    }
}

/// One `T` per start from the names given (`parse` checks each), `default` for all where
/// none were given; the wrong number of names is refused, naming `quantity`.
fn per_start<T: Clone>(
    quantity: &'static str,
    names: Option<Vec<String>>,
    rows: usize,
    default: T,
    parse: impl Fn(&str) -> crate::Result<T>,
) -> PyResult<Vec<T>> {
    match names {
        None => Ok(vec![default; rows]),
        Some(names) if names.len() != rows => Err(to_py(HstrajError::WrongLength {
            quantity,
            expected: rows,
            hint: " (one per start)",
            got: names.len(),
        })),
        Some(names) => names.iter().map(|name| parse(name)).collect::<crate::Result<_>>().map_err(to_py),
    }
}

/// Runs `work` on a scoped thread without the GIL, its parallel work (`tasks` of them) on a
/// pool of its own (`pools::Lease`: a concurrent call's tasks do not wait for this one's).
/// This thread waits for it, waking every 20 ms to check for Ctrl-C (signals reach the main
/// thread only) and to feed `progress` the iterations done; a Python error there (Ctrl-C's
/// `KeyboardInterrupt` among them) asks `work` to stop through `control`. Returns `work`'s
/// result (or its panic's message, or why no pool could be started) and that error.
fn run_detached<T: Send>(
    py: Python<'_>,
    control: &Control,
    progress: Option<&Py<PyAny>>,
    tasks: usize,
    work: impl FnOnce() -> T + Send,
) -> (std::result::Result<T, String>, Option<PyErr>) {
    // A single task runs on the scoped thread itself: a pool would only add a thread that
    // waits for work beside the busy ones (two Python threads each running searches of one
    // run on pools of one thread: 1.74-1.79 ms a search against 1.20-1.32 ms on rayon's
    // global pool, measured).
    let lease = match tasks {
        0 | 1 => None,
        _ => match Lease::take(tasks) {
            Ok(lease) => Some(lease),
            Err(message) => return (Err(message), None),
        },
    };
    py.detach(|| {
        std::thread::scope(|scope| {
            let (sender, receiver) = mpsc::channel();
            let lease = &lease;
            scope.spawn(move || {
                let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| match lease {
                    Some(lease) => lease.install(work),
                    None => work(),
                }));
                let _ = sender.send(result.map_err(|panic| panic_message(panic.as_ref())));
            });
            let mut python_error: Option<PyErr> = None;
            loop {
                match receiver.recv_timeout(Duration::from_millis(20)) {
                    Ok(result) => return (result, python_error),
                    Err(mpsc::RecvTimeoutError::Disconnected) => {
                        return (Err("the worker thread ended without a result".into()), python_error)
                    }
                    Err(mpsc::RecvTimeoutError::Timeout) if python_error.is_none() => Python::attach(|py| {
                        let checked = py.check_signals().and_then(|_| match progress {
                            Some(callback) => {
                                callback.bind(py).call1((control.iterations_done.load(Ordering::Relaxed),)).map(|_| ())
                            }
                            None => Ok(()),
                        });
                        if let Err(err) = checked {
                            control.stop.store(true, Ordering::Relaxed);
                            python_error = Some(err);
                        }
                    }),
                    Err(mpsc::RecvTimeoutError::Timeout) => {}
                }
            }
        })
    })
}

fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into())
}
