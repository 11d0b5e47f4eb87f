//! A vehicle's sensors and actuators: what it measures in a slot
//! ([`SensorSource`]) and where its input goes ([`ActuatorSink`]), with the
//! message layouts a driver (or the simulated world) speaks on Zenoh, and
//! in-process implementations for tests.
//!
//! # Frame of reference and units
//! Positions are in the mission's planar frame (the one the configuration's
//! priors, formation and operating area are given in), in metres; angles
//! in radians from its `+x` axis towards `+y` (`atan2(y, x)`); inputs are
//! velocity references in that frame in metres per second, the `u_k^i` of
//! the model `x_{k+1} = x_k + Δt u_k + w_k`.
//!
//! # Sensor reading (`coopnav/<fleet>/sensor/<vehicle>`)
//! The body of a control envelope ([`crate::control`], stream `Sense`,
//! sealed by the world's role for the vehicle), little-endian:
//!
//! ```text
//! 0xC5 | version 1 | vehicle u8 | k u64 | stamp i64 [µs, UNIX, producer's clock]
//!      | flags u8 (bit 0: report the set; bit 1: a link draw follows)
//!      | [link draw: 0 on time | 1 lost | 2 late | 3 corrupted, at u64, mask u8]
//!      | count u32 | count × measurement
//! measurement:
//!   0 range–bearing to vehicle j: j u8, range f64 [m], bearing f64 [rad]   (p^i − p^j)
//!   1 range–bearing of the own position: range f64 [m], bearing f64 [rad]
//!   2 own position: x f64 [m], y f64 [m]
//!   3 relative position to vehicle j: j u8, x f64 [m], y f64 [m]          (p^i − p^j)
//! ```
//!
//! `k` is the slot whose truth the reading is of, `stamp` the time it was
//! taken (see [`super::clock`] for the window it must fall in). The link
//! draw is the simulated radio's verdict on the slot's broadcast frame for
//! this receiver; a real driver sends none. The noise bounds of the
//! configuration must hold for every measurement (the node's sets are sound
//! only then).
//!
//! # Actuator command (`coopnav/<fleet>/command/<vehicle>`)
//! The body of a control envelope (stream `Input`, sealed by the vehicle
//! for the world's role):
//!
//! ```text
//! 0xC6 | version 1 | vehicle u8 | k u64 | stamp i64 [µs, UNIX] | u_x f64 [m/s] | u_y f64 [m/s]
//! ```
//!
//! The input to hold over `k → k + 1` (until the next command).

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};

use ccg_core::measure::RangeBearing;
use coopnav::Measurement;

use super::clock::ManualTime;
#[cfg(test)]
use super::clock::TimeBase;
use crate::error::{Error, Result};

/// First byte of a sensor reading.
pub const READING_MAGIC: u8 = 0xC5;
/// First byte of an actuator command.
pub const COMMAND_MAGIC: u8 = 0xC6;
/// The layout version of both.
pub const SENSING_VERSION: u8 = 1;

/// The simulated radio's verdict on a slot's broadcast frame for one
/// receiver (what [`coopnav_sim::SimFleet`] draws).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkDraw {
    /// Delivered in its slot.
    OnTime,
    /// Lost.
    Lost,
    /// Delivered in the next slot.
    Late,
    /// Delivered with byte `at % len` XOR-ed with `mask`.
    Corrupted {
        /// Byte index (modulo the frame length).
        at: u64,
        /// XOR mask.
        mask: u8,
    },
}

/// What a vehicle's sensors saw in one slot.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorReading {
    /// The vehicle measured.
    pub vehicle: usize,
    /// The slot whose truth the reading is of.
    pub k: u64,
    /// When it was taken, on its producer's clock (UNIX `[µs]`).
    pub stamp_us: i64,
    /// The measurements, in the harness order.
    pub measurements: Vec<Measurement>,
    /// Whether the world asks for the node's set in the report.
    pub want_set: bool,
    /// The simulated radio's verdict on the slot's frame (none from a real
    /// driver).
    pub link: Option<LinkDraw>,
}

/// The input a vehicle applies over `k → k + 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorCommand {
    /// The vehicle.
    pub vehicle: usize,
    /// The slot the input was computed in.
    pub k: u64,
    /// When it was sent (UNIX `[µs]`).
    pub stamp_us: i64,
    /// The velocity reference `[m/s]`.
    pub u: [f64; 2],
}

/// Where a vehicle's measurements come from.
pub trait SensorSource {
    /// The next reading that arrives by UNIX time `until_us` (`None`: wait
    /// as long as it takes), in arrival order, with the time it arrived on
    /// the vehicle's clock (UNIX `[µs]`); `None` if none did.
    ///
    /// # Errors
    /// A transport failure, [`Error::Stopped`].
    fn poll(&mut self, until_us: Option<i64>) -> Result<Option<(i64, SensorReading)>>;
}

/// Where a vehicle's inputs go.
pub trait ActuatorSink {
    /// Applies `command` (held until the next one).
    ///
    /// # Errors
    /// A transport failure.
    fn apply(&mut self, command: ActuatorCommand) -> Result<()>;
}

/// In-process sensors for tests: readings queued with the time they
/// arrive on a [`ManualTime`].
#[derive(Debug, Clone)]
pub struct QueuedSensors {
    time: ManualTime,
    queue: Arc<Mutex<VecDeque<(i64, SensorReading)>>>,
}

impl QueuedSensors {
    /// No readings yet, on `time`.
    pub fn new(time: ManualTime) -> QueuedSensors {
        QueuedSensors {
            time,
            queue: Arc::default(),
        }
    }
    /// Queues `reading` to arrive at `arrive_us` (after those queued
    /// before it).
    pub fn push(&self, arrive_us: i64, reading: SensorReading) {
        if let Ok(mut q) = self.queue.lock() {
            q.push_back((arrive_us, reading));
        }
    }
}

impl SensorSource for QueuedSensors {
    fn poll(&mut self, until_us: Option<i64>) -> Result<Option<(i64, SensorReading)>> {
        let mut q = self
            .queue
            .lock()
            .map_err(|_| Error::Protocol("sensor queue poisoned".into()))?;
        match q.front() {
            Some(&(at, _)) if until_us.is_none_or(|u| at <= u) => {
                self.time.advance_to(at);
                Ok(q.pop_front())
            }
            _ => {
                if let Some(u) = until_us {
                    self.time.advance_to(u);
                }
                Ok(None)
            }
        }
    }
}

/// In-process actuators for tests: every command kept.
#[derive(Debug, Clone, Default)]
pub struct RecordedActuators(pub Arc<Mutex<Vec<ActuatorCommand>>>);

impl ActuatorSink for RecordedActuators {
    fn apply(&mut self, command: ActuatorCommand) -> Result<()> {
        self.0
            .lock()
            .map_err(|_| Error::Protocol("actuator record poisoned".into()))?
            .push(command);
        Ok(())
    }
}

fn vehicle_byte(v: usize) -> Result<u8> {
    u8::try_from(v).map_err(|_| Error::Protocol(format!("vehicle {v} does not fit a byte")))
}

fn put_measurement(b: &mut Vec<u8>, m: &Measurement) -> Result<()> {
    let (tag, other, a, c) = match *m {
        Measurement::RangeBearingTo { other, y } => (0, Some(other), y.range, y.bearing),
        Measurement::RangeBearingOwn { y } => (1, None, y.range, y.bearing),
        Measurement::Position { y } => (2, None, y[0], y[1]),
        Measurement::RelativePosition { other, y } => (3, Some(other), y[0], y[1]),
    };
    b.push(tag);
    if let Some(o) = other {
        b.push(vehicle_byte(o)?);
    }
    b.extend_from_slice(&a.to_le_bytes());
    b.extend_from_slice(&c.to_le_bytes());
    Ok(())
}

/// A reader that never reads past the end.
struct Rd<'a> {
    what: &'static str,
    b: &'a [u8],
}

impl<'a> Rd<'a> {
    fn err(&self, reason: &str) -> Error {
        Error::Decode {
            what: self.what,
            reason: reason.into(),
        }
    }
    fn take<const N: usize>(&mut self) -> Result<[u8; N]> {
        let (head, rest) = self
            .b
            .split_at_checked(N)
            .ok_or_else(|| self.err("truncated"))?;
        self.b = rest;
        <[u8; N]>::try_from(head).map_err(|_| self.err("truncated"))
    }
    fn u8(&mut self) -> Result<u8> {
        Ok(self.take::<1>()?[0])
    }
    fn u64(&mut self) -> Result<u64> {
        Ok(u64::from_le_bytes(self.take()?))
    }
    fn i64(&mut self) -> Result<i64> {
        Ok(i64::from_le_bytes(self.take()?))
    }
    fn f64(&mut self) -> Result<f64> {
        Ok(f64::from_le_bytes(self.take()?))
    }
    fn head(&mut self, magic: u8) -> Result<()> {
        if self.u8()? != magic {
            return Err(self.err("magic"));
        }
        if self.u8()? != SENSING_VERSION {
            return Err(self.err("version"));
        }
        Ok(())
    }
    fn end(&self) -> Result<()> {
        if self.b.is_empty() {
            Ok(())
        } else {
            Err(self.err("trailing bytes"))
        }
    }
    fn measurement(&mut self) -> Result<Measurement> {
        Ok(match self.u8()? {
            0 => {
                let other = usize::from(self.u8()?);
                let y = RangeBearing {
                    range: self.f64()?,
                    bearing: self.f64()?,
                };
                Measurement::RangeBearingTo { other, y }
            }
            1 => Measurement::RangeBearingOwn {
                y: RangeBearing {
                    range: self.f64()?,
                    bearing: self.f64()?,
                },
            },
            2 => Measurement::Position {
                y: [self.f64()?, self.f64()?],
            },
            3 => {
                let other = usize::from(self.u8()?);
                Measurement::RelativePosition {
                    other,
                    y: [self.f64()?, self.f64()?],
                }
            }
            _ => return Err(self.err("measurement tag")),
        })
    }
}

impl SensorReading {
    /// The layout of the module docs.
    ///
    /// # Errors
    /// [`Error::Protocol`] for a vehicle id beyond 255 or too many
    /// measurements.
    pub fn encode(&self) -> Result<Vec<u8>> {
        let mut b = vec![READING_MAGIC, SENSING_VERSION, vehicle_byte(self.vehicle)?];
        b.extend_from_slice(&self.k.to_le_bytes());
        b.extend_from_slice(&self.stamp_us.to_le_bytes());
        b.push(u8::from(self.want_set) | (u8::from(self.link.is_some()) << 1));
        match self.link {
            None => {}
            Some(LinkDraw::OnTime) => b.push(0),
            Some(LinkDraw::Lost) => b.push(1),
            Some(LinkDraw::Late) => b.push(2),
            Some(LinkDraw::Corrupted { at, mask }) => {
                b.push(3);
                b.extend_from_slice(&at.to_le_bytes());
                b.push(mask);
            }
        }
        let n = u32::try_from(self.measurements.len())
            .map_err(|_| Error::Protocol("too many measurements".into()))?;
        b.extend_from_slice(&n.to_le_bytes());
        for m in &self.measurements {
            put_measurement(&mut b, m)?;
        }
        Ok(b)
    }

    /// Reads the layout of the module docs; never panics, rejects trailing
    /// bytes.
    ///
    /// # Errors
    /// [`Error::Decode`] for anything else.
    pub fn decode(bytes: &[u8]) -> Result<SensorReading> {
        let mut r = Rd {
            what: "sensor reading",
            b: bytes,
        };
        r.head(READING_MAGIC)?;
        let vehicle = usize::from(r.u8()?);
        let k = r.u64()?;
        let stamp_us = r.i64()?;
        let flags = r.u8()?;
        if flags & !3 != 0 {
            return Err(r.err("flags"));
        }
        let link = if flags & 2 != 0 {
            Some(match r.u8()? {
                0 => LinkDraw::OnTime,
                1 => LinkDraw::Lost,
                2 => LinkDraw::Late,
                3 => LinkDraw::Corrupted {
                    at: r.u64()?,
                    mask: r.u8()?,
                },
                _ => return Err(r.err("link draw")),
            })
        } else {
            None
        };
        let n = u32::from_le_bytes(r.take()?);
        // Each measurement takes at least 17 bytes: a count beyond what is
        // left is refused before anything is allocated.
        if u64::from(n) * 17 > r.b.len() as u64 {
            return Err(r.err("count"));
        }
        let measurements = (0..n)
            .map(|_| r.measurement())
            .collect::<Result<Vec<_>>>()?;
        r.end()?;
        Ok(SensorReading {
            vehicle,
            k,
            stamp_us,
            measurements,
            want_set: flags & 1 != 0,
            link,
        })
    }
}

impl ActuatorCommand {
    /// The layout of the module docs.
    ///
    /// # Errors
    /// [`Error::Protocol`] for a vehicle id beyond 255.
    pub fn encode(&self) -> Result<Vec<u8>> {
        let mut b = vec![COMMAND_MAGIC, SENSING_VERSION, vehicle_byte(self.vehicle)?];
        b.extend_from_slice(&self.k.to_le_bytes());
        b.extend_from_slice(&self.stamp_us.to_le_bytes());
        b.extend_from_slice(&self.u[0].to_le_bytes());
        b.extend_from_slice(&self.u[1].to_le_bytes());
        Ok(b)
    }

    /// Reads the layout of the module docs.
    ///
    /// # Errors
    /// [`Error::Decode`] for anything else.
    pub fn decode(bytes: &[u8]) -> Result<ActuatorCommand> {
        let mut r = Rd {
            what: "actuator command",
            b: bytes,
        };
        r.head(COMMAND_MAGIC)?;
        let c = ActuatorCommand {
            vehicle: usize::from(r.u8()?),
            k: r.u64()?,
            stamp_us: r.i64()?,
            u: [r.f64()?, r.f64()?],
        };
        r.end()?;
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layouts_round_trip_and_reject_garbage() {
        let r = SensorReading {
            vehicle: 3,
            k: 17,
            stamp_us: -5,
            measurements: vec![
                Measurement::RangeBearingTo {
                    other: 1,
                    y: RangeBearing {
                        range: 2.5,
                        bearing: -0.25,
                    },
                },
                Measurement::Position { y: [1.0, f64::MIN] },
                Measurement::RelativePosition {
                    other: 0,
                    y: [0.5, 0.75],
                },
                Measurement::RangeBearingOwn {
                    y: RangeBearing {
                        range: 1.0,
                        bearing: 3.0,
                    },
                },
            ],
            want_set: true,
            link: Some(LinkDraw::Corrupted { at: 9, mask: 0x40 }),
        };
        let b = r.encode().unwrap();
        assert_eq!(SensorReading::decode(&b).unwrap(), r);
        for cut in 0..b.len() {
            assert!(SensorReading::decode(&b[..cut]).is_err());
        }
        let mut long = b.clone();
        long.push(0);
        assert!(SensorReading::decode(&long).is_err());
        let c = ActuatorCommand {
            vehicle: 2,
            k: 4,
            stamp_us: 1,
            u: [0.5, -0.5],
        };
        let b = c.encode().unwrap();
        assert_eq!(ActuatorCommand::decode(&b).unwrap(), c);
        assert!(ActuatorCommand::decode(&b[1..]).is_err());
        assert!(SensorReading::decode(&b).is_err());
    }

    #[test]
    fn queued_sensors_deliver_by_arrival() {
        let t = ManualTime::at(0);
        let mut s = QueuedSensors::new(t.clone());
        let r = |k| SensorReading {
            vehicle: 0,
            k,
            stamp_us: 0,
            measurements: Vec::new(),
            want_set: false,
            link: None,
        };
        s.push(100, r(1));
        assert!(s.poll(Some(50)).unwrap().is_none());
        assert_eq!(t.now_us(), 50);
        assert_eq!(s.poll(Some(150)).unwrap().unwrap().1.k, 1);
        assert_eq!(t.now_us(), 100);
    }
}
