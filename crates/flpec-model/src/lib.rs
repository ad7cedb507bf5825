//! flpec-model: the lumped-parameter plant of the free liquid-piston engine compressor.
//!
//! The parts of the paper's section 2, each a small struct of pure functions over its
//! parameters, and the assembled [`engine::Engine`] that implements the integrator's
//! [`flpec_ode::System`] for each configuration the scenarios need. Everything is SI; pressures
//! are absolute; equation numbers `(n)` are the paper's, sections are those of the
//! repository's `docs/MODEL.md` (cited as `MODEL.md N` throughout).
//!
//! | module | parts | paper |
//! |---|---|---|
//! | [`gas`] | ideal gas, control volume | (1)-(6) |
//! | [`flow`] | orifice law, check valve | (7)-(10) |
//! | [`combustion`] | heat release | (11)-(18) |
//! | [`mechanics`] | combustion valve, exhaust valve, liquid piston, end stops | (19)-(23) |
//! | [`engine`] | assembly, state layout, modes, inputs, sensors, balances | figure 2 |
//! | [`params`] | every parameter, defaults, validation | MODEL.md 10 |
//! | [`scalar`] | the number type the laws are written over; dual numbers for derivatives | - |
//!
//! The model knows nothing of the controller, and nothing of the integrator beyond its trait.
//!
//! ## The plant's keys have one owner: this crate
//!
//! Each plant key's unit, words and allowed range live once, in [`params::PLANT_KEYS`] and
//! [`params::LOAD_KEYS`]; [`params::PlantParams::validate`] checks against them, and the
//! scenario layer, the FMU's declared ranges and every message ask [`params::plant_key`].
//! A new plant section goes in one place, `params/mod.rs`: its struct beside the others, one
//! line in the `plant_sections!` list (which writes [`PlantParams`], its section names and
//! the by-name (de)serialisation a scenario file is read and written with), and its keys'
//! rows in `params/keys.rs` (a test refuses a numeric field without a row). Nothing in
//! `flpec-sim` lists the sections: a scenario file, its validation, `flpec params` and the
//! FMU's parameter list follow.
#![warn(missing_docs)]

pub mod combustion;
pub mod engine;
pub mod flow;
pub mod gas;
pub mod mechanics;
pub mod params;
pub mod plant;
pub mod scalar;
#[cfg(test)]
mod test_support;

pub use engine::{Configuration, Engine, Inputs, Part, Spark, Transition};
pub use params::PlantParams;
pub use plant::{Actuators, Plant, PlantError, PlantEvent};

/// Errors of the plant.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum ModelError {
    /// A parameter is outside its allowed range.
    #[error("{key} = {value}: allowed {allowed}")]
    InvalidParameter {
        /// Dotted key, e.g. `piston.min_volume_m3`.
        key: String,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        allowed: String,
    },
}
