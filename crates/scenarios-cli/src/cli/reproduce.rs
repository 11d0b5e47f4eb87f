//! `scenarios reproduce`: both experiments, every figure.

use std::path::PathBuf;

use clap::Args;

use scenarios_cli::reproduce::{ReproduceOptions, reproduce as reproduce_all};
use scenarios_cli::terminal::Terminal;

use super::{BoxError, parse_count};

/// `scenarios reproduce`.
#[derive(Debug, Args)]
pub(super) struct ReproduceArgs {
    /// Output folder, created if missing; a relative path is relative to
    /// the current folder (`cargo xtask reproduce-figures` passes the
    /// repository's `figures/`)
    #[arg(long, value_name = "DIR", default_value = "figures")]
    out: PathBuf,
    /// Short runs: each file's `quick_steps`
    #[arg(long)]
    quick: bool,
    /// The AUV configuration (default: the built-in configs/auv.toml)
    #[arg(long, value_name = "FILE")]
    auv: Option<PathBuf>,
    /// The drone configuration (default: the built-in configs/drone.toml)
    #[arg(long, value_name = "FILE")]
    drone: Option<PathBuf>,
    /// Worker threads (default: `SCENARIOS_THREADS`, else one per core);
    /// the results do not depend on it
    #[arg(long, value_name = "N", value_parser = parse_count)]
    threads: Option<usize>,
}

/// Writes everything into `--out` and prints the folder.
pub(super) fn reproduce(args: ReproduceArgs) -> Result<(), BoxError> {
    let options = ReproduceOptions {
        out: args.out,
        quick: args.quick,
        auv: args.auv,
        drone: args.drone,
        threads: args.threads,
    };
    let mut terminal = Terminal::new();
    let report = reproduce_all(&options, &mut terminal);
    terminal.finish();
    let report = report?;
    let out = std::fs::canonicalize(&report.out).unwrap_or(report.out.clone());
    eprintln!(
        "wrote {} files in {:.1} s (AUV {:.1} s, drones {:.1} s)",
        report.files.len() + 1,
        report.seconds,
        report.auv.timing.total,
        report.drone.timing.total
    );
    println!("{}", out.display());
    Ok(())
}
