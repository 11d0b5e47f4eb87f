//! `summary.json`: every figure of `summary.md` as data,
//! for `cargo xtask reproduce-figures` to check and for scripts to read.
//!
//! One object: `seconds` and `quick`, then per experiment (`experiments`) its
//! identity, each observer's containment (`checks`, `failures`, `undecided`,
//! the printed `percent`), synchronization, faults, reductions, fallbacks,
//! fleet-set sizes, frame size and per-agent own-set areas (`mean`, `final`,
//! certified outer bounds, means over `k = N+1 … K` as in the markdown), the
//! CCG/CZ mean-area ratio averaged over the agents; and the area-under-loss
//! runs (`loss_study`). Numbers are JSON numbers; a missing value is `null`.

use serde_json::{Value, json};

use crate::loss_study::LossRun;
use crate::run::{RunResult, VariantRun};
use crate::summary::{agent_areas, containment_percent, variant_title};

fn containment(v: &VariantRun) -> Value {
    json!({
        "checks": v.checks,
        "failures": v.failures.len(),
        "undecided": v.undecided,
        "percent": containment_percent(v),
    })
}

fn agents(v: &VariantRun, n: usize) -> Value {
    Value::Array(
        (0..n)
            .map(|i| {
                let a = agent_areas(v, i, n);
                json!({
                    "agent": i + 1,
                    "mean_area": a.map(|a| a.mean),
                    "final_area": a.map(|a| a.last),
                })
            })
            .collect(),
    )
}

fn observer(v: &VariantRun, n: usize) -> Value {
    json!({
        "observer": variant_title(v.variant),
        "drives": v.drives,
        "containment": containment(v),
        "synchronized": v.synchronized,
        "faults": v.faults.len(),
        "reductions": v.reductions,
        "fallbacks": v.fallbacks,
        "reacquisitions": v.reacquisitions,
        "max_generators": v.max_generators,
        "max_constraints": v.max_constraints,
        "frame_bytes": v.message_bytes,
        "agents": agents(v, n),
    })
}

/// The CCG/CZ mean-area ratio averaged over the agents (`None` without both).
fn ccg_over_cz(run: &RunResult) -> Option<f64> {
    let find = |t: &str| run.variants.iter().find(|v| variant_title(v.variant) == t);
    let (ccg, cz) = (find("CCG")?, find("CZ")?);
    let n = run.n_vehicles;
    let ratios: Vec<f64> = (0..n)
        .filter_map(|i| {
            let (a, b) = (agent_areas(ccg, i, n)?, agent_areas(cz, i, n)?);
            (b.mean > 0.0).then(|| a.mean / b.mean)
        })
        .collect();
    (!ratios.is_empty()).then(|| ratios.iter().sum::<f64>() / ratios.len() as f64)
}

fn experiment(run: &RunResult) -> Value {
    json!({
        "kind": format!("{:?}", run.kind).to_lowercase(),
        "name": run.name,
        "seed": run.seed,
        "steps": run.steps,
        "n_vehicles": run.n_vehicles,
        "observers": run.variants.iter().map(|v| observer(v, run.n_vehicles)).collect::<Vec<_>>(),
        "ccg_over_cz": ccg_over_cz(run),
    })
}

fn loss_run(r: &LossRun) -> Value {
    let run = &r.result;
    let driving = run.variants.first();
    let n = run.n_vehicles;
    // The followers' mean own-set area (the leader, vehicle 1, has GPS or
    // the camera and barely changes with loss).
    let followers: Vec<f64> = driving
        .map(|v| {
            (1..n)
                .filter_map(|i| agent_areas(v, i, n).map(|a| a.mean))
                .collect()
        })
        .unwrap_or_default();
    json!({
        "experiment": format!("{:?}", run.kind).to_lowercase(),
        "label": r.label,
        "loss_tolerant": r.tolerant,
        "p": r.p,
        "containment": driving.map(containment),
        "followers_mean_area": (!followers.is_empty())
            .then(|| followers.iter().sum::<f64>() / followers.len() as f64),
    })
}

/// The `summary.json` text of a `reproduce` run.
pub fn summary_json(runs: &[&RunResult], loss: &[LossRun], quick: bool, seconds: f64) -> String {
    let value = json!({
        "quick": quick,
        "seconds": seconds,
        "experiments": runs.iter().map(|r| experiment(r)).collect::<Vec<_>>(),
        "loss_study": loss.iter().map(loss_run).collect::<Vec<_>>(),
    });
    // Pretty: one number per line, which keeps diffs of two runs readable.
    serde_json::to_string_pretty(&value).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
}
