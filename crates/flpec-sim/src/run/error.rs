//! Why a run could not start, and why one stopped part-way.

use flpec_model::PlantError;

use crate::scenario::ScenarioError;

/// Why a run could not start.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// Bad scenario.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The plant rejected its parameters.
    #[error(transparent)]
    Model(#[from] flpec_model::ModelError),
    /// The integrator rejected its settings or the initial state.
    #[error("{0}")]
    Start(PlantError),
    /// An observer failed to write.
    #[error("writing outputs: {0}")]
    Io(#[from] std::io::Error),
    /// The output folder cannot be used (a usage error, as bad input).
    #[error("--out {path}: {reason}")]
    OutDir {
        /// The folder.
        path: String,
        /// Why not.
        reason: String,
    },
}

impl From<PlantError> for SimError {
    fn from(e: PlantError) -> Self {
        match e {
            PlantError::Model(m) => SimError::Model(m),
            e => SimError::Start(e),
        }
    }
}

/// A failure during the run (the summary then says `complete: false` and why).
#[derive(Debug, thiserror::Error)]
pub enum Failure {
    /// The plant could not advance.
    #[error("{0}")]
    Plant(#[from] PlantError),
    /// An observer failed to write, or stopped the run ([`std::io::ErrorKind::Interrupted`]).
    #[error("{}", io_message(.0))]
    Io(#[from] std::io::Error),
}

fn io_message(e: &std::io::Error) -> String {
    if e.kind() == std::io::ErrorKind::Interrupted {
        format!("stopped: {e}")
    } else {
        format!("writing outputs: {e}")
    }
}
