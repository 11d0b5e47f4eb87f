//! # coopnav-zenoh: the fleet over Zenoh, one process per vehicle
//!
//! Drives [`coopnav::Node`] over [Zenoh](https://zenoh.io) (issue 11). A run
//! is N + 1 operating-system processes on loopback:
//!
//! * a **world** ([`world`]) that owns the truth: single-integrator vehicles,
//!   the sensors and the link model of [`coopnav::sim`], with the same
//!   generators and order of draws, so that a lock-step run gives bit for bit
//!   the in-process harness's results;
//! * one **vehicle** process per vehicle ([`vehicle`]), each running one node
//!   and knowing only its configuration, its measurements and the frames that
//!   reached it.
//!
//! The vehicle takes its slots from a [`SlotSource`] (here the world's
//! messages) and sends its frame and report to a [`SlotSink`]. Key
//! expressions are per fleet and vehicle ([`keys`]); frames travel vehicle →
//! world → receivers, the world applying the link model (see [`world`] for
//! why). Zenoh is set up for machines like ours ([`transport`]): peer mode,
//! explicit TCP endpoints on 127.0.0.1, multicast and gossip scouting off.
//!
//! Zenoh stays out of the dependency graph of `ccg-core`, `ccg-reduce` and
//! `coopnav`: only this crate depends on it.

pub mod error;
pub mod keys;
pub mod launch;
pub mod options;
pub mod procstat;
pub mod transport;
pub mod vehicle;
pub mod wire;
pub mod world;

pub use error::{Error, Result};
pub use options::{Args, RunOptions, Scenario};
pub use vehicle::{SlotSink, SlotSource, ZenohVehicleLink, drive, run_vehicle, step_node};
pub use wire::{SlotTick, ToVehicle, ToWorld, VehicleReport};
pub use world::{Summary, World, WorldOptions};
