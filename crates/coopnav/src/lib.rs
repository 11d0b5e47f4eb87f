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
//! The crate deliberately knows no clock, thread, random source, socket,
//! file or vehicle model (`cargo xtask tidy` checks its code and manifest):
//! the simulated world that drives a fleet of nodes (truth, seeded
//! measurement noise, links, restarts, worker threads) is the `coopnav-sim`
//! crate; the `scenarios` crate runs the paper's experiments on it.
//!
//! ```
//! use coopnav::{FleetConfig, Node, SlotInput, Variant, auth::Credentials};
//! let config = FleetConfig::auv_paper(Variant::Ccg);
//! let credentials = Credentials::for_simulation(7);
//! let mut node = Node::new(1, config, &credentials).unwrap();
//! // Slot 1: vehicle 0 broadcasts; node 1 measured nothing and heard nothing.
//! let out = node
//!     .step(SlotInput { k: 1, received: Vec::new(), measurements: Vec::new(), applied_inputs: None })
//!     .unwrap();
//! assert!(out.broadcast.is_none());
//! assert_eq!(out.inputs.len(), 4);
//! ```
//!
//! Layering: depends on `ccg-core` and `ccg-reduce` (and `blake3`, `subtle`
//! and `faer`), none of which reads a clock or a random source. The crate
//! never touches a clock, a random source, a socket or the file system and
//! spawns no thread (the n-D reduction of `ccg-reduce` splits its support
//! computations over scoped threads only when [`Reduction::threads`] asks
//! for more than one).

pub mod auth;
mod config;
mod directions;
mod error;
mod formation;
pub mod frame;
mod node;
mod tdma;
mod tolerant;

#[cfg(feature = "serde")]
pub use config::precision_name;
pub use config::{
    Bounds, DEFAULT_RATE_LIMIT, FleetConfig, PolygonBudget, Recovery, Reduction, ReferenceVelocity,
    SyncMode, UnknownVariant, Variant,
};
pub use directions::{fleet_directions, window_directions};
pub use error::{NodeError, Result};
pub use formation::formation_inputs;
pub use node::{
    DesyncCause, FaultCounts, FaultSource, JoinPrior, Measurement, Node, NodeEvent, SlotInput,
    SlotOutput, broadcast_bytes, relative_selector, selector,
};
pub use tdma::broadcaster;
