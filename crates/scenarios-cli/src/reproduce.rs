//! `scenarios reproduce`: both experiments, every figure, the summary and the
//! manifest, into one output folder.
//!
//! Output folder layout (all paths are listed in `manifest.txt`):
//!
//! | file | content |
//! |---|---|
//! | `fig01_measurement_region.{svg,png,csv}` … `fig03_measurement_ccg.*` | Figs. 1–3 |
//! | `fig05_auv_sets_k40.*`, `fig06…08_auv_area_agent{2,3,4}.*` | Figs. 5–8 |
//! | `fig09_drone_sets_k10.*`, `fig10…12_drone_area_agent{1,2,3}.*` | Figs. 9–12 |
//! | `fig13_auv_area_under_loss.*`, `fig14_drone_area_under_loss.*` | own-set area under message loss ([`scenarios::loss_study`]) |
//! | `auv_run.csv`, `drone_run.csv` | per-slot truth, inputs and area bounds |
//! | `auv.toml`, `drone.toml`, `measurement.toml` | the configurations used |
//! | `summary.md` | the tables and checks |
//! | `summary.json` | every figure of `summary.md` as data (what xtask checks) |
//!
//! The list of figure stems is `crates/scenarios-cli/figures.txt`
//! ([`expected_figures`]), shared with `cargo xtask reproduce-figures`.
//!
//! The stems `fig05_auv_sets_k40` and `fig09_drone_sets_k10` keep the
//! paper's slot in their name; a `--quick` or edited run draws the slot
//! `min(figure.set_step, steps)` and says which in the figure's title.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use scenarios::config::{Kind, ScenarioConfig, Source};
use scenarios::error::{Result, ScenarioError};
use scenarios::loss_study::{LossRun, loss_section, loss_study};
use scenarios::run::{Reporter, RunOptions, RunResult, run_valid};
use scenarios::summary::{RunContext, containment_percent, run_section};
use scenarios_plot::figures::{
    LossCurve, MeasurementFigureConfig, experiment_figures, loss_figure, measurement_areas,
    measurement_figures, run_csv,
};

/// `crates/scenarios-cli/figures.txt`: the figure stems `reproduce` writes.
pub const FIGURES_TXT: &str = include_str!("../figures.txt");

/// The figure stems `reproduce` writes (each as SVG, PNG and CSV), from
/// [`FIGURES_TXT`].
pub fn expected_figures() -> impl Iterator<Item = &'static str> {
    FIGURES_TXT
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
}

/// What `reproduce` runs.
#[derive(Debug, Clone, PartialEq)]
pub struct ReproduceOptions {
    /// The output folder (created if missing).
    pub out: PathBuf,
    /// Short runs (`quick_steps` of each file).
    pub quick: bool,
    /// AUV configuration file (`None`: the built-in `configs/auv.toml`).
    pub auv: Option<PathBuf>,
    /// Drone configuration file (`None`: the built-in `configs/drone.toml`).
    pub drone: Option<PathBuf>,
    /// Worker threads (`None`: one per core).
    pub threads: Option<usize>,
}

/// What `reproduce` produced.
#[derive(Debug, Clone, PartialEq)]
pub struct ReproduceReport {
    /// The output folder.
    pub out: PathBuf,
    /// Every file written, relative to `out` (the manifest).
    pub files: Vec<PathBuf>,
    /// The AUV run.
    pub auv: RunResult,
    /// The drone run.
    pub drone: RunResult,
    /// The area-under-loss study: AUV runs, then drone runs.
    pub loss: Vec<LossRun>,
    /// Total wall time `[s]`.
    pub seconds: f64,
}

pub use scenarios::run::progress_line;

fn write_text(out: &Path, name: &str, text: &str) -> Result<PathBuf> {
    let path = out.join(name);
    std::fs::write(&path, text).map_err(|e| ScenarioError::io(&path, e))?;
    Ok(PathBuf::from(name))
}

/// Runs Figs. 1–3, the AUV and the drone experiments and writes everything
/// into `options.out`; `log` receives messages and the slots of each run.
///
/// # Errors
/// Configuration, run, set-query or I/O failures.
pub fn reproduce(options: &ReproduceOptions, log: &mut dyn Reporter) -> Result<ReproduceReport> {
    let start = Instant::now();
    let out = &options.out;
    std::fs::create_dir_all(out).map_err(|e| ScenarioError::io(out, e))?;
    let mut files: Vec<PathBuf> = Vec::new();
    let meas = measurement_part(out, &mut files, log)?;

    let mut runs = Vec::new();
    let mut sections = Vec::new();
    let mut loss_runs = Vec::new();
    for (kind, path) in [(Kind::Auv, &options.auv), (Kind::Drone, &options.drone)] {
        let source = match path {
            Some(p) => Source::File(p.clone()),
            None => Source::Builtin(kind),
        };
        let (cfg, result, section, threads) =
            experiment(out, &mut files, options, kind, &source, log)?;
        sections.push(section);
        runs.push(result);
        let study = loss_study(&cfg, options.quick, threads, log)?;
        files.extend(loss_part(out, kind, &study)?);
        loss_runs.extend(study);
    }
    sections.push(loss_section(&loss_runs));

    let seconds = start.elapsed().as_secs_f64();
    let summary = summary_markdown(&meas, &sections, options.quick, seconds);
    files.push(write_text(out, "summary.md", &summary)?);
    let all: Vec<&RunResult> = runs.iter().collect();
    let json = scenarios::summary_json::summary_json(&all, &loss_runs, options.quick, seconds);
    files.push(write_text(out, "summary.json", &json)?);
    let manifest: String = files.iter().map(|f| format!("{}\n", f.display())).collect();
    write_text(out, "manifest.txt", &manifest)?;
    let drone = runs.pop();
    let auv = runs.pop();
    match (auv, drone) {
        (Some(auv), Some(drone)) => Ok(ReproduceReport {
            out: out.clone(),
            files,
            auv,
            drone,
            loss: loss_runs,
            seconds,
        }),
        _ => Err(ScenarioError::config("(runs)", "an experiment did not run")),
    }
}

/// Figs. 1–3 and their configuration file.
fn measurement_part(
    out: &Path,
    files: &mut Vec<PathBuf>,
    log: &mut dyn Reporter,
) -> Result<MeasurementFigureConfig> {
    let t0 = Instant::now();
    let meas = MeasurementFigureConfig::builtin()?;
    files.extend(measurement_figures(out, &meas)?);
    files.push(write_text(
        out,
        "measurement.toml",
        scenarios_plot::figures::MEASUREMENT_TOML,
    )?);
    log.line(&format!(
        "[meas ] Figs. 1–3 written ({:.1} s)",
        t0.elapsed().as_secs_f64()
    ));
    Ok(meas)
}

/// One experiment of `kind` from `source`: validated, run with every
/// observer, its figures, run CSV and configuration written; returns the
/// configuration, the run, its summary section and the threads it used.
fn experiment(
    out: &Path,
    files: &mut Vec<PathBuf>,
    options: &ReproduceOptions,
    kind: Kind,
    source: &Source,
    log: &mut dyn Reporter,
) -> Result<(ScenarioConfig, RunResult, String, usize)> {
    let tag = kind.tag();
    let origin = source.describe();
    let cfg = source.parse_config()?;
    let valid = cfg.validated().map_err(|e| e.in_file(source.path()))?;
    if cfg.kind != kind {
        return Err(ScenarioError::config(
            "kind",
            format!(
                "{origin} describes a {:?} experiment, expected {kind:?}",
                cfg.kind
            ),
        ));
    }
    let mut opts = RunOptions::from_config(&cfg, options.quick);
    if let Some(t) = options.threads {
        opts.threads = t.max(1);
    }
    log.line(&format!(
        "[{tag:<5}] {}: {} slots, observers {}, {} threads",
        cfg.name,
        opts.steps,
        opts.variants
            .iter()
            .map(|v| v.label())
            .collect::<Vec<_>>()
            .join(", "),
        opts.threads
    ));
    let result = run_valid(valid, &opts, &mut |p| log.slot(tag, p))?;
    files.extend(experiment_figures(out, &result)?);
    files.push(run_csv(out, &format!("{tag}_run"), &result)?);
    files.push(write_text(
        out,
        &format!("{tag}.toml"),
        &cfg.to_toml_string()?,
    )?);
    log.line(&done_line(tag, &result));
    let section = run_section(
        &result,
        &RunContext {
            config: origin,
            quick: options.quick,
        },
    );
    Ok((cfg, result, section, opts.threads))
}

/// `[auv  ] done in …`: the run's times and each observer's containment.
fn done_line(tag: &str, result: &RunResult) -> String {
    format!(
        "[{tag:<5}] done in {:.1} s{} (observers {:.1} s, areas and checks {:.1} s); containment {}",
        result.timing.total,
        result
            .timing
            .cpu
            .map(|c| format!(", CPU {c:.1} s"))
            .unwrap_or_default(),
        result.timing.observers,
        result.timing.queries,
        result
            .variants
            .iter()
            .map(|v| format!("{} {}", v.variant.label(), containment_percent(v)))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// Figs. 13–14: the own-set area under message loss of one experiment.
fn loss_part(out: &Path, kind: Kind, study: &[LossRun]) -> Result<Vec<PathBuf>> {
    let (stem, title) = match kind {
        Kind::Auv => (
            "fig13_auv_area_under_loss",
            "AUVs: followers' own-set area under message loss",
        ),
        Kind::Drone => (
            "fig14_drone_area_under_loss",
            "Drones: followers' own-set area under message loss",
        ),
    };
    // Lossiest first, the paper's mode last (on top of the loss-tolerant
    // p = 0 curve it nearly matches).
    let curves: Vec<LossCurve<'_>> = study
        .iter()
        .rev()
        .map(|r| LossCurve {
            run: &r.result,
            label: &r.label,
            colour: scenarios_plot::figures::loss_colour(!r.tolerant, r.p),
        })
        .collect();
    loss_figure(out, stem, title, &curves)
}

fn summary_markdown(
    meas: &MeasurementFigureConfig,
    sections: &[String],
    quick: bool,
    seconds: f64,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Reproduction of Rego & Silvestre, *Cooperative navigation using constrained convex generators*, Sec. 3\n"
    );
    let _ = writeln!(
        s,
        "Written by `scenarios reproduce`{} (`cargo xtask reproduce-figures`). \
         Total wall time {seconds:.1} s.\n",
        if quick {
            " --quick (shortened runs)"
        } else {
            ""
        }
    );
    let _ = writeln!(s, "How to read it:\n");
    let _ = writeln!(
        s,
        "- The figures compare observers on one trajectory: the first observer listed (CCG) drives \
         the real vehicles (Medusa AUV model with its velocity tracker, or drones); the others run \
         as shadow fleets that see the same truth, the same measurements and the same applied \
         inputs, and exchange their own messages."
    );
    let _ = writeln!(
        s,
        "- Areas are certified bounds of each agent's own-position set C^i X_k on its own node: the \
         figures shade [inner, outer], the tables give the outer (guaranteed) bound."
    );
    let _ = writeln!(
        s,
        "- Containment checks the true fleet state in every node's set and each own position in its \
         own set at every slot (`contains_point` not `Outside`); a fault is an update skipped \
         because its intersection came out empty (the data broke an assumed bound).\n"
    );

    let _ = writeln!(s, "## Measurement sets (Figs. 1–3)\n");
    let _ = writeln!(
        s,
        "Closed-form areas in m²: the exact annular sector, its CCG enclosure conv(sector) \
         (eq. 10) and its CZ enclosure (trapezoid, Fig. 2).\n"
    );
    let _ = writeln!(
        s,
        "| case | exact sector | CCG | CZ | CZ/CCG |\n|---|---:|---:|---:|---:|"
    );
    for a in [
        measurement_areas(
            &format!(
                "Figs. 1–3: y^r = {} m, r = ±{} m, b = ±{}°",
                meas.range, meas.range_noise, meas.bearing_noise_deg
            ),
            meas.range,
            meas.range_noise,
            meas.bearing_noise_deg,
        ),
        measurement_areas("AUV: 7.07 m, r = ±0.01 m, b = ±10°", 7.07, 0.01, 10.0),
        measurement_areas("drone: 7.07 m, r = ±0.01 m, b = ±30°", 7.07, 0.01, 30.0),
    ] {
        let _ = writeln!(
            s,
            "| {} | {:.4} | {:.4} | {:.4} | {:.2} |",
            a.case,
            a.sector,
            a.ccg,
            a.cz,
            a.cz / a.ccg
        );
    }
    s.push('\n');
    for sec in sections {
        s.push_str(sec);
    }
    s
}
