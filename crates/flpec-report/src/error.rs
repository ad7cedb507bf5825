//! What can go wrong while reading a folder or writing a report.

use std::path::PathBuf;

/// An error of `flpec-report`; [`ReportError::is_bad_input`] tells the caller which exit
/// status it deserves.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The folder holds none of the files that mark a run, a study or a fit.
    #[error("{dir}: not a run, study or fit folder (expected summary.json or trace.csv for a run, results.csv with study.json or optimize.json with history.csv for a study, fit.json for a fit; found {found})")]
    NotAReport {
        /// The folder.
        dir: PathBuf,
        /// What it holds, for the message.
        found: String,
    },
    /// Two folders were given that cannot be overlaid.
    #[error(
        "{a} and {b}: only two run folders can be overlaid (got a {kind_a} and a {kind_b} folder)"
    )]
    NotTwoRuns {
        /// The first folder.
        a: PathBuf,
        /// The second folder.
        b: PathBuf,
        /// What the first is.
        kind_a: &'static str,
        /// What the second is.
        kind_b: &'static str,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A file is not in the format its writer gives it.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the line or key.
        message: String,
    },
    /// Re-simulating a fit's start and fitted values failed.
    #[error("{path}: cannot re-simulate the fit: {source}")]
    Fit {
        /// The fit.json.
        path: PathBuf,
        /// Why.
        source: Box<flpec_fit::FitError>,
    },
}

impl ReportError {
    /// Whether the error is the user's input (exit status 2) rather than a failure (1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            ReportError::NotAReport { .. }
            | ReportError::NotTwoRuns { .. }
            | ReportError::Format { .. } => true,
            ReportError::Io { source, .. } => source.kind() == std::io::ErrorKind::NotFound,
            ReportError::Fit { source, .. } => source.is_bad_input(),
        }
    }

    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> ReportError {
        ReportError::Io {
            path: path.into(),
            source,
        }
    }

    pub(crate) fn format(path: impl Into<PathBuf>, message: impl Into<String>) -> ReportError {
        ReportError::Format {
            path: path.into(),
            message: message.into(),
        }
    }
}
