//! What a node is given and returns in a slot: [`SlotInput`] with its
//! [`Measurement`]s, [`SlotOutput`], and the [`JoinPrior`] of a node that
//! joins mid-mission.

use ccg_core::measure::RangeBearing;

use super::NodeEvent;

/// A local measurement taken in one slot. Vehicle indices are 0-based.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Measurement {
    /// Range and bearing of `p^i − p^j` to vehicle `other` (USBL, eqs. 16–18),
    /// used through `C^{i,j} = (e^i − e^j)ᵀ ⊗ I₂`.
    RangeBearingTo {
        /// The vehicle `j` that was measured.
        other: usize,
        /// The measurement `y^{i,j}`.
        y: RangeBearing,
    },
    /// Range and bearing of the node's own position (the drone camera to the
    /// fire, eq. 21), used through `C^i`.
    RangeBearingOwn {
        /// The measurement `y^i`.
        y: RangeBearing,
    },
    /// The node's own position (GPS, eq. 19), `‖v‖₂ ≤ gps_radius`.
    Position {
        /// The measurement `y^p`.
        y: [f64; 2],
    },
    /// `p^i − p^j + v` with `‖v‖₂ ≤ relative_radius` (eq. 20).
    RelativePosition {
        /// The vehicle `j`.
        other: usize,
        /// The measurement `y^{i,j}`.
        y: [f64; 2],
    },
}

/// What a node is given in slot `k`.
#[derive(Debug, Clone, Default)]
pub struct SlotInput {
    /// The slot index `k ≥ 1` (time `kΔt`); slots must come in order.
    pub k: u64,
    /// Every frame that arrived in this slot, as bytes (empty: nothing
    /// arrived). The node decodes and checks them itself ([`crate::frame`]):
    /// at most one, the frame of this slot's broadcaster, is applied; any
    /// other is rejected with a [`NodeEvent::FrameRejected`].
    pub received: Vec<Vec<u8>>,
    /// Local measurements of this slot, applied in order.
    pub measurements: Vec<Measurement>,
    /// The inputs `u_{k−1}` actually applied in the previous slot, when the node
    /// follows another controller (a shadow observer on the same trajectory);
    /// `None` uses the node's own inputs of the previous slot, as in \[RS\].
    pub applied_inputs: Option<Vec<[f64; 2]>>,
}

/// What a node returns from slot `k`.
#[derive(Debug, Clone, PartialEq)]
pub struct SlotOutput {
    /// The encoded broadcast of this slot, if this node is the broadcaster.
    pub broadcast: Option<Vec<u8>>,
    /// The inputs `u_k^j` of every vehicle (the node applies its own, `u_k^i`).
    pub inputs: Vec<[f64; 2]>,
    /// Events of this slot.
    pub events: Vec<NodeEvent>,
}

/// A prior for a node that joins (or rejoins after a crash) mid-mission.
#[derive(Debug, Clone, PartialEq)]
pub struct JoinPrior {
    /// The last completed slot of the fleet: the node's first step is `k + 1`.
    pub k: u64,
    /// Per vehicle, a box `centre ± radius` (per axis) surely containing its
    /// position at slot `k`. For other vehicles this is an assumption of the
    /// caller (an operating area, a bound on the fleet's spread).
    pub boxes: Vec<([f64; 2], f64)>,
    /// The input the node's own vehicle applies over slot `k → k+1` (read
    /// back from the vehicle: it is always known exactly).
    pub own_input: [f64; 2],
}
