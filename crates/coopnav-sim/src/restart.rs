//! Nodes that go down and come back, or join late: the [`Restart`]s of a
//! setup, and the join prior a restarted node gets ([`Node::join`]).

use super::{Dynamics, SimError, SimFleet, uniform};
use coopnav::FleetConfig;
use coopnav::{JoinPrior, Node};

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

impl<D: Dynamics> SimFleet<D> {
    pub(super) fn restart(&mut self, r: Restart) -> Result<(), SimError<D::Error>> {
        let n = self.setup.config.n_vehicles;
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
        let prior = JoinPrior {
            k: self.k,
            boxes,
            own_input: self.held[r.vehicle],
        };
        for f in 0..self.fleets.len() {
            let variant = if f == 0 {
                self.setup.config.variant
            } else {
                self.setup.shadows[f - 1]
            };
            let config = FleetConfig {
                variant,
                ..self.setup.config.clone()
            };
            let node = Node::join(r.vehicle, config, &self.setup.credentials, &prior).map_err(
                |source| SimError::Node {
                    fleet: f,
                    node: r.vehicle,
                    k: self.k,
                    source,
                },
            )?;
            self.fleets[f][r.vehicle] = Some(node);
        }
        Ok(())
    }
}
