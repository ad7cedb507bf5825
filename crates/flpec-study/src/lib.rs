//! flpec-study: design studies over scenarios.
//!
//! A study varies scenario keys (`piston.mass_kg`, `supply.pressure_pa`, ...) over ranges or
//! distributions, runs one simulation per design point in parallel, and tabulates the metrics
//! of each run's [`flpec_sim::Summary`]:
//!
//! - [`sweep`]: a design (full grid, Latin hypercube, scrambled Sobol with the Saltelli scheme
//!   when sensitivity indices are asked for, Monte Carlo over normal, uniform and log-normal
//!   distributions) run in parallel with per-run seeds, so the results do not depend on the
//!   number of threads. [`sweep_into`] writes `results.csv`, `study.json` and `plots/`.
//! - [`optimize()`]: maximise or minimise one metric within bounds, subject to constraints on
//!   others, with argmin's Nelder-Mead from several starts run in parallel.
//!
//! Both are generic over a [`Model`]: the engine ([`EngineModel`], one scenario run per point)
//! or any function of the varied values (the tests use Ishigami and Rosenbrock).
//!
//! # Layers: studies compute, a layer above writes
//!
//! Each module may import only the modules on the lines below its own:
//!
//! | layer | modules | what |
//! |---|---|---|
//! | writing | [`write`](mod@write) (`sweep`, `optimize`, `output`, `plots`) | the study folder's files and figures |
//! | computing | [`run`], [`optimize`](mod@optimize) | the loops: points in parallel, Nelder-Mead starts; observers see each row or evaluation |
//! | | [`engine`] | the engine as a [`Model`] |
//! | | [`stats`], [`sensitivity`] | statistics and Sobol indices of the rows |
//! | study | [`setup`] | the study as written (file and flag grammars) and resolved |
//! | | [`design`], [`constraint`], [`metrics`] | where the runs go, constraints, the engine's metrics |
//! | leaf | [`model`], [`result`], `error` | what is evaluated and what comes out: plain data; [`StudyError`] |
//!
//! [`result`] and `error` import nothing of the crate, and [`model`] only re-exports
//! [`Status`]; no module imports this crate root, which only re-exports. So the computing modules never write a file (a caller who wants rows on disk as they
//! finish passes a [`run::SweepObserver`], as [`write::sweep`] does), and the writers read
//! results without the computing modules knowing them.
//!
//! ```
//! use flpec_study::{Model, Point, Evaluation, Study, sweep, RunOptions};
//! // A linear model y = 2 a + b, swept on a 3 x 3 grid without files.
//! struct Linear(Vec<String>);
//! impl Model for Linear {
//!     fn metrics(&self) -> &[String] { &self.0 }
//!     fn evaluate(&self, p: &Point) -> Evaluation {
//!         Evaluation::ok(vec![Some(2.0 * p.values[0] + p.values[1])])
//!     }
//! }
//! let study = Study::from_flags("none", &[], &["a=0:1".into(), "b=0:1".into()], "grid:3", 1)
//!     .unwrap();
//! let model = Linear(vec!["y".into()]);
//! let result = sweep(&study, &model, &RunOptions::default()).unwrap();
//! assert_eq!(result.rows.len(), 9);
//! assert_eq!(result.rows[8].metrics[0], Some(3.0));
//! ```
#![warn(missing_docs)]

pub mod constraint;
pub mod design;
pub mod engine;
mod error;
pub mod metrics;
pub mod model;
pub mod optimize;
pub mod result;
pub mod run;
pub mod sensitivity;
pub mod setup;
pub mod stats;
pub mod write;

pub use constraint::Constraint;
pub use design::Design;
pub use engine::{run_scenario, EngineModel};
pub use error::StudyError;
pub use model::{Evaluation, Model, Point, Status};
pub use optimize::{optimize, OptimizeObserver, OptimizeOptions, OptimizeSpec, Sense};
pub use result::{
    Evaluated, MetricIndices, MetricStats, OptimizeResult, Progress, Row, SweepResult,
};
pub use run::{sweep, sweep_from, RunOptions, SweepObserver};
pub use setup::{Distribution, Overrides, Study, Variable};
pub use write::{sweep_into, Folder, WrittenSweep};
