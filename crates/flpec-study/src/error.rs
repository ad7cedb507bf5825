//! The crate's one error type. Imports nothing of the crate.

/// Why a study could not be set up or written. A failed *run* is not an error: it is a row
/// with its status and message.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The study (file or flags) is wrong: the message names the key, flag or value.
    #[error("{0}")]
    Bad(String),
    /// The base scenario, or a varied key in it, is wrong.
    #[error(transparent)]
    Scenario(#[from] flpec_sim::ScenarioError),
    /// Reading or writing the study folder failed.
    #[error("{path}: {reason}")]
    Io {
        /// The file or folder.
        path: String,
        /// The OS's reason.
        reason: String,
    },
}

impl StudyError {
    /// A bad-study error with this message.
    pub fn bad(message: impl Into<String>) -> Self {
        StudyError::Bad(message.into())
    }
    /// An I/O error naming `path`.
    pub fn io(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        StudyError::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        }
    }
    /// Whether the user's input is at fault (exit status 2), not the machine.
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, StudyError::Io { .. })
    }
}
