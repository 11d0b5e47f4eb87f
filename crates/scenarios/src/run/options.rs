//! How a run is set up: [`RunOptions`] (what may differ from the file) and
//! the default number of worker threads.

use coopnav::Variant;
use coopnav_sim::NoiseMode;

use crate::config::ScenarioConfig;

/// How to run a scenario (what may differ from its file).
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// Run length in slots.
    pub steps: u64,
    /// Seed of the disturbance and noise generators.
    pub seed: u64,
    /// Observers, the driving one first.
    pub variants: Vec<Variant>,
    /// Slot whose own-position sets are stored as polygons (`None`: none).
    pub set_step: Option<u64>,
    /// Worker threads (1 = sequential).
    pub threads: usize,
    /// How measurement noise is drawn inside its bounds (uniform, or at the
    /// extremes of its intervals: the campaign's stress mode).
    pub noise_mode: NoiseMode,
}

impl RunOptions {
    /// The file's settings: its seed, variants, noise mode and run length
    /// (`quick_steps` when `quick`), the set figure's slot clamped to the run
    /// length, and one thread per available core.
    pub fn from_config(cfg: &ScenarioConfig, quick: bool) -> RunOptions {
        let steps = if quick { cfg.quick_steps } else { cfg.steps };
        RunOptions {
            steps,
            seed: cfg.seed,
            variants: cfg.variant_list(),
            set_step: Some(cfg.figure.set_step.min(steps)),
            threads: default_threads(),
            noise_mode: cfg.noise_mode.sim_mode(),
        }
    }
}

/// One thread per available core (at least 1), or `SCENARIOS_THREADS` if set.
pub fn default_threads() -> usize {
    std::env::var("SCENARIOS_THREADS")
        .ok()
        .and_then(|s| s.parse::<usize>().ok())
        .filter(|&t| t > 0)
        .unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        })
}
