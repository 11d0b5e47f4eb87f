//! What a node reports from a slot: [`NodeEvent`] (with why it lost
//! synchronization and which update a fault was found in) and the running
//! [`FaultCounts`].

use crate::frame::{RejectReason, SelfCheckError};

/// Why a node considers its controller state out of step with the fleet's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DesyncCause {
    /// The slot's frame did not arrive (or was rejected).
    MissedFrame,
    /// Paper mode: the frame's digest differs from this node's state.
    DigestMismatch,
    /// The node (re)joined mid-mission.
    Joined,
    /// Loss-tolerant mode: the adopted state's input for this node's own
    /// vehicle was farther from the input it applied in the last slot than
    /// the rate limit allows; the vehicle applies the limited input, so its
    /// state differs from the sender's in its own input.
    RateLimited,
}

/// Which update a fault was detected in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FaultSource {
    /// The received set of this slot.
    Message,
    /// A range–bearing measurement.
    RangeBearing,
    /// A GPS or relative-position measurement.
    Position,
    /// Loss-tolerant mode: re-running the logged slots with confirmed inputs
    /// gave a set that could not be shown non-empty (the logged data broke
    /// its bounds). The provisional set was kept and became the checkpoint.
    Replay,
}

/// Something a node reports from a slot.
#[derive(Debug, Clone, PartialEq)]
pub enum NodeEvent {
    /// The node broadcast its set (`numbers` values, `bytes` bytes).
    Broadcast {
        /// Bytes in the encoded message.
        bytes: usize,
    },
    /// An intersection came out empty (or could not be shown non-empty): the
    /// data broke its assumed bound. The update was skipped; the set stays sound.
    Fault {
        /// The slot.
        k: u64,
        /// The update concerned.
        source: FaultSource,
        /// `true` if emptiness was certified, `false` if only undecided.
        certified: bool,
    },
    /// The fleet set was reduced.
    Reduced {
        /// Order before.
        from: usize,
        /// Order after.
        to: usize,
    },
    /// No valid frame of this slot's broadcaster arrived.
    MessageMissing {
        /// The slot.
        k: u64,
        /// The broadcaster (0-based).
        from: usize,
    },
    /// A received frame was rejected and nothing of it applied.
    FrameRejected {
        /// The slot.
        k: u64,
        /// Why.
        reason: RejectReason,
    },
    /// The node's own frame failed its self-check ([`crate::frame::check_own`]):
    /// it did not decode to the node's state and polygon bit for bit (a fault
    /// between the state and the radio). Nothing was sent in this slot.
    FrameWithheld {
        /// The slot.
        k: u64,
        /// What did not match.
        reason: SelfCheckError,
    },
    /// The node's controller state may differ from the fleet's (paper mode:
    /// the lossless assumption is broken and the sets are no longer
    /// guaranteed; loss-tolerant mode: the sets stay sound, the inputs may
    /// differ until the next adopted frame).
    Desynchronized {
        /// The slot.
        k: u64,
        /// Why.
        cause: DesyncCause,
    },
    /// Loss-tolerant mode: the node adopted a frame's controller state and is
    /// bit-identical with its sender again.
    Resynchronized {
        /// The slot.
        k: u64,
    },
    /// An operation failed and the node took a cruder sound step instead
    /// (the interval hull for a failed reduction or broadcast polygon, or no
    /// broadcast at all). The estimate stays sound.
    Fallback {
        /// The slot.
        k: u64,
        /// What failed.
        operation: &'static str,
        /// The failure.
        reason: String,
    },
    /// After repeated faults the node forgot what it knew of a vehicle's
    /// position and re-acquires it from the operating area and the following
    /// measurements ([`crate::Recovery`]).
    Reacquired {
        /// The slot.
        k: u64,
        /// The vehicle (0-based).
        vehicle: usize,
    },
    /// Loss-tolerant mode: logged slots were re-run with confirmed inputs.
    Replayed {
        /// Slots re-run.
        slots: usize,
        /// The checkpoint slot after the replay.
        checkpoint: u64,
    },
}

/// Fault counters of a node.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FaultCounts {
    /// Skipped message updates.
    pub message: usize,
    /// Skipped range–bearing updates.
    pub range_bearing: usize,
    /// Skipped position updates.
    pub position: usize,
    /// Replays whose result was not shown non-empty.
    pub replay: usize,
}

impl FaultCounts {
    /// Total skipped updates.
    pub fn total(&self) -> usize {
        self.message + self.range_bearing + self.position + self.replay
    }
}
