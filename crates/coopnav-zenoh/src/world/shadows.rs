//! The shadow fleets at the world: the verdicts on their broadcasters'
//! frames, their sets and their tallies.

use std::collections::BTreeMap;

use super::World;
use crate::wire::{Delivery, FrameVerdict};

impl World {
    /// The verdicts of one receiver on the shadow fleets' frames of this
    /// slot (broadcaster `s`), from the receiver's link draw `delivery`,
    /// shared with the driving fleet: as in [`coopnav_sim::SimFleet`], a
    /// shadow fleet's frame drawn late is not delivered at all.
    pub(super) fn shadow_verdicts(
        &self,
        s: usize,
        delivery: Delivery,
    ) -> Vec<Option<FrameVerdict>> {
        let delivery = match delivery {
            Delivery::Late => Delivery::Lost,
            d => d,
        };
        (0..self.shadow_reports.len())
            .map(|f| {
                let crc = self
                    .shadow_crcs
                    .get(f)
                    .copied()
                    .flatten()
                    .or_else(|| self.shadow_reports[f].get(&s).and_then(|r| r.frame_crc))?;
                Some(FrameVerdict {
                    sender: s,
                    crc,
                    delivery,
                })
            })
            .collect()
    }

    /// The shadow fleets' sets of this slot (JSON, by vehicle), taken out of
    /// their reports.
    pub(super) fn shadow_sets(&mut self) -> Vec<BTreeMap<usize, Vec<u8>>> {
        self.shadow_reports
            .iter_mut()
            .map(|reports| {
                reports
                    .values_mut()
                    .filter_map(|r| Some((r.vehicle, r.set_json.take()?)))
                    .collect()
            })
            .collect()
    }

    /// Tallies the shadow fleets' reports of slot `k` (only the vehicles
    /// whose driving report arrived: a vehicle declared lost is lost to
    /// every fleet).
    pub(super) fn tally_shadows(&mut self, k: u64) {
        for f in 0..self.shadow_reports.len() {
            let reports: BTreeMap<_, _> = std::mem::take(&mut self.shadow_reports[f])
                .into_iter()
                .filter(|(i, _)| self.reports.contains_key(i))
                .collect();
            self.scoreboard.tally(k, f + 1, &reports, &[]);
            self.shadow_reports[f] = reports;
        }
    }
}
