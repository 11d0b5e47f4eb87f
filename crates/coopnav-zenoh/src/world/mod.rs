//! The world process: it owns the truth, draws every measurement, plays the
//! radio channel and checks the vehicles' sets.
//!
//! The truth is that of `scenarios run`: the same configuration file, vehicle
//! models (the Medusa AUV with its velocity tracker, or the drone), sensors,
//! noise bounds and link model, built by [`scenarios::run::harness_parts`].
//! The world process is [`coopnav_sim::World`] plus publishing: the simulated
//! world owns the truth, the generators and their draw order, the verdicts,
//! the held inputs, restarts and the counters, and this process is one more
//! driver of it, as [`coopnav_sim::SimFleet`] is the in-memory one. Per slot
//! it reports the vehicles that went down or came back
//! ([`coopnav_sim::World::node_down`], [`coopnav_sim::World::node_up`]),
//! calls [`coopnav_sim::World::begin_slot`], sends every vehicle its
//! measurements and verdicts, gathers the reports and hands them to
//! [`coopnav_sim::World::end_slot`] as [`coopnav_sim::NodeSlotReport`]s
//! (`slot`), so that a lock-step run over Zenoh gives bit for bit the
//! in-process run's `x̂`, inputs and sets.
//!
//! A vehicle that is down (never started, killed, lost, restarted by hand)
//! holds the input it *applied* in its last slot, whether or not its node's
//! report of that slot arrived: the simulated world's rule, and the one of
//! the in-process run's restarts.
//! Supported: the whole link model of the harness (independent or bursty
//! loss, corruption, one-slot-late frames), vehicles that never start and
//! vehicles killed and restarted ([`WorldOptions::restarts`]); not the
//! harness's fault injection (`SimSetup::faults`, which `scenarios` does not
//! use either).
//!
//! # The radio channel
//! Vehicles receive each other's frames directly (see [`crate::vehicle`]).
//! Per slot the world draws every receiver's link outcome exactly as the
//! harness does and sends it, with the CRC of the broadcaster's frame, in
//! that receiver's slot message ([`crate::wire::FrameVerdict`]). It also
//! listens to the frame keys and the presence pings, only to count the bytes
//! on the wire.
//!
//! # Lock-step clock
//! Slot `k`: the truth moves with the inputs the vehicles reported for
//! `k − 1`; the broadcaster is sent its tick first and the world waits for
//! its answer ([`crate::wire::ToWorld::Answered`], sent once `Node::respond`
//! is done and the frame is out, with the frame's CRC), not for its
//! reduction; then every receiver gets its tick (measurements and link
//! verdict) and the world waits for everyone's reports. A vehicle that does not report within `slot_timeout` is declared
//! lost, holds its last input, and the fleet goes on without it.
//!
//! # Real-time clock (`--realtime`)
//! Slot `k` starts at `t₀ + (k − 1) Δt` on the world's clock (`Δt` = 0.5 s in
//! both paper experiments). The broadcaster has until the middle of the slot
//! to publish its frame and report; every receiver has until the end of the
//! slot to report. A vehicle late for its deadline is reported, holds its
//! last input, and the fleet goes on; the late vehicle itself steps the
//! slots it was sent in order when it catches up. The world checks the sets
//! after the last slot, so that its own checks never hold up the clock.
//!
//! # Shadow observers
//! The run's other observers (the file's `variants` after the first, as in
//! `scenarios run`) run as shadow fleets: every vehicle process runs one node
//! per observer, each shadow fleet on its own frame keys. The world sends
//! every receiver, besides the driving fleet's verdict, one verdict per
//! shadow fleet on that fleet's broadcaster frame, with the same link draw
//! (a frame drawn late is lost to a shadow fleet, as in
//! [`coopnav_sim::SimFleet`]), and every vehicle the driving fleet's
//! applied inputs. The vehicles report each fleet's state; the world records
//! every fleet with `scenarios run`'s recorder, so that its [`RunResult`]
//! has every variant.
//!
//! # Files
//! `slot` (one slot in the simulated world's phases), `reports` (a vehicle's
//! report as the simulated world takes it), `messages` (incoming samples,
//! handshake, reports, planned restarts, the slot loop and the end),
//! `rejoin` (hellos and byes mid-run, vehicles that come back without a
//! plan), `participant` (the world in a clocked mission), `checks`
//! (the run's record, by `scenarios run`'s recorder), `record` (the slot log
//! and the transport summary), `shadows` (the shadow fleets' verdicts and
//! sets); this file builds the world and runs it.

mod checks;
mod messages;
mod participant;
mod record;
mod rejoin;
mod reports;
mod shadows;
mod slot;

use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use ccg_core::{Ccg, Containment};
use coopnav_sim::{BoxedVehicle, Restart, SimSetup};
use scenarios::run::{RunResult, Timing};

pub use checks::{Scoreboard, SetCheck, check_set};
pub use record::{
    EventCountsRecord, ProcessUse, SlotRecord, Summary, VehicleRecord, exit_status, print_summary,
};
pub use rejoin::{REJOIN_AREA, REJOIN_OWN_RADIUS};

use crate::control::{self, ControlOut, Opener, Sealer, Stream};
use crate::error::{Error, Result};
use crate::options::{Resolved, RunOptions};
use crate::pki::Member;
use crate::secrets::Security;
use crate::transport::{self, Received};
use crate::wire::{ToVehicle, VehicleReport};
use crate::{acl, keys, procstat};

/// How the world runs.
#[derive(Debug, Clone)]
pub struct WorldOptions {
    /// The run.
    pub run: RunOptions,
    /// Endpoints to listen on (`quic/127.0.0.1:PORT`).
    pub listen: Vec<String>,
    /// The world's certificate, key and credentials.
    pub security: Security,
    /// How long to wait for the vehicles' hellos before slot 1.
    pub join_timeout: Duration,
    /// Lock-step: how long to wait for a vehicle's report in a slot; real
    /// time: how long a vehicle may be late in every slot before it is
    /// declared lost.
    pub slot_timeout: Duration,
    /// A clocked mission from this UNIX time `[ms]` (`participant`).
    pub start_at_ms: Option<u64>,
    /// Real time: slots of `Δt` seconds on the world's clock (see the module
    /// docs) instead of lock-step.
    pub realtime: bool,
    /// Check containment every this many slots (and in the last); 0: never.
    /// 1 (every slot) gives the summary of `scenarios run`.
    pub check_every: u64,
    /// Per-slot records, one JSON object a line.
    pub log: Option<PathBuf>,
    /// The summary as JSON.
    pub summary: Option<PathBuf>,
    /// The run as `scenarios run` records it ([`RunResult`]), as JSON.
    pub result: Option<PathBuf>,
    /// No per-slot progress lines.
    pub quiet: bool,
    /// Vehicles killed and restarted ([`coopnav_sim::Restart`]: down from
    /// slot `down_from`, rejoining with [`coopnav::Node::join`] at `up_at`).
    /// The world prints `@kill I` and `@start I` for `launch` to act on,
    /// waits for the restarted vehicle's hello and sends it the harness's
    /// join prior.
    pub restarts: Vec<Restart>,
}

/// The world.
pub struct World {
    opts: WorldOptions,
    resolved: Resolved,
    /// Sealed control messages out (slot messages, join priors, refusals, end).
    out: ControlOut,
    /// The vehicles' control messages in.
    opener: Opener,
    rx: mpsc::Receiver<Received>,
    _subs: Vec<zenoh::pubsub::Subscriber<()>>,
    /// The simulated world: the truth, the generators and their draw order,
    /// the verdicts, the held inputs and the counters, as in the in-process
    /// run.
    sim: coopnav_sim::World<BoxedVehicle>,
    /// Whether each vehicle's process is in the run (the world reports each
    /// change to `sim` between slots).
    live: Vec<bool>,
    /// Incarnation of every vehicle's current process (0: none yet).
    incarnation: Vec<u32>,
    /// Per vehicle, the peers `(vehicle → incarnation)` it hears.
    heard: Vec<BTreeMap<usize, u32>>,
    reports: BTreeMap<usize, VehicleReport>,
    /// This slot's reports of the shadow fleets (`[f − 1]`: fleet `f`).
    shadow_reports: Vec<BTreeMap<usize, VehicleReport>>,
    /// This slot's CRCs of the shadow broadcasters' frames (`[f − 1]`).
    shadow_crcs: Vec<Option<u32>>,
    /// When this slot's reports arrived.
    report_at: BTreeMap<usize, Instant>,
    /// This slot's [`crate::wire::ToWorld::Answered`]: frame CRC and arrival.
    answered: BTreeMap<usize, (Option<u32>, Instant)>,
    k: u64,
    /// Real time: the start of slot 1.
    t0: Option<Instant>,
    /// Real time: vehicles late in the current slot.
    late_now: Vec<usize>,
    /// Hellos of vehicles that are down (a restarted process).
    rejoin_hello: Vec<bool>,
    /// The configuration fingerprints of the run's observer fleets.
    fingerprints: Vec<u64>,
    scoreboard: Scoreboard,
    summary: Summary,
    latency_sum: f64,
    step_sum: f64,
    step_count: u64,
    query_s: f64,
    /// Real time: the sets of every slot, checked after the run.
    deferred: Vec<Deferred>,
    /// The run is ending: no more slots, a signal no longer interrupts.
    ending: bool,
    /// Real time: the first slot of each vehicle's run of late slots.
    late_since: Vec<Option<u64>>,
    /// A clocked mission: the world as one participant.
    participant: Option<participant::Participant>,
}

/// A slot's sets (JSON, per fleet and by vehicle) and truth, to be checked
/// later.
type Deferred = (u64, Vec<BTreeMap<usize, Vec<u8>>>, Vec<[f64; 2]>);

fn bits(v: &[[f64; 2]]) -> Vec<[u64; 2]> {
    v.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect()
}

fn verdict_name(c: &Containment) -> &'static str {
    match c {
        Containment::Outside => "outside",
        Containment::Inside { .. } => "inside",
        _ => "undecided",
    }
}

impl World {
    /// Builds the truth and opens the world's session (listening on
    /// `opts.listen`), subscribed to the fleet's input, frame and presence
    /// keys.
    ///
    /// # Errors
    /// Invalid options or a Zenoh failure.
    pub fn new(mut opts: WorldOptions) -> Result<World> {
        let resolved = opts.run.resolve()?;
        resolved.check_restarts(&opts.restarts)?;
        let (mut setup, vehicles) = resolved.world()?;
        if !setup.faults.bad_range_at.is_empty() || !setup.faults.corrupt_message_at.is_empty() {
            return Err(Error::Args("fault injection is not supported".into()));
        }
        let n = setup.config.n_vehicles;
        let fleet = setup.config.fleet_id;
        let acl = acl::fleet_acl(fleet, n);
        let session = transport::open(&opts.listen, &[], &opts.security.tls, Some(&acl))?;
        let auth = control::control_auth(&opts.security.credentials, fleet);
        let out = ControlOut::new(session.clone(), Sealer::new(auth.clone(), Member::World));
        let opener = Opener::new(auth, Member::World);
        let (tx, rx) = mpsc::channel();
        let subs = vec![
            transport::subscribe(&session, &keys::inputs(fleet), tx.clone())?,
            transport::subscribe(&session, &keys::frames(fleet), tx.clone())?,
            transport::subscribe(&session, &keys::shadow_frames(fleet), tx.clone())?,
            transport::subscribe(&session, &keys::peers(fleet), tx.clone())?,
        ];
        let (participant, t0, subs) =
            participant::Participant::setup(&mut opts, &resolved, &session, tx, subs)?;
        let configs: Vec<_> = (0..resolved.n_fleets())
            .map(|f| resolved.fleet_config(f))
            .collect();
        let fingerprints = crate::vehicle::fingerprints(&configs);
        // Restarts are reported to the world as they happen (`membership`).
        setup.restarts.clear();
        let sim = coopnav_sim::World::with_vehicles(setup, vehicles).map_err(slot::sim_error)?;
        let truth0 = sim.truth();
        let scoreboard = Scoreboard::new(&resolved, truth0);
        let n_shadows = resolved.shadows.len();
        let summary = Summary {
            observers: (0..resolved.n_fleets())
                .map(|f| resolved.fleet_config(f).variant.label().to_string())
                .collect(),
            ..Summary::default()
        };
        Ok(World {
            opts,
            resolved,
            out,
            opener,
            rx,
            _subs: subs,
            sim,
            live: vec![false; n],
            incarnation: vec![0; n],
            heard: vec![BTreeMap::new(); n],
            reports: BTreeMap::new(),
            shadow_reports: vec![BTreeMap::new(); n_shadows],
            shadow_crcs: Vec::new(),
            report_at: BTreeMap::new(),
            answered: BTreeMap::new(),
            k: 0,
            t0,
            late_now: Vec::new(),
            rejoin_hello: vec![false; n],
            fingerprints,
            scoreboard,
            summary,
            latency_sum: 0.0,
            step_sum: 0.0,
            step_count: 0,
            query_s: 0.0,
            deferred: Vec::new(),
            ending: false,
            late_since: vec![None; n],
            participant,
        })
    }

    fn n(&self) -> usize {
        self.setup().config.n_vehicles
    }

    fn setup(&self) -> &SimSetup {
        self.sim.setup()
    }

    fn steps(&self) -> u64 {
        self.resolved.steps()
    }

    fn say(&self, line: &str) {
        if !self.opts.quiet {
            crate::out!("{line}");
        }
    }

    fn send(&mut self, vehicle: usize, msg: &ToVehicle) -> Result<()> {
        let key = keys::sense(self.setup().config.fleet_id, vehicle);
        let to = Some(Member::Vehicle(vehicle));
        self.summary.sense_bytes += self.out.send(&key, Stream::Sense, to, &msg.encode())? as u64;
        Ok(())
    }

    /// Slot 0, as `scenarios run` records it: the sizes and (when sets are
    /// checked) the checks of the priors `X_0` of the vehicles that started
    /// (every node builds the same one from the shared configuration).
    fn check_priors(&mut self) -> Result<()> {
        let now = self.sim.truth();
        for f in 0..self.resolved.n_fleets() {
            let mut sets = BTreeMap::new();
            for &i in &self.summary.started {
                let node = coopnav::Node::new(
                    i,
                    self.resolved.fleet_config(f),
                    &self.opts.security.credentials,
                )?;
                sets.insert(i, node.fleet_set().clone());
            }
            self.scoreboard.sizes(
                f,
                sets.values()
                    .map(|s: &Ccg| (s.n_generators(), s.n_constraints())),
            );
            if self.opts.check_every == 0 {
                sets.clear();
            }
            self.scoreboard.check(0, f, &sets, &now)?;
        }
        Ok(())
    }

    /// Parses and checks the sets of fleet `f` in slot `k`; keeps the last
    /// area of each vehicle of the driving fleet for the summary.
    fn check_slot(
        &mut self,
        k: u64,
        f: usize,
        json: &BTreeMap<usize, Vec<u8>>,
        now: &[[f64; 2]],
    ) -> Result<BTreeMap<usize, SetCheck>> {
        let mut sets = BTreeMap::new();
        for (&i, bytes) in json {
            let set: Ccg = serde_json::from_slice(bytes)
                .map_err(|e| Error::Protocol(format!("slot {k}: set of vehicle {i}: {e}")))?;
            sets.insert(i, set);
        }
        let verdicts = self.scoreboard.check(k, f, &sets, now)?;
        if f > 0 {
            return Ok(verdicts);
        }
        for (&i, c) in &verdicts {
            if let Some(a) = c.area {
                let a = [a.inner, a.outer];
                match self.summary.final_areas.iter_mut().find(|(v, _)| *v == i) {
                    Some(entry) => entry.1 = a,
                    None => self.summary.final_areas.push((i, a)),
                }
            }
        }
        Ok(verdicts)
    }

    /// Runs the handshake, every slot and the shutdown; writes the log, the
    /// summary and the [`RunResult`] if asked, and prints the summary of
    /// `scenarios run` followed by the transport's.
    ///
    /// # Errors
    /// A Zenoh or file failure.
    /// A signal (SIGINT, SIGTERM) ends the run after the current slot's
    /// wait: the world sends its end message, checks and writes what it has,
    /// and the summary says which signal stopped it.
    ///
    /// # Errors
    /// A Zenoh or file failure (every vehicle that said hello is still told
    /// that the run is over).
    pub fn run(mut self) -> Result<(Summary, RunResult)> {
        let mut log = match &self.opts.log {
            Some(p) => Some(std::io::BufWriter::new(std::fs::File::create(p)?)),
            None => None,
        };
        let started = Instant::now();
        let cpu0 = scenarios::run::process_cpu_seconds();
        let slots = self.run_slots(&mut log);
        self.ending = true;
        match slots {
            Ok(()) => {}
            Err(Error::Stopped(s)) => {
                self.summary.stopped_by = Some(s);
                self.say(&format!(
                    "stopped by signal {s} after slot {}: ending the run",
                    self.summary.slots
                ));
            }
            Err(e) => {
                self.end_all();
                return Err(e);
            }
        }
        self.summary.wall_s = started.elapsed().as_secs_f64();
        let mut gone: Vec<usize> = self.summary.lost.clone();
        gone.retain(|&v| !self.live[v]);
        gone.sort_unstable();
        gone.dedup();
        self.summary.lost_at_end = gone;
        let t_checks = Instant::now();
        for (k, sets, now) in std::mem::take(&mut self.deferred) {
            for (f, sets) in sets.iter().enumerate() {
                self.check_slot(k, f, sets, &now)?;
            }
        }
        self.query_s += t_checks.elapsed().as_secs_f64();
        if let Some(mut log) = log {
            log.flush()?;
        }
        // Shut down: every vehicle that said hello is told, the live ones say bye.
        self.end_all();
        let deadline = Instant::now() + Duration::from_secs(3);
        let alive = self.live.iter().filter(|&&l| l).count();
        while self.summary.processes.len() < alive && self.pump(deadline)? {}
        self.summary.processes.sort_by_key(|p| p.vehicle);
        self.summary.processes.insert(
            0,
            ProcessUse {
                vehicle: None,
                cpu_ms: procstat::cpu_ms(),
                max_rss_kib: procstat::max_rss_kib(),
            },
        );
        let slots = self.summary.slots.max(1) as f64;
        self.summary.mean_slot_ms = self.latency_sum / slots;
        self.summary.mean_step_ms = self.step_sum / (self.step_count.max(1) as f64);
        self.summary.control_rejected = self.opener.rejected.total();
        let counters = self.sim.counters();
        self.summary.synchronized_slots = counters.synchronized_slots as u64;
        self.summary.unreported_desync = counters.unreported_desync as u64;
        let rec = self.scoreboard.record();
        self.summary.containment_checks = rec.checks as u64;
        self.summary.containment_outside = rec.failures.len() as u64;
        self.summary.containment_undecided = rec.undecided as u64;
        let timing = Timing {
            total: self.summary.wall_s,
            observers: self.step_sum / 1000.0,
            queries: self.query_s,
            vehicles: 0.0,
            threads: 1,
            cpu: cpu0
                .zip(scenarios::run::process_cpu_seconds())
                .map(|(a, b)| b - a),
        };
        let World {
            scoreboard,
            resolved,
            summary,
            opts,
            ..
        } = self;
        let result = scoreboard.result(&resolved, timing, counters.into())?;
        if let Some(p) = &opts.summary {
            let json = serde_json::to_vec_pretty(&summary)
                .map_err(|e| Error::Io(std::io::Error::other(e)))?;
            std::fs::write(p, json)?;
        }
        if let Some(p) = &opts.result {
            let json = serde_json::to_vec_pretty(&result)
                .map_err(|e| Error::Io(std::io::Error::other(e)))?;
            std::fs::write(p, json)?;
        }
        if opts.check_every == 1 {
            crate::out::text(&scenarios::summary::run_section(
                &result,
                &scenarios::summary::RunContext {
                    config: resolved.describe.clone(),
                    quick: false,
                },
            ));
        } else {
            crate::out!(
                "(sets checked every {} slots: the scenarios summary needs every slot, `--check-every 1`)",
                opts.check_every
            );
        }
        print_summary(&summary, resolved.fleet.n_vehicles);
        Ok((summary, result))
    }
}
