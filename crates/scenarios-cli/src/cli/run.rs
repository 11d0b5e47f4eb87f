//! `scenarios run`, `check` and `print-config`: one configuration.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use coopnav::Variant;
use scenarios::config::{AUV_TOML, DRONE_TOML, Source};
use scenarios::error::ScenarioError;
use scenarios::run::{Reporter, RunOptions, run_valid};
use scenarios::summary::{RunContext, run_section};
use scenarios_cli::terminal::Terminal;

use super::{BoxError, parse_count, parse_variant};

/// `scenarios run`.
#[derive(Debug, Args)]
pub(super) struct RunArgs {
    /// The configuration: a TOML file, or `auv` / `drone` for the built-in
    /// ones (`scenarios print-config auv` prints them)
    #[arg(long, value_name = "FILE|auv|drone")]
    config: String,
    /// Seed of the disturbance and noise generators (default: the file's
    /// `seed`)
    #[arg(long, value_name = "N")]
    seed: Option<u64>,
    /// Observers, repeated or comma separated; the first drives the
    /// vehicles (default: the file's `variants`)
    #[arg(
        long = "variant",
        value_name = "ccg|cz|noncoop",
        value_delimiter = ',',
        value_parser = parse_variant
    )]
    pub(super) variants: Vec<Variant>,
    /// Run length in slots (default: the file's `steps`)
    #[arg(long, value_name = "K", conflicts_with = "quick",
          value_parser = clap::value_parser!(u64).range(1..))]
    steps: Option<u64>,
    /// A short run: the file's `quick_steps` (instead of --steps)
    #[arg(long)]
    quick: bool,
    /// Lose each frame independently with probability P, replacing the
    /// file's [link] loss and bursts; P > 0 runs the loss-tolerant mode
    #[arg(long, value_name = "P", value_parser = parse_probability)]
    loss: Option<f64>,
    /// The measured real-time settings (`fleet.real_time`: working order
    /// min(n_max, 15))
    #[arg(long)]
    real_time: bool,
    /// Worker threads (default: `SCENARIOS_THREADS`, else one per core);
    /// the results do not depend on it
    #[arg(long, value_name = "N", value_parser = parse_count)]
    threads: Option<usize>,
    /// Also write the scenario's figures and per-slot CSV into DIR
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// `scenarios check`.
#[derive(Debug, Args)]
pub(super) struct CheckArgs {
    /// The configuration: a TOML file, or `auv` / `drone` for the built-in
    /// ones
    #[arg(long, value_name = "FILE|auv|drone")]
    config: String,
}

/// `scenarios print-config`.
#[derive(Debug, Args)]
pub(super) struct PrintConfigArgs {
    /// Which built-in configuration
    #[arg(value_enum)]
    which: Builtin,
}

/// The built-in configurations.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum Builtin {
    /// The AUV formation (Sec. 3.1)
    Auv,
    /// The drones' fire detection (Sec. 3.2)
    Drone,
    /// The measurement sets of Figs. 1-3
    Measurement,
}

/// `--loss`: a probability.
fn parse_probability(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(p) if p.is_finite() && (0.0..=1.0).contains(&p) => Ok(p),
        _ => Err(format!("`{text}` is not a probability in [0, 1]")),
    }
}

/// Runs one scenario: the file with the command line's changes, validated
/// once; prints its summary.
pub(super) fn run(args: RunArgs) -> Result<(), BoxError> {
    let source = Source::parse(&args.config);
    let mut cfg = source.parse_config()?;
    if let Some(seed) = args.seed {
        cfg.seed = seed;
    }
    if !args.variants.is_empty() {
        cfg.variants = args.variants;
    }
    if args.real_time {
        cfg.fleet.real_time = true;
    }
    if let Some(p) = args.loss {
        cfg.link.set_loss(p)?;
    }
    if let Some(steps) = args.steps {
        cfg.steps = steps;
    }
    let valid = cfg.validated().map_err(|e| e.in_file(source.path()))?;
    let mut opts = RunOptions::from_config(&valid, args.quick);
    if let Some(threads) = args.threads {
        opts.threads = threads;
    }
    let tag = valid.kind.tag();
    let mut terminal = Terminal::new();
    let result = run_valid(valid, &opts, &mut |p| terminal.slot(tag, p));
    terminal.finish();
    let result = result?;
    if let Some(dir) = args.out {
        std::fs::create_dir_all(&dir).map_err(|e| ScenarioError::io(&dir, e))?;
        let mut files = scenarios_plot::figures::experiment_figures(&dir, &result)?;
        files.push(scenarios_plot::figures::run_csv(
            &dir,
            &format!("{tag}_run"),
            &result,
        )?);
        eprintln!("wrote {} files into {}", files.len(), dir.display());
    }
    print!(
        "{}",
        run_section(
            &result,
            &RunContext {
                config: source.describe(),
                quick: args.quick,
            }
        )
    );
    Ok(())
}

/// Parses and validates a configuration.
pub(super) fn check(args: CheckArgs) -> Result<(), BoxError> {
    let source = Source::parse(&args.config);
    let cfg = source.load()?;
    println!(
        "{}: ok ({}, {} vehicles, {} slots, observers {})",
        source.describe(),
        cfg.name,
        cfg.fleet.n_vehicles,
        cfg.steps,
        cfg.variants
            .iter()
            .map(Variant::label)
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

/// Prints a built-in configuration.
pub(super) fn print_config(args: PrintConfigArgs) -> Result<(), BoxError> {
    match args.which {
        Builtin::Auv => print!("{AUV_TOML}"),
        Builtin::Drone => print!("{DRONE_TOML}"),
        Builtin::Measurement => print!("{}", scenarios_plot::figures::MEASUREMENT_TOML),
    }
    Ok(())
}
