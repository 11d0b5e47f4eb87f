//! The coopnav configuration of a scenario file ([`FleetConfig`]), and
//! coopnav's errors named by the TOML key that sets the field.

use coopnav::{Bounds, DEFAULT_RATE_LIMIT, FleetConfig, NodeError, Variant};

use super::ScenarioConfig;
use crate::error::{Result, ScenarioError};

/// The key of a scenario file that sets the coopnav field `field` (as
/// [`NodeError::Config`] names it, a [`FleetConfig`] field path).
///
/// The keys of `[fleet]` are [`FleetConfig`]'s own field names, so those map
/// to `fleet.<name>`, and `bounds.disturbance`, `bounds.gps_radius`,
/// `bounds.relative_radius` keep their path; the others come from other
/// sections or from keys that set several fields.
fn toml_path(field: &str) -> String {
    let path = match field {
        "reference" => "reference",
        "initial_guess" => "initial.guess",
        "initial_radius" => "initial.radius",
        "offsets/initial_guess" => "fleet.offsets or initial.guess",
        "bounds.range_bearing" => "bounds.range_noise / bounds.bearing_noise_deg",
        "reduction.working_order"
        | "reduction.template_fraction"
        | "polygon"
        | "polygon.refine_tolerance" => "fleet.real_time",
        "sync.input_history" => "link.mode",
        f if f.starts_with("bounds.") => f,
        f => return format!("fleet.{f}"),
    };
    path.to_string()
}

/// Maps a coopnav error to a [`ScenarioError::Config`] naming the TOML field.
pub fn map_node_error(e: NodeError) -> ScenarioError {
    match e {
        NodeError::Config { field, reason } => ScenarioError::config(toml_path(field), reason),
        other => ScenarioError::config("fleet", other.to_string()),
    }
}

impl ScenarioConfig {
    /// The coopnav configuration of the observer `variant`.
    ///
    /// Every field the file sets, the others (synchronization mode, fleet
    /// id, recovery, reduction and polygon budgets) from
    /// [`FleetConfig::default`], so options coopnav may add later keep their
    /// defaults; `fleet.real_time` then applies [`FleetConfig::real_time`].
    ///
    /// # Errors
    /// None today; reserved for fields that need conversion.
    pub fn fleet_config(&self, variant: Variant) -> Result<FleetConfig> {
        let f = &self.fleet;
        let fc = FleetConfig {
            n_vehicles: f.n_vehicles,
            dt: f.dt,
            n_max: f.n_max,
            n_transmit: f.n_transmit,
            gain: f.gain,
            centroid_gain: f.centroid_gain,
            offsets: f.offsets.clone(),
            max_speed: f.max_speed,
            max_speed_change: f.max_speed_change,
            reference: self.reference.velocity(),
            bounds: Bounds {
                disturbance: self.bounds.disturbance,
                range_bearing: self.noise(),
                gps_radius: self.bounds.gps_radius,
                relative_radius: self.bounds.relative_radius,
            },
            variant,
            precision: f.precision,
            initial_guess: self.initial.guess.clone(),
            initial_radius: self.initial.radius.clone(),
            ..FleetConfig::default()
        };
        Ok(if f.real_time { fc.real_time() } else { fc })
    }

    /// The coopnav configuration of the observer `variant` in the mode of
    /// `[link]`: [`ScenarioConfig::fleet_config`], and in the loss-tolerant
    /// mode [`FleetConfig::loss_tolerant`] with `link.rate_limit` (default
    /// [`DEFAULT_RATE_LIMIT`]) where `fleet.max_speed_change` is infinite.
    ///
    /// # Errors
    /// As [`ScenarioConfig::fleet_config`].
    pub fn run_fleet_config(&self, variant: Variant) -> Result<FleetConfig> {
        let mut fc = self.fleet_config(variant)?;
        if self.link.tolerant() {
            if !fc.max_speed_change.is_finite() {
                fc.max_speed_change = self.link.rate_limit.unwrap_or(DEFAULT_RATE_LIMIT);
            }
            fc = fc.loss_tolerant();
        }
        Ok(fc)
    }
}
