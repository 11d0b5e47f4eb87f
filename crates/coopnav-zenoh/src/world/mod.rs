//! The world process: it owns the truth, draws every measurement, plays the
//! radio channel and checks the vehicles' sets.
//!
//! The truth is that of `scenarios run`: the same configuration file, vehicle
//! models (the Medusa AUV with its velocity tracker, or the drone), sensors,
//! noise bounds and link model, built by [`scenarios::run::harness_parts`].
//! The world reproduces one slot of [`coopnav_sim::SimFleet::step`] with the
//! same generators (truth `seed`, noise `seed ^ NOISE_SALT`, links
//! `seed ^ LINK_SALT`) and the same order of draws, so that a lock-step run
//! over Zenoh gives bit for bit the in-process run's `x̂`, inputs and sets.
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
//! applied inputs. The vehicles report each fleet's state; the world checks
//! and tallies every fleet, so that its [`RunResult`] has every variant.
//!
//! # Files
//! `messages` (incoming samples, handshake, reports, planned restarts, the
//! slot loop and the end), `rejoin` (hellos and byes mid-run, vehicles that
//! come back without a plan), `checks`
//! (the checks and tallies of `scenarios run`), `record` (the slot log and
//! the transport summary), `shadows` (the shadow fleets' verdicts, checks
//! and tallies); this file owns the truth and runs the slots.

mod checks;
mod messages;
mod record;
mod rejoin;
mod shadows;

use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use ccg_core::{Ccg, Containment};
use coopnav::{Measurement, broadcaster};
use coopnav_sim::{
    BoxedVehicle, Delivery as SimDelivery, LINK_SALT, MeasurementModel, NOISE_SALT, Restart,
    SimSetup, Vehicle, draw_measurements,
};
use rand::SeedableRng;
use rand::rngs::StdRng;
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
use crate::wire::{Delivery, FrameVerdict, SlotMsg, ToVehicle, VehicleReport};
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
    setup: SimSetup,
    /// Sealed control messages out (slot messages, join priors, refusals, end).
    out: ControlOut,
    /// The vehicles' control messages in.
    opener: Opener,
    rx: mpsc::Receiver<Received>,
    _subs: Vec<zenoh::pubsub::Subscriber<()>>,
    vehicles: Vec<BoxedVehicle>,
    truth_rng: StdRng,
    noise_rng: StdRng,
    link_rng: StdRng,
    /// Gilbert–Elliott state of every receiver's link.
    bad_state: Vec<bool>,
    held: Vec<[f64; 2]>,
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
    pub fn new(opts: WorldOptions) -> Result<World> {
        let resolved = opts.run.resolve()?;
        resolved.check_restarts(&opts.restarts)?;
        let (mut setup, vehicles) = resolved.world()?;
        setup.restarts.clone_from(&opts.restarts);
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
            transport::subscribe(&session, &keys::peers(fleet), tx)?,
        ];
        let seed = setup.seed;
        // As the harness: the launch inputs, or every node's u_0, over slot 0 → 1.
        let held = match &setup.launch {
            Some(u) => u.clone(),
            None => coopnav::Node::new(0, setup.config.clone(), &opts.security.credentials)?
                .inputs()
                .to_vec(),
        };
        let configs: Vec<_> = (0..resolved.n_fleets())
            .map(|f| resolved.fleet_config(f))
            .collect();
        let fingerprints = crate::vehicle::fingerprints(&configs);
        let truth0 = vehicles.iter().map(Vehicle::position).collect();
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
            vehicles,
            truth_rng: StdRng::seed_from_u64(seed),
            noise_rng: StdRng::seed_from_u64(seed ^ NOISE_SALT),
            link_rng: StdRng::seed_from_u64(seed ^ LINK_SALT),
            bad_state: vec![false; n],
            held,
            live: vec![false; n],
            incarnation: vec![0; n],
            heard: vec![BTreeMap::new(); n],
            reports: BTreeMap::new(),
            shadow_reports: vec![BTreeMap::new(); n_shadows],
            shadow_crcs: Vec::new(),
            report_at: BTreeMap::new(),
            answered: BTreeMap::new(),
            k: 0,
            t0: None,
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
            setup,
        })
    }

    fn n(&self) -> usize {
        self.setup.config.n_vehicles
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
        let key = keys::sense(self.setup.config.fleet_id, vehicle);
        let to = Some(Member::Vehicle(vehicle));
        self.summary.sense_bytes += self.out.send(&key, Stream::Sense, to, &msg.encode())? as u64;
        Ok(())
    }

    /// The measurements of every vehicle in slot `k`, drawn by the harness's
    /// own [`draw_measurements`] (so noise modes and the draw order are
    /// those of `SimFleet`).
    fn measurements(&mut self, now: &[[f64; 2]], s: usize) -> Vec<Vec<Measurement>> {
        let model = MeasurementModel::of(&self.setup);
        draw_measurements(now, s, &model, false, &mut self.noise_rng)
    }

    /// Receiver `i`'s link outcome in this slot: the harness's draws, in
    /// its order (loss, then late, then corruption).
    fn draw_delivery(&mut self, i: usize) -> Delivery {
        match self
            .setup
            .link
            .draw(&mut self.bad_state[i], &mut self.link_rng)
        {
            SimDelivery::OnTime => Delivery::OnTime,
            SimDelivery::Lost => Delivery::Lost,
            SimDelivery::Late => Delivery::Late,
            SimDelivery::Corrupted(at, mask) => Delivery::Corrupted {
                at: at as u64,
                mask,
            },
        }
    }

    /// Slot 0, as `scenarios run` records it: the sizes and (when sets are
    /// checked) the checks of the priors `X_0` of the vehicles that started
    /// (every node builds the same one from the shared configuration).
    fn check_priors(&mut self) -> Result<()> {
        let now: Vec<[f64; 2]> = self.vehicles.iter().map(Vehicle::position).collect();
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

    /// Runs one slot (lock-step, or on the real-time clock).
    ///
    /// # Errors
    /// A Zenoh failure, a failed vehicle model or set query.
    pub fn step(&mut self) -> Result<SlotRecord> {
        let n = self.n();
        let dt = self.setup.config.dt;
        let k = self.k + 1;
        self.k = k;
        // Restarts, as in the harness: nodes going down, nodes coming up.
        for r in self.opts.restarts.clone() {
            if r.down_from == k && r.down_from > 1 && r.vehicle < n {
                self.live[r.vehicle] = false;
                // As the harness: the vehicle holds the input it applied in
                // the last slot, not the one its node computed there.
                self.reports.remove(&r.vehicle);
                crate::out!("@kill {}", r.vehicle);
            }
            if r.up_at == Some(k) && r.vehicle < n {
                self.bring_up(r)?;
            }
        }
        // Vehicles that came back (or started late) without a plan.
        self.accept_rejoins(k)?;
        // 1. Truth: each vehicle applies the input it reported for k − 1
        //    (its node's own input); one that did not report holds its last.
        let previous = std::mem::take(&mut self.reports);
        for r in &mut self.shadow_reports {
            r.clear();
        }
        self.shadow_crcs.clear();
        self.report_at.clear();
        self.answered.clear();
        let applied: Vec<[f64; 2]> = (0..n)
            .map(|i| previous.get(&i).map_or(self.held[i], |r| r.input))
            .collect();
        self.held.clone_from(&applied);
        for (i, (v, u)) in self.vehicles.iter_mut().zip(&applied).enumerate() {
            v.step(*u, dt, &mut self.truth_rng)
                .map_err(|e| Error::Protocol(format!("slot {k}: vehicle {i}'s model: {e}")))?;
        }
        let now: Vec<[f64; 2]> = self.vehicles.iter().map(Vehicle::position).collect();
        // 2. Measurements and link outcomes, in the harness's order.
        let s = broadcaster(k, n);
        let mut measurements = self.measurements(&now, s);
        let deliveries: Vec<Delivery> = (0..n)
            .map(|i| {
                if i == s {
                    Delivery::OnTime
                } else {
                    self.draw_delivery(i)
                }
            })
            .collect();
        let want_set = self.opts.check_every > 0
            && (k.is_multiple_of(self.opts.check_every) || k == self.steps());
        // 3. The broadcaster first.
        self.late_now.clear();
        let (broadcast_by, slot_end) = if self.opts.realtime {
            let period = Duration::from_secs_f64(dt);
            let t0 = *self.t0.get_or_insert_with(Instant::now);
            let start = t0 + period.saturating_mul(u32::try_from(k - 1).unwrap_or(u32::MAX));
            std::thread::sleep(start.saturating_duration_since(Instant::now()));
            (start + period / 2, start + period)
        } else {
            let t = Instant::now() + self.opts.slot_timeout;
            (t, t)
        };
        let started = Instant::now();
        // The shadow fleets are told the driving fleet's applied inputs.
        let applied_msg = if self.shadow_reports.is_empty() {
            Vec::new()
        } else {
            applied.clone()
        };
        if self.live[s] {
            let msg = SlotMsg {
                k,
                measurements: std::mem::take(&mut measurements[s]),
                frame: None,
                want_set,
                shadows: Vec::new(),
                applied: applied_msg.clone(),
            };
            self.send(s, &ToVehicle::Slot(msg))?;
            // Its answer (the frame is out), not its reduction.
            self.collect(&[s], true, broadcast_by)?;
        }
        let answer = self.answered.get(&s).copied();
        let crc = answer
            .map(|a| a.0)
            .or_else(|| self.reports.get(&s).map(|r| r.frame_crc))
            .flatten();
        // 4. Every receiver, with its link's verdict on the frame.
        let receivers: Vec<usize> = (0..n).filter(|&i| i != s && self.live[i]).collect();
        for &i in &receivers {
            let frame = crc.map(|crc| FrameVerdict {
                sender: s,
                crc,
                delivery: deliveries[i],
            });
            if frame.is_some() {
                if deliveries[i] == Delivery::Lost {
                    self.summary.frames_lost += 1;
                } else {
                    self.summary.frames_delivered += 1;
                }
            }
            let msg = SlotMsg {
                k,
                measurements: std::mem::take(&mut measurements[i]),
                frame,
                want_set,
                shadows: self.shadow_verdicts(s, deliveries[i]),
                applied: applied_msg.clone(),
            };
            self.send(i, &ToVehicle::Slot(msg))?;
        }
        let slot_end = if self.opts.realtime {
            slot_end
        } else {
            Instant::now() + self.opts.slot_timeout
        };
        let mut everyone = receivers.clone();
        if answer.is_some() || self.reports.contains_key(&s) {
            everyone.push(s);
        }
        self.collect(&everyone, false, slot_end)?;
        let latency = started.elapsed();
        let last_receiver = receivers
            .iter()
            .filter_map(|i| self.report_at.get(i).copied())
            .max();
        let frame_to_receivers = match (answer, last_receiver) {
            (Some((_, a)), Some(r)) => Some(r.saturating_duration_since(a)),
            _ => None,
        };
        let frame_bytes = self
            .reports
            .get(&s)
            .map_or(0, |r| r.events.broadcast_bytes as usize);
        // 5. Checks, tallies and the record.
        let t_checks = Instant::now();
        let sets: BTreeMap<usize, Vec<u8>> = self
            .reports
            .values_mut()
            .filter_map(|r| Some((r.vehicle, r.set_json.take()?)))
            .collect();
        let mut all_sets = vec![sets];
        all_sets.extend(self.shadow_sets());
        let verdicts = if self.opts.realtime {
            // The checks must not hold up the slot clock: after the run.
            self.deferred.push((k, all_sets, now.clone()));
            BTreeMap::new()
        } else {
            let mut driving = BTreeMap::new();
            for (f, sets) in all_sets.iter().enumerate() {
                let v = self.check_slot(k, f, sets, &now)?;
                if f == 0 {
                    driving = v;
                }
            }
            driving
        };
        let crc_known: Vec<Option<Delivery>> = (0..n).map(|i| crc.map(|_| deliveries[i])).collect();
        self.scoreboard.tally(k, 0, &self.reports, &crc_known);
        self.tally_shadows(k);
        self.scoreboard
            .advance(k, &self.reports, applied, now.clone());
        self.query_s += t_checks.elapsed().as_secs_f64();
        let mut records = Vec::new();
        for rep in self.reports.values() {
            let i = rep.vehicle;
            let check = verdicts.get(&i);
            let contains = check.map(|c| {
                let (a, b) = (verdict_name(&c.fleet_inside), verdict_name(&c.own_inside));
                if a == "outside" || b == "outside" {
                    "outside".to_string()
                } else if a == "inside" && b == "inside" {
                    "inside".to_string()
                } else {
                    "undecided".to_string()
                }
            });
            let own_area = check.and_then(|c| c.area).map(|a| [a.inner, a.outer]);
            self.step_sum += (rep.step_micros + rep.settle_micros) as f64 / 1000.0;
            self.step_count += 1;
            let events = EventCountsRecord::from(rep.events);
            let e = &mut self.summary.events;
            e.faults += events.faults;
            e.rejected_authentication += events.rejected_authentication;
            e.rejected_other += events.rejected_other;
            e.missing += events.missing;
            e.desynchronized += events.desynchronized;
            e.resynchronized += events.resynchronized;
            e.fallbacks += events.fallbacks;
            records.push(VehicleRecord {
                vehicle: rep.vehicle,
                x_hat_bits: bits(&rep.x_hat),
                inputs_bits: bits(&rep.inputs),
                order: rep.order,
                n_generators: rep.n_generators,
                n_constraints: rep.n_constraints,
                in_sync: rep.in_sync,
                contains,
                own_area,
                events,
                step_micros: rep.step_micros,
                settle_micros: rep.settle_micros,
            });
        }
        let synchronized = records
            .windows(2)
            .all(|w| w[0].x_hat_bits == w[1].x_hat_bits && w[0].inputs_bits == w[1].inputs_bits);
        if synchronized {
            self.summary.synchronized_slots += 1;
        } else if records.iter().all(|r| r.in_sync) {
            self.summary.unreported_desync += 1;
        }
        let ms = latency.as_secs_f64() * 1000.0;
        self.latency_sum += ms;
        self.summary.max_slot_ms = self.summary.max_slot_ms.max(ms);
        self.summary.slots = k;
        let delivered = receivers
            .iter()
            .filter(|&&i| deliveries[i] != Delivery::Lost)
            .count();
        let verdict_list: Vec<&str> = records
            .iter()
            .filter_map(|r| r.contains.as_deref())
            .collect();
        let containment = if verdict_list.is_empty() {
            "-"
        } else if verdict_list.contains(&"outside") {
            "OUTSIDE"
        } else if verdict_list.iter().all(|v| *v == "inside") {
            "ok"
        } else {
            "undecided"
        };
        self.say(&format!(
            "slot {k:>3}/{}  broadcaster {s}  frame {frame_bytes} B  delivered {delivered}/{}  sync {}  containment {}  {ms:.1} ms",
            self.steps(),
            receivers.len(),
            if synchronized { "yes" } else { "NO" },
            containment,
        ));
        Ok(SlotRecord {
            k,
            broadcaster: s,
            truth_bits: bits(
                &self
                    .vehicles
                    .iter()
                    .map(Vehicle::position)
                    .collect::<Vec<_>>(),
            ),
            vehicles: records,
            synchronized,
            latency_micros: u64::try_from(latency.as_micros()).unwrap_or(u64::MAX),
            frame_to_receivers_micros: frame_to_receivers
                .map(|d| u64::try_from(d.as_micros()).unwrap_or(u64::MAX)),
            frame_bytes,
            late: std::mem::take(&mut self.late_now),
        })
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
        let cpu0 = procstat::cpu_ms();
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
            cpu: Some(procstat::cpu_ms().saturating_sub(cpu0) as f64 / 1000.0),
        };
        let World {
            scoreboard,
            resolved,
            summary,
            opts,
            ..
        } = self;
        let result = scoreboard.result(&resolved, timing)?;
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
