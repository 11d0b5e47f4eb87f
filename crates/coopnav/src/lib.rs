//! # coopnav: synchronized distributed set-based observer and formation control
//!
//! Each vehicle runs a [`Node`]: a set-valued observer of the whole fleet state
//! `x_k = (p^1_k, …, p^N_k) ∈ ℝ^{2N}` under the single-integrator model
//! [RS, eqs. (12)–(15)]
//!
//! ```math
//! x_{k+1} = x_k + \Delta t\, u_k + w_k, \qquad \|w^i_k\|_\infty \le \bar w,
//! ```
//!
//! updated with TDMA broadcasts of compact polygons, range–bearing
//! measurements, GPS and relative positions (Algorithms 1 and 2 of \[RS\]), and
//! the formation controller of eq. (29) computed from the synchronized point
//! estimate `x̂_k`, identical on every node.
//!
//! Nodes are sans-IO state machines: [`Node::step`] takes a slot's
//! measurements and received message and returns the broadcast and inputs.
//! A real-time transport calls [`Node::respond`] (everything the slot's
//! output needs) and then [`Node::settle`] (the order reduction, which only
//! the next slot needs) once the output is sent.
//! [`sim`] drives a fleet of single integrators through them (tests,
//! benchmarks); the `scenarios` crate drives them with vehicle models.
//!
//! ```
//! use coopnav::sim::{SimFleet, SimSetup};
//! let setup = SimSetup::auv_paper(coopnav::Variant::Ccg, 7);
//! let mut fleet = SimFleet::new(setup).unwrap();
//! for _ in 0..3 {
//!     fleet.step().unwrap();
//! }
//! assert!(fleet.all_contain_truth().unwrap());
//! ```
//!
//! Layering: depends on `ccg-core` and `ccg-reduce`; never touches a clock, a
//! socket or the file system.

pub mod auth;
mod config;
mod directions;
mod error;
mod formation;
pub mod frame;
mod node;
pub mod sim;
mod tdma;
mod tolerant;

#[cfg(feature = "serde")]
pub use config::precision_name;
pub use config::{
    Bounds, DEFAULT_RATE_LIMIT, FleetConfig, PolygonBudget, Recovery, Reduction, ReferenceVelocity,
    SyncMode, UnknownVariant, Variant,
};
pub use directions::fleet_directions;
pub use error::{NodeError, Result};
pub use formation::formation_inputs;
pub use node::{
    DesyncCause, FaultCounts, FaultSource, JoinPrior, Measurement, Node, NodeEvent, SlotInput,
    SlotOutput, broadcast_bytes, relative_selector, selector,
};
pub use tdma::broadcaster;

/// The code examples of the repository's README, compiled and run as doctests.
#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
