//! flpec as a co-simulation FMU (FMI 2.0 and FMI 3.0): one shared library that exports both
//! versions' functions, and the [`model`] table and [`describe`] writer that `flpec fmu` uses
//! to write the `modelDescription.xml` the library serves.
//!
//! - **Closed loop** (default): the plant, its sensors and the scenario's controller inside,
//!   stepped by flpec's own integrator in `doStep`; the sample clock is inside, so any
//!   communication step gives the run's commands at the sensors' sample instants.
//! - **Plant only**: the commands `injector_open`, `exhaust_open`, `spark` are Boolean
//!   inputs held from the instant they are set (a spark's rising edge ignites there).
//!
//! Outputs are the trace's columns under the trace's names, plus `pumped_mass_kg` and
//! `fuel_energy_j`; parameters are every numeric key of the scenario under its dotted name
//! (except `simulation.t_end_s`: the importer's stop time is the end time). The binary reads
//! the resolved scenario from `resources/scenario.toml`; the modelDescription's GUID /
//! instantiation token is a hash of that file and the mode, checked at instantiation.
//!
//! **Why hand-written, without bindgen or the `rust-fmi` crates**: the FMI 2.0 C API is
//! about 35 functions of plain C types, and FMI 3.0's co-simulation subset the same again;
//! written out here with the standard's signatures (`fmi2FunctionTypes.h`,
//! `fmi3FunctionTypes.h`) they cost no dependency. Bindgen needs `libclang` on every build
//! machine, and the `rust-fmi` project's `fmi-export`/`cargo-fmi` build FMI 3.0 only and pull
//! in about 120 crates, while FMI 2.0 is the version every importer reads.
//!
//! **The load as an input**: with a finite reservoir, both modes take `load_mdot_kg_per_s`
//! (Real, continuous, start 0, kg/s): a flow the importer's model of the robot draws from the
//! reservoir, added to the scenario's `[[loads]]`, held from the instant it is set over the
//! communication step (a new value restarts the integrator there, as a command does; the same
//! value again changes nothing), delivered as a profile load's demand is through a regulator
//! to the atmosphere, and counted in the mass balance with the loads. A negative or non-finite
//! value is an error naming the variable.
//!
//! **FMU state**: `canGetAndSetFMUstate = true` (FMI 3.0: `canGetAndSetFMUState`). A state is
//! a copy of the instance whole: its values, its phase and the stepper (plant state, the
//! integrator with its step size, dense output and workspace, the sensors' noise generators,
//! the controller), so that setting it back and stepping again gives the first step's outputs
//! bit for bit. Copying costs a few kilobytes and no solve. Serialisation is not provided
//! (`canSerializeFMUstate = false`).
//!
//! Every exported function catches panics and answers a null instance, an unknown value
//! reference, a value of the wrong type, a parameter out of its range (checked as a scenario
//! file's values are, at `exitInitializationMode`), a step the plant cannot take and a call in
//! the wrong state with `fmi2Error` / `fmi3Error` and a logged message naming the variable.

#![allow(clippy::missing_safety_doc)]

pub mod describe;
pub mod fmi2;
pub mod fmi3;
pub mod instance;
pub mod model;

pub use describe::{model_description, token, MODEL_IDENTIFIER};
pub use model::{Fmi, Model};

/// The directory a `file:` URI names (`file:///a/b`, `file:/a/b`, `file://localhost/a/b`),
/// percent-escapes decoded. `None` for another scheme.
pub fn uri_to_path(uri: &str) -> Option<std::path::PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    let rest = if let Some(r) = rest.strip_prefix("//") {
        // an authority: empty or localhost
        let slash = r.find('/')?;
        let (host, path) = r.split_at(slash);
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return None;
        }
        path
    } else {
        rest
    };
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    let mut path = String::from_utf8(out).ok()?;
    // Windows: file:///C:/dir
    if path.len() > 2 && path.as_bytes()[0] == b'/' && path.as_bytes()[2] == b':' {
        path.remove(0);
    }
    Some(std::path::PathBuf::from(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_become_paths() {
        assert_eq!(
            uri_to_path("file:///tmp/a%20b/resources/"),
            Some("/tmp/a b/resources/".into())
        );
        assert_eq!(uri_to_path("file:/tmp/x"), Some("/tmp/x".into()));
        assert_eq!(uri_to_path("file://localhost/tmp/x"), Some("/tmp/x".into()));
        assert_eq!(uri_to_path("http://host/x"), None);
        assert_eq!(uri_to_path("file://elsewhere/x"), None);
        assert_eq!(uri_to_path("file:///tmp/%zz"), None);
    }
}
