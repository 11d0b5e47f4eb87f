//! What a simulated run needs ([`SimSetup`]): the fleet's configuration,
//! the initial truth, sensors, true noise, links, faults, restarts, shadow
//! observers, the launch inputs and the seed; and the default truth built
//! from it (the observer's own model, [`Drone`]).

use ccg_core::measure::RangeBearingNoise;
use coopnav::auth::Credentials;
use coopnav::{FleetConfig, Variant};
use vehicles::{Drone, VehicleError};

use crate::{FaultInjection, Link, NoiseMode, Restart, Sensors};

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
    /// True per-slot disturbance bound `w̄` of the default truth
    /// ([`SimSetup::drones`]).
    pub disturbance: f64,
    /// Seed of the generators.
    pub seed: u64,
    /// Faults to inject.
    pub faults: FaultInjection,
    /// The link of every receiver.
    pub link: Link,
    /// Nodes that go down and restart, or join late.
    pub restarts: Vec<Restart>,
    /// Variants run as shadow observers (observers `1, 2, …`): they see the
    /// same truth, the same measurements and link verdicts, and the driving
    /// observer's inputs.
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
    /// The AUV experiment of [RS, Sec. 3.1] with single-integrator vehicles
    /// ([`SimSetup::drones`]):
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

    /// The variant of observer `observer` (0: the driving one, `o ≥ 1`:
    /// shadow `o − 1`), `None` past the last.
    pub fn variant(&self, observer: usize) -> Option<Variant> {
        match observer {
            0 => Some(self.config.variant),
            o => self.shadows.get(o - 1).copied(),
        }
    }

    /// The number of observers (the driving one and the shadows).
    pub fn n_observers(&self) -> usize {
        1 + self.shadows.len()
    }

    /// The configuration of observer `observer`'s nodes: the fleet's, with
    /// that observer's variant (`None` past the last observer).
    pub fn observer_config(&self, observer: usize) -> Option<FleetConfig> {
        self.variant(observer).map(|variant| FleetConfig {
            variant,
            ..self.config.clone()
        })
    }

    /// The default truth: the observer's own model at the initial positions,
    /// one [`Drone`] per vehicle with the true disturbance bound
    /// [`SimSetup::disturbance`], drawn as [`NoiseMode::disturbance_pattern`]
    /// says.
    ///
    /// # Errors
    /// A non-finite position or a negative or non-finite disturbance bound.
    pub fn drones(&self) -> Result<Vec<Drone>, VehicleError> {
        self.truth
            .iter()
            .enumerate()
            .map(|(i, &p)| {
                Ok(Drone::new(p, self.disturbance)?
                    .with_disturbance_pattern(self.noise_mode.disturbance_pattern(i)))
            })
            .collect()
    }
}
