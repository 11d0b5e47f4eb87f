//! The slot loop of [`SimFleet`]: restarts, the truth, the measurements,
//! then the broadcasters' and the receivers' steps through their links
//! (the order of the module docs of [`crate`]), and the checks of
//! synchronization and containment.

use ccg_core::Containment;
use rand::SeedableRng;
use rand::rngs::StdRng;

use super::jobs::{StepJob, run_jobs};
use super::link::Delivery;
use super::{
    Dynamics, LINK_SALT, Link, MeasurementModel, NOISE_SALT, SimCounters, SimError, SimFleet,
    SimSetup, SingleIntegrator, SlotReport, draw_measurements,
};
use coopnav::{FleetConfig, Variant};
use coopnav::NodeError;
use coopnav::{Node, NodeEvent, SlotInput};
use coopnav::broadcaster;

impl SimFleet<SingleIntegrator> {
    /// Builds the nodes and single-integrator vehicles.
    ///
    /// # Errors
    /// An invalid configuration.
    pub fn new(
        setup: SimSetup,
    ) -> Result<SimFleet<SingleIntegrator>, SimError<std::convert::Infallible>> {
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
        SimFleet::with_dynamics(setup, vehicles)
    }
}

impl<D: Dynamics> SimFleet<D> {
    /// Builds the nodes, with `vehicles` as the truth.
    ///
    /// # Errors
    /// An invalid configuration or a vehicle count other than `N`.
    pub fn with_dynamics(
        setup: SimSetup,
        vehicles: Vec<D>,
    ) -> Result<SimFleet<D>, SimError<D::Error>> {
        let n = setup.config.n_vehicles;
        if vehicles.len() != n {
            return Err(SimError::Setup(format!(
                "{} vehicles for a fleet of {n}",
                vehicles.len()
            )));
        }
        let build = |variant: Variant| -> Result<Vec<Option<Node>>, SimError<D::Error>> {
            let config = FleetConfig {
                variant,
                ..setup.config.clone()
            };
            (0..n)
                .map(|i| {
                    let down_at_start = setup
                        .restarts
                        .iter()
                        .any(|r| r.vehicle == i && r.down_from <= 1);
                    if down_at_start {
                        Ok(None)
                    } else {
                        Node::new(i, config.clone(), &setup.credentials)
                            .map(Some)
                            .map_err(SimError::from)
                    }
                })
                .collect()
        };
        let mut fleets = vec![build(setup.config.variant)?];
        for &v in &setup.shadows {
            fleets.push(build(v)?);
        }
        let reference = Node::new(0, setup.config.clone(), &setup.credentials)?;
        let held = setup
            .launch
            .clone()
            .unwrap_or_else(|| (0..n).map(|i| reference.inputs()[i]).collect());
        Ok(SimFleet {
            truth_rng: StdRng::seed_from_u64(setup.seed),
            noise_rng: StdRng::seed_from_u64(setup.seed ^ NOISE_SALT),
            link_rng: StdRng::seed_from_u64(setup.seed ^ LINK_SALT),
            bad_state: vec![false; n],
            late: vec![Vec::new(); n],
            fleets,
            vehicles,
            held,
            setup,
            k: 0,
            counters: SimCounters::default(),
        })
    }

    /// The setup.
    pub fn setup(&self) -> &SimSetup {
        &self.setup
    }
    /// The driving fleet's nodes (panics if a node is down: see [`SimFleet::node`]).
    pub fn nodes(&self) -> Vec<&Node> {
        self.fleets[0].iter().flatten().collect()
    }
    /// Node `i` of fleet `f` (0 = driving), if it is running.
    pub fn node(&self, f: usize, i: usize) -> Option<&Node> {
        self.fleets.get(f)?.get(i)?.as_ref()
    }
    /// Number of fleets (driving plus shadows).
    pub fn n_fleets(&self) -> usize {
        self.fleets.len()
    }
    /// The running nodes of shadow fleet `f` (in the order of [`SimSetup::shadows`]).
    pub fn shadow(&self, f: usize) -> Option<Vec<&Node>> {
        self.fleets
            .get(f + 1)
            .map(|fl| fl.iter().flatten().collect())
    }
    /// True positions.
    pub fn truth(&self) -> Vec<[f64; 2]> {
        self.vehicles.iter().map(Dynamics::position).collect()
    }
    /// Last completed slot.
    pub fn slot(&self) -> u64 {
        self.k
    }
    /// Changes the link of every receiver from the next slot on (a burst of
    /// loss that ends, say).
    pub fn set_link(&mut self, link: Link) {
        self.setup.link = link;
    }
    /// The vehicles (the truth).
    pub fn vehicles(&self) -> &[D] {
        &self.vehicles
    }
    /// The vehicles, to change their dynamics mid-run (data that breaks
    /// its bounds for a while, say).
    pub fn vehicles_mut(&mut self) -> &mut [D] {
        &mut self.vehicles
    }
    /// Message counters.
    pub fn counters(&self) -> SimCounters {
        self.counters
    }

    /// Advances the truth by one slot and runs every node on it.
    ///
    /// # Errors
    /// A node error (contract violation or failed set algebra) or a failed
    /// vehicle model.
    pub fn step(&mut self) -> Result<SlotReport, SimError<D::Error>> {
        let n = self.setup.config.n_vehicles;
        let dt = self.setup.config.dt;
        let k = self.k + 1;
        // Restarts: nodes going down, nodes coming up.
        for r in self.setup.restarts.clone() {
            if r.down_from == k && r.down_from > 1 {
                for fleet in &mut self.fleets {
                    fleet[r.vehicle] = None;
                }
            }
            if r.up_at == Some(k) {
                self.restart(r)?;
            }
        }
        // 1. Truth: each vehicle follows its own node's input of slot k − 1.
        let applied: Vec<[f64; 2]> = (0..n)
            .map(|i| {
                if k == 1 {
                    self.held[i]
                } else {
                    self.fleets[0][i]
                        .as_ref()
                        .map_or(self.held[i], |node| node.inputs()[i])
                }
            })
            .collect();
        self.held.clone_from(&applied);
        for (i, v) in self.vehicles.iter_mut().enumerate() {
            v.step(applied[i], dt, &mut self.truth_rng)
                .map_err(|source| SimError::Dynamics {
                    vehicle: i,
                    k,
                    source,
                })?;
        }
        let now = self.truth();

        // 2. Measurements, drawn once for all fleets.
        let s = broadcaster(k, n);
        let bad_range = self.setup.faults.bad_range_at.contains(&k);
        let inputs: Vec<SlotInput> = draw_measurements(
            &now,
            s,
            &MeasurementModel::of(&self.setup),
            bad_range,
            &mut self.noise_rng,
        )
        .into_iter()
        .map(|measurements| SlotInput {
            k,
            received: Vec::new(),
            measurements,
            applied_inputs: None,
        })
        .collect();
        let launch_told = k == 1 && self.setup.launch.is_some();
        let tell = |f: usize| f > 0 || launch_told;
        let deliveries: Vec<Delivery> = (0..n)
            .map(|i| {
                if i == s {
                    Delivery::OnTime
                } else {
                    self.setup
                        .link
                        .draw(&mut self.bad_state[i], &mut self.link_rng)
                }
            })
            .collect();
        let corrupt_all = self.setup.faults.corrupt_message_at.contains(&k);
        let threads = self.setup.threads.max(1);

        // 3. Observers: broadcasters first, then every receiver.
        let mut report = SlotReport {
            k,
            outputs: vec![Vec::new(); self.fleets.len()],
            applied: applied.clone(),
            step_seconds: vec![Vec::new(); self.fleets.len()],
            settle_seconds: vec![Vec::new(); self.fleets.len()],
        };
        let n_fleets = self.fleets.len();
        let mut frames: Vec<Option<Vec<u8>>> = vec![None; n_fleets];
        let mut jobs: Vec<StepJob<'_>> = Vec::new();
        for (f, fleet) in self.fleets.iter_mut().enumerate() {
            if let Some(node) = fleet[s].as_mut() {
                let mut input = inputs[s].clone();
                if tell(f) {
                    input.applied_inputs = Some(applied.clone());
                }
                jobs.push(StepJob {
                    fleet: f,
                    node: s,
                    target: node,
                    input: Some(input),
                    out: None,
                    seconds: 0.0,
                    settle_seconds: 0.0,
                });
            }
        }
        for (f, node, out, secs, settle) in run_jobs(jobs, threads, k)? {
            report.step_seconds[f].push((node, secs));
            report.settle_seconds[f].push((node, settle));
            frames[f] = out.broadcast.clone().map(|mut b| {
                if corrupt_all {
                    b.truncate(b.len() / 2);
                }
                b
            });
            report.outputs[f].push((node, out));
        }
        let mut late_next: Vec<Vec<Vec<u8>>> = vec![Vec::new(); n];
        let mut jobs: Vec<StepJob<'_>> = Vec::new();
        let late_prev = std::mem::replace(&mut self.late, vec![Vec::new(); n]);
        for (f, fleet) in self.fleets.iter_mut().enumerate() {
            for (i, slot) in fleet.iter_mut().enumerate() {
                let Some(node) = slot.as_mut() else { continue };
                if i == s {
                    continue;
                }
                let mut input = inputs[i].clone();
                if f == 0 {
                    // Late frames of the driving fleet from the previous slot.
                    input.received.extend(late_prev[i].iter().cloned());
                }
                if let Some(bytes) = &frames[f] {
                    match deliveries[i] {
                        Delivery::OnTime => input.received.push(bytes.clone()),
                        Delivery::Lost => {}
                        Delivery::Corrupted(at, mask) => {
                            let mut b = bytes.clone();
                            if !b.is_empty() {
                                let idx = at % b.len();
                                b[idx] ^= mask;
                            }
                            input.received.push(b);
                        }
                        Delivery::Late => {
                            if f == 0 {
                                late_next[i].push(bytes.clone());
                            }
                        }
                    }
                }
                if tell(f) {
                    input.applied_inputs = Some(applied.clone());
                }
                jobs.push(StepJob {
                    fleet: f,
                    node: i,
                    target: node,
                    input: Some(input),
                    out: None,
                    seconds: 0.0,
                    settle_seconds: 0.0,
                });
            }
        }
        for (f, node, out, secs, settle) in run_jobs(jobs, threads, k)? {
            report.step_seconds[f].push((node, secs));
            report.settle_seconds[f].push((node, settle));
            if f == 0 {
                let rejected = out
                    .events
                    .iter()
                    .filter(|e| matches!(e, NodeEvent::FrameRejected { .. }))
                    .count();
                let missing = out
                    .events
                    .iter()
                    .any(|e| matches!(e, NodeEvent::MessageMissing { .. }));
                self.counters.rejected_messages += rejected;
                if !missing {
                    self.counters.delivered_messages += 1;
                } else if frames[0].is_none() || deliveries[node] == Delivery::Lost {
                    self.counters.lost_messages += 1;
                }
            }
            report.outputs[f].push((node, out));
        }
        self.late = late_next;
        for outputs in &mut report.outputs {
            outputs.sort_by_key(|(i, _)| *i);
        }
        for times in report
            .step_seconds
            .iter_mut()
            .chain(&mut report.settle_seconds)
        {
            times.sort_by_key(|(i, _)| *i);
        }
        self.check_sync();
        self.k = k;
        Ok(report)
    }

    /// Compares the live nodes' controller states of the driving fleet.
    fn check_sync(&mut self) {
        let live: Vec<&Node> = self.fleets[0].iter().flatten().collect();
        let Some(first) = live.first() else { return };
        let reference = first.controller_bits();
        if live.iter().all(|n| n.controller_bits() == reference) {
            self.counters.synchronized_slots += 1;
        }
        // Every node that claims to be synchronized must hold the same state
        // as every other that claims it (docs/loss-tolerance.md, the claim of
        // section 3); a difference among them went unreported.
        let claiming: Vec<Vec<u64>> = live
            .iter()
            .filter(|n| n.in_sync())
            .map(|n| n.controller_bits())
            .collect();
        if claiming.windows(2).any(|w| w[0] != w[1]) {
            self.counters.unreported_desync += 1;
        }
    }

    /// Whether the live driving-fleet nodes hold bit-identical `x̂` and inputs.
    pub fn synchronized(&self) -> bool {
        let live: Vec<&Node> = self.fleets[0].iter().flatten().collect();
        live.first().is_none_or(|f| {
            let r = f.controller_bits();
            live.iter().all(|n| n.controller_bits() == r)
        })
    }

    /// Whether the true fleet state is in every running node's set, and each
    /// vehicle's true position in its own projected set (certified `Outside`
    /// counts as a failure; a boundary case `Undecided` does not).
    ///
    /// # Errors
    /// A failed containment query.
    pub fn all_contain_truth(&self) -> Result<bool, NodeError> {
        let truth = self.truth();
        let x: Vec<f64> = truth.iter().flatten().copied().collect();
        for fleet in &self.fleets {
            for (i, node) in fleet.iter().enumerate() {
                let Some(node) = node else { continue };
                if node.fleet_set().contains_point(&x)? == Containment::Outside {
                    return Ok(false);
                }
                if node.position_set(i)?.contains_point(&truth[i])? == Containment::Outside {
                    return Ok(false);
                }
            }
        }
        Ok(true)
    }
}
