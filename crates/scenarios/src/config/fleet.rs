//! The one conversion of a scenario file into coopnav's [`FleetConfig`],
//! and coopnav's validation errors named by the TOML key that sets the field.
//!
//! `[fleet]` writes [`FleetConfig`]'s own fields under their own names and
//! types (`precision` is coopnav's [`Precision`](ccg_reduce::message::Precision),
//! `[fleet.reduction]` its [`Reduction`](coopnav::Reduction),
//! `[fleet.polygon]` its [`PolygonBudget`](coopnav::PolygonBudget)), so a
//! field path of coopnav's validation (`reduction.working_order`) is the key
//! below `fleet.` (`fleet.reduction.working_order`). The file writes the
//! rest differently on purpose, and [`ScenarioConfig::fleet_config`] says
//! how: the observer comes from `variants`, the reference trajectory from
//! `[reference]` (degrees), the bounds from `[bounds]` (a symmetric range and
//! a bearing in degrees), the initial sets from `[initial]` (with the true
//! positions beside them), the synchronization mode from `[link]`.

use coopnav::{Bounds, DEFAULT_RATE_LIMIT, FleetConfig, NodeError, Variant};

use super::{FleetSection, ScenarioConfig};
use crate::error::{Result, ScenarioError};

/// The TOML key that sets the [`FleetConfig`] field at `path` (a field path
/// as [`NodeError::Config`] names it: serde keys joined by `.`).
///
/// The top-level fields that [`ScenarioConfig::fleet_config`] takes from
/// other sections name the key they come from; every other path is a key of
/// `[fleet]`.
fn toml_key(path: &str) -> String {
    let top = path.split('.').next().unwrap_or(path);
    let elsewhere = match top {
        "variant" => "variants",
        "reference" => "reference",
        // `[bounds]` writes `disturbance`, `gps_radius` and
        // `relative_radius` under coopnav's names; the range–bearing noise
        // as `range_noise` and `bearing_noise_deg`.
        "bounds" if path == "bounds.range_bearing" => {
            "bounds.range_noise, bounds.bearing_noise_deg"
        }
        "bounds" => path,
        "initial_guess" => "initial.guess",
        "initial_radius" => "initial.radius",
        "sync" => "link.mode",
        _ => return format!("fleet.{path}"),
    };
    elsewhere.to_string()
}

/// Maps a coopnav error to a [`ScenarioError::Config`] naming the TOML key.
pub fn map_node_error(e: NodeError) -> ScenarioError {
    match e {
        NodeError::Config { field, reason } => ScenarioError::config(toml_key(field), reason),
        other => ScenarioError::config("fleet", other.to_string()),
    }
}

impl ScenarioConfig {
    /// The coopnav configuration of the observer `variant`: the one
    /// conversion of a file.
    ///
    /// The keys of `[fleet]` are [`FleetConfig`]'s fields (destructured
    /// here, so a new key must be placed), `fleet.real_time` then applies
    /// [`FleetConfig::real_time`] (validation rejects it beside an explicit
    /// `[fleet.reduction]` or `[fleet.polygon]`). What the file writes
    /// elsewhere, and differently on purpose:
    ///
    /// | `FleetConfig` | file | conversion |
    /// |---|---|---|
    /// | `variant` | `variants` | the argument (one fleet per observer) |
    /// | `reference` | `[reference]` | degrees → radians |
    /// | `bounds` | `[bounds]` | `range_noise`, `bearing_noise_deg` → a symmetric [`RangeBearingNoise`](ccg_core::measure::RangeBearingNoise) in radians |
    /// | `initial_guess`, `initial_radius` | `initial.guess`, `initial.radius` | none |
    ///
    /// The synchronization mode, fleet id and recovery are
    /// [`FleetConfig::default`]'s (see [`ScenarioConfig::run_fleet_config`]
    /// for the mode of `[link]`).
    ///
    /// # Errors
    /// None today; reserved for fields that need conversion.
    pub fn fleet_config(&self, variant: Variant) -> Result<FleetConfig> {
        let FleetSection {
            n_vehicles,
            dt,
            n_max,
            n_transmit,
            gain,
            centroid_gain,
            ref offsets,
            max_speed,
            max_speed_change,
            precision,
            reduction,
            polygon,
            real_time,
        } = self.fleet;
        let fc = FleetConfig {
            n_vehicles,
            dt,
            n_max,
            n_transmit,
            gain,
            centroid_gain,
            offsets: offsets.clone(),
            max_speed,
            max_speed_change,
            precision,
            reduction,
            polygon,
            variant,
            reference: self.reference.velocity(),
            bounds: Bounds {
                disturbance: self.bounds.disturbance,
                range_bearing: self.noise(),
                gps_radius: self.bounds.gps_radius,
                relative_radius: self.bounds.relative_radius,
            },
            initial_guess: self.initial.guess.clone(),
            initial_radius: self.initial.radius.clone(),
            ..FleetConfig::default()
        };
        Ok(if real_time { fc.real_time() } else { fc })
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
