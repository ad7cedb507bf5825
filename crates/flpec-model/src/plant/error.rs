//! Why the plant could not start or could not advance.

use flpec_ode::OdeError;

use crate::ModelError;

/// The errors of [`super::Plant`]; every one raised while running names the time.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum PlantError {
    /// The parameters were refused.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The integrator refused its settings or the initial state.
    #[error("cannot start the integrator: {0}")]
    Start(OdeError),
    /// The integrator failed while advancing.
    #[error("integrator: {0}")]
    Solver(OdeError),
    /// A state the plant reached cannot be evaluated (a volume emptied, a temperature <= 0).
    #[error("at t = {t_s:.9} s: non-physical state: {what}")]
    NonPhysical {
        /// When \[s\].
        t_s: f64,
        /// What, in words.
        what: String,
    },
    /// The run's budget ([`super::Budget`]) is spent.
    #[error("at t = {t_s:.9} s: stopped: {what}")]
    Budget {
        /// When \[s\].
        t_s: f64,
        /// Which limit, with its value.
        what: String,
    },
    /// [`super::Plant::advance_to`] was asked for a time before the plant's, or past its
    /// horizon, or not finite.
    #[error("cannot advance to t = {to_s:e} s: the plant is at t = {t_s:e} s with horizon {horizon_s:e} s")]
    BadTime {
        /// The time asked for \[s\].
        to_s: f64,
        /// The plant's time \[s\].
        t_s: f64,
        /// The horizon \[s\].
        horizon_s: f64,
    },
}

impl PlantError {
    pub(crate) fn non_physical(t_s: f64, e: impl std::fmt::Display) -> PlantError {
        PlantError::NonPhysical {
            t_s,
            what: e.to_string(),
        }
    }
}
