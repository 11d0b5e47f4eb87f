//! The fleet harness: the one loop that tests, benchmarks and the `scenarios`
//! experiments drive. It owns the truth (vehicle dynamics plugged in through
//! [`Dynamics`]), draws the measurements, carries every frame through a
//! [`Link`] model per receiver, and steps one [`Node`] per vehicle and
//! observer fleet.
//!
//! # One slot `k`
//! 1. **Truth.** Every vehicle applies the input its own node of the
//!    *driving* fleet computed in slot `k − 1` (a vehicle whose node is down
//!    holds its last input), through its dynamics and the truth generator.
//! 2. **Measurements**, from the noise generator, for each vehicle in order:
//!    USBL range–bearing of the broadcaster, relative position of the
//!    broadcaster, camera range–bearing to the origin, GPS.
//! 3. **Observers.** In every fleet the broadcaster `s = mod(k − 1, N)` steps
//!    first; its frame goes through each receiver's link (delivered, lost,
//!    corrupted, or delivered one slot late), then every receiver steps.
//!    Shadow fleets (other variants) see the same truth, measurements and
//!    link outcomes, and are told the driving fleet's applied inputs.
//!
//! Randomness comes from three generators seeded from [`SimSetup::seed`]:
//! truth (`seed`), noise (`seed ^ NOISE_SALT`) and links (`seed ^ LINK_SALT`),
//! so that a lossy run sees the same disturbance and noise draws as its
//! lossless twin.
//!
//! The harness's jobs have one file each: `dynamics` (the truth's motion),
//! `sensors` (noise modes and the measurement model), `link` (loss,
//! corruption and late delivery), `restart` (nodes that go down and come
//! back or join late), `jobs` (node steps on worker threads) and `fleet`
//! (the slot loop of [`SimFleet`]). The setup, the counters and the errors
//! are here.

mod dynamics;
mod fleet;
mod jobs;
mod link;
mod restart;
mod sensors;

use ccg_core::measure::RangeBearingNoise;
use rand::rngs::StdRng;
use rand::{Rng, RngExt};
use thiserror::Error;

use coopnav::auth::Credentials;
use coopnav::{FleetConfig, Variant};
use coopnav::NodeError;
use coopnav::{Node, SlotOutput};

pub use dynamics::{DisturbancePattern, Dynamics, SingleIntegrator};
pub use jobs::par_for_each;
pub use link::{Delivery, GilbertElliott, Link, Loss};
pub use restart::Restart;
pub use sensors::{
    FaultInjection, MeasurementModel, NoiseMode, Sensors, draw_measurements, measure_position,
    measure_range_bearing,
};

/// Salt of the noise generator's seed.
pub const NOISE_SALT: u64 = 0x5DEE_CE66_D1CE_4E5B;
/// Salt of the link generator's seed.
pub const LINK_SALT: u64 = 0x9E37_79B9_7F4A_7C15;

/// Everything a simulated run needs.
#[derive(Debug, Clone, PartialEq)]
pub struct SimSetup {
    /// Fleet-wide configuration (identical on every node).
    pub config: FleetConfig,
    /// True initial positions.
    pub truth: Vec<[f64; 2]>,
    /// Sensors.
    pub sensors: Sensors,
    /// True measurement noise bounds (normally the observer's bounds).
    pub noise: RangeBearingNoise,
    /// How noise is drawn within its bounds.
    pub noise_mode: NoiseMode,
    /// True per-slot disturbance bound of the single integrators.
    pub disturbance: f64,
    /// Seed of the generators.
    pub seed: u64,
    /// Faults to inject.
    pub faults: FaultInjection,
    /// The link of every receiver.
    pub link: Link,
    /// Nodes that go down and restart, or join late.
    pub restarts: Vec<Restart>,
    /// Variants run as shadow fleets: they see the same truth, the same
    /// measurements and link outcomes, and the driving fleet's inputs.
    pub shadows: Vec<Variant>,
    /// Inputs the vehicles apply over slot `0 → 1` (default: their nodes'
    /// `u_0`); when set, every node is told them.
    pub launch: Option<Vec<[f64; 2]>>,
    /// Worker threads for the node steps (1 = sequential; results do not
    /// depend on it).
    pub threads: usize,
    /// The fleet key and mission every node signs and verifies its frames
    /// with (default: [`Credentials::for_simulation`] of the seed, which is
    /// no secret).
    pub credentials: Credentials,
}

impl SimSetup {
    /// The AUV experiment of [RS, Sec. 3.1] with single-integrator vehicles:
    /// N = 4, vehicle 1 with GPS, offsets (31), `n_max = 100`, `n_transmit = 4`,
    /// `K_p = 0.1`, `r = ±0.01`, `b = ±10°`, `‖w‖_∞ ≤ 0.1`, `p_u = 0.1`.
    pub fn auv_paper(variant: Variant, seed: u64) -> SimSetup {
        let config = FleetConfig::auv_paper(variant);
        let truth: Vec<[f64; 2]> = config.offsets.iter().map(|d| [-d[0], -d[1]]).collect();
        SimSetup::with_config(
            config,
            truth,
            Sensors {
                gps: vec![0],
                usbl: true,
                camera: false,
                relative_position: false,
            },
            seed,
        )
    }

    /// A setup with the given configuration and sensors, the observer's own
    /// bounds as the true ones, perfect links and no faults.
    pub fn with_config(
        config: FleetConfig,
        truth: Vec<[f64; 2]>,
        sensors: Sensors,
        seed: u64,
    ) -> SimSetup {
        SimSetup {
            noise: config.bounds.range_bearing,
            disturbance: config.bounds.disturbance,
            config,
            truth,
            sensors,
            noise_mode: NoiseMode::Uniform,
            seed,
            faults: FaultInjection::default(),
            link: Link::default(),
            restarts: Vec::new(),
            shadows: Vec::new(),
            launch: None,
            threads: 1,
            credentials: Credentials::for_simulation(seed),
        }
    }

    /// A fleet of `n ≥ 2` AUV-like vehicles on a circle of radius `2n` m around
    /// the leader (vehicle 0, with GPS), otherwise with the parameters of
    /// [`SimSetup::auv_paper`]: for scaling studies beyond the paper's N = 4.
    pub fn circle(n: usize, variant: Variant, seed: u64) -> SimSetup {
        let mut setup = SimSetup::auv_paper(variant, seed);
        let radius = 2.0 * n as f64;
        let offsets: Vec<[f64; 2]> = (0..n)
            .map(|j| {
                if j == 0 {
                    [0.0, 0.0]
                } else {
                    let t = std::f64::consts::TAU * (j - 1) as f64 / (n - 1) as f64;
                    [-radius * t.cos(), -radius * t.sin()]
                }
            })
            .collect();
        setup.truth = offsets.iter().map(|d| [-d[0], -d[1]]).collect();
        setup.config.initial_guess = setup
            .truth
            .iter()
            .map(|p| [p[0] + 0.5, p[1] - 0.5])
            .collect();
        setup.config.initial_radius = vec![2.0; n];
        setup.config.offsets = offsets;
        setup.config.n_vehicles = n;
        // Keep the formation loop stable: (K_p N) Δt < 2.
        setup.config.gain = setup.config.gain.min(1.0 / (n as f64 * setup.config.dt));
        setup
    }

    /// The drone experiment of [RS, Sec. 3.2] with positions relative to the
    /// fire at the origin: N = 3, offsets (32), `n_max = 20`, `b = ±30°`,
    /// relative-position radius 0.1.
    pub fn drone_paper(variant: Variant, seed: u64) -> SimSetup {
        let config = FleetConfig::drone_paper(variant);
        // Fire at the centroid: p^1 = (20/3, 0), p^2 = p^1 − d_12, p^3 = p^1 − d_13.
        let p1 = [20.0 / 3.0, 0.0];
        let truth: Vec<[f64; 2]> = config
            .offsets
            .iter()
            .map(|d| [p1[0] - d[0], p1[1] - d[1]])
            .collect();
        SimSetup::with_config(
            config,
            truth,
            Sensors {
                gps: Vec::new(),
                usbl: false,
                camera: true,
                relative_position: true,
            },
            seed,
        )
    }

    /// This setup with the loss-tolerant mode ([`FleetConfig::loss_tolerant`]).
    pub fn loss_tolerant(mut self) -> SimSetup {
        self.config = self.config.loss_tolerant();
        self
    }
}

/// Counters of one simulated run (driving fleet, over all receivers).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SimCounters {
    /// Frames a receiver rejected (corrupted, late, …).
    pub rejected_messages: usize,
    /// Frames delivered intact and on time.
    pub delivered_messages: usize,
    /// Frames lost by the link (or never sent: the broadcaster was down).
    pub lost_messages: usize,
    /// Slots where two live nodes that both claimed to be synchronized held
    /// different controller states (must stay 0).
    pub unreported_desync: usize,
    /// Slots where every live node of the driving fleet held the same state.
    pub synchronized_slots: usize,
}

/// Errors of the harness.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SimError<E: std::error::Error + 'static> {
    /// A node failed (contract violation or set algebra with no fallback).
    #[error("node {node} of fleet {fleet} in slot {k}: {source}")]
    Node {
        /// The fleet (0 = driving).
        fleet: usize,
        /// The node (0-based).
        node: usize,
        /// The slot.
        k: u64,
        /// What failed.
        source: NodeError,
    },
    /// A vehicle model failed.
    #[error("vehicle {vehicle} in slot {k}: {source}")]
    Dynamics {
        /// The vehicle (0-based).
        vehicle: usize,
        /// The slot.
        k: u64,
        /// What failed.
        source: E,
    },
    /// The setup is inconsistent.
    #[error("invalid setup: {0}")]
    Setup(String),
}

impl<E: std::error::Error + 'static> From<NodeError> for SimError<E> {
    fn from(source: NodeError) -> Self {
        SimError::Node {
            fleet: 0,
            node: 0,
            k: 0,
            source,
        }
    }
}

/// What one slot produced: every stepped node's output, per fleet.
#[derive(Debug, Clone, Default)]
pub struct SlotReport {
    /// The slot.
    pub k: u64,
    /// `outputs[f]`: `(node, output)` of every live node of fleet `f`.
    pub outputs: Vec<Vec<(usize, SlotOutput)>>,
    /// The inputs the vehicles applied over slot `k − 1 → k`.
    pub applied: Vec<[f64; 2]>,
    /// `step_seconds[f]`: `(node, wall time of its Node::respond)` of fleet
    /// `f`: what the slot had to wait for (the broadcast and the inputs), for
    /// benchmarks (meaningful with `threads = 1`).
    pub step_seconds: Vec<Vec<(usize, f64)>>,
    /// `settle_seconds[f]`: `(node, wall time of its Node::settle)`, the
    /// reduction run after the node answered (in the same order).
    pub settle_seconds: Vec<Vec<(usize, f64)>>,
}

/// Draws uniformly from `[lo, hi]` (returns `lo` for a degenerate interval).
fn uniform(rng: &mut (impl Rng + ?Sized), lo: f64, hi: f64) -> f64 {
    if hi > lo {
        rng.random_range(lo..=hi)
    } else {
        lo
    }
}

/// A fleet of simulated vehicles, each running a [`Node`] per observer fleet.
pub struct SimFleet<D: Dynamics = SingleIntegrator> {
    setup: SimSetup,
    fleets: Vec<Vec<Option<Node>>>,
    vehicles: Vec<D>,
    held: Vec<[f64; 2]>,
    truth_rng: StdRng,
    noise_rng: StdRng,
    link_rng: StdRng,
    bad_state: Vec<bool>,
    late: Vec<Vec<Vec<u8>>>,
    k: u64,
    counters: SimCounters,
}

/// The code examples of the repository's README, compiled and run as doctests.
#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
