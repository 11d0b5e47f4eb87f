//! The world ↔ vehicle messages and their byte encoding.
//!
//! A tiny hand-rolled little-endian encoding: every `f64` travels as its
//! 8 bytes, so the slot's measurements and the reported `x̂`, inputs and sets
//! cross the process boundary bit for bit (the lock-step run must reproduce
//! the in-process harness exactly). Each message starts with the magic byte
//! [`WIRE_MAGIC`], the version [`WIRE_VERSION`] and a tag. Decoding never
//! panics and rejects trailing bytes.
//!
//! Frames between vehicles do not pass through here: vehicles publish the
//! node's own bytes ([`coopnav::frame`]) and receive each other's directly.
//! The world only tells each receiver what the simulated radio did to the
//! slot's frame ([`Delivery`]).

use coopnav::{JoinPrior, Measurement, NodeEvent};

/// First byte of every world ↔ vehicle message.
pub const WIRE_MAGIC: u8 = 0xC7;
/// The layout this module writes and reads.
pub const WIRE_VERSION: u8 = 4;

const TAG_SLOT: u8 = 1;
const TAG_END: u8 = 2;
const TAG_HELLO: u8 = 3;
const TAG_REPORT: u8 = 4;
const TAG_BYE: u8 = 5;
const TAG_JOIN: u8 = 6;
const TAG_HEARD: u8 = 7;
const TAG_ANSWERED: u8 = 8;
const TAG_REFUSED: u8 = 9;
const TAG_REJOIN: u8 = 10;
const TAG_DECLINED: u8 = 11;

/// One slot's tick for a vehicle: what a [`crate::SlotSource`] yields, and
/// what the node is stepped with.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SlotTick {
    /// The slot `k ≥ 1`.
    pub k: u64,
    /// The vehicle's measurements of the slot, in the harness order.
    pub measurements: Vec<Measurement>,
    /// The frames that reached this vehicle in this slot.
    pub received: Vec<Vec<u8>>,
    /// Whether the world wants the node's fleet set in the report (for its
    /// containment check).
    pub want_set: bool,
    /// Everyone's applied inputs, when the fleet knows them (slot 1 of a
    /// launch at the reference velocity: [`coopnav::SlotInput::applied_inputs`]).
    pub applied_inputs: Option<Vec<[f64; 2]>>,
}

/// What the simulated radio did to the slot's frame on one receiver's link:
/// the world's own verdict type, drawn by [`coopnav_sim::World::begin_slot`]
/// and applied to the frame's bytes by [`Delivery::apply`] at the receiver.
/// On the wire: a tag byte (0 on time, 1 lost, 2 late, 3 corrupted), and for
/// a corrupted frame the byte index as a `u64` and the non-zero mask.
pub use coopnav_sim::Delivery;

/// The radio's verdict on the broadcaster's frame for one receiver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameVerdict {
    /// The broadcaster.
    pub sender: usize,
    /// CRC-32 of the frame it published ([`frame_crc`]): which frame on the
    /// sender's key the verdict is about.
    pub crc: u32,
    /// What the link did.
    pub delivery: Delivery,
}

/// One slot for a vehicle, as the world sends it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SlotMsg {
    /// The slot `k ≥ 1`.
    pub k: u64,
    /// The vehicle's measurements of the slot, in the harness order.
    pub measurements: Vec<Measurement>,
    /// The broadcaster's frame on this vehicle's link (`None`: the vehicle
    /// broadcasts, or the broadcaster sent nothing).
    pub frame: Option<FrameVerdict>,
    /// Whether the world wants the node's fleet set in the report.
    pub want_set: bool,
    /// The verdicts on the shadow fleets' frames (`shadows[f − 1]`: shadow
    /// fleet `f`), drawn once with the driving fleet's: the same link
    /// outcome, but a shadow frame drawn late is lost (as in
    /// [`coopnav_sim::SimFleet`]).
    pub shadows: Vec<Option<FrameVerdict>>,
    /// The driving fleet's applied inputs over `k − 1 → k`, for the shadow
    /// fleets ([`coopnav::SlotInput::applied_inputs`]); empty without
    /// shadows.
    pub applied: Vec<[f64; 2]>,
}

/// World → vehicle (`coopnav/<fleet>/sense/<vehicle>`).
#[derive(Debug, Clone, PartialEq)]
pub enum ToVehicle {
    /// Run this slot.
    Slot(SlotMsg),
    /// The run is over: report nothing more and exit.
    End,
    /// Join the running fleet with this prior ([`coopnav::Node::join`]): the
    /// first message a restarted vehicle gets.
    Join(JoinPrior),
    /// Join the running fleet with this prior, which the world drew for a
    /// vehicle that came back (or started late) without a plan: the vehicle
    /// may tighten it with what its state file proves
    /// ([`crate::vehicle::VehicleState::refine`]) before [`coopnav::Node::join`].
    Rejoin(JoinPrior),
    /// The world cannot take the vehicle (back) into the run, and says why
    /// (the paper mode, a vehicle outside the operating area). The vehicle
    /// exits with an error.
    Declined {
        /// Why, for the operator.
        reason: String,
    },
    /// The world refuses the vehicle: its configuration fingerprint is not
    /// the world's. The vehicle exits with an error.
    Refused {
        /// The world's configuration fingerprints, one per observer fleet
        /// ([`crate::vehicle::fingerprints`]).
        fingerprints: Vec<u64>,
    },
}

/// Counts of a slot's node events, by kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EventCounts {
    /// [`NodeEvent::Fault`]: skipped updates.
    pub faults: u32,
    /// [`NodeEvent::FrameRejected`] for a frame whose tag does not verify
    /// (forged, corrupted, of another fleet key, mission or configuration).
    pub rejected_authentication: u32,
    /// [`NodeEvent::FrameRejected`] for any other reason.
    pub rejected_other: u32,
    /// [`NodeEvent::MessageMissing`].
    pub missing: u32,
    /// [`NodeEvent::FrameWithheld`]: the node's own frame failed its
    /// self-check and was not sent.
    pub withheld: u32,
    /// [`NodeEvent::Desynchronized`].
    pub desynchronized: u32,
    /// [`NodeEvent::Resynchronized`].
    pub resynchronized: u32,
    /// [`NodeEvent::Fallback`].
    pub fallbacks: u32,
    /// [`NodeEvent::Reduced`].
    pub reductions: u32,
    /// [`NodeEvent::Reacquired`].
    pub reacquisitions: u32,
    /// [`NodeEvent::Replayed`].
    pub replays: u32,
    /// Slots re-run by those replays.
    pub replayed_slots: u32,
    /// [`NodeEvent::Broadcast`].
    pub broadcasts: u32,
    /// Bytes of those broadcasts.
    pub broadcast_bytes: u32,
}

/// A [`NodeEvent::Fault`], as reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FaultNote {
    /// The slot.
    pub k: u64,
    /// [`coopnav::FaultSource`]: 0 message, 1 range–bearing, 2 position, 3 replay.
    pub source: u8,
    /// Whether emptiness was certified.
    pub certified: bool,
}

impl FaultNote {
    /// The faults among `events`.
    pub fn of(events: &[NodeEvent]) -> Vec<FaultNote> {
        events
            .iter()
            .filter_map(|e| match e {
                NodeEvent::Fault {
                    k,
                    source,
                    certified,
                } => Some(FaultNote {
                    k: *k,
                    source: match source {
                        coopnav::FaultSource::Message => 0,
                        coopnav::FaultSource::RangeBearing => 1,
                        coopnav::FaultSource::Position => 2,
                        coopnav::FaultSource::Replay => 3,
                    },
                    certified: *certified,
                }),
                _ => None,
            })
            .collect()
    }

    /// The source as `scenarios` names it.
    pub fn source_name(&self) -> &'static str {
        match self.source {
            0 => "message",
            1 => "range_bearing",
            2 => "position",
            _ => "replay",
        }
    }
}

impl EventCounts {
    /// Counts `events` by kind.
    pub fn of(events: &[NodeEvent]) -> EventCounts {
        let mut c = EventCounts::default();
        for e in events {
            match e {
                NodeEvent::Fault { .. } => c.faults += 1,
                NodeEvent::FrameRejected { reason, .. } => {
                    if matches!(reason, coopnav::frame::RejectReason::Authentication) {
                        c.rejected_authentication += 1;
                    } else {
                        c.rejected_other += 1;
                    }
                }
                NodeEvent::MessageMissing { .. } => c.missing += 1,
                NodeEvent::FrameWithheld { .. } => c.withheld += 1,
                NodeEvent::Desynchronized { .. } => c.desynchronized += 1,
                NodeEvent::Resynchronized { .. } => c.resynchronized += 1,
                NodeEvent::Fallback { .. } => c.fallbacks += 1,
                NodeEvent::Reduced { .. } => c.reductions += 1,
                NodeEvent::Reacquired { .. } => c.reacquisitions += 1,
                NodeEvent::Replayed { slots, .. } => {
                    c.replays += 1;
                    c.replayed_slots += u32::try_from(*slots).unwrap_or(u32::MAX);
                }
                NodeEvent::Broadcast { bytes } => {
                    c.broadcasts += 1;
                    c.broadcast_bytes += u32::try_from(*bytes).unwrap_or(u32::MAX);
                }
            }
        }
        c
    }

    /// Adds `other` to these counts.
    pub fn add(&mut self, other: &EventCounts) {
        self.faults += other.faults;
        self.rejected_authentication += other.rejected_authentication;
        self.rejected_other += other.rejected_other;
        self.missing += other.missing;
        self.withheld += other.withheld;
        self.desynchronized += other.desynchronized;
        self.resynchronized += other.resynchronized;
        self.fallbacks += other.fallbacks;
        self.reductions += other.reductions;
        self.reacquisitions += other.reacquisitions;
        self.replays += other.replays;
        self.replayed_slots += other.replayed_slots;
        self.broadcasts += other.broadcasts;
        self.broadcast_bytes += other.broadcast_bytes;
    }

    fn as_array(&self) -> [u32; 14] {
        [
            self.faults,
            self.rejected_authentication,
            self.rejected_other,
            self.missing,
            self.desynchronized,
            self.resynchronized,
            self.fallbacks,
            self.reductions,
            self.reacquisitions,
            self.replays,
            self.replayed_slots,
            self.broadcasts,
            self.broadcast_bytes,
            self.withheld,
        ]
    }

    fn from_array(a: [u32; 14]) -> EventCounts {
        EventCounts {
            faults: a[0],
            rejected_authentication: a[1],
            rejected_other: a[2],
            missing: a[3],
            desynchronized: a[4],
            resynchronized: a[5],
            fallbacks: a[6],
            reductions: a[7],
            reacquisitions: a[8],
            replays: a[9],
            replayed_slots: a[10],
            broadcasts: a[11],
            broadcast_bytes: a[12],
            withheld: a[13],
        }
    }
}

/// What a vehicle reports after stepping slot `k`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VehicleReport {
    /// The slot.
    pub k: u64,
    /// The vehicle (0-based).
    pub vehicle: usize,
    /// The observer's fleet: 0 the driving one, `f ≥ 1` shadow fleet `f`.
    pub fleet: u8,
    /// The input `u_k^i` the vehicle applies over `k → k+1`.
    pub input: [f64; 2],
    /// The node's `x̂_k`.
    pub x_hat: Vec<[f64; 2]>,
    /// The node's inputs `u_k` of every vehicle.
    pub inputs: Vec<[f64; 2]>,
    /// [`coopnav::Node::in_sync`].
    pub in_sync: bool,
    /// Order of the fleet set.
    pub order: u32,
    /// Generators of the fleet set.
    pub n_generators: u32,
    /// Constraints of the fleet set.
    pub n_constraints: u32,
    /// CRC-32 (the last 4 bytes) of the frame the vehicle published on its
    /// frame key this slot, if it broadcast.
    pub frame_crc: Option<u32>,
    /// The slot's events, counted.
    pub events: EventCounts,
    /// The slot's faults.
    pub faults: Vec<FaultNote>,
    /// The peers whose frames reach this vehicle (see [`ToWorld::Heard`]).
    pub heard: Vec<(usize, u32)>,
    /// Wall time of `Node::respond` (the slot's answer) `[µs]`.
    pub step_micros: u64,
    /// Wall time of `Node::settle` (the reduction after the answer) `[µs]`.
    pub settle_micros: u64,
    /// The fleet set in the `ccg_core::json` layout, when the world asked.
    pub set_json: Option<Vec<u8>>,
}

/// Vehicle → world (`coopnav/<fleet>/input/<vehicle>`).
#[derive(Debug, Clone, PartialEq)]
pub enum ToWorld {
    /// Sent until the first slot arrives: the vehicle is up.
    Hello {
        /// The vehicle (0-based).
        vehicle: usize,
        /// The configuration fingerprint of each of its observer fleets
        /// ([`crate::vehicle::fingerprints`]: the driving one, then the
        /// shadows); the world refuses a vehicle whose list is not its own.
        fingerprints: Vec<u64>,
        /// Which incarnation of the vehicle this process is (its process id
        /// mixed with its start time: a restarted vehicle differs from its
        /// predecessor, on any machine).
        incarnation: u32,
        /// The peers heard so far (see [`ToWorld::Heard`]).
        heard: Vec<(usize, u32)>,
    },
    /// The peers (vehicle, incarnation) whose presence pings reached this
    /// vehicle: their frames reach it too. Sent whenever the set grows.
    Heard {
        /// The vehicle (0-based).
        vehicle: usize,
        /// `(vehicle, incarnation)` of every peer heard.
        heard: Vec<(usize, u32)>,
    },
    /// The broadcaster has answered its slot (`Node::respond`) and
    /// published its frame; its report follows after the reduction.
    Answered {
        /// The slot.
        k: u64,
        /// The vehicle (0-based).
        vehicle: usize,
        /// CRC-32 of the frame it published ([`frame_crc`]), if any.
        frame_crc: Option<u32>,
        /// The same for every shadow fleet (`shadow_crcs[f − 1]`).
        shadow_crcs: Vec<Option<u32>>,
    },
    /// One slot's report.
    Report(Box<VehicleReport>),
    /// Sent once after [`ToVehicle::End`]: what the process used.
    Bye {
        /// The vehicle (0-based).
        vehicle: usize,
        /// Slots the node ran.
        slots: u64,
        /// CPU time of the process (user + system) `[ms]`.
        cpu_ms: u64,
        /// Peak resident memory of the process `[KiB]`.
        max_rss_kib: u64,
        /// Control messages it dropped (tag, sender, recipient or stale;
        /// [`crate::control::Opener`]).
        control_rejected: u64,
    },
}

/// The CRC-32 a frame carries in its last 4 bytes (`None` if too short).
pub fn frame_crc(frame: &[u8]) -> Option<u32> {
    let tail = frame.get(frame.len().checked_sub(4)?..)?;
    Some(u32::from_le_bytes([tail[0], tail[1], tail[2], tail[3]]))
}

mod codec;
#[cfg(test)]
mod tests;
