//! The receiver's side of a slot: the frames that arrived are decoded and
//! checked ([`crate::frame`]), and the slot's frame, if any, gives the
//! message update and the synchronization check (step 3).

use super::faults::Update;
use super::sets::selector;
use super::{DesyncCause, FaultSource, Node, NodeEvent, SlotInput};
use crate::error::Result;
use crate::frame::{self, Frame, RejectReason, SyncData};

impl Node {
    /// Decodes what arrived; returns the slot's frame if one passed every check.
    pub(super) fn accept_frame(
        &self,
        input: &SlotInput,
        s: usize,
        events: &mut Vec<NodeEvent>,
    ) -> Option<Frame> {
        let k = input.k;
        let mut accepted: Option<Frame> = None;
        for bytes in &input.received {
            let verdict = if s == self.id {
                Err(RejectReason::WrongSender {
                    expected: s,
                    got: bytes.get(3).map_or(usize::MAX, |b| usize::from(*b)),
                })
            } else {
                frame::decode(&self.auth, &self.config, k, bytes)
            };
            match verdict {
                Ok(f) if accepted.is_none() => accepted = Some(f),
                Ok(_) => events.push(NodeEvent::FrameRejected {
                    k,
                    reason: RejectReason::Malformed("a second frame of the same slot".into()),
                }),
                Err(reason) => events.push(NodeEvent::FrameRejected { k, reason }),
            }
        }
        accepted
    }

    /// Step 3, when the slot's frame `f` from broadcaster `s` arrived
    /// (cooperative variants): the update `X ← X ∩_{C^s} X^recv`,
    /// `p̂^s = centre(X^recv)`, and the frame's synchronization data. The
    /// paper mode compares the digest; the loss-tolerant mode adopts an
    /// authoritative sender's controller state.
    ///
    /// Returns the update and, if a state was adopted, its inputs `u_k`.
    pub(super) fn receive(
        &mut self,
        k: u64,
        s: usize,
        f: &Frame,
        u_prev: &[[f64; 2]],
        events: &mut Vec<NodeEvent>,
    ) -> Result<(Update, Option<Vec<[f64; 2]>>)> {
        let n = self.config.n_vehicles;
        let update = (selector(s, n), f.polygon.to_ccg()?, FaultSource::Message);
        self.x_hat[s] = f.polygon.center();
        let mut adopted = None;
        match &f.sync {
            SyncData::Digest(d) => {
                if *d != frame::state_digest(&self.x_hat, u_prev) {
                    if self.in_sync {
                        events.push(NodeEvent::Desynchronized {
                            k,
                            cause: DesyncCause::DigestMismatch,
                        });
                    }
                    self.in_sync = false;
                }
            }
            SyncData::State {
                authoritative,
                x_hat,
                inputs,
                ..
            } => {
                // A joiner's state is not adopted until it is authoritative.
                if *authoritative {
                    self.x_hat = x_hat.clone();
                    adopted = Some(inputs.clone());
                    if !self.in_sync {
                        events.push(NodeEvent::Resynchronized { k });
                    }
                    self.in_sync = true;
                    self.authoritative = true;
                }
            }
        }
        Ok((update, adopted))
    }
}
