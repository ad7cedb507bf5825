//! Python values as TOML values (for typed overrides) and TOML values as Python values (for
//! `Scenario.get` and `Scenario.to_dict`).

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use pyo3::IntoPyObjectExt;

use flpec_sim::scenario::Override;

/// A Python override value as TOML: `bool`, `int`, `float`, `str`, and lists or tuples of them;
/// a numpy scalar or 0-d array as the Python scalar it holds (`.item()`), and a numpy array of
/// one or more dimensions as a list (`.tolist()`), never as a number: `np.array([0.6])` for a
/// number is refused by the scenario as a list where a number is wanted.
pub fn to_toml(key: &str, obj: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if obj.hasattr("ndim")? && obj.hasattr("tolist")? && obj.hasattr("item")? {
        let ndim: usize = obj.getattr("ndim")?.extract()?;
        let plain = if ndim == 0 {
            obj.call_method0("item")?
        } else {
            obj.call_method0("tolist")?
        };
        return to_toml(key, &plain);
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(obj.extract()?));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let items = obj
            .try_iter()?
            .map(|item| to_toml(key, &item?))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(toml::Value::Array(items));
    }
    if obj.is_instance_of::<PyInt>()
        || (!obj.is_instance_of::<PyFloat>() && obj.hasattr("__index__")?)
    {
        return match obj.extract::<i64>() {
            Ok(v) => Ok(toml::Value::Integer(v)),
            Err(_) => Err(PyTypeError::new_err(format!(
                "override {key}: {obj} does not fit a 64-bit integer"
            ))),
        };
    }
    if let Ok(v) = obj.extract::<f64>() {
        return Ok(toml::Value::Float(v));
    }
    Err(PyTypeError::new_err(format!(
        "override {key}: cannot use a {} as a scenario value (bool, int, float, str or a list of them)",
        obj.get_type().name()?
    )))
}

/// The override for a Python keyword argument or dict item: its value typed by [`to_toml`],
/// never through text. `__` in the key stands for `.`, so `piston__mass_kg=0.6` is
/// `piston.mass_kg = 0.6`.
pub fn override_of(key: &str, obj: &Bound<'_, PyAny>) -> PyResult<Override> {
    let key = key.replace("__", ".");
    let value = to_toml(&key, obj)?;
    Ok(Override::new(key, value))
}

/// The overrides of a dict, in its order.
pub fn overrides_of(overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<Override>> {
    let mut out = Vec::new();
    if let Some(d) = overrides {
        for (k, v) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err(format!("override keys are strings, not {k}")))?;
            out.push(override_of(&key, &v)?);
        }
    }
    Ok(out)
}

/// A TOML value as a Python object (tables as dicts).
pub fn to_python<'py>(py: Python<'py>, value: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    match value {
        toml::Value::String(s) => s.into_bound_py_any(py),
        toml::Value::Integer(i) => i.into_bound_py_any(py),
        toml::Value::Float(f) => f.into_bound_py_any(py),
        toml::Value::Boolean(b) => b.into_bound_py_any(py),
        toml::Value::Datetime(d) => d.to_string().into_bound_py_any(py),
        toml::Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(to_python(py, item)?)?;
            }
            Ok(list.into_any())
        }
        toml::Value::Table(table) => {
            let dict = PyDict::new(py);
            for (k, v) in table {
                dict.set_item(k, to_python(py, v)?)?;
            }
            Ok(dict.into_any())
        }
    }
}
