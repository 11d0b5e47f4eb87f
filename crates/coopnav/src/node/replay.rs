//! The loss-tolerant mode inside a slot ([`crate::SyncMode::LossTolerant`]):
//! confirmed inputs go into the input book, the logged slots are re-run
//! from the checkpoint once their inputs are confirmed, the prediction uses
//! the limiter's input intervals, and each slot is logged for the next
//! replay (the bookkeeping itself is `crate::tolerant`).

use ccg_core::Ccg;
use ccg_core::faer::Mat;

use super::faults::Update;
use super::sets::shown_non_empty;
use super::{FaultSource, Node, NodeEvent};
use crate::error::Result;
use crate::frame::{Frame, SyncData};
use crate::tolerant::{InputBook, InputBox, ReplayLog, SlotRecord, predict_with_intervals};

/// The state of the loss-tolerant mode.
#[derive(Debug, Clone)]
pub(super) struct Tolerant {
    pub(super) book: InputBook,
    pub(super) log: ReplayLog,
    pub(super) history: usize,
}

/// What the loss-tolerant prediction of a slot leaves for the rest of it.
pub(super) struct SlotReplay {
    /// The set before this slot's replay and prediction.
    provisional: Ccg,
    /// Whether logged slots were re-run (the set is the replayed one).
    replayed: bool,
    /// The input intervals of the prediction, logged with the slot.
    pub(super) intervals: Vec<InputBox>,
}

impl Node {
    /// Step 1 in the loss-tolerant mode: the inputs confirmed by the
    /// caller (`applied`) and by the slot's frame go into the book, the
    /// logged slots are replayed where inputs were confirmed, and the set
    /// is predicted with the input intervals of slot `k − 1`.
    ///
    /// Returns `None` in the paper mode (nothing done).
    pub(super) fn predict_tolerant(
        &mut self,
        k: u64,
        s: usize,
        applied: Option<&[[f64; 2]]>,
        frame: Option<&Frame>,
        events: &mut Vec<NodeEvent>,
    ) -> Result<Option<SlotReplay>> {
        let n = self.config.n_vehicles;
        let dt = self.config.dt;
        let w = self.config.bounds.disturbance;
        let Some(t) = &mut self.tolerant else {
            return Ok(None);
        };
        if let Some(u) = applied {
            for (j, uj) in u.iter().enumerate() {
                t.book.confirm(j, k - 1, *uj);
            }
        }
        if let Some(Frame {
            sync: SyncData::State {
                inputs, history, ..
            },
            ..
        }) = frame
        {
            let h = history.len() as u64;
            for (idx, u) in history.iter().enumerate() {
                if let Some(t_slot) = (k + idx as u64).checked_sub(h) {
                    t.book.confirm(s, t_slot, *u);
                }
            }
            t.book.confirm(s, k, inputs[s]);
        }
        // Inputs before `k − h` can never be confirmed by a later frame.
        let final_before = k.saturating_sub(t.history as u64);
        let provisional = self.set.clone();
        let merge = self.config.coupling_window().is_some();
        let replayed = t.log.replay(&t.book, n, final_before, dt, w, merge)?;
        let mut replayed_any = false;
        if let Some((set, stats)) = replayed {
            if let Some(set) = set {
                self.set = set;
                replayed_any = true;
            }
            events.push(NodeEvent::Replayed {
                slots: stats.slots,
                checkpoint: stats.base_k,
            });
        }
        t.book.prune_before(t.log.base_k.min(final_before));
        let intervals: Vec<_> = (0..n).map(|j| t.book.interval(j, k - 1)).collect();
        self.set = predict_with_intervals(&self.set, &intervals, dt, w, merge)?;
        Ok(Some(SlotReplay {
            provisional,
            replayed: replayed_any,
            intervals,
        }))
    }

    /// A replay is checked by the slot's emptiness test: if the updates
    /// fail on the replayed set, the predicted set itself is tested, and a
    /// replay that cannot be shown non-empty is undone.
    pub(super) fn check_replay(
        &mut self,
        k: u64,
        replay: &SlotReplay,
        updates: &[Update],
        events: &mut Vec<NodeEvent>,
    ) -> Result<()> {
        if !replay.replayed || updates.is_empty() {
            return Ok(());
        }
        let dt = self.config.dt;
        let w = self.config.bounds.disturbance;
        let merge = self.config.coupling_window().is_some();
        let mut all = self.set.clone();
        for (r, y, _) in updates {
            all = all.intersect_mapped(r.as_ref(), y)?;
        }
        if !shown_non_empty(&all)
            && !shown_non_empty(&self.set)
            && let Some(t) = &mut self.tolerant
        {
            self.faults.replay += 1;
            events.push(NodeEvent::Fault {
                k,
                source: FaultSource::Replay,
                certified: false,
            });
            // The provisional set becomes the checkpoint: the logged
            // updates are suspect, and nothing is re-run from them again.
            t.log = ReplayLog::new(k - 1, replay.provisional.clone());
            self.set =
                predict_with_intervals(&replay.provisional, &replay.intervals, dt, w, merge)?;
        }
        Ok(())
    }

    /// Logs slot `k` for the next replay: its input intervals and accepted
    /// updates, or, if the set was reduced or re-acquired (not a replay of
    /// the log's operations), a new checkpoint.
    pub(super) fn record_slot(
        &mut self,
        k: u64,
        intervals: Vec<InputBox>,
        accepted: Vec<(Mat<f64>, Ccg)>,
        checkpoint: bool,
    ) {
        let Some(t) = &mut self.tolerant else { return };
        if checkpoint {
            t.log = ReplayLog::new(k, self.set.clone());
        } else {
            t.log.slots.push_back(SlotRecord {
                k,
                intervals,
                updates: accepted,
            });
        }
    }
}
