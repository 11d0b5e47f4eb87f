//! Repository automation, following the `cargo xtask` convention: a plain Rust
//! program in the workspace, run through the alias in `.cargo/config.toml`.
//!
//! ```text
//! cargo xtask reproduce-figures [--out DIR] [--quick]
//! cargo xtask tidy [--no-doc]
//! cargo xtask doc
//! ```
//!
//! `reproduce-figures` builds and runs the `scenarios` binary in release mode
//! (the numerics are always optimised), then checks what it wrote: every file
//! of the run's manifest exists and is not empty, every expected figure exists
//! as SVG, PNG and CSV, and `summary.json` reports containment checks and no
//! failure for every observer of every run. It prints the output folder and exits non-zero on any gap.
//!
//! `tidy` runs the checks of [`tidy`]: citations, `# Soundness` sections, the
//! one list of figures, file lengths and `cargo doc` with warnings denied
//! (`--no-doc` skips the last). `doc` builds the workspace's documentation
//! with the KaTeX header, as docs.rs does, into `target/doc`.
//!
//! This crate is std-only on purpose: keep it free of dependencies.

mod boundaries;
mod locks;
mod modules;
mod structure;
mod tidy;
mod tracker_refs;
mod walk;

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// The figure stems `scenarios reproduce` must produce (Figs. 1–3, 5–14):
/// the one list, shared with the `scenarios-cli` crate.
const FIGURES_TXT: &str = include_str!("../../crates/scenarios-cli/figures.txt");

fn expected_figures() -> impl Iterator<Item = &'static str> {
    FIGURES_TXT
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
}

fn project_root() -> PathBuf {
    // xtask lives one level below the workspace root.
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    here.parent().map(Path::to_path_buf).unwrap_or(here)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("reproduce-figures") => match reproduce_figures(&args[1..]) {
            Ok(out) => {
                println!("figures, data and summary written to {}", out.display());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("reproduce-figures failed: {e}");
                ExitCode::FAILURE
            }
        },
        Some("tidy") => {
            let root = project_root();
            let mut findings = tidy::static_checks(&root);
            if !args.iter().any(|a| a == "--no-doc") {
                findings.extend(tidy::check_docs(&root));
            }
            if findings.is_empty() {
                println!("tidy: all checks passed");
                ExitCode::SUCCESS
            } else {
                for f in &findings {
                    eprintln!("{f}");
                }
                eprintln!("tidy: {} finding(s)", findings.len());
                ExitCode::FAILURE
            }
        }
        Some("doc") => {
            let root = project_root();
            let findings = tidy::check_docs(&root);
            if findings.is_empty() {
                println!(
                    "documentation with rendered maths: {}",
                    root.join("target/doc/ccg_core/index.html").display()
                );
                ExitCode::SUCCESS
            } else {
                findings.iter().for_each(|f| eprintln!("{f}"));
                ExitCode::FAILURE
            }
        }
        Some("help") | Some("--help") | None => {
            println!(
                "usage: cargo xtask reproduce-figures [--out DIR] [--quick]\n       cargo xtask tidy [--no-doc]\n       cargo xtask doc"
            );
            ExitCode::SUCCESS
        }
        Some(other) => {
            eprintln!("unknown task `{other}`; try `cargo xtask help`");
            ExitCode::FAILURE
        }
    }
}

fn reproduce_figures(args: &[String]) -> Result<PathBuf, String> {
    let root = project_root();
    let mut out = root.join("figures");
    let mut quick = false;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => {
                let dir = it.next().ok_or("--out needs a directory")?;
                out = PathBuf::from(dir);
            }
            "--quick" => quick = true,
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    if out.is_relative() {
        out = std::env::current_dir()
            .map_err(|e| e.to_string())?
            .join(out);
    }
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(&root).args([
        "run",
        "--release",
        "--quiet",
        "-p",
        "scenarios-cli",
        "--bin",
        "scenarios",
        "--",
        "reproduce",
        "--out",
    ]);
    cmd.arg(&out);
    if quick {
        cmd.arg("--quick");
    }
    let status = cmd
        .status()
        .map_err(|e| format!("could not start cargo: {e}"))?;
    if !status.success() {
        return Err(format!("the scenarios run failed ({status})"));
    }
    check_outputs(&out)?;
    Ok(out)
}

fn non_empty(path: &Path) -> Result<(), String> {
    match std::fs::metadata(path) {
        Ok(m) if m.len() > 0 => Ok(()),
        Ok(_) => Err(format!("{} is empty", path.display())),
        Err(e) => Err(format!("{} is missing ({e})", path.display())),
    }
}

fn check_outputs(out: &Path) -> Result<(), String> {
    let manifest = std::fs::read_to_string(out.join("manifest.txt"))
        .map_err(|e| format!("no manifest.txt in {} ({e})", out.display()))?;
    let mut listed = 0;
    for line in manifest.lines().map(str::trim).filter(|l| !l.is_empty()) {
        non_empty(&out.join(line))?;
        listed += 1;
    }
    let mut figures = 0;
    for stem in expected_figures() {
        figures += 1;
        for ext in ["svg", "png", "csv"] {
            non_empty(&out.join(format!("{stem}.{ext}")))?;
        }
    }
    non_empty(&out.join("summary.md"))?;
    let containment = check_summary_json(&out.join("summary.json"))?;
    println!(
        "checked {listed} files of the manifest, {figures} figures, {containment} containment records of summary.json"
    );
    Ok(())
}

/// Checks `summary.json` (written by `scenarios reproduce`): every observer
/// of every run, the loss study's included, reports containment checks and
/// no failure. xtask is std-only, so the file is read by its layout (pretty
/// JSON, one `"key": value` per line) rather than by a JSON parser: each
/// `"checks"` line is followed by its `"failures"` line. Returns the number
/// of containment records.
fn check_summary_json(path: &Path) -> Result<usize, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("no summary.json ({e})"))?;
    let number = |line: &str, key: &str| -> Option<u64> {
        let rest = line.trim().strip_prefix(&format!("\"{key}\": "))?;
        rest.trim_end_matches(',').parse().ok()
    };
    let lines: Vec<&str> = text.lines().collect();
    let mut records = 0;
    for (i, line) in lines.iter().enumerate() {
        let Some(checks) = number(line, "checks") else {
            continue;
        };
        let failures = lines
            .get(i + 1)
            .and_then(|l| number(l, "failures"))
            .ok_or_else(|| format!("summary.json line {}: checks without failures", i + 2))?;
        if checks == 0 {
            return Err(format!("summary.json line {}: no containment check", i + 1));
        }
        if failures > 0 {
            return Err(format!(
                "summary.json line {}: {failures} of {checks} containment checks failed",
                i + 2
            ));
        }
        records += 1;
    }
    if records == 0 {
        return Err("summary.json reports no containment check".into());
    }
    Ok(records)
}
