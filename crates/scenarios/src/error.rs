//! The error type of the `scenarios` crate.

use std::path::PathBuf;

use thiserror::Error;

/// Everything that can go wrong while loading, running or writing a scenario.
///
/// Configuration problems always name the offending field with its path in
/// the TOML file (e.g. `fleet.n_max`), so a user can fix the file directly.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The configuration file is not valid TOML, has an unknown field or a
    /// field of the wrong type (the message, from the TOML parser, names the
    /// key and shows the line).
    #[error("{}: {message}", path.display())]
    Parse {
        /// The configuration file (or `<built-in …>` for an embedded one).
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// A configuration field has a value the scenario cannot run with.
    #[error("invalid configuration field `{field}`: {reason}")]
    Config {
        /// The field, as a dotted TOML path (`fleet.n_max`, `initial.radius`).
        field: String,
        /// Why the value is rejected.
        reason: String,
    },
    /// A field of a configuration file has a value the scenario cannot run
    /// with ([`ScenarioError::Config`] with the file it came from).
    #[error("{}: invalid field `{field}`: {reason}", path.display())]
    InvalidField {
        /// The configuration file.
        path: PathBuf,
        /// The field, as a dotted TOML path.
        field: String,
        /// Why the value is rejected.
        reason: String,
    },
    /// A command-line argument is invalid.
    #[error("{0}")]
    Usage(String),
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory concerned.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A node of the observer failed (a contract violation or set algebra
    /// without a sound fallback; broken noise bounds are *faults*, not errors).
    #[error("observer `{variant}`, node {node}, slot k = {k}: {source}")]
    Node {
        /// The observer variant (`ccg`, `cz`, `noncoop`).
        variant: &'static str,
        /// The vehicle (1-based, as in the paper).
        node: usize,
        /// The slot.
        k: u64,
        /// The underlying error.
        source: coopnav::NodeError,
    },
    /// A vehicle model rejected an input or diverged.
    #[error("vehicle {vehicle}, slot k = {k}: {source}")]
    Vehicle {
        /// The vehicle (1-based).
        vehicle: usize,
        /// The slot.
        k: u64,
        /// The underlying error.
        source: vehicles::VehicleError,
    },
    /// A set query (area, polygon, containment) failed.
    #[error("{what}: {source}")]
    Set {
        /// What was being computed.
        what: String,
        /// The underlying error.
        source: ccg_core::CcgError,
    },
    /// Writing a figure or CSV file failed.
    #[error("figure `{figure}`: {source}")]
    Plot {
        /// The figure stem.
        figure: String,
        /// The underlying error.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

impl ScenarioError {
    /// A [`ScenarioError::Config`] for `field`.
    pub fn config(field: impl Into<String>, reason: impl Into<String>) -> Self {
        ScenarioError::Config {
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// Attaches the configuration file to a [`ScenarioError::Config`]
    /// (other errors are returned unchanged).
    pub fn in_file(self, path: impl Into<PathBuf>) -> Self {
        match self {
            ScenarioError::Config { field, reason } => ScenarioError::InvalidField {
                path: path.into(),
                field,
                reason,
            },
            other => other,
        }
    }

    /// The offending configuration field, if this error names one.
    pub fn field(&self) -> Option<&str> {
        match self {
            ScenarioError::Config { field, .. } | ScenarioError::InvalidField { field, .. } => {
                Some(field)
            }
            _ => None,
        }
    }

    /// A [`ScenarioError::Io`] for `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        ScenarioError::Io {
            path: path.into(),
            source,
        }
    }

    /// A [`ScenarioError::Set`] describing `what` was being computed.
    pub fn set(what: impl Into<String>, source: ccg_core::CcgError) -> Self {
        ScenarioError::Set {
            what: what.into(),
            source,
        }
    }
}

/// `Result` with [`ScenarioError`].
pub type Result<T, E = ScenarioError> = std::result::Result<T, E>;
