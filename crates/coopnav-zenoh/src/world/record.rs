//! What the world records: one line per slot ([`SlotRecord`]) and the
//! transport summary ([`Summary`]).

use serde::{Deserialize, Serialize};

use crate::wire::EventCounts;

/// One vehicle in one slot, as logged (floats as their bit patterns, so that
/// runs compare exactly).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VehicleRecord {
    /// The vehicle (0-based).
    pub vehicle: usize,
    /// `x̂_k`, each value as `f64::to_bits`.
    pub x_hat_bits: Vec<[u64; 2]>,
    /// `u_k` of every vehicle, as bits.
    pub inputs_bits: Vec<[u64; 2]>,
    /// Order of the fleet set.
    pub order: u32,
    /// Generators of the fleet set.
    pub n_generators: u32,
    /// Constraints of the fleet set.
    pub n_constraints: u32,
    /// The node believes it is synchronized.
    pub in_sync: bool,
    /// Containment of the truth in the fleet set and of the own position in
    /// the own-position set, when checked: `inside`, `outside` or
    /// `undecided` (in real time the sets are checked after the run, so
    /// that the checks do not hold up the slot clock, and only the summary
    /// has them).
    pub contains: Option<String>,
    /// Bounds `[inner, outer]` on the area of the vehicle's own position set
    /// `[m²]`, when its set was checked (relative gap ≤ 5 %, ≤ 64 directions).
    pub own_area: Option<[f64; 2]>,
    /// The slot's events.
    pub events: EventCountsRecord,
    /// Wall time of the node's answer (`Node::respond`) `[µs]`.
    pub step_micros: u64,
    /// Wall time of its reduction after the answer (`Node::settle`) `[µs]`.
    pub settle_micros: u64,
}

/// [`EventCounts`] as logged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct EventCountsRecord {
    /// Skipped updates.
    pub faults: u32,
    /// Frames rejected because their tag does not verify.
    pub rejected_authentication: u32,
    /// Frames rejected for another reason.
    pub rejected_other: u32,
    /// Slots without the broadcaster's frame.
    pub missing: u32,
    /// Desynchronization events.
    pub desynchronized: u32,
    /// Resynchronization events.
    pub resynchronized: u32,
    /// Fallbacks.
    pub fallbacks: u32,
}

impl From<EventCounts> for EventCountsRecord {
    fn from(c: EventCounts) -> Self {
        EventCountsRecord {
            faults: c.faults,
            rejected_authentication: c.rejected_authentication,
            rejected_other: c.rejected_other,
            missing: c.missing,
            desynchronized: c.desynchronized,
            resynchronized: c.resynchronized,
            fallbacks: c.fallbacks,
        }
    }
}

/// One slot, as logged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlotRecord {
    /// The slot.
    pub k: u64,
    /// Its broadcaster (0-based).
    pub broadcaster: usize,
    /// The true positions after the slot's motion, as bits.
    pub truth_bits: Vec<[u64; 2]>,
    /// Every vehicle that reported, by index.
    pub vehicles: Vec<VehicleRecord>,
    /// All reporting vehicles hold bit-identical `x̂` and inputs.
    pub synchronized: bool,
    /// From the broadcaster's tick sent to the last report received `[µs]`.
    pub latency_micros: u64,
    /// From the broadcaster's answer (its frame is out) received to the last
    /// receiver's report received `[µs]`: the frame's hop and the receivers'
    /// steps.
    pub frame_to_receivers_micros: Option<u64>,
    /// Bytes of the broadcaster's frame (0: none).
    pub frame_bytes: usize,
    /// Real time: vehicles that missed their deadline in this slot.
    pub late: Vec<usize>,
}

/// CPU and memory of one process.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ProcessUse {
    /// The vehicle (`None`: the world).
    pub vehicle: Option<usize>,
    /// CPU time `[ms]`.
    pub cpu_ms: u64,
    /// Peak resident memory `[KiB]`.
    pub max_rss_kib: u64,
}

/// What a run ends with.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Summary {
    /// The run's observers (`ccg`, `cz`, `noncoop`): the first drives the
    /// vehicles, the others ran as shadow fleets. The rest of the summary is
    /// the driving fleet's, but for the shadow frame counts.
    pub observers: Vec<String>,
    /// Slots run.
    pub slots: u64,
    /// Vehicles that said hello before slot 1.
    pub started: Vec<usize>,
    /// Vehicles that never did.
    pub never_started: Vec<usize>,
    /// Vehicles declared lost (no report in time).
    pub lost: Vec<usize>,
    /// Vehicles restarted and rejoined mid-run.
    pub rejoined: Vec<usize>,
    /// Vehicles declared lost that had not come back when the run ended
    /// (exit status 4).
    #[serde(default)]
    pub lost_at_end: Vec<usize>,
    /// The signal that stopped the run before its last slot, if any.
    #[serde(default)]
    pub stopped_by: Option<i32>,
    /// Containment checks made (vehicle-slots).
    pub containment_checks: u64,
    /// Checks where the truth was certified outside a set.
    pub containment_outside: u64,
    /// Checks that were undecided (a boundary case).
    pub containment_undecided: u64,
    /// Per vehicle, the last own-position area bounds `(vehicle, [inner, outer])`.
    pub final_areas: Vec<(usize, [f64; 2])>,
    /// Slots where every reporting vehicle held the same `x̂` and inputs.
    pub synchronized_slots: u64,
    /// Slots where they differed while every one claimed to be in sync.
    pub unreported_desync: u64,
    /// Real time: vehicle-slots whose report missed the deadline.
    pub late_reports: u64,
    /// Events over all vehicles and slots.
    pub events: EventCountsRecord,
    /// Frames published on the fleet's frame keys.
    pub frames_published: u64,
    /// Frames published on the shadow fleets' frame keys.
    pub shadow_frames_published: u64,
    /// Payload bytes of those.
    pub shadow_frame_bytes_in: u64,
    /// Frame copies the link verdict delivered (on time, late or corrupted).
    pub frames_delivered: u64,
    /// Frame copies the link verdict lost.
    pub frames_lost: u64,
    /// Payload bytes of the frames published (each reaches every vehicle
    /// directly).
    pub frame_bytes_in: u64,
    /// Payload bytes of the presence pings.
    pub ping_bytes: u64,
    /// Payload bytes of the world's slot messages (measurements and link
    /// verdicts).
    pub sense_bytes: u64,
    /// Payload bytes of the vehicles' reports (hellos, reports, byes).
    pub report_bytes: u64,
    /// Of which the fleet sets in JSON.
    pub set_json_bytes: u64,
    /// Mean slot latency `[ms]`.
    pub mean_slot_ms: f64,
    /// Largest slot latency `[ms]`.
    pub max_slot_ms: f64,
    /// Mean `Node::step` time over all vehicle-slots `[ms]`.
    pub mean_step_ms: f64,
    /// Wall time of the run after the handshake `[s]`.
    pub wall_s: f64,
    /// CPU and memory of every process that reported.
    pub processes: Vec<ProcessUse>,
    /// Vehicles refused: their configuration fingerprints are not the
    /// world's (they are not members of the run and never start).
    pub refused: Vec<usize>,
    /// Control messages the world dropped (tag, sender, recipient or stale).
    pub control_rejected: u64,
    /// Control messages the vehicles dropped (as their byes report).
    pub vehicle_control_rejected: u64,
}

/// Prints the transport part of the end-of-run summary (what `scenarios
/// run` has no counterpart for: processes, bytes on the wire, latency).
pub fn print_summary(s: &Summary, n: usize) {
    crate::out!("== processes and transport ==");
    if s.observers.len() > 1 {
        crate::out!(
            "observers: {} driving, {} as shadow fleets (below: the driving fleet's, but for the shadow frames)",
            s.observers[0],
            s.observers[1..].join(", ")
        );
    }
    crate::out!(
        "slots {}  vehicles {} of {n} started{}{}",
        s.slots,
        s.started.len(),
        if s.never_started.is_empty() {
            String::new()
        } else {
            format!(", never started {:?}", s.never_started)
        },
        if s.lost.is_empty() {
            String::new()
        } else {
            format!(", lost {:?}", s.lost)
        }
    );
    crate::out!(
        "containment (fleet state in every node's set, own position in its own set): {} checks, {} outside, {} undecided",
        s.containment_checks,
        s.containment_outside,
        s.containment_undecided
    );
    crate::out!(
        "synchronization: {}/{} slots bit-identical, {} unreported desynchronizations, {} desync events",
        s.synchronized_slots,
        s.slots,
        s.unreported_desync,
        s.events.desynchronized
    );
    if !s.refused.is_empty() {
        crate::out!("refused (configuration not the world's): {:?}", s.refused);
    }
    crate::out!(
        "control messages dropped (tag, sender, recipient or replay): {} by the world, {} by the vehicles",
        s.control_rejected,
        s.vehicle_control_rejected
    );
    if s.late_reports > 0 {
        crate::out!("deadlines: {} late vehicle-slots", s.late_reports);
    }
    crate::out!(
        "faults: {} skipped updates, {} fallbacks; frames: {} published, {} delivered, {} lost by the link, {} missing, {} rejected (tag), {} rejected (other)",
        s.events.faults,
        s.events.fallbacks,
        s.frames_published,
        s.frames_delivered,
        s.frames_lost,
        s.events.missing,
        s.events.rejected_authentication,
        s.events.rejected_other
    );
    let slots = s.slots.max(1) as f64;
    if s.shadow_frames_published > 0 {
        crate::out!(
            "shadow fleets: {} frames published, {} bytes ({:.0} per slot)",
            s.shadow_frames_published,
            s.shadow_frame_bytes_in,
            s.shadow_frame_bytes_in as f64 / slots
        );
    }
    crate::out!(
        "bytes (payload): frames {} ({:.0} per slot, vehicle → vehicle), pings {}, world → vehicles {} ({:.0} per slot), vehicles → world {} (of which sets {}; {:.0} per slot without them)",
        s.frame_bytes_in,
        s.frame_bytes_in as f64 / slots,
        s.ping_bytes,
        s.sense_bytes,
        s.sense_bytes as f64 / slots,
        s.report_bytes,
        s.set_json_bytes,
        s.report_bytes.saturating_sub(s.set_json_bytes) as f64 / slots
    );
    crate::out!(
        "time: {:.2} s, slot latency mean {:.1} ms max {:.1} ms, node step mean {:.1} ms",
        s.wall_s,
        s.mean_slot_ms,
        s.max_slot_ms,
        s.mean_step_ms
    );
    for p in &s.processes {
        crate::out!(
            "process {}: cpu {} ms, peak rss {} KiB",
            p.vehicle
                .map_or("world".to_string(), |v| format!("vehicle {v}")),
            p.cpu_ms,
            p.max_rss_kib
        );
    }
}

/// The exit status a run's summary and record call for
/// ([`crate::exit`]): stopped by a signal, then a containment failure of
/// any observer, then a vehicle lost for good, else success.
pub fn exit_status(summary: &Summary, result: &scenarios::run::RunResult) -> crate::exit::Exit {
    use crate::exit::Exit;
    if let Some(s) = summary.stopped_by {
        Exit::Signal(s)
    } else if summary.containment_outside > 0
        || result.variants.iter().any(|v| !v.failures.is_empty())
    {
        Exit::Containment
    } else if !summary.lost_at_end.is_empty() {
        Exit::Lost
    } else {
        Exit::Success
    }
}
