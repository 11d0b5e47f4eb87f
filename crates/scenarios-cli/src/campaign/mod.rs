//! `scenarios campaign`: sweeps of configurations and seeds that check the
//! observers' soundness at scale.
//!
//! * [`spec`]: what is swept ([`SweepSpec`], [`Axis`], [`NoiseMode`]), the
//!   presets `ci`, `default` and `large`, and the [`Plan`] of jobs;
//! * [`record`]: the JSON line written per run ([`RunRecord`]);
//! * [`report`]: `summary.md`, the area-distribution figure, the failing
//!   configurations and the reproduce commands;
//!
//! The command line (`scenarios campaign`) is the binary's.
//!
//! A campaign runs its jobs (one job = one `run::run` of one configuration
//! and seed, single-threaded) on `jobs` scoped worker threads, writes one
//! JSON line per finished run (flushed, so a killed shard keeps what it
//! did), and then its report. Shards (`--shard i/n`, or the index from an
//! environment variable, [`Shard`]) take every n-th job and may share one
//! output folder; [`merge`] joins their outputs ([`shard_files`] finds them
//! all) and writes the report of the whole.
//!
//! Campaign runs compute areas only every `area_stride` slots and draw no
//! set polygons: containment is what matters, plus the mean own-set area.
//!
//! # Noise modes and loss
//! * [`NoiseMode::Extremes`] draws every range and bearing error at one end of
//!   its interval, every position error on its circle and every drone
//!   disturbance at a corner of its box (`coopnav_sim::NoiseMode::Extremes`,
//!   `vehicles::DisturbancePattern::Corners`). The Medusa's disturbance is its
//!   own tracking error, recorded per run and compared with the bound.
//! * [`NoiseMode::Push`] pushes one vehicle the same way every slot: its
//!   drone disturbance at one fixed corner and every measurement involving it
//!   at fixed ends of its noise intervals (`coopnav_sim::NoiseMode::Push`).
//! * [`Axis::Loss`] sets independent loss on every link; any `p > 0` runs the
//!   loss-tolerant mode.
//!
//! Each configuration's file carries its noise mode (`[noise]`,
//! [`scenarios::config::NoiseMode`]), so the `failing/*.toml` of a failed run
//! and its `scenarios run --config … --seed … --steps …` line reproduce the
//! run without the campaign's spec.

pub mod record;
pub mod report;
pub mod spec;

use std::collections::BTreeMap;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Instant;

pub use record::{RunRecord, VariantRecord, read_records};
pub use report::{Report, write_report};
pub use spec::{Axis, AxisSpec, NoiseMode, Plan, SeedSpec, Shard, SweepSpec};

use scenarios::error::{Result, ScenarioError};
use scenarios::run::{RunOptions, run};

/// How to run a campaign.
#[derive(Debug, Clone, PartialEq)]
pub struct CampaignOptions {
    /// Output directory (JSON lines, summary, figure, failing configs).
    pub out: PathBuf,
    /// This shard.
    pub shard: Shard,
    /// Worker threads (one run each at a time).
    pub jobs: usize,
    /// Progress display.
    pub progress: ProgressMode,
    /// Keep the runs already in this shard's runs file (of the same
    /// campaign) and make only the missing ones: a preempted or stopped
    /// campaign goes on where it stopped.
    pub resume: bool,
}

/// How progress is shown on stderr.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProgressMode {
    /// A bar redrawn in place on a terminal, plain lines otherwise.
    Auto,
    /// Plain lines (about every 5 % or 10 s).
    Lines,
    /// Nothing.
    Quiet,
}

/// The file name of a shard's JSON lines (`runs.jsonl` for the whole).
pub fn runs_file_name(shard: Shard) -> String {
    if shard.count == 1 {
        "runs.jsonl".into()
    } else {
        format!("runs-{}-of-{}.jsonl", shard.index, shard.count)
    }
}

/// Where a shard writes its report: `out` for the whole campaign,
/// `out/shard-i-of-n/` for shard `i` of `n` (so the shards of a job array can
/// share one `--out`, each with its own runs file and report).
pub fn report_dir(out: &Path, shard: Shard) -> PathBuf {
    if shard.count == 1 {
        out.to_path_buf()
    } else {
        out.join(format!("shard-{}-of-{}", shard.index, shard.count))
    }
}

/// The shard of a runs file name (`runs-i-of-n.jsonl`), if it is one.
fn shard_of_file_name(name: &str) -> Option<Shard> {
    let rest = name.strip_prefix("runs-")?.strip_suffix(".jsonl")?;
    let (i, n) = rest.split_once("-of-")?;
    Shard::new(i.parse().ok()?, n.parse().ok()?).ok()
}

/// The runs files of every shard in `dir` (`runs-i-of-n.jsonl`, as the
/// shards of one `--out` write them), in shard order.
///
/// # Errors
/// [`ScenarioError::Usage`] if `dir` holds no shard file, files of
/// different shard counts, or not every shard `0..n` (the missing ones are
/// named: a job array's task that failed or has not finished);
/// [`ScenarioError::Io`] if `dir` cannot be read.
pub fn shard_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut found: BTreeMap<usize, PathBuf> = BTreeMap::new();
    let mut count: Option<usize> = None;
    for entry in std::fs::read_dir(dir).map_err(|e| ScenarioError::io(dir, e))? {
        let entry = entry.map_err(|e| ScenarioError::io(dir, e))?;
        let name = entry.file_name();
        let Some(shard) = shard_of_file_name(&name.to_string_lossy()) else {
            continue;
        };
        match count {
            Some(n) if n != shard.count => {
                return Err(ScenarioError::Usage(format!(
                    "campaign merge --from {}: runs files of {n} and of {} shards",
                    dir.display(),
                    shard.count
                )));
            }
            _ => count = Some(shard.count),
        }
        found.insert(shard.index, entry.path());
    }
    let Some(count) = count else {
        return Err(ScenarioError::Usage(format!(
            "campaign merge --from {}: no runs-i-of-n.jsonl files",
            dir.display()
        )));
    };
    let missing: Vec<String> = (0..count)
        .filter(|i| !found.contains_key(i))
        .map(|i| i.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(ScenarioError::Usage(format!(
            "campaign merge --from {}: shards {} of {count} are missing",
            dir.display(),
            missing.join(", ")
        )));
    }
    Ok(found.into_values().collect())
}

/// Campaign progress on stderr: an `indicatif` bar on a terminal
/// ([`ProgressMode::Auto`]), otherwise plain lines about every 5 % or 10 s.
struct CampaignProgress {
    total: usize,
    mode: ProgressMode,
    bar: Option<indicatif::ProgressBar>,
    start: Instant,
    last_line: Instant,
    last_pct: usize,
}

impl CampaignProgress {
    fn new(total: usize, mode: ProgressMode) -> CampaignProgress {
        let tty = mode == ProgressMode::Auto && std::io::stderr().is_terminal();
        CampaignProgress {
            total,
            mode,
            bar: (tty && total > 0).then(|| run_bar(total)),
            start: Instant::now(),
            last_line: Instant::now(),
            last_pct: 0,
        }
    }

    fn update(&mut self, done: usize, failed: usize) {
        if self.mode == ProgressMode::Quiet || self.total == 0 {
            return;
        }
        if let Some(bar) = &self.bar {
            bar.set_position(done as u64);
            bar.set_message(format!("{failed} failed or aborted"));
            if done == self.total {
                bar.finish();
            }
            return;
        }
        let elapsed = self.start.elapsed().as_secs_f64();
        let eta = if done > 0 {
            elapsed / done as f64 * (self.total - done) as f64
        } else {
            0.0
        };
        let pct = done * 100 / self.total;
        if done == self.total
            || pct >= self.last_pct + 5
            || self.last_line.elapsed().as_secs() >= 10
        {
            eprintln!(
                "campaign: {done}/{} runs, {failed} failed or aborted, {} elapsed, ETA {}",
                self.total,
                hms(elapsed),
                hms(eta)
            );
            self.last_pct = pct;
            self.last_line = Instant::now();
        }
    }
}

/// The bar of a campaign: `[#####-----]  42% 42/100 runs, 0 failed or
/// aborted, 1m elapsed, ETA 2m`.
fn run_bar(total: usize) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "[{bar:30}] {percent:>3}% {pos}/{len} runs, {msg}, {elapsed} elapsed, ETA {eta}",
    ) {
        bar.set_style(style.progress_chars("#>-"));
    }
    bar
}

/// `1h02m03s`, `4m05s`, `6s`.
pub fn hms(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    match (s / 3600, (s / 60) % 60, s % 60) {
        (0, 0, s) => format!("{s}s"),
        (0, m, s) => format!("{m}m{s:02}s"),
        (h, m, s) => format!("{h}h{m:02}m{s:02}s"),
    }
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into())
}

/// The records of a stopped attempt's runs file: as [`read_records`], but a
/// last line cut off by the stop is dropped (its run is made again).
fn read_resumable(path: &Path) -> Result<Vec<RunRecord>> {
    let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::io(path, e))?;
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    let mut out = Vec::with_capacity(lines.len());
    for (n, line) in lines.iter().enumerate() {
        match serde_json::from_str::<RunRecord>(line) {
            Ok(rec) => out.push(rec),
            Err(_) if n + 1 == lines.len() && !text.ends_with('\n') => {}
            Err(e) => {
                return Err(ScenarioError::Parse {
                    path: path.to_path_buf(),
                    message: format!("line {}: not a campaign record: {e}", n + 1),
                });
            }
        }
    }
    Ok(out)
}

/// Runs the jobs of `plan` in `options.shard`, writing
/// `options.out/<runs file>` ([`runs_file_name`]) and the report (into
/// [`report_dir`]).
///
/// Runs that fail are recorded (`aborted`, with the error; a panic inside a
/// run is caught and recorded the same way), not returned as errors.
///
/// # Errors
/// [`ScenarioError::Io`] if the output cannot be written; report errors.
pub fn run_campaign(spec: &SweepSpec, plan: &Plan, options: &CampaignOptions) -> Result<Report> {
    let out = &options.out;
    std::fs::create_dir_all(out).map_err(|e| ScenarioError::io(out, e))?;
    let total = plan.jobs.len();
    let path = out.join(runs_file_name(options.shard));
    let done = kept_runs(spec, total, options, &path)?;
    let jobs: Vec<&spec::Job> = plan
        .jobs
        .iter()
        .filter(|j| options.shard.contains(j.index) && !done.iter().any(|d| d.job == j.index))
        .collect();
    let file = std::fs::File::create(&path).map_err(|e| ScenarioError::io(&path, e))?;
    let mut writer = std::io::BufWriter::new(file);
    // The kept runs first, rewritten whole (a torn last line of the stopped
    // attempt was dropped by `read_resumable`).
    for rec in &done {
        let line = serde_json::to_string(rec).map_err(|e| ScenarioError::Usage(e.to_string()))?;
        writeln!(writer, "{line}").map_err(|e| ScenarioError::io(&path, e))?;
    }
    writer.flush().map_err(|e| ScenarioError::io(&path, e))?;
    let start = Instant::now();
    let mut records: Vec<RunRecord> = Vec::with_capacity(jobs.len() + done.len());
    records.extend(done);
    run_jobs(spec, plan, &jobs, options, &path, &mut writer, &mut records)?;
    let wall = start.elapsed().as_secs_f64();
    records.sort_by_key(|r| r.job);
    let skipped = plan
        .skipped
        .iter()
        .map(|s| (s.id.clone(), s.reason.clone(), s.runs))
        .collect::<Vec<_>>();
    write_report(
        &report_dir(out, options.shard),
        &spec.name,
        &records,
        &skipped,
        Some(wall),
        options.shard,
        total,
    )
}

/// With `--resume`, the runs of this shard that an earlier, stopped attempt
/// wrote to `path` (each job once); none otherwise.
///
/// # Errors
/// [`ScenarioError::Usage`] if `path` holds runs of another campaign;
/// read errors.
fn kept_runs(
    spec: &SweepSpec,
    total: usize,
    options: &CampaignOptions,
    path: &Path,
) -> Result<Vec<RunRecord>> {
    let mut done: Vec<RunRecord> = Vec::new();
    if !(options.resume && path.exists()) {
        return Ok(done);
    }
    for rec in read_resumable(path)? {
        if rec.campaign != spec.name || rec.jobs_total != total {
            return Err(ScenarioError::Usage(format!(
                "campaign --resume: {} holds runs of another campaign (`{}`, {} jobs)",
                path.display(),
                rec.campaign,
                rec.jobs_total
            )));
        }
        if options.shard.contains(rec.job) && !done.iter().any(|d| d.job == rec.job) {
            done.push(rec);
        }
    }
    Ok(done)
}

/// One job: its configuration with the job's seed, single-threaded, no set
/// polygons; an error or a panic becomes an aborted record.
fn run_job(spec: &SweepSpec, plan: &Plan, job: &spec::Job) -> RunRecord {
    let conf = &plan.configurations[job.configuration];
    let t0 = Instant::now();
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut cfg = conf.cfg.clone();
        cfg.seed = job.seed;
        let mut opts = RunOptions::from_config(&cfg, false);
        opts.threads = 1;
        opts.set_step = None;
        run(&cfg, &opts, &mut |_| {}).map_err(|e| e.to_string())
    }))
    .unwrap_or_else(|p| Err(format!("panic: {}", panic_message(p.as_ref()))));
    RunRecord::new(
        &spec.name,
        plan.jobs.len(),
        job,
        conf,
        outcome,
        t0.elapsed().as_secs_f64(),
    )
}

/// Runs `jobs` on `options.jobs` scoped workers, writing each record to
/// `writer` (flushed, so a killed shard keeps what it did) as it arrives
/// and collecting it into `records`.
///
/// # Errors
/// [`ScenarioError::Io`] if a record cannot be written (the workers then
/// take no new job and finish their current run).
fn run_jobs(
    spec: &SweepSpec,
    plan: &Plan,
    jobs: &[&spec::Job],
    options: &CampaignOptions,
    path: &Path,
    writer: &mut impl Write,
    records: &mut Vec<RunRecord>,
) -> Result<()> {
    let next = AtomicUsize::new(0);
    let workers = options.jobs.max(1).min(jobs.len().max(1));
    let (tx, rx) = mpsc::channel::<RunRecord>();
    let write_error: Mutex<Option<ScenarioError>> = Mutex::new(None);
    std::thread::scope(|scope| {
        for _ in 0..workers {
            let tx = tx.clone();
            let next = &next;
            scope.spawn(move || {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = jobs.get(i) else { break };
                    if tx.send(run_job(spec, plan, job)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        let mut bar = CampaignProgress::new(jobs.len(), options.progress);
        bar.update(0, 0);
        let mut fresh = 0;
        let mut failed = 0;
        for rec in rx {
            failed += usize::from(rec.failed());
            let line = serde_json::to_string(&rec).map_err(|e| e.to_string());
            let res = line.and_then(|l| {
                writeln!(writer, "{l}")
                    .and_then(|()| writer.flush())
                    .map_err(|e| e.to_string())
            });
            if let Err(e) = res {
                if let Ok(mut w) = write_error.lock() {
                    w.get_or_insert(ScenarioError::io(path, std::io::Error::other(e)));
                }
                // Stop handing out jobs; workers finish their current run.
                next.store(usize::MAX / 2, Ordering::Relaxed);
            }
            records.push(rec);
            fresh += 1;
            bar.update(fresh, failed);
        }
    });
    match write_error.into_inner().ok().flatten() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// Merges shard outputs (JSON lines) into `out`: `runs.jsonl` with every
/// record in job order, and the report of the whole campaign.
///
/// `spec` (or, without it, the preset named like the campaign, if any)
/// supplies the skipped configurations for the summary.
///
/// # Errors
/// [`ScenarioError::Usage`] for no files, records of different campaigns,
/// the same job twice with different results, or a `spec` of another name;
/// read and write errors.
pub fn merge(files: &[PathBuf], out: &Path, spec: Option<&SweepSpec>) -> Result<Report> {
    if files.is_empty() {
        return Err(ScenarioError::Usage(
            "campaign merge: give at least one JSON-lines file".into(),
        ));
    }
    let mut by_job: BTreeMap<usize, RunRecord> = BTreeMap::new();
    let mut name: Option<String> = None;
    let mut total = 0usize;
    for f in files {
        for rec in read_records(f)? {
            match &name {
                None => name = Some(rec.campaign.clone()),
                Some(n) if *n != rec.campaign => {
                    return Err(ScenarioError::Usage(format!(
                        "campaign merge: {} holds runs of campaign `{}`, others of `{n}`",
                        f.display(),
                        rec.campaign
                    )));
                }
                Some(_) => {}
            }
            total = total.max(rec.jobs_total);
            if by_job.get(&rec.job).is_some_and(|prev| *prev != rec) {
                return Err(ScenarioError::Usage(format!(
                    "campaign merge: job {} appears twice with different results ({})",
                    rec.job,
                    f.display()
                )));
            }
            by_job.insert(rec.job, rec);
        }
    }
    let name = name
        .ok_or_else(|| ScenarioError::Usage("campaign merge: the files hold no records".into()))?;
    std::fs::create_dir_all(out).map_err(|e| ScenarioError::io(out, e))?;
    let path = out.join("runs.jsonl");
    let mut text = String::new();
    for rec in by_job.values() {
        let line = serde_json::to_string(rec)
            .map_err(|e| ScenarioError::io(&path, std::io::Error::other(e)))?;
        text.push_str(&line);
        text.push('\n');
    }
    std::fs::write(&path, text).map_err(|e| ScenarioError::io(&path, e))?;
    let records: Vec<RunRecord> = by_job.into_values().collect();
    let spec = match spec {
        Some(s) if s.name != name => {
            return Err(ScenarioError::Usage(format!(
                "campaign merge: the spec is `{}`, the records are of `{name}`",
                s.name
            )));
        }
        Some(s) => Some(s.clone()),
        None => SweepSpec::preset(&name).ok(),
    };
    let skipped: Vec<(String, String, u64)> = match spec.map(|s| s.plan()) {
        Some(Ok(plan)) => plan
            .skipped
            .into_iter()
            .map(|s| (s.id, s.reason, s.runs))
            .collect(),
        _ => Vec::new(),
    };
    write_report(out, &name, &records, &skipped, None, Shard::ALL, total)
}
