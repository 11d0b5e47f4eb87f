//! # coopnav-zenoh: the fleet over Zenoh, one process per vehicle
//!
//! Drives [`coopnav::Node`] over [Zenoh](https://zenoh.io). A run
//! is N + 1 operating-system processes on loopback:
//!
//! * a **world** ([`world`]) that owns the truth of `scenarios run`: the
//!   paper's vehicle models (Medusa AUV, drone), sensors, noise and link
//!   model, with the same generators and order of draws as
//!   [`coopnav_sim::SimFleet`], so that a lock-step run gives bit for bit
//!   the in-process run's results;
//! * one **vehicle** process per vehicle ([`vehicle`]), each running one node
//!   per observer of the run (the driving one and the shadow fleets, as in
//!   `scenarios run`) and knowing only its configuration, its measurements
//!   and the frames that reached it.
//!
//! The vehicle takes its slots from a [`SlotSource`] (here the world's
//! messages) and sends its frame and report to a [`SlotSink`]. Key
//! expressions are per fleet and vehicle ([`keys`]); frames travel directly
//! vehicle → vehicle, the world only telling each receiver what the simulated
//! radio did to the slot's frame (see [`vehicle`]). Zenoh is set up for
//! machines like ours ([`transport`]): peer mode, explicit endpoints,
//! multicast and gossip scouting off.
//!
//! # Trust
//! Every link is QUIC with mutual TLS and certificates of the fleet's authority
//! ([`pki`], [`transport`]); Zenoh's access control lets each member
//! publish and subscribe only on the keys of its role ([`acl`]); every
//! frame carries a tag under the fleet key and the mission
//! ([`coopnav::auth`]) and so does every control message, with its
//! sender, recipient and a sequence number ([`control`]); the key and the
//! mission id come from a private file or the environment and the command
//! line ([`secrets`]); a vehicle whose configuration is not the world's is
//! refused. `launch` makes all of it for a local run ([`launch`]).
//!
//! Zenoh stays out of the dependency graph of `ccg-core`, `ccg-reduce` and
//! `coopnav`: only this crate depends on it.

pub mod acl;
pub mod control;
pub mod error;
pub mod exit;
pub mod keys;
pub mod launch;
pub mod options;
pub mod out;
pub mod pki;
pub mod procstat;
pub mod secrets;
pub mod stop;
pub mod tools;
pub mod transport;
pub mod vehicle;
pub mod wire;
pub mod world;

pub use error::{Error, Result};
pub use options::{Args, Resolved, RunOptions};
pub use vehicle::{
    SlotSink, SlotSource, VehicleOptions, ZenohVehicleLink, drive, run_vehicle, step_node,
};
pub use wire::{Delivery, FrameVerdict, SlotMsg, SlotTick, ToVehicle, ToWorld, VehicleReport};
pub use world::{Summary, World, WorldOptions};
