//! A resolved study ([`Study`]) and the checks that need no scenario; where each run's
//! sensor seed comes from ([`SensorSeed`]).

use serde::Serialize;

use super::variable::Variable;
use crate::constraint::Constraint;
use crate::design::Design;
use crate::error::StudyError;

/// Where the sensor-noise seed of each run comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SensorSeed {
    /// Every run keeps the scenario's `sensors.seed`: designs are compared under the same
    /// noise (common random numbers). The default of grid, LHS and Sobol designs.
    Common,
    /// Each run's `sensors.seed` is derived from the study seed and the run index. The default
    /// of Monte Carlo designs.
    PerRun,
}

impl SensorSeed {
    /// The policy a design implies unless the study says otherwise: per-run seeds for Monte
    /// Carlo (an uncertainty study), the scenario's for the others.
    pub fn default_for(design: &Design) -> SensorSeed {
        match design {
            Design::MonteCarlo { .. } => SensorSeed::PerRun,
            _ => SensorSeed::Common,
        }
    }
}

/// A resolved study.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Study {
    /// The base scenario: a built-in name or a path.
    pub scenario: String,
    /// Overrides of the base scenario (the file's `set` and the `--set` flags, read once by
    /// `Override::parse`), applied before the varied keys.
    pub sets: Vec<flpec_sim::scenario::Override>,
    /// The varied keys, in column order.
    pub variables: Vec<Variable>,
    /// The design.
    pub design: Design,
    /// Study seed; run `i`'s seed is derived from it and `i`.
    pub seed: u64,
    /// Compute Sobol first- and total-order indices (Saltelli scheme; design `sobol`).
    pub sensitivity: bool,
    /// Where each run's sensor seed comes from.
    pub sensor_seed: SensorSeed,
    /// Feasibility constraints on metrics (marked in the plots, counted in `study.json`).
    pub constraints: Vec<Constraint>,
    /// Metrics to plot; empty: [`crate::metrics::PLOTTED`].
    pub plot_metrics: Vec<String>,
}

impl Study {
    /// Number of design dimensions (varied keys that are not fixed).
    pub fn dimensions(&self) -> usize {
        self.variables.iter().map(Variable::dimensions).sum()
    }

    /// Checks that need no scenario: at least one key, no key twice, the design fits the keys.
    pub fn check(&self) -> Result<(), StudyError> {
        if self.variables.is_empty() {
            return Err(StudyError::bad(
                "no varied key: give --vary KEY=LO:HI (or [[vary]] in the study file)",
            ));
        }
        super::variable::no_key_twice(&self.variables)?;
        if self.dimensions() == 0 {
            return Err(StudyError::bad(
                "every varied key has a single value: give at least one range",
            ));
        }
        self.design
            .check(self.dimensions(), self.sensitivity)
            .map_err(StudyError::bad)
    }

    /// The metrics to plot.
    pub fn plotted_metrics<'a>(&'a self, available: &'a [String]) -> Vec<&'a str> {
        if self.plot_metrics.is_empty() {
            crate::metrics::PLOTTED
                .iter()
                .copied()
                .filter(|m| available.iter().any(|a| a == m))
                .collect::<Vec<_>>()
                .into_iter()
                .chain(
                    // A model with none of the engine's metrics (a test function) plots its own.
                    if crate::metrics::PLOTTED
                        .iter()
                        .any(|m| available.iter().any(|a| a == m))
                    {
                        Vec::new()
                    } else {
                        available.iter().map(String::as_str).collect()
                    },
                )
                .collect()
        } else {
            self.plot_metrics.iter().map(String::as_str).collect()
        }
    }

    /// Checks against the model's metrics: constraints and plotted metrics must name one.
    pub fn check_metrics(&self, available: &[String]) -> Result<(), StudyError> {
        let known = |m: &str| available.iter().any(|a| a == m);
        for c in &self.constraints {
            if !known(&c.metric) {
                return Err(StudyError::bad(format!(
                    "constraint {}: unknown metric `{}` (metrics: {})",
                    c,
                    c.metric,
                    available.join(", ")
                )));
            }
        }
        for m in &self.plot_metrics {
            if !known(m) {
                return Err(StudyError::bad(format!(
                    "metrics: unknown metric `{m}` (metrics: {})",
                    available.join(", ")
                )));
            }
        }
        Ok(())
    }
}
