//! The area-under-loss study of `scenarios reproduce` (Figs. 13–14): the CCG
//! observer alone, in the paper's mode on a perfect link and in the
//! loss-tolerant mode at several independent loss rates, and the summary
//! section of its runs. The figures are drawn by `scenarios-plot`.

use std::fmt::Write as _;

use coopnav::Variant;

use crate::config::{Kind, LinkMode, LinkSection, ScenarioConfig};
use crate::error::Result;
use crate::run::{Reporter, RunOptions, RunResult, run};
use crate::summary::{containment_percent, fmt_area, fraction};

/// Loss rates of Figs. 13–14 (independent loss per frame and receiver,
/// loss-tolerant mode).
pub const LOSS_RATES: [f64; 3] = [0.0, 0.2, 0.5];

/// Support directions of the areas of the loss study (its areas only feed
/// the figure's curves: coarser than the main runs', to keep
/// `reproduce` short).
pub const LOSS_STUDY_DIRECTIONS: usize = 16;
/// Target relative area gap of the loss study.
pub const LOSS_STUDY_REL_GAP: f64 = 0.1;
/// Longest run of the loss study (slots): 10 s, the AUVs' `quick_steps`.
pub const LOSS_STUDY_MAX_STEPS: u64 = 20;

/// One run of the area-under-loss study.
#[derive(Debug, Clone, PartialEq)]
pub struct LossRun {
    /// The legend label (`paper: p = 0`, `loss-tolerant: p = 0.2`).
    pub label: String,
    /// Whether the nodes ran the loss-tolerant mode.
    pub tolerant: bool,
    /// The independent loss probability.
    pub p: f64,
    /// The run (CCG only).
    pub result: RunResult,
}

/// The area-under-loss study of one experiment: the CCG observer alone
/// driving the vehicles, in the paper's mode on a perfect link and in the
/// loss-tolerant mode at every rate of [`LOSS_RATES`], all with the file's
/// seed, `min(steps, LOSS_STUDY_MAX_STEPS)` slots (`quick_steps` when
/// `quick`) and areas with [`LOSS_STUDY_DIRECTIONS`] directions to a
/// [`LOSS_STUDY_REL_GAP`] gap.
///
/// # Errors
/// As [`run`].
pub fn loss_study(
    cfg: &ScenarioConfig,
    quick: bool,
    threads: usize,
    log: &mut dyn Reporter,
) -> Result<Vec<LossRun>> {
    let mut base = cfg.clone();
    base.variants = vec![Variant::Ccg];
    base.area.rel_gap = base.area.rel_gap.max(LOSS_STUDY_REL_GAP);
    base.area.max_directions = base.area.max_directions.min(LOSS_STUDY_DIRECTIONS);
    let tag = cfg.kind.tag();
    let mut cases = vec![(
        "paper: p = 0".to_string(),
        LinkSection {
            mode: Some(LinkMode::Paper),
            ..LinkSection::default()
        },
        0.0,
    )];
    for p in LOSS_RATES {
        cases.push((
            format!("loss-tolerant: p = {p}"),
            LinkSection {
                mode: Some(LinkMode::Tolerant),
                ..LinkSection::independent(p)
            },
            p,
        ));
    }
    let mut runs = Vec::with_capacity(cases.len());
    for (label, link, p) in cases {
        let mut c = base.clone();
        c.link = link;
        let mut opts = RunOptions::from_config(&c, quick);
        if !quick {
            opts.steps = opts.steps.min(LOSS_STUDY_MAX_STEPS);
        }
        opts.variants = vec![Variant::Ccg];
        opts.set_step = None;
        opts.threads = threads;
        let result = run(&c, &opts, &mut |_| {})?;
        log.line(&format!(
            "[{tag:<5}] loss study, {label}: {:.1} s{}, containment {}",
            result.timing.total,
            result
                .timing
                .cpu
                .map(|c| format!(" (CPU {c:.1} s)"))
                .unwrap_or_default(),
            result
                .variants
                .first()
                .map(containment_percent)
                .unwrap_or_default()
        ));
        runs.push(LossRun {
            label,
            tolerant: c.link.tolerant(),
            p,
            result,
        });
    }
    Ok(runs)
}

/// The section of the area-under-loss study (Figs. 13–14): per run, the
/// followers' mean own-set area against the paper's mode on a perfect link,
/// containment, synchronization, frames and bytes; and one `Containment:`
/// line over all the study's runs (the `reproduce-figures` gate).
pub fn loss_section(runs: &[LossRun]) -> String {
    let mut s = String::new();
    if runs.is_empty() {
        return s;
    }
    let _ = writeln!(s, "## Own-set area under message loss (Figs. 13–14)\n");
    let _ = writeln!(
        s,
        "The CCG observer alone drives the vehicles; each receiver loses each frame independently \
         with probability p (same seed: same disturbances and noise). Areas are the followers' \
         (vehicles 2…N) mean outer own-set area, averaged over the slots after the first TDMA \
         round, with coarser area settings (and possibly shorter runs) than the tables above. \
         In the figures the paper-mode curve (black) is drawn on top of the loss-tolerant p = 0 \
         curve (blue).\n"
    );
    let _ = writeln!(
        s,
        "| experiment | slots | mode | p | mean follower area [m²] | vs paper p = 0 | containment | \
         synchronized slots | unreported desync. | frames delivered / lost / rejected | \
         resync. events | replays (slots) | bytes per frame | bit/s |"
    );
    let _ = writeln!(
        s,
        "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    let mut checks = 0;
    let mut failures = 0;
    let mut reference: Option<(Kind, f64)> = None;
    for r in runs {
        let res = &r.result;
        let Some(v) = res.variants.first() else {
            continue;
        };
        checks += v.checks;
        failures += v.failures.len();
        let n = res.n_vehicles;
        let series = follower_mean_area(res);
        let after: Vec<f64> = series
            .iter()
            .filter(|(t, _)| *t > n as f64 * res.dt + 1e-9)
            .map(|p| p.1)
            .collect();
        let pool: Vec<f64> = if after.is_empty() {
            series.iter().map(|p| p.1).collect()
        } else {
            after
        };
        let mean = pool.iter().sum::<f64>() / pool.len().max(1) as f64;
        if !r.tolerant && r.p == 0.0 {
            reference = Some((res.kind, mean));
        }
        let vs = match reference {
            Some((kind, m)) if kind == res.kind && m > 0.0 => format!("{:.3}", mean / m),
            _ => "–".into(),
        };
        let c = &res.counters;
        let (bytes, bps) = match v.link.mean_frame_bytes() {
            Some(b) => (format!("{b:.1}"), format!("{:.0}", 8.0 * b / res.dt)),
            None => ("–".into(), "–".into()),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {vs} | {} | {} | {} | {} / {} / {} | {} | {} ({}) | {bytes} | {bps} |",
            match res.kind {
                Kind::Auv => "AUV",
                Kind::Drone => "drone",
            },
            res.steps,
            if r.tolerant { "loss-tolerant" } else { "paper" },
            r.p,
            fmt_area(mean),
            containment_percent(v),
            fraction(v.link.synchronized_slots, res.steps as usize),
            v.link.unreported_desync,
            c.delivered,
            c.lost,
            c.rejected,
            v.link.resync_events,
            v.link.replays,
            v.link.replayed_slots,
        );
    }
    s.push('\n');
    let percent = if failures == 0 {
        "100%".to_string()
    } else {
        let rate = 1.0 - failures as f64 / checks.max(1) as f64;
        format!("{:.1}%", ((rate * 1000.0).floor() / 10.0).min(99.9))
    };
    let _ = writeln!(
        s,
        "Containment: {percent} ({}/{checks} checks over the {} runs of the loss study) — \
         own-set area under message loss\n",
        checks - failures,
        runs.len()
    );
    s
}

/// The mean outer own-set area of the followers (vehicles 2…N) of `run`'s
/// driving fleet, `(t, area)` per slot with areas.
pub fn follower_mean_area(run: &RunResult) -> Vec<(f64, f64)> {
    let Some(v) = run.variants.first() else {
        return Vec::new();
    };
    v.areas
        .iter()
        .enumerate()
        .filter_map(|(k, a)| {
            let a = a.as_ref()?;
            let followers = a.get(1..)?;
            if followers.is_empty() {
                return None;
            }
            let mean = followers.iter().map(|s| s.outer).sum::<f64>() / followers.len() as f64;
            Some((k as f64 * run.dt, mean))
        })
        .collect()
}
