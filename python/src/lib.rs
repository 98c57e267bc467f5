//! `uavplan._native`: the Rust library behind the Python package `uavplan`.
//!
//! The package's public API is written in Python (`uavplan/__init__.py`) over these
//! functions and classes; they take and return plain values (names, numbers, JSON text)
//! and raise the package's exceptions (`uavplan/_errors.py`) with the field and the problem.
//! Planning and Monte Carlo batches run with the GIL released.

use pyo3::IntoPyObjectExt;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::{Path, PathBuf};
use uavplan::mission::montecarlo::{self as mc, McConfig, Shard};
use uavplan::mission::{self, Checked, MissionError, Request};
use uavplan::planner::Method;
use uavplan::report::result::PlanResult;
use uavplan::scenario::{self, Format, ScenarioError};
use uavplan::threat::MotionKind;

/// The exception `class` of `uavplan._errors`, made with `message` and its `(field,
/// problem)` pairs.
fn raise(py: Python<'_>, class: &str, message: String, problems: Vec<(Option<String>, String)>) -> PyErr {
    let made = py.import("uavplan._errors").and_then(|m| m.getattr(class)).and_then(|c| c.call1((message, problems)));
    match made {
        Ok(e) => PyErr::from_value(e),
        Err(e) => e,
    }
}

/// An argument that is not what the function takes: `uavplan.ArgumentError`.
fn argument(py: Python<'_>, field: &str, problem: impl Into<String>) -> PyErr {
    let problem = problem.into();
    raise(py, "ArgumentError", format!("{field}: {problem}"), vec![(Some(field.to_string()), problem)])
}

/// A scenario that cannot be read: `uavplan.ScenarioError` with every field at fault.
fn scenario_error(py: Python<'_>, e: &ScenarioError) -> PyErr {
    let problems = match e {
        ScenarioError::Invalid(list) => list.iter().map(|p| (Some(p.path.clone()), p.message.clone())).collect(),
        ScenarioError::Parse { path, message, .. } => vec![(Some(path.clone()), message.clone())],
        other => vec![(None, other.to_string())],
    };
    raise(py, "ScenarioError", e.to_string(), problems)
}

/// A mission that cannot be planned or checked.
fn mission_error(py: Python<'_>, e: MissionError) -> PyErr {
    match e {
        MissionError::SampleInterval { source, .. } => argument(py, "sample_s", source.to_string()),
        MissionError::Origin(e) => scenario_error(py, &e),
        other => raise(py, "CheckError", other.to_string(), vec![(None, other.to_string())]),
    }
}

/// An integer argument in `lo..=hi`.
fn int_arg<T: TryFrom<i128> + Copy>(
    py: Python<'_>,
    field: &str,
    v: &Bound<'_, PyAny>,
    lo: i128,
    hi: i128,
) -> PyResult<T> {
    let bad = || argument(py, field, format!("must be an integer in [{lo}, {hi}], got {}", repr(v)));
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(bad());
    }
    let n: i128 = v.extract().map_err(|_| bad())?;
    if !(lo..=hi).contains(&n) {
        return Err(bad());
    }
    T::try_from(n).map_err(|_| bad())
}

/// How Python shows `v`.
fn repr(v: &Bound<'_, PyAny>) -> String {
    v.repr().map_or_else(|_| "?".into(), |r| r.to_string())
}

fn method_arg(py: Python<'_>, method: &str) -> PyResult<Method> {
    method.parse().map_err(|e: String| argument(py, "method", e))
}

fn motion_arg(py: Python<'_>, motion: &str) -> PyResult<MotionKind> {
    match motion {
        "constant" | "constant_velocity" => Ok(MotionKind::ConstantVelocity),
        "random" | "random_manoeuvre" => Ok(MotionKind::RandomManoeuvre),
        other => Err(argument(py, "threat_motion", format!("expected \"constant\" or \"random\", got {other:?}"))),
    }
}

/// A JSON value as the Python value `json.loads` gives.
fn to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    match v {
        Value::Null => Ok(py.None().into_bound(py)),
        Value::Bool(b) => b.into_bound_py_any(py),
        Value::Number(n) => match (n.as_u64(), n.as_i64()) {
            (Some(u), _) => u.into_bound_py_any(py),
            (None, Some(i)) => i.into_bound_py_any(py),
            _ => n.as_f64().unwrap_or(f64::NAN).into_bound_py_any(py),
        },
        Value::String(s) => s.into_bound_py_any(py),
        Value::Array(a) => {
            let items = a.iter().map(|x| to_py(py, x)).collect::<PyResult<Vec<_>>>()?;
            Ok(PyList::new(py, items)?.into_any())
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, to_py(py, x)?)?;
            }
            Ok(d.into_any())
        }
    }
}

fn encode(value: &impl serde::Serialize) -> PyResult<serde_json::Value> {
    serde_json::to_value(value).map_err(|e| PyRuntimeError::new_err(format!("cannot encode: {e}")))
}

/// A validated scenario.
#[pyclass(frozen, module = "uavplan._native", name = "Scenario")]
struct PyScenario {
    inner: scenario::Scenario,
}

#[pymethods]
impl PyScenario {
    /// Scenario name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// One line on what the scene shows.
    #[getter]
    fn description(&self) -> Option<&str> {
        self.inner.description.as_deref()
    }

    /// The scenario as a file would hold it: the document as written for a geographic one,
    /// else the km-frame file.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = match self.inner.source_document() {
            Some(doc) => doc.clone(),
            None => encode(self.inner.file())?,
        };
        to_py(py, &v)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PyScenario>().is_ok_and(|o| o.get().inner == self.inner)
    }
}

/// Names of the built-in scenarios.
#[pyfunction]
fn preset_names() -> Vec<&'static str> {
    scenario::preset_names()
}

/// A built-in scenario.
#[pyfunction]
fn preset(py: Python<'_>, name: &str) -> PyResult<PyScenario> {
    match scenario::preset(name) {
        Some(p) => p.load().map(|inner| PyScenario { inner }).map_err(|e| scenario_error(py, &e)),
        None => Err(scenario_error(
            py,
            &ScenarioError::UnknownScenario { name: name.to_string(), known: scenario::preset_names().join(", ") },
        )),
    }
}

/// A scenario file's text, its format (`"json"` or `"toml"`, by the extension or else the
/// content, as `uavplan` reads files) and the directory its DEM is named from.
#[pyfunction]
fn read_scenario_text(py: Python<'_>, path: PathBuf) -> PyResult<(String, &'static str, PathBuf)> {
    let text = scenario::read_text(&path).map_err(|e| scenario_error(py, &e))?;
    let format = match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase) {
        Some(e) if e == "json" => "json",
        Some(e) if e == "toml" => "toml",
        _ if text.trim_start().starts_with(['{', '[']) => "json",
        _ => "toml",
    };
    let dir = path.parent().map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    let dir = if dir.as_os_str().is_empty() { PathBuf::from(".") } else { dir };
    Ok((text, format, dir))
}

/// A scenario from its text, a DEM it names read from `dir`.
#[pyfunction]
fn scenario_from_text(py: Python<'_>, text: &str, format: &str, dir: PathBuf) -> PyResult<PyScenario> {
    let format = match format {
        "json" => Format::Json,
        "toml" => Format::Toml,
        other => return Err(argument(py, "format", format!("expected \"json\" or \"toml\", got {other:?}"))),
    };
    let inner = py.detach(|| scenario::from_str_in_dir(text, format, &dir)).map_err(|e| scenario_error(py, &e))?;
    Ok(PyScenario { inner })
}

/// A result file (the JSON `uavplan plan --out` writes), with the tool's own check of it
/// when it was planned here.
#[pyclass(frozen, module = "uavplan._native", name = "Result")]
struct PyPlanResult {
    inner: PlanResult,
    /// `(t_s, rule, message)` of each violation the planning run's check found.
    violations: Vec<(Option<f64>, &'static str, String)>,
    /// Why the planning run could not check it.
    unchecked: Option<String>,
    /// Whether it was planned here (and so checked).
    planned: bool,
}

impl PyPlanResult {
    fn planned(c: Checked) -> Self {
        let violations = c.violations.iter().map(|v| (v.t_s, v.rule, v.message.clone())).collect();
        Self { inner: c.result, violations, unchecked: c.unchecked, planned: true }
    }
}

#[pymethods]
impl PyPlanResult {
    /// The result file as JSON text, exactly as `uavplan plan --out` writes it.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string_pretty(&self.inner).map_err(|e| PyRuntimeError::new_err(format!("cannot encode: {e}")))
    }

    /// The result file as the value `json.loads(to_json())` gives.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &encode(&self.inner)?)
    }

    /// Whether the arrival circle was entered.
    #[getter]
    fn reached_goal(&self) -> bool {
        self.inner.reached_goal
    }

    /// The result's `metrics`.
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &encode(&self.inner.metrics)?)
    }

    /// Every field of the result but the samples, segments, tracks and horizons.
    fn head<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut v = encode(&self.inner)?;
        if let Some(o) = v.as_object_mut() {
            for k in ["samples", "segments", "threat_tracks", "horizons"] {
                o.remove(k);
            }
        }
        to_py(py, &v)
    }

    /// The samples as columns: every key a sample has, each a list over the samples (`NaN`
    /// where a sample lacks an optional key another has).
    fn sample_columns(&self) -> Vec<(&'static str, Vec<f64>)> {
        let s = &self.inner.samples;
        let mut out: Vec<(&'static str, Vec<f64>)> = vec![
            ("t_s", s.iter().map(|x| x.t_s).collect()),
            ("x_km", s.iter().map(|x| x.x_km).collect()),
            ("y_km", s.iter().map(|x| x.y_km).collect()),
            ("speed_kmh", s.iter().map(|x| x.speed_kmh).collect()),
            ("heading_deg", s.iter().map(|x| x.heading_deg).collect()),
        ];
        type Get = fn(&uavplan::report::result::SampleOut) -> Option<f64>;
        let optional: [(&'static str, Get); 5] = [
            ("lat_deg", |x| x.lat_deg),
            ("lon_deg", |x| x.lon_deg),
            ("altitude_m", |x| x.altitude_m),
            ("climb_mps", |x| x.climb_mps),
            ("ground_m", |x| x.ground_m),
        ];
        for (key, get) in optional {
            if s.iter().any(|x| get(x).is_some()) {
                out.push((key, s.iter().map(|x| get(x).unwrap_or(f64::NAN)).collect()));
            }
        }
        out
    }

    /// `(t_s, rule, message)` of each violation the planning run's own check found.
    #[getter]
    fn check_violations(&self) -> Vec<(Option<f64>, &'static str, String)> {
        self.violations.clone()
    }

    /// Why the planning run could not check the result, if it could not.
    #[getter]
    fn check_unchecked(&self) -> Option<String> {
        self.unchecked.clone()
    }

    /// Whether the result was planned here (`False` for one read from JSON).
    #[getter]
    fn was_planned(&self) -> bool {
        self.planned
    }
}

/// A result read from JSON text.
#[pyfunction]
fn result_from_json(py: Python<'_>, text: &str) -> PyResult<PyPlanResult> {
    let de = &mut serde_json::Deserializer::from_str(text);
    let inner: PlanResult = serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let message = e.into_inner().to_string();
        raise(
            py,
            "ResultError",
            format!("not a result in the documented format: {path}: {message}"),
            vec![(Some(path), message)],
        )
    })?;
    Ok(PyPlanResult { inner, violations: Vec::new(), unchecked: None, planned: false })
}

/// Plans a scenario and checks the result (the GIL released).
#[pyfunction]
#[pyo3(signature = (scenario, method, seed, threat_motion, sample_s))]
fn plan(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    method: &str,
    seed: &Bound<'_, PyAny>,
    threat_motion: &str,
    sample_s: f64,
) -> PyResult<PyPlanResult> {
    let request = request(py, method, seed, threat_motion, sample_s)?;
    let s = &scenario.get().inner;
    check_sample_s(py, s, sample_s)?;
    let checked = py.detach(|| mission::plan_checked(s, &request)).map_err(|e| mission_error(py, e))?;
    Ok(PyPlanResult::planned(checked))
}

/// Plans a scenario with every method of `compare`, in its order (the GIL released).
#[pyfunction]
#[pyo3(signature = (scenario, seed, threat_motion, sample_s))]
fn compare(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    seed: &Bound<'_, PyAny>,
    threat_motion: &str,
    sample_s: f64,
) -> PyResult<Vec<PyPlanResult>> {
    let request = request(py, "through-out", seed, threat_motion, sample_s)?;
    let s = &scenario.get().inner;
    check_sample_s(py, s, sample_s)?;
    let all = py.detach(|| mission::compare(s, &request)).map_err(|e| mission_error(py, e))?;
    Ok(all.into_iter().map(PyPlanResult::planned).collect())
}

fn request(
    py: Python<'_>,
    method: &str,
    seed: &Bound<'_, PyAny>,
    threat_motion: &str,
    sample_s: f64,
) -> PyResult<Request> {
    Ok(Request {
        method: method_arg(py, method)?,
        seed: int_arg(py, "seed", seed, 0, i128::from(u64::MAX))?,
        threat_motion: motion_arg(py, threat_motion)?,
        sample_s,
    })
}

/// The sample interval checked before planning, as `uavplan plan --sample-s` is.
fn check_sample_s(py: Python<'_>, s: &scenario::Scenario, sample_s: f64) -> PyResult<()> {
    if !(sample_s.is_finite() && sample_s > 0.0) {
        return Err(argument(py, "sample_s", format!("must be > 0, got {sample_s}")));
    }
    mission::check_sample_interval(s, sample_s).map_err(|e| mission_error(py, e))
}

/// Checks a result against a scenario: `(violations, measured)`, each violation
/// `(t_s, rule, message)`.
#[pyfunction]
#[allow(clippy::type_complexity)]
fn verify<'py>(
    py: Python<'py>,
    scenario: &Bound<'_, PyScenario>,
    result: &Bound<'_, PyPlanResult>,
) -> PyResult<(Vec<(Option<f64>, &'static str, String)>, Bound<'py, PyDict>)> {
    let (s, r) = (&scenario.get().inner, &result.get().inner);
    let rep = py.detach(|| mission::verify(s, r)).map_err(|e| mission_error(py, e))?;
    let m = &rep.measured;
    let measured = PyDict::new(py);
    measured.set_item("arrived", m.arrived)?;
    measured.set_item("length_km", m.length_km)?;
    measured.set_item("exposure_km", m.exposure_km)?;
    let by_threat = PyDict::new(py);
    for (id, km) in &m.exposure_by_threat_km {
        by_threat.set_item(id, km)?;
    }
    measured.set_item("exposure_by_threat_km", by_threat)?;
    measured.set_item("max_depth_km", m.max_depth_km)?;
    measured.set_item("speed_range_kmh", m.speed_range_kmh)?;
    measured.set_item("accel_range_mps2", m.accel_range_mps2)?;
    measured.set_item("turn_ratio_max", m.turn_ratio_max)?;
    measured.set_item("min_separation_km", m.min_separation_km)?;
    measured.set_item("cost_km", m.cost_km)?;
    let violations = rep.violations.iter().map(|v| (v.t_s, v.rule, v.message.clone())).collect();
    Ok((violations, measured))
}

/// A Monte Carlo batch, or one `shard` `(I, N)` of it, as the JSON text of its file (the
/// GIL released). `threads` runs it on that many threads instead of every core.
#[pyfunction]
#[pyo3(signature = (scenario, runs, seed, method, threat_motion, shard=None, threads=None))]
#[allow(clippy::too_many_arguments)]
fn montecarlo(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    runs: &Bound<'_, PyAny>,
    seed: &Bound<'_, PyAny>,
    method: &str,
    threat_motion: &str,
    shard: Option<(Bound<'_, PyAny>, Bound<'_, PyAny>)>,
    threads: Option<Bound<'_, PyAny>>,
) -> PyResult<String> {
    let (runs, seed, method, kind) = batch_args(py, runs, seed, method, threat_motion)?;
    let shard = match shard {
        Some((i, n)) => {
            let n: usize = int_arg(py, "shard", &n, 1, runs as i128)?;
            let i: usize = int_arg(py, "shard", &i, 1, n as i128)?;
            Some(Shard::new(i, n).map_err(|e| argument(py, "shard", e.to_string()))?)
        }
        None => None,
    };
    let threads: Option<usize> = threads.map(|t| int_arg(py, "threads", &t, 1, 4096)).transpose()?;
    let s = &scenario.get().inner;
    let cfg = McConfig { runs, seed, method, threat_motion: mission::motion_model(kind, s) };
    let file = py.detach(|| match threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| e.to_string())
            .and_then(|pool| pool.install(|| mc::run_file(s, &cfg, shard, &|| ()).map_err(|e| e.to_string()))),
        None => mc::run_file(s, &cfg, shard, &|| ()).map_err(|e| e.to_string()),
    });
    let file = file.map_err(|e| argument(py, if shard.is_some() { "shard" } else { "runs" }, e))?;
    Ok(file.to_text())
}

/// A batch's arguments, checked.
fn batch_args(
    py: Python<'_>,
    runs: &Bound<'_, PyAny>,
    seed: &Bound<'_, PyAny>,
    method: &str,
    threat_motion: &str,
) -> PyResult<(usize, u64, Method, MotionKind)> {
    Ok((
        int_arg(py, "runs", runs, 1, mc::MAX_RUNS as i128)?,
        int_arg(py, "seed", seed, 0, i128::from(u64::MAX))?,
        method_arg(py, method)?,
        motion_arg(py, threat_motion)?,
    ))
}

/// Checks a batch's arguments as [`montecarlo`] does, without running it.
#[pyfunction]
fn montecarlo_check(
    py: Python<'_>,
    runs: &Bound<'_, PyAny>,
    seed: &Bound<'_, PyAny>,
    method: &str,
    threat_motion: &str,
) -> PyResult<()> {
    batch_args(py, runs, seed, method, threat_motion).map(|_| ())
}

/// Merges the files of a sharded batch, each `(name, JSON text)`, into the file of the
/// whole batch (JSON text); `wall_time_s` replaces the sum of the parts' wall times.
#[pyfunction]
#[pyo3(signature = (parts, wall_time_s=None))]
fn merge(py: Python<'_>, parts: Vec<(String, String)>, wall_time_s: Option<f64>) -> PyResult<String> {
    let mut files = Vec::with_capacity(parts.len());
    for (name, text) in &parts {
        let f: mc::McFile = serde_json::from_str(text).map_err(|e| {
            let problem = format!("not a Monte Carlo file in the documented format: {e}");
            raise(py, "MergeError", format!("{name}: {problem}"), vec![(Some(name.clone()), problem)])
        })?;
        files.push((name.clone(), f));
    }
    let mut merged = mc::merge(&files).map_err(|e| {
        let file = match &e {
            mc::MergeError::Part { file, .. } => Some(file.clone()),
            mc::MergeError::Overlap { second, .. } => Some(second.clone()),
            _ => None,
        };
        raise(py, "MergeError", e.to_string(), vec![(file, e.to_string())])
    })?;
    if let Some(w) = wall_time_s {
        merged.timing.wall_time_s = w;
        merged.timing.runs_per_second = merged.runs as f64 / w.max(1e-9);
    }
    Ok(merged.to_text())
}

/// The native part of `uavplan`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScenario>()?;
    m.add_class::<PyPlanResult>()?;
    m.add_function(wrap_pyfunction!(preset_names, m)?)?;
    m.add_function(wrap_pyfunction!(preset, m)?)?;
    m.add_function(wrap_pyfunction!(read_scenario_text, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_from_text, m)?)?;
    m.add_function(wrap_pyfunction!(result_from_json, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    m.add_function(wrap_pyfunction!(montecarlo, m)?)?;
    m.add_function(wrap_pyfunction!(montecarlo_check, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add("MAX_RUNS", mc::MAX_RUNS)?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
