//! A simulated fleet of single integrators driving [`Node`]s: the test and
//! benchmark harness (the `scenarios` crate uses vehicle models instead).
//!
//! Truth: `p^i_{k+1} = p^i_k + Δt u^i_k + w^i_k` with `w` uniform in the
//! ∞-ball of the configured radius (so the observer's model holds exactly);
//! measurement noise uniform within its bounds. All randomness comes from one
//! seeded generator. Faults can be injected to test detection.

use ccg_core::Containment;
use ccg_core::measure::{RangeBearing, RangeBearingNoise};
use ccg_reduce::message;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use crate::config::{Bounds, FleetConfig, ReferenceVelocity, Variant};
use crate::error::Result;
use crate::node::{Measurement, Node, SlotInput};
use crate::tdma::broadcaster;

/// Which sensors the simulated vehicles carry.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensors {
    /// Vehicles with GPS (absolute position, eq. 19).
    pub gps: Vec<usize>,
    /// Receivers measure range and bearing to the broadcaster (USBL, eq. 16).
    pub usbl: bool,
    /// Every vehicle measures range and bearing of its own position relative to
    /// the origin each slot (the drone camera, eq. 21).
    pub camera: bool,
    /// Receivers measure the relative position of the broadcaster (eq. 20).
    pub relative_position: bool,
}

/// Faults to inject.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FaultInjection {
    /// In these slots, every range–bearing measurement is shifted by 50·(range
    /// noise bound) + 1 m, breaking its bound.
    pub bad_range_at: Vec<u64>,
    /// In these slots, the broadcast bytes are corrupted (truncated) in transit.
    pub corrupt_message_at: Vec<u64>,
}

/// Everything a simulated run needs.
#[derive(Debug, Clone, PartialEq)]
pub struct SimSetup {
    /// Fleet-wide configuration (identical on every node).
    pub config: FleetConfig,
    /// True initial positions.
    pub truth: Vec<[f64; 2]>,
    /// Sensors.
    pub sensors: Sensors,
    /// Seed of the noise generator.
    pub seed: u64,
    /// Faults to inject.
    pub faults: FaultInjection,
    /// Variants run as shadow fleets: they see the same truth, the same
    /// measurements and the driving fleet's inputs, and exchange their own
    /// messages, so their sets can be compared on the very same run.
    pub shadows: Vec<Variant>,
}

impl SimSetup {
    /// The AUV experiment of [RS, Sec. 3.1] with single-integrator vehicles:
    /// N = 4, vehicle 1 with GPS, offsets (31), `n_max = 100`, `n_transmit = 4`,
    /// `K_p = 0.1`, `r = ±0.01`, `b = ±10°`, `‖w‖_∞ ≤ 0.1`, `p_u = 0.1`.
    pub fn auv_paper(variant: Variant, seed: u64) -> SimSetup {
        let offsets = vec![[0.0, 0.0], [5.0, 0.0], [-5.0, -5.0], [-5.0, 5.0]];
        let truth: Vec<[f64; 2]> = offsets.iter().map(|d| [-d[0], -d[1]]).collect();
        let guess: Vec<[f64; 2]> = truth.iter().map(|p| [p[0] + 0.5, p[1] - 0.5]).collect();
        SimSetup {
            config: FleetConfig {
                n_vehicles: 4,
                dt: 0.5,
                n_max: 100,
                n_transmit: 4,
                gain: 0.1,
                centroid_gain: 0.0,
                offsets,
                max_speed: 1.0,
                max_speed_change: f64::INFINITY,
                reference: ReferenceVelocity::Constant {
                    velocity: [0.3, 0.0],
                },
                bounds: Bounds {
                    disturbance: 0.1,
                    range_bearing: RangeBearingNoise::symmetric(0.01, 10f64.to_radians()),
                    gps_radius: 0.1,
                    relative_radius: 0.1,
                },
                variant,
                precision: message::Precision::F64,
                initial_guess: guess,
                initial_radius: vec![2.0; 4],
            },
            truth,
            sensors: Sensors {
                gps: vec![0],
                usbl: true,
                camera: false,
                relative_position: false,
            },
            seed,
            faults: FaultInjection::default(),
            shadows: Vec::new(),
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
        let offsets = vec![[0.0, 0.0], [10.0, 5.0], [10.0, -5.0]];
        // Fire at the centroid: p^1 = (20/3, 0), p^2 = p^1 − d_12, p^3 = p^1 − d_13.
        let p1 = [20.0 / 3.0, 0.0];
        let truth: Vec<[f64; 2]> = offsets
            .iter()
            .map(|d| [p1[0] - d[0], p1[1] - d[1]])
            .collect();
        let guess: Vec<[f64; 2]> = truth.iter().map(|p| [p[0] + 1.0, p[1] + 1.0]).collect();
        SimSetup {
            config: FleetConfig {
                n_vehicles: 3,
                dt: 0.5,
                n_max: 20,
                n_transmit: 4,
                gain: 0.1,
                centroid_gain: 0.1,
                offsets,
                max_speed: 2.0,
                max_speed_change: f64::INFINITY,
                reference: ReferenceVelocity::Zero,
                bounds: Bounds {
                    disturbance: 0.1,
                    range_bearing: RangeBearingNoise::symmetric(0.01, 30f64.to_radians()),
                    gps_radius: 0.1,
                    relative_radius: 0.1,
                },
                variant,
                precision: message::Precision::F64,
                initial_guess: guess,
                initial_radius: vec![10.0; 3],
            },
            truth,
            sensors: Sensors {
                gps: Vec::new(),
                usbl: false,
                camera: true,
                relative_position: true,
            },
            seed,
            faults: FaultInjection::default(),
            shadows: Vec::new(),
        }
    }
}

/// Counters of one simulated run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SimCounters {
    /// Messages that failed to decode at a receiver.
    pub rejected_messages: usize,
    /// Messages delivered.
    pub delivered_messages: usize,
}

/// A fleet of simulated vehicles, each running a [`Node`].
pub struct SimFleet {
    setup: SimSetup,
    nodes: Vec<Node>,
    shadows: Vec<Vec<Node>>,
    truth: Vec<[f64; 2]>,
    rng: StdRng,
    k: u64,
    counters: SimCounters,
}

/// Draws uniformly from `[lo, hi]` (returns `lo` for a degenerate interval).
fn uniform(rng: &mut StdRng, lo: f64, hi: f64) -> f64 {
    if hi > lo {
        rng.random_range(lo..=hi)
    } else {
        lo
    }
}

/// A range–bearing measurement of `p` with noise drawn within `noise`.
pub fn measure_range_bearing(
    p: [f64; 2],
    noise: &RangeBearingNoise,
    rng: &mut StdRng,
) -> RangeBearing {
    let vr = uniform(rng, noise.range.0, noise.range.1);
    let vb = uniform(rng, noise.bearing.0, noise.bearing.1);
    RangeBearing {
        range: p[0].hypot(p[1]) + vr,
        bearing: p[1].atan2(p[0]) + vb,
    }
}

/// A position measurement `p + v` with `‖v‖₂ ≤ radius`, drawn uniformly in the disc.
pub fn measure_position(p: [f64; 2], radius: f64, rng: &mut StdRng) -> [f64; 2] {
    if radius <= 0.0 {
        return p;
    }
    let r = radius * uniform(rng, 0.0, 1.0).sqrt();
    let t = uniform(rng, 0.0, std::f64::consts::TAU);
    [p[0] + r * t.cos(), p[1] + r * t.sin()]
}

impl SimFleet {
    /// Builds the nodes and the truth.
    ///
    /// # Errors
    /// An invalid configuration.
    pub fn new(setup: SimSetup) -> Result<SimFleet> {
        let fleet = |variant: Variant| {
            let config = FleetConfig {
                variant,
                ..setup.config.clone()
            };
            (0..config.n_vehicles)
                .map(|i| Node::new(i, config.clone()))
                .collect::<Result<Vec<_>>>()
        };
        let nodes = fleet(setup.config.variant)?;
        let shadows = setup
            .shadows
            .iter()
            .map(|&v| fleet(v))
            .collect::<Result<Vec<_>>>()?;
        Ok(SimFleet {
            shadows,
            truth: setup.truth.clone(),
            rng: StdRng::seed_from_u64(setup.seed),
            nodes,
            setup,
            k: 0,
            counters: SimCounters::default(),
        })
    }

    /// The nodes.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }
    /// The nodes of shadow fleet `f` (in the order of [`SimSetup::shadows`]).
    pub fn shadow(&self, f: usize) -> Option<&[Node]> {
        self.shadows.get(f).map(Vec::as_slice)
    }
    /// True positions.
    pub fn truth(&self) -> &[[f64; 2]] {
        &self.truth
    }
    /// Last completed slot.
    pub fn slot(&self) -> u64 {
        self.k
    }
    /// Message counters.
    pub fn counters(&self) -> SimCounters {
        self.counters
    }

    /// Advances the truth by one slot and runs every node on it.
    ///
    /// # Errors
    /// A node error (contract violation or failed set algebra).
    pub fn step(&mut self) -> Result<()> {
        let cfg = &self.setup.config;
        let n = cfg.n_vehicles;
        let dt = cfg.dt;
        let w = cfg.bounds.disturbance;
        // Truth moves with each vehicle's own input of the previous slot.
        for i in 0..n {
            let u = self.nodes[i].inputs()[i];
            for a in 0..2 {
                let wa = uniform(&mut self.rng, -w, w);
                self.truth[i][a] += dt * u[a] + wa;
            }
        }
        let k = self.k + 1;
        let s = broadcaster(k, n);
        let bounds = cfg.bounds;
        let sensors = self.setup.sensors.clone();
        let bad_range = self.setup.faults.bad_range_at.contains(&k);
        let corrupt = self.setup.faults.corrupt_message_at.contains(&k);
        let mut inputs: Vec<SlotInput> = Vec::with_capacity(n);
        for i in 0..n {
            let mut measurements = Vec::new();
            if i != s && sensors.usbl {
                let rel = [
                    self.truth[i][0] - self.truth[s][0],
                    self.truth[i][1] - self.truth[s][1],
                ];
                let mut y = measure_range_bearing(rel, &bounds.range_bearing, &mut self.rng);
                if bad_range {
                    y.range += 50.0 * bounds.range_bearing.range.1.abs() + 1.0;
                }
                measurements.push(Measurement::RangeBearingTo { other: s, y });
            }
            if i != s && sensors.relative_position {
                let rel = [
                    self.truth[i][0] - self.truth[s][0],
                    self.truth[i][1] - self.truth[s][1],
                ];
                let y = measure_position(rel, bounds.relative_radius, &mut self.rng);
                measurements.push(Measurement::RelativePosition { other: s, y });
            }
            if sensors.camera {
                let mut y =
                    measure_range_bearing(self.truth[i], &bounds.range_bearing, &mut self.rng);
                if bad_range {
                    y.range += 50.0 * bounds.range_bearing.range.1.abs() + 1.0;
                }
                measurements.push(Measurement::RangeBearingOwn { y });
            }
            if sensors.gps.contains(&i) {
                let y = measure_position(self.truth[i], bounds.gps_radius, &mut self.rng);
                measurements.push(Measurement::Position { y });
            }
            inputs.push(SlotInput {
                k,
                received: None,
                measurements,
                applied_inputs: None,
            });
        }
        let applied: Vec<[f64; 2]> = (0..n).map(|i| self.nodes[i].inputs()[i]).collect();
        let variant = cfg.variant;
        let mut counters = self.counters;
        run_slot(
            &mut self.nodes,
            inputs.clone(),
            None,
            corrupt,
            &mut counters,
            variant,
        )?;
        for (shadow, &v) in self.shadows.iter_mut().zip(&self.setup.shadows) {
            let mut ignored = SimCounters::default();
            run_slot(
                shadow,
                inputs.clone(),
                Some(&applied),
                corrupt,
                &mut ignored,
                v,
            )?;
        }
        self.counters = counters;
        self.k = k;
        Ok(())
    }

    /// Whether the true fleet state is in every node's set, and each vehicle's
    /// true position in its own projected set (certified `Outside` counts as a
    /// failure; a boundary case `Undecided` does not).
    ///
    /// # Errors
    /// A failed containment query.
    pub fn all_contain_truth(&self) -> Result<bool> {
        let x: Vec<f64> = self.truth.iter().flatten().copied().collect();
        for (i, node) in self
            .nodes
            .iter()
            .enumerate()
            .chain(self.shadows.iter().flat_map(|f| f.iter().enumerate()))
        {
            if node.fleet_set().contains_point(&x)? == Containment::Outside {
                return Ok(false);
            }
            if node.position_set(i)?.contains_point(&self.truth[i])? == Containment::Outside {
                return Ok(false);
            }
        }
        Ok(true)
    }
}

/// One TDMA slot of one fleet: the broadcaster steps first, and its message
/// (possibly corrupted in transit) reaches the others in the same slot.
fn run_slot(
    nodes: &mut [Node],
    mut inputs: Vec<SlotInput>,
    applied: Option<&[[f64; 2]]>,
    corrupt: bool,
    counters: &mut SimCounters,
    variant: Variant,
) -> Result<()> {
    let n = nodes.len();
    let Some(k) = inputs.first().map(|i| i.k) else {
        return Ok(());
    };
    let s = broadcaster(k, n);
    for input in inputs.iter_mut() {
        input.applied_inputs = applied.map(<[_]>::to_vec);
    }
    let out = nodes[s].step(std::mem::take(&mut inputs[s]))?;
    let received = out.broadcast.and_then(|mut bytes| {
        if corrupt {
            bytes.truncate(bytes.len() / 2);
        }
        message::decode(&bytes).ok()
    });
    for (i, mut input) in inputs.into_iter().enumerate() {
        if i == s {
            continue;
        }
        if received.is_some() {
            counters.delivered_messages += 1;
        } else if variant.cooperative() {
            counters.rejected_messages += 1;
        }
        input.received = received.clone();
        nodes[i].step(input)?;
    }
    Ok(())
}
