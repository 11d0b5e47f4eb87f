//! The checks and tallies of `scenarios run`, on the sets the vehicles send:
//! containment of the true fleet state in every node's set and of each
//! vehicle's true position in its own-position set, the certified area
//! bounds of that set, events, synchronization and set sizes. They fill a
//! [`scenarios::run::RunResult`], so that `launch` ends with the summary of
//! `scenarios run` ([`scenarios::summary::run_section`]) and a test can
//! compare the two runs field by field.

use std::collections::BTreeMap;

use ccg_core::{Ccg, CcgError, Containment};
use coopnav::broadcaster;
use scenarios::run::{
    AreaSample, FaultRecord, HarnessCounters, NodeTime, NodeTimes, RunResult, Timing, VariantRun,
};

use crate::error::{Error, Result};
use crate::options::Resolved;
use crate::wire::{Delivery, VehicleReport};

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
    records: Vec<VariantRun>,
    counters: HarnessCounters,
    truth: Vec<Vec<[f64; 2]>>,
    inputs: Vec<Vec<[f64; 2]>>,
    node_times: NodeTimes,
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
        let record = |f: usize| VariantRun::new(r.fleet_config(f).variant, f == 0, steps);
        Scoreboard {
            records: (0..r.n_fleets()).map(record).collect(),
            counters: HarnessCounters::default(),
            truth: vec![truth0],
            inputs: Vec::new(),
            node_times: NodeTimes::default(),
            rel_gap: r.scenario.area.rel_gap,
            max_directions: r.scenario.area.max_directions,
            stride: r.scenario.area.stride,
            steps,
            n: r.fleet.n_vehicles,
        }
    }

    /// The driving fleet's record so far.
    pub fn record(&self) -> &VariantRun {
        &self.records[0]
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
        let state: Vec<f64> = now.iter().flatten().copied().collect();
        let area = self
            .wants_area(k)
            .then_some((self.rel_gap, self.max_directions));
        let rec = &mut self.records[f];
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

    /// Slot 0: the priors' sizes of fleet `f` (their checks go through
    /// [`Scoreboard::check`]).
    pub fn sizes(&mut self, f: usize, sizes: impl IntoIterator<Item = (usize, usize)>) {
        let rec = &mut self.records[f];
        for (g, c) in sizes {
            rec.max_generators = rec.max_generators.max(g);
            rec.max_constraints = rec.max_constraints.max(c);
        }
    }

    /// Records the slot's applied inputs (over `k − 1 → k`), the truth
    /// `now` after them and the driving fleet's node times.
    pub fn advance(
        &mut self,
        k: u64,
        reports: &BTreeMap<usize, VehicleReport>,
        applied: Vec<[f64; 2]>,
        now: Vec<[f64; 2]>,
    ) {
        let s = broadcaster(k, self.n);
        self.node_times.slots.push(
            reports
                .iter()
                .map(|(&i, r)| NodeTime {
                    node: i,
                    broadcaster: i == s,
                    respond: r.step_micros as f64 * 1e-6,
                    settle: r.settle_micros as f64 * 1e-6,
                    reduced: r.events.reductions > 0,
                })
                .collect(),
        );
        self.inputs.push(applied);
        self.truth.push(now);
    }

    /// Tallies the reports of fleet `f` in slot `k` (events,
    /// synchronization, sizes; for the driving fleet the harness's frame
    /// counters); `delivery[i]` is receiver `i`'s verdict (`None`: the
    /// broadcaster sent nothing).
    pub fn tally(
        &mut self,
        k: u64,
        f: usize,
        reports: &BTreeMap<usize, VehicleReport>,
        delivery: &[Option<Delivery>],
    ) {
        let s = broadcaster(k, self.n);
        let rec = &mut self.records[f];
        for (&i, rep) in reports {
            let e = &rep.events;
            for f in &rep.faults {
                rec.faults.push(FaultRecord {
                    k: f.k,
                    node: i + 1,
                    source: f.source_name(),
                    certified: f.certified,
                });
            }
            rec.reductions += e.reductions as usize;
            rec.fallbacks += e.fallbacks as usize;
            rec.reacquisitions += e.reacquisitions as usize;
            if e.broadcasts > 0 {
                rec.message_bytes = Some(
                    rec.message_bytes
                        .unwrap_or(0)
                        .max(e.broadcast_bytes as usize),
                );
            }
            rec.link.frames_sent += e.broadcasts as usize;
            rec.link.bytes_sent += e.broadcast_bytes as usize;
            let rejected = (e.rejected_other + e.rejected_authentication) as usize;
            rec.link.rejected += rejected;
            rec.link.desync_events += e.desynchronized as usize;
            rec.link.resync_events += e.resynchronized as usize;
            rec.link.replays += e.replays as usize;
            rec.link.replayed_slots += e.replayed_slots as usize;
            if rec.variant.cooperative() && i != s {
                if e.missing > 0 {
                    rec.link.missing += 1;
                } else {
                    rec.link.delivered += 1;
                }
            }
            rec.max_generators = rec.max_generators.max(rep.n_generators as usize);
            rec.max_constraints = rec.max_constraints.max(rep.n_constraints as usize);
            if f == 0 && i != s {
                let c = &mut self.counters;
                c.rejected += rejected;
                if e.missing == 0 {
                    c.delivered += 1;
                } else if matches!(delivery.get(i), Some(None | Some(Delivery::Lost))) {
                    c.lost += 1;
                }
            }
        }
        let bits = |r: &VehicleReport| -> Vec<u64> {
            r.x_hat
                .iter()
                .chain(&r.inputs)
                .flatten()
                .map(|v| v.to_bits())
                .collect()
        };
        let all: Vec<Vec<u64>> = reports.values().map(bits).collect();
        let same = all.windows(2).all(|w| w[0] == w[1]);
        if same {
            rec.link.synchronized_slots += 1;
            if f == 0 {
                self.counters.synchronized_slots += 1;
            }
        } else {
            if reports.values().all(|r| r.in_sync) {
                rec.link.unreported_desync += 1;
            }
            if rec.synchronized {
                rec.synchronized = false;
                rec.first_desync = Some(k);
            }
        }
        let claiming: Vec<Vec<u64>> = reports.values().filter(|r| r.in_sync).map(bits).collect();
        if f == 0 && claiming.windows(2).any(|w| w[0] != w[1]) {
            self.counters.unreported_desync += 1;
        }
    }

    /// The run's [`RunResult`], as `scenarios run` would return it.
    ///
    /// # Errors
    /// A tracking error that cannot be computed.
    pub fn result(self, r: &Resolved, timing: Timing) -> Result<RunResult> {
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
            variants: self.records,
            tracking,
            link: cfg.link.clone(),
            loss_tolerant: cfg.link.tolerant(),
            rate_limit: r.fleet.max_speed_change,
            counters: self.counters,
            timing,
            node_times: self.node_times,
        })
    }
}
