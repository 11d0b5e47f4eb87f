//! The controller state in f32 (what a loss-tolerant frame carries) and
//! the rate limit the node's own vehicle keeps to.

use super::{DesyncCause, Node, NodeEvent};
use crate::frame;

/// `u` moved at most `delta` per axis from `prev` (`prev`, `u` f32-exact):
/// the clamp is rounded to f32 *towards* `prev`, so the result stays an
/// f32 within the limit.
fn limit_change(u: [f64; 2], prev: [f64; 2], delta: f64) -> [f64; 2] {
    let mut out = u;
    for a in 0..2 {
        let (lo, hi) = (prev[a] - delta, prev[a] + delta);
        if u[a] > hi {
            out[a] = f32_towards(hi, prev[a]);
        } else if u[a] < lo {
            out[a] = f32_towards(lo, prev[a]);
        }
    }
    out
}

/// The f32 nearest to `x` on the side of `towards` (or `x` itself when an
/// f32 carries it).
fn f32_towards(x: f64, towards: f64) -> f64 {
    let r = frame::round_f32(x);
    if (r > x && towards < x) || (r < x && towards > x) {
        let f = r as f32;
        let stepped = if towards < x {
            f.next_down()
        } else {
            f.next_up()
        };
        f64::from(stepped)
    } else {
        r
    }
}

/// Rounds every value to f32: the controller state a loss-tolerant frame carries.
pub(super) fn round_all(v: &mut [[f64; 2]]) {
    for p in v {
        p[0] = frame::round_f32(p[0]);
        p[1] = frame::round_f32(p[1]);
    }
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
            let limited = limit_change(inputs[own], u_prev[own], self.config.max_speed_change);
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
