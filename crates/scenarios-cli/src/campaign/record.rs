//! One JSON line per run: [`RunRecord`], and reading shard files back.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use scenarios::error::{Result, ScenarioError};
use scenarios::run::{RunResult, VariantRun};

use super::spec::{Configuration, Job};

/// The first failed containment check of a variant in a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FirstFailure {
    /// The slot.
    pub k: u64,
    /// The node (1-based).
    pub node: usize,
    /// `true`: own position outside the own-position set; `false`: the
    /// fleet state outside the node's fleet set.
    pub own_position: bool,
}

/// The record of one observer variant in one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VariantRecord {
    /// `ccg`, `cz` or `noncoop`.
    pub variant: String,
    /// Containment checks made (two per node and slot: fleet set, own set).
    pub checks: usize,
    /// Node-slots checked (nodes × slots, `k = 0..=steps`).
    pub node_slots: usize,
    /// Checks that came out `Outside`.
    pub failures: usize,
    /// The first of them.
    pub first_failure: Option<FirstFailure>,
    /// Checks that came out `Undecided` (passed).
    pub undecided: usize,
    /// Faults (skipped updates) reported by the nodes.
    pub faults: usize,
    /// Whether all nodes kept bit-identical `x̂` and inputs.
    pub synchronized: bool,
    /// Mean outer area of the own-position sets `[m²]`, over the vehicles
    /// and the slots `k ≥ 1` with areas (`None` if none was computed).
    pub mean_own_area: Option<f64>,
}

impl VariantRecord {
    fn from_run(v: &VariantRun, n_vehicles: usize, steps: u64) -> VariantRecord {
        let mut sum = 0.0;
        let mut count = 0usize;
        for row in v.areas.iter().skip(1).flatten() {
            for a in row {
                sum += a.outer;
                count += 1;
            }
        }
        VariantRecord {
            variant: v.variant.label().to_string(),
            checks: v.checks,
            node_slots: n_vehicles * (steps as usize + 1),
            failures: v.failures.len(),
            first_failure: v.failures.first().map(|f| FirstFailure {
                k: f.k,
                node: f.node,
                own_position: f.own_position,
            }),
            undecided: v.undecided,
            faults: v.faults.len(),
            synchronized: v.synchronized,
            mean_own_area: (count > 0).then(|| sum / count as f64),
        }
    }
}

/// One run of a campaign, as written to the JSON-lines output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The campaign name.
    pub campaign: String,
    /// The job index in the whole campaign.
    pub job: usize,
    /// Jobs in the whole campaign (all shards).
    pub jobs_total: usize,
    /// The configuration id.
    pub config: String,
    /// The base configuration.
    pub base: String,
    /// Axis values by axis name.
    pub axes: BTreeMap<String, f64>,
    /// The noise mode label.
    pub noise_mode: String,
    /// The seed.
    pub seed: u64,
    /// Slots run.
    pub steps: u64,
    /// Whether the run stopped with an error.
    pub aborted: bool,
    /// The error, if aborted.
    pub error: Option<String>,
    /// Per observer variant (empty if aborted).
    pub variants: Vec<VariantRecord>,
    /// Largest tracking error of any vehicle against the single-integrator
    /// model `[m]` (the true disturbance; `None` if aborted).
    pub max_tracking_error: Option<f64>,
    /// The observer's disturbance bound `[m]`.
    pub w_max: f64,
    /// Wall time of the run `[s]`.
    pub seconds: f64,
    /// The configuration as TOML, only for failed or aborted runs (to
    /// reproduce them after a merge).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub repro_toml: Option<String>,
}

impl RunRecord {
    /// The record of `job` from its outcome.
    pub fn new(
        campaign: &str,
        jobs_total: usize,
        job: &Job,
        conf: &Configuration,
        outcome: std::result::Result<RunResult, String>,
        seconds: f64,
    ) -> RunRecord {
        let (aborted, error, variants, tracking) = match &outcome {
            Ok(r) => (
                false,
                None,
                r.variants
                    .iter()
                    .map(|v| VariantRecord::from_run(v, r.n_vehicles, r.steps))
                    .collect(),
                Some(r.max_tracking_error()),
            ),
            Err(e) => (true, Some(e.clone()), Vec::new(), None),
        };
        let mut rec = RunRecord {
            campaign: campaign.to_string(),
            job: job.index,
            jobs_total,
            config: conf.id.clone(),
            base: conf.base.clone(),
            axes: conf
                .values
                .iter()
                .map(|(a, v)| (a.name().to_string(), *v))
                .collect(),
            noise_mode: conf.noise_mode.label(),
            seed: job.seed,
            steps: conf.cfg.steps,
            aborted,
            error,
            variants,
            max_tracking_error: tracking,
            w_max: conf.cfg.w_max(),
            seconds,
            repro_toml: None,
        };
        if rec.failed() {
            let mut cfg = conf.cfg.clone();
            cfg.seed = job.seed;
            rec.repro_toml = cfg.to_toml_string().ok();
        }
        rec
    }

    /// Containment failures over all variants.
    pub fn failures(&self) -> usize {
        self.variants.iter().map(|v| v.failures).sum()
    }

    /// Whether the run aborted or any check failed.
    pub fn failed(&self) -> bool {
        self.aborted || self.failures() > 0
    }

    /// Whether the true disturbance stayed within the observer's bound
    /// (`None` if unknown).
    pub fn within_bounds(&self) -> Option<bool> {
        self.max_tracking_error
            .map(|t| t <= self.w_max * (1.0 + 1e-9))
    }
}

/// Reads the records of JSON-lines files (blank lines are skipped).
///
/// # Errors
/// [`ScenarioError::Io`] if a file cannot be read, [`ScenarioError::Parse`]
/// naming the file and line of a malformed record.
pub fn read_records(path: &Path) -> Result<Vec<RunRecord>> {
    let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::io(path, e))?;
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let rec: RunRecord = serde_json::from_str(line).map_err(|e| ScenarioError::Parse {
            path: path.to_path_buf(),
            message: format!("line {}: not a campaign record: {e}", n + 1),
        })?;
        out.push(rec);
    }
    Ok(out)
}
