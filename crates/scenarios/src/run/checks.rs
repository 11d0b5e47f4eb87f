//! The checks of every slot: containment of the truth in every node's sets,
//! the certified area bounds of the own-position sets and the polygons of
//! the set figure.

use ccg_core::{Ccg, Containment};
use coopnav_sim::par_for_each;

use super::options::RunOptions;
use super::record::{AreaSample, RecordedSets, VariantRun};
use crate::config::ScenarioConfig;
use crate::error::{Result, ScenarioError};

/// Relative area gap of the polygons drawn in the set figures.
const POLYGON_REL_GAP: f64 = 0.01;

/// What is checked and computed in which slot, for one run: a driver hands
/// it every observer's fleet sets after each slot.
pub struct Checks {
    /// Target relative gap of the area bounds.
    rel_gap: f64,
    /// Most support directions per area.
    max_directions: usize,
    /// Most support directions of a drawn polygon.
    polygon_directions: usize,
    /// Areas every `stride` slots (and in the last).
    stride: u64,
    /// The run length.
    steps: u64,
    /// The slot whose polygons are recorded.
    set_step: Option<u64>,
    /// Worker threads.
    threads: usize,
}

impl Checks {
    /// The checks of `cfg` run with `options`.
    pub fn new(cfg: &ScenarioConfig, options: &RunOptions) -> Checks {
        Checks {
            rel_gap: cfg.area.rel_gap,
            max_directions: cfg.area.max_directions,
            polygon_directions: cfg.figure.polygon_directions,
            stride: cfg.area.stride,
            steps: options.steps,
            set_step: options.set_step,
            threads: options.threads.max(1),
        }
    }

    /// Checks slot `k` on every node of every observer
    /// (`fleet_sets[o][i]`: the fleet set of vehicle `i`'s node of observer
    /// `o`) against the true positions `truth`, and records the outcomes,
    /// areas and polygons in `records[o]`.
    ///
    /// # Errors
    /// A containment or area query that fails.
    pub fn slot(
        &self,
        k: u64,
        fleet_sets: &[Vec<&Ccg>],
        truth: &[[f64; 2]],
        records: &mut [VariantRun],
    ) -> Result<()> {
        let n = truth.len();
        let state: Vec<f64> = truth.iter().flatten().copied().collect();
        let want_area = k.is_multiple_of(self.stride) || k == self.steps;
        let want_polygon = self.set_step == Some(k);
        let settings = QuerySettings {
            state: &state,
            truth,
            rel_gap: self.rel_gap,
            max_directions: self.max_directions,
            polygon_directions: self.polygon_directions,
        };
        let mut jobs: Vec<QueryJob<'_>> = Vec::new();
        for (observer, sets) in fleet_sets.iter().enumerate() {
            let variant = records.get(observer).map_or("?", |r| r.variant.label());
            for (i, &fleet_set) in sets.iter().enumerate() {
                jobs.push(QueryJob {
                    observer,
                    i,
                    fleet_set,
                    variant,
                    area: want_area,
                    polygon: want_polygon,
                    out: None,
                });
            }
        }
        par_for_each(&mut jobs, self.threads, |job| {
            job.out = Some(query(job, &settings));
        });
        let mut areas: Vec<Vec<Option<AreaSample>>> = vec![vec![None; n]; records.len()];
        let mut polygons: Vec<Vec<Vec<[f64; 2]>>> = vec![vec![Vec::new(); n]; records.len()];
        for job in jobs {
            let out = job
                .out
                .unwrap_or_else(|| Err(ScenarioError::config("threads", "query was not run")))?;
            let (o, i) = (job.observer, job.i);
            let rec = &mut records[o];
            rec.record_checks(k, i, out.fleet_inside, out.own_inside);
            areas[o][i] = out.area;
            if let Some(p) = out.polygon {
                polygons[o][i] = p;
            }
        }
        for (o, rec) in records.iter_mut().enumerate() {
            let row: Option<Vec<AreaSample>> = areas[o].iter().copied().collect();
            rec.areas.push(row);
            if want_polygon {
                rec.sets = Some(RecordedSets {
                    k,
                    polygons: std::mem::take(&mut polygons[o]),
                });
            }
        }
        Ok(())
    }
}

struct QueryJob<'a> {
    observer: usize,
    i: usize,
    fleet_set: &'a Ccg,
    variant: &'static str,
    area: bool,
    polygon: bool,
    out: Option<Result<QueryOut>>,
}

struct QueryOut {
    fleet_inside: Containment,
    own_inside: Containment,
    area: Option<AreaSample>,
    polygon: Option<Vec<[f64; 2]>>,
}

struct QuerySettings<'a> {
    state: &'a [f64],
    truth: &'a [[f64; 2]],
    rel_gap: f64,
    max_directions: usize,
    polygon_directions: usize,
}

fn query(job: &QueryJob<'_>, s: &QuerySettings<'_>) -> Result<QueryOut> {
    let i = job.i;
    let what = |w: &str| format!("{w} of vehicle {} (variant {})", i + 1, job.variant);
    let fleet_inside = job
        .fleet_set
        .contains_point(s.state)
        .map_err(|e| ScenarioError::set(what("fleet containment"), e))?;
    // The own-position set `C^i X` (what `Node::position_set` returns).
    let own = job
        .fleet_set
        .project(&[2 * i, 2 * i + 1])
        .map_err(|e| ScenarioError::set(what("own-position set"), e))?;
    // `x ∈ X` implies `C^i x ∈ C^i X`: a certified `Inside` of the fleet
    // state settles the own position too; otherwise it is solved separately.
    let own_inside = match fleet_inside {
        Containment::Inside { margin } => Containment::Inside { margin },
        _ => own
            .contains_point(&s.truth[i])
            .map_err(|e| ScenarioError::set(what("own containment"), e))?,
    };
    let (area, polygon) = if job.area || job.polygon {
        // The figure's slot refines further and reuses the samples as the
        // drawn outer polygon.
        let (gap, dirs) = if job.polygon {
            (
                s.rel_gap.min(POLYGON_REL_GAP),
                s.max_directions.max(s.polygon_directions),
            )
        } else {
            (s.rel_gap, s.max_directions)
        };
        match own.area_bounds_with_samples(gap, dirs) {
            Ok((a, samples)) => {
                let a = AreaSample {
                    inner: a.inner,
                    outer: a.outer,
                    directions: a.directions,
                };
                (
                    job.area.then_some(a),
                    job.polygon.then(|| ccg_core::outer_vertices(&samples)),
                )
            }
            // A support that could not be certified finite: the only sound
            // outer area is +∞. The run goes on (containment is still checked);
            // the figures and means show the infinite area.
            Err(ccg_core::CcgError::Unbounded { .. }) => (
                job.area.then_some(AreaSample {
                    inner: 0.0,
                    outer: f64::INFINITY,
                    directions: 0,
                }),
                None,
            ),
            Err(e) => return Err(ScenarioError::set(what("area"), e)),
        }
    } else {
        (None, None)
    };
    Ok(QueryOut {
        fleet_inside,
        own_inside,
        area,
        polygon,
    })
}
