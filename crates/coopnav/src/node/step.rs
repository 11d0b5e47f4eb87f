//! One slot: [`Node::step`] checks its input, runs the steps in the order
//! of the type docs of [`Node`] (predict, broadcast or receive, measure,
//! control in [`Node::respond`]; reduce in [`Node::settle`]) and leaves the
//! node unchanged if one of them fails.

use ccg_core::Ccg;
use ccg_core::measure::{position_set, range_bearing_set};
use ccg_reduce::coupling;
use ccg_reduce::nd::reduce_outer;

use super::faults::Update;
use super::sets::{hull_box, relative_selector, selector, shown_non_empty, vehicles_of};
use super::{DesyncCause, FaultSource, Measurement, Node, NodeEvent, SlotInput, SlotOutput};
use crate::directions::window_directions;
use crate::error::{NodeError, Result};
use crate::formation::formation_inputs;
use crate::tdma::broadcaster;

impl Node {
    /// Runs slot `k` (see the type docs for the order of steps): [`Node::respond`]
    /// then [`Node::settle`], with the events of both.
    ///
    /// # Errors
    /// [`NodeError::SlotOutOfOrder`], [`NodeError::Input`] for measurements
    /// about unknown vehicles or malformed inputs (the node is unchanged), and
    /// [`NodeError::Core`]/[`NodeError::Reduce`] if the set algebra fails with
    /// no sound fallback (the node is then unchanged as well).
    pub fn step(&mut self, input: SlotInput) -> Result<SlotOutput> {
        let mut out = self.respond(input)?;
        out.events.extend(self.settle());
        Ok(out)
    }

    /// Runs what slot `k` must answer: steps 1–4 and 6 (predict, broadcast or
    /// receive, measure, control). The reduction (step 5) is left for
    /// [`Node::settle`]; a reduction still pending from the last slot is run
    /// first, and its events lead this slot's.
    ///
    /// The output is the same bit for bit as [`Node::step`]'s: nothing it
    /// holds depends on step 5 (see the type docs).
    ///
    /// # Errors
    /// As [`Node::step`]; the node is unchanged on an error, except that a
    /// pending reduction of the last slot has been run.
    pub fn respond(&mut self, input: SlotInput) -> Result<SlotOutput> {
        self.validate_input(&input)?;
        let earlier = self.settle();
        let backup = self.clone();
        match self.step_inner(input) {
            Ok(mut out) => {
                if !earlier.is_empty() {
                    out.events.splice(0..0, earlier);
                }
                Ok(out)
            }
            Err(e) => {
                *self = backup;
                Err(e)
            }
        }
    }

    /// Runs the part of the last slot that [`Node::respond`] left: step 5,
    /// `X ← ord_red(X, n_max)` once `order(X) ≥ 2 n_max`, and in the
    /// loss-tolerant mode the slot's record in the replay log. Returns the
    /// events of the reduction ([`NodeEvent::Reduced`], or a
    /// [`NodeEvent::Fallback`] if it failed and the certified interval hull
    /// was taken). Does nothing if nothing is pending.
    ///
    /// A transport calls it after publishing the slot's output, in the time
    /// left before the next slot; the next `respond` calls it otherwise.
    ///
    /// # Soundness
    /// Every reduction is an outer bound of the set it reduces
    /// ([`ccg_reduce::nd::reduce_outer`]), and so is its fallback. Before the
    /// call the node's set is the unreduced one, which contains the reduced.
    pub fn settle(&mut self) -> Vec<NodeEvent> {
        let Some(pending) = self.pending.take() else {
            return Vec::new();
        };
        let mut events = Vec::new();
        let reduced = self.reduce(pending.k, &mut events);
        if let Some((intervals, accepted)) = pending.record {
            self.record_slot(
                pending.k,
                intervals,
                accepted,
                reduced || pending.reacquired,
            );
        }
        events
    }

    fn validate_input(&self, input: &SlotInput) -> Result<()> {
        if input.k != self.k + 1 {
            return Err(NodeError::SlotOutOfOrder {
                expected: self.k + 1,
                got: input.k,
            });
        }
        if let Some(u) = &input.applied_inputs
            && (u.len() != self.config.n_vehicles || u.iter().flatten().any(|v| !v.is_finite()))
        {
            return Err(NodeError::Input(format!(
                "applied inputs need {} finite entries",
                self.config.n_vehicles
            )));
        }
        for m in &input.measurements {
            let values = match m {
                Measurement::RangeBearingTo { y, .. } | Measurement::RangeBearingOwn { y } => {
                    [y.range, y.bearing]
                }
                Measurement::Position { y } | Measurement::RelativePosition { y, .. } => *y,
            };
            if values.iter().any(|v| !v.is_finite()) {
                return Err(NodeError::Input(
                    "a measurement with NaN or an infinity".into(),
                ));
            }
            match m {
                Measurement::RangeBearingTo { other, .. }
                | Measurement::RelativePosition { other, .. } => {
                    self.check_vehicle(*other)?;
                    if *other == self.id {
                        return Err(NodeError::Input("a relative measurement to oneself".into()));
                    }
                }
                Measurement::RangeBearingOwn { .. } | Measurement::Position { .. } => {}
            }
        }
        Ok(())
    }

    fn step_inner(&mut self, input: SlotInput) -> Result<SlotOutput> {
        let n = self.config.n_vehicles;
        let k = input.k;
        let dt = self.config.dt;
        let cooperative = self.config.variant.cooperative();
        let mut events = Vec::new();
        let s = broadcaster(k, n);

        let frame = if cooperative {
            self.accept_frame(&input, s, &mut events)
        } else {
            None
        };
        if cooperative && s != self.id && frame.is_none() {
            events.push(NodeEvent::MessageMissing { k, from: s });
        }
        let u_prev = input
            .applied_inputs
            .clone()
            .unwrap_or_else(|| self.inputs.clone());

        // 1. Predict: X ← X ⊕ W + Δt u_{k−1} (loss-tolerant: input intervals).
        let replay = if self.tolerant.is_some() {
            self.predict_tolerant(
                k,
                s,
                input.applied_inputs.as_deref(),
                frame.as_ref(),
                &mut events,
            )?
        } else {
            self.predict(&u_prev)?;
            None
        };
        for (p, u) in self.x_hat.iter_mut().zip(&u_prev) {
            p[0] += dt * u[0];
            p[1] += dt * u[1];
        }

        // 2./3. Broadcast or receive.
        let mut broadcast = None;
        let mut updates: Vec<Update> = Vec::new();
        let mut next_inputs: Option<Vec<[f64; 2]>> = None;
        // Whether `next_inputs` is a received frame's state.
        let mut adopted = false;
        if cooperative && s == self.id {
            let sent = self.broadcast(k, &u_prev, &mut events)?;
            broadcast = sent.bytes;
            next_inputs = sent.inputs;
        } else if let Some(f) = &frame {
            let (update, state) = self.receive(k, s, f, &u_prev, &mut events)?;
            updates.push(update);
            adopted = state.is_some();
            next_inputs = state;
        } else if cooperative && self.in_sync {
            events.push(NodeEvent::Desynchronized {
                k,
                cause: DesyncCause::MissedFrame,
            });
            self.in_sync = false;
        }
        // A joiner that heard no authoritative frame for a full round takes
        // authority itself (so that a fleet of joiners still synchronizes).
        if !self.authoritative && k >= self.joined_at + n as u64 {
            self.authoritative = true;
        }

        // 4. Local measurements (relative ones only in the cooperative variants).
        updates.extend(self.measurement_updates(&input.measurements, &mut events));

        if let Some(replay) = &replay {
            self.check_replay(k, replay, &updates, &mut events)?;
        }
        let involved: Vec<Vec<usize>> = updates.iter().map(|(r, _, _)| vehicles_of(r)).collect();
        let accepted = self.apply_updates(updates, &mut events)?;
        let reacquired = self.track_faults(k, &involved, &mut events)?;

        // 5. Reduce: left for `settle` (nothing below reads the set).
        self.pending = Some(super::Pending {
            k,
            record: replay.map(|r| (r.intervals, accepted)),
            reacquired,
        });

        // 6. Control.
        let mut inputs = match next_inputs {
            Some(u) => u,
            None => {
                let mut u = formation_inputs(&self.config, k, &self.x_hat, &u_prev);
                if self.tolerant.is_some() {
                    crate::frame::ControlGrid::of(&self.config).round_inputs(&mut u);
                }
                u
            }
        };
        if adopted {
            self.limit_adopted_own_input(k, &mut inputs, &u_prev, &mut events);
        }
        if let Some(t) = &mut self.tolerant {
            t.book.confirm(self.id, k, inputs[self.id]);
        }
        self.inputs = inputs.clone();
        self.k = k;
        Ok(SlotOutput {
            broadcast,
            inputs,
            events,
        })
    }

    /// Step 1 in the paper mode: `X ← X ⊕ W + Δt u_{k−1}` (eq. 5 with
    /// `A = I`, `B = Δt I`).
    fn predict(&mut self, u_prev: &[[f64; 2]]) -> Result<()> {
        let n = self.config.n_vehicles;
        let dt = self.config.dt;
        let w = self.config.bounds.disturbance;
        let shift: Vec<f64> = u_prev.iter().flat_map(|u| [dt * u[0], dt * u[1]]).collect();
        if self.config.coupling_window().is_some() {
            self.set = coupling::minkowski_sum_box_merged(&self.set, &shift, &vec![w; 2 * n])?;
            return Ok(());
        }
        let mut predicted = self.set.translate(&shift)?;
        if w > 0.0 {
            let zeros = vec![0.0; 2 * n];
            predicted = predicted.minkowski_sum(&Ccg::ball_linf(&zeros, w)?)?;
        }
        self.set = predicted;
        Ok(())
    }

    /// Step 4: the update of each measurement of the slot, in order. Relative
    /// measurements are ignored by the non-cooperative variant; data that
    /// cannot form a set is a fault, and its update is skipped.
    fn measurement_updates(
        &mut self,
        measurements: &[Measurement],
        events: &mut Vec<NodeEvent>,
    ) -> Vec<Update> {
        let n = self.config.n_vehicles;
        let family = self.config.variant.family();
        let cooperative = self.config.variant.cooperative();
        let bounds = self.config.bounds;
        let mut updates = Vec::new();
        for m in measurements {
            let (r, set, source) = match *m {
                Measurement::RangeBearingTo { other, y } if cooperative => (
                    relative_selector(self.id, other, n),
                    range_bearing_set(&y, &bounds.range_bearing, family),
                    FaultSource::RangeBearing,
                ),
                Measurement::RangeBearingOwn { y } => (
                    selector(self.id, n),
                    range_bearing_set(&y, &bounds.range_bearing, family),
                    FaultSource::RangeBearing,
                ),
                Measurement::Position { y } => (
                    selector(self.id, n),
                    position_set(&y, bounds.gps_radius, family),
                    FaultSource::Position,
                ),
                Measurement::RelativePosition { other, y } if cooperative => (
                    relative_selector(self.id, other, n),
                    position_set(&y, bounds.relative_radius, family),
                    FaultSource::Position,
                ),
                Measurement::RangeBearingTo { .. } | Measurement::RelativePosition { .. } => {
                    continue;
                }
            };
            if let Some(set) = self.measurement_set(set, source, events) {
                updates.push((r, set, source));
            }
        }
        updates
    }

    /// Step 5: `X ← ord_red(X, n_max)` once `order(X) ≥ 2 n_max`, or with a
    /// coupling window ([`crate::Reduction::window`]) the reduction of the
    /// coupled part once it holds twice the window's budget; a failed
    /// reduction, or one whose result cannot be shown non-empty, falls back
    /// to the certified interval hull, or, failing that, keeps the
    /// unreduced set. Returns whether the set was reduced.
    fn reduce(&mut self, k: u64, events: &mut Vec<NodeEvent>) -> bool {
        let order = self.set.order();
        let target = self.config.reduction_order();
        let result = if let Some(window) = self.config.coupling_window() {
            // The coupling window: reduce once the coupled part holds twice
            // the window's budget, in the window's coordinates only.
            let keep = window_of(self.id, k, self.config.n_vehicles, window);
            if coupling::joint_generators(&self.set) < 2 * target * 2 * keep.len() {
                return false;
            }
            coupling::reduce_coupled(
                &self.set,
                &keep,
                target,
                &self.reduce_options,
                window_directions,
            )
            .map_err(|e| e.to_string())
        } else {
            if order < 2 * target {
                return false;
            }
            reduce_outer(&self.set, target, &self.reduce_options).map_err(|e| e.to_string())
        };
        // A reduced set the emptiness test cannot show non-empty would make
        // every later update of the node fail its guard (the set is sound,
        // but the node would stop learning): seen at N = 16 with a window
        // of 6 (`docs/performance.md`, "A guard found on the way"). It
        // counts as a failed reduction.
        let result = result.and_then(|r| {
            if shown_non_empty(&r) {
                Ok(r)
            } else {
                Err("the reduced set could not be shown non-empty".into())
            }
        });
        let r = match result {
            Ok(r) => Some(r),
            Err(e) => {
                // A cruder sound step: the certified interval hull (a box,
                // no constraint left), or, failing that, the unreduced set.
                events.push(NodeEvent::Fallback {
                    k,
                    operation: "reduction",
                    reason: e,
                });
                hull_box(&self.set)
            }
        };
        if let Some(r) = r {
            events.push(NodeEvent::Reduced {
                from: order,
                to: r.order(),
            });
            self.set = r;
            return true;
        }
        false
    }
}

/// The coupling window of slot `k` for vehicle `own`
/// ([`crate::Reduction::window`]): itself and the broadcasters of slots
/// `k − K + 1, …, k`, in increasing order.
fn window_of(own: usize, k: u64, n_vehicles: usize, window: usize) -> Vec<usize> {
    let mut out = vec![own];
    for back in 0..window as u64 {
        if let Some(slot) = k.checked_sub(back).filter(|&s| s >= 1) {
            out.push(broadcaster(slot, n_vehicles));
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::window_of;

    #[test]
    fn window_of_takes_the_last_broadcasters() {
        // N = 6, slot 8: the broadcasters of slots 8, 7, 6 are 1, 0, 5.
        assert_eq!(window_of(3, 8, 6, 3), vec![0, 1, 3, 5]);
        // Early slots: only those that have broadcast yet.
        assert_eq!(window_of(3, 1, 6, 3), vec![0, 3]);
        // The own vehicle among them is not repeated.
        assert_eq!(window_of(1, 8, 6, 3), vec![0, 1, 5]);
    }
}
