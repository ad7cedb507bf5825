//! Why a fit could not start or finish. Every message is one line naming the file or flag.

use flpec_sim::{ScenarioError, SimError};

/// Why a fit could not start, or could not write its outputs.
#[derive(Debug, thiserror::Error)]
pub enum FitError {
    /// The measured data are unusable: the message names the file, the row or column, and
    /// what is allowed.
    #[error("{file}: {location}: {message}")]
    Data {
        /// The data file as given.
        file: String,
        /// `header`, `row 12`, `row 12, column pc_pa`, `column pe_pa`, ...
        location: String,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// A fit setting is unusable (`--param`, `--window`, a fit file's key, ...).
    #[error("{origin}: {message}")]
    Spec {
        /// The flag as given (`--param combustion.a_k=5000:100`) or the fit file and key.
        origin: String,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// The scenario could not be loaded, or a fitted value makes it invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The simulation could not start.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The simulation at the starting values did not complete: nothing to fit from.
    #[error("the simulation at the starting values stopped at t = {t_s:e} s: {reason}")]
    StartFailed {
        /// Reached \[s\].
        t_s: f64,
        /// The run's failure, in words.
        reason: String,
    },
    /// An output could not be written.
    #[error("{path}: {message}")]
    Output {
        /// The file or folder.
        path: String,
        /// The cause.
        message: String,
    },
}

impl FitError {
    /// Whether this is bad input (the CLI's exit status 2) rather than a simulation or
    /// output failure (exit status 1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            FitError::Data { .. } | FitError::Spec { .. } | FitError::Scenario(_) => true,
            FitError::Sim(SimError::Scenario(_) | SimError::Model(_)) => true,
            FitError::Sim(_) | FitError::StartFailed { .. } | FitError::Output { .. } => false,
        }
    }

    pub(crate) fn spec(origin: impl Into<String>, message: impl Into<String>) -> Self {
        FitError::Spec {
            origin: origin.into(),
            message: message.into(),
        }
    }
}
