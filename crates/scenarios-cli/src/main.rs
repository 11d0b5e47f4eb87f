//! The `scenarios` command line: reproduce the paper's figures, run one
//! scenario from a configuration file, check or print configurations, and
//! run soundness campaigns. `scenarios --help` and `scenarios COMMAND
//! --help` describe every option.
//!
//! Progress goes to stderr (a bar on a terminal, plain lines otherwise),
//! results (summary, paths) to stdout.

mod cli;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    match cli.run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
