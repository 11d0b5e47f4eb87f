//! The in-memory driver: [`SimFleet`] is the [`World`] plus one [`Node`]
//! per vehicle and observer, frames carried in memory, and the node steps
//! on worker threads. One slot is the world's phases around two rounds of
//! node steps (broadcasters, then receivers).

use ccg_core::Containment;
use coopnav::{Node, NodeError};
use vehicles::{Drone, Vehicle};

use crate::jobs::{StepJob, run_jobs};
use crate::{
    Arrival, Link, NodeSlotReport, SimCounters, SimError, SimSetup, SlotReport, SlotStart, World,
};

/// The broadcasters' reports of a slot and each observer's frame in transit.
type Broadcasts = (Vec<NodeSlotReport>, Vec<Option<Vec<u8>>>);

/// A fleet of simulated vehicles, each running a [`Node`] per observer.
pub struct SimFleet<V: Vehicle = Drone> {
    world: World<V>,
    /// `observers[o][i]`: vehicle `i`'s node of observer `o`, while it runs.
    observers: Vec<Vec<Option<Node>>>,
    /// The driving observer's frames that arrive late, per receiver: they
    /// reach it in the next slot.
    late: Vec<Vec<Vec<u8>>>,
}

impl SimFleet<Drone> {
    /// The nodes of `setup` on its default truth ([`SimSetup::drones`]).
    ///
    /// # Errors
    /// An invalid configuration or a drone that cannot be built.
    pub fn new(setup: SimSetup) -> Result<SimFleet<Drone>, SimError> {
        SimFleet::with_world(World::new(setup)?)
    }
}

impl<V: Vehicle> SimFleet<V> {
    /// The nodes of `setup`, with `vehicles` as the truth.
    ///
    /// # Errors
    /// An invalid configuration or a vehicle count other than `N`.
    pub fn with_vehicles(setup: SimSetup, vehicles: Vec<V>) -> Result<SimFleet<V>, SimError> {
        SimFleet::with_world(World::with_vehicles(setup, vehicles)?)
    }

    /// The nodes of `world`'s setup that run from the start.
    fn with_world(world: World<V>) -> Result<SimFleet<V>, SimError> {
        let setup = world.setup();
        let n = setup.config.n_vehicles;
        let observers = (0..setup.n_observers())
            .map(|o| {
                let config = setup
                    .observer_config(o)
                    .ok_or_else(|| SimError::Setup(format!("no observer {o}")))?;
                (0..n)
                    .map(|i| {
                        world
                            .is_up(i)
                            .then(|| Node::new(i, config.clone(), &setup.credentials))
                            .transpose()
                            .map_err(|source| SimError::Node {
                                observer: o,
                                vehicle: i,
                                k: 0,
                                source,
                            })
                    })
                    .collect::<Result<Vec<_>, SimError>>()
            })
            .collect::<Result<Vec<_>, SimError>>()?;
        Ok(SimFleet {
            late: vec![Vec::new(); n],
            observers,
            world,
        })
    }

    /// The world (the truth, the generators, the counters).
    pub fn world(&self) -> &World<V> {
        &self.world
    }
    /// The setup.
    pub fn setup(&self) -> &SimSetup {
        self.world.setup()
    }
    /// The running nodes of observer `observer` (0 = driving), as
    /// `(vehicle, node)` in vehicle order; nodes that are down are skipped.
    pub fn live_nodes(&self, observer: usize) -> impl Iterator<Item = (usize, &Node)> {
        self.observers
            .get(observer)
            .into_iter()
            .flat_map(|nodes| nodes.iter().enumerate())
            .filter_map(|(i, node)| node.as_ref().map(|node| (i, node)))
    }
    /// Vehicle `vehicle`'s node of observer `observer` (0 = driving), if it
    /// is running.
    pub fn node(&self, observer: usize, vehicle: usize) -> Option<&Node> {
        self.observers.get(observer)?.get(vehicle)?.as_ref()
    }
    /// Number of observers (driving plus shadows).
    pub fn n_observers(&self) -> usize {
        self.observers.len()
    }
    /// True positions.
    pub fn truth(&self) -> Vec<[f64; 2]> {
        self.world.truth()
    }
    /// Last completed slot.
    pub fn slot(&self) -> u64 {
        self.world.slot()
    }
    /// Changes the link of every receiver from the next slot on (a burst of
    /// loss that ends, say).
    pub fn set_link(&mut self, link: Link) {
        self.world.set_link(link);
    }
    /// The vehicles (the truth).
    pub fn vehicles(&self) -> &[V] {
        self.world.vehicles()
    }
    /// The vehicles, to change their models mid-run (data that breaks its
    /// bounds for a while, say).
    pub fn vehicles_mut(&mut self) -> &mut [V] {
        self.world.vehicles_mut()
    }
    /// Delivery and synchronization counters.
    pub fn counters(&self) -> SimCounters {
        self.world.counters()
    }

    /// Runs one slot: the world begins it, the nodes that went down stop and
    /// those that join start, the broadcasters step, their frames reach the
    /// receivers through their verdicts, the receivers step, and the world
    /// ends it with every node's report.
    ///
    /// # Errors
    /// A node error (contract violation or failed set algebra) or a failed
    /// vehicle model.
    pub fn step(&mut self) -> Result<SlotReport, SimError> {
        let start = self.world.begin_slot()?;
        self.apply_membership(&start)?;
        let (mut nodes, frames) = self.step_broadcasters(&start)?;
        nodes.extend(self.step_receivers(&start, &frames)?);
        nodes.sort_by_key(|r| (r.observer, r.vehicle));
        self.world.end_slot(&nodes)?;
        Ok(SlotReport {
            k: start.k,
            applied: start.applied,
            truth_seconds: start.truth_seconds,
            nodes,
        })
    }

    /// Stops the nodes that went down and starts those that join, in every
    /// observer (a vehicle in both lists goes down, then joins).
    fn apply_membership(&mut self, start: &SlotStart) -> Result<(), SimError> {
        for &v in &start.went_down {
            for nodes in &mut self.observers {
                nodes[v] = None;
            }
        }
        let setup = self.world.setup();
        for (v, prior) in &start.joining {
            for (o, nodes) in self.observers.iter_mut().enumerate() {
                let config = setup
                    .observer_config(o)
                    .ok_or_else(|| SimError::Setup(format!("no observer {o}")))?;
                let node = Node::join(*v, config, &setup.credentials, prior).map_err(|source| {
                    SimError::Node {
                        observer: o,
                        vehicle: *v,
                        k: prior.k,
                        source,
                    }
                })?;
                nodes[*v] = Some(node);
            }
        }
        Ok(())
    }

    /// Steps the broadcaster of every observer; returns their reports and
    /// each observer's frame as it leaves its sender (`None`: no frame).
    fn step_broadcasters(&mut self, start: &SlotStart) -> Result<Broadcasts, SimError> {
        let s = start.broadcaster;
        let mut jobs = Vec::new();
        for (o, nodes) in self.observers.iter_mut().enumerate() {
            if let Some(node) = nodes.get_mut(s).and_then(Option::as_mut) {
                jobs.push(StepJob::new(o, s, node, input_of(start, o, s)?));
            }
        }
        let reports = run_jobs(jobs, self.world.setup.threads.max(1), start.k)?;
        let mut frames = vec![None; self.observers.len()];
        for r in &reports {
            frames[r.observer] = r.output.broadcast.clone().map(|b| start.in_transit(b));
        }
        Ok((reports, frames))
    }

    /// Steps every other live node with its measurements, the driving
    /// observer's frames that arrived late from the last slot, and what its
    /// verdict makes of its observer's frame.
    fn step_receivers(
        &mut self,
        start: &SlotStart,
        frames: &[Option<Vec<u8>>],
    ) -> Result<Vec<NodeSlotReport>, SimError> {
        let s = start.broadcaster;
        let n = self.late.len();
        let late_prev = std::mem::replace(&mut self.late, vec![Vec::new(); n]);
        let mut jobs = Vec::new();
        for (o, nodes) in self.observers.iter_mut().enumerate() {
            for (i, slot) in nodes.iter_mut().enumerate() {
                let Some(node) = slot.as_mut() else { continue };
                if i == s {
                    continue;
                }
                let mut input = input_of(start, o, i)?;
                if o == 0 {
                    input.received.extend(late_prev[i].iter().cloned());
                }
                if let Some(frame) = &frames[o] {
                    let delivery = start.delivery(o, i).ok_or_else(|| no_vehicle(i))?;
                    match delivery.apply(frame) {
                        Arrival::Now(bytes) => input.received.push(bytes),
                        Arrival::NextSlot(bytes) => self.late[i].push(bytes),
                        Arrival::Never => {}
                    }
                }
                jobs.push(StepJob::new(o, i, node, input));
            }
        }
        run_jobs(jobs, self.world.setup.threads.max(1), start.k)
    }

    /// Whether the live driving nodes hold bit-identical `x̂` and inputs.
    pub fn synchronized(&self) -> bool {
        let mut live = self.live_nodes(0).map(|(_, node)| node.controller_bits());
        live.next()
            .is_none_or(|reference| live.all(|bits| bits == reference))
    }

    /// Whether the true fleet state is in every running node's fleet set, and
    /// each vehicle's true position in its own projected set (certified
    /// `Outside` counts as a failure; a boundary case `Undecided` does not).
    ///
    /// # Errors
    /// A failed containment query.
    pub fn all_contain_truth(&self) -> Result<bool, NodeError> {
        let truth = self.truth();
        let x: Vec<f64> = truth.iter().flatten().copied().collect();
        for o in 0..self.observers.len() {
            for (i, node) in self.live_nodes(o) {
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

/// `vehicle`'s input of observer `observer` in `start`.
fn input_of(
    start: &SlotStart,
    observer: usize,
    vehicle: usize,
) -> Result<coopnav::SlotInput, SimError> {
    start
        .input(observer, vehicle)
        .ok_or_else(|| no_vehicle(vehicle))
}

fn no_vehicle(vehicle: usize) -> SimError {
    SimError::Protocol(format!("the world has no vehicle {vehicle}"))
}
