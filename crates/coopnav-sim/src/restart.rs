//! Nodes that go down and come back, or join late: the [`Restart`]s a setup
//! plans, the same events reported by a driver as they happen
//! ([`World::node_down`], [`World::node_up`]), and the join prior a
//! restarted node gets ([`coopnav::Node::join`]).

use coopnav::JoinPrior;
use vehicles::Vehicle;

use crate::{SimError, World, uniform};

/// A node that is down for a while and then restarts (or joins late).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Restart {
    /// The vehicle (0-based).
    pub vehicle: usize,
    /// First slot the node does not run (`1` for a node that joins late).
    pub down_from: u64,
    /// Slot whose step the restarted node runs first (`None`: never).
    pub up_at: Option<u64>,
    /// Half-width of the prior box around its own vehicle `[m]`.
    pub own_radius: f64,
    /// The operating area: a box `centre ± half_width` the caller knows every
    /// vehicle to be in (the prior for the others).
    pub area: ([f64; 2], f64),
}

impl<V: Vehicle> World<V> {
    /// A driver saw `vehicle`'s node go down (between slots): from the next
    /// slot on the vehicle holds its last applied input until its node is
    /// up again.
    ///
    /// # Errors
    /// A vehicle the fleet does not have.
    pub fn node_down(&mut self, vehicle: usize) -> Result<(), SimError> {
        self.check_vehicle(vehicle)?;
        self.up[vehicle] = false;
        self.reported[vehicle] = None;
        Ok(())
    }

    /// A driver saw `vehicle`'s node come back (between slots, before the
    /// slot it steps first): the world draws its join prior as for a planned
    /// [`Restart`] with the given own radius and operating area (link
    /// generator, two draws), and the node joins with it.
    ///
    /// # Errors
    /// A vehicle the fleet does not have, or a vehicle outside the area.
    pub fn node_up(
        &mut self,
        vehicle: usize,
        own_radius: f64,
        area: ([f64; 2], f64),
    ) -> Result<JoinPrior, SimError> {
        self.check_vehicle(vehicle)?;
        self.join_prior(&Restart {
            vehicle,
            down_from: self.k + 1,
            up_at: Some(self.k + 1),
            own_radius,
            area,
        })
    }

    fn check_vehicle(&self, vehicle: usize) -> Result<(), SimError> {
        if vehicle < self.up.len() {
            Ok(())
        } else {
            Err(SimError::Protocol(format!(
                "vehicle {vehicle} of a fleet of {}",
                self.up.len()
            )))
        }
    }

    /// The join prior of `r.vehicle` after slot `self.k`: its own box of
    /// radius `r.own_radius` around its true position, off-centre by up to
    /// half of it (link generator), the operating area for the others, and
    /// its held input. Marks the node up.
    pub(crate) fn join_prior(&mut self, r: &Restart) -> Result<JoinPrior, SimError> {
        self.check_vehicle(r.vehicle)?;
        let n = self.up.len();
        let truth = self.truth();
        let (area_c, area_r) = r.area;
        for (j, p) in truth.iter().enumerate() {
            if (0..2).any(|a| (p[a] - area_c[a]).abs() > area_r) {
                return Err(SimError::Setup(format!(
                    "vehicle {j} is outside the operating area of the join prior"
                )));
            }
        }
        // The own prior: a box of the stated radius, off-centre by up to half of it.
        let mut centre = truth[r.vehicle];
        for c in &mut centre {
            *c += uniform(&mut self.link_rng, -0.5 * r.own_radius, 0.5 * r.own_radius);
        }
        let boxes = (0..n)
            .map(|j| {
                if j == r.vehicle {
                    (centre, r.own_radius)
                } else {
                    (area_c, area_r)
                }
            })
            .collect();
        self.up[r.vehicle] = true;
        self.reported[r.vehicle] = None;
        Ok(JoinPrior {
            k: self.k,
            boxes,
            own_input: self.held[r.vehicle],
        })
    }
}
