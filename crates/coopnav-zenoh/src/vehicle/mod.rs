//! A vehicle process: one [`coopnav::Node`] per observer of the run (the
//! driving one and the shadows), driven by a [`SlotSource`].
//!
//! The node knows only what a real vehicle would: its own configuration, its
//! measurements and the frames that reached it. The slot tick and the
//! measurements come from a [`SlotSource`] (the simulated world over Zenoh
//! here, a sensor driver and a radio later); what the vehicle sends goes to
//! a [`SlotSink`].
//!
//! # Its own clock
//! Given a mission start (`--start-at`, [`ClockOptions`]) the vehicle runs
//! its slots by its own clock instead ([`clock::WallClock`], `k = ⌊(t −
//! t₀)/Δt⌋ + 1`), takes its readings from a [`sensing::SensorSource`] and
//! gives its input to a [`sensing::ActuatorSink`] ([`clocked::Clocked`],
//! driven by the same [`drive`] loop); over Zenoh those are the keys
//! `coopnav/<fleet>/sensor/<vehicle>` and `coopnav/<fleet>/command/<vehicle>`
//! ([`zenoh_io`]), where the simulated world is one participant. A
//! published tick is the other clock ([`clock::LockStepClock`]).
//!
//! # Frames, directly between vehicles
//! Every vehicle subscribes to `coopnav/<fleet>/frame/*` itself and receives
//! the other vehicles' frames directly. The world still plays the radio
//! channel, so that a lossy run is reproducible from its seed: per slot it
//! tells each receiver only its link's verdict on the broadcaster's frame
//! ([`Delivery`](crate::wire::Delivery), drawn as
//! [`coopnav_sim::SimFleet`] draws it, naming the frame by its CRC). The
//! vehicle then waits (bounded) for that frame on the
//! broadcaster's key and applies the verdict: on time, lost, one slot late,
//! or with one byte flipped. Frames on the fleet's keys that are not of this
//! fleet (another fingerprint, or not frames at all) are handed to the node
//! as they arrive, and the node rejects them; this fleet's own frames reach
//! the node only through the verdict.
//!
//! # Shadow observers
//! A run's other observers (the file's `variants` after the first) run as
//! shadow fleets, as in [`coopnav_sim::SimFleet`]: every vehicle process
//! runs one node per observer, on the same measurements; each shadow fleet
//! has its own frame keys ([`keys::observer_frame`]), the world's verdict on
//! its broadcaster's frame (the same link draw as the driving fleet's) and
//! the driving fleet's applied inputs. The vehicle applies the driving
//! node's input only.
//!
//! # Presence
//! Every vehicle pings `coopnav/<fleet>/peer/<id>` (its incarnation id) every
//! 100 ms and tells the world which peers it has heard ([`ToWorld::Heard`]):
//! a peer heard is a peer whose frames reach this vehicle, since the ping
//! subscription is declared after the frame subscription. The world starts
//! the run (and lets a restarted vehicle rejoin) once every live vehicle hears
//! every other.

use std::time::{Duration, Instant};

use coopnav::auth::Credentials;
use coopnav::{FleetConfig, JoinPrior, Node, SlotInput};

use crate::error::{Error, Result};
use crate::pki::TlsIdentity;
use crate::wire::{EventCounts, FaultNote, SlotTick, VehicleReport};

pub mod clock;
pub mod clocked;
mod inbox;
mod link;
pub mod sensing;
mod state;
pub mod zenoh_io;
pub use link::{Start, ZenohVehicleLink};
pub use state::{STATE_FORMAT, StateFile, VehicleState};
pub use zenoh_io::ClockOptions;

/// Where a vehicle's slots come from: the tick and the measurements of each
/// slot, and the frames delivered in it.
pub trait SlotSource {
    /// Blocks until the next slot: one tick per observer fleet (`[0]` the
    /// driving one); `None` when the run is over.
    ///
    /// # Errors
    /// A transport failure or a timeout.
    fn next_slot(&mut self) -> Result<Option<Vec<SlotTick>>>;
}

/// Where a vehicle's outputs go.
pub trait SlotSink {
    /// Publishes the broadcast frame of the node of fleet `fleet`.
    ///
    /// # Errors
    /// A transport failure.
    fn publish_frame(&mut self, fleet: usize, frame: Vec<u8>) -> Result<()>;
    /// Tells the world that the broadcaster has answered slot `k` and
    /// published the frames with CRCs `frame_crcs` (per fleet; its reports
    /// follow after the reduction).
    ///
    /// # Errors
    /// A transport failure.
    fn answered(&mut self, k: u64, frame_crcs: Vec<Option<u32>>) -> Result<()>;
    /// Reports the slot's applied input and status.
    ///
    /// # Errors
    /// A transport failure.
    fn report(&mut self, report: VehicleReport) -> Result<()>;
    /// The driving node has settled its slot, whose input `input` the
    /// vehicle applies: what a restart needs may be kept (nothing by
    /// default).
    ///
    /// # Errors
    /// A failure the run must not go on with.
    fn settled(&mut self, node: &Node, input: [f64; 2]) -> Result<()> {
        let _ = (node, input);
        Ok(())
    }
}

/// A slot the node has answered ([`Node::respond`]) but not yet settled.
pub struct Answered {
    tick_k: u64,
    want_set: bool,
    out: coopnav::SlotOutput,
    respond_micros: u64,
}

impl Answered {
    /// The frame to publish, if the node broadcast.
    pub fn frame(&self) -> Option<&[u8]> {
        self.out.broadcast.as_deref()
    }
}

fn micros(since: Instant) -> u64 {
    u64::try_from(since.elapsed().as_micros()).unwrap_or(u64::MAX)
}

/// Answers one tick: [`Node::respond`] (predict, broadcast or receive,
/// measure, control), without the reduction.
///
/// # Errors
/// [`Error::Node`] if the node refuses the slot (out of order, …); the node is
/// then unchanged.
pub fn respond(node: &mut Node, tick: SlotTick) -> Result<Answered> {
    let started = Instant::now();
    let out = node.respond(SlotInput {
        k: tick.k,
        received: tick.received,
        measurements: tick.measurements,
        // As in `coopnav_sim`: the node's own inputs of the last slot are
        // those its vehicle applied; the others' are known only at launch.
        applied_inputs: tick.applied_inputs,
    })?;
    Ok(Answered {
        tick_k: tick.k,
        want_set: tick.want_set,
        out,
        respond_micros: micros(started),
    })
}

/// Settles an answered slot ([`Node::settle`]: the reduction) and builds
/// its report, with the node's state and set after the whole slot (what
/// the harness records).
///
/// # Errors
/// [`Error::Protocol`] if the set cannot be written as JSON.
pub fn settle(node: &mut Node, answered: Answered) -> Result<VehicleReport> {
    let Answered {
        tick_k: k,
        want_set,
        mut out,
        respond_micros,
    } = answered;
    let started = Instant::now();
    out.events.extend(node.settle());
    let settle_micros = micros(started);
    let id = node.id();
    let set = node.fleet_set();
    let set_json = if want_set {
        Some(serde_json::to_vec(set).map_err(|e| Error::Protocol(format!("set to JSON: {e}")))?)
    } else {
        None
    };
    let as_u32 = |v: usize| u32::try_from(v).unwrap_or(u32::MAX);
    Ok(VehicleReport {
        k,
        vehicle: id,
        fleet: 0,
        input: out.inputs.get(id).copied().unwrap_or([0.0; 2]),
        x_hat: node.x_hat().to_vec(),
        inputs: out.inputs.clone(),
        in_sync: node.in_sync(),
        order: as_u32(set.order()),
        n_generators: as_u32(set.n_generators()),
        n_constraints: as_u32(set.n_constraints()),
        frame_crc: out.broadcast.as_deref().and_then(crate::wire::frame_crc),
        events: EventCounts::of(&out.events),
        faults: FaultNote::of(&out.events),
        heard: Vec::new(),
        step_micros: respond_micros,
        settle_micros,
        set_json,
    })
}

/// Steps `node` through one tick ([`respond`], then [`settle`]). Returns the
/// report and the frame to publish, if the node broadcast.
///
/// # Errors
/// As [`respond`] and [`settle`].
pub fn step_node(node: &mut Node, tick: SlotTick) -> Result<(VehicleReport, Option<Vec<u8>>)> {
    let answered = respond(node, tick)?;
    let frame = answered.frame().map(<[u8]>::to_vec);
    Ok((settle(node, answered)?, frame))
}

/// Runs `nodes` (one per observer fleet, `[0]` the driving one) until the
/// source ends. Returns the number of slots run. The frames go out as soon
/// as the nodes have answered their slot, before the reduction
/// ([`Node::settle`]); the reports after it, the shadow fleets' first and
/// the driving fleet's last (the world takes the driving report as the end
/// of the vehicle's slot).
///
/// # Errors
/// The first error of the source, the nodes or the sink; a slot with
/// another number of ticks than nodes.
pub fn drive<L: SlotSource + SlotSink>(nodes: &mut [Node], link: &mut L) -> Result<u64> {
    let mut slots = 0;
    while step_slot(nodes, link)? {
        slots += 1;
    }
    Ok(slots)
}

/// One slot of [`drive`]: `false` when the source has ended.
///
/// # Errors
/// As [`drive`].
pub fn step_slot<L: SlotSource + SlotSink>(nodes: &mut [Node], link: &mut L) -> Result<bool> {
    let Some(ticks) = link.next_slot()? else {
        return Ok(false);
    };
    if ticks.len() != nodes.len() {
        return Err(Error::Protocol(format!(
            "{} ticks for {} observers",
            ticks.len(),
            nodes.len()
        )));
    }
    let mut answers = Vec::with_capacity(nodes.len());
    for (f, (node, tick)) in nodes.iter_mut().zip(ticks).enumerate() {
        let answered = respond(node, tick)?;
        // The frame first: the world tells the receivers about it once
        // the broadcaster says it was sent.
        if let Some(frame) = answered.frame() {
            link.publish_frame(f, frame.to_vec())?;
        }
        answers.push(answered);
    }
    let Some(first) = nodes.first() else {
        return Ok(false);
    };
    let k = answers[0].tick_k;
    if coopnav::broadcaster(k, first.config().n_vehicles) == first.id() {
        let crcs = answers
            .iter()
            .map(|a| a.frame().and_then(crate::wire::frame_crc))
            .collect();
        link.answered(k, crcs)?;
    }
    let mut reports = Vec::with_capacity(nodes.len());
    for (f, (node, answered)) in nodes.iter_mut().zip(answers).enumerate() {
        let mut report = settle(node, answered)?;
        report.fleet = u8::try_from(f).unwrap_or(u8::MAX);
        reports.push(report);
    }
    let input = reports.first().map(|r| r.input);
    // The driving fleet's report last.
    reports.rotate_left(1);
    for report in reports {
        link.report(report)?;
    }
    // After the reports: writing the state (a synced file, ≈ 7 ms
    // measured on this machine) does not hold up the world's slot.
    if let (Some(node), Some(input)) = (nodes.first(), input) {
        link.settled(node, input)?;
    }
    Ok(true)
}

/// How a vehicle process connects and waits.
#[derive(Debug, Clone)]
pub struct VehicleOptions {
    /// Endpoints to listen on (where the other vehicles connect; may be empty).
    pub listen: Vec<String>,
    /// Endpoints to connect to: the world and the other vehicles.
    pub connect: Vec<String>,
    /// Give up when nothing arrives from the world for this long.
    pub idle_timeout: Duration,
    /// How long to wait for a frame the world says was delivered.
    pub frame_timeout: Duration,
    /// Everyone's inputs over slot 0 → 1 when the fleet launches at the
    /// reference velocity ([`coopnav_sim::SimSetup::launch`]).
    pub launch: Option<Vec<[f64; 2]>>,
    /// The vehicle's certificate, its key and the authority it trusts.
    pub tls: TlsIdentity,
    /// The fleet key and the mission (frames and control messages).
    pub credentials: Credentials,
    /// Where the vehicle keeps what a restart needs (none: nothing kept).
    pub state: Option<StateFile>,
    /// Slots by the vehicle's own clock from this mission start
    /// ([`clock`], [`clocked`]); none: the world's ticks (lock-step or the
    /// world's real-time clock).
    pub clock: Option<ClockOptions>,
}

/// This process's incarnation id: its process id mixed with the clock, never
/// 0 (a vehicle restarted on another machine may get its predecessor's pid).
fn incarnation() -> u32 {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos() ^ (d.as_secs() as u32));
    (std::process::id().rotate_left(16) ^ nanos).max(1)
}

/// The fingerprints a vehicle says hello with: the 64-bit configuration
/// fingerprint ([`coopnav::auth::config_fingerprint`]) of each of its
/// observer fleets, the driving one first, so that the world also refuses a
/// vehicle started with other observers.
pub fn fingerprints(configs: &[FleetConfig]) -> Vec<u64> {
    configs
        .iter()
        .map(coopnav::auth::config_fingerprint)
        .collect()
}

/// The saved state of `opts.state` if it may seed this vehicle (same fleet,
/// vehicle, mission and configuration); says why not otherwise.
fn saved_state(id: usize, configs: &[FleetConfig], opts: &VehicleOptions) -> Option<VehicleState> {
    let file = opts.state.as_ref()?;
    let fleet = configs.first()?.fleet_id;
    match VehicleState::load(&file.path) {
        Ok(Some(s)) => match s.mismatch(fleet, id, &file.mission, &fingerprints(configs)) {
            None => Some(s),
            Some(why) => {
                crate::err!(
                    "vehicle {id}: state file {} not used: {why}",
                    file.path.display()
                );
                None
            }
        },
        Ok(None) => None,
        Err(e) => {
            crate::err!("vehicle {id}: {e}: not used");
            None
        }
    }
}

/// Runs vehicle `id` with one node per observer fleet of `configs` (`[0]`
/// the driving one, then the shadows), until the world ends the run.
///
/// The process starts with the fleet at slot 1, or joins it later by
/// itself: a process restarted after a crash, or started late, is taken in
/// by the world when it says hello, with a join prior (loss-tolerant mode
/// only: [`Node::join`]); an unplanned one is tightened by the state file's
/// boxes ([`VehicleState::refine`]). Writes the state file after every slot.
/// Returns the number of slots run.
///
/// # Errors
/// An invalid configuration or id, a transport failure, a timeout, a
/// refusal ([`Error::Refused`]), a node error, or [`Error::Stopped`] after a
/// clean leave on a signal.
pub fn run_vehicle(id: usize, configs: Vec<FleetConfig>, opts: VehicleOptions) -> Result<u64> {
    // Checked before connecting: a bad id or configuration fails at once.
    let credentials = opts.credentials.clone();
    let mut nodes = configs
        .iter()
        .map(|c| Node::new(id, c.clone(), &credentials))
        .collect::<std::result::Result<Vec<_>, _>>()?;
    let saved = saved_state(id, &configs, &opts);
    if let Some(clock) = opts.clock {
        return zenoh_io::run_clocked(id, configs, opts, clock, saved);
    }
    let mut link = ZenohVehicleLink::connect(id, &configs, opts)?;
    let start = match link.wait_start() {
        Ok(s) => s,
        Err(e) => {
            if matches!(e, Error::Stopped(_)) {
                link.bye(0)?;
            }
            link.close()?;
            return Err(e);
        }
    };
    let join = |prior: &JoinPrior| {
        configs
            .iter()
            .map(|c| Node::join(id, c.clone(), &credentials, prior))
            .collect::<std::result::Result<Vec<_>, _>>()
    };
    match start {
        Start::Fresh => {}
        Start::Join(prior) => nodes = join(&prior)?,
        Start::Rejoin(prior) => {
            let refined = saved
                .as_ref()
                .zip(configs.first())
                .and_then(|(s, c)| s.refine(&prior, c));
            match &refined {
                Some(_) => crate::err!(
                    "vehicle {id}: rejoins at slot {} with the world's prior tightened by its state file",
                    prior.k + 1
                ),
                None => crate::err!(
                    "vehicle {id}: rejoins at slot {} with the world's prior",
                    prior.k + 1
                ),
            }
            nodes = join(refined.as_ref().unwrap_or(&prior))?;
        }
        Start::End => {
            link.close()?;
            return Ok(0);
        }
    }
    let driven = drive(&mut nodes, &mut link);
    // After the last slot, or stopped by a signal: the world learns that
    // this process leaves (it counts it lost at once, not at a deadline).
    let slots = match &driven {
        Ok(slots) => *slots,
        Err(Error::Stopped(_)) => 0,
        Err(_) => return driven,
    };
    link.bye(slots)?;
    // Give the last message time to leave before the session closes.
    std::thread::sleep(Duration::from_millis(100));
    link.close()?;
    driven
}

#[cfg(test)]
mod clocked_tests;

#[cfg(test)]
mod tests {
    use super::*;

    /// A source that replays ticks from memory, and a sink that keeps
    /// everything: the vehicle loop with no transport at all.
    struct Memory {
        ticks: Vec<SlotTick>,
        frames: Vec<Vec<u8>>,
        reports: Vec<VehicleReport>,
    }
    impl SlotSource for Memory {
        fn next_slot(&mut self) -> Result<Option<Vec<SlotTick>>> {
            Ok(if self.ticks.is_empty() {
                None
            } else {
                Some(vec![self.ticks.remove(0)])
            })
        }
    }
    impl SlotSink for Memory {
        fn publish_frame(&mut self, _fleet: usize, frame: Vec<u8>) -> Result<()> {
            self.frames.push(frame);
            Ok(())
        }
        fn answered(&mut self, _k: u64, _frame_crcs: Vec<Option<u32>>) -> Result<()> {
            Ok(())
        }
        fn report(&mut self, report: VehicleReport) -> Result<()> {
            self.reports.push(report);
            Ok(())
        }
    }

    #[test]
    fn drive_steps_the_node_through_the_source() {
        let mut config = crate::RunOptions::default().config().unwrap();
        config.n_max = 4;
        let credentials = coopnav::auth::Credentials::for_simulation(1);
        let mut node = Node::new(0, config, &credentials).unwrap();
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
        assert_eq!(drive(std::slice::from_mut(&mut node), &mut m).unwrap(), 3);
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
        assert!(drive(std::slice::from_mut(&mut node), &mut bad).is_err());
    }
}
