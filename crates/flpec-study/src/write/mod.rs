//! The writing layer: a study's files, above the modules that compute them.
//!
//! - [`sweep`]: [`sweep_into`] runs a sweep into a study folder: it reads back the rows of an
//!   interrupted run (`--resume`), appends each new row to `results.csv` as it finishes (an
//!   observer of [`crate::run::sweep_from`]), then rewrites the table in run-index order,
//!   draws the plots and writes `study.json`;
//! - [`optimize`]: [`write_outputs`] writes an optimisation's `history.csv`,
//!   `optimize.json`, `best.toml` and convergence plot;
//! - [`output`]: the formats of `results.csv` and `study.json` (and reading the rows back);
//! - [`plots`]: the figures.
//!
//! Imports run one way: this layer takes the study, the results and the computing functions
//! from below ([`crate::result`], [`crate::run`], [`crate::optimize`](mod@crate::optimize), [`crate::setup`],
//! [`crate::stats`]); nothing below imports it. Within it, `sweep` and `optimize` take
//! `output` and `plots`, which take neither.

pub mod optimize;
pub mod output;
pub mod plots;
pub mod sweep;

pub use optimize::write_outputs;
pub use sweep::{sweep_into, Folder, WrittenSweep};
