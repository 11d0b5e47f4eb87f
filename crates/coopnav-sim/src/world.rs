//! The simulated world in the phases a driver calls: [`World::begin_slot`]
//! (restarts, truth, measurements, verdicts) and [`World::end_slot`] (the
//! nodes' reports: counters, synchronization, the next inputs). The
//! contract is in the crate docs.

use std::time::Instant;

use coopnav::{JoinPrior, Measurement, Node, SlotInput, broadcaster};
use rand::SeedableRng;
use rand::rngs::StdRng;
use vehicles::{Drone, Vehicle};

use crate::{
    Delivery, LINK_SALT, MeasurementModel, NOISE_SALT, NodeSlotReport, SimCounters, SimError,
    SimSetup, draw_measurements,
};

/// The vehicles whose nodes go down, and those that (re)join with their
/// join priors, at the start of a slot.
type Membership = (Vec<usize>, Vec<(usize, JoinPrior)>);

/// The truth, the generators and the bookkeeping of a simulated run.
pub struct World<V: Vehicle = Drone> {
    pub(crate) setup: SimSetup,
    vehicles: Vec<V>,
    /// The inputs the vehicles applied over the last slot (what a vehicle
    /// holds while its node is down).
    pub(crate) held: Vec<[f64; 2]>,
    /// The driving observer's reported inputs of the last slot, per vehicle.
    pub(crate) reported: Vec<Option<[f64; 2]>>,
    /// Whether each vehicle's nodes run.
    pub(crate) up: Vec<bool>,
    truth_rng: StdRng,
    noise_rng: StdRng,
    pub(crate) link_rng: StdRng,
    /// Each receiver's burst state (Gilbert–Elliott).
    bad_state: Vec<bool>,
    /// The last completed slot.
    pub(crate) k: u64,
    /// The slot begun and not yet ended: `(k, broadcaster, verdicts)`.
    open: Option<(u64, usize, Vec<Delivery>)>,
    counters: SimCounters,
}

/// What [`World::begin_slot`] drew for slot `k`: everything a driver needs
/// to step its nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct SlotStart {
    /// The slot.
    pub k: u64,
    /// Its broadcaster `s = mod(k − 1, N)`.
    pub broadcaster: usize,
    /// Vehicles whose nodes went down at the start of this slot (planned
    /// restarts): the driver stops them.
    pub went_down: Vec<usize>,
    /// Vehicles whose nodes (re)join before this slot's step, with their
    /// join prior ([`Node::join`], for every observer).
    pub joining: Vec<(usize, JoinPrior)>,
    /// The inputs the vehicles applied over slot `k − 1 → k`.
    pub applied: Vec<[f64; 2]>,
    /// Whether the driving observer's nodes are told `applied` (the launch
    /// inputs of slot 1, when set); shadow observers always are.
    pub tell_driving: bool,
    /// Every vehicle's measurements.
    pub measurements: Vec<Vec<Measurement>>,
    /// Every receiver's verdict on the broadcaster's frame, as drawn (the
    /// broadcaster's own: [`Delivery::OnTime`]); see [`SlotStart::delivery`].
    pub deliveries: Vec<Delivery>,
    /// Whether the broadcast frames of this slot are corrupted in transit
    /// (fault injection, [`SlotStart::in_transit`]).
    pub corrupt_frames: bool,
    /// Wall time of the vehicle models' steps `[s]`.
    pub truth_seconds: f64,
}

impl SlotStart {
    /// The input of `vehicle`'s node of `observer`, without frames (the
    /// driver adds them to `received`); `None` for a vehicle the fleet
    /// does not have.
    pub fn input(&self, observer: usize, vehicle: usize) -> Option<SlotInput> {
        Some(SlotInput {
            k: self.k,
            received: Vec::new(),
            measurements: self.measurements.get(vehicle)?.clone(),
            applied_inputs: (observer > 0 || self.tell_driving).then(|| self.applied.clone()),
        })
    }

    /// The verdict on the broadcaster's frame to `vehicle`'s node of
    /// `observer` ([`Delivery::for_observer`]); `None` for a vehicle the
    /// fleet does not have.
    pub fn delivery(&self, observer: usize, vehicle: usize) -> Option<Delivery> {
        self.deliveries
            .get(vehicle)
            .map(|d| d.for_observer(observer))
    }

    /// A broadcast frame as it leaves its sender: truncated to half its
    /// length when [`SlotStart::corrupt_frames`] is set, unchanged otherwise.
    pub fn in_transit(&self, mut frame: Vec<u8>) -> Vec<u8> {
        if self.corrupt_frames {
            frame.truncate(frame.len() / 2);
        }
        frame
    }
}

impl World<Drone> {
    /// The world of `setup` with its default truth ([`SimSetup::drones`]).
    ///
    /// # Errors
    /// As [`World::with_vehicles`], and a drone that cannot be built.
    pub fn new(setup: SimSetup) -> Result<World<Drone>, SimError> {
        let drones = setup.drones().map_err(|source| SimError::Vehicle {
            vehicle: 0,
            k: 0,
            source,
        })?;
        World::with_vehicles(setup, drones)
    }
}

impl<V: Vehicle> World<V> {
    /// The world of `setup` with `vehicles` as the truth. The vehicles hold
    /// the launch inputs of [`SimSetup::launch`] over slot `0 → 1` (default:
    /// the `u_0` every node computes).
    ///
    /// # Errors
    /// A vehicle count other than `N`, or a configuration no node accepts.
    pub fn with_vehicles(setup: SimSetup, vehicles: Vec<V>) -> Result<World<V>, SimError> {
        let n = setup.config.n_vehicles;
        if vehicles.len() != n {
            return Err(SimError::Setup(format!(
                "{} vehicles for a fleet of {n}",
                vehicles.len()
            )));
        }
        let held = match &setup.launch {
            Some(u) => u.clone(),
            None => {
                let reference = Node::new(0, setup.config.clone(), &setup.credentials)?;
                (0..n).map(|i| reference.inputs()[i]).collect()
            }
        };
        let up = (0..n)
            .map(|i| {
                !setup
                    .restarts
                    .iter()
                    .any(|r| r.vehicle == i && r.down_from <= 1)
            })
            .collect();
        Ok(World {
            truth_rng: StdRng::seed_from_u64(setup.seed),
            noise_rng: StdRng::seed_from_u64(setup.seed ^ NOISE_SALT),
            link_rng: StdRng::seed_from_u64(setup.seed ^ LINK_SALT),
            bad_state: vec![false; n],
            reported: vec![None; n],
            up,
            held,
            vehicles,
            setup,
            k: 0,
            open: None,
            counters: SimCounters::default(),
        })
    }

    /// The setup.
    pub fn setup(&self) -> &SimSetup {
        &self.setup
    }
    /// The last completed slot.
    pub fn slot(&self) -> u64 {
        self.k
    }
    /// Whether `vehicle`'s nodes run (false past the last vehicle).
    pub fn is_up(&self, vehicle: usize) -> bool {
        self.up.get(vehicle).copied().unwrap_or(false)
    }
    /// True positions.
    pub fn truth(&self) -> Vec<[f64; 2]> {
        self.vehicles.iter().map(Vehicle::position).collect()
    }
    /// The vehicles (the truth).
    pub fn vehicles(&self) -> &[V] {
        &self.vehicles
    }
    /// The vehicles, to change their models mid-run (data that breaks its
    /// bounds for a while, say).
    pub fn vehicles_mut(&mut self) -> &mut [V] {
        &mut self.vehicles
    }
    /// Changes the link of every receiver from the next slot on (a burst of
    /// loss that ends, say).
    pub fn set_link(&mut self, link: crate::Link) {
        self.setup.link = link;
    }
    /// Delivery and synchronization counters.
    pub fn counters(&self) -> SimCounters {
        self.counters
    }

    /// Begins slot `k = slot() + 1`: applies the planned restarts, moves the
    /// truth, draws the measurements and every receiver's verdict, in the
    /// order of the crate docs.
    ///
    /// # Errors
    /// A slot begun and not ended, a failed vehicle model, or a join prior
    /// that cannot be drawn.
    pub fn begin_slot(&mut self) -> Result<SlotStart, SimError> {
        if let Some((k, ..)) = self.open {
            return Err(SimError::Protocol(format!("slot {k} was not ended")));
        }
        let k = self.k + 1;
        let (went_down, joining) = self.planned_restarts(k)?;
        let applied = self.applied_inputs(k);
        let truth_seconds = self.move_truth(k, &applied)?;
        let s = broadcaster(k, self.vehicles.len());
        let measurements = self.measure(k, s);
        let deliveries = self.draw_verdicts(s);
        self.open = Some((k, s, deliveries.clone()));
        Ok(SlotStart {
            k,
            broadcaster: s,
            went_down,
            joining,
            tell_driving: k == 1 && self.setup.launch.is_some(),
            applied,
            measurements,
            deliveries,
            corrupt_frames: self.setup.faults.corrupt_message_at.contains(&k),
            truth_seconds,
        })
    }

    /// Ends the slot begun last with the report of every node stepped in it
    /// (of every observer): counts the driving observer's deliveries,
    /// losses, rejections and synchronization, and keeps its inputs for the
    /// truth of the next slot.
    ///
    /// # Errors
    /// No slot begun, or a report of a vehicle the fleet does not have.
    pub fn end_slot(&mut self, reports: &[NodeSlotReport]) -> Result<(), SimError> {
        let Some((k, s, deliveries)) = self.open.take() else {
            return Err(SimError::Protocol("no slot was begun".into()));
        };
        let n = self.vehicles.len();
        let driving: Vec<&NodeSlotReport> = reports.iter().filter(|r| r.observer == 0).collect();
        let sent = driving.iter().any(|r| r.vehicle == s && r.broadcast_sent());
        for r in &driving {
            let Some(&own) = r.output.inputs.get(r.vehicle).filter(|_| r.vehicle < n) else {
                return Err(SimError::Protocol(format!(
                    "slot {k}: a report of vehicle {} (of {n}) without its own input",
                    r.vehicle
                )));
            };
            self.reported[r.vehicle] = Some(own);
            if r.vehicle != s {
                self.count_delivery(r, sent, deliveries[r.vehicle]);
            }
        }
        self.count_sync(&driving);
        self.k = k;
        Ok(())
    }

    /// The planned restarts of slot `k`: nodes going down, nodes coming up
    /// (with their join priors), in the order of [`SimSetup::restarts`].
    fn planned_restarts(&mut self, k: u64) -> Result<Membership, SimError> {
        let mut went_down = Vec::new();
        let mut joining = Vec::new();
        for r in self.setup.restarts.clone() {
            if r.down_from == k && r.down_from > 1 {
                self.node_down(r.vehicle)?;
                went_down.push(r.vehicle);
            }
            if r.up_at == Some(k) {
                joining.push((r.vehicle, self.join_prior(&r)?));
            }
        }
        Ok((went_down, joining))
    }

    /// The inputs applied over slot `k − 1 → k`: the launch inputs in slot
    /// 1; then each vehicle's own input as its driving node reported it, or
    /// the input it held while that node was down or had just joined.
    fn applied_inputs(&mut self, k: u64) -> Vec<[f64; 2]> {
        let applied: Vec<[f64; 2]> = (0..self.held.len())
            .map(|i| match self.reported[i] {
                Some(u) if k > 1 && self.up[i] => u,
                _ => self.held[i],
            })
            .collect();
        self.held.clone_from(&applied);
        self.reported.iter_mut().for_each(|u| *u = None);
        applied
    }

    /// Steps every vehicle with its input (truth generator); returns the
    /// wall time of the steps.
    fn move_truth(&mut self, k: u64, applied: &[[f64; 2]]) -> Result<f64, SimError> {
        let dt = self.setup.config.dt;
        let t0 = Instant::now();
        for (i, v) in self.vehicles.iter_mut().enumerate() {
            v.step(applied[i], dt, &mut self.truth_rng)
                .map_err(|source| SimError::Vehicle {
                    vehicle: i,
                    k,
                    source,
                })?;
        }
        Ok(t0.elapsed().as_secs_f64())
    }

    /// Every vehicle's measurements of slot `k` (noise generator).
    fn measure(&mut self, k: u64, s: usize) -> Vec<Vec<Measurement>> {
        let now = self.truth();
        let bad_range = self.setup.faults.bad_range_at.contains(&k);
        draw_measurements(
            &now,
            s,
            &MeasurementModel::of(&self.setup),
            bad_range,
            &mut self.noise_rng,
        )
    }

    /// Every receiver's verdict on broadcaster `s`'s frame, in receiver
    /// order, also for receivers that are down (link generator).
    fn draw_verdicts(&mut self, s: usize) -> Vec<Delivery> {
        (0..self.vehicles.len())
            .map(|i| {
                if i == s {
                    Delivery::OnTime
                } else {
                    self.setup
                        .link
                        .draw(&mut self.bad_state[i], &mut self.link_rng)
                }
            })
            .collect()
    }

    /// Counts one receiver's slot of the driving observer: its rejected
    /// frames, and whether the broadcaster's frame was applied, or lost
    /// (never sent, or lost by the link).
    fn count_delivery(&mut self, r: &NodeSlotReport, sent: bool, delivery: Delivery) {
        let events = &r.output.events;
        self.counters.rejected_messages += events
            .iter()
            .filter(|e| matches!(e, coopnav::NodeEvent::FrameRejected { .. }))
            .count();
        let missing = events
            .iter()
            .any(|e| matches!(e, coopnav::NodeEvent::MessageMissing { .. }));
        if !missing {
            self.counters.delivered_messages += 1;
        } else if !sent || delivery == Delivery::Lost {
            self.counters.lost_messages += 1;
        }
    }

    /// Compares the controller states of the driving observer's live nodes.
    fn count_sync(&mut self, live: &[&NodeSlotReport]) {
        let Some(first) = live.first() else { return };
        if live
            .iter()
            .all(|r| r.controller_bits == first.controller_bits)
        {
            self.counters.synchronized_slots += 1;
        }
        // Every node that claims to be synchronized must hold the same state
        // as every other that claims it (docs/loss-tolerance.md, the claim of
        // section 3); a difference among them went unreported.
        let claiming: Vec<&Vec<u64>> = live
            .iter()
            .filter(|r| r.in_sync)
            .map(|r| &r.controller_bits)
            .collect();
        if claiming.windows(2).any(|w| w[0] != w[1]) {
            self.counters.unreported_desync += 1;
        }
    }
}
