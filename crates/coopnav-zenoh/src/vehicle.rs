//! A vehicle process: one [`coopnav::Node`] driven by a [`SlotSource`].
//!
//! The node knows only what a real vehicle would: its own configuration, its
//! measurements and the frames that reached it. The slot tick, the
//! measurements and the delivered frames come from a [`SlotSource`] (the
//! simulated world over Zenoh here, a sensor driver and a radio later); what
//! the vehicle sends goes to a [`SlotSink`].

use std::sync::mpsc;
use std::time::{Duration, Instant};

use coopnav::{JoinPrior, Node, SlotInput};
use zenoh::Session;

use crate::error::{Error, Result};
use crate::transport::{self, Received};
use crate::wire::{EventCounts, SlotTick, ToVehicle, ToWorld, VehicleReport};
use crate::{keys, procstat};

/// Where a vehicle's slots come from: the tick and the measurements of each
/// slot, and the frames delivered in it.
pub trait SlotSource {
    /// Blocks until the next slot; `None` when the run is over.
    ///
    /// # Errors
    /// A transport failure or a timeout.
    fn next_slot(&mut self) -> Result<Option<SlotTick>>;
}

/// Where a vehicle's outputs go.
pub trait SlotSink {
    /// Publishes the node's broadcast frame.
    ///
    /// # Errors
    /// A transport failure.
    fn publish_frame(&mut self, frame: Vec<u8>) -> Result<()>;
    /// Reports the slot's applied input and status.
    ///
    /// # Errors
    /// A transport failure.
    fn report(&mut self, report: VehicleReport) -> Result<()>;
}

/// Steps `node` through one tick. Returns the report and the frame to
/// publish, if the node broadcast.
///
/// # Errors
/// [`Error::Node`] if the node refuses the slot (out of order, …); the node is
/// then unchanged.
pub fn step_node(node: &mut Node, tick: SlotTick) -> Result<(VehicleReport, Option<Vec<u8>>)> {
    let id = node.id();
    let k = tick.k;
    let want_set = tick.want_set;
    let started = Instant::now();
    let out = node.step(SlotInput {
        k,
        received: tick.received,
        measurements: tick.measurements,
        // As in `coopnav::sim`: the node's own inputs of the last slot are
        // those its vehicle applied.
        applied_inputs: None,
    })?;
    let step_micros = u64::try_from(started.elapsed().as_micros()).unwrap_or(u64::MAX);
    let set = node.fleet_set();
    let set_json = if want_set {
        Some(serde_json::to_vec(set).map_err(|e| Error::Protocol(format!("set to JSON: {e}")))?)
    } else {
        None
    };
    let as_u32 = |v: usize| u32::try_from(v).unwrap_or(u32::MAX);
    let report = VehicleReport {
        k,
        vehicle: id,
        input: out.inputs.get(id).copied().unwrap_or([0.0; 2]),
        x_hat: node.x_hat().to_vec(),
        inputs: out.inputs.clone(),
        in_sync: node.in_sync(),
        order: as_u32(set.order()),
        n_generators: as_u32(set.n_generators()),
        n_constraints: as_u32(set.n_constraints()),
        frame_crc: out.broadcast.as_deref().and_then(crate::wire::frame_crc),
        events: EventCounts::of(&out.events),
        step_micros,
        set_json,
    };
    Ok((report, out.broadcast))
}

/// Runs `node` until the source ends. Returns the number of slots run.
///
/// # Errors
/// The first error of the source, the node or the sink.
pub fn drive<L: SlotSource + SlotSink>(node: &mut Node, link: &mut L) -> Result<u64> {
    let mut slots = 0;
    while let Some(tick) = link.next_slot()? {
        let (report, frame) = step_node(node, tick)?;
        // The frame first: the world forwards it once the report says it was sent.
        if let Some(frame) = frame {
            link.publish_frame(frame)?;
        }
        link.report(report)?;
        slots += 1;
    }
    Ok(slots)
}

/// A vehicle's Zenoh link to the world: subscribes to its sense key,
/// publishes its frames and reports.
pub struct ZenohVehicleLink {
    session: Session,
    vehicle: usize,
    fleet: u64,
    fingerprint: u32,
    rx: mpsc::Receiver<Received>,
    _sub: zenoh::pubsub::Subscriber<()>,
    greeted: bool,
    idle_timeout: Duration,
    /// Payload bytes published (frames, reports).
    pub bytes_out: u64,
}

impl ZenohVehicleLink {
    /// Opens a peer session connected to `connect` (listening nowhere) and
    /// subscribes to `coopnav/<fleet>/sense/<vehicle>`.
    ///
    /// # Errors
    /// [`Error::Zenoh`] or [`Error::Args`] from [`transport::open`].
    pub fn connect(
        vehicle: usize,
        fleet: u64,
        fingerprint: u32,
        connect: &[String],
        idle_timeout: Duration,
    ) -> Result<ZenohVehicleLink> {
        let session = transport::open(&[], connect)?;
        let (tx, rx) = mpsc::channel();
        let sub = transport::subscribe(&session, &keys::sense(fleet, vehicle), tx)?;
        Ok(ZenohVehicleLink {
            session,
            vehicle,
            fleet,
            fingerprint,
            rx,
            _sub: sub,
            greeted: false,
            idle_timeout,
            bytes_out: 0,
        })
    }

    fn send(&mut self, msg: &ToWorld) -> Result<()> {
        let key = keys::input(self.fleet, self.vehicle);
        self.bytes_out += transport::put(&self.session, &key, msg.encode())? as u64;
        Ok(())
    }

    /// Tells the world what this process used, after the last slot.
    ///
    /// # Errors
    /// A transport failure.
    pub fn bye(&mut self, slots: u64) -> Result<()> {
        self.send(&ToWorld::Bye {
            vehicle: self.vehicle,
            slots,
            cpu_ms: procstat::cpu_ms(),
            max_rss_kib: procstat::max_rss_kib(),
        })
    }

    /// Closes the session.
    ///
    /// # Errors
    /// [`Error::Zenoh`].
    pub fn close(self) -> Result<()> {
        use zenoh::Wait;
        self.session.close().wait().map_err(Error::zenoh)
    }
}

impl ZenohVehicleLink {
    /// The next message from the world. Until the first one, says hello
    /// every 200 ms: the world's subscription may not have reached us yet.
    fn next_message(&mut self) -> Result<ToVehicle> {
        let started = Instant::now();
        loop {
            if !self.greeted {
                let hello = ToWorld::Hello {
                    vehicle: self.vehicle,
                    fingerprint: self.fingerprint,
                    pid: std::process::id(),
                };
                self.send(&hello)?;
            }
            let wait = if self.greeted {
                self.idle_timeout
            } else {
                Duration::from_millis(200)
            };
            match self.rx.recv_timeout(wait) {
                Ok(sample) => {
                    self.greeted = true;
                    match ToVehicle::decode(&sample.bytes) {
                        Ok(msg) => return Ok(msg),
                        Err(e) => eprintln!("vehicle {}: ignored: {e}", self.vehicle),
                    }
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if started.elapsed() >= self.idle_timeout {
                        return Err(Error::Timeout(format!(
                            "vehicle {}: nothing from the world for {:?}",
                            self.vehicle, self.idle_timeout
                        )));
                    }
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(Error::Zenoh("subscriber closed".into()));
                }
            }
        }
    }

    /// For a restarted vehicle: waits for the world's join prior (`None` if
    /// the run ended first).
    ///
    /// # Errors
    /// A transport failure, a timeout, or a slot before the prior.
    pub fn wait_join(&mut self) -> Result<Option<JoinPrior>> {
        match self.next_message()? {
            ToVehicle::Join(p) => Ok(Some(p)),
            ToVehicle::End => Ok(None),
            ToVehicle::Slot(t) => Err(Error::Protocol(format!(
                "vehicle {}: slot {} before the join prior",
                self.vehicle, t.k
            ))),
        }
    }
}

impl SlotSource for ZenohVehicleLink {
    fn next_slot(&mut self) -> Result<Option<SlotTick>> {
        loop {
            match self.next_message()? {
                ToVehicle::Slot(t) => return Ok(Some(t)),
                ToVehicle::End => return Ok(None),
                ToVehicle::Join(_) => {
                    eprintln!("vehicle {}: ignored a join prior mid-run", self.vehicle);
                }
            }
        }
    }
}

impl SlotSink for ZenohVehicleLink {
    fn publish_frame(&mut self, frame: Vec<u8>) -> Result<()> {
        let key = keys::frame(self.fleet, self.vehicle);
        self.bytes_out += transport::put(&self.session, &key, frame)? as u64;
        Ok(())
    }
    fn report(&mut self, report: VehicleReport) -> Result<()> {
        self.send(&ToWorld::Report(Box::new(report)))
    }
}

/// Runs vehicle `id` of the fleet `config` against the world at `connect`,
/// until the world ends the run. With `join`, the vehicle restarts into a
/// running fleet: it waits for the world's [`ToVehicle::Join`] prior and
/// builds its node with [`Node::join`] (loss-tolerant mode only). Returns the
/// number of slots run.
///
/// # Errors
/// An invalid configuration or id, a transport failure, a timeout, or a node
/// error.
pub fn run_vehicle(
    id: usize,
    config: coopnav::FleetConfig,
    connect: &[String],
    idle_timeout: Duration,
    join: bool,
) -> Result<u64> {
    let fingerprint = coopnav::frame::fingerprint(&config);
    let fleet = config.fleet_id;
    // Checked before connecting: a bad id or configuration fails at once.
    let mut node = Node::new(id, config.clone())?;
    let mut link = ZenohVehicleLink::connect(id, fleet, fingerprint, connect, idle_timeout)?;
    if join {
        match link.wait_join()? {
            Some(prior) => node = Node::join(id, config, &prior)?,
            None => return link.close().map(|()| 0),
        }
    }
    let slots = drive(&mut node, &mut link)?;
    link.bye(slots)?;
    // Give the last message time to leave before the session closes.
    std::thread::sleep(Duration::from_millis(100));
    link.close()?;
    Ok(slots)
}

#[cfg(test)]
mod tests {
    use super::*;
    use coopnav::sim::SimSetup;

    /// A source that replays ticks from memory, and a sink that keeps
    /// everything: the vehicle loop with no transport at all.
    struct Memory {
        ticks: Vec<SlotTick>,
        frames: Vec<Vec<u8>>,
        reports: Vec<VehicleReport>,
    }
    impl SlotSource for Memory {
        fn next_slot(&mut self) -> Result<Option<SlotTick>> {
            Ok(if self.ticks.is_empty() {
                None
            } else {
                Some(self.ticks.remove(0))
            })
        }
    }
    impl SlotSink for Memory {
        fn publish_frame(&mut self, frame: Vec<u8>) -> Result<()> {
            self.frames.push(frame);
            Ok(())
        }
        fn report(&mut self, report: VehicleReport) -> Result<()> {
            self.reports.push(report);
            Ok(())
        }
    }

    #[test]
    fn drive_steps_the_node_through_the_source() {
        let mut config = SimSetup::auv_paper(coopnav::Variant::Ccg, 1).config;
        config.n_max = 4;
        let mut node = Node::new(0, config).unwrap();
        let mut m = Memory {
            ticks: (1..=3)
                .map(|k| SlotTick {
                    k,
                    want_set: k == 3,
                    ..SlotTick::default()
                })
                .collect(),
            frames: Vec::new(),
            reports: Vec::new(),
        };
        assert_eq!(drive(&mut node, &mut m).unwrap(), 3);
        // Vehicle 0 broadcasts in slot 1 only (N = 4).
        assert_eq!(m.frames.len(), 1);
        assert_eq!(m.reports[0].frame_crc, crate::wire::frame_crc(&m.frames[0]));
        assert_eq!(m.reports[2].events.missing, 1);
        let set: ccg_core::Ccg =
            serde_json::from_slice(m.reports[2].set_json.as_ref().unwrap()).unwrap();
        assert_eq!(set.n_generators(), node.fleet_set().n_generators());
        // A slot out of order is an error, not a panic.
        let mut bad = Memory {
            ticks: vec![SlotTick {
                k: 9,
                ..SlotTick::default()
            }],
            frames: Vec::new(),
            reports: Vec::new(),
        };
        assert!(drive(&mut node, &mut bad).is_err());
    }
}
