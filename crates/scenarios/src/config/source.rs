//! Where a configuration comes from: the built-in files of the paper's two
//! experiments, or a path.

use std::path::PathBuf;

use super::{Kind, ScenarioConfig};
use crate::error::{Result, ScenarioError};

/// The AUV formation experiment of [RS, Sec. 3.1] (`configs/auv.toml`).
pub const AUV_TOML: &str = include_str!("../../configs/auv.toml");
/// The drone fire-detection experiment of [RS, Sec. 3.2] (`configs/drone.toml`).
pub const DRONE_TOML: &str = include_str!("../../configs/drone.toml");

/// Where a configuration comes from: a built-in experiment or a file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// [`AUV_TOML`] or [`DRONE_TOML`].
    Builtin(Kind),
    /// A TOML file.
    File(PathBuf),
}

impl Source {
    /// `auv` and `drone` name the built-in files, anything else is a path
    /// (what `scenarios run --config` and `check --config` take).
    pub fn parse(spec: &str) -> Source {
        match spec {
            "auv" => Source::Builtin(Kind::Auv),
            "drone" => Source::Builtin(Kind::Drone),
            path => Source::File(PathBuf::from(path)),
        }
    }

    /// The name errors give it: the path, or `<built-in configs/auv.toml>`.
    pub fn path(&self) -> PathBuf {
        match self {
            Source::Builtin(kind) => PathBuf::from(format!("<built-in {}>", builtin_name(*kind))),
            Source::File(path) => path.clone(),
        }
    }

    /// How summaries name it: the path, or `configs/auv.toml (built in)`.
    pub fn describe(&self) -> String {
        match self {
            Source::Builtin(kind) => format!("{} (built in)", builtin_name(*kind)),
            Source::File(path) => path.display().to_string(),
        }
    }

    /// Reads and parses the configuration **without validating it** (a
    /// command may change it first; [`ScenarioConfig::validated`] then
    /// checks it once).
    ///
    /// # Errors
    /// As [`ScenarioConfig::parse_toml_str`], and [`ScenarioError::Io`] if
    /// the file cannot be read.
    pub fn parse_config(&self) -> Result<ScenarioConfig> {
        match self {
            Source::Builtin(Kind::Auv) => ScenarioConfig::parse_toml_str(AUV_TOML, self.path()),
            Source::Builtin(Kind::Drone) => ScenarioConfig::parse_toml_str(DRONE_TOML, self.path()),
            Source::File(path) => {
                let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::io(path, e))?;
                ScenarioConfig::parse_toml_str(&text, path)
            }
        }
    }

    /// Reads, parses and validates the configuration; errors name this
    /// source and the field.
    ///
    /// # Errors
    /// As [`Source::parse_config`] and [`ScenarioConfig::validate`].
    pub fn load(&self) -> Result<ScenarioConfig> {
        let cfg = self.parse_config()?;
        cfg.validate().map_err(|e| e.in_file(self.path()))?;
        Ok(cfg)
    }
}

fn builtin_name(kind: Kind) -> &'static str {
    match kind {
        Kind::Auv => "configs/auv.toml",
        Kind::Drone => "configs/drone.toml",
    }
}
