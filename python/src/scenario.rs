//! `flpec.Scenario`: a validated scenario, with the base and the typed overrides it was resolved
//! from.
//!
//! Keeping the base ([`ScenarioBase`]) and the [`Override`]s (not only the resolved values)
//! means an override is applied exactly as the CLI's `--set` is, on the base file
//! ([`ScenarioBase::at`]), and a scenario pickles as its text and `(key, value)` overrides, so
//! it can be sent to a Dask worker that has no access to the file.

use flpec_sim::scenario::{Override, ScenarioBase, BUILT_IN};
use flpec_sim::Scenario;
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};

use crate::errors::scenario_error;
use crate::values;

/// A validated scenario (see the module docs).
#[pyclass(name = "Scenario", module = "flpec", frozen, eq, skip_from_py_object)]
#[derive(Clone, Debug)]
pub struct PyScenario {
    /// The name or path it was loaded from (`None` for text).
    source: Option<String>,
    base: ScenarioBase,
    sets: Vec<Override>,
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

/// The text the library itself reads for `source` ([`ScenarioBase::read`]: a folder named
/// like a built-in, such as the CLI's output folder, does not hide it).
fn library_text(source: &str) -> Option<String> {
    ScenarioBase::read(source)
        .ok()
        .map(|b| b.text().to_string())
}

impl PyScenario {
    fn build(
        py: Python<'_>,
        source: Option<String>,
        base: ScenarioBase,
        sets: Vec<Override>,
    ) -> PyResult<PyScenario> {
        let inner = base.at(&sets).map_err(|e| scenario_error(py, &e))?;
        Ok(PyScenario {
            source,
            base,
            sets,
            inner,
        })
    }

    /// The resolved scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.inner
    }

    /// The overrides applied to the base, in order.
    pub fn sets(&self) -> &[Override] {
        &self.sets
    }

    /// The base as a source the library can load by itself (a built-in name or a path):
    /// the name or path it came from while that still gives the same text; otherwise (text, or
    /// a file absent or changed on this machine, as on a Dask worker) a file holding the text,
    /// in the temporary folder, named by a hash of the text.
    pub fn loadable_source(&self) -> std::io::Result<String> {
        if let Some(source) = &self.source {
            if library_text(source).as_deref() == Some(self.base.text()) {
                return Ok(source.clone());
            }
        }
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        self.base.text().hash(&mut h);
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
        if std::fs::read_to_string(&path).ok().as_deref() != Some(self.base.text()) {
            // Written aside and renamed, so that a process reading it never sees half of it.
            let partial = path.with_extension(format!("{}.partial", std::process::id()));
            std::fs::write(&partial, self.base.text())?;
            std::fs::rename(&partial, &path)?;
        }
        Ok(path.to_string_lossy().into_owned())
    }

    /// The pickled form: `(origin, text, overrides, source)`, each override a `(key, value)`
    /// pair of Python values.
    pub fn parts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let sets = PyList::empty(py);
        for o in &self.sets {
            sets.append((o.key.as_str(), values::to_python(py, &o.value)?))?;
        }
        (
            self.base.origin(),
            self.base.text(),
            sets,
            self.source.clone(),
        )
            .into_pyobject(py)
    }

    /// The same base with `more` overrides after this one's.
    pub fn with_overrides(&self, py: Python<'_>, more: Vec<Override>) -> PyResult<PyScenario> {
        if more.is_empty() {
            return Ok(self.clone());
        }
        let mut sets = self.sets.clone();
        sets.extend(more);
        PyScenario::build(py, self.source.clone(), self.base.clone(), sets)
    }

    /// A scenario from what Python passed: a `Scenario`, a built-in name or a path (`str` or
    /// `os.PathLike`), with `overrides` applied.
    pub fn resolve(
        py: Python<'_>,
        source: &Bound<'_, PyAny>,
        overrides: Option<&Bound<'_, PyDict>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyScenario> {
        let mut sets = values::overrides_of(overrides)?;
        sets.extend(values::overrides_of(kwargs)?);
        if let Ok(s) = source.extract::<PyRef<'_, PyScenario>>() {
            return s.with_overrides(py, sets);
        }
        let path: String = match source.extract::<String>() {
            Ok(s) => s,
            Err(_) => py
                .import("os")?
                .call_method1("fspath", (source,))?
                .extract()?,
        };
        let base = ScenarioBase::read(&path).map_err(|e| scenario_error(py, &e))?;
        PyScenario::build(py, Some(path), base, sets)
    }

    /// The value at dotted `key`, if the scenario has it ([`Scenario::get`]).
    fn lookup(&self, key: &str) -> Option<toml::Value> {
        self.inner.get(key)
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
        let sets = values::overrides_of(overrides)?;
        let base = ScenarioBase::from_toml(origin, text).map_err(|e| scenario_error(py, &e))?;
        PyScenario::build(py, None, base, sets)
    }

    /// Rebuild from `(origin, text, overrides)` (what pickling stores). Each override is a
    /// `(key, value)` pair, or a `"KEY=VALUE"` string read as the CLI reads `--set` (what
    /// `python -m flpec run --set` passes).
    #[staticmethod]
    #[pyo3(signature = (origin, text, sets, source = None))]
    fn _from_parts(
        py: Python<'_>,
        origin: String,
        text: String,
        sets: Vec<Bound<'_, PyAny>>,
        source: Option<String>,
    ) -> PyResult<PyScenario> {
        let base = ScenarioBase::from_toml(&origin, &text).map_err(|e| scenario_error(py, &e))?;
        let sets = sets
            .iter()
            .map(|item| {
                if item.is_instance_of::<PyString>() {
                    let flag: String = item.extract()?;
                    Override::parse(&flag).map_err(|e| scenario_error(py, &e))
                } else {
                    let (key, value): (String, Bound<'_, PyAny>) = item.extract()?;
                    let value = values::to_toml(&key, &value)?;
                    Ok(Override::new(key, value))
                }
            })
            .collect::<PyResult<Vec<_>>>()?;
        PyScenario::build(py, source, base, sets)
    }

    /// A new scenario: this one with more overrides (dotted keys; `__` stands for `.`).
    #[pyo3(signature = (overrides = None, /, **kwargs))]
    fn with_(
        &self,
        py: Python<'_>,
        overrides: Option<&Bound<'_, PyDict>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyScenario> {
        let mut sets = values::overrides_of(overrides)?;
        sets.extend(values::overrides_of(kwargs)?);
        self.with_overrides(py, sets)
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
        values::to_python(py, &toml::Value::Table(self.inner.to_table()))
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
        self.base.origin().to_string()
    }

    /// The overrides applied to the base, in order, as `KEY=VALUE` (the CLI's `--set`
    /// spelling, for reading; the values themselves stay typed).
    #[getter]
    fn overrides<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.sets.iter().map(Override::to_string))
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
        PyTuple::new(py, [restore, s.parts(py)?.into_any()])
    }

    fn __repr__(&self) -> String {
        let mut r = format!(
            "<flpec.Scenario {:?} ({})",
            self.inner.name,
            self.inner.kind.as_str()
        );
        if !self.sets.is_empty() {
            let sets: Vec<String> = self.sets.iter().map(Override::to_string).collect();
            r.push_str(&format!(" with {}", sets.join(", ")));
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
