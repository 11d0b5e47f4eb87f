//! The bookkeeping of the loss-tolerant mode ([`crate::SyncMode::LossTolerant`]):
//! what a node knows of every vehicle's applied inputs, the sound input
//! intervals it predicts with, and the checkpoint and log it replays from
//! once inputs are confirmed.
//!
//! # The argument (see also `docs/loss-tolerance.md`)
//! Every vehicle `j` applies `u^j_t = round(limit(ū, u^j_{t−1}))`, where
//! `round` is the rounding to what a frame carries (f32, or the compact
//! frames' input grid: [`crate::frame::ControlGrid`]) and
//! `limit` clamps the change to `‖u − u_{t−1}‖₂ ≤ δ` and then the speed to
//! `‖u‖₂ ≤ v̄` (`formation::limit`). Radial projection onto the speed disc
//! does not increase the distance to a point inside it, so per axis
//! `|u^j_{t,a} − u^j_{t−1,a}| ≤ δ'` and `|u^j_{t,a}| ≤ v̄'`, with `δ'` and `v̄'`
//! covering the rounding ([`InputBook::slack`], plus the compact input step). Hence, if node `i`
//! knows `u^j` exactly at slots `t₀ < t < t₁`,
//!
//! ```math
//! u^j_{t,a} \in [u^j_{t_0,a} - (t-t_0)\delta',\ u^j_{t_0,a} + (t-t_0)\delta']
//!    \cap [u^j_{t_1,a} - (t_1-t)\delta',\ u^j_{t_1,a} + (t_1-t)\delta']
//!    \cap [-\bar v', \bar v'],
//! ```
//!
//! whatever frames `j` received. The prediction
//! `X_t = X_{t−1} ⊕ Δt·(I^1_{t−1} × … × I^N_{t−1}) ⊕ W` (one box, rounded
//! outward, merged with `W`) therefore contains the truth whenever `X_{t−1}`
//! does. The node's own inputs, those given in [`crate::SlotInput`], the
//! initial ones, and those a vehicle's frame reports are exact.
//!
//! Replaying the log from the checkpoint with tighter intervals applies the
//! same operations to the same (accepted) data with smaller input boxes:
//! each step is monotone, so the result is a subset of the provisional set
//! and contains the truth by the same argument.

use std::collections::{BTreeMap, VecDeque};

use ccg_core::Ccg;
use ccg_core::faer::Mat;

use crate::error::Result;

/// Per-axis interval `[lo, hi]` of one vehicle's input at one slot.
pub(crate) type InputBox = [[f64; 2]; 2];

/// What a node knows exactly of every vehicle's applied inputs, by slot.
#[derive(Debug, Clone)]
pub(crate) struct InputBook {
    known: Vec<BTreeMap<u64, [f64; 2]>>,
    /// `δ'`: the rate limit per slot and axis, rounding included.
    rate: f64,
    /// `v̄'`: the speed limit per axis, rounding included.
    speed: f64,
}

impl InputBook {
    /// `grain`: the largest change per axis the rounding of a carried input
    /// makes beyond the f32 rounding ([`crate::frame::ControlGrid::input_grain`]).
    pub(crate) fn new(n: usize, max_speed: f64, max_speed_change: f64, grain: f64) -> InputBook {
        let slack = InputBook::slack(max_speed) + grain;
        InputBook {
            known: vec![BTreeMap::new(); n],
            rate: max_speed_change * (1.0 + 1e-12) + slack,
            speed: max_speed * (1.0 + 1e-12) + slack,
        }
    }

    /// The largest per-axis change of an input from one slot to the next
    /// that the intervals allow (the rate limit plus the rounding slack).
    pub(crate) fn rate(&self) -> f64 {
        self.rate
    }

    /// Covers the f32 rounding of an applied input (half an f32 ulp of a value
    /// of magnitude at most `v̄`, twice over) and the float rounding inside the
    /// limiter.
    fn slack(max_speed: f64) -> f64 {
        4.0 * f64::from(f32::EPSILON) * max_speed
    }

    /// Records that vehicle `j` applied `u` over slot `t → t+1`.
    pub(crate) fn confirm(&mut self, j: usize, t: u64, u: [f64; 2]) {
        if let Some(map) = self.known.get_mut(j) {
            map.insert(t, u);
        }
    }

    /// Vehicle `j`'s input at slot `t`, if known exactly.
    pub(crate) fn get(&self, j: usize, t: u64) -> Option<[f64; 2]> {
        self.known.get(j).and_then(|m| m.get(&t).copied())
    }

    /// Whether vehicle `j`'s input at slot `t` is known exactly.
    pub(crate) fn is_known(&self, j: usize, t: u64) -> bool {
        self.known.get(j).is_some_and(|m| m.contains_key(&t))
    }

    /// A sound interval of vehicle `j`'s input at slot `t` (a point if known).
    pub(crate) fn interval(&self, j: usize, t: u64) -> InputBox {
        let Some(map) = self.known.get(j) else {
            return [[-self.speed, self.speed]; 2];
        };
        if let Some(u) = map.get(&t) {
            return [[u[0], u[0]], [u[1], u[1]]];
        }
        let mut b = [[-self.speed, self.speed]; 2];
        let before = map.range(..t).next_back();
        let after = map.range(t + 1..).next();
        for (t0, u0) in before.into_iter().chain(after) {
            let steps = t.abs_diff(*t0) as f64;
            // Rounded outward: the radius up, the ends away from the centre.
            let r = (steps * self.rate).next_up();
            for a in 0..2 {
                b[a][0] = b[a][0].max((u0[a] - r).next_down());
                b[a][1] = b[a][1].min((u0[a] + r).next_up());
            }
        }
        b
    }

    /// Forgets what is older than slot `t` (keeping the newest entry before
    /// it, which still bounds later intervals).
    pub(crate) fn prune_before(&mut self, t: u64) {
        for map in &mut self.known {
            let keep = map.range(..t).next_back().map(|(k, _)| *k);
            map.retain(|&k, _| k >= t || Some(k) == keep);
        }
    }
}

/// The prediction of eq. (5) with `A = I`, `B = Δt I` and input intervals:
/// `X ⊕ box`, where the box `[Δt·lo − w̄, Δt·hi + w̄]` per coordinate (rounded
/// outward) holds both the input's effect and the disturbance. With
/// `merge` (the coupling window, [`crate::Reduction::window`]) each
/// coordinate's interval goes into that coordinate's separable column.
pub(crate) fn predict_with_intervals(
    set: &Ccg,
    intervals: &[InputBox],
    dt: f64,
    w: f64,
    merge: bool,
) -> Result<Ccg> {
    let mut lo = Vec::with_capacity(2 * intervals.len());
    let mut hi = Vec::with_capacity(2 * intervals.len());
    for b in intervals {
        for axis in b {
            let l = dt * axis[0];
            let h = dt * axis[1];
            lo.push(if w > 0.0 || axis[0] != axis[1] {
                (l.next_down() - w).next_down()
            } else {
                l
            });
            hi.push(if w > 0.0 || axis[0] != axis[1] {
                (h.next_up() + w).next_up()
            } else {
                h
            });
        }
    }
    if merge {
        // The coupling window's form: each coordinate's interval merged into
        // its separable column (`ccg_reduce::coupling`).
        let mid: Vec<f64> = lo.iter().zip(&hi).map(|(l, h)| 0.5 * l + 0.5 * h).collect();
        let radius: Vec<f64> = lo
            .iter()
            .zip(&hi)
            .zip(&mid)
            .map(|((l, h), m)| (h - m).max(m - l).next_up())
            .collect();
        return Ok(ccg_reduce::coupling::minkowski_sum_box_merged(
            set, &mid, &radius,
        )?);
    }
    let shift = Ccg::interval(&lo, &hi)?;
    Ok(set.minkowski_sum(&shift)?)
}

/// One slot of the log: the input intervals its prediction used (slot `k − 1`)
/// and the updates that were accepted in it.
#[derive(Debug, Clone)]
pub(crate) struct SlotRecord {
    pub(crate) k: u64,
    pub(crate) intervals: Vec<InputBox>,
    pub(crate) updates: Vec<(Mat<f64>, Ccg)>,
}

/// The checkpoint `(k_b, X_{k_b})` and the slots after it.
#[derive(Debug, Clone)]
pub(crate) struct ReplayLog {
    pub(crate) base_k: u64,
    pub(crate) base: Ccg,
    pub(crate) slots: VecDeque<SlotRecord>,
}

/// What a replay did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct ReplayStats {
    /// Slots re-run.
    pub(crate) slots: usize,
    /// The checkpoint after it.
    pub(crate) base_k: u64,
}

impl ReplayLog {
    pub(crate) fn new(base_k: u64, base: Ccg) -> ReplayLog {
        ReplayLog {
            base_k,
            base,
            slots: VecDeque::new(),
        }
    }

    /// Re-runs the log with the intervals `book` gives now, if any is tighter
    /// than when the slot ran, or if the checkpoint can move on. Inputs of
    /// slots before `final_before` can no longer be confirmed; slots whose
    /// prediction used only exact or final inputs become the new checkpoint.
    /// Returns `None` if nothing was re-run, else the set at the last logged
    /// slot if it changed, and what was done.
    pub(crate) fn replay(
        &mut self,
        book: &InputBook,
        n: usize,
        final_before: u64,
        dt: f64,
        w: f64,
        merge: bool,
    ) -> Result<Option<(Option<Ccg>, ReplayStats)>> {
        let fresh: Vec<Vec<InputBox>> = self
            .slots
            .iter()
            .map(|r| (0..n).map(|j| book.interval(j, r.k - 1)).collect())
            .collect();
        let changed = self
            .slots
            .iter()
            .zip(&fresh)
            .any(|(r, f)| r.intervals != *f);
        // The new checkpoint: the longest prefix whose inputs are settled.
        let settled = self
            .slots
            .iter()
            .take_while(|r| {
                let t = r.k - 1;
                t < final_before || (0..n).all(|j| book.is_known(j, t))
            })
            .count();
        if !changed && settled == 0 {
            return Ok(None);
        }
        // Unchanged intervals reproduce the current chain bit for bit, so then
        // only the settled prefix is re-run (to move the checkpoint).
        let upto = if changed { self.slots.len() } else { settled };
        let mut set = self.base.clone();
        let mut new_base = None;
        for (idx, (record, intervals)) in self.slots.iter_mut().zip(fresh).take(upto).enumerate() {
            set = predict_with_intervals(&set, &intervals, dt, w, merge)?;
            for (r, y) in &record.updates {
                set = set.intersect_mapped(r.as_ref(), y)?;
            }
            record.intervals = intervals;
            if idx + 1 == settled {
                new_base = Some((record.k, set.clone()));
            }
        }
        if let Some((k, base)) = new_base {
            self.base_k = k;
            self.base = base;
            self.slots.drain(..settled);
        }
        Ok(Some((
            changed.then_some(set),
            ReplayStats {
                slots: upto,
                base_k: self.base_k,
            },
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formation::limit;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

        /// The intervals contain the true applied inputs of a limited, f32-rounded
        /// input sequence, whichever slots are confirmed.
        #[test]
        fn intervals_contain_every_limited_input(
            commands in proptest::collection::vec((-3.0f64..3.0, -3.0f64..3.0), 2..40),
            confirmed in proptest::collection::vec(any::<bool>(), 40),
            max_speed in 0.1f64..3.0,
            rate in 0.001f64..0.5,
        ) {
            let mut book = InputBook::new(1, max_speed, rate, 0.0);
            let mut applied = Vec::new();
            let mut prev = [0.0, 0.0];
            for (t, (x, y)) in commands.iter().enumerate() {
                let mut u = limit([*x, *y], prev, max_speed, rate);
                u = [f64::from(u[0] as f32), f64::from(u[1] as f32)];
                if t == 0 || confirmed[t] {
                    book.confirm(0, t as u64, u);
                }
                applied.push(u);
                prev = u;
            }
            for (t, u) in applied.iter().enumerate() {
                let b = book.interval(0, t as u64);
                for a in 0..2 {
                    prop_assert!(b[a][0] <= u[a] && u[a] <= b[a][1], "slot {t} axis {a}: {u:?} outside {b:?}");
                }
            }
        }
    }

    #[test]
    fn the_prediction_box_covers_the_shifted_interval() {
        let set = Ccg::point(&[0.1, -0.2]).unwrap();
        let b = [[0.3, 0.3 + 1e-9], [-1.0 / 3.0, -1.0 / 3.0]];
        let p = predict_with_intervals(&set, &[b], 0.5, 0.1, false).unwrap();
        let hull = p.interval_hull().unwrap();
        assert!(
            hull.lo[0] <= 0.1 + 0.5 * 0.3 - 0.1 && hull.hi[0] >= 0.1 + 0.5 * (0.3 + 1e-9) + 0.1
        );
        assert!(hull.lo[1] <= -0.2 - 0.5 / 3.0 - 0.1 && hull.hi[1] >= -0.2 - 0.5 / 3.0 + 0.1);
    }
}
