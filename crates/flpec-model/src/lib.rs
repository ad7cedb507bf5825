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
