//! The error type of `coopnav-zenoh`.

use thiserror::Error;

/// What can go wrong in the transport, the world or a vehicle process.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// Zenoh failed (opening a session, declaring, publishing).
    #[error("zenoh: {0}")]
    Zenoh(String),
    /// A message between the world and a vehicle could not be decoded.
    #[error("malformed {what} message: {reason}")]
    Decode {
        /// Which message.
        what: &'static str,
        /// Why.
        reason: String,
    },
    /// A command-line argument or configuration is invalid.
    #[error("invalid argument: {0}")]
    Args(String),
    /// The observer node failed (a contract violation: see [`coopnav::NodeError`]).
    #[error("node: {0}")]
    Node(#[from] coopnav::NodeError),
    /// The protocol between the world and the vehicles was broken.
    #[error("protocol: {0}")]
    Protocol(String),
    /// Nothing arrived in time.
    #[error("timed out: {0}")]
    Timeout(String),
    /// A certificate or key file is missing, malformed, not private, not
    /// valid now, or of another member.
    #[error("tls: {0}")]
    Tls(String),
    /// The world refused this vehicle (its configuration is not the world's).
    #[error("refused: {0}")]
    Refused(String),
    /// Stopped by a signal (SIGINT, SIGTERM: its number) after a clean
    /// shutdown.
    #[error("stopped by signal {0}")]
    Stopped(i32),
    /// A file or a child process.
    #[error("i/o: {0}")]
    Io(#[from] std::io::Error),
}

impl Error {
    /// Wraps a zenoh error.
    pub fn zenoh(e: impl std::fmt::Display) -> Error {
        Error::Zenoh(e.to_string())
    }
}

/// `Result` with [`enum@Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
