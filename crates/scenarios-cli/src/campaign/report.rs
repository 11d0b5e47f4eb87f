//! The report of a campaign (or a shard, or a merge): `summary.md`, the
//! area-distribution figure `areas.{svg,png}` with its CSV, and one TOML per
//! failing run under `failing/` with the `scenarios run` line that
//! reproduces it.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use scenarios::error::{Result, ScenarioError};
use scenarios_plot::plot::{AreaFigure, LegendPosition, Rgb, YScale, style};

use super::hms;
use super::record::RunRecord;
use super::spec::Shard;

/// What a report found.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Runs recorded.
    pub runs: usize,
    /// Runs planned in the whole campaign.
    pub jobs_total: usize,
    /// Node-slots checked, over all variants.
    pub node_slots: usize,
    /// Containment checks, over all variants.
    pub checks: usize,
    /// Failed containment checks.
    pub failures: usize,
    /// Runs with at least one failed check.
    pub failed_runs: usize,
    /// Runs that stopped with an error.
    pub aborted: usize,
    /// One `scenarios run …` line per failed or aborted run.
    pub reproduce: Vec<String>,
    /// `summary.md`.
    pub summary: PathBuf,
    /// The files written (summary, figure, CSV, failing configs).
    pub files: Vec<PathBuf>,
}

impl Report {
    /// Whether every check passed and no run aborted.
    pub fn passed(&self) -> bool {
        self.failures == 0 && self.aborted == 0
    }
}

#[derive(Default, Clone)]
struct Tally {
    runs: usize,
    node_slots: usize,
    checks: usize,
    failures: usize,
    failed_runs: usize,
    aborted: usize,
    undecided: usize,
    faults: usize,
    desync: usize,
    beyond_bounds: usize,
    areas: Vec<f64>,
}

impl Tally {
    fn add(&mut self, r: &RunRecord) {
        self.runs += 1;
        self.aborted += usize::from(r.aborted);
        self.failed_runs += usize::from(!r.aborted && r.failures() > 0);
        self.beyond_bounds += usize::from(r.within_bounds() == Some(false));
        for v in &r.variants {
            self.node_slots += v.node_slots;
            self.checks += v.checks;
            self.failures += v.failures;
            self.undecided += v.undecided;
            self.faults += v.faults;
            self.desync += usize::from(!v.synchronized);
        }
        // The driving observer's area.
        if let Some(a) = r.variants.first().and_then(|v| v.mean_own_area) {
            self.areas.push(a);
        }
    }

    fn row(&self, label: &str) -> String {
        let mut a = self.areas.clone();
        a.sort_by(f64::total_cmp);
        format!(
            "| {label} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            self.runs,
            self.node_slots,
            self.failures,
            self.aborted,
            self.faults,
            self.desync,
            fmt_area(quantile(&a, 0.5)),
            fmt_area(a.last().copied()),
        )
    }
}

const TABLE_HEAD: &str = "| runs | node-slots | failures | aborted | faults | desync | median area [m²] | max area [m²] |\n";
const TABLE_RULE: &str = "|---:|---:|---:|---:|---:|---:|---:|---:|\n";

fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted.get(i).copied()
}

fn fmt_area(a: Option<f64>) -> String {
    match a {
        Some(a) if a >= 100.0 => format!("{a:.0}"),
        Some(a) if a >= 0.01 => format!("{a:.3}"),
        Some(a) => format!("{a:.2e}"),
        None => "–".into(),
    }
}

/// A CSV field, quoted if it holds a comma, quote or newline (RFC 4180).
fn csv_field(f: &str) -> String {
    if f.contains([',', '"', '\n']) {
        format!("\"{}\"", f.replace('"', "\"\""))
    } else {
        f.to_string()
    }
}

/// A file-name-safe slug of a configuration id.
fn slug(id: &str) -> String {
    let s: String = id
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    s.chars().take(120).collect()
}

const PALETTE: [Rgb; 10] = [
    style::CCG,
    style::CZ,
    style::NON_COOPERATIVE,
    style::FIRE,
    Rgb(148, 103, 189),
    Rgb(140, 86, 75),
    Rgb(227, 119, 194),
    Rgb(127, 127, 127),
    Rgb(188, 189, 34),
    Rgb(23, 190, 207),
];

/// Writes the report of `records` into `out`.
///
/// `skipped` lists `(configuration, reason, runs)` not made; `wall` the
/// campaign's wall time if known; `shard` and `jobs_total` describe what
/// part of the campaign the records are.
///
/// # Errors
/// [`ScenarioError::Io`] if a file cannot be written; figure errors.
pub fn write_report(
    out: &Path,
    name: &str,
    records: &[RunRecord],
    skipped: &[(String, String, u64)],
    wall: Option<f64>,
    shard: Shard,
    jobs_total: usize,
) -> Result<Report> {
    std::fs::create_dir_all(out).map_err(|e| ScenarioError::io(out, e))?;
    let mut files = Vec::new();
    let t = Tallies::of(records);
    // Failing runs: their configuration and the command that reproduces them.
    let mut reproduce = Vec::new();
    let mut failing_md = String::new();
    let failing: Vec<&RunRecord> = records.iter().filter(|r| r.failed()).collect();
    if !failing.is_empty() {
        let dir = out.join("failing");
        std::fs::create_dir_all(&dir).map_err(|e| ScenarioError::io(&dir, e))?;
        for r in &failing {
            failing_run(&dir, r, &mut files, &mut failing_md, &mut reproduce)?;
        }
    }
    let per_config = t.by_config.len() <= PALETTE.len();
    let figure_line = area_figure(out, name, records, per_config, failing.len(), &mut files)?;

    let mut md = String::new();
    let all = &t.all;
    let times = wall.map(|w| (w, records.iter().map(|r| r.seconds).sum()));
    write_totals(&mut md, name, shard, all, jobs_total, times, skipped);
    let _ = writeln!(md, "{figure_line}\n");
    write_tables(&mut md, &t);
    let _ = writeln!(md, "\n## Failures and aborted runs\n");
    if failing_md.is_empty() {
        let _ = writeln!(md, "None.");
    } else {
        md.push_str(&failing_md);
    }
    write_skipped(&mut md, skipped);
    let summary = out.join("summary.md");
    std::fs::write(&summary, md).map_err(|e| ScenarioError::io(&summary, e))?;
    files.insert(0, summary.clone());
    Ok(Report {
        runs: all.runs,
        jobs_total,
        node_slots: all.node_slots,
        checks: all.checks,
        failures: all.failures,
        failed_runs: all.failed_runs,
        aborted: all.aborted,
        reproduce,
        summary,
        files,
    })
}

/// The tallies of a report: all runs, per observer, per axis value, per
/// configuration.
struct Tallies {
    all: Tally,
    by_variant: BTreeMap<String, Tally>,
    by_axis: BTreeMap<String, BTreeMap<String, Tally>>,
    by_config: BTreeMap<String, Tally>,
}

impl Tallies {
    fn of(records: &[RunRecord]) -> Tallies {
        let mut all = Tally::default();
        let mut by_variant: BTreeMap<String, Tally> = BTreeMap::new();
        let mut by_axis: BTreeMap<String, BTreeMap<String, Tally>> = BTreeMap::new();
        let mut by_config: BTreeMap<String, Tally> = BTreeMap::new();
        for r in records {
            all.add(r);
            by_config.entry(r.config.clone()).or_default().add(r);
            let mut axis_values: Vec<(String, String)> = vec![
                ("base".into(), r.base.clone()),
                ("noise".into(), r.noise_mode.clone()),
            ];
            axis_values.extend(r.axes.iter().map(|(a, v)| (a.clone(), format!("{v}"))));
            for (a, v) in axis_values {
                by_axis.entry(a).or_default().entry(v).or_default().add(r);
            }
            for v in &r.variants {
                let t = by_variant.entry(v.variant.clone()).or_default();
                t.runs += 1;
                t.node_slots += v.node_slots;
                t.checks += v.checks;
                t.failures += v.failures;
                t.failed_runs += usize::from(v.failures > 0);
                t.faults += v.faults;
                t.desync += usize::from(!v.synchronized);
                if let Some(a) = v.mean_own_area {
                    t.areas.push(a);
                }
            }
        }
        Tallies {
            all,
            by_variant,
            by_axis,
            by_config,
        }
    }
}

/// What went wrong in a failing run: the error of an aborted run, or per
/// observer the failed checks and the first failure.
fn failure_text(r: &RunRecord) -> String {
    if r.aborted {
        format!("aborted: {}", r.error.as_deref().unwrap_or("?"))
    } else {
        r.variants
            .iter()
            .filter(|v| v.failures > 0)
            .map(|v| {
                let first = v
                    .first_failure
                    .map(|f| {
                        format!(
                            ", first at k = {} on node {} ({})",
                            f.k,
                            f.node,
                            if f.own_position {
                                "own set"
                            } else {
                                "fleet set"
                            }
                        )
                    })
                    .unwrap_or_default();
                format!(
                    "{}: {} of {} checks failed{first}",
                    v.variant, v.failures, v.checks
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// The line of one failing run in `summary.md` and in the returned
/// report, with the `scenarios run` command that reproduces it (its
/// configuration written into `dir`).
fn failing_run(
    dir: &Path,
    r: &RunRecord,
    files: &mut Vec<PathBuf>,
    failing_md: &mut String,
    reproduce: &mut Vec<String>,
) -> Result<()> {
    let what = failure_text(r);
    let cmd = match &r.repro_toml {
        Some(toml) => {
            let path = dir.join(format!("{}-seed{}.toml", slug(&r.config), r.seed));
            std::fs::write(&path, toml).map_err(|e| ScenarioError::io(&path, e))?;
            files.push(path.clone());
            format!(
                "scenarios run --config {} --seed {} --steps {}",
                path.display(),
                r.seed,
                r.steps
            )
        }
        None => format!(
            "(no configuration stored) config `{}`, seed {}",
            r.config, r.seed
        ),
    };
    let bounds = match r.within_bounds() {
        Some(false) => format!(
            " — note: true disturbance {:.4} m exceeded the bound {} m",
            r.max_tracking_error.unwrap_or(f64::NAN),
            r.w_max
        ),
        _ => String::new(),
    };
    let _ = writeln!(
        failing_md,
        "- `{}` seed {}: {what}{bounds}\n  `{cmd}`",
        r.config, r.seed
    );
    reproduce.push(format!(
        "{} seed {}: {what}{bounds}\n    {cmd}",
        r.config, r.seed
    ));
    Ok(())
}

/// `areas.csv` and the figure `areas.{svg,png}`: the distribution (quantile
/// function) of the mean own-set area per run, per configuration (or per
/// base and observer if there are many); returns the summary's line about
/// the figure.
fn area_figure(
    out: &Path,
    name: &str,
    records: &[RunRecord],
    per_config: bool,
    failing: usize,
    files: &mut Vec<PathBuf>,
) -> Result<String> {
    let mut groups: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    let mut failed_areas = Vec::new();
    let mut csv_rows = Vec::new();
    for r in records {
        for (vi, v) in r.variants.iter().enumerate() {
            let Some(a) = v.mean_own_area else { continue };
            csv_rows.push(vec![
                r.config.clone(),
                r.seed.to_string(),
                v.variant.clone(),
                format!("{a}"),
                v.failures.to_string(),
            ]);
            if v.failures > 0 {
                failed_areas.push(a);
            }
            let key = if per_config {
                if vi > 0 {
                    continue;
                }
                format!("{} ({})", r.config, v.variant)
            } else {
                format!("{} {}", r.base, v.variant)
            };
            if a.is_finite() && a > 0.0 {
                groups.entry(key).or_default().push(a);
            }
        }
    }
    let csv = out.join("areas.csv");
    let mut text = String::from("config,seed,variant,mean_own_area_m2,failures\n");
    for row in &csv_rows {
        let fields: Vec<String> = row.iter().map(|f| csv_field(f)).collect();
        text.push_str(&fields.join(","));
        text.push('\n');
    }
    std::fs::write(&csv, text).map_err(|e| ScenarioError::io(&csv, e))?;
    files.push(csv);
    let mut figure_line = String::from("(no areas computed: no figure)");
    if !groups.is_empty() {
        let title = if failing == 0 {
            format!("Campaign `{name}`: mean own-set area per run, 0 failures")
        } else {
            format!(
                "Campaign `{name}`: mean own-set area per run, {} failed or aborted run{}",
                failing,
                if failing == 1 { "" } else { "s" }
            )
        };
        let mut fig = AreaFigure::new(title);
        fig.axis_labels("fraction of runs (quantile)", "mean own-set area [m²]")
            .size(1200, 800)
            .legend(LegendPosition::Best)
            .y_scale(YScale::Log);
        let curve = |mut v: Vec<f64>| -> Vec<(f64, f64)> {
            v.sort_by(f64::total_cmp);
            let n = v.len();
            v.into_iter()
                .enumerate()
                .map(|(i, a)| {
                    let x = if n == 1 {
                        0.5
                    } else {
                        i as f64 / (n - 1) as f64
                    };
                    (x, a)
                })
                .collect()
        };
        for (i, (label, areas)) in groups.into_iter().enumerate() {
            fig.curve(&label, PALETTE[i % PALETTE.len()], curve(areas));
        }
        failed_areas.retain(|a| a.is_finite() && *a > 0.0);
        if !failed_areas.is_empty() {
            fig.curve("runs with failures", style::TRAJECTORY, curve(failed_areas));
        }
        let stem = out.join("areas");
        let (svg, png) = fig
            .write_svg_png(&stem)
            .map_err(|e| ScenarioError::io(&stem, std::io::Error::other(e.to_string())))?;
        figure_line = "![own-set areas](areas.png) (`areas.svg`, data in `areas.csv`)".into();
        files.push(svg);
        files.push(png);
    }
    Ok(figure_line)
}

/// The head of `summary.md`: the campaign, the shard, the totals; `times`
/// the wall time and the run time summed over workers, if known.
fn write_totals(
    md: &mut String,
    name: &str,
    shard: Shard,
    all: &Tally,
    jobs_total: usize,
    times: Option<(f64, f64)>,
    skipped: &[(String, String, u64)],
) {
    let _ = writeln!(md, "# Campaign `{name}`\n");
    if shard.count > 1 {
        let _ = writeln!(
            md,
            "Shard {}/{} (jobs j with j mod {} = {}).\n",
            shard.index, shard.count, shard.count, shard.index
        );
    }
    let _ = writeln!(
        md,
        "- runs: **{}** of {} planned in the whole campaign",
        all.runs, jobs_total
    );
    let _ = writeln!(
        md,
        "- node-slots checked: **{}** ({} containment checks: fleet set and own set, every node, every slot, every observer)",
        all.node_slots, all.checks
    );
    let _ = writeln!(
        md,
        "- containment failures: **{}** checks in **{}** runs",
        all.failures, all.failed_runs
    );
    let _ = writeln!(
        md,
        "- containment undecided: {} checks (the truth within the solver's tolerance of the set's \
         boundary, neither `Inside` nor `Outside`: expected where noise and disturbance sit at \
         their bounds)",
        all.undecided
    );
    let _ = writeln!(md, "- aborted runs: **{}**", all.aborted);
    let _ = writeln!(md, "- faults (skipped updates): {}", all.faults);
    let _ = writeln!(
        md,
        "- observer fleets not bit-identical at every slot: {} (expected only on lossy links, \
         where the loss-tolerant mode resynchronizes; on a perfect link any count is a failure \
         of the paper's synchronization)",
        all.desync
    );
    if all.beyond_bounds > 0 {
        let _ = writeln!(
            md,
            "- runs whose true disturbance (tracking error) exceeded the observer's bound: {}",
            all.beyond_bounds
        );
    }
    if let Some((w, cpu)) = times {
        let _ = writeln!(
            md,
            "- wall time: {} ({} of run time summed over workers)",
            hms(w),
            hms(cpu)
        );
    }
    let skipped_runs: u64 = skipped.iter().map(|s| s.2).sum();
    if !skipped.is_empty() {
        let _ = writeln!(
            md,
            "- skipped: {} configurations ({} runs), see below",
            skipped.len(),
            skipped_runs
        );
    }
    let _ = writeln!(
        md,
        "\nAreas are the mean outer area of the own-position sets over the vehicles and the slots `k ≥ 1` \
         with areas, per run; tables use the driving (first) observer.\n"
    );
}

/// The tables per observer, per axis value and per configuration.
fn write_tables(md: &mut String, t: &Tallies) {
    let _ = writeln!(md, "## Per observer\n");
    let _ = write!(md, "| observer {TABLE_HEAD}|---{TABLE_RULE}");
    for (v, t) in &t.by_variant {
        md.push_str(&t.row(v));
    }
    let _ = writeln!(md, "\n## Per axis\n");
    for (axis, values) in &t.by_axis {
        let _ = write!(md, "### `{axis}`\n\n| value {TABLE_HEAD}|---{TABLE_RULE}");
        // Numbers in numeric order (5 before 30), labels after them.
        let mut values: Vec<(&String, &Tally)> = values.iter().collect();
        values.sort_by(|a, b| match (a.0.parse::<f64>(), b.0.parse::<f64>()) {
            (Ok(x), Ok(y)) => x.total_cmp(&y),
            (Ok(_), Err(_)) => std::cmp::Ordering::Less,
            (Err(_), Ok(_)) => std::cmp::Ordering::Greater,
            (Err(_), Err(_)) => a.0.cmp(b.0),
        });
        for (v, t) in values {
            md.push_str(&t.row(v));
        }
        md.push('\n');
    }
    let _ = writeln!(md, "## Per configuration\n");
    let _ = write!(md, "| configuration {TABLE_HEAD}|---{TABLE_RULE}");
    for (c, t) in &t.by_config {
        md.push_str(&t.row(&format!("`{c}`")));
    }
}

/// The configurations not run, grouped by reason.
fn write_skipped(md: &mut String, skipped: &[(String, String, u64)]) {
    if !skipped.is_empty() {
        let _ = writeln!(md, "\n## Skipped\n");
        let mut reasons: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
        for (id, reason, _) in skipped {
            reasons.entry(reason).or_default().push(id);
        }
        for (reason, ids) in reasons {
            let _ = writeln!(
                md,
                "- {} configurations: {reason}\n  (e.g. `{}`)",
                ids.len(),
                ids[0]
            );
        }
    }
}
