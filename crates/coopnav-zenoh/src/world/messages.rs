//! The world's side of the protocol: incoming samples, the handshake (every
//! live vehicle hears every other), the reports of a slot, planned restarts
//! rejoining, the loop over the slots and the end message to every vehicle.

use std::io::Write;
use std::time::Instant;

use coopnav_sim::Restart;

use super::World;
use super::record::ProcessUse;
use crate::control::Stream;
use crate::error::{Error, Result};
use crate::keys;
use crate::pki::Member;
use crate::wire::{ToVehicle, ToWorld};

impl World {
    /// Handles one incoming sample, waiting at most until `deadline`.
    /// Returns `false` on timeout.
    ///
    /// # Errors
    /// [`Error::Stopped`] once a signal asks the world to stop (not while it
    /// is ending the run), a closed subscriber.
    pub(super) fn pump(&mut self, deadline: Instant) -> Result<bool> {
        if !self.ending {
            crate::stop::check()?;
        }
        // In steps, so that a signal is seen within one.
        let wait = deadline
            .saturating_duration_since(Instant::now())
            .min(crate::stop::POLL);
        let sample = match self.rx.recv_timeout(wait) {
            Ok(s) => s,
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                return Ok(Instant::now() < deadline);
            }
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                return Err(Error::Zenoh("subscriber closed".into()));
            }
        };
        let from = keys::vehicle_of(&sample.key);
        if sample.key.contains("/shadow/") && sample.key.contains("/frame/") {
            self.summary.shadow_frames_published += 1;
            self.summary.shadow_frame_bytes_in += sample.bytes.len() as u64;
            return Ok(true);
        }
        if sample.key.contains("/frame/") {
            self.summary.frames_published += 1;
            self.summary.frame_bytes_in += sample.bytes.len() as u64;
            return Ok(true);
        }
        if sample.key.contains("/peer/") {
            self.summary.ping_bytes += sample.bytes.len() as u64;
            return Ok(true);
        }
        self.summary.report_bytes += sample.bytes.len() as u64;
        let n = self.n();
        if sample.key.contains("/command/") {
            if let Some(from) = from.filter(|&v| v < n) {
                self.command_in(from, &sample.bytes);
            }
            return Ok(true);
        }
        // Nothing of a report counts before its envelope verifies: sealed
        // under this fleet's keys and mission, by the vehicle that owns the
        // key, for the world, and newer than the last one from it.
        let Some(from) = from.filter(|&v| v < n) else {
            return Ok(true);
        };
        let Some(body) = self
            .opener
            .open(Stream::Input, Member::Vehicle(from), &sample.bytes)
        else {
            return Ok(true);
        };
        match ToWorld::decode(body) {
            Ok(ToWorld::Hello {
                vehicle,
                fingerprints,
                incarnation,
                heard,
            }) if vehicle == from => self.hello(vehicle, &fingerprints, incarnation, heard)?,
            Ok(ToWorld::Answered {
                k,
                vehicle,
                frame_crc,
                shadow_crcs,
            }) if vehicle == from => {
                if self.live[vehicle] && k == self.k {
                    self.answered.insert(vehicle, (frame_crc, Instant::now()));
                    self.shadow_crcs = shadow_crcs;
                }
            }
            Ok(ToWorld::Heard { vehicle, heard }) if vehicle == from => {
                self.heard[vehicle] = heard.into_iter().collect();
            }
            Ok(ToWorld::Report(rep)) => {
                // Only this slot's report of a live vehicle, on its own key.
                if let Some(set) = &rep.set_json {
                    self.summary.set_json_bytes += set.len() as u64;
                }
                let known = rep.vehicle == from && self.live[from];
                let fleet = usize::from(rep.fleet);
                if known && rep.k == self.k {
                    if fleet == 0 {
                        self.late_since[rep.vehicle] = None;
                        self.heard[rep.vehicle] = rep.heard.iter().copied().collect();
                        self.report_at.insert(rep.vehicle, Instant::now());
                        self.reports.insert(rep.vehicle, *rep);
                    } else if let Some(shadow) = self.shadow_reports.get_mut(fleet - 1) {
                        shadow.insert(rep.vehicle, *rep);
                    }
                }
            }
            Ok(ToWorld::Bye { vehicle, .. }) if vehicle == from && !self.ending => {
                self.left(vehicle);
            }
            Ok(ToWorld::Bye {
                vehicle,
                cpu_ms,
                max_rss_kib,
                control_rejected,
                ..
            }) if vehicle == from => {
                self.summary.vehicle_control_rejected += control_rejected;
                self.summary.processes.push(ProcessUse {
                    vehicle: Some(vehicle),
                    cpu_ms,
                    max_rss_kib,
                });
            }
            Ok(_) => self.say(&format!("ignored a message on {}", sample.key)),
            Err(e) => self.say(&format!("ignored a message on {}: {e}", sample.key)),
        }
        Ok(true)
    }

    /// Refuses vehicle `v`, whose (authentic) hello carries the configuration
    /// fingerprints `theirs`: it is not a member of this run (a refused
    /// vehicle never starts and holds its initial input, as one that never
    /// starts), and it is told so, so that its process exits with an error.
    pub(super) fn refuse(&mut self, v: usize, theirs: &[u64]) -> Result<()> {
        if !self.summary.refused.contains(&v) {
            self.summary.refused.push(v);
            let hex = |l: &[u64]| {
                l.iter()
                    .map(|f| format!("{f:#018x}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            crate::out!(
                "vehicle {v} refused: its configuration fingerprints [{}] are not the world's [{}]",
                hex(theirs),
                hex(&self.fingerprints)
            );
        }
        let fingerprints = self.fingerprints.clone();
        self.send(v, &ToVehicle::Refused { fingerprints })
    }

    /// Whether vehicle `i` hears every vehicle of `others` (their current
    /// incarnations).
    pub(super) fn hears(&self, i: usize, others: &[usize]) -> bool {
        others
            .iter()
            .filter(|&&j| j != i)
            .all(|&j| self.heard[i].get(&j) == Some(&self.incarnation[j]))
    }

    /// Waits for the vehicles' hellos and for every vehicle to hear every
    /// other (all of them, or until the join timeout); the vehicles that said
    /// hello are then live.
    ///
    /// # Errors
    /// A Zenoh failure, or no vehicle at all.
    pub fn handshake(&mut self) -> Result<()> {
        let mut deadline = Instant::now() + self.opts.join_timeout;
        // A clocked mission starts at t0 whoever is up.
        if let Some(t0) = self.t0.filter(|_| self.participant.is_some()) {
            deadline = deadline.min(t0);
        }
        let n = self.n();
        // Every vehicle up or refused, and those up hear each other.
        let meshed = |w: &World| {
            let up: Vec<usize> = (0..n).filter(|&i| w.incarnation[i] != 0).collect();
            let refused = (0..n)
                .filter(|i| w.incarnation[*i] == 0 && w.summary.refused.contains(i))
                .count();
            up.len() + refused == n && up.iter().all(|&i| w.hears(i, &up))
        };
        while !meshed(self) && self.pump(deadline)? {}
        let up: Vec<usize> = (0..n).filter(|&i| self.incarnation[i] != 0).collect();
        // Vehicles that came up late may still be meshing: give them the
        // rest of a short grace period.
        let mut grace = Instant::now() + std::time::Duration::from_secs(2);
        if let Some(t0) = self.t0.filter(|_| self.participant.is_some()) {
            grace = grace.min(t0);
        }
        while !up.iter().all(|&i| self.hears(i, &up)) && self.pump(grace)? {}
        for &i in &up {
            self.live[i] = true;
            if !self.hears(i, &up) {
                self.say(&format!(
                    "vehicle {i} does not hear every other vehicle: frames may be missed"
                ));
            }
        }
        self.summary.started = up.clone();
        self.summary.never_started = (0..n).filter(|i| !up.contains(i)).collect();
        if self.summary.started.is_empty() {
            let by = match self.opts.start_at_ms {
                Some(ms) => format!("the mission start (--start-at {ms}) came"),
                None => format!(
                    "--join-timeout {} s elapsed",
                    self.opts.join_timeout.as_secs_f64()
                ),
            };
            return Err(Error::Timeout(format!(
                "{by}: no vehicle said hello (same --fleet-id, authority, fleet key and --mission?)"
            )));
        }
        for i in &self.summary.never_started {
            let why = if self.summary.refused.contains(i) {
                "refused"
            } else {
                "no hello"
            };
            self.say(&format!(
                "vehicle {i} not started at slot 1 ({why}; --join-timeout {} s): it holds its initial input, and may join later",
                self.opts.join_timeout.as_secs_f64()
            ));
        }
        Ok(())
    }

    /// Waits until `deadline` for the reports of `who` in the current slot
    /// (with `answer`, only for their [`ToWorld::Answered`]). Vehicles that
    /// miss it are late (real time) or declared lost (lock-step).
    pub(super) fn collect(&mut self, who: &[usize], answer: bool, deadline: Instant) -> Result<()> {
        // A vehicle that left or restarted meanwhile (no longer live) is
        // waited for no more.
        let has = |w: &World, i: &usize| {
            w.reports.contains_key(i) || (answer && w.answered.contains_key(i)) || !w.live[*i]
        };
        while !who.iter().all(|i| has(self, i)) {
            if !self.pump(deadline)? {
                break;
            }
        }
        for &i in who {
            if has(self, &i) {
                continue;
            }
            // Real time: late in every slot for `--slot-timeout` is lost.
            let since = *self.late_since[i].get_or_insert(self.k);
            let late_for = (self.k - since + 1) as f64 * self.setup().config.dt;
            if self.opts.realtime && late_for < self.opts.slot_timeout.as_secs_f64() {
                self.summary.late_reports += 1;
                self.late_now.push(i);
                self.say(&format!(
                    "slot {}: vehicle {i} is late for its deadline: it holds its last input",
                    self.k
                ));
            } else if self.opts.realtime {
                self.summary.late_reports += 1;
                self.late_now.push(i);
                self.live[i] = false;
                self.summary.lost.push(i);
                self.say(&format!(
                    "slot {}: --slot-timeout {} s elapsed: vehicle {i} late in every slot since {since}: lost, it holds its last input",
                    self.k,
                    self.opts.slot_timeout.as_secs_f64()
                ));
            } else {
                self.live[i] = false;
                self.summary.lost.push(i);
                self.say(&format!(
                    "slot {}: --slot-timeout {} s elapsed: vehicle {i} did not report: lost, it holds its last input",
                    self.k,
                    self.opts.slot_timeout.as_secs_f64()
                ));
            }
        }
        Ok(())
    }

    /// Brings a restarted vehicle back: `@start I` for `launch`, then its
    /// hello, then every live vehicle hearing it and it hearing them, then
    /// the join prior, drawn by the simulated world.
    pub(super) fn bring_up(&mut self, r: Restart) -> Result<()> {
        let v = r.vehicle;
        crate::out!("@start {v}");
        self.rejoin_hello[v] = false;
        let deadline = Instant::now() + self.opts.join_timeout;
        while !self.rejoin_hello[v] && self.pump(deadline)? {}
        if !self.rejoin_hello[v] {
            self.say(&format!(
                "--join-timeout {} s elapsed: vehicle {v} did not come back",
                self.opts.join_timeout.as_secs_f64()
            ));
            return Ok(());
        }
        let mut mesh: Vec<usize> = (0..self.n()).filter(|&i| self.live[i]).collect();
        mesh.push(v);
        while !mesh.iter().all(|&i| self.hears(i, &mesh)) && self.pump(deadline)? {}
        if !mesh.iter().all(|&i| self.hears(i, &mesh)) {
            self.say(&format!(
                "vehicle {v} and the fleet do not all hear each other: frames may be missed"
            ));
        }
        self.join_planned(&r)?;
        self.live[v] = true;
        self.late_since[v] = None;
        self.summary.rejoined.push(v);
        self.say(&format!("vehicle {v} rejoins at slot {}", self.k));
        Ok(())
    }

    /// The handshake, the priors and every slot, each slot's record to
    /// `log`.
    pub(super) fn run_slots(
        &mut self,
        log: &mut Option<std::io::BufWriter<std::fs::File>>,
    ) -> Result<()> {
        self.handshake()?;
        self.check_priors()?;
        for _ in 0..self.steps() {
            let record = self.step()?;
            if let Some(log) = log {
                serde_json::to_writer(&mut *log, &record)
                    .map_err(|e| Error::Io(std::io::Error::other(e)))?;
                log.write_all(b"\n")?;
            }
            if !self.live.iter().any(|&l| l) {
                self.say("no vehicle left: stopping");
                break;
            }
        }
        Ok(())
    }

    /// Tells every vehicle that said hello (and every one still live) that
    /// the run is over; best effort, since the world is ending anyway.
    pub(super) fn end_all(&mut self) {
        for i in 0..self.n() {
            if (self.incarnation[i] != 0 || self.live[i])
                && let Err(e) = self.send(i, &ToVehicle::End)
            {
                crate::err!("world: the end message to vehicle {i}: {e}");
            }
        }
    }
}
