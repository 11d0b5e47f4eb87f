//! The shadow fleets at the world: the verdicts on their broadcasters'
//! frames and their sets.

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
        let delivery = delivery.for_observer(1);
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
}
