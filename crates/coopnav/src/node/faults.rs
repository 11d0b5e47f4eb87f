//! Guarded updates: the slot's intersections applied with one emptiness
//! test, the faulty ones found and skipped, fault counts and streaks, and
//! re-acquisition after repeated faults ([`crate::Recovery`]).

use ccg_core::faer::Mat;
use ccg_core::{Ccg, Emptiness};

use super::sets::{reacquire, shown_non_empty, vehicles_of};
use super::{FaultSource, Node, NodeEvent};
use crate::error::Result;

/// One intersection of a slot: `X ← X ∩_R Y`, with the update it came from.
pub(super) type Update = (Mat<f64>, Ccg, FaultSource);

impl Node {
    /// Applies the slot's intersections and returns those accepted. The
    /// common case costs one emptiness test: all updates at once. Only if
    /// that result is not shown non-empty are they applied one by one, each
    /// guarded, to find and skip the faulty ones.
    pub(super) fn apply_updates(
        &mut self,
        updates: Vec<Update>,
        events: &mut Vec<NodeEvent>,
    ) -> Result<Vec<(Mat<f64>, Ccg)>> {
        if updates.is_empty() {
            return Ok(Vec::new());
        }
        let mut all = self.set.clone();
        for (r, y, _) in &updates {
            all = all.intersect_mapped(r.as_ref(), y)?;
        }
        if shown_non_empty(&all) {
            self.set = all;
            return Ok(updates.into_iter().map(|(r, y, _)| (r, y)).collect());
        }
        let mut accepted = Vec::new();
        for (r, y, source) in updates {
            if self.guarded_update(&r, &y, source, events)? {
                accepted.push((r, y));
            } else {
                self.failed_updates.push(vehicles_of(&r));
            }
        }
        Ok(accepted)
    }

    /// Intersects with `y` through `r` unless the result is (possibly) empty,
    /// in which case the update is skipped and a fault recorded.
    pub(super) fn guarded_update(
        &mut self,
        r: &Mat<f64>,
        y: &Ccg,
        source: FaultSource,
        events: &mut Vec<NodeEvent>,
    ) -> Result<bool> {
        let candidate = self.set.intersect_mapped(r.as_ref(), y)?;
        // A failed solve counts as "not shown non-empty": the update is skipped.
        let verdict = candidate
            .emptiness()
            .unwrap_or(Emptiness::Undecided { margin: f64::NAN });
        match verdict {
            Emptiness::NonEmpty { .. } => {
                self.set = candidate;
                Ok(true)
            }
            _ => {
                let certified = verdict.is_empty();
                self.count_fault(source);
                events.push(NodeEvent::Fault {
                    k: self.k + 1,
                    source,
                    certified,
                });
                Ok(false)
            }
        }
    }

    /// Updates the per-vehicle fault streaks from this slot's updates (the
    /// vehicles each touched, and those of the skipped ones) and re-acquires any vehicle whose streak reached the
    /// recovery policy's threshold. Returns whether the set was changed.
    pub(super) fn track_faults(
        &mut self,
        k: u64,
        involved: &[Vec<usize>],
        events: &mut Vec<NodeEvent>,
    ) -> Result<bool> {
        let failed = std::mem::take(&mut self.failed_updates);
        let Some(policy) = self.config.recovery else {
            return Ok(false);
        };
        let n = self.config.n_vehicles;
        let mut hit = vec![false; n];
        let mut touched = vec![false; n];
        for vs in involved {
            for &v in vs {
                touched[v] = true;
            }
        }
        for vs in failed {
            for v in vs {
                hit[v] = true;
            }
        }
        let mut changed = false;
        for j in 0..n {
            if hit[j] {
                self.fault_streak[j] += 1;
            } else if touched[j] {
                self.fault_streak[j] = 0;
            }
            if self.fault_streak[j] >= policy.after_faults {
                self.fault_streak[j] = 0;
                if policy.whole_fleet {
                    for v in 0..n {
                        self.set = reacquire(&self.set, v, policy.area)?;
                        events.push(NodeEvent::Reacquired { k, vehicle: v });
                    }
                    self.fault_streak.iter_mut().for_each(|s| *s = 0);
                    return Ok(true);
                }
                self.set = reacquire(&self.set, j, policy.area)?;
                events.push(NodeEvent::Reacquired { k, vehicle: j });
                changed = true;
            }
        }
        Ok(changed)
    }

    /// A measurement set, or `None` and a fault if the data cannot form one
    /// (a negative range after noise, say): the update is skipped.
    pub(super) fn measurement_set(
        &mut self,
        set: ccg_core::Result<Ccg>,
        source: FaultSource,
        events: &mut Vec<NodeEvent>,
    ) -> Option<Ccg> {
        match set {
            Ok(set) => Some(set),
            Err(_) => {
                self.count_fault(source);
                events.push(NodeEvent::Fault {
                    k: self.k + 1,
                    source,
                    certified: true,
                });
                None
            }
        }
    }

    fn count_fault(&mut self, source: FaultSource) {
        match source {
            FaultSource::Message => self.faults.message += 1,
            FaultSource::RangeBearing => self.faults.range_bearing += 1,
            FaultSource::Position => self.faults.position += 1,
            FaultSource::Replay => self.faults.replay += 1,
        }
    }
}
