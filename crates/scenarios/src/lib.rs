//! The paper's experiments: AUV formation and drone fire detection, their runs and summaries
//!
//! Reproduces Sec. 3 of Rego & Silvestre, *Cooperative navigation using
//! constrained convex generators* (\[RS\]):
//!
//! * [`config`]: one TOML file per experiment ([`config::AUV_TOML`],
//!   [`config::DRONE_TOML`]) with every parameter, the choices the paper
//!   leaves open, and the seed;
//! * [`run`](mod@run): the scenario loop — real vehicle models (the Medusa AUV with
//!   its velocity tracker, or drones) driven by the synchronized observers of
//!   `coopnav`, with shadow observers on the same trajectory;
//! * [`loss_study`]: the area-under-loss study (the runs of Figs. 13–14
//!   and their summary section);
//! * [`summary`]: the `summary.md` tables (areas, ratios, containment,
//!   faults, tracking error, message size, wall time), and
//!   [`summary_json`] the same figures as data.
//!
//! This crate is the run library: it knows configurations, runs and their
//! records and the text of their summaries, and deliberately nothing of
//! figures, terminals or command lines, so a transport that drives the same
//! runs (the Zenoh world) links no plotting, font or terminal code. The
//! figures of the paper are `scenarios-plot`; the `scenarios` binary
//! (`reproduce`, `run`, `check`, `print-config`, `campaign`) with its
//! progress bar is `scenarios-cli`.

pub mod config;
pub mod error;
pub mod loss_study;
pub mod run;
pub mod summary;
pub mod summary_json;

pub use config::{Kind, ScenarioConfig};
pub use error::{Result, ScenarioError};
pub use run::{Progress, RunOptions, RunResult, run};
