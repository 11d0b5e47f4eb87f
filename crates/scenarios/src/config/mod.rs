//! Scenario configuration files (TOML): one file per experiment, with seeds.
//!
//! A scenario file fixes everything a run needs: the paper's parameters
//! ([`FleetSection`], [`BoundsSection`]), the choices the paper leaves open
//! (initial sets and true positions in [`InitialSection`], the leader's
//! trajectory in [`ReferenceSection`], the run length, the drones' GPS bound
//! `bounds.relative_radius`), the vehicle model ([`VehicleSection`]) and how
//! areas and figures are computed ([`AreaSection`], [`FigureSection`]),
//! and, optionally, the radio or acoustic link between the vehicles
//! ([`LinkSection`]: perfect by default) and how noise and disturbances are
//! drawn inside their bounds (`[noise]`, a [`NoiseMode`]: uniform by
//! default).
//! The two experiments of the paper ship as [`AUV_TOML`] and [`DRONE_TOML`]
//! (`crates/scenarios/configs/`); copy one and edit it to run a variant
//! without recompiling.
//!
//! Vehicle numbers in the file are **1-based**, as in the paper (vehicle 1
//! has the GPS); angles are in **degrees**.
//!
//! `[fleet]` writes [`coopnav::FleetConfig`]'s own fields under their own
//! names, with coopnav's types for the precision and the optional
//! `[fleet.reduction]` and `[fleet.polygon]`; [`ScenarioConfig::fleet_config`]
//! is the one conversion, and says what the file writes elsewhere and
//! differently on purpose (degrees, the observer list, the initial sets).
//!
//! Every section denies unknown fields, so a typo is an error naming the
//! key. [`ScenarioConfig::validate`] then checks the values and names the
//! offending field by its dotted path (`fleet.n_max`,
//! `fleet.reduction.working_order`, `initial.radius`, …): the fleet once,
//! by [`coopnav::FleetConfig::validate`] on the converted configuration,
//! and the rest (what coopnav cannot know) itself.
//!
//! ```
//! let cfg = scenarios::config::ScenarioConfig::from_toml_str(
//!     scenarios::config::DRONE_TOML, "drone.toml").unwrap();
//! assert_eq!(cfg.fleet.n_vehicles, 3);
//! assert_eq!(cfg.fleet.n_max, 20);
//! let bad = cfg.clone().with_n_max(0).validate().unwrap_err();
//! assert!(bad.to_string().contains("fleet.n_max"));
//! ```
//!
//! One job per file: `sections` (the sections of a file), `link` (the
//! `[link]` section), `noise` (the `[noise]` section), `validate` ([`ScenarioConfig::validate`]), `fleet`
//! (the coopnav configuration of a file, and coopnav errors named by their
//! TOML key), `source` (built-in files and paths).

mod fleet;
mod link;
mod noise;
mod sections;
mod source;
mod validate;

use std::path::Path;

use ccg_core::measure::RangeBearingNoise;
use coopnav::Variant;
use serde::{Deserialize, Serialize};

use crate::error::{Result, ScenarioError};

pub use fleet::map_node_error;
pub use link::{BurstSection, LinkMode, LinkSection};
pub use noise::NoiseMode;
pub use sections::{
    AreaSection, BoundsSection, FigureSection, FleetSection, InitialSection, Kind, Launch,
    ReferenceSection, SensorSection, VehicleSection,
};
pub use source::{AUV_TOML, DRONE_TOML, Source};

/// One experiment: everything a run needs, loaded from a TOML file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioConfig {
    /// Which experiment this is.
    pub kind: Kind,
    /// Human-readable title.
    pub name: String,
    /// Seed of the disturbance and noise generators.
    pub seed: u64,
    /// Run length in slots (`t = steps · Δt`).
    pub steps: u64,
    /// Run length of `--quick` runs.
    pub quick_steps: u64,
    /// Observers to run; the **first drives the vehicles**, the others are
    /// shadow fleets on the same trajectory.
    pub variants: Vec<Variant>,
    /// Fleet and observer parameters.
    pub fleet: FleetSection,
    /// The leader's trajectory (feed-forward velocity).
    pub reference: ReferenceSection,
    /// Noise and disturbance bounds.
    pub bounds: BoundsSection,
    /// Initial truth and sets.
    pub initial: InitialSection,
    /// Sensors.
    pub sensors: SensorSection,
    /// The vehicle model.
    pub vehicles: VehicleSection,
    /// Area computation.
    pub area: AreaSection,
    /// The set figure.
    pub figure: FigureSection,
    /// The link between the vehicles (optional; default perfect).
    #[serde(default, skip_serializing_if = "LinkSection::is_default")]
    pub link: LinkSection,
    /// How noise and disturbances are drawn inside their bounds (optional;
    /// default uniform). A campaign's failing runs are written with theirs.
    #[serde(
        rename = "noise",
        default,
        skip_serializing_if = "NoiseMode::is_uniform"
    )]
    pub noise_mode: NoiseMode,
}

/// A configuration that passed [`ScenarioConfig::validate`] and, since it
/// borrows it, has not changed since: what [`crate::run::run_valid`] takes,
/// so a command that validates once does not validate again.
#[derive(Debug, Clone, Copy)]
pub struct Valid<'a>(&'a ScenarioConfig);

impl std::ops::Deref for Valid<'_> {
    type Target = ScenarioConfig;
    fn deref(&self) -> &ScenarioConfig {
        self.0
    }
}

impl ScenarioConfig {
    /// Parses a TOML document (`origin` names it in error messages)
    /// **without validating it**.
    ///
    /// # Errors
    /// [`ScenarioError::Parse`] for invalid TOML, unknown fields or wrong
    /// types (the message names the key and line).
    pub fn parse_toml_str(text: &str, origin: impl AsRef<Path>) -> Result<ScenarioConfig> {
        toml::from_str(text).map_err(|e| ScenarioError::Parse {
            path: origin.as_ref().to_path_buf(),
            message: e.to_string(),
        })
    }

    /// Parses a TOML document (`origin` names it in error messages) and
    /// validates it.
    ///
    /// # Errors
    /// As [`ScenarioConfig::parse_toml_str`];
    /// [`ScenarioError::InvalidField`] (naming the file and the field) from
    /// [`ScenarioConfig::validate`].
    pub fn from_toml_str(text: &str, origin: impl AsRef<Path>) -> Result<ScenarioConfig> {
        let cfg = Self::parse_toml_str(text, origin.as_ref())?;
        cfg.validate()
            .map_err(|e| e.in_file(origin.as_ref().to_path_buf()))?;
        Ok(cfg)
    }

    /// Reads, parses and validates a file.
    ///
    /// # Errors
    /// [`ScenarioError::Io`] if it cannot be read, then as
    /// [`ScenarioConfig::from_toml_str`].
    pub fn from_file(path: &Path) -> Result<ScenarioConfig> {
        Source::File(path.to_path_buf()).load()
    }

    /// The built-in configuration of the paper's experiment `kind`.
    ///
    /// # Errors
    /// Only if the embedded file is broken (a bug, caught by the tests).
    pub fn builtin(kind: Kind) -> Result<ScenarioConfig> {
        Source::Builtin(kind).load()
    }

    /// This configuration, validated: [`ScenarioConfig::validate`] once.
    ///
    /// # Errors
    /// As [`ScenarioConfig::validate`].
    pub fn validated(&self) -> Result<Valid<'_>> {
        self.validate()?;
        Ok(Valid(self))
    }

    /// The configuration as TOML text (what a run actually used).
    ///
    /// # Errors
    /// [`ScenarioError::Config`] if serialization fails (e.g. a NaN).
    pub fn to_toml_string(&self) -> Result<String> {
        toml::to_string_pretty(self)
            .map_err(|e| ScenarioError::config("(whole file)", e.to_string()))
    }

    /// This configuration with `n_max` replaced (handy in tests and docs).
    pub fn with_n_max(mut self, n_max: usize) -> Self {
        self.fleet.n_max = n_max;
        self
    }

    /// The range–bearing noise bounds.
    pub fn noise(&self) -> RangeBearingNoise {
        RangeBearingNoise::symmetric(
            self.bounds.range_noise,
            self.bounds.bearing_noise_deg.to_radians(),
        )
    }

    /// The observers of this file, the driving one first.
    pub fn variant_list(&self) -> Vec<Variant> {
        self.variants.clone()
    }

    /// The disturbance bound the observer assumes, `w_max` `[m]`.
    pub fn w_max(&self) -> f64 {
        self.bounds.disturbance
    }
}
