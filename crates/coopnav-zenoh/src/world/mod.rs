//! The world process: it owns the truth, draws every measurement, carries the
//! frames through the link model and checks the vehicles' sets.
//!
//! It reproduces one slot of [`coopnav::sim::SimFleet::step`] with the same
//! generators (truth `seed`, noise `seed ^ NOISE_SALT`, links
//! `seed ^ LINK_SALT`) and the same order of draws, so that a lock-step run
//! over Zenoh gives bit for bit the in-process harness's `x̂`, inputs and
//! sets. Supported: single-integrator truth, uniform noise, independent loss
//! (`--loss`), vehicles that never start and vehicles killed and restarted
//! ([`WorldOptions::restarts`]); not (yet) the harness's fault injection,
//! noise extremes, bursts, corruption or late frames.
//!
//! # Frames go through the world
//! Vehicles publish their frames on `coopnav/<fleet>/frame/<vehicle>`; the
//! world subscribes to them and forwards each to every receiver inside its
//! [`ToVehicle::Slot`] message, after drawing that receiver's link outcome
//! from the link generator. The simulated radio is thus a Zenoh process, and
//! a lossy run is reproducible from its seed. Everything published on the
//! fleet's frame keys is forwarded, whatever its origin: the nodes themselves
//! reject what is not theirs.
//!
//! # Lock-step clock
//! Slot `k`: the truth moves with the inputs the vehicles reported for
//! `k − 1`; the broadcaster is sent its tick first and the world waits for its
//! report and frame; then every receiver gets its tick (measurements and
//! delivered frames) and the world waits for all their reports. A vehicle
//! that does not report within `slot_timeout` is declared lost, holds its
//! last input, and the fleet goes on without it.
//!
//! # Real-time clock (`--realtime`)
//! Slot `k` starts at `t₀ + (k − 1) Δt` on the world's clock (`Δt` = 0.5 s in
//! both paper experiments). The broadcaster has until the middle of the slot
//! to publish its frame and report (a frame later than that is forwarded in
//! the next slot, where every receiver rejects it as stale); every receiver
//! has until the end of the slot to report. A vehicle late for its deadline
//! is reported, holds its last input, and the fleet goes on; the late
//! vehicle itself steps the slots it was sent in order when it catches up.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use ccg_core::{Ccg, Containment};
use coopnav::sim::{
    Dynamics, LINK_SALT, Loss, MeasurementModel, NOISE_SALT, Restart, SimSetup, SingleIntegrator,
    draw_measurements,
};
use coopnav::{JoinPrior, Measurement, broadcaster};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};
use zenoh::Session;

use crate::error::{Error, Result};
use crate::options::RunOptions;
use crate::transport::{self, Received};
use crate::wire::{EventCounts, SlotTick, ToVehicle, ToWorld, VehicleReport};
use crate::{keys, procstat};

/// How the world runs.
#[derive(Debug, Clone)]
pub struct WorldOptions {
    /// The run.
    pub run: RunOptions,
    /// Endpoints to listen on (`tcp/127.0.0.1:PORT`).
    pub listen: Vec<String>,
    /// How long to wait for the vehicles' hellos before slot 1.
    pub join_timeout: Duration,
    /// Lock-step: how long to wait for a vehicle's report in a slot.
    pub slot_timeout: Duration,
    /// Real time: slots of `Δt` seconds on the world's clock (see the module
    /// docs) instead of lock-step.
    pub realtime: bool,
    /// Check containment every this many slots (and in the last); 0: never.
    pub check_every: u64,
    /// Per-slot records, one JSON object a line.
    pub log: Option<PathBuf>,
    /// The summary as JSON.
    pub summary: Option<PathBuf>,
    /// No per-slot progress lines.
    pub quiet: bool,
    /// Vehicles killed and restarted ([`coopnav::sim::Restart`]: down from
    /// slot `down_from`, rejoining with [`coopnav::Node::join`] at `up_at`).
    /// The world prints `@kill I` and `@start I` for `launch` to act on,
    /// waits for the restarted vehicle's hello and sends it the harness's
    /// join prior.
    pub restarts: Vec<Restart>,
}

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
    /// Containment of the truth in the fleet set, when checked:
    /// `inside`, `outside` or `undecided`.
    pub contains: Option<String>,
    /// Bounds `[inner, outer]` on the area of the vehicle's own position set
    /// `[m²]`, when its set was checked (relative gap ≤ 5 %, ≤ 64 directions).
    pub own_area: Option<[f64; 2]>,
    /// The slot's events.
    pub events: EventCountsRecord,
    /// Wall time of the node's step `[µs]`.
    pub step_micros: u64,
}

/// [`EventCounts`] as logged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct EventCountsRecord {
    /// Skipped updates.
    pub faults: u32,
    /// Frames of another fleet rejected.
    pub rejected_other_fleet: u32,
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
            rejected_other_fleet: c.rejected_other_fleet,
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
    /// Frame copies delivered to receivers.
    pub frames_delivered: u64,
    /// Frame copies the link model dropped.
    pub frames_lost: u64,
    /// Payload bytes of frames the world received.
    pub frame_bytes_in: u64,
    /// Payload bytes of frames the world forwarded.
    pub frame_bytes_forwarded: u64,
    /// Payload bytes of the world's slot messages (measurements and frames).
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
    /// Vehicles whose configuration fingerprint differs from the world's.
    pub misconfigured: Vec<usize>,
}

/// The world.
pub struct World {
    opts: WorldOptions,
    setup: SimSetup,
    session: Session,
    rx: mpsc::Receiver<Received>,
    _subs: Vec<zenoh::pubsub::Subscriber<()>>,
    vehicles: Vec<SingleIntegrator>,
    truth_rng: StdRng,
    noise_rng: StdRng,
    link_rng: StdRng,
    held: Vec<[f64; 2]>,
    live: Vec<bool>,
    late: Vec<Vec<Vec<u8>>>,
    frames: Vec<(Option<usize>, Vec<u8>)>,
    reports: BTreeMap<usize, VehicleReport>,
    k: u64,
    /// Real time: the start of slot 1.
    t0: Option<Instant>,
    /// Real time: vehicles late in the current slot.
    late_now: Vec<usize>,
    /// Hellos of vehicles that are down (a restarted process).
    rejoin_hello: Vec<bool>,
    fingerprint: u32,
    summary: Summary,
    latency_sum: f64,
    step_sum: f64,
    step_count: u64,
}

fn bits(v: &[[f64; 2]]) -> Vec<[u64; 2]> {
    v.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect()
}

impl World {
    /// Opens the world's session (listening on `opts.listen`) and subscribes to
    /// the fleet's frame and input keys.
    ///
    /// # Errors
    /// Invalid options or a Zenoh failure.
    pub fn new(opts: WorldOptions) -> Result<World> {
        let setup = opts.run.setup()?;
        match setup.link.loss {
            Loss::None | Loss::Independent(_) => {}
            Loss::Bursts(_) => return Err(Error::Args("burst loss is not supported".into())),
        }
        let n = setup.config.n_vehicles;
        let fleet = setup.config.fleet_id;
        let session = transport::open(&opts.listen, &[])?;
        let (tx, rx) = mpsc::channel();
        let subs = vec![
            transport::subscribe(&session, &keys::frames(fleet), tx.clone())?,
            transport::subscribe(&session, &keys::inputs(fleet), tx)?,
        ];
        let seed = setup.seed;
        let vehicles = setup
            .truth
            .iter()
            .enumerate()
            .map(|(i, &p)| SingleIntegrator {
                position: p,
                disturbance: setup.disturbance,
                pattern: setup.noise_mode.disturbance_pattern(i),
            })
            .collect();
        // As the harness: vehicles apply their nodes' u_0 over slot 0 → 1.
        let reference = coopnav::Node::new(0, setup.config.clone())?;
        let held = reference.inputs().to_vec();
        let fingerprint = coopnav::frame::fingerprint(&setup.config);
        Ok(World {
            opts,
            session,
            rx,
            _subs: subs,
            vehicles,
            truth_rng: StdRng::seed_from_u64(seed),
            noise_rng: StdRng::seed_from_u64(seed ^ NOISE_SALT),
            link_rng: StdRng::seed_from_u64(seed ^ LINK_SALT),
            held,
            live: vec![false; n],
            late: vec![Vec::new(); n],
            frames: Vec::new(),
            reports: BTreeMap::new(),
            k: 0,
            t0: None,
            late_now: Vec::new(),
            rejoin_hello: vec![false; n],
            fingerprint,
            summary: Summary::default(),
            latency_sum: 0.0,
            step_sum: 0.0,
            step_count: 0,
            setup,
        })
    }

    fn n(&self) -> usize {
        self.setup.config.n_vehicles
    }

    fn say(&self, line: &str) {
        if !self.opts.quiet {
            println!("{line}");
        }
    }

    /// Handles one incoming sample, waiting at most until `deadline`.
    /// Returns `false` on timeout.
    fn pump(&mut self, deadline: Instant) -> Result<bool> {
        let wait = deadline.saturating_duration_since(Instant::now());
        let sample = match self.rx.recv_timeout(wait) {
            Ok(s) => s,
            Err(mpsc::RecvTimeoutError::Timeout) => return Ok(false),
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(Error::Zenoh("subscriber closed".into()));
            }
        };
        let from = keys::vehicle_of(&sample.key);
        if sample.key.contains("/frame/") {
            self.summary.frames_published += 1;
            self.summary.frame_bytes_in += sample.bytes.len() as u64;
            self.frames.push((from, sample.bytes));
            return Ok(true);
        }
        self.summary.report_bytes += sample.bytes.len() as u64;
        match ToWorld::decode(&sample.bytes) {
            Ok(ToWorld::Hello {
                vehicle,
                fingerprint,
                ..
            }) => {
                if vehicle < self.n() && !self.live[vehicle] && self.k == 0 {
                    self.live[vehicle] = true;
                    if fingerprint != self.fingerprint {
                        self.summary.misconfigured.push(vehicle);
                        self.say(&format!(
                            "vehicle {vehicle}: configuration fingerprint {fingerprint:#010x} is not the world's {:#010x}",
                            self.fingerprint
                        ));
                    }
                    self.say(&format!("vehicle {vehicle} is up"));
                } else if vehicle < self.n() && !self.live[vehicle] {
                    self.rejoin_hello[vehicle] = true;
                }
            }
            Ok(ToWorld::Report(rep)) => {
                // Only this slot's report of a live vehicle, on its own key.
                let known = rep.vehicle < self.n() && self.live[rep.vehicle];
                if known && rep.k == self.k && from == Some(rep.vehicle) {
                    if let Some(set) = &rep.set_json {
                        self.summary.set_json_bytes += set.len() as u64;
                    }
                    self.reports.insert(rep.vehicle, *rep);
                }
            }
            Ok(ToWorld::Bye {
                vehicle,
                cpu_ms,
                max_rss_kib,
                ..
            }) => self.summary.processes.push(ProcessUse {
                vehicle: Some(vehicle),
                cpu_ms,
                max_rss_kib,
            }),
            Err(e) => self.say(&format!("ignored a message on {}: {e}", sample.key)),
        }
        Ok(true)
    }

    /// Waits for the vehicles' hellos (all of them, or until the join timeout).
    ///
    /// # Errors
    /// A Zenoh failure, or no vehicle at all.
    pub fn handshake(&mut self) -> Result<()> {
        let deadline = Instant::now() + self.opts.join_timeout;
        while !self.live.iter().all(|&l| l) && self.pump(deadline)? {}
        let n = self.n();
        self.summary.started = (0..n).filter(|&i| self.live[i]).collect();
        self.summary.never_started = (0..n).filter(|&i| !self.live[i]).collect();
        if self.summary.started.is_empty() {
            return Err(Error::Timeout(format!(
                "no vehicle said hello within {:?}",
                self.opts.join_timeout
            )));
        }
        for i in &self.summary.never_started {
            self.say(&format!(
                "vehicle {i} never started: it holds its initial input"
            ));
        }
        Ok(())
    }

    fn send(&mut self, vehicle: usize, msg: &ToVehicle) -> Result<()> {
        let key = keys::sense(self.setup.config.fleet_id, vehicle);
        self.summary.sense_bytes += transport::put(&self.session, &key, msg.encode())? as u64;
        Ok(())
    }

    /// The measurements of every vehicle in slot `k`, drawn by the harness's
    /// own [`draw_measurements`] (so noise modes and the draw order are
    /// those of `SimFleet`).
    fn measurements(&mut self, now: &[[f64; 2]], s: usize) -> Vec<Vec<Measurement>> {
        let model = MeasurementModel::of(&self.setup);
        draw_measurements(now, s, &model, false, &mut self.noise_rng)
    }

    /// Whether receiver `i`'s link loses this slot's frames (the harness's draw).
    fn draw_lost(&mut self) -> bool {
        match self.setup.link.loss {
            Loss::Independent(p) => p > 0.0 && self.link_rng.random_bool(p.clamp(0.0, 1.0)),
            _ => false,
        }
    }

    /// Waits until `deadline` for the reports of `who` in the current slot
    /// (and, if `frame_of` is set, for that vehicle's frame). Vehicles that
    /// miss it are late (real time) or declared lost (lock-step).
    fn collect(&mut self, who: &[usize], frame_of: Option<usize>, deadline: Instant) -> Result<()> {
        loop {
            let reports_in = who.iter().all(|i| self.reports.contains_key(i));
            let frame_in = match frame_of.and_then(|s| self.reports.get(&s).map(|r| (s, r))) {
                None => true,
                Some((s, r)) => match r.frame_crc {
                    None => true,
                    Some(c) => self
                        .frames
                        .iter()
                        .any(|(f, b)| *f == Some(s) && crate::wire::frame_crc(b) == Some(c)),
                },
            };
            if reports_in && frame_in {
                return Ok(());
            }
            if !self.pump(deadline)? {
                break;
            }
        }
        for &i in who {
            if self.reports.contains_key(&i) {
                continue;
            }
            if self.opts.realtime {
                self.summary.late_reports += 1;
                self.late_now.push(i);
                self.say(&format!(
                    "slot {}: vehicle {i} is late for its deadline: it holds its last input",
                    self.k
                ));
            } else {
                self.live[i] = false;
                self.summary.lost.push(i);
                self.say(&format!(
                    "slot {}: vehicle {i} did not report within {:?}: lost, it holds its last input",
                    self.k, self.opts.slot_timeout
                ));
            }
        }
        Ok(())
    }

    /// Brings a restarted vehicle back: `@start I` for `launch`, then its
    /// hello, then the join prior, drawn as [`coopnav::sim::SimFleet`] does.
    fn bring_up(&mut self, r: Restart) -> Result<()> {
        let v = r.vehicle;
        println!("@start {v}");
        self.rejoin_hello[v] = false;
        let deadline = Instant::now() + self.opts.join_timeout;
        while !self.rejoin_hello[v] && self.pump(deadline)? {}
        if !self.rejoin_hello[v] {
            self.say(&format!("vehicle {v} did not come back"));
            return Ok(());
        }
        let truth: Vec<[f64; 2]> = self.vehicles.iter().map(Dynamics::position).collect();
        let (area_c, area_r) = r.area;
        if truth
            .iter()
            .any(|p| (0..2).any(|a| (p[a] - area_c[a]).abs() > area_r))
        {
            return Err(Error::Args(
                "a vehicle is outside the operating area of the join prior".into(),
            ));
        }
        // The own prior: a box of the stated radius, off-centre by up to half of it.
        let mut centre = truth[v];
        for c in &mut centre {
            let (lo, hi) = (-0.5 * r.own_radius, 0.5 * r.own_radius);
            *c += if hi > lo {
                self.link_rng.random_range(lo..=hi)
            } else {
                lo
            };
        }
        let boxes = (0..self.n())
            .map(|j| {
                if j == v {
                    (centre, r.own_radius)
                } else {
                    (area_c, area_r)
                }
            })
            .collect();
        let prior = JoinPrior {
            k: self.k - 1,
            boxes,
            own_input: self.held[v],
        };
        self.send(v, &ToVehicle::Join(prior))?;
        self.live[v] = true;
        self.summary.rejoined.push(v);
        self.say(&format!("vehicle {v} rejoins at slot {}", self.k));
        Ok(())
    }

    /// Runs one slot (lock-step, or on the real-time clock).
    ///
    /// # Errors
    /// A Zenoh failure.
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
                println!("@kill {}", r.vehicle);
            }
            if r.up_at == Some(k) && r.vehicle < n {
                self.bring_up(r)?;
            }
        }
        // 1. Truth: each vehicle applies the input it reported for k − 1
        //    (its node's own input); one that did not report holds its last.
        let previous = std::mem::take(&mut self.reports);
        let applied: Vec<[f64; 2]> = (0..n)
            .map(|i| previous.get(&i).map_or(self.held[i], |r| r.input))
            .collect();
        self.held.clone_from(&applied);
        for (v, u) in self.vehicles.iter_mut().zip(&applied) {
            // The single integrator's error type is `Infallible`.
            let Ok(()) = v.step(*u, dt, &mut self.truth_rng);
        }
        let now: Vec<[f64; 2]> = self.vehicles.iter().map(Dynamics::position).collect();
        // 2. Measurements and link outcomes, in the harness's order.
        let s = broadcaster(k, n);
        let mut measurements = self.measurements(&now, s);
        let lost: Vec<bool> = (0..n).map(|i| i != s && self.draw_lost()).collect();
        let want_set = self.opts.check_every > 0
            && (k.is_multiple_of(self.opts.check_every) || k == self.opts.run.steps);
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
        if self.live[s] {
            let tick = SlotTick {
                k,
                measurements: std::mem::take(&mut measurements[s]),
                received: Vec::new(),
                want_set,
            };
            self.send(s, &ToVehicle::Slot(tick))?;
            self.collect(&[s], Some(s), broadcast_by)?;
        }
        // Its frame first, then anything else published on the frame keys.
        let crc = self.reports.get(&s).and_then(|r| r.frame_crc);
        let mut frames = std::mem::take(&mut self.frames);
        if let Some(pos) = frames
            .iter()
            .position(|(f, b)| *f == Some(s) && crc.is_some() && crate::wire::frame_crc(b) == crc)
        {
            let own = frames.remove(pos);
            frames.insert(0, own);
        }
        let frame_bytes = if crc.is_some() {
            frames.first().map_or(0, |f| f.1.len())
        } else {
            0
        };
        // 4. Every receiver, through its link.
        let late_prev = std::mem::replace(&mut self.late, vec![Vec::new(); n]);
        let receivers: Vec<usize> = (0..n).filter(|&i| i != s && self.live[i]).collect();
        for &i in &receivers {
            let mut received = late_prev[i].clone();
            for (_, b) in &frames {
                if lost[i] {
                    self.summary.frames_lost += 1;
                } else {
                    self.summary.frames_delivered += 1;
                    self.summary.frame_bytes_forwarded += b.len() as u64;
                    received.push(b.clone());
                }
            }
            let tick = SlotTick {
                k,
                measurements: std::mem::take(&mut measurements[i]),
                received,
                want_set,
            };
            self.send(i, &ToVehicle::Slot(tick))?;
        }
        let slot_end = if self.opts.realtime {
            slot_end
        } else {
            Instant::now() + self.opts.slot_timeout
        };
        self.collect(&receivers, None, slot_end)?;
        let latency = started.elapsed();
        // 5. Checks and the record.
        let x: Vec<f64> = now.iter().flatten().copied().collect();
        let mut records = Vec::new();
        for rep in self.reports.values() {
            let set = rep
                .set_json
                .as_ref()
                .map(|json| serde_json::from_slice::<Ccg>(json).map_err(|e| e.to_string()));
            let i = rep.vehicle;
            let own_area = match &set {
                Some(Ok(set)) => set
                    .project(&[2 * i, 2 * i + 1])
                    .and_then(|own| own.area_bounds(0.05, 64))
                    .ok()
                    .map(|a| [a.inner, a.outer]),
                _ => None,
            };
            if let Some(a) = own_area {
                match self.summary.final_areas.iter_mut().find(|(v, _)| *v == i) {
                    Some(entry) => entry.1 = a,
                    None => self.summary.final_areas.push((i, a)),
                }
            }
            let contains = match set {
                None => None,
                Some(set) => {
                    self.summary.containment_checks += 1;
                    let verdict =
                        set.and_then(|set| set.contains_point(&x).map_err(|e| e.to_string()));
                    Some(match verdict {
                        Ok(Containment::Outside) => {
                            self.summary.containment_outside += 1;
                            "outside".to_string()
                        }
                        Ok(Containment::Inside { .. }) => "inside".to_string(),
                        Ok(_) => {
                            self.summary.containment_undecided += 1;
                            "undecided".to_string()
                        }
                        Err(e) => {
                            self.summary.containment_undecided += 1;
                            format!("undecided: {e}")
                        }
                    })
                }
            };
            self.step_sum += rep.step_micros as f64 / 1000.0;
            self.step_count += 1;
            let events = EventCountsRecord::from(rep.events);
            let e = &mut self.summary.events;
            e.faults += events.faults;
            e.rejected_other_fleet += events.rejected_other_fleet;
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
        let delivered = receivers.iter().filter(|&&i| !lost[i]).count();
        let verdicts: Vec<&str> = records
            .iter()
            .filter_map(|r| r.contains.as_deref())
            .collect();
        let containment = if verdicts.is_empty() {
            "-"
        } else if verdicts.contains(&"outside") {
            "OUTSIDE"
        } else if verdicts.iter().all(|v| *v == "inside") {
            "ok"
        } else {
            "undecided"
        };
        self.say(&format!(
            "slot {k:>3}/{}  broadcaster {s}  frame {frame_bytes} B  delivered {delivered}/{}  sync {}  containment {}  {ms:.1} ms",
            self.opts.run.steps,
            receivers.len(),
            if synchronized { "yes" } else { "NO" },
            containment,
        ));
        Ok(SlotRecord {
            k,
            broadcaster: s,
            truth_bits: bits(&now),
            vehicles: records,
            synchronized,
            latency_micros: u64::try_from(latency.as_micros()).unwrap_or(u64::MAX),
            frame_bytes,
            late: std::mem::take(&mut self.late_now),
        })
    }

    /// Runs the handshake, every slot and the shutdown; writes the log and
    /// the summary if asked.
    ///
    /// # Errors
    /// A Zenoh or file failure.
    pub fn run(mut self) -> Result<Summary> {
        self.handshake()?;
        let mut log = match &self.opts.log {
            Some(p) => Some(std::io::BufWriter::new(std::fs::File::create(p)?)),
            None => None,
        };
        let started = Instant::now();
        for _ in 0..self.opts.run.steps {
            let record = self.step()?;
            if let Some(log) = &mut log {
                serde_json::to_writer(&mut *log, &record)
                    .map_err(|e| Error::Io(std::io::Error::other(e)))?;
                log.write_all(b"\n")?;
            }
            if !self.live.iter().any(|&l| l) {
                self.say("no vehicle left: stopping");
                break;
            }
        }
        self.summary.wall_s = started.elapsed().as_secs_f64();
        if let Some(mut log) = log {
            log.flush()?;
        }
        // Shut down: every vehicle that started is told, the live ones say bye.
        let started_vehicles = self.summary.started.clone();
        for &i in &started_vehicles {
            self.send(i, &ToVehicle::End)?;
        }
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
        if let Some(p) = &self.opts.summary {
            let json = serde_json::to_vec_pretty(&self.summary)
                .map_err(|e| Error::Io(std::io::Error::other(e)))?;
            std::fs::write(p, json)?;
        }
        print_summary(&self.summary, self.n());
        Ok(self.summary)
    }
}

/// Prints the end-of-run summary.
pub fn print_summary(s: &Summary, n: usize) {
    println!("== summary ==");
    println!(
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
    println!(
        "containment: {} checks, {} outside, {} undecided",
        s.containment_checks, s.containment_outside, s.containment_undecided
    );
    if !s.final_areas.is_empty() {
        let mut areas = s.final_areas.clone();
        areas.sort_by_key(|(v, _)| *v);
        let list: Vec<String> = areas
            .iter()
            .map(|(v, a)| format!("{v}: {:.3}–{:.3}", a[0], a[1]))
            .collect();
        println!(
            "own-position areas at the last check [m²]: {}",
            list.join(", ")
        );
    }
    println!(
        "synchronization: {}/{} slots bit-identical, {} unreported desynchronizations, {} desync events",
        s.synchronized_slots, s.slots, s.unreported_desync, s.events.desynchronized
    );
    if s.late_reports > 0 {
        println!("deadlines: {} late vehicle-slots", s.late_reports);
    }
    println!(
        "faults: {} skipped updates, {} fallbacks; frames: {} published, {} delivered, {} lost, {} missing, {} rejected (other fleet), {} rejected (other)",
        s.events.faults,
        s.events.fallbacks,
        s.frames_published,
        s.frames_delivered,
        s.frames_lost,
        s.events.missing,
        s.events.rejected_other_fleet,
        s.events.rejected_other
    );
    println!(
        "bytes (payload): frames {} in / {} forwarded, world→vehicle {}, vehicle→world {} (of which sets {})",
        s.frame_bytes_in, s.frame_bytes_forwarded, s.sense_bytes, s.report_bytes, s.set_json_bytes
    );
    println!(
        "time: {:.2} s, slot latency mean {:.1} ms max {:.1} ms, node step mean {:.1} ms",
        s.wall_s, s.mean_slot_ms, s.max_slot_ms, s.mean_step_ms
    );
    for p in &s.processes {
        println!(
            "process {}: cpu {} ms, peak rss {} KiB",
            p.vehicle
                .map_or("world".to_string(), |v| format!("vehicle {v}")),
            p.cpu_ms,
            p.max_rss_kib
        );
    }
}
