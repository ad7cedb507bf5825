//! Why a scenario could not be loaded.

/// Why a scenario could not be loaded. Every message is one line naming the file or flag.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error(
        "{path}: cannot read scenario file: {reason} (built-in scenarios: {})",
        super::built_in_names()
    )]
    Read {
        /// The path given.
        path: String,
        /// The OS's reason.
        reason: String,
    },
    /// The file is not valid TOML.
    #[error("{origin}: malformed TOML: {message}")]
    Malformed {
        /// File name.
        origin: String,
        /// The parser's message, on one line.
        message: String,
    },
    /// A `--set` flag is not `KEY=VALUE` or names a key that cannot exist.
    #[error("--set {flag}: {reason}")]
    BadSet {
        /// The flag's text.
        flag: String,
        /// What is wrong.
        reason: String,
    },
    /// A key is unknown or has the wrong type.
    #[error("{origin}: {key}: {message}")]
    Key {
        /// File name or `--set KEY=VALUE`.
        origin: String,
        /// Dotted key.
        key: String,
        /// The deserialiser's message.
        message: String,
    },
    /// A load's demand profile could not be used.
    #[error("{path} ({key}): {message}")]
    Profile {
        /// The CSV file.
        path: String,
        /// The scenario key naming it.
        key: String,
        /// What is wrong: line, value and what is allowed.
        message: String,
    },
    /// A value is out of its allowed range.
    #[error("{origin}: {key} = {value}: allowed {allowed}")]
    Range {
        /// File name, or the `--set` flag that set the key.
        origin: String,
        /// Dotted key.
        key: String,
        /// The value.
        value: String,
        /// The allowed range.
        allowed: String,
    },
}

impl ScenarioError {
    pub(crate) fn range(
        origin: &str,
        key: &str,
        value: impl ToString,
        allowed: impl ToString,
    ) -> Self {
        ScenarioError::Range {
            origin: origin.to_string(),
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }
}
