//! The error type of `ccg-core`.

use thiserror::Error;

/// Everything that can go wrong in `ccg-core`.
///
/// Errors carry the evidence (which operation, which sizes), so a caller can
/// tell a programming mistake (wrong dimension, NaN) from a property of the
/// data (an empty set, an unbounded direction) from a numerical failure.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CcgError {
    /// Two sizes that must agree do not.
    #[error("{op}: dimension mismatch (expected {expected}, found {found})")]
    DimensionMismatch {
        /// The operation or constructor that detected the mismatch.
        op: &'static str,
        /// The size the operation needed.
        expected: usize,
        /// The size it was given.
        found: usize,
    },
    /// An input contained NaN or an infinity.
    #[error("{what} contains NaN or an infinite value")]
    NonFinite {
        /// The offending input.
        what: &'static str,
    },
    /// An argument is outside its domain (a negative radius, a box with `lo > hi`, ...).
    #[error("{op}: invalid argument: {reason}")]
    InvalidArgument {
        /// The operation that rejected the argument.
        op: &'static str,
        /// Why it was rejected.
        reason: String,
    },
    /// The set was proved empty (a certificate of infeasibility was checked),
    /// so the requested quantity does not exist.
    #[error("{op}: the set is empty")]
    EmptySet {
        /// The operation that needed a non-empty set.
        op: &'static str,
    },
    /// The set is unbounded where the operation needs a bounded set.
    #[error("{op}: the set is unbounded")]
    Unbounded {
        /// The operation that needed a bounded set.
        op: &'static str,
    },
    /// An exact operation on finite data produced a value beyond the range of
    /// `f64` (for example a translation of a set near `f64::MAX`): the set
    /// it describes cannot be stored, so none is returned.
    #[error("{op}: result overflows f64 (largest input magnitude {magnitude:e})")]
    Overflow {
        /// The operation whose result overflowed.
        op: &'static str,
        /// The largest magnitude among the operation's inputs.
        magnitude: f64,
    },
    /// The conic solver failed and no sound answer could be derived from its output.
    #[error("{query}: conic solve failed ({reason})")]
    SolveFailed {
        /// The query that called the solver.
        query: &'static str,
        /// The solver's status or setup error, in words.
        reason: String,
    },
}

/// `Result` with [`CcgError`].
pub type Result<T, E = CcgError> = std::result::Result<T, E>;

/// Fails with [`CcgError::NonFinite`] unless every value is finite.
pub(crate) fn ensure_finite<'a>(
    what: &'static str,
    values: impl IntoIterator<Item = &'a f64>,
) -> Result<()> {
    if values.into_iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(CcgError::NonFinite { what })
    }
}

/// Fails with [`CcgError::DimensionMismatch`] unless `found == expected`.
pub(crate) fn ensure_dim(op: &'static str, expected: usize, found: usize) -> Result<()> {
    if expected == found {
        Ok(())
    } else {
        Err(CcgError::DimensionMismatch {
            op,
            expected,
            found,
        })
    }
}
