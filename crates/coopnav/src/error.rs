//! The error type of `coopnav`.

use ccg_core::CcgError;
use ccg_reduce::ReduceError;
use thiserror::Error;

/// Contract violations and failures of a node.
///
/// A broken *assumption* (a measurement or message outside its bound, seen as
/// an empty intersection) is not an error: it is reported as
/// [`crate::NodeEvent::Fault`] and the update is skipped. `Err` means the
/// caller broke the contract (bad configuration, slot out of order, a
/// measurement about a vehicle that does not exist), and the node is left
/// unchanged.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum NodeError {
    /// A configuration field is invalid.
    #[error("invalid configuration `{field}`: {reason}")]
    Config {
        /// The offending field, by its path in [`crate::FleetConfig`]: the
        /// serde keys joined by `.` (`n_max`, `reduction.working_order`),
        /// or `id` for the vehicle id a node is built with.
        field: &'static str,
        /// Why it is invalid.
        reason: String,
    },
    /// The node was stepped with a slot index other than the next one.
    #[error("slot out of order: expected k = {expected}, got {got}")]
    SlotOutOfOrder {
        /// The slot the node expected.
        expected: u64,
        /// The slot it was given.
        got: u64,
    },
    /// An input refers to something that does not exist or cannot be used.
    #[error("invalid input: {0}")]
    Input(String),
    /// The set algebra failed in a way no sound fallback covers.
    #[error(transparent)]
    Core(#[from] CcgError),
    /// Order reduction or message building failed.
    #[error(transparent)]
    Reduce(#[from] ReduceError),
}

/// `Result` with [`NodeError`].
pub type Result<T, E = NodeError> = std::result::Result<T, E>;
