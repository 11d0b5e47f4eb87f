//! Rust errors as Python exceptions.
//!
//! The exception classes live in `ccg_coopnav/_errors.py` (one hierarchy
//! under `CcgCoopnavError`; the input errors also derive from `ValueError`).
//! Each Rust error becomes the class of its kind, with the Rust message
//! (its `Display`) as the exception's text.

use ccg_core::CcgError;
use ccg_reduce::{MessageError as RustMessageError, ReduceError};
use coopnav::NodeError;
use pyo3::PyErr;

pyo3::import_exception!(ccg_coopnav._errors, CcgCoopnavError);
pyo3::import_exception!(ccg_coopnav._errors, DimensionError);
pyo3::import_exception!(ccg_coopnav._errors, NonFiniteError);
pyo3::import_exception!(ccg_coopnav._errors, InvalidArgumentError);
pyo3::import_exception!(ccg_coopnav._errors, EmptySetError);
pyo3::import_exception!(ccg_coopnav._errors, UnboundedError);
pyo3::import_exception!(ccg_coopnav._errors, NumericOverflowError);
pyo3::import_exception!(ccg_coopnav._errors, SolveError);
pyo3::import_exception!(ccg_coopnav._errors, MessageError);
pyo3::import_exception!(ccg_coopnav._errors, ConfigError);
pyo3::import_exception!(ccg_coopnav._errors, SlotOrderError);
pyo3::import_exception!(ccg_coopnav._errors, NodeInputError);

/// A Rust error that has a Python exception class.
pub(crate) trait ToPyError {
    /// The exception, carrying the Rust message.
    fn to_py(self) -> PyErr;
}

impl ToPyError for CcgError {
    fn to_py(self) -> PyErr {
        let msg = self.to_string();
        match self {
            CcgError::DimensionMismatch { .. } => DimensionError::new_err(msg),
            CcgError::NonFinite { .. } => NonFiniteError::new_err(msg),
            CcgError::InvalidArgument { .. } => InvalidArgumentError::new_err(msg),
            CcgError::EmptySet { .. } => EmptySetError::new_err(msg),
            CcgError::Unbounded { .. } => UnboundedError::new_err(msg),
            CcgError::Overflow { .. } => NumericOverflowError::new_err(msg),
            CcgError::SolveFailed { .. } => SolveError::new_err(msg),
            _ => CcgCoopnavError::new_err(msg),
        }
    }
}

impl ToPyError for RustMessageError {
    fn to_py(self) -> PyErr {
        MessageError::new_err(format!("malformed message: {self}"))
    }
}

impl ToPyError for ReduceError {
    fn to_py(self) -> PyErr {
        let msg = self.to_string();
        match self {
            ReduceError::Empty { .. } => EmptySetError::new_err(msg),
            ReduceError::Unbounded { .. } => UnboundedError::new_err(msg),
            ReduceError::Core(e) => e.to_py(),
            ReduceError::InvalidArgument { .. } => InvalidArgumentError::new_err(msg),
            ReduceError::Message(_) => MessageError::new_err(msg),
            _ => CcgCoopnavError::new_err(msg),
        }
    }
}

impl ToPyError for NodeError {
    fn to_py(self) -> PyErr {
        let msg = self.to_string();
        match self {
            NodeError::Config { .. } => ConfigError::new_err(msg),
            NodeError::SlotOutOfOrder { .. } => SlotOrderError::new_err(msg),
            NodeError::Input(_) => NodeInputError::new_err(msg),
            NodeError::Core(e) => e.to_py(),
            NodeError::Reduce(e) => e.to_py(),
            _ => CcgCoopnavError::new_err(msg),
        }
    }
}

/// `?` for results of the Rust crates: `result.py()?`.
pub(crate) trait PyResultExt<T> {
    /// The value, or the error as its Python exception.
    fn py(self) -> pyo3::PyResult<T>;
}

impl<T, E: ToPyError> PyResultExt<T> for Result<T, E> {
    fn py(self) -> pyo3::PyResult<T> {
        self.map_err(ToPyError::to_py)
    }
}

/// An [`InvalidArgumentError`] with `msg`.
pub(crate) fn invalid(msg: impl Into<String>) -> PyErr {
    InvalidArgumentError::new_err(msg.into())
}

/// A [`DimensionError`] with `msg`.
pub(crate) fn dimension(msg: impl Into<String>) -> PyErr {
    DimensionError::new_err(msg.into())
}

/// A [`ConfigError`] with `msg`.
pub(crate) fn config(msg: impl Into<String>) -> PyErr {
    ConfigError::new_err(msg.into())
}
