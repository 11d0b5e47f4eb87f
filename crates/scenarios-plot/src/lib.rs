//! The figures of the paper's experiments, written in pure Rust
//!
//! * [`figures`]: Figs. 1–3, 5–14 of Rego & Silvestre, *Cooperative
//!   navigation using constrained convex generators*, each as SVG + PNG +
//!   CSV, drawn from the runs of the `scenarios` library;
//! * [`plot`]: the figure writer they use (plotters with the embedded DejaVu
//!   fonts, no system library).
//!
//! This crate draws; it does not run. Every number in a figure comes from a
//! [`scenarios::RunResult`] (or, for Figs. 1–3, from closed-form set
//! areas), so a figure and the summary of the same run cannot disagree. It
//! knows nothing of terminals or command lines: the `scenarios` binary is
//! `scenarios-cli`.

pub mod figures;
pub mod plot;
