//! A vehicle's report as the simulated world and the recorder take it: a
//! [`NodeSlotReport`] rebuilt from the [`VehicleReport`] that crossed the
//! wire.
//!
//! The report carries the node's `x̂` and inputs bit for bit (so the
//! controller bits are exact), its synchronization claim, its timings, and
//! its events as counts by kind plus every fault in full
//! ([`crate::wire::EventCounts`], [`crate::wire::FaultNote`]). The events are
//! rebuilt from those: every kind with its count, every fault with its
//! slot, source and certification, the broadcast with its bytes, the slots
//! replayed. What the counts do not carry (why a frame other than a forged
//! one was rejected, which operation fell back, which vehicle was
//! reacquired, what a reduction reduced) is filled with neutral values;
//! neither [`coopnav_sim::World::end_slot`] nor `scenarios::run::Recorder`
//! reads those fields.

use coopnav::frame::{RejectReason, SelfCheckError};
use coopnav::{DesyncCause, FaultSource, NodeEvent, SlotOutput};
use coopnav_sim::NodeSlotReport;

use crate::wire::VehicleReport;

/// The events of `rep` (a report of slot `rep.k`, broadcaster `s`).
fn events(rep: &VehicleReport, s: usize) -> Vec<NodeEvent> {
    let k = rep.k;
    let c = &rep.events;
    let mut ev = Vec::new();
    let times = |n: u32| 0..n;
    for f in &rep.faults {
        ev.push(NodeEvent::Fault {
            k: f.k,
            source: match f.source {
                0 => FaultSource::Message,
                1 => FaultSource::RangeBearing,
                2 => FaultSource::Position,
                _ => FaultSource::Replay,
            },
            certified: f.certified,
        });
    }
    for _ in times(c.missing) {
        ev.push(NodeEvent::MessageMissing { k, from: s });
    }
    for _ in times(c.rejected_authentication) {
        ev.push(NodeEvent::FrameRejected {
            k,
            reason: RejectReason::Authentication,
        });
    }
    for _ in times(c.rejected_other) {
        ev.push(NodeEvent::FrameRejected {
            k,
            reason: RejectReason::Header("rejected at the vehicle".into()),
        });
    }
    for _ in times(c.withheld) {
        ev.push(NodeEvent::FrameWithheld {
            k,
            reason: SelfCheckError::Differs("withheld at the vehicle"),
        });
    }
    for _ in times(c.desynchronized) {
        ev.push(NodeEvent::Desynchronized {
            k,
            cause: DesyncCause::MissedFrame,
        });
    }
    for _ in times(c.resynchronized) {
        ev.push(NodeEvent::Resynchronized { k });
    }
    for _ in times(c.fallbacks) {
        ev.push(NodeEvent::Fallback {
            k,
            operation: "reported",
            reason: String::new(),
        });
    }
    for _ in times(c.reacquisitions) {
        ev.push(NodeEvent::Reacquired {
            k,
            vehicle: rep.vehicle,
        });
    }
    // The replayed slots all on the first replay: the total is what counts.
    for r in times(c.replays) {
        let slots = if r == 0 { c.replayed_slots as usize } else { 0 };
        ev.push(NodeEvent::Replayed {
            slots,
            checkpoint: k,
        });
    }
    for _ in times(c.reductions) {
        ev.push(NodeEvent::Reduced { from: 0, to: 0 });
    }
    // One broadcast a slot; should there be more, the first has the bytes.
    for b in times(c.broadcasts) {
        let bytes = if b == 0 {
            c.broadcast_bytes as usize
        } else {
            0
        };
        ev.push(NodeEvent::Broadcast { bytes });
    }
    ev
}

/// The [`NodeSlotReport`] of `rep`, a report of a slot whose broadcaster is
/// `s`. The frame's bytes are not in it (the world never holds them): the
/// broadcast is known from its event.
pub(super) fn node_report(rep: &VehicleReport, s: usize) -> NodeSlotReport {
    NodeSlotReport {
        observer: usize::from(rep.fleet),
        vehicle: rep.vehicle,
        output: SlotOutput {
            broadcast: None,
            inputs: rep.inputs.clone(),
            events: events(rep, s),
        },
        respond_seconds: rep.step_micros as f64 * 1e-6,
        settle_seconds: rep.settle_micros as f64 * 1e-6,
        // `Node::controller_bits`: x̂ then the inputs, as raw bits.
        controller_bits: rep
            .x_hat
            .iter()
            .chain(&rep.inputs)
            .flatten()
            .map(|v| v.to_bits())
            .collect(),
        in_sync: rep.in_sync,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::{EventCounts, FaultNote};

    #[test]
    fn the_counts_come_back_as_events_of_every_kind() {
        let node_events = vec![
            NodeEvent::Broadcast { bytes: 321 },
            NodeEvent::MessageMissing { k: 5, from: 0 },
            NodeEvent::FrameRejected {
                k: 5,
                reason: RejectReason::Authentication,
            },
            NodeEvent::FrameRejected {
                k: 5,
                reason: RejectReason::Mode,
            },
            NodeEvent::Fault {
                k: 5,
                source: FaultSource::RangeBearing,
                certified: true,
            },
            NodeEvent::Replayed {
                slots: 3,
                checkpoint: 2,
            },
            NodeEvent::Reduced { from: 9, to: 4 },
        ];
        let rep = VehicleReport {
            k: 5,
            vehicle: 1,
            x_hat: vec![[1.0, 2.0], [3.0, 4.0]],
            inputs: vec![[0.5, 0.25], [-0.5, 0.0]],
            in_sync: true,
            events: EventCounts::of(&node_events),
            faults: FaultNote::of(&node_events),
            step_micros: 1500,
            ..VehicleReport::default()
        };
        let r = node_report(&rep, 0);
        assert_eq!(EventCounts::of(&r.output.events), rep.events);
        assert_eq!(FaultNote::of(&r.output.events), rep.faults);
        assert!(r.broadcast_sent() && r.reduced());
        assert_eq!(r.output.inputs, rep.inputs);
        assert_eq!(r.controller_bits.len(), 8);
        assert_eq!(r.controller_bits[4], 0.5f64.to_bits());
        assert!((r.respond_seconds - 1.5e-3).abs() < 1e-12);
    }
}
