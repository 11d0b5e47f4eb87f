//! The truth's vehicle models: the Medusa AUV or the drone of `vehicles`,
//! built from the scenario file, and their tracking error against the
//! observer's single-integrator model.

use coopnav_sim::{BoxedVehicle, NoiseMode};
use vehicles::{Drone, Medusa, MedusaState};

use super::record::TrackingSummary;
use crate::config::{ScenarioConfig, VehicleSection};
use crate::error::{Result, ScenarioError};

/// The vehicles of `cfg` at their initial positions, each Medusa trimmed
/// and aligned with its first input, each drone's disturbance drawn as
/// `noise_mode` says.
pub(super) fn build_vehicles(
    cfg: &ScenarioConfig,
    first_inputs: &[[f64; 2]],
    noise_mode: NoiseMode,
) -> Result<Vec<BoxedVehicle>> {
    cfg.initial
        .positions
        .iter()
        .zip(first_inputs)
        .enumerate()
        .map(|(i, (&p, &u0))| -> Result<BoxedVehicle> {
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
                VehicleSection::Drone { disturbance } => Box::new(
                    Drone::new(p, disturbance)
                        .map_err(err)?
                        .with_disturbance_pattern(noise_mode.disturbance_pattern(i)),
                ),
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
