//! Rust errors as the package's exceptions (`flpec/_errors.py` defines the classes):
//!
//! - [`ScenarioError`] (bad input: a file, a key, a value out of range) becomes
//!   `flpec.ScenarioError(ValueError)` with `.key`, `.value`, `.allowed` and `.origin`;
//! - a run that cannot start or stops part-way, and any panic, becomes
//!   `flpec.SimulationError(RuntimeError)` with `.t_s`.
//!
//! Every call into the library goes through [`catch_panic`], so a panic is caught on this side of the
//! boundary and never unwinds into the interpreter.

use std::panic::{catch_unwind, AssertUnwindSafe};

use flpec_sim::{ScenarioError, SimError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Python spelling of an override's origin: `--set KEY=VALUE` is the CLI's, the Python user
/// wrote `KEY=VALUE` as a keyword argument.
fn python_origin(origin: &str) -> String {
    match origin.strip_prefix("--set ") {
        Some(flag) => format!("override {flag}"),
        None => origin.to_string(),
    }
}

/// A value as Python receives it: a float where the text is a number, else the TOML value it
/// spells (a quoted string, a list), else the text.
fn value_object(py: Python<'_>, text: &str) -> PyResult<Py<PyAny>> {
    let text = text.trim();
    if let Ok(v) = text.parse::<f64>() {
        return Ok(v.into_pyobject(py)?.into_any().unbind());
    }
    if let Ok(mut t) = format!("v = {text}").parse::<toml::Table>() {
        if let Some(v) = t.remove("v") {
            return Ok(crate::values::to_python(py, &v)?.unbind());
        }
    }
    Ok(text.into_pyobject(py)?.into_any().unbind())
}

fn instance(
    py: Python<'_>,
    class: &str,
    message: String,
    kwargs: &Bound<'_, PyDict>,
) -> PyResult<PyErr> {
    let class = py.import("flpec._errors")?.getattr(class)?;
    let value = class.call((message,), Some(kwargs))?;
    Ok(PyErr::from_value(value))
}

/// `flpec.ScenarioError` for `e`, its fields as attributes.
pub fn scenario_error(py: Python<'_>, e: &ScenarioError) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let kw = PyDict::new(py);
        let message = match e {
            ScenarioError::Read { path, reason } => {
                kw.set_item("value", path)?;
                kw.set_item("origin", path)?;
                let names: Vec<&str> = flpec_sim::scenario::BUILT_IN
                    .iter()
                    .map(|(n, _)| *n)
                    .collect();
                let allowed = format!("a readable file or a built-in name: {}", names.join(", "));
                kw.set_item("allowed", &allowed)?;
                format!("{path}: cannot read scenario file: {reason} (allowed: {allowed})")
            }
            ScenarioError::Malformed { origin, message } => {
                kw.set_item("origin", origin)?;
                format!("{origin}: malformed TOML: {message}")
            }
            ScenarioError::Profile { path, key, message } => {
                kw.set_item("origin", path)?;
                kw.set_item("key", key)?;
                kw.set_item("value", path)?;
                kw.set_item("allowed", message)?;
                format!("{path} ({key}): {message}")
            }
            ScenarioError::BadSet { flag, reason } => {
                let (key, value) = flag.split_once('=').unwrap_or((flag.as_str(), ""));
                kw.set_item("key", key.trim())?;
                kw.set_item("value", value_object(py, value)?)?;
                kw.set_item("allowed", reason)?;
                kw.set_item("origin", format!("override {flag}"))?;
                format!("override {flag}: {reason}")
            }
            ScenarioError::Key {
                origin,
                key,
                message,
            } => {
                // The value, where an override gave it.
                if let Some((k, v)) = origin
                    .strip_prefix("--set ")
                    .and_then(|f| f.split_once('='))
                {
                    if k.trim() == key {
                        kw.set_item("value", value_object(py, v)?)?;
                    }
                }
                let origin = python_origin(origin);
                kw.set_item("key", key)?;
                // serde says "unknown field `x`, expected one of `a`, `b` in `section`" or
                // "invalid type: string "x", expected f64 in `key`": keep what is expected.
                let allowed = message
                    .split_once("expected ")
                    .map_or(message.as_str(), |(_, a)| a);
                let allowed = allowed.rsplit_once(" in `").map_or(allowed, |(a, _)| a);
                kw.set_item("allowed", allowed)?;
                kw.set_item("origin", &origin)?;
                format!("{origin}: {key}: {message}")
            }
            ScenarioError::Range {
                origin,
                key,
                value,
                allowed,
            } => {
                let origin = python_origin(origin);
                kw.set_item("key", key)?;
                kw.set_item("value", value_object(py, value)?)?;
                kw.set_item("allowed", allowed)?;
                kw.set_item("origin", &origin)?;
                if origin.is_empty() {
                    format!("{key} = {value}: allowed {allowed}")
                } else {
                    format!("{origin}: {key} = {value}: allowed {allowed}")
                }
            }
        };
        instance(py, "ScenarioError", message, &kw)
    };
    build().unwrap_or_else(|import_failed| import_failed)
}

/// `flpec.SimulationError(message)`, at simulated time `t_s` if known.
pub fn simulation_error(py: Python<'_>, message: String, t_s: Option<f64>) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let kw = PyDict::new(py);
        kw.set_item("t_s", t_s)?;
        instance(py, "SimulationError", message, &kw)
    };
    build().unwrap_or_else(|import_failed| import_failed)
}

/// The exception for a run that could not start.
pub fn sim_error(py: Python<'_>, e: &SimError) -> PyErr {
    match e {
        SimError::Scenario(s) => scenario_error(py, s),
        SimError::Model(flpec_model::ModelError::InvalidParameter {
            key,
            value,
            allowed,
        }) => scenario_error(
            py,
            &ScenarioError::Range {
                origin: String::new(),
                key: key.clone(),
                value: value.to_string(),
                allowed: allowed.clone(),
            },
        ),
        other => simulation_error(py, other.to_string(), None),
    }
}

/// Run `f`, catching a panic as its message, so that no panic crosses into the interpreter.
/// Call it inside `Python::detach` when `f` releases the GIL; report the message with
/// [`panic_error`].
pub fn catch_panic<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|panic| {
        panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into())
    })
}

/// `flpec.SimulationError` for a caught panic: a bug, reported as one.
pub fn panic_error(py: Python<'_>, what: &str) -> PyErr {
    simulation_error(
        py,
        format!("internal error in flpec (please report it): {what}"),
        None,
    )
}
