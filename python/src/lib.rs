//! `flpec._core`: the Rust half of the `flpec` Python package, thin over `flpec-sim`.
//!
//! Everything a user calls is re-exported, typed and documented, by the pure-Python package
//! `flpec` (`python/flpec/`); this module holds what must be Rust:
//!
//! - [`scenario`]: [`scenario::PyScenario`], a resolved scenario with the text and overrides it
//!   came from (so it pickles to Dask workers and re-applies overrides exactly as `--set` does);
//! - [`run`]: one simulation with the GIL released, recorded into columns that numpy views
//!   without a copy, and the adapter that puts a Python controller object in the loop;
//! - [`plant`]: the plant stepper with the scenario's sensors and faults;
//! - [`study`]: design studies of `flpec-study`, whole or by batches of runs (Dask tasks);
//! - [`errors`]: Rust errors and panics as the package's exceptions (nothing unwinds into the
//!   interpreter);
//! - [`values`]: Python values as TOML values and back.

pub mod errors;
pub mod plant;
pub mod run;
pub mod scenario;
pub mod study;
pub mod values;

use pyo3::prelude::*;

/// The extension module `flpec._core`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<run::Column>()?;
    m.add_class::<plant::PyPlant>()?;
    m.add_class::<study::PyStudy>()?;
    m.add_function(wrap_pyfunction!(scenario::built_in_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(run::run_to_dir, m)?)?;
    m.add_function(wrap_pyfunction!(study::sobol_indices, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
