//! The run's record, kept by `scenarios run`'s own recorder
//! ([`scenarios::run::Recorder`]) from the same reports
//! ([`coopnav_sim::NodeSlotReport`]) and, in every slot in which each
//! vehicle sent its set, its own checks ([`scenarios::run::Checks`], with
//! the options of the `scenarios run` command: the set figure's slot gets
//! its refined areas and polygons there too). So `launch` ends with the
//! summary of `scenarios run` ([`scenarios::summary::run_section`]) by
//! construction, and a test compares the two runs field by field.
//!
//! Only a slot in which some vehicle is down (never started, killed, lost)
//! has no `scenarios run` counterpart; its sets are checked here, node by
//! node, with the same queries ([`check_set`]) and the file's area settings.

use std::collections::BTreeMap;

use ccg_core::{Ccg, CcgError, Containment};
use coopnav_sim::NodeSlotReport;
use scenarios::RunOptions;
use scenarios::run::{
    AreaSample, Checks, HarnessCounters, Recorder, RunResult, Timing, VariantRun,
};

use crate::error::{Error, Result};
use crate::options::Resolved;

/// What one node's set says about the truth.
#[derive(Debug, Clone, Copy)]
pub struct SetCheck {
    /// The true fleet state in the node's fleet set.
    pub fleet_inside: Containment,
    /// The vehicle's true position in its own-position set.
    pub own_inside: Containment,
    /// Certified area bounds of the own-position set, when asked.
    pub area: Option<AreaSample>,
}

/// The checks `scenarios run` makes on node `i`'s fleet set (its
/// `run::checks`): a certified `Inside` of the fleet state settles the own
/// position; an own-position set whose support cannot be certified finite
/// has the outer area +∞.
///
/// # Errors
/// A failed set query.
pub fn check_set(
    set: &Ccg,
    i: usize,
    state: &[f64],
    own_truth: [f64; 2],
    area: Option<(f64, usize)>,
) -> std::result::Result<SetCheck, CcgError> {
    let fleet_inside = set.contains_point(state)?;
    let own = set.project(&[2 * i, 2 * i + 1])?;
    let own_inside = match fleet_inside {
        Containment::Inside { margin } => Containment::Inside { margin },
        _ => own.contains_point(&own_truth)?,
    };
    let area = match area {
        None => None,
        Some((gap, dirs)) => match own.area_bounds_with_samples(gap, dirs) {
            Ok((a, _)) => Some(AreaSample {
                inner: a.inner,
                outer: a.outer,
                directions: a.directions,
            }),
            Err(CcgError::Unbounded { .. }) => Some(AreaSample {
                inner: 0.0,
                outer: f64::INFINITY,
                directions: 0,
            }),
            Err(e) => return Err(e),
        },
    };
    Ok(SetCheck {
        fleet_inside,
        own_inside,
        area,
    })
}

/// The run as `scenarios run` records it, filled slot by slot: one record
/// per observer fleet (`[0]` the driving one, then the shadows).
pub struct Scoreboard {
    /// `scenarios run`'s recorder: the events, synchronization and node
    /// times of the nodes' reports, and the records every check fills.
    recorder: Recorder,
    truth: Vec<Vec<[f64; 2]>>,
    inputs: Vec<Vec<[f64; 2]>>,
    /// `scenarios run`'s own checks, with its options (the set figure's
    /// slot too, whose areas it refines): a slot in which every vehicle
    /// sent its set is checked by them.
    shared: Checks,
    rel_gap: f64,
    max_directions: usize,
    stride: u64,
    steps: u64,
    n: usize,
}

impl Scoreboard {
    /// An empty record of the run `r`, starting from the truth `truth0`.
    pub fn new(r: &Resolved, truth0: Vec<[f64; 2]>) -> Scoreboard {
        let steps = r.steps();
        // As `scenarios run` sets them: the figure's slot is part of the run.
        let options = RunOptions {
            set_step: RunOptions::from_config(&r.scenario, false).set_step,
            ..r.run.clone()
        };
        Scoreboard {
            recorder: Recorder::new(&r.scenario, &options),
            truth: vec![truth0],
            inputs: Vec::new(),
            shared: Checks::new(&r.scenario, &options),
            rel_gap: r.scenario.area.rel_gap,
            max_directions: r.scenario.area.max_directions,
            stride: r.scenario.area.stride,
            steps,
            n: r.fleet.n_vehicles,
        }
    }

    /// The driving fleet's record so far.
    pub fn record(&self) -> &VariantRun {
        &self.recorder.records()[0]
    }

    /// Whether slot `k` has areas (every `area.stride` slots and the last).
    pub fn wants_area(&self, k: u64) -> bool {
        k.is_multiple_of(self.stride) || k == self.steps
    }

    /// Checks the sets of fleet `f` in slot `k` (`sets[i]`: node `i`'s
    /// fleet set, absent if it sent none) against the truth `now`; returns
    /// the verdicts.
    ///
    /// # Errors
    /// A failed set query.
    pub fn check(
        &mut self,
        k: u64,
        f: usize,
        sets: &BTreeMap<usize, Ccg>,
        now: &[[f64; 2]],
    ) -> Result<BTreeMap<usize, SetCheck>> {
        if sets.len() == self.n {
            return self.check_shared(k, f, sets, now);
        }
        let state: Vec<f64> = now.iter().flatten().copied().collect();
        let area = self
            .wants_area(k)
            .then_some((self.rel_gap, self.max_directions));
        let rec = &mut self.recorder.records_mut()[f];
        let mut out = BTreeMap::new();
        for (&i, set) in sets {
            let c = check_set(set, i, &state, now[i], area)
                .map_err(|e| Error::Protocol(format!("slot {k}: set of vehicle {i}: {e}")))?;
            rec.record_checks(k, i, c.fleet_inside, c.own_inside);
            out.insert(i, c);
        }
        // A row of areas only when every node gave one (as `scenarios`).
        let row: Option<Vec<AreaSample>> = (0..self.n)
            .map(|i| out.get(&i).and_then(|c| c.area))
            .collect();
        rec.areas.push(row);
        Ok(out)
    }

    /// [`Scoreboard::check`] of a slot in which every vehicle sent its set:
    /// `scenarios run`'s own checks record it ([`Checks::slot`]). The
    /// verdicts for the slot log are read back from the record: `Outside`
    /// where a failure was recorded, `Undecided` for the others if any check
    /// of the slot was undecided, `Inside` otherwise; the areas are the
    /// record's. (The margins of these verdicts are not known here and read
    /// as 0; only the verdicts are used.)
    fn check_shared(
        &mut self,
        k: u64,
        f: usize,
        sets: &BTreeMap<usize, Ccg>,
        now: &[[f64; 2]],
    ) -> Result<BTreeMap<usize, SetCheck>> {
        let rec = &mut self.recorder.records_mut()[f];
        let (failures0, undecided0) = (rec.failures.len(), rec.undecided);
        let refs: Vec<&Ccg> = sets.values().collect();
        self.shared
            .slot(k, &[refs], now, std::slice::from_mut(rec))
            .map_err(|e| Error::Protocol(format!("slot {k}: {e}")))?;
        let undecided = rec.undecided > undecided0;
        let row = rec.areas.last().cloned().flatten();
        let verdict = |failed: bool| {
            if failed {
                Containment::Outside
            } else if undecided {
                Containment::Undecided { margin: 0.0 }
            } else {
                Containment::Inside { margin: 0.0 }
            }
        };
        Ok(sets
            .keys()
            .map(|&i| {
                let failed = |own: bool| {
                    rec.failures[failures0..]
                        .iter()
                        .any(|x| x.node == i + 1 && x.own_position == own)
                };
                let check = SetCheck {
                    fleet_inside: verdict(failed(false)),
                    own_inside: verdict(failed(true)),
                    area: row.as_ref().and_then(|r| r.get(i).copied()),
                };
                (i, check)
            })
            .collect())
    }

    /// Slot 0: the priors' sizes of fleet `f` (their checks go through
    /// [`Scoreboard::check`]).
    pub fn sizes(&mut self, f: usize, sizes: impl IntoIterator<Item = (usize, usize)>) {
        let rec = &mut self.recorder.records_mut()[f];
        for (g, c) in sizes {
            rec.max_generators = rec.max_generators.max(g);
            rec.max_constraints = rec.max_constraints.max(c);
        }
    }

    /// Records the slot's applied inputs (over `k − 1 → k`) and the truth
    /// `now` after them.
    pub fn advance(&mut self, applied: Vec<[f64; 2]>, now: Vec<[f64; 2]>) {
        self.inputs.push(applied);
        self.truth.push(now);
    }

    /// Records slot `k` from every node's report (`scenarios run`'s
    /// [`Recorder::node_reports`]: events, synchronization, node times) and
    /// the sizes `(observer, generators, constraints)` of the sets the
    /// vehicles reported.
    pub fn node_reports(
        &mut self,
        k: u64,
        reports: &[NodeSlotReport],
        sizes: &[(usize, usize, usize)],
    ) {
        self.recorder.node_reports(k, reports);
        let records = self.recorder.records_mut();
        for &(f, g, c) in sizes {
            if let Some(rec) = records.get_mut(f) {
                rec.max_generators = rec.max_generators.max(g);
                rec.max_constraints = rec.max_constraints.max(c);
            }
        }
    }

    /// The run's [`RunResult`], as `scenarios run` would return it.
    ///
    /// # Errors
    /// A tracking error that cannot be computed.
    pub fn result(
        self,
        r: &Resolved,
        timing: Timing,
        counters: HarnessCounters,
    ) -> Result<RunResult> {
        let (variants, node_times) = self.recorder.finish();
        let tracking = scenarios::run::tracking(&self.truth, &self.inputs, r.fleet.dt)
            .map_err(|e| Error::Protocol(format!("tracking error: {e}")))?;
        let cfg = &r.scenario;
        Ok(RunResult {
            kind: cfg.kind,
            name: cfg.name.clone(),
            seed: r.run.seed,
            steps: self.inputs.len() as u64,
            dt: cfg.fleet.dt,
            n_vehicles: cfg.fleet.n_vehicles,
            w_max: cfg.w_max(),
            truth: self.truth,
            inputs: self.inputs,
            variants,
            tracking,
            link: cfg.link.clone(),
            loss_tolerant: cfg.link.tolerant(),
            rate_limit: r.fleet.max_speed_change,
            counters,
            timing,
            node_times,
        })
    }
}
