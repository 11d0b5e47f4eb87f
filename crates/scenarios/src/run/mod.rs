//! The scenario loop: real vehicle models driven by the observers' inputs,
//! through the simulated world of `coopnav-sim` ([`coopnav_sim::SimFleet`]).
//!
//! # What one slot `k` does
//! The world and its in-memory driver ([`SimFleet::step`]) own the fleet
//! loop, with the vehicle models of the scenario file as the truth:
//! 1. **Truth.** Every vehicle `i` is stepped with `u_{k−1}^i`, the input its
//!    own node of the **driving** observer (the first variant of the run)
//!    computed in the previous slot: `step(u, Δt, rng)` of the Medusa (AUVs)
//!    or of the drone model.
//! 2. **Measurements** are drawn once from the new truth, with noise uniform
//!    within the bounds: USBL range–bearing of the broadcaster (AUV
//!    receivers), the relative position of the broadcaster (drones), the
//!    camera's range–bearing to the fire (drones), GPS (AUV vehicle 1).
//! 3. **Observers.** Each observer runs the TDMA slot: the broadcaster
//!    `s = mod(k−1, N)` steps first; its frame goes through each receiver's
//!    link (`[link]`: perfect by default; lost, corrupted or one slot late
//!    otherwise), then every other node of *the same observer* steps.
//!    Shadow observers (the other variants) get exactly the same measurements,
//!    link outcomes and the driving observer's applied inputs
//!    (`SlotInput::applied_inputs`), so **the figures compare observers on
//!    one trajectory**.
//!
//! What stays here is scenario-specific:
//!
//! 4. **Checks and areas** on every node of every observer: containment of the
//!    true fleet state in the node's set and of the node's own true position
//!    in its own-position set (`contains_point ≠ Outside`; a certified
//!    `Inside` of the fleet state implies the own position is inside its
//!    projection, so that second query is only solved when needed), certified
//!    inner/outer area bounds of the own-position set, and (once) the
//!    polygons drawn in Fig. 5 / Fig. 9. The point estimates `x̂` and inputs of
//!    all nodes of an observer are compared bit for bit (synchronization), and the
//!    nodes' link events are counted ([`LinkStats`]). All of it is the
//!    [`Recorder`]'s, which takes the nodes' reports
//!    ([`coopnav_sim::NodeSlotReport`]) and fleet sets from any driver.
//!
//! The generators are the world's: truth `seed`, noise
//! `seed ^ coopnav_sim::NOISE_SALT`, links `seed ^ coopnav_sim::LINK_SALT`.
//! Independent node updates and queries run on a small pool of scoped
//! threads; each computation is deterministic, so results do not depend on
//! the thread count.
//!
//! # Files
//! One job per file: `options` (what a run may change, [`RunOptions`]),
//! `vehicles` (the truth's vehicle models), `events` (the nodes' events and
//! synchronization), `checks` (containment, areas, polygons), `recorder`
//! (the one recorder of a run), `record` (what a run returns), `timing` and
//! `progress`; this file sets the world up and runs the slots.

mod checks;
mod events;
mod options;
mod progress;
mod record;
mod recorder;
mod timing;
mod vehicles;

use std::time::Instant;

use ccg_core::Ccg;
use coopnav::{FleetConfig, Node, NodeError, Variant};
use coopnav_sim::{BoxedVehicle, Sensors, SimError, SimFleet, SimSetup};

pub use checks::Checks;
pub use events::{record_events, record_sizes, record_sync};
pub use options::{RunOptions, default_threads};
pub use progress::{Progress, Reporter, progress_line};
pub use record::{
    AreaSample, ContainmentFailure, FaultRecord, HarnessCounters, LinkStats, RecordedSets,
    RunResult, TrackingSummary, VariantRun,
};
pub use recorder::Recorder;
pub use timing::{NodeTime, NodeTimeWindow, NodeTimes, Timing, process_cpu_seconds};
pub use vehicles::tracking;

use crate::config::{Launch, ScenarioConfig, Valid, map_node_error};
use crate::error::{Result, ScenarioError};

/// Runs `cfg` with `options`, calling `progress` after every slot.
///
/// The link and synchronization mode come from `cfg.link`.
///
/// # Errors
/// [`ScenarioError::Config`] for an invalid configuration or options,
/// [`ScenarioError::Node`] / [`ScenarioError::Vehicle`] /
/// [`ScenarioError::Set`] if a node, vehicle model or set query fails (broken
/// noise bounds are not errors: they show up as faults and, possibly, as
/// containment failures in the result).
pub fn run(
    cfg: &ScenarioConfig,
    options: &RunOptions,
    progress: &mut dyn FnMut(&Progress),
) -> Result<RunResult> {
    run_valid(cfg.validated()?, options, progress)
}

/// [`run`] for a configuration already validated
/// ([`ScenarioConfig::validated`]).
///
/// # Errors
/// As [`run`], except the configuration's own checks.
pub fn run_valid(
    cfg: Valid<'_>,
    options: &RunOptions,
    progress: &mut dyn FnMut(&Progress),
) -> Result<RunResult> {
    let cfg: &ScenarioConfig = &cfg;
    if options.steps == 0 {
        return Err(ScenarioError::config("steps", "must be at least 1"));
    }
    let Some((&driver, shadows)) = options.variants.split_first() else {
        return Err(ScenarioError::config(
            "variants",
            "need at least one observer",
        ));
    };
    let start = Instant::now();
    let cpu0 = process_cpu_seconds();
    let mut timing = Timing {
        threads: options.threads.max(1),
        ..Timing::default()
    };
    let fleet_config = cfg.run_fleet_config(driver)?;
    let rate_limit = fleet_config.max_speed_change;
    let to_error = sim_error(&options.variants);
    let mut sim = harness(cfg, options, fleet_config, shadows)?;
    let mut recorder = Recorder::new(cfg, options);
    let mut truth: Vec<Vec<[f64; 2]>> = vec![sim.truth()];
    let mut applied: Vec<Vec<[f64; 2]>> = Vec::with_capacity(options.steps as usize);
    for k in 0..=options.steps {
        if k > 0 {
            // 1.–3. Truth, measurements, links and observers: the world.
            let t1 = Instant::now();
            let report = sim.step().map_err(&to_error)?;
            timing.vehicles += report.truth_seconds;
            timing.observers += (t1.elapsed().as_secs_f64() - report.truth_seconds).max(0.0);
            recorder.node_reports(k, &report.nodes);
            applied.push(report.applied);
            truth.push(sim.truth());
        }
        // 4. Set sizes, containment, areas, polygons.
        let fleet_sets = (0..sim.n_observers())
            .map(|o| fleet_sets(&sim, o, cfg.fleet.n_vehicles))
            .collect::<Result<Vec<_>>>()?;
        let t2 = Instant::now();
        let current = truth.last().map(Vec::as_slice).unwrap_or_default();
        recorder.sets(k, &fleet_sets, current)?;
        timing.queries += t2.elapsed().as_secs_f64();

        progress(&Progress::of(
            k,
            options.steps,
            start.elapsed(),
            recorder.records(),
        ));
    }
    let (records, node_times) = recorder.finish();
    let counters = HarnessCounters::from(sim.counters());
    let tracking = vehicles::tracking(&truth, &applied, cfg.fleet.dt)?;
    timing.total = start.elapsed().as_secs_f64();
    timing.cpu = match (cpu0, process_cpu_seconds()) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    Ok(RunResult {
        kind: cfg.kind,
        name: cfg.name.clone(),
        seed: options.seed,
        steps: options.steps,
        dt: cfg.fleet.dt,
        n_vehicles: cfg.fleet.n_vehicles,
        w_max: cfg.w_max(),
        truth,
        inputs: applied,
        variants: records,
        tracking,
        link: cfg.link.clone(),
        loss_tolerant: cfg.link.tolerant(),
        rate_limit,
        counters,
        timing,
        node_times,
    })
}

/// The simulated world of a run and its nodes: the driving observer of
/// `fleet_config`, the shadow observers, the vehicle models, sensors, noise
/// and link of `cfg`, seeded by `options.seed`.
fn harness(
    cfg: &ScenarioConfig,
    options: &RunOptions,
    fleet_config: FleetConfig,
    shadows: &[Variant],
) -> Result<SimFleet<BoxedVehicle>> {
    let (setup, vehicles) = harness_parts(cfg, options, fleet_config, shadows)?;
    SimFleet::with_vehicles(setup, vehicles).map_err(sim_error(&options.variants))
}

/// What [`run`] builds its world from: the setup (fleet configuration,
/// initial truth, sensors, noise, link, launch, seed, shadow observers) and
/// the truth's vehicle models. A process that plays the world of a
/// multi-process run (`coopnav-zenoh`) steps the same truth with them.
///
/// # Errors
/// [`ScenarioError::Config`] or [`ScenarioError::Vehicle`] if a node or a
/// vehicle model cannot be built.
pub fn harness_parts(
    cfg: &ScenarioConfig,
    options: &RunOptions,
    fleet_config: FleetConfig,
    shadows: &[Variant],
) -> Result<(SimSetup, Vec<BoxedVehicle>)> {
    let n = cfg.fleet.n_vehicles;
    let launch: Option<Vec<[f64; 2]>> = match cfg.initial.launch {
        Launch::Controller => None,
        Launch::Reference => Some(vec![fleet_config.reference.at(0, cfg.fleet.dt); n]),
    };
    let first_inputs: Vec<[f64; 2]> = match &launch {
        Some(u) => u.clone(),
        // Every node computes the same u_0 (the harness's default launch).
        None => {
            let credentials = coopnav::auth::Credentials::for_simulation(options.seed);
            let node = Node::new(0, fleet_config.clone(), &credentials).map_err(map_node_error)?;
            node.inputs().to_vec()
        }
    };
    let vehicles = vehicles::build_vehicles(cfg, &first_inputs, options.noise_mode)?;
    let mut setup = SimSetup::with_config(
        fleet_config,
        cfg.initial.positions.clone(),
        Sensors {
            gps: cfg.sensors.gps.iter().map(|g| g - 1).collect(),
            usbl: cfg.sensors.usbl,
            camera: cfg.sensors.camera,
            relative_position: cfg.sensors.relative_position,
        },
        options.seed,
    );
    setup.noise = cfg.noise();
    setup.noise_mode = options.noise_mode;
    setup.link = cfg.link.link();
    setup.shadows = shadows.to_vec();
    setup.launch = launch;
    setup.threads = options.threads.max(1);
    Ok((setup, vehicles))
}

/// The fleet sets of observer `observer`'s nodes, in vehicle order.
fn fleet_sets(sim: &SimFleet<BoxedVehicle>, observer: usize, n: usize) -> Result<Vec<&Ccg>> {
    (0..n)
        .map(|i| {
            sim.node(observer, i).map(Node::fleet_set).ok_or_else(|| {
                ScenarioError::config(
                    "(run)",
                    format!("node {} of observer {observer} is not running", i + 1),
                )
            })
        })
        .collect()
}

/// Maps an error of the world to a scenario error naming the variant, node
/// (1-based) or vehicle.
fn sim_error(variants: &[Variant]) -> impl Fn(SimError) -> ScenarioError + '_ {
    move |e| match e {
        SimError::Node {
            observer,
            vehicle,
            k,
            source,
        } => match source {
            NodeError::Config { .. } => map_node_error(source),
            source => ScenarioError::Node {
                variant: variants.get(observer).map_or("?", Variant::label),
                node: vehicle + 1,
                k,
                source,
            },
        },
        SimError::Vehicle { vehicle, k, source } => ScenarioError::Vehicle {
            vehicle: vehicle + 1,
            k,
            source,
        },
        SimError::Setup(reason) => ScenarioError::config("(run)", reason),
        other => ScenarioError::config("(run)", other.to_string()),
    }
}
