//! # coopnav-sim: the simulated world of a coopnav fleet
//!
//! A [`World`] owns everything about a simulated run that is not a node: the
//! truth (one [`vehicles::Vehicle`] per vehicle; by default the observer's
//! own model, the [`vehicles::Drone`] single integrator
//! `p ← p + Δt u + w`, `‖w‖_∞ ≤ w̄` [RS, eqs. (12)–(13)]), the seeded
//! generators and the order in which they are drawn, the measurements, every
//! receiver's link verdict ([`Delivery`]), the inputs a vehicle holds while
//! its node is down, restarts, the late-frame rule and the counters of
//! delivery and synchronization. It knows nothing of how frames travel or
//! where nodes run.
//!
//! A *driver* runs the nodes and carries their frames. [`SimFleet`] is the
//! in-memory driver (tests, benchmarks, the `scenarios` experiments): the
//! world plus one [`coopnav::Node`] per vehicle and observer, in-memory
//! delivery, and worker threads for the node steps. A multi-process driver
//! (a world process that only sends verdicts, vehicles that receive each
//! other's frames directly) uses the same [`World`] unchanged.
//!
//! # The contract of one slot `k`
//! 1. **Between slots** the driver reports what it saw of its nodes:
//!    [`World::node_down`] for a node it lost, [`World::node_up`] for one
//!    that came back (the world draws its join prior). Restarts planned in
//!    [`SimSetup::restarts`] need no report: [`World::begin_slot`] applies
//!    them.
//! 2. **[`World::begin_slot`]** returns a [`SlotStart`], drawing in this
//!    fixed order: planned restarts (the join prior of each node coming up,
//!    from the link generator); the truth (every vehicle applies the input
//!    its own node of the *driving* observer reported in slot `k − 1`, or
//!    holds its last applied input while that node is down or has just
//!    joined; truth generator); the measurements of every vehicle (noise
//!    generator, [`draw_measurements`]); every receiver's verdict on the
//!    broadcaster's frame, in receiver order and also for receivers that
//!    are down (link generator, [`Link::draw`]).
//! 3. **The driver steps its nodes.** For each observer, the broadcaster
//!    `s = mod(k − 1, N)` first, with [`SlotStart::input`]; its frame passes
//!    [`SlotStart::in_transit`] (injected corruption). Then every other live
//!    node, with [`SlotStart::input`] and, in its `received`, first the
//!    driving observer's frames that arrived late from slot `k − 1`, then
//!    what [`Delivery::apply`] of [`SlotStart::delivery`] makes of the
//!    frame. The late-frame rule: a frame drawn [`Delivery::Late`] reaches
//!    its receiver of the driving observer one slot late (where it is
//!    rejected as stale) and is lost to the shadow observers.
//! 4. **[`World::end_slot`]** takes one [`NodeSlotReport`] per stepped node
//!    and counts deliveries, losses, rejections and synchronization
//!    ([`SimCounters`]); the driving observer's reported inputs drive the
//!    truth of slot `k + 1`.
//!
//! Randomness comes from three generators seeded from [`SimSetup::seed`]:
//! truth (`seed`), noise (`seed ^` [`NOISE_SALT`]) and links
//! (`seed ^` [`LINK_SALT`]), so that a lossy run sees the same disturbance and
//! noise draws as its lossless twin. Two drivers that follow the contract
//! give bit for bit the same run.
//!
//! Shadow observers ([`SimSetup::shadows`], other variants) see the same
//! truth, measurements and verdicts, and are told the driving observer's
//! applied inputs.
//!
//! # What this crate does not know
//! The set algebra beyond what a node reports, plots, files, and any
//! transport: frames are bytes a driver carries.
//!
//! # Files
//! `setup` (what a run needs), `sensors` (noise modes and the measurement
//! model), `link` (loss, corruption, late delivery and applying a verdict),
//! `restart` (nodes that go down and come back or join late), `world` (the
//! slot in phases), `report` (what a slot reports), `jobs` (node steps on
//! worker threads) and `fleet` (the in-memory driver [`SimFleet`]). The
//! counters and the errors are here.

mod fleet;
mod jobs;
mod link;
mod report;
mod restart;
mod sensors;
mod setup;
mod world;

use rand::{Rng, RngExt};
use thiserror::Error;

use coopnav::NodeError;

pub use fleet::SimFleet;
pub use jobs::par_for_each;
pub use link::{Arrival, Delivery, GilbertElliott, Link, Loss};
pub use report::{NodeSlotReport, SlotReport};
pub use restart::Restart;
pub use sensors::{
    FaultInjection, MeasurementModel, NoiseMode, Sensors, draw_measurements, measure_position,
    measure_range_bearing,
};
pub use setup::SimSetup;
pub use vehicles::{DisturbancePattern, Drone, Vehicle, VehicleError};
pub use world::{SlotStart, World};

/// A vehicle model behind a box, for a truth of mixed or run-time chosen
/// models (the `scenarios` experiments).
pub type BoxedVehicle = Box<dyn Vehicle + Send>;

/// Salt of the noise generator's seed.
pub const NOISE_SALT: u64 = 0x5DEE_CE66_D1CE_4E5B;
/// Salt of the link generator's seed.
pub const LINK_SALT: u64 = 0x9E37_79B9_7F4A_7C15;

/// Counters of one simulated run (driving observer, over all receivers).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SimCounters {
    /// Frames a receiver rejected (corrupted, late, …).
    pub rejected_messages: usize,
    /// Frames delivered intact and on time.
    pub delivered_messages: usize,
    /// Frames lost by the link (or never sent: the broadcaster was down).
    pub lost_messages: usize,
    /// Slots where two live nodes that both claimed to be synchronized held
    /// different controller states (must stay 0).
    pub unreported_desync: usize,
    /// Slots where every live node of the driving observer held the same state.
    pub synchronized_slots: usize,
}

/// Errors of the simulated world and its drivers.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SimError {
    /// A node failed (contract violation or set algebra with no fallback).
    #[error("node {vehicle} of observer {observer} in slot {k}: {source}")]
    Node {
        /// The observer (0 = driving).
        observer: usize,
        /// The node's vehicle (0-based).
        vehicle: usize,
        /// The slot.
        k: u64,
        /// What failed.
        source: NodeError,
    },
    /// A vehicle model failed.
    #[error("vehicle {vehicle} in slot {k}: {source}")]
    Vehicle {
        /// The vehicle (0-based).
        vehicle: usize,
        /// The slot.
        k: u64,
        /// What failed.
        source: VehicleError,
    },
    /// The setup is inconsistent.
    #[error("invalid setup: {0}")]
    Setup(String),
    /// A driver called the world out of turn (a report for a slot that
    /// was not begun, a vehicle that does not exist, …).
    #[error("out of turn: {0}")]
    Protocol(String),
}

impl From<NodeError> for SimError {
    fn from(source: NodeError) -> Self {
        SimError::Node {
            observer: 0,
            vehicle: 0,
            k: 0,
            source,
        }
    }
}

/// Draws uniformly from `[lo, hi]` (returns `lo` for a degenerate interval).
fn uniform(rng: &mut (impl Rng + ?Sized), lo: f64, hi: f64) -> f64 {
    if hi > lo {
        rng.random_range(lo..=hi)
    } else {
        lo
    }
}

/// The code examples of the repository's README, compiled and run as doctests.
#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
