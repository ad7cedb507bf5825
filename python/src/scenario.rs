//! `flpec.Scenario`: a validated scenario, with the text and the overrides it was resolved from.
//!
//! Keeping the base text and the `KEY=VALUE` overrides (not only the resolved values) means an
//! override is applied exactly as the CLI's `--set` is, on the base file, and a scenario pickles
//! as its text and overrides, so it can be sent to a Dask worker that has no access to the file.

use flpec_sim::scenario::{ScenarioText, BUILT_IN};
use flpec_sim::{Scenario, ScenarioError};
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::errors::scenario_error;
use crate::values;

/// A validated scenario (see the module docs).
#[pyclass(name = "Scenario", module = "flpec", frozen, eq, skip_from_py_object)]
#[derive(Clone, Debug)]
pub struct PyScenario {
    /// The name or path it was loaded from (`None` for text).
    source: Option<String>,
    origin: String,
    text: String,
    sets: Vec<String>,
    inner: Scenario,
}

impl PartialEq for PyScenario {
    /// Equal when they resolve to the same values, whatever text and overrides got there (the
    /// resolved TOML is compared: the library's own record of which sections a file gave is
    /// not a value).
    fn eq(&self, other: &Self) -> bool {
        self.inner.to_toml() == other.inner.to_toml()
    }
}

/// The built-in text, or the file's, with its origin for messages: the library's rule
/// ([`ScenarioText::read`]: a folder named like a built-in, such as the CLI's output folder,
/// does not hide it).
fn read_source(source: &str) -> Result<(String, String), ScenarioError> {
    ScenarioText::read(source).map(|s| (s.origin, s.text))
}

/// The text the library itself reads for `source`.
fn library_text(source: &str) -> Option<String> {
    ScenarioText::read(source).ok().map(|s| s.text)
}

/// The error with the override that set its key as its origin: the library validates the
/// merged scenario and names the base file, but the user gave the value in an override (the
/// last one that set the key, as that is the value that was checked).
fn blame_override(e: ScenarioError, sets: &[String]) -> ScenarioError {
    let flag_for = |key: &str| {
        sets.iter()
            .rev()
            .find(|f| f.split_once('=').is_some_and(|(k, _)| k.trim() == key))
            .cloned()
    };
    match e {
        ScenarioError::Range {
            origin,
            key,
            value,
            allowed,
        } if !origin.starts_with("--set ") => match flag_for(&key) {
            Some(flag) => ScenarioError::Range {
                origin: format!("--set {flag}"),
                key,
                value,
                allowed,
            },
            None => ScenarioError::Range {
                origin,
                key,
                value,
                allowed,
            },
        },
        ScenarioError::Key {
            origin,
            key,
            message,
        } if !origin.starts_with("--set ") => match flag_for(&key) {
            Some(flag) => ScenarioError::Key {
                origin: format!("--set {flag}"),
                key,
                message,
            },
            None => ScenarioError::Key {
                origin,
                key,
                message,
            },
        },
        other => other,
    }
}

impl PyScenario {
    fn build(
        py: Python<'_>,
        source: Option<String>,
        origin: String,
        text: String,
        sets: Vec<String>,
    ) -> PyResult<PyScenario> {
        let inner = Scenario::from_toml(&origin, &text, &sets)
            .map_err(|e| scenario_error(py, &blame_override(e, &sets)))?;
        Ok(PyScenario {
            source,
            origin,
            text,
            sets,
            inner,
        })
    }

    /// The resolved scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.inner
    }

    /// The overrides applied to the base text, in order (`KEY=VALUE`).
    pub fn sets(&self) -> &[String] {
        &self.sets
    }

    /// The base as a source the library can load by itself (a built-in name or a path):
    /// the name or path it came from while that still gives the same text; otherwise (text, or
    /// a file absent or changed on this machine, as on a Dask worker) a file holding the text,
    /// in the temporary folder, named by a hash of the text.
    pub fn loadable_source(&self) -> std::io::Result<String> {
        if let Some(source) = &self.source {
            if library_text(source).as_deref() == Some(self.text.as_str()) {
                return Ok(source.clone());
            }
        }
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        self.text.hash(&mut h);
        let dir = std::env::temp_dir().join("flpec-py-scenarios");
        std::fs::create_dir_all(&dir)?;
        let stem: String = self
            .inner
            .name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let path = dir.join(format!("{stem}-{:016x}.toml", h.finish()));
        if std::fs::read_to_string(&path).ok().as_deref() != Some(self.text.as_str()) {
            // Written aside and renamed, so that a process reading it never sees half of it.
            let partial = path.with_extension(format!("{}.partial", std::process::id()));
            std::fs::write(&partial, &self.text)?;
            std::fs::rename(&partial, &path)?;
        }
        Ok(path.to_string_lossy().into_owned())
    }

    /// The pickled form: `(origin, text, overrides, source)`.
    pub fn parts(&self) -> (String, String, Vec<String>, Option<String>) {
        (
            self.origin.clone(),
            self.text.clone(),
            self.sets.clone(),
            self.source.clone(),
        )
    }

    /// The same base with `more` overrides after this one's.
    pub fn with_flags(&self, py: Python<'_>, more: Vec<String>) -> PyResult<PyScenario> {
        if more.is_empty() {
            return Ok(self.clone());
        }
        let mut sets = self.sets.clone();
        sets.extend(more);
        PyScenario::build(
            py,
            self.source.clone(),
            self.origin.clone(),
            self.text.clone(),
            sets,
        )
    }

    /// A scenario from what Python passed: a `Scenario`, a built-in name or a path (`str` or
    /// `os.PathLike`), with `overrides` applied.
    pub fn resolve(
        py: Python<'_>,
        source: &Bound<'_, PyAny>,
        overrides: Option<&Bound<'_, PyDict>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyScenario> {
        let mut flags = values::override_flags(overrides)?;
        flags.extend(values::override_flags(kwargs)?);
        if let Ok(s) = source.extract::<PyRef<'_, PyScenario>>() {
            return s.with_flags(py, flags);
        }
        let path: String = match source.extract::<String>() {
            Ok(s) => s,
            Err(_) => py
                .import("os")?
                .call_method1("fspath", (source,))?
                .extract()?,
        };
        let (origin, text) = read_source(&path).map_err(|e| scenario_error(py, &e))?;
        PyScenario::build(py, Some(path), origin, text, flags)
    }

    /// The value at dotted `key`, if the scenario has it.
    fn lookup(&self, key: &str) -> Option<toml::Value> {
        let mut value = toml::Value::Table(self.table());
        for part in key.split('.') {
            value = value.as_table_mut()?.remove(part)?;
        }
        Some(value)
    }

    fn table(&self) -> toml::Table {
        // Serialising plain settings structs to a TOML table cannot fail (no maps with
        // non-string keys, no values TOML lacks); an empty table would only hide keys.
        toml::Table::try_from(&self.inner).unwrap_or_default()
    }
}

#[pymethods]
impl PyScenario {
    /// Load a built-in scenario by name, or a scenario file, and apply `overrides` (a dict of
    /// dotted keys), then the keywords (`__` for `.`).
    #[staticmethod]
    #[pyo3(signature = (source, overrides = None, /, **kwargs))]
    fn load(
        py: Python<'_>,
        source: &Bound<'_, PyAny>,
        overrides: Option<&Bound<'_, PyDict>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyScenario> {
        PyScenario::resolve(py, source, overrides, kwargs)
    }

    /// Parse scenario text (`origin` names it in error messages) and apply `overrides`.
    #[staticmethod]
    #[pyo3(signature = (text, /, origin = "<string>", **overrides))]
    fn from_toml(
        py: Python<'_>,
        text: &str,
        origin: &str,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyScenario> {
        let flags = values::override_flags(overrides)?;
        PyScenario::build(py, None, origin.to_string(), text.to_string(), flags)
    }

    /// Rebuild from `(origin, text, overrides)` (what pickling stores).
    #[staticmethod]
    #[pyo3(signature = (origin, text, sets, source = None))]
    fn _from_parts(
        py: Python<'_>,
        origin: String,
        text: String,
        sets: Vec<String>,
        source: Option<String>,
    ) -> PyResult<PyScenario> {
        PyScenario::build(py, source, origin, text, sets)
    }

    /// A new scenario: this one with more overrides (dotted keys; `__` stands for `.`).
    #[pyo3(signature = (overrides = None, /, **kwargs))]
    fn with_(
        &self,
        py: Python<'_>,
        overrides: Option<&Bound<'_, PyDict>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyScenario> {
        let mut flags = values::override_flags(overrides)?;
        flags.extend(values::override_flags(kwargs)?);
        self.with_flags(py, flags)
    }

    /// The value at dotted `key` (`"piston.mass_kg"`; a section gives a dict), or `default`
    /// where the scenario has no such key (optional settings that are unset are absent).
    #[pyo3(signature = (key, default = None))]
    fn get<'py>(
        &self,
        py: Python<'py>,
        key: &str,
        default: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        match self.lookup(key) {
            Some(v) => values::to_python(py, &v),
            None => Ok(default.unwrap_or_else(|| py.None().into_bound(py))),
        }
    }

    /// `scenario["piston.mass_kg"]`: as [`get`](Self::get), but a missing key raises
    /// `KeyError`.
    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        match self.lookup(key) {
            Some(v) => values::to_python(py, &v),
            None => Err(PyKeyError::new_err(key.to_string())),
        }
    }

    /// `"piston.mass_kg" in scenario`.
    fn __contains__(&self, key: &str) -> bool {
        self.lookup(key).is_some()
    }

    /// Every value, as nested dicts (sections as dicts).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        values::to_python(py, &toml::Value::Table(self.table()))
    }

    /// The fully resolved scenario as TOML (a valid scenario file: `flpec run FILE`).
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    /// Write [`to_toml`](Self::to_toml) to `path`.
    fn save(&self, py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<()> {
        let path: String = py
            .import("os")?
            .call_method1("fspath", (path,))?
            .extract()?;
        std::fs::write(&path, self.inner.to_toml())
            .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{path}: {e}")))
    }

    /// Scenario name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// What it simulates: `"injection"`, `"open-combustion"` or `"closed-loop"`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind.as_str()
    }

    /// One line on what it shows.
    #[getter]
    fn description(&self) -> String {
        self.inner.description.clone()
    }

    /// Where the base text came from (`built-in scenario NAME`, a path, or `<string>`).
    #[getter]
    fn origin(&self) -> String {
        self.origin.clone()
    }

    /// The overrides applied to the base, in order, as `KEY=VALUE` (the CLI's `--set`).
    #[getter]
    fn overrides<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, &self.sets)
    }

    /// End time \[s\].
    #[getter]
    fn t_end_s(&self) -> f64 {
        self.inner.simulation.t_end_s
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let s = slf.get();
        let restore = py.get_type::<PyScenario>().getattr("_from_parts")?;
        PyTuple::new(py, [restore, s.parts().into_pyobject(py)?.into_any()])
    }

    fn __repr__(&self) -> String {
        let mut r = format!(
            "<flpec.Scenario {:?} ({})",
            self.inner.name,
            self.inner.kind.as_str()
        );
        if !self.sets.is_empty() {
            r.push_str(&format!(" with {}", self.sets.join(", ")));
        }
        r.push('>');
        r
    }
}

/// The built-in scenarios' names.
#[pyfunction]
pub fn built_in_scenarios() -> Vec<&'static str> {
    BUILT_IN.iter().map(|(n, _)| *n).collect()
}
