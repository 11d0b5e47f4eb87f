//! The truth's vehicle models: the Medusa AUV or the drone of `vehicles`,
//! plugged into the harness as its [`Dynamics`], and their tracking error
//! against the observer's single-integrator model.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use coopnav_sim::{Dynamics, NoiseMode};
use rand::Rng;
use vehicles::{Drone, Medusa, MedusaState, Vehicle, VehicleError};

use super::record::TrackingSummary;
use crate::config::{ScenarioConfig, VehicleSection};
use crate::error::{Result, ScenarioError};

/// A `vehicles` model as the harness's truth ([`Dynamics`]). It adds the
/// time spent in its steps to a shared clock (nanoseconds), for
/// [`Timing::vehicles`](super::Timing::vehicles).
pub struct VehicleDynamics {
    vehicle: Box<dyn Vehicle + Send>,
    clock: Arc<AtomicU64>,
}

impl VehicleDynamics {
    /// Wraps `vehicle`, timing its steps on `clock` (nanoseconds).
    pub fn new(vehicle: Box<dyn Vehicle + Send>, clock: Arc<AtomicU64>) -> VehicleDynamics {
        VehicleDynamics { vehicle, clock }
    }
}

impl Dynamics for VehicleDynamics {
    type Error = VehicleError;
    fn position(&self) -> [f64; 2] {
        self.vehicle.position()
    }
    fn step(&mut self, u: [f64; 2], dt: f64, rng: &mut dyn Rng) -> Result<(), VehicleError> {
        let t0 = Instant::now();
        let r = self.vehicle.step(u, dt, rng);
        let ns = u64::try_from(t0.elapsed().as_nanos()).unwrap_or(u64::MAX);
        self.clock.fetch_add(ns, Ordering::Relaxed);
        r
    }
}

pub(super) fn build_vehicles(
    cfg: &ScenarioConfig,
    first_inputs: &[[f64; 2]],
    noise_mode: NoiseMode,
) -> Result<Vec<Box<dyn Vehicle + Send>>> {
    cfg.initial
        .positions
        .iter()
        .zip(first_inputs)
        .enumerate()
        .map(|(i, (&p, &u0))| -> Result<Box<dyn Vehicle + Send>> {
            let err = |source| ScenarioError::Vehicle {
                vehicle: i + 1,
                k: 0,
                source,
            };
            Ok(match cfg.vehicles {
                VehicleSection::Medusa { yaw_gain, rk4_step } => {
                    // Trimmed and aligned with the first input: the tracker
                    // then follows the single-integrator model from the start.
                    let tracker = vehicles::VelocityTracker {
                        k_r: yaw_gain,
                        ..Default::default()
                    };
                    let m = Medusa::new(
                        vehicles::MedusaParams::default(),
                        tracker,
                        MedusaState::aligned(p, u0),
                    )
                    .and_then(|m| m.with_rk4_step(rk4_step))
                    .map_err(err)?;
                    Box::new(m)
                }
                VehicleSection::Drone { disturbance } => {
                    use coopnav_sim::DisturbancePattern as Sim;
                    let pattern = match noise_mode.disturbance_pattern(i) {
                        Sim::Uniform => vehicles::DisturbancePattern::Uniform,
                        Sim::Corners => vehicles::DisturbancePattern::Corners,
                        Sim::Fixed(signs) => vehicles::DisturbancePattern::Fixed(signs),
                    };
                    Box::new(
                        Drone::new(p, disturbance)
                            .map_err(err)?
                            .with_disturbance_pattern(pattern),
                    )
                }
            })
        })
        .collect()
}

/// The tracking error of every vehicle against the single-integrator model
/// (eq. 12): `truth[k][i]` for `k = 0..=K`, `inputs[k][i]` for `k < K`.
pub fn tracking(
    truth: &[Vec<[f64; 2]>],
    inputs: &[Vec<[f64; 2]>],
    dt: f64,
) -> Result<Vec<TrackingSummary>> {
    let n = truth.first().map_or(0, Vec::len);
    (0..n)
        .map(|i| {
            let positions: Vec<[f64; 2]> = truth.iter().map(|row| row[i]).collect();
            let applied: Vec<[f64; 2]> = inputs.iter().map(|row| row[i]).collect();
            let stats = vehicles::tracking_error(&positions, &applied, dt).map_err(|source| {
                ScenarioError::Vehicle {
                    vehicle: i + 1,
                    k: inputs.len() as u64,
                    source,
                }
            })?;
            Ok(TrackingSummary {
                max: stats.max,
                mean: stats.mean,
                argmax: stats.argmax,
            })
        })
        .collect()
}
