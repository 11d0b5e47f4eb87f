//! What a slot reports: one [`NodeSlotReport`] per stepped node, which any
//! driver hands to [`World::end_slot`](crate::World::end_slot) and to a
//! recorder, and the in-memory driver's [`SlotReport`] that collects them.

use coopnav::{Node, NodeEvent, SlotOutput};

/// One node's slot, as its driver saw it.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeSlotReport {
    /// The observer (0: the driving one; `o ≥ 1`: shadow `o − 1`).
    pub observer: usize,
    /// The node's vehicle (0-based).
    pub vehicle: usize,
    /// What the node returned ([`Node::respond`], with the events of
    /// [`Node::settle`] appended). A driver that does not hold the frame's
    /// bytes may leave `broadcast` empty: the world counts the frame as sent
    /// from its [`NodeEvent::Broadcast`] event.
    pub output: SlotOutput,
    /// Wall time of [`Node::respond`] `[s]`: what the slot had to wait for
    /// (the broadcast and the inputs).
    pub respond_seconds: f64,
    /// Wall time of [`Node::settle`] `[s]`: the reduction run after the node
    /// answered.
    pub settle_seconds: f64,
    /// [`Node::controller_bits`] after the slot: `(x̂_k, u_k)` as raw bits.
    pub controller_bits: Vec<u64>,
    /// [`Node::in_sync`] after the slot.
    pub in_sync: bool,
}

impl NodeSlotReport {
    /// The report of `node`, stepped as `vehicle` of `observer`, that
    /// returned `output`.
    pub fn of(
        observer: usize,
        vehicle: usize,
        node: &Node,
        output: SlotOutput,
        respond_seconds: f64,
        settle_seconds: f64,
    ) -> NodeSlotReport {
        NodeSlotReport {
            observer,
            vehicle,
            output,
            respond_seconds,
            settle_seconds,
            controller_bits: node.controller_bits(),
            in_sync: node.in_sync(),
        }
    }

    /// Whether the node sent a frame in this slot.
    pub fn broadcast_sent(&self) -> bool {
        self.output.broadcast.is_some()
            || self
                .output
                .events
                .iter()
                .any(|e| matches!(e, NodeEvent::Broadcast { .. }))
    }

    /// Whether the node's frame reduced its fleet set in this slot
    /// ([`NodeEvent::Reduced`]).
    pub fn reduced(&self) -> bool {
        self.output
            .events
            .iter()
            .any(|e| matches!(e, NodeEvent::Reduced { .. }))
    }
}

/// What one slot of [`SimFleet`](crate::SimFleet) produced.
#[derive(Debug, Clone, Default)]
pub struct SlotReport {
    /// The slot.
    pub k: u64,
    /// The inputs the vehicles applied over slot `k − 1 → k`.
    pub applied: Vec<[f64; 2]>,
    /// Wall time of the vehicle models' steps `[s]`.
    pub truth_seconds: f64,
    /// Every stepped node's report, by observer and then by vehicle.
    pub nodes: Vec<NodeSlotReport>,
}

impl SlotReport {
    /// The reports of observer `observer`'s nodes, in vehicle order.
    pub fn observer(&self, observer: usize) -> impl Iterator<Item = &NodeSlotReport> {
        self.nodes.iter().filter(move |r| r.observer == observer)
    }
}
