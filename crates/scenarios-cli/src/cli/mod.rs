//! The command line (`clap` derive): one module per group of commands, each
//! a thin call into the library.

mod campaign;
mod reproduce;
mod run;

use std::num::NonZeroUsize;

use clap::{CommandFactory, Parser, Subcommand};

use coopnav::Variant;

/// What a command returns: library errors, campaign failures, I/O.
pub(crate) type BoxError = Box<dyn std::error::Error>;

/// Reproduces Sec. 3 of Rego & Silvestre, "Cooperative navigation using
/// constrained convex generators": the AUV formation and drone
/// fire-detection experiments, their figures and summaries.
#[derive(Debug, Parser)]
#[command(name = "scenarios", version)]
pub(crate) struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run both experiments of the paper (every observer) and write
    /// Figs. 1-3, 5-14 (SVG, PNG, CSV), summary.md and manifest.txt
    Reproduce(reproduce::ReproduceArgs),
    /// Run one scenario and print its summary
    ///
    /// Runs one scenario of a configuration file (or a built-in one) with
    /// the changes given here and prints its summary. The first observer
    /// drives the vehicles, the others run as shadows on the same
    /// trajectory. `--loss 0` keeps the file's link mode (the paper's on a
    /// perfect link).
    Run(run::RunArgs),
    /// Parse and validate a configuration
    Check(run::CheckArgs),
    /// Print a built-in configuration (a starting point for your own)
    PrintConfig(run::PrintConfigArgs),
    /// Sweep configurations and seeds, checking containment in every run;
    /// non-zero exit on any failure
    ///
    /// Sweeps configurations and seeds (n_max, noise, disturbance, fleet
    /// size, noise modes), one single-threaded run per job on N workers.
    /// Writes DIR/runs.jsonl, summary.md, areas.{svg,png,csv} and
    /// failing/*.toml; a shard writes DIR/runs-i-of-n.jsonl and its report
    /// into DIR/shard-i-of-n/, so the shards of a job array can share DIR
    /// (`campaign merge --from DIR` joins them). Exits non-zero on any
    /// containment failure or aborted run, printing the `scenarios run`
    /// line that reproduces it.
    Campaign(campaign::CampaignArgs),
}

impl Cli {
    /// Runs the command (without one, prints the help).
    ///
    /// # Errors
    /// Whatever the command fails with.
    pub(crate) fn run(self) -> Result<(), BoxError> {
        match self.command {
            None => {
                Cli::command().print_help()?;
                Ok(())
            }
            Some(Command::Reproduce(args)) => reproduce::reproduce(args),
            Some(Command::Run(args)) => run::run(args),
            Some(Command::Check(args)) => run::check(args),
            Some(Command::PrintConfig(args)) => run::print_config(args),
            Some(Command::Campaign(args)) => campaign::campaign(args),
        }
    }
}

/// `--variant`: `ccg`, `cz` or `noncoop` (and their long names).
fn parse_variant(text: &str) -> Result<Variant, String> {
    text.parse()
        .map_err(|e: coopnav::UnknownVariant| e.to_string())
}

/// `--threads`, `--jobs`: a positive number.
fn parse_count(text: &str) -> Result<usize, String> {
    text.parse::<NonZeroUsize>()
        .map(NonZeroUsize::get)
        .map_err(|_| format!("`{text}` is not a positive number"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_command_line_is_consistent() {
        Cli::command().debug_assert();
    }

    fn parse(args: &[&str]) -> Result<Cli, clap::Error> {
        Cli::try_parse_from(std::iter::once("scenarios").chain(args.iter().copied()))
    }

    #[test]
    fn variants_repeat_or_split_on_commas() {
        let cli = parse(&[
            "run",
            "--config",
            "auv",
            "--variant",
            "ccg,cz",
            "--variant",
            "noncoop",
        ])
        .unwrap();
        let Some(Command::Run(args)) = cli.command else {
            panic!("not a run: {cli:?}");
        };
        assert_eq!(
            args.variants,
            [
                Variant::Ccg,
                Variant::ConstrainedZonotope,
                Variant::NonCooperative
            ]
        );
    }

    #[test]
    fn steps_and_quick_are_exclusive() {
        let e = parse(&["run", "--config", "auv", "--steps", "5", "--quick"]).unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::ArgumentConflict, "{e}");
        assert!(parse(&["run", "--config", "auv", "--steps", "5"]).is_ok());
        assert!(parse(&["run", "--config", "auv", "--quick"]).is_ok());
    }

    #[test]
    fn bad_values_are_rejected_when_parsing() {
        for args in [
            &["run", "--config", "auv", "--loss", "1.5"][..],
            &["run", "--config", "auv", "--variant", "kalman"],
            &["run", "--config", "auv", "--steps", "0"],
            &["run", "--config", "auv", "--threads", "0"],
            &["run"],
            &["campaign", "--preset", "huge"],
            &["campaign", "--preset", "ci", "--spec", "x.toml"],
            &["campaign", "--shard", "2/2"],
            &["campaign", "--jobs", "0"],
            &["campaign", "--quiet", "--lines"],
            &["campaign", "merge", "--out", "x"],
            &["campaign", "merge", "a.jsonl", "--from", "d", "--out", "x"],
            &["campaign", "--shard-index", "1"],
            &["campaign", "--shard-index-env", "SLURM_ARRAY_TASK_ID"],
            &["campaign", "--shard", "1/4", "--shard-count", "4"],
            &[
                "campaign",
                "--shard-index",
                "1",
                "--shard-index-env",
                "V",
                "--shard-count",
                "2",
            ],
            &["campaign", "--shard-index", "1", "--shard-count", "0"],
            &["print-config", "submarine"],
        ] {
            assert!(parse(args).is_err(), "{args:?} was accepted");
        }
    }

    #[test]
    fn campaign_subcommands_parse() {
        for args in [
            &["campaign"][..],
            &[
                "campaign", "--preset", "soak", "--shard", "1/4", "--jobs", "2", "--lines",
            ],
            &[
                "campaign", "--spec", "s.toml", "--out", "o", "--list", "--quiet",
            ],
            &[
                "campaign", "merge", "a.jsonl", "b.jsonl", "--out", "o", "--preset", "ci",
            ],
            &["campaign", "print-spec", "large"],
            &["campaign", "--shard-index", "3", "--shard-count", "4"],
            &[
                "campaign",
                "--shard-index-env",
                "JOB_COMPLETION_INDEX",
                "--shard-count",
                "4",
            ],
            &["campaign", "merge", "--from", "d", "--out", "o"],
            &["campaign", "--preset", "soak-fleet", "--resume"],
        ] {
            assert!(parse(args).is_ok(), "{args:?}: {:?}", parse(args).err());
        }
    }
}
