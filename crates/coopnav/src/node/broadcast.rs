//! The broadcaster's step (step 2 of a slot): the own set as a polygon,
//! encoded in a frame with the synchronization data, and the size of such
//! a frame ([`broadcast_bytes`]).

use ccg_reduce::message;
use ccg_reduce::planar::{PolygonOptions, enclosing_polygon_with};

use super::sets::hull_polygon;
use super::{Node, NodeEvent};
use crate::config::FleetConfig;
use crate::error::Result;
use crate::formation::formation_inputs;
use crate::frame::{self, ControlGrid, Frame, SyncData};

/// What the broadcaster's step leaves for the rest of the slot.
pub(super) struct Sent {
    /// The encoded frame (`None`: nothing could be sent).
    pub(super) bytes: Option<Vec<u8>>,
    /// Loss-tolerant mode: the inputs `u_k` of the controller state the
    /// frame carries (every receiver adopts them).
    pub(super) inputs: Option<Vec<[f64; 2]>>,
}

impl Node {
    /// Step 2, when this node is the slot's broadcaster: the polygon
    /// `ord_red(C^i X, n_transmit)` with `2 n_transmit − 2` sides is
    /// encoded, and `p̂^i` becomes the centre of the *decoded* polygon,
    /// exactly what the receivers get. A failed polygon falls back to the
    /// certified interval hull; with no bounded polygon nothing is sent.
    ///
    pub(super) fn broadcast(
        &mut self,
        k: u64,
        u_prev: &[[f64; 2]],
        events: &mut Vec<NodeEvent>,
    ) -> Result<Sent> {
        let s = self.id;
        let own = self.set.project(&[2 * s, 2 * s + 1])?;
        let mut popts = PolygonOptions::default();
        popts.initial_directions = self.config.polygon.initial_directions;
        popts.max_directions = self.config.polygon.max_directions;
        popts.refine_tolerance = self.config.polygon.refine_tolerance;
        let polygon = match enclosing_polygon_with(&own, self.config.broadcast_sides(), &popts) {
            Ok(p) => Some(p),
            Err(e) => {
                events.push(NodeEvent::Fallback {
                    k,
                    operation: "broadcast polygon",
                    reason: e.to_string(),
                });
                hull_polygon(&own)
            }
        };
        let Some(polygon) = polygon else {
            events.push(NodeEvent::Fallback {
                k,
                operation: "broadcast",
                reason: "no bounded polygon of the own set: nothing was sent".into(),
            });
            return Ok(Sent {
                bytes: None,
                inputs: None,
            });
        };
        let bytes = message::encode(&polygon, self.config.precision);
        // Use exactly what the receivers will decode.
        let sent = message::decode(&bytes).map_err(ccg_reduce::ReduceError::from)?;
        self.x_hat[s] = sent.center();
        let mut next_inputs = None;
        let sync = match &self.tolerant {
            None => SyncData::Digest(frame::state_digest(&self.x_hat, u_prev)),
            Some(t) => {
                // The state as the frame carries it, before it is used: the
                // positions against the polygon's centre, which every
                // receiver holds from the same frame.
                let grid = ControlGrid::of(&self.config);
                grid.round_positions(&mut self.x_hat, Some(sent.center()));
                let mut u = formation_inputs(&self.config, k, &self.x_hat, u_prev);
                grid.round_inputs(&mut u);
                // The own applied inputs at k − h … k − 1, newest back to
                // the first gap (there is none after a join).
                let mut history: Vec<[f64; 2]> = (k.saturating_sub(t.history as u64)..k)
                    .rev()
                    .map_while(|slot| t.book.get(self.id, slot))
                    // Only values a frame carries exactly: a receiver
                    // takes them as exact (a joiner's prior input,
                    // say, need not be one).
                    .take_while(|u| u.iter().all(|&v| grid.carries_input(v)))
                    .collect();
                history.reverse();
                let sync = SyncData::State {
                    authoritative: self.authoritative,
                    x_hat: self.x_hat.clone(),
                    inputs: u.clone(),
                    history,
                };
                next_inputs = Some(u);
                // Every receiver of this frame adopts this state.
                if self.authoritative && !self.in_sync {
                    events.push(NodeEvent::Resynchronized { k });
                    self.in_sync = true;
                }
                sync
            }
        };
        let bytes = frame::encode(&self.auth, &self.config, self.id, k, &bytes, &sync);
        // Send only what decodes, as the receivers will decode it, to this
        // node's own state and polygon bit for bit.
        let meant = Frame {
            sender: self.id,
            k,
            polygon: sent,
            sync,
        };
        if let Err(reason) = frame::check_own(&self.auth, &self.config, &bytes, &meant) {
            events.push(NodeEvent::FrameWithheld { k, reason });
            return Ok(Sent {
                bytes: None,
                inputs: next_inputs,
            });
        }
        events.push(NodeEvent::Broadcast { bytes: bytes.len() });
        Ok(Sent {
            bytes: Some(bytes),
            inputs: next_inputs,
        })
    }
}

/// Bytes of one broadcast frame for a configuration (header, polygon
/// message, synchronization data and tag): the largest, with the longest
/// history ([`frame::max_frame_bytes`]).
pub fn broadcast_bytes(config: &FleetConfig) -> usize {
    frame::max_frame_bytes(config)
}
