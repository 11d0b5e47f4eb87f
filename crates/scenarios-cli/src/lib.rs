//! The `scenarios` command line and what only an application needs
//!
//! * [`reproduce`]: the whole `scenarios reproduce` command (both
//!   experiments of the paper, every figure, `summary.md`, `summary.json`,
//!   the manifest);
//! * [`campaign`]: soundness campaigns (sweeps of configurations and seeds,
//!   sharded by an index, merged, reported);
//! * [`terminal`]: the progress bar on stderr.
//!
//! The binary (`src/main.rs`, `src/cli/`) is a thin `clap` command line over
//! them and the `scenarios` library: `scenarios reproduce --out DIR
//! [--quick]` (what `cargo xtask reproduce-figures` runs), `scenarios run
//! --config FILE [--seed N] [--variant V] [--steps K | --quick]`, `check`,
//! `print-config` and `campaign`; `scenarios COMMAND --help` lists every
//! option. The runs themselves are the `scenarios` library's and the figures
//! `scenarios-plot`'s: this crate decides what to run and where to write it.

pub mod campaign;
pub mod reproduce;
pub mod terminal;
