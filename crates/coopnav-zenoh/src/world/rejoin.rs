//! Vehicles that come back without a plan: a process restarted by hand
//! after a crash, or one started after slot 1. The world learns of it from
//! its hello (a new incarnation of a live vehicle, or a hello of a vehicle
//! that is down) and takes it in at the start of the next slot in which it
//! and every live vehicle hear each other.
//!
//! # The join prior
//! The world plays the vehicle's position fix when it comes back (a GNSS
//! fix at the surface, say): a box of [`REJOIN_OWN_RADIUS`] around its
//! true position, off-centre by up to half of it; every other vehicle is
//! somewhere in the operating area [`REJOIN_AREA`]. The simulated world
//! draws it ([`coopnav_sim::World::node_up`], from the link generator, as
//! for a planned restart), so that a run with a rejoin is the in-process
//! run with the same restart reported as it happened; its own input is the
//! one the vehicle applied in its last slot, the simulated world's rule for
//! every vehicle that is down. Both contain the truth (the world checks the area,
//! and declines the rejoin if some vehicle is outside it, rather than send
//! a prior that is not sound). The vehicle may tighten the prior with its
//! state file before it joins ([`crate::vehicle::VehicleState::refine`]).
//! Only the loss-tolerant mode can take a vehicle in ([`coopnav::Node::join`]);
//! in the paper mode the world declines, and says why.

use super::World;
use crate::error::Result;
use crate::wire::ToVehicle;

/// Half-width of the position fix a vehicle that comes back gets `[m]`.
pub const REJOIN_OWN_RADIUS: f64 = 1.0;
/// The operating area every vehicle is in: centre and half-width `[m]`.
pub const REJOIN_AREA: ([f64; 2], f64) = ([0.0, 0.0], 100.0);

impl World {
    /// An authentic hello of `vehicle`: refused if its configuration is not
    /// the world's; before slot 1 it is up; later, a new process of a live
    /// vehicle (the old one crashed and this one restarted by itself) makes
    /// it lost until it rejoins, and a hello of a vehicle that is down asks
    /// to be taken in ([`World::accept_rejoins`], or a planned restart).
    ///
    /// # Errors
    /// A Zenoh failure.
    pub(super) fn hello(
        &mut self,
        vehicle: usize,
        fingerprints: &[u64],
        incarnation: u32,
        heard: Vec<(usize, u32)>,
    ) -> Result<()> {
        if fingerprints != self.fingerprints {
            return self.refuse(vehicle, fingerprints);
        }
        self.heard[vehicle] = heard.into_iter().collect();
        if self.k == 0 {
            if !self.live[vehicle] && self.incarnation[vehicle] != incarnation {
                self.incarnation[vehicle] = incarnation;
                self.summary.refused.retain(|&v| v != vehicle);
                self.say(&format!("vehicle {vehicle} is up"));
            }
            return Ok(());
        }
        if self.live[vehicle] && incarnation != self.incarnation[vehicle] {
            self.live[vehicle] = false;
            self.summary.lost.push(vehicle);
            self.say(&format!(
                "slot {}: vehicle {vehicle} restarted (a new process): lost until it rejoins",
                self.k
            ));
        }
        if !self.live[vehicle] {
            self.incarnation[vehicle] = incarnation;
            self.rejoin_hello[vehicle] = true;
        }
        Ok(())
    }

    /// `vehicle` said bye before the run ended (it was stopped): lost from
    /// now on, without waiting for its deadline; before slot 1, not up.
    pub(super) fn left(&mut self, vehicle: usize) {
        if self.k == 0 {
            self.incarnation[vehicle] = 0;
            self.say(&format!("vehicle {vehicle} left before slot 1"));
        } else if self.live[vehicle] {
            self.live[vehicle] = false;
            self.summary.lost.push(vehicle);
            self.say(&format!(
                "slot {}: vehicle {vehicle} stopped: lost, it holds its last input",
                self.k
            ));
        }
    }

    /// Takes in, at the start of slot `k`, every vehicle that said hello
    /// while down and is not due for a planned restart, once it and every
    /// live vehicle hear each other.
    ///
    /// # Errors
    /// A Zenoh failure.
    pub(super) fn accept_rejoins(&mut self, k: u64) -> Result<()> {
        for v in 0..self.n() {
            let planned = self
                .opts
                .restarts
                .iter()
                .any(|r| r.vehicle == v && r.up_at.is_some_and(|u| u >= k));
            if self.live[v] || !self.rejoin_hello[v] || planned || k < 2 {
                continue;
            }
            if let Some(reason) = self.cannot_rejoin() {
                self.rejoin_hello[v] = false;
                self.say(&format!("vehicle {v} cannot rejoin: {reason}"));
                self.send(v, &ToVehicle::Declined { reason })?;
                continue;
            }
            let mut mesh: Vec<usize> = (0..self.n()).filter(|&i| self.live[i]).collect();
            mesh.push(v);
            if !mesh.iter().all(|&i| self.hears(i, &mesh)) {
                // Not yet: the links to the new process are still coming up.
                continue;
            }
            let prior = self
                .sim
                .node_up(v, REJOIN_OWN_RADIUS, REJOIN_AREA)
                .map_err(super::slot::sim_error)?;
            self.send(v, &ToVehicle::Rejoin(prior))?;
            self.live[v] = true;
            self.late_since[v] = None;
            self.rejoin_hello[v] = false;
            self.summary.rejoined.push(v);
            self.say(&format!(
                "vehicle {v} rejoins at slot {k} (no plan: a {REJOIN_OWN_RADIUS} m fix and the operating area)"
            ));
        }
        Ok(())
    }

    /// Why no vehicle can be taken in now (`None`: it can).
    fn cannot_rejoin(&self) -> Option<String> {
        if !self.resolved.loss_tolerant() {
            return Some(
                "the run is in the paper mode; joining a running fleet needs the loss-tolerant one \
                 (--loss-tolerant, --loss P > 0, or link.mode = \"tolerant\")"
                    .into(),
            );
        }
        let (c, r) = REJOIN_AREA;
        let outside = self
            .sim
            .truth()
            .into_iter()
            .position(|p| (0..2).any(|a| (p[a] - c[a]).abs() > r));
        outside.map(|j| {
            format!(
                "vehicle {j} is outside the operating area ({}, {}) ± {r} m: no sound prior",
                c[0], c[1]
            )
        })
    }
}
