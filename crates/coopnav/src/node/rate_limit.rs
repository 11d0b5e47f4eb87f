//! The controller state as a loss-tolerant frame carries it (f32, or the
//! compact frames' fixed point: [`ControlGrid`]) and the rate limit the
//! node's own vehicle keeps to.

use super::{DesyncCause, Node, NodeEvent};
use crate::frame::ControlGrid;

/// `u` moved at most `delta` per axis from `prev` (`prev`, `u` carried
/// exactly by `grid`): the clamp is rounded *towards* `prev`, so the result
/// is still carried exactly and within the limit.
fn limit_change(grid: ControlGrid, u: [f64; 2], prev: [f64; 2], delta: f64) -> [f64; 2] {
    let mut out = u;
    for a in 0..2 {
        let (lo, hi) = (prev[a] - delta, prev[a] + delta);
        if u[a] > hi {
            out[a] = grid.input_towards(hi, prev[a]);
        } else if u[a] < lo {
            out[a] = grid.input_towards(lo, prev[a]);
        }
    }
    out
}

impl Node {
    /// Step 6, loss-tolerant mode, for a state adopted from a frame: the
    /// other nodes bound this vehicle's unconfirmed inputs by the rate limit
    /// from its confirmed ones (`crate::tolerant`), so what the vehicle
    /// applies must keep to it. An adopted state's input was limited by its
    /// sender against the sender's view of this vehicle's last input, which
    /// after missed frames need not be the input it applied. A limited input
    /// leaves the node out of step with the sender.
    pub(super) fn limit_adopted_own_input(
        &mut self,
        k: u64,
        inputs: &mut [[f64; 2]],
        u_prev: &[[f64; 2]],
        events: &mut Vec<NodeEvent>,
    ) {
        let Some(t) = &self.tolerant else { return };
        if !self.config.max_speed_change.is_finite() {
            return;
        }
        let own = self.id;
        let jump = (0..2)
            .map(|a| (inputs[own][a] - u_prev[own][a]).abs())
            .fold(0.0_f64, f64::max);
        if jump > t.book.rate() {
            let grid = ControlGrid::of(&self.config);
            let limited =
                limit_change(grid, inputs[own], u_prev[own], self.config.max_speed_change);
            inputs[own] = limited;
            if self.in_sync {
                events.push(NodeEvent::Desynchronized {
                    k,
                    cause: DesyncCause::RateLimited,
                });
            }
            self.in_sync = false;
        }
    }
}
