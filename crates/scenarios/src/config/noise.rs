//! The optional `[noise]` section: how the measurement noise and the
//! disturbance are drawn inside their bounds ([`NoiseMode`]). A campaign
//! sweeps it; a scenario file carries it, so that the file a campaign
//! writes for a failing run reproduces that run on its own.
//!
//! The concept has one type in the library, [`coopnav_sim::NoiseMode`]
//! (vehicles 0-based), which resolves to one [`vehicles::DisturbancePattern`]
//! per draw. This file's form differs on purpose: scenario and campaign
//! files number vehicles from 1, as every other section does. So this type
//! is the file's form only, checked here ([`NoiseMode::validate`],
//! [`NoiseMode::supported`]) and turned into the library's by one
//! conversion, [`NoiseMode::sim_mode`].
//!
//! ```toml
//! [noise]
//! mode = "push"        # "uniform" (the default), "extremes" or "push"
//! vehicle = 2          # push only: the pushed vehicle (1-based)
//! signs = [1, -1]      # push only: the corner it is pushed to
//! ```

use serde::{Deserialize, Serialize};

use crate::error::{Result, ScenarioError};

/// How the measurement noise and the disturbance are drawn inside their
/// bounds, as a scenario or campaign file writes it (vehicles 1-based).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum NoiseMode {
    /// Uniform inside the bounds (the default, and the paper's runs).
    #[default]
    Uniform,
    /// At the extremes: the corners of the noise and disturbance boxes.
    Extremes,
    /// Sign patterns: the disturbance of `vehicle` (1-based) always at the
    /// corner with signs `signs`, pushing it one way.
    Push {
        /// The pushed vehicle (1-based).
        vehicle: usize,
        /// Signs of the x and y disturbance (`1` or `-1`).
        signs: [i8; 2],
    },
}

impl NoiseMode {
    /// Whether this is [`NoiseMode::Uniform`] (omitted when a file is
    /// written back).
    pub fn is_uniform(&self) -> bool {
        *self == NoiseMode::Uniform
    }

    /// Checks a push's vehicle (1-based, at most `n_vehicles`) and signs
    /// (`1` or `-1`); errors name the field (`noise.vehicle`, `noise.signs`).
    ///
    /// # Errors
    /// [`ScenarioError::Config`] for the first invalid field.
    pub fn validate(self, n_vehicles: usize) -> Result<()> {
        let NoiseMode::Push { vehicle, signs } = self else {
            return Ok(());
        };
        if vehicle == 0 || vehicle > n_vehicles {
            return Err(ScenarioError::config(
                "noise.vehicle",
                format!("vehicle numbers are 1-based, 1..={n_vehicles}; got {vehicle}"),
            ));
        }
        if signs.iter().any(|s| s.abs() != 1) {
            return Err(ScenarioError::config(
                "noise.signs",
                format!("must be 1 or -1, got {signs:?}"),
            ));
        }
        Ok(())
    }

    /// A short label (`uniform`, `extremes`, `push2(+,-)`).
    pub fn label(self) -> String {
        match self {
            NoiseMode::Uniform => "uniform".into(),
            NoiseMode::Extremes => "extremes".into(),
            NoiseMode::Push { vehicle, signs } => {
                let s = |v: i8| if v < 0 { '-' } else { '+' };
                format!("push{vehicle}({},{})", s(signs[0]), s(signs[1]))
            }
        }
    }

    /// `Ok` if `run::run` can draw this mode for a fleet of `n_vehicles`,
    /// else why it is skipped.
    ///
    /// # Errors
    /// The reason, for a [`NoiseMode::Push`] of a vehicle the fleet does
    /// not have, or with a sign other than `±1`.
    pub fn supported(self, n_vehicles: usize) -> std::result::Result<(), String> {
        match self {
            NoiseMode::Uniform | NoiseMode::Extremes => Ok(()),
            NoiseMode::Push { vehicle, signs } => {
                if vehicle == 0 || vehicle > n_vehicles {
                    Err(format!(
                        "noise mode `{}` skipped: the fleet has vehicles 1–{n_vehicles}",
                        self.label()
                    ))
                } else if signs.iter().any(|s| s.abs() != 1) {
                    Err(format!(
                        "noise mode `{}` skipped: signs must be 1 or -1, got {signs:?}",
                        self.label()
                    ))
                } else {
                    Ok(())
                }
            }
        }
    }

    /// The library's noise mode ([`coopnav_sim::NoiseMode`], vehicles
    /// 0-based): the one conversion from the file's form. Measurement noise
    /// at its extremes or pushed, and the drones' disturbance at the corners
    /// of its box or at one fixed corner. The Medusa's disturbance is its own
    /// tracking error and is not drawn: under `push` only the measurements
    /// of the pushed AUV are pushed. A push of vehicle 0 (invalid in the
    /// file, see [`NoiseMode::validate`]) saturates to vehicle 0 of the
    /// library rather than wrapping.
    pub fn sim_mode(self) -> coopnav_sim::NoiseMode {
        match self {
            NoiseMode::Uniform => coopnav_sim::NoiseMode::Uniform,
            NoiseMode::Extremes => coopnav_sim::NoiseMode::Extremes,
            NoiseMode::Push { vehicle, signs } => coopnav_sim::NoiseMode::Push {
                vehicle: vehicle.saturating_sub(1),
                signs,
            },
        }
    }
}
