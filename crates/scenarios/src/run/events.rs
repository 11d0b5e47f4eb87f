//! What the nodes said: their events (faults, reductions, frames, …), their
//! synchronization and the size of their sets, tallied into [`VariantRun`].

use ccg_core::Ccg;
use coopnav::{FaultSource, NodeEvent, broadcaster};
use coopnav_sim::NodeSlotReport;

use super::record::{FaultRecord, VariantRun};

fn fault_source(s: FaultSource) -> &'static str {
    match s {
        FaultSource::Message => "message",
        FaultSource::RangeBearing => "range_bearing",
        FaultSource::Position => "position",
        FaultSource::Replay => "replay",
    }
}

/// Records the events of one node's report of slot `k` (of a fleet of `n`)
/// in its observer's `record`.
pub fn record_events(record: &mut VariantRun, report: &NodeSlotReport, k: u64, n: usize) {
    let (node, out) = (report.vehicle, &report.output);
    let receiver = record.variant.cooperative() && node != broadcaster(k, n);
    let mut missing = false;
    for ev in &out.events {
        match ev {
            NodeEvent::Fault {
                k,
                source,
                certified,
            } => record.faults.push(FaultRecord {
                k: *k,
                node: node + 1,
                source: fault_source(*source),
                certified: *certified,
            }),
            NodeEvent::Reduced { .. } => record.reductions += 1,
            // A withheld frame (failed self-check) is the broadcast's
            // cruder sound step: nothing sent.
            NodeEvent::Fallback { .. } | NodeEvent::FrameWithheld { .. } => record.fallbacks += 1,
            NodeEvent::Reacquired { .. } => record.reacquisitions += 1,
            NodeEvent::Broadcast { bytes } => {
                record.message_bytes = Some(record.message_bytes.unwrap_or(0).max(*bytes));
                record.link.frames_sent += 1;
                record.link.bytes_sent += *bytes;
            }
            NodeEvent::MessageMissing { .. } => missing = true,
            NodeEvent::FrameRejected { .. } => record.link.rejected += 1,
            NodeEvent::Desynchronized { .. } => record.link.desync_events += 1,
            NodeEvent::Resynchronized { .. } => record.link.resync_events += 1,
            NodeEvent::Replayed { slots, .. } => {
                record.link.replays += 1;
                record.link.replayed_slots += *slots;
            }
        }
    }
    if receiver {
        if missing {
            record.link.missing += 1;
        } else {
            record.link.delivered += 1;
        }
    }
}

/// Records whether the nodes of one observer (their reports of slot `k`)
/// hold bit-identical controller states after the slot, and whether a
/// difference went unreported.
pub fn record_sync(record: &mut VariantRun, k: u64, reports: &[&NodeSlotReport]) {
    let reference = reports.first().map(|r| &r.controller_bits);
    let same = reports
        .iter()
        .all(|r| Some(&r.controller_bits) == reference);
    if same {
        record.link.synchronized_slots += 1;
    } else {
        if reports.iter().all(|r| r.in_sync) {
            record.link.unreported_desync += 1;
        }
        if record.synchronized {
            record.synchronized = false;
            record.first_desync = Some(k);
        }
    }
}

/// Records the largest fleet set (generators, constraints) among one
/// observer's fleet sets.
pub fn record_sizes(record: &mut VariantRun, fleet_sets: &[&Ccg]) {
    for set in fleet_sets {
        record.max_generators = record.max_generators.max(set.n_generators());
        record.max_constraints = record.max_constraints.max(set.n_constraints());
    }
}
