//! The byte layout of the world ↔ vehicle messages: little-endian, every
//! `f64` as its 8 bytes, lengths as `u32`; decoding never panics and rejects
//! trailing bytes.

use ccg_core::measure::RangeBearing;
use coopnav::{JoinPrior, Measurement};

use super::*;
use crate::error::{Error, Result};

/// Byte writer.
#[derive(Default)]
pub(super) struct W(pub(super) Vec<u8>);

impl W {
    pub(super) fn new(tag: u8) -> W {
        W(vec![WIRE_MAGIC, WIRE_VERSION, tag])
    }
    pub(super) fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    pub(super) fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub(super) fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub(super) fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    pub(super) fn len(&mut self, n: usize) {
        self.u32(u32::try_from(n).unwrap_or(u32::MAX));
    }
    pub(super) fn bytes(&mut self, b: &[u8]) {
        self.len(b.len());
        self.0.extend_from_slice(b);
    }
    pub(super) fn pairs(&mut self, v: &[[f64; 2]]) {
        self.len(v.len());
        for p in v {
            self.f64(p[0]);
            self.f64(p[1]);
        }
    }
    pub(super) fn u64s(&mut self, v: &[u64]) {
        self.len(v.len());
        for x in v {
            self.u64(*x);
        }
    }
    pub(super) fn heard(&mut self, h: &[(usize, u32)]) {
        self.len(h.len());
        for (v, incarnation) in h {
            self.u8(vehicle_byte(*v));
            self.u32(*incarnation);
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
    fn u64s(&mut self) -> Result<Vec<u64>> {
        let n = self.len(8)?;
        (0..n).map(|_| self.u64()).collect()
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

fn put_crc(w: &mut W, crc: Option<u32>) {
    match crc {
        None => w.u8(0),
        Some(c) => {
            w.u8(1);
            w.u32(c);
        }
    }
}

fn get_crc(r: &mut R<'_>) -> Result<Option<u32>> {
    Ok(if r.bool()? { Some(r.u32()?) } else { None })
}

fn put_verdict(w: &mut W, v: Option<&FrameVerdict>) {
    match v {
        None => w.u8(0),
        Some(v) => {
            w.u8(1);
            w.u8(vehicle_byte(v.sender));
            w.u32(v.crc);
            match v.delivery {
                Delivery::OnTime => w.u8(0),
                Delivery::Lost => w.u8(1),
                Delivery::Late => w.u8(2),
                Delivery::Corrupted(at, mask) => {
                    w.u8(3);
                    w.u64(at as u64);
                    w.u8(mask);
                }
            }
        }
    }
}

fn get_verdict(r: &mut R<'_>) -> Result<Option<FrameVerdict>> {
    if !r.bool()? {
        return Ok(None);
    }
    let sender = r.vehicle()?;
    let crc = r.u32()?;
    let delivery = match r.u8()? {
        0 => Delivery::OnTime,
        1 => Delivery::Lost,
        2 => Delivery::Late,
        3 => {
            let at = r.u64()?;
            let at = usize::try_from(at).map_err(|_| r.err(format!("byte index {at}")))?;
            Delivery::Corrupted(at, r.u8()?)
        }
        t => return Err(r.err(format!("delivery tag {t}"))),
    };
    Ok(Some(FrameVerdict {
        sender,
        crc,
        delivery,
    }))
}

impl ToVehicle {
    /// Encodes the message.
    pub fn encode(&self) -> Vec<u8> {
        match self {
            ToVehicle::End => W::new(TAG_END).0,
            ToVehicle::Refused { fingerprints } => {
                let mut w = W::new(TAG_REFUSED);
                w.u64s(fingerprints);
                w.0
            }
            ToVehicle::Declined { reason } => {
                let mut w = W::new(TAG_DECLINED);
                w.bytes(reason.as_bytes());
                w.0
            }
            ToVehicle::Join(p) | ToVehicle::Rejoin(p) => {
                let tag = if matches!(self, ToVehicle::Join(_)) {
                    TAG_JOIN
                } else {
                    TAG_REJOIN
                };
                let mut w = W::new(tag);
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
                put_verdict(&mut w, t.frame.as_ref());
                w.len(t.shadows.len());
                for v in &t.shadows {
                    put_verdict(&mut w, v.as_ref());
                }
                w.pairs(&t.applied);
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
            TAG_REFUSED => ToVehicle::Refused {
                fingerprints: r.u64s()?,
            },
            TAG_DECLINED => ToVehicle::Declined {
                reason: String::from_utf8_lossy(&r.bytes()?).into_owned(),
            },
            TAG_JOIN | TAG_REJOIN => {
                let k = r.u64()?;
                let nb = r.len(24)?;
                let boxes = (0..nb)
                    .map(|_| Ok(([r.f64()?, r.f64()?], r.f64()?)))
                    .collect::<Result<_>>()?;
                let own_input = [r.f64()?, r.f64()?];
                let prior = JoinPrior {
                    k,
                    boxes,
                    own_input,
                };
                if tag == TAG_JOIN {
                    ToVehicle::Join(prior)
                } else {
                    ToVehicle::Rejoin(prior)
                }
            }
            TAG_SLOT => {
                let k = r.u64()?;
                let want_set = r.bool()?;
                let nm = r.len(17)?;
                let measurements = (0..nm)
                    .map(|_| get_measurement(&mut r))
                    .collect::<Result<_>>()?;
                let frame = get_verdict(&mut r)?;
                let ns = r.len(1)?;
                let shadows = (0..ns)
                    .map(|_| get_verdict(&mut r))
                    .collect::<Result<_>>()?;
                let applied = r.pairs()?;
                ToVehicle::Slot(SlotMsg {
                    k,
                    measurements,
                    frame,
                    want_set,
                    shadows,
                    applied,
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
                fingerprints,
                incarnation,
                heard,
            } => {
                let mut w = W::new(TAG_HELLO);
                w.u8(vehicle_byte(*vehicle));
                w.u64s(fingerprints);
                w.u32(*incarnation);
                w.heard(heard);
                w.0
            }
            ToWorld::Answered {
                k,
                vehicle,
                frame_crc,
                shadow_crcs,
            } => {
                let mut w = W::new(TAG_ANSWERED);
                w.u64(*k);
                w.u8(vehicle_byte(*vehicle));
                put_crc(&mut w, *frame_crc);
                w.len(shadow_crcs.len());
                for c in shadow_crcs {
                    put_crc(&mut w, *c);
                }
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
                control_rejected,
            } => {
                let mut w = W::new(TAG_BYE);
                w.u8(vehicle_byte(*vehicle));
                w.u64(*slots);
                w.u64(*cpu_ms);
                w.u64(*max_rss_kib);
                w.u64(*control_rejected);
                w.0
            }
            ToWorld::Report(rep) => {
                let mut w = W::new(TAG_REPORT);
                w.u64(rep.k);
                w.u8(vehicle_byte(rep.vehicle));
                w.u8(rep.fleet);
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
                w.u64(rep.settle_micros);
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
                fingerprints: r.u64s()?,
                incarnation: r.u32()?,
                heard: r.heard()?,
            },
            TAG_ANSWERED => ToWorld::Answered {
                k: r.u64()?,
                vehicle: r.vehicle()?,
                frame_crc: get_crc(&mut r)?,
                shadow_crcs: {
                    let n = r.len(1)?;
                    (0..n).map(|_| get_crc(&mut r)).collect::<Result<_>>()?
                },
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
                control_rejected: r.u64()?,
            },
            TAG_REPORT => {
                let k = r.u64()?;
                let vehicle = r.vehicle()?;
                let fleet = r.u8()?;
                let input = [r.f64()?, r.f64()?];
                let x_hat = r.pairs()?;
                let inputs = r.pairs()?;
                let in_sync = r.bool()?;
                let order = r.u32()?;
                let n_generators = r.u32()?;
                let n_constraints = r.u32()?;
                let frame_crc = if r.bool()? { Some(r.u32()?) } else { None };
                let mut a = [0u32; 14];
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
                let settle_micros = r.u64()?;
                let set_json = if r.bool()? { Some(r.bytes()?) } else { None };
                ToWorld::Report(Box::new(VehicleReport {
                    k,
                    vehicle,
                    fleet,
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
                    settle_micros,
                    set_json,
                }))
            }
            t => return Err(r.err(format!("tag {t}"))),
        };
        r.finish()?;
        Ok(msg)
    }
}
