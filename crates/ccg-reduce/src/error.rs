//! The error type of `ccg-reduce`.

use ccg_core::CcgError;
use thiserror::Error;

/// Errors of order reduction and of the message codec.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ReduceError {
    /// An error of the underlying set algebra or of a certified query.
    #[error(transparent)]
    Core(#[from] CcgError),
    /// An argument outside its domain (too few sides, order 0, wrong dimension, ...).
    #[error("{op}: invalid argument: {reason}")]
    InvalidArgument {
        /// The operation that rejected the argument.
        op: &'static str,
        /// Why.
        reason: String,
    },
    /// A message could not be decoded.
    #[error("malformed message: {0}")]
    Message(#[from] MessageError),
}

/// Why a received message was rejected. Decoding never panics.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum MessageError {
    /// Fewer bytes than the header or the announced payload needs.
    #[error("truncated: need {needed} bytes, got {got}")]
    Truncated {
        /// Bytes required.
        needed: usize,
        /// Bytes received.
        got: usize,
    },
    /// More bytes than the announced payload.
    #[error("trailing bytes: expected {expected}, got {got}")]
    TrailingBytes {
        /// Bytes expected.
        expected: usize,
        /// Bytes received.
        got: usize,
    },
    /// The header does not describe a message this version understands.
    #[error("bad header: {0}")]
    BadHeader(String),
    /// A number in the payload is NaN or infinite.
    #[error("non-finite value at index {index}")]
    NonFinite {
        /// Index of the offending number in the payload.
        index: usize,
    },
    /// The checksum does not match the bytes (a corrupted message).
    #[error("checksum mismatch: computed {expected:#010x}, message says {found:#010x}")]
    Checksum {
        /// CRC-32 computed over the received header and payload.
        expected: u32,
        /// CRC-32 carried by the message.
        found: u32,
    },
    /// The payload is well-formed but does not describe a valid bounded polygon.
    #[error("invalid polygon: {0}")]
    InvalidPolygon(String),
}

/// `Result` with [`ReduceError`].
pub type Result<T, E = ReduceError> = std::result::Result<T, E>;
