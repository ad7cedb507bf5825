//! flpec-sim: the run and its records. Scenarios (TOML), the run loop, sensors and noise, the
//! summary, and the recorders that write `trace.csv`, `events.csv` and `summary.json` or keep
//! the trace in memory ([`record::Columns`]).
//!
//! Dependencies point one way: the CLI, the studies, the fits, the reports and the figures
//! (`flpec-plot`) use this crate; this crate uses the plant (`flpec-model`, which uses the
//! integrator `flpec-ode`) and the controller (`flpec-control`), which cannot name each other.
//! It draws no figures and builds without a plotting library: [`output::run_to_dir`] takes the
//! figures as an [`output::Figures`] (`flpec_plot::RunFigures`), handed in by the layer that
//! depends on both (the CLI's `run` and `serve`, the Python package).
//!
//! # One parameter's road
//!
//! How a parameter travels from where a person gives it (a scenario file, `--set`, a study's
//! `[[vary]]`, a fit's `--param`, a Python keyword, an FMU's start value) to the plant's
//! right-hand side, as typed values only, file and function per step: the walk of
//! `injector.cd_area_m2` on [`scenario::ScenarioBase`].
//!
//! # Which module may import which
//!
//! From the bottom up; a module imports only from the rows above it (and `flpec-model`,
//! `flpec-control`, `flpec-link`), so no import runs in a circle:
//!
//! | module | may import |
//! |---|---|
//! | `summary`'s data (`summary/mod.rs`; `summary/hil.rs`, the `hil` block; `summary/supply.rs`) | nothing of this crate |
//! | `scenario` | `sensors::filtered_noise_std_pa` (a pure function of two numbers) |
//! | `sensors` | `scenario`'s settings |
//! | `run::error` ([`SimError`]), `run::delay` ([`run::ActuationDelay`]) | `scenario` |
//! | `run::events` (the typed stream: [`RunEvent`], [`Observer`]) | `summary`'s data |
//! | `summary::builder` (the observer that fills the summary) | `run::events`, `scenario` |
//! | `run` (the loop: [`run()`], [`run::Stepper`], [`run::controller_for`]) | `run::events`, `summary`, `scenario`, `sensors` |
//! | `record` (the recorders) | `run::events`, `summary` |
//! | `batch`, `replay` | `run`, `record`, `scenario`, `summary` |
//! | `output` (a run's folder) | `record`, `run`, `scenario`, `summary` |
//! | `hil` (plant and controller over UDP) | `output`, `run`, `scenario`, `summary` |
//!
//! Nothing imports `hil`, `output`, `batch` or `replay`: the HIL plant's actuation delay is the
//! run loop's ([`run::ActuationDelay`]) and its summary block the summary's
//! ([`summary::HilSummary`]); `hil` re-exports both under its own name.
//!
//! [`text`] (how numbers and messages are written) and [`sampling`] (the Latin hypercube) are
//! leaves that import nothing of this crate: the scenario checks, the trace and stream writers,
//! `flpec-study` and `flpec-fit` write numbers and one-line messages through the first, and
//! the studies' designs and the fits' starts are drawn by the second.
#![warn(missing_docs)]

pub mod batch;
pub mod hil;
pub mod lock;
pub mod output;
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
