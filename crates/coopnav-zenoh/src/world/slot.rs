//! One slot of the world process, in the phases of [`coopnav_sim::World`]:
//! between slots the vehicles that went down or came back are reported to
//! it ([`coopnav_sim::World::node_down`], [`coopnav_sim::World::node_up`]);
//! [`coopnav_sim::World::begin_slot`] moves the truth and draws the
//! measurements and every receiver's verdict; the world sends each vehicle
//! its tick and gathers the reports; [`coopnav_sim::World::end_slot`] takes
//! them as [`NodeSlotReport`]s, as it takes those of the in-memory driver.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use coopnav_sim::{NodeSlotReport, Restart, SimError, SlotStart};

use super::{
    EventCountsRecord, SetCheck, SlotRecord, VehicleRecord, World, bits, reports, verdict_name,
};
use crate::error::{Error, Result};
use crate::wire::{Delivery, FrameVerdict, SlotMsg, ToVehicle};

/// What the exchange of one slot with the vehicles measured.
pub(super) struct Exchange {
    /// The live receivers of the slot.
    pub(super) receivers: Vec<usize>,
    /// From the first tick to the last report.
    pub(super) latency: Duration,
    /// From the broadcaster's answer to the last receiver's report.
    pub(super) frame_to_receivers: Option<Duration>,
}

/// An error of the simulated world, as the world process reports it.
pub(super) fn sim_error(e: SimError) -> Error {
    match e {
        SimError::Setup(reason) => Error::Args(reason),
        other => Error::Protocol(other.to_string()),
    }
}

impl World {
    /// Runs one slot (lock-step, or on the real-time clock).
    ///
    /// # Errors
    /// A Zenoh failure, a failed vehicle model or set query.
    pub fn step(&mut self) -> Result<SlotRecord> {
        let k = self.sim.slot() + 1;
        self.membership(k)?;
        let start = self.sim.begin_slot().map_err(sim_error)?;
        self.k = k;
        self.reports.clear();
        for r in &mut self.shadow_reports {
            r.clear();
        }
        self.shadow_crcs.clear();
        self.report_at.clear();
        self.answered.clear();
        let exchange = self.exchange(&start)?;
        let reports = self.node_reports(&start);
        self.sim.end_slot(&reports).map_err(sim_error)?;
        self.conclude(&start, &exchange, &reports)
    }

    /// Reports to the simulated world, before slot `k` begins, the vehicles
    /// that are down and those that come back: at slot 1 every vehicle that
    /// did not start; a planned restart's kill (`@kill I` for `launch`) and
    /// its rejoin; every vehicle lost in the last slot (no report in time, a
    /// new process, a bye); the vehicles that came back without a plan. A
    /// vehicle that is down holds the input it *applied* in its last slot
    /// (the simulated world's rule, whether or not its node's report of
    /// that slot arrived).
    fn membership(&mut self, k: u64) -> Result<()> {
        let n = self.n();
        if k == 1 {
            for i in (0..n).filter(|&i| !self.live[i]) {
                self.sim.node_down(i).map_err(sim_error)?;
            }
        }
        for r in self.opts.restarts.clone() {
            if r.vehicle >= n {
                continue;
            }
            if r.down_from == k && k > 1 {
                self.live[r.vehicle] = false;
                crate::out!("@kill {}", r.vehicle);
            }
            if !self.live[r.vehicle] && self.sim.is_up(r.vehicle) {
                self.sim.node_down(r.vehicle).map_err(sim_error)?;
            }
            if r.up_at == Some(k) {
                self.bring_up(r)?;
            }
        }
        for i in 0..n {
            if !self.live[i] && self.sim.is_up(i) {
                self.sim.node_down(i).map_err(sim_error)?;
            }
        }
        self.accept_rejoins(k)
    }

    /// A planned restart's vehicle, once its new process said hello and it
    /// and the fleet hear each other: its join prior, drawn by the
    /// simulated world as for [`coopnav_sim::SimFleet`]'s planned restarts.
    pub(super) fn join_planned(&mut self, r: &Restart) -> Result<()> {
        let prior = self
            .sim
            .node_up(r.vehicle, r.own_radius, r.area)
            .map_err(sim_error)?;
        self.send(r.vehicle, &ToVehicle::Join(prior))
    }

    /// Sends every live vehicle its tick (the broadcaster first, waiting
    /// for its answer) and gathers the slot's reports.
    fn exchange(&mut self, start: &SlotStart) -> Result<Exchange> {
        let (k, s, n) = (start.k, start.broadcaster, self.n());
        let dt = self.setup().config.dt;
        let want_set = self.opts.check_every > 0
            && (k.is_multiple_of(self.opts.check_every) || k == self.steps());
        let mut measurements = start.measurements.clone();
        self.late_now.clear();
        let (broadcast_by, slot_end) = if self.opts.realtime {
            let period = Duration::from_secs_f64(dt);
            let t0 = *self.t0.get_or_insert_with(Instant::now);
            let begins = t0 + period.saturating_mul(u32::try_from(k - 1).unwrap_or(u32::MAX));
            std::thread::sleep(begins.saturating_duration_since(Instant::now()));
            (begins + period / 2, begins + period)
        } else {
            let t = Instant::now() + self.opts.slot_timeout;
            (t, t)
        };
        let started = Instant::now();
        // The shadow fleets are told the driving fleet's applied inputs.
        let applied = if self.shadow_reports.is_empty() {
            Vec::new()
        } else {
            start.applied.clone()
        };
        if self.participant.is_some() {
            // Nobody waits for the world: every reading out at once.
            self.publish_readings(k, s, &mut measurements, &start.deliveries, want_set)?;
        } else if self.live[s] {
            let msg = SlotMsg {
                k,
                measurements: std::mem::take(&mut measurements[s]),
                frame: None,
                want_set,
                shadows: Vec::new(),
                applied: applied.clone(),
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
        let receivers: Vec<usize> = (0..n).filter(|&i| i != s && self.live[i]).collect();
        if self.participant.is_none() {
            for &i in &receivers {
                let delivery = start.deliveries[i];
                let frame = crc.map(|crc| FrameVerdict {
                    sender: s,
                    crc,
                    delivery,
                });
                if frame.is_some() {
                    if delivery == Delivery::Lost {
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
                    shadows: self.shadow_verdicts(s, delivery),
                    applied: applied.clone(),
                };
                self.send(i, &ToVehicle::Slot(msg))?;
            }
        }
        let slot_end = if self.opts.realtime {
            slot_end
        } else {
            Instant::now() + self.opts.slot_timeout
        };
        let mut everyone = receivers.clone();
        let clocked_broadcaster = self.participant.is_some() && self.live[s];
        if answer.is_some() || self.reports.contains_key(&s) || clocked_broadcaster {
            everyone.push(s);
        }
        self.collect(&everyone, false, slot_end)?;
        let last_receiver = receivers
            .iter()
            .filter_map(|i| self.report_at.get(i).copied())
            .max();
        let frame_to_receivers = match (answer, last_receiver) {
            (Some((_, a)), Some(r)) => Some(r.saturating_duration_since(a)),
            _ => None,
        };
        Ok(Exchange {
            receivers,
            latency: started.elapsed(),
            frame_to_receivers,
        })
    }

    /// The slot's reports as the simulated world and the recorder take them:
    /// every driving report, and the shadow reports of the vehicles whose
    /// driving report arrived (a vehicle declared lost is lost to every
    /// fleet), by observer and then by vehicle. In a clocked mission a
    /// vehicle's own input is its last actuator command (what the truth
    /// applies), not what its report says.
    fn node_reports(&mut self, start: &SlotStart) -> Vec<NodeSlotReport> {
        let s = start.broadcaster;
        for shadow in &mut self.shadow_reports {
            shadow.retain(|i, _| self.reports.contains_key(i));
        }
        let mut out: Vec<NodeSlotReport> = self
            .reports
            .values()
            .map(|r| reports::node_report(r, s))
            .collect();
        if let Some(commanded) = self.commanded(start.k + 1, &start.applied) {
            for r in &mut out {
                if let Some(own) = r.output.inputs.get_mut(r.vehicle) {
                    *own = commanded[r.vehicle];
                }
            }
        }
        for shadow in &self.shadow_reports {
            out.extend(shadow.values().map(|r| reports::node_report(r, s)));
        }
        out
    }

    /// Checks and tallies the slot's sets and reports and makes its record.
    fn conclude(
        &mut self,
        start: &SlotStart,
        ex: &Exchange,
        reports: &[NodeSlotReport],
    ) -> Result<SlotRecord> {
        let (k, s) = (start.k, start.broadcaster);
        let now = self.sim.truth();
        let frame_bytes = self
            .reports
            .get(&s)
            .map_or(0, |r| r.events.broadcast_bytes as usize);
        let verdicts = self.check_and_tally(start, reports, &now)?;
        let records = self.vehicle_records(&verdicts);
        let synchronized = records
            .windows(2)
            .all(|w| w[0].x_hat_bits == w[1].x_hat_bits && w[0].inputs_bits == w[1].inputs_bits);
        let ms = ex.latency.as_secs_f64() * 1000.0;
        self.latency_sum += ms;
        self.summary.max_slot_ms = self.summary.max_slot_ms.max(ms);
        self.summary.slots = k;
        let delivered = ex
            .receivers
            .iter()
            .filter(|&&i| start.deliveries[i] != Delivery::Lost)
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
            ex.receivers.len(),
            if synchronized { "yes" } else { "NO" },
            containment,
        ));
        let micros = |d: Duration| u64::try_from(d.as_micros()).unwrap_or(u64::MAX);
        Ok(SlotRecord {
            k,
            broadcaster: s,
            truth_bits: bits(&now),
            vehicles: records,
            synchronized,
            latency_micros: micros(ex.latency),
            frame_to_receivers_micros: ex.frame_to_receivers.map(micros),
            frame_bytes,
            late: std::mem::take(&mut self.late_now),
        })
    }

    /// Checks the sets of every fleet (after the run, in real time) and
    /// tallies the reports; returns the driving fleet's checks by vehicle.
    fn check_and_tally(
        &mut self,
        start: &SlotStart,
        reports: &[NodeSlotReport],
        now: &[[f64; 2]],
    ) -> Result<BTreeMap<usize, SetCheck>> {
        let k = start.k;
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
            self.deferred.push((k, all_sets, now.to_vec()));
            BTreeMap::new()
        } else {
            let mut driving = BTreeMap::new();
            for (f, sets) in all_sets.iter().enumerate() {
                let v = self.check_slot(k, f, sets, now)?;
                if f == 0 {
                    driving = v;
                }
            }
            driving
        };
        let sizes: Vec<(usize, usize, usize)> = self
            .reports
            .values()
            .chain(self.shadow_reports.iter().flat_map(|r| r.values()))
            .map(|r| {
                let size = |v: u32| v as usize;
                (
                    usize::from(r.fleet),
                    size(r.n_generators),
                    size(r.n_constraints),
                )
            })
            .collect();
        self.scoreboard.node_reports(k, reports, &sizes);
        self.scoreboard.advance(start.applied.clone(), now.to_vec());
        self.query_s += t_checks.elapsed().as_secs_f64();
        Ok(verdicts)
    }

    /// The records of the driving fleet's reports, with their checks.
    fn vehicle_records(&mut self, verdicts: &BTreeMap<usize, SetCheck>) -> Vec<VehicleRecord> {
        let mut records = Vec::new();
        for rep in self.reports.values() {
            let check = verdicts.get(&rep.vehicle);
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
        records
    }
}
