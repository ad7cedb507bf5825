//! flpec-sim: the only crate that sees everything. Scenarios (TOML), the run loop, sensors
//! and noise, and the recorders that write `trace.csv`, `events.csv`, `summary.json` and the
//! plots.
//!
//! Dependencies point one way: the CLI uses this crate; this crate uses the plant
//! (`flpec-model`, which uses the integrator `flpec-ode`) and the controller
//! (`flpec-control`), which cannot name each other.
//!
//! [`text`] (how numbers and messages are written) and [`sampling`] (the Latin hypercube) are
//! leaves that import nothing of this crate: the scenario checks, the trace and stream writers,
//! `flpec-study` and `flpec-fit` write numbers and one-line messages through the first, and
//! the studies' designs and the fits' starts are drawn by the second.
#![warn(missing_docs)]

pub mod batch;
pub mod hil;
pub mod output;
pub mod plots;
pub mod record;
pub mod replay;
pub mod run;
pub mod sampling;
pub mod scenario;
pub mod sensors;
pub mod summary;
pub mod text;

pub use run::{run, run_with, run_with_options, Observer, RunEvent, RunOptions, SimError};
pub use scenario::{Kind, Scenario, ScenarioError};
pub use summary::Summary;
