//! The one recorder of a run: whatever drives the fleet (the in-memory
//! [`coopnav_sim::SimFleet`] of [`run`](super::run), or a multi-process
//! world) hands it the nodes' reports of every slot ([`NodeSlotReport`])
//! and every observer's fleet sets, and it tallies them into one
//! [`VariantRun`] per observer and the driving observer's [`NodeTimes`].

use ccg_core::Ccg;
use coopnav::broadcaster;
use coopnav_sim::NodeSlotReport;

use super::checks::Checks;
use super::events;
use super::options::RunOptions;
use super::record::VariantRun;
use super::timing::NodeTimes;
use crate::config::ScenarioConfig;
use crate::error::Result;

/// What a run records, slot after slot.
pub struct Recorder {
    checks: Checks,
    n_vehicles: usize,
    records: Vec<VariantRun>,
    node_times: NodeTimes,
}

impl Recorder {
    /// The recorder of `cfg` run with `options`: one [`VariantRun`] per
    /// variant of `options.variants` (the first drives).
    pub fn new(cfg: &ScenarioConfig, options: &RunOptions) -> Recorder {
        Recorder {
            checks: Checks::new(cfg, options),
            n_vehicles: cfg.fleet.n_vehicles,
            records: options
                .variants
                .iter()
                .enumerate()
                .map(|(o, &variant)| VariantRun::new(variant, o == 0, options.steps))
                .collect(),
            node_times: NodeTimes::default(),
        }
    }

    /// Records slot `k ≥ 1` from the report of every node stepped in it (of
    /// every observer): its events, the driving observer's node times, and
    /// each observer's synchronization.
    pub fn node_reports(&mut self, k: u64, reports: &[NodeSlotReport]) {
        let n = self.n_vehicles;
        for r in reports {
            if let Some(rec) = self.records.get_mut(r.observer) {
                events::record_events(rec, r, k, n);
            }
        }
        self.node_times.record_slot(broadcaster(k, n), reports);
        for (o, rec) in self.records.iter_mut().enumerate() {
            let of_observer: Vec<&NodeSlotReport> =
                reports.iter().filter(|r| r.observer == o).collect();
            events::record_sync(rec, k, &of_observer);
        }
    }

    /// Records the sets after slot `k` (`k = 0`: the priors `X_0`):
    /// `fleet_sets[o][i]` is the fleet set of vehicle `i`'s node of observer
    /// `o`, `truth` the true positions. Records the set sizes, containment,
    /// areas and polygons.
    ///
    /// # Errors
    /// A containment or area query that fails.
    pub fn sets(&mut self, k: u64, fleet_sets: &[Vec<&Ccg>], truth: &[[f64; 2]]) -> Result<()> {
        for (rec, sets) in self.records.iter_mut().zip(fleet_sets) {
            events::record_sizes(rec, sets);
        }
        self.checks.slot(k, fleet_sets, truth, &mut self.records)
    }

    /// What is recorded so far, per observer.
    pub fn records(&self) -> &[VariantRun] {
        &self.records
    }

    /// The records so far, per observer, for a driver that checks some
    /// slots itself (a multi-process world whose fleet is missing a
    /// vehicle, which [`Recorder::sets`] cannot take).
    pub fn records_mut(&mut self) -> &mut [VariantRun] {
        &mut self.records
    }

    /// The records per observer and the driving observer's node times.
    pub fn finish(self) -> (Vec<VariantRun>, NodeTimes) {
        (self.records, self.node_times)
    }
}
