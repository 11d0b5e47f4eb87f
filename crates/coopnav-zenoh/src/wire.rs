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

use ccg_core::measure::RangeBearing;
use coopnav::{JoinPrior, Measurement, NodeEvent};

use crate::error::{Error, Result};

/// First byte of every world ↔ vehicle message.
pub const WIRE_MAGIC: u8 = 0xC7;
/// The layout this module writes and reads.
pub const WIRE_VERSION: u8 = 2;

const TAG_SLOT: u8 = 1;
const TAG_END: u8 = 2;
const TAG_HELLO: u8 = 3;
const TAG_REPORT: u8 = 4;
const TAG_BYE: u8 = 5;
const TAG_JOIN: u8 = 6;
const TAG_HEARD: u8 = 7;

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

/// What the simulated radio did to the slot's frame on one receiver's link,
/// drawn as [`coopnav::sim::SimFleet`] draws it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Delivery {
    /// Delivered intact in this slot.
    OnTime,
    /// Lost.
    Lost,
    /// Delivered in the next slot.
    Late,
    /// Delivered with byte `at % len` XOR-ed with `mask`.
    Corrupted {
        /// Byte index (taken modulo the frame length).
        at: u64,
        /// Non-zero XOR mask.
        mask: u8,
    },
}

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
}

/// Counts of a slot's node events, by kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EventCounts {
    /// [`NodeEvent::Fault`]: skipped updates.
    pub faults: u32,
    /// [`NodeEvent::FrameRejected`] for a frame of another fleet.
    pub rejected_other_fleet: u32,
    /// [`NodeEvent::FrameRejected`] for any other reason.
    pub rejected_other: u32,
    /// [`NodeEvent::MessageMissing`].
    pub missing: u32,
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
                    if matches!(reason, coopnav::frame::RejectReason::OtherFleet { .. }) {
                        c.rejected_other_fleet += 1;
                    } else {
                        c.rejected_other += 1;
                    }
                }
                NodeEvent::MessageMissing { .. } => c.missing += 1,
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
        self.rejected_other_fleet += other.rejected_other_fleet;
        self.rejected_other += other.rejected_other;
        self.missing += other.missing;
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

    fn as_array(&self) -> [u32; 13] {
        [
            self.faults,
            self.rejected_other_fleet,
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
        ]
    }

    fn from_array(a: [u32; 13]) -> EventCounts {
        EventCounts {
            faults: a[0],
            rejected_other_fleet: a[1],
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
    /// Wall time of `Node::step` `[µs]`.
    pub step_micros: u64,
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
        /// Its configuration's frame fingerprint ([`coopnav::frame::fingerprint`]).
        fingerprint: u32,
        /// Its OS process id: which incarnation of the vehicle this is.
        pid: u32,
        /// The peers heard so far (see [`ToWorld::Heard`]).
        heard: Vec<(usize, u32)>,
    },
    /// The peers (vehicle, process id) whose presence pings reached this
    /// vehicle: their frames reach it too. Sent whenever the set grows.
    Heard {
        /// The vehicle (0-based).
        vehicle: usize,
        /// `(vehicle, pid)` of every peer heard.
        heard: Vec<(usize, u32)>,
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
    },
}

/// Byte writer.
#[derive(Default)]
struct W(Vec<u8>);

impl W {
    fn new(tag: u8) -> W {
        W(vec![WIRE_MAGIC, WIRE_VERSION, tag])
    }
    fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn len(&mut self, n: usize) {
        self.u32(u32::try_from(n).unwrap_or(u32::MAX));
    }
    fn bytes(&mut self, b: &[u8]) {
        self.len(b.len());
        self.0.extend_from_slice(b);
    }
    fn pairs(&mut self, v: &[[f64; 2]]) {
        self.len(v.len());
        for p in v {
            self.f64(p[0]);
            self.f64(p[1]);
        }
    }
    fn heard(&mut self, h: &[(usize, u32)]) {
        self.len(h.len());
        for (v, pid) in h {
            self.u8(vehicle_byte(*v));
            self.u32(*pid);
        }
    }
}

/// Byte reader that never reads past the end.
struct R<'a> {
    what: &'static str,
    b: &'a [u8],
    at: usize,
}

impl<'a> R<'a> {
    fn err(&self, reason: impl Into<String>) -> Error {
        Error::Decode {
            what: self.what,
            reason: reason.into(),
        }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8]> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.b.len())
            .ok_or_else(|| {
                self.err(format!(
                    "needs {n} bytes at offset {}, has {}",
                    self.at,
                    self.b.len()
                ))
            })?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> Result<u32> {
        let mut a = [0; 4];
        a.copy_from_slice(self.take(4)?);
        Ok(u32::from_le_bytes(a))
    }
    fn u64(&mut self) -> Result<u64> {
        let mut a = [0; 8];
        a.copy_from_slice(self.take(8)?);
        Ok(u64::from_le_bytes(a))
    }
    fn f64(&mut self) -> Result<f64> {
        Ok(f64::from_bits(self.u64()?))
    }
    /// A length that must fit in the remaining bytes at `unit` bytes per item.
    fn len(&mut self, unit: usize) -> Result<usize> {
        let n = self.u32()? as usize;
        let left = self.b.len() - self.at;
        if n.saturating_mul(unit.max(1)) > left {
            return Err(self.err(format!("{n} items of {unit} bytes, {left} bytes left")));
        }
        Ok(n)
    }
    fn bytes(&mut self) -> Result<Vec<u8>> {
        let n = self.len(1)?;
        Ok(self.take(n)?.to_vec())
    }
    fn pairs(&mut self) -> Result<Vec<[f64; 2]>> {
        let n = self.len(16)?;
        (0..n).map(|_| Ok([self.f64()?, self.f64()?])).collect()
    }
    fn bool(&mut self) -> Result<bool> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(self.err(format!("boolean byte {b}"))),
        }
    }
    fn vehicle(&mut self) -> Result<usize> {
        Ok(usize::from(self.u8()?))
    }
    fn heard(&mut self) -> Result<Vec<(usize, u32)>> {
        let n = self.len(5)?;
        (0..n).map(|_| Ok((self.vehicle()?, self.u32()?))).collect()
    }
    fn header(what: &'static str, b: &'a [u8]) -> Result<(R<'a>, u8)> {
        let mut r = R { what, b, at: 0 };
        let magic = r.u8()?;
        let version = r.u8()?;
        if magic != WIRE_MAGIC || version != WIRE_VERSION {
            return Err(r.err(format!(
                "magic {magic:#04x} version {version}, expected {WIRE_MAGIC:#04x} version {WIRE_VERSION}"
            )));
        }
        let tag = r.u8()?;
        Ok((r, tag))
    }
    fn finish(&self) -> Result<()> {
        if self.at == self.b.len() {
            Ok(())
        } else {
            Err(self.err(format!("{} trailing bytes", self.b.len() - self.at)))
        }
    }
}

fn vehicle_byte(v: usize) -> u8 {
    u8::try_from(v).unwrap_or(u8::MAX)
}

fn put_measurement(w: &mut W, m: &Measurement) {
    match *m {
        Measurement::RangeBearingTo { other, y } => {
            w.u8(0);
            w.u8(vehicle_byte(other));
            w.f64(y.range);
            w.f64(y.bearing);
        }
        Measurement::RangeBearingOwn { y } => {
            w.u8(1);
            w.f64(y.range);
            w.f64(y.bearing);
        }
        Measurement::Position { y } => {
            w.u8(2);
            w.f64(y[0]);
            w.f64(y[1]);
        }
        Measurement::RelativePosition { other, y } => {
            w.u8(3);
            w.u8(vehicle_byte(other));
            w.f64(y[0]);
            w.f64(y[1]);
        }
    }
}

fn get_measurement(r: &mut R<'_>) -> Result<Measurement> {
    Ok(match r.u8()? {
        0 => {
            let other = r.vehicle()?;
            let y = RangeBearing {
                range: r.f64()?,
                bearing: r.f64()?,
            };
            Measurement::RangeBearingTo { other, y }
        }
        1 => Measurement::RangeBearingOwn {
            y: RangeBearing {
                range: r.f64()?,
                bearing: r.f64()?,
            },
        },
        2 => Measurement::Position {
            y: [r.f64()?, r.f64()?],
        },
        3 => {
            let other = r.vehicle()?;
            Measurement::RelativePosition {
                other,
                y: [r.f64()?, r.f64()?],
            }
        }
        t => return Err(r.err(format!("measurement tag {t}"))),
    })
}

impl ToVehicle {
    /// Encodes the message.
    pub fn encode(&self) -> Vec<u8> {
        match self {
            ToVehicle::End => W::new(TAG_END).0,
            ToVehicle::Join(p) => {
                let mut w = W::new(TAG_JOIN);
                w.u64(p.k);
                w.len(p.boxes.len());
                for (c, r) in &p.boxes {
                    w.f64(c[0]);
                    w.f64(c[1]);
                    w.f64(*r);
                }
                w.f64(p.own_input[0]);
                w.f64(p.own_input[1]);
                w.0
            }
            ToVehicle::Slot(t) => {
                let mut w = W::new(TAG_SLOT);
                w.u64(t.k);
                w.u8(u8::from(t.want_set));
                w.len(t.measurements.len());
                for m in &t.measurements {
                    put_measurement(&mut w, m);
                }
                match t.frame {
                    None => w.u8(0),
                    Some(v) => {
                        w.u8(1);
                        w.u8(vehicle_byte(v.sender));
                        w.u32(v.crc);
                        match v.delivery {
                            Delivery::OnTime => w.u8(0),
                            Delivery::Lost => w.u8(1),
                            Delivery::Late => w.u8(2),
                            Delivery::Corrupted { at, mask } => {
                                w.u8(3);
                                w.u64(at);
                                w.u8(mask);
                            }
                        }
                    }
                }
                w.0
            }
        }
    }

    /// Decodes a message. Never panics.
    ///
    /// # Errors
    /// [`Error::Decode`] for anything but a complete message of this layout.
    pub fn decode(bytes: &[u8]) -> Result<ToVehicle> {
        let (mut r, tag) = R::header("world → vehicle", bytes)?;
        let msg = match tag {
            TAG_END => ToVehicle::End,
            TAG_JOIN => {
                let k = r.u64()?;
                let nb = r.len(24)?;
                let boxes = (0..nb)
                    .map(|_| Ok(([r.f64()?, r.f64()?], r.f64()?)))
                    .collect::<Result<_>>()?;
                let own_input = [r.f64()?, r.f64()?];
                ToVehicle::Join(JoinPrior {
                    k,
                    boxes,
                    own_input,
                })
            }
            TAG_SLOT => {
                let k = r.u64()?;
                let want_set = r.bool()?;
                let nm = r.len(17)?;
                let measurements = (0..nm)
                    .map(|_| get_measurement(&mut r))
                    .collect::<Result<_>>()?;
                let frame = if r.bool()? {
                    let sender = r.vehicle()?;
                    let crc = r.u32()?;
                    let delivery = match r.u8()? {
                        0 => Delivery::OnTime,
                        1 => Delivery::Lost,
                        2 => Delivery::Late,
                        3 => Delivery::Corrupted {
                            at: r.u64()?,
                            mask: r.u8()?,
                        },
                        t => return Err(r.err(format!("delivery tag {t}"))),
                    };
                    Some(FrameVerdict {
                        sender,
                        crc,
                        delivery,
                    })
                } else {
                    None
                };
                ToVehicle::Slot(SlotMsg {
                    k,
                    measurements,
                    frame,
                    want_set,
                })
            }
            t => return Err(r.err(format!("tag {t}"))),
        };
        r.finish()?;
        Ok(msg)
    }
}

impl ToWorld {
    /// Encodes the message.
    pub fn encode(&self) -> Vec<u8> {
        match self {
            ToWorld::Hello {
                vehicle,
                fingerprint,
                pid,
                heard,
            } => {
                let mut w = W::new(TAG_HELLO);
                w.u8(vehicle_byte(*vehicle));
                w.u32(*fingerprint);
                w.u32(*pid);
                w.heard(heard);
                w.0
            }
            ToWorld::Heard { vehicle, heard } => {
                let mut w = W::new(TAG_HEARD);
                w.u8(vehicle_byte(*vehicle));
                w.heard(heard);
                w.0
            }
            ToWorld::Bye {
                vehicle,
                slots,
                cpu_ms,
                max_rss_kib,
            } => {
                let mut w = W::new(TAG_BYE);
                w.u8(vehicle_byte(*vehicle));
                w.u64(*slots);
                w.u64(*cpu_ms);
                w.u64(*max_rss_kib);
                w.0
            }
            ToWorld::Report(rep) => {
                let mut w = W::new(TAG_REPORT);
                w.u64(rep.k);
                w.u8(vehicle_byte(rep.vehicle));
                w.f64(rep.input[0]);
                w.f64(rep.input[1]);
                w.pairs(&rep.x_hat);
                w.pairs(&rep.inputs);
                w.u8(u8::from(rep.in_sync));
                w.u32(rep.order);
                w.u32(rep.n_generators);
                w.u32(rep.n_constraints);
                match rep.frame_crc {
                    None => w.u8(0),
                    Some(c) => {
                        w.u8(1);
                        w.u32(c);
                    }
                }
                for c in rep.events.as_array() {
                    w.u32(c);
                }
                w.len(rep.faults.len());
                for f in &rep.faults {
                    w.u64(f.k);
                    w.u8(f.source);
                    w.u8(u8::from(f.certified));
                }
                w.heard(&rep.heard);
                w.u64(rep.step_micros);
                match &rep.set_json {
                    None => w.u8(0),
                    Some(s) => {
                        w.u8(1);
                        w.bytes(s);
                    }
                }
                w.0
            }
        }
    }

    /// Decodes a message. Never panics.
    ///
    /// # Errors
    /// [`Error::Decode`] for anything but a complete message of this layout.
    pub fn decode(bytes: &[u8]) -> Result<ToWorld> {
        let (mut r, tag) = R::header("vehicle → world", bytes)?;
        let msg = match tag {
            TAG_HELLO => ToWorld::Hello {
                vehicle: r.vehicle()?,
                fingerprint: r.u32()?,
                pid: r.u32()?,
                heard: r.heard()?,
            },
            TAG_HEARD => ToWorld::Heard {
                vehicle: r.vehicle()?,
                heard: r.heard()?,
            },
            TAG_BYE => ToWorld::Bye {
                vehicle: r.vehicle()?,
                slots: r.u64()?,
                cpu_ms: r.u64()?,
                max_rss_kib: r.u64()?,
            },
            TAG_REPORT => {
                let k = r.u64()?;
                let vehicle = r.vehicle()?;
                let input = [r.f64()?, r.f64()?];
                let x_hat = r.pairs()?;
                let inputs = r.pairs()?;
                let in_sync = r.bool()?;
                let order = r.u32()?;
                let n_generators = r.u32()?;
                let n_constraints = r.u32()?;
                let frame_crc = if r.bool()? { Some(r.u32()?) } else { None };
                let mut a = [0u32; 13];
                for v in &mut a {
                    *v = r.u32()?;
                }
                let events = EventCounts::from_array(a);
                let nf = r.len(10)?;
                let faults = (0..nf)
                    .map(|_| {
                        Ok(FaultNote {
                            k: r.u64()?,
                            source: r.u8()?,
                            certified: r.bool()?,
                        })
                    })
                    .collect::<Result<_>>()?;
                let heard = r.heard()?;
                let step_micros = r.u64()?;
                let set_json = if r.bool()? { Some(r.bytes()?) } else { None };
                ToWorld::Report(Box::new(VehicleReport {
                    k,
                    vehicle,
                    input,
                    x_hat,
                    inputs,
                    in_sync,
                    order,
                    n_generators,
                    n_constraints,
                    frame_crc,
                    events,
                    faults,
                    heard,
                    step_micros,
                    set_json,
                }))
            }
            t => return Err(r.err(format!("tag {t}"))),
        };
        r.finish()?;
        Ok(msg)
    }
}

/// The CRC-32 a frame carries in its last 4 bytes (`None` if too short).
pub fn frame_crc(frame: &[u8]) -> Option<u32> {
    let tail = frame.get(frame.len().checked_sub(4)?..)?;
    Some(u32::from_le_bytes([tail[0], tail[1], tail[2], tail[3]]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_round_trip_bit_for_bit() {
        let tick = ToVehicle::Slot(SlotMsg {
            k: 9,
            measurements: vec![
                Measurement::RangeBearingTo {
                    other: 2,
                    y: RangeBearing {
                        range: 0.1 + 0.2,
                        bearing: -1.0e-300,
                    },
                },
                Measurement::Position {
                    y: [f64::MIN_POSITIVE, -0.0],
                },
                Measurement::RelativePosition {
                    other: 1,
                    y: [1.0, 2.0],
                },
                Measurement::RangeBearingOwn {
                    y: RangeBearing {
                        range: 3.0,
                        bearing: 0.5,
                    },
                },
            ],
            frame: Some(FrameVerdict {
                sender: 2,
                crc: 0xFEED_F00D,
                delivery: Delivery::Corrupted {
                    at: u64::MAX,
                    mask: 0x81,
                },
            }),
            want_set: true,
        });
        let b = tick.encode();
        assert_eq!(ToVehicle::decode(&b).ok(), Some(tick));
        for delivery in [Delivery::OnTime, Delivery::Lost, Delivery::Late] {
            let t = ToVehicle::Slot(SlotMsg {
                k: 2,
                frame: Some(FrameVerdict {
                    sender: 0,
                    crc: 1,
                    delivery,
                }),
                ..SlotMsg::default()
            });
            assert_eq!(ToVehicle::decode(&t.encode()).ok(), Some(t));
        }
        let join = ToVehicle::Join(JoinPrior {
            k: 6,
            boxes: vec![([1.0, -2.0], 0.5), ([3.0, 4.0], 100.0)],
            own_input: [0.3, -0.0],
        });
        assert_eq!(ToVehicle::decode(&join.encode()).ok(), Some(join));
        let rep = ToWorld::Report(Box::new(VehicleReport {
            k: 3,
            vehicle: 1,
            input: [0.25, -0.125],
            x_hat: vec![[1.0, 2.0]; 4],
            inputs: vec![[0.1, 0.3]; 4],
            in_sync: true,
            order: 7,
            n_generators: 56,
            n_constraints: 12,
            frame_crc: Some(0xDEAD_BEEF),
            events: EventCounts {
                missing: 1,
                broadcast_bytes: 192,
                ..EventCounts::default()
            },
            faults: vec![FaultNote {
                k: 3,
                source: 1,
                certified: true,
            }],
            heard: vec![(0, 17), (2, 99)],
            step_micros: 1234,
            set_json: Some(b"{}".to_vec()),
        }));
        assert_eq!(ToWorld::decode(&rep.encode()).ok(), Some(rep));
        let hello = ToWorld::Hello {
            vehicle: 3,
            fingerprint: 42,
            pid: 7,
            heard: vec![(1, 5)],
        };
        assert_eq!(ToWorld::decode(&hello.encode()).ok(), Some(hello));
        let heard = ToWorld::Heard {
            vehicle: 1,
            heard: vec![(0, 5), (3, 6)],
        };
        assert_eq!(ToWorld::decode(&heard.encode()).ok(), Some(heard));
        let bye = ToWorld::Bye {
            vehicle: 2,
            slots: 8,
            cpu_ms: 120,
            max_rss_kib: 4096,
        };
        assert_eq!(ToWorld::decode(&bye.encode()).ok(), Some(bye));
    }

    #[test]
    fn garbage_is_an_error_not_a_panic() {
        let good = ToVehicle::Slot(SlotMsg {
            k: 1,
            frame: Some(FrameVerdict {
                sender: 1,
                crc: 7,
                delivery: Delivery::Late,
            }),
            ..SlotMsg::default()
        })
        .encode();
        for cut in 0..good.len() {
            assert!(ToVehicle::decode(&good[..cut]).is_err());
            assert!(ToWorld::decode(&good[..cut]).is_err());
        }
        let mut long = good.clone();
        long.push(0);
        assert!(ToVehicle::decode(&long).is_err());
        // A length field claiming more than is there.
        let mut huge = W::new(TAG_SLOT);
        huge.u64(1);
        huge.u8(0);
        huge.u32(u32::MAX);
        assert!(ToVehicle::decode(&huge.0).is_err());
        let mut hello = W::new(TAG_HELLO);
        hello.u8(0);
        hello.u32(0);
        hello.u32(0);
        hello.u32(u32::MAX);
        assert!(ToWorld::decode(&hello.0).is_err());
    }
}
