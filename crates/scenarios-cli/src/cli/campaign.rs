//! `scenarios campaign`: soundness sweeps, their shards and merges.

use std::path::PathBuf;

use clap::builder::PossibleValuesParser;
use clap::{Args, Subcommand};

use scenarios_cli::campaign::{
    CampaignOptions, ProgressMode, Report, Shard, SweepSpec, merge, run_campaign, shard_files,
};

use super::{BoxError, parse_count};

// `scenarios campaign`: the sweep's options, or a subcommand.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub(super) struct CampaignArgs {
    #[command(subcommand)]
    action: Option<Action>,
    #[command(flatten)]
    sweep: SweepArgs,
}

#[derive(Debug, Subcommand)]
enum Action {
    /// Merge shard outputs into DIR (runs.jsonl, summary.md, figure), with
    /// the same exit status
    Merge(MergeArgs),
    /// Print a preset as a TOML spec (a starting point for --spec)
    PrintSpec {
        /// The preset
        #[arg(value_name = "PRESET", value_parser = PossibleValuesParser::new(SweepSpec::PRESETS))]
        preset: String,
    },
}

/// The sweep: `--preset` or `--spec` (default: the `default` preset).
#[derive(Debug, Args)]
struct SpecArgs {
    /// A built-in sweep
    #[arg(long, value_name = "PRESET", conflicts_with = "spec",
          value_parser = PossibleValuesParser::new(SweepSpec::PRESETS))]
    preset: Option<String>,
    /// A sweep file (`scenarios campaign print-spec` prints the presets)
    #[arg(long, value_name = "FILE")]
    spec: Option<PathBuf>,
}

impl SpecArgs {
    fn sweep(&self) -> Result<Option<SweepSpec>, BoxError> {
        Ok(match (&self.preset, &self.spec) {
            (Some(p), _) => Some(SweepSpec::preset(p)?),
            (None, Some(f)) => Some(SweepSpec::from_file(f)?),
            (None, None) => None,
        })
    }
}

#[derive(Debug, Args)]
struct SweepArgs {
    #[command(flatten)]
    spec: SpecArgs,
    /// Output folder (default: ./campaign-<name of the sweep>)
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[command(flatten)]
    shard: ShardArgs,
    /// Worker threads, one run each (default: `SCENARIOS_THREADS`, else one
    /// per core)
    #[arg(long, value_name = "N", value_parser = parse_count)]
    jobs: Option<usize>,
    /// No progress
    #[arg(long, conflicts_with = "lines")]
    quiet: bool,
    /// Progress as plain lines even on a terminal
    #[arg(long)]
    lines: bool,
    /// Print the plan (configurations, skipped axis values) without running
    #[arg(long)]
    list: bool,
    /// Keep the runs already in DIR's runs file and make only the missing
    /// ones
    #[arg(long)]
    resume: bool,
}

/// Which shard to run: all jobs by default.
#[derive(Debug, Args)]
struct ShardArgs {
    /// Run only every n-th job from the i-th (0-based)
    #[arg(long, value_name = "i/n", value_parser = parse_shard,
          conflicts_with_all = ["shard_index", "shard_index_env", "shard_count"])]
    shard: Option<Shard>,
    /// This shard's index, 0-based (with --shard-count)
    #[arg(
        long,
        value_name = "I",
        requires = "shard_count",
        conflicts_with = "shard_index_env"
    )]
    shard_index: Option<usize>,
    /// Read this shard's index from the variable VAR (with --shard-count):
    /// SLURM_ARRAY_TASK_ID in a Slurm job array (--array=0-<N-1>),
    /// JOB_COMPLETION_INDEX in a Kubernetes Indexed Job
    #[arg(long, value_name = "VAR", requires = "shard_count")]
    shard_index_env: Option<String>,
    /// Number of shards (with --shard-index or --shard-index-env)
    #[arg(long, value_name = "N", value_parser = parse_count)]
    shard_count: Option<usize>,
}

impl ShardArgs {
    /// The selected shard ([`Shard::ALL`] without one).
    fn shard(&self) -> Result<Shard, BoxError> {
        Ok(
            match (
                self.shard,
                self.shard_index,
                &self.shard_index_env,
                self.shard_count,
            ) {
                (Some(shard), ..) => shard,
                (None, Some(i), None, Some(n)) => Shard::new(i, n)?,
                (None, None, Some(var), Some(n)) => Shard::from_env(var, n)?,
                (None, None, None, None) => Shard::ALL,
                _ => {
                    return Err("--shard-count needs --shard-index or --shard-index-env".into());
                }
            },
        )
    }
}

#[derive(Debug, Args)]
struct MergeArgs {
    /// The shards' JSON-lines files
    #[arg(
        value_name = "FILES",
        required_unless_present = "from",
        conflicts_with = "from"
    )]
    files: Vec<PathBuf>,
    /// Merge every shard's runs file in DIR (runs-i-of-n.jsonl, as shards
    /// sharing one --out write them); an error unless all n are there
    #[arg(long, value_name = "DIR")]
    from: Option<PathBuf>,
    /// Output folder
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// The sweep, for the skipped configurations of the summary (default:
    /// the preset named like the campaign, if any)
    #[command(flatten)]
    spec: SpecArgs,
}

/// `--shard i/n`.
fn parse_shard(text: &str) -> Result<Shard, String> {
    Shard::parse(text).map_err(|e| e.to_string())
}

/// The error returned when a campaign found failures: the runs and how to
/// reproduce them.
#[derive(Debug)]
struct CampaignFailed {
    report: Report,
}

impl std::fmt::Display for CampaignFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = &self.report;
        writeln!(
            f,
            "campaign failed: {} containment failures in {} runs, {} aborted runs (of {} runs); \
             see {}. Reproduce with:",
            r.failures,
            r.failed_runs,
            r.aborted,
            r.runs,
            r.summary.display()
        )?;
        for line in r.reproduce.iter().take(20) {
            writeln!(f, "  {line}")?;
        }
        if r.reproduce.len() > 20 {
            writeln!(f, "  … and {} more in the summary", r.reproduce.len() - 20)?;
        }
        Ok(())
    }
}

impl std::error::Error for CampaignFailed {}

/// Runs `scenarios campaign …`.
pub(super) fn campaign(args: CampaignArgs) -> Result<(), BoxError> {
    match args.action {
        Some(Action::Merge(m)) => {
            let files = match &m.from {
                Some(dir) => shard_files(dir)?,
                None => m.files,
            };
            let report = merge(&files, &m.out, m.spec.sweep()?.as_ref())?;
            finish(report)
        }
        Some(Action::PrintSpec { preset }) => {
            let spec = SweepSpec::preset(&preset)?;
            print!("{}", toml::to_string_pretty(&spec)?);
            Ok(())
        }
        None => sweep(args.sweep),
    }
}

fn sweep(args: SweepArgs) -> Result<(), BoxError> {
    let spec = match args.spec.sweep()? {
        Some(spec) => spec,
        None => SweepSpec::preset("default")?,
    };
    let shard = args.shard.shard()?;
    let plan = spec.plan()?;
    let mine = plan.jobs.iter().filter(|j| shard.contains(j.index)).count();
    eprintln!(
        "campaign `{}`: {} configurations, {} runs ({} in shard {}/{}), {} configurations skipped",
        spec.name,
        plan.configurations.len(),
        plan.jobs.len(),
        mine,
        shard.index,
        shard.count,
        plan.skipped.len()
    );
    let mut reasons: Vec<&str> = plan.skipped.iter().map(|s| s.reason.as_str()).collect();
    reasons.sort_unstable();
    reasons.dedup();
    for r in &reasons {
        let n = plan.skipped.iter().filter(|s| s.reason == *r).count();
        eprintln!("  skipped {n} configurations: {r}");
    }
    if args.list {
        for c in &plan.configurations {
            println!("{}", c.id);
        }
        return Ok(());
    }
    let progress = if args.quiet {
        ProgressMode::Quiet
    } else if args.lines {
        ProgressMode::Lines
    } else {
        ProgressMode::Auto
    };
    let report = run_campaign(
        &spec,
        &plan,
        &CampaignOptions {
            out: args
                .out
                .unwrap_or_else(|| PathBuf::from(format!("campaign-{}", spec.name))),
            shard,
            jobs: args.jobs.unwrap_or_else(scenarios::run::default_threads),
            progress,
            resume: args.resume,
        },
    )?;
    finish(report)
}

/// Prints the outcome; an error if any run failed or aborted.
fn finish(report: Report) -> Result<(), BoxError> {
    eprintln!(
        "campaign: {} runs, {} node-slots checked, {} failures, {} aborted",
        report.runs, report.node_slots, report.failures, report.aborted
    );
    println!("{}", report.summary.display());
    if report.passed() {
        Ok(())
    } else {
        Err(Box::new(CampaignFailed { report }))
    }
}
