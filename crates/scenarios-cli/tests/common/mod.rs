//! Shared helpers of the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use scenarios::config::{Kind, ScenarioConfig};
use scenarios::run::{RunOptions, RunResult, run};

/// A built-in configuration shortened to `steps` slots, with cheap area and
/// polygon settings (the tests check soundness, not figure quality).
pub fn short(kind: Kind, steps: u64) -> ScenarioConfig {
    let mut cfg = ScenarioConfig::builtin(kind).expect("built-in config");
    cfg.steps = steps;
    cfg.quick_steps = steps.min(cfg.quick_steps);
    cfg.area.rel_gap = 0.1;
    cfg.area.max_directions = 16;
    cfg.figure.set_step = steps;
    cfg.figure.polygon_directions = 16;
    cfg
}

/// Runs `cfg` for its full `steps` with `threads` workers.
pub fn run_with(cfg: &ScenarioConfig, threads: usize) -> RunResult {
    let mut opts = RunOptions::from_config(cfg, false);
    opts.threads = threads;
    run(cfg, &opts, &mut |_| {}).expect("scenario run")
}

/// A fresh temporary directory.
pub fn temp_dir(tag: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    let dir = std::env::temp_dir().join(format!(
        "scenarios-test-{tag}-{}-{nanos}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).expect("create temp dir");
    dir
}
