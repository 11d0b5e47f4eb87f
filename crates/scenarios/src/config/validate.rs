//! [`ScenarioConfig::validate`]: every value checked once, errors naming
//! the field by its TOML path: the fleet by coopnav's own checks of the
//! converted configuration, the rest here.

use std::collections::HashSet;

use super::sections::is_default;
use super::{ReferenceSection, ScenarioConfig, VehicleSection, map_node_error};
use crate::error::{Result, ScenarioError};

impl ScenarioConfig {
    /// Checks every value; errors name the field by its TOML path.
    ///
    /// In order: the top level, `[link]` and `[noise]`, the keys the
    /// conversion reads in the file's own units ([`ScenarioConfig::fleet_config`]),
    /// then the whole fleet by [`coopnav::FleetConfig::validate`] (with the
    /// key that sets each field, see [`crate::config::map_node_error`]), then
    /// what coopnav does not know: the true positions, the sensors, the
    /// vehicle model, areas and figures.
    ///
    /// # Errors
    /// [`ScenarioError::Config`] for the first invalid field.
    pub fn validate(&self) -> Result<()> {
        let n = self.fleet.n_vehicles;
        if self.name.trim().is_empty() {
            return Err(ScenarioError::config("name", "must not be empty"));
        }
        if self.steps == 0 {
            return Err(ScenarioError::config("steps", "must be at least 1"));
        }
        if self.quick_steps == 0 {
            return Err(ScenarioError::config("quick_steps", "must be at least 1"));
        }
        if self.variants.is_empty() {
            return Err(ScenarioError::config(
                "variants",
                "list at least one observer (ccg, cz, noncoop)",
            ));
        }
        let mut seen = HashSet::new();
        for v in &self.variants {
            if !seen.insert(*v) {
                return Err(ScenarioError::config(
                    "variants",
                    format!("{v:?} is listed twice"),
                ));
            }
        }
        self.link.validate()?;
        self.noise_mode.validate(n)?;
        self.validate_file_units()?;
        if self.fleet.real_time
            && (!is_default(&self.fleet.reduction) || !is_default(&self.fleet.polygon))
        {
            return Err(ScenarioError::config(
                "fleet.real_time",
                "sets fleet.reduction and fleet.polygon itself: give either real_time or those sections",
            ));
        }
        // Everything coopnav checks (the fleet size, gains and stability,
        // the lengths of the per-vehicle lists, the bounds, …), once, named
        // by the key that sets the field.
        self.run_fleet_config(self.variants[0])?
            .validate()
            .map_err(map_node_error)?;
        // What coopnav cannot know: the true positions and the file's
        // conventions.
        if self.fleet.offsets[0] != [0.0, 0.0] {
            return Err(ScenarioError::config(
                "fleet.offsets",
                "the first entry is d_11 = p^1 − p^1 and must be [0.0, 0.0]",
            ));
        }
        let len = self.initial.positions.len();
        if len != n {
            return Err(ScenarioError::config(
                "initial.positions",
                format!("needs {n} entries (fleet.n_vehicles), got {len}"),
            ));
        }
        if self
            .initial
            .positions
            .iter()
            .flatten()
            .any(|v| !v.is_finite())
        {
            return Err(ScenarioError::config(
                "initial.positions",
                "contains NaN or an infinity",
            ));
        }
        for (i, ((p, g), r)) in self
            .initial
            .positions
            .iter()
            .zip(&self.initial.guess)
            .zip(&self.initial.radius)
            .enumerate()
        {
            let off = (p[0] - g[0]).abs().max((p[1] - g[1]).abs());
            if off > *r {
                return Err(ScenarioError::config(
                    "initial.positions",
                    format!(
                        "vehicle {} starts {off:.3} m (∞-norm) from its guess, outside its \
                         initial box of half-width {r} (initial.radius): X_0 would not contain the truth",
                        i + 1
                    ),
                ));
            }
        }
        for &g in &self.sensors.gps {
            if g == 0 || g > n {
                return Err(ScenarioError::config(
                    "sensors.gps",
                    format!("vehicle numbers are 1-based, 1..={n}; got {g}"),
                ));
            }
        }
        match &self.vehicles {
            VehicleSection::Medusa { yaw_gain, rk4_step } => {
                finite_pos("vehicles.yaw_gain", *yaw_gain)?;
                finite_pos("vehicles.rk4_step", *rk4_step)?;
                if self.fleet.max_speed.is_finite() && self.fleet.max_speed > 0.0 {
                    let params = vehicles::MedusaParams::default();
                    let tracker = vehicles::VelocityTracker {
                        k_r: *yaw_gain,
                        ..Default::default()
                    };
                    vehicles::check_speed_limit(&params, &tracker, self.fleet.max_speed)
                        .map_err(|e| ScenarioError::config("fleet.max_speed", e.to_string()))?;
                }
            }
            VehicleSection::Drone { disturbance } => {
                finite_non_neg("vehicles.disturbance", *disturbance)?;
            }
        }
        if !(self.area.rel_gap.is_finite() && self.area.rel_gap > 0.0 && self.area.rel_gap < 1.0) {
            return Err(ScenarioError::config(
                "area.rel_gap",
                format!("must be in (0, 1), got {}", self.area.rel_gap),
            ));
        }
        if !(8..=4096).contains(&self.area.max_directions) {
            return Err(ScenarioError::config(
                "area.max_directions",
                format!("must be in 8..=4096, got {}", self.area.max_directions),
            ));
        }
        if self.area.stride == 0 {
            return Err(ScenarioError::config("area.stride", "must be at least 1"));
        }
        if !(8..=4096).contains(&self.figure.polygon_directions) {
            return Err(ScenarioError::config(
                "figure.polygon_directions",
                format!(
                    "must be in 8..=4096, got {}",
                    self.figure.polygon_directions
                ),
            ));
        }
        Ok(())
    }

    /// The sections the conversion to [`coopnav::FleetConfig`] reads in the
    /// file's own units and keys (see `ScenarioConfig::fleet_config`),
    /// checked by those keys: the bearing bound in degrees (below 180°, which
    /// the symmetric noise of coopnav cannot tell from a wrapped angle) and
    /// the reference trajectory.
    fn validate_file_units(&self) -> Result<()> {
        finite_non_neg("bounds.range_noise", self.bounds.range_noise)?;
        if !(self.bounds.bearing_noise_deg.is_finite()
            && (0.0..180.0).contains(&self.bounds.bearing_noise_deg))
        {
            return Err(ScenarioError::config(
                "bounds.bearing_noise_deg",
                format!(
                    "must be in [0, 180) degrees, got {}",
                    self.bounds.bearing_noise_deg
                ),
            ));
        }
        match &self.reference {
            ReferenceSection::Zero => {}
            ReferenceSection::Constant { velocity } => {
                if velocity.iter().any(|v| !v.is_finite()) {
                    return Err(ScenarioError::config(
                        "reference.velocity",
                        "contains NaN or an infinity",
                    ));
                }
            }
            ReferenceSection::Turning {
                speed,
                course_deg,
                turn_rate_deg_s,
            } => {
                finite_non_neg("reference.speed", *speed)?;
                for (f, v) in [
                    ("reference.course_deg", course_deg),
                    ("reference.turn_rate_deg_s", turn_rate_deg_s),
                ] {
                    if !v.is_finite() {
                        return Err(ScenarioError::config(f, "must be finite"));
                    }
                }
            }
        }
        Ok(())
    }
}

pub(super) fn finite_pos(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::config(
            field,
            format!("must be positive and finite, got {v}"),
        ))
    }
}

fn finite_non_neg(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::config(
            field,
            format!("must be non-negative and finite, got {v}"),
        ))
    }
}
