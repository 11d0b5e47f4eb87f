//! What a campaign sweeps: [`SweepSpec`], its axes, noise modes, presets and
//! the plan of jobs it expands to.
//!
//! A spec names one or more base configurations (`auv`, `drone` or a TOML
//! file), a list of [`AxisSpec`]s (each an [`Axis`] and its values), the
//! [`NoiseMode`]s and a seed range. [`SweepSpec::plan`] expands the
//! cartesian product base × axes × noise modes into [`Configuration`]s and
//! each configuration × seed into one [`Job`]. Every axis value is applied by
//! [`Axis::apply`], which sets fields of a [`ScenarioConfig`]; an axis value
//! the configuration cannot express (a larger fleet than the base file
//! describes, a noise mode
//! `run::run` cannot draw) is **skipped with a message**, never silently.
//!
//! Adding an axis (e.g. link loss once `ScenarioConfig` has it) means one
//! [`Axis`] variant and one arm of [`Axis::apply`] that sets the field.

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use coopnav::Variant;
pub use scenarios::config::NoiseMode;
use scenarios::config::{Kind, ScenarioConfig, VehicleSection};
use scenarios::error::{Result, ScenarioError};

/// One swept parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    /// `fleet.n_max`, the reduction order (integer values).
    NMax,
    /// `bounds.bearing_noise_deg` `[deg]`.
    BearingNoiseDeg,
    /// `bounds.range_noise` `[m]`.
    RangeNoise,
    /// The disturbance bound `[m]`: `bounds.disturbance` and, for drones,
    /// the true `vehicles.disturbance` too (consistent bounds). For the
    /// Medusa only the observer's bound is set; the true disturbance is its
    /// tracking error, recorded per run and compared with the bound.
    Disturbance,
    /// `fleet.n_vehicles` (integer values): the first `N` vehicles of the
    /// base file (offsets, initial positions, guesses, radii, GPS). Larger
    /// fleets than the base file describes are skipped.
    NVehicles,
    /// Link loss probability per frame. Skipped until `ScenarioConfig` has a
    /// `[link]` section; then [`Axis::apply`] sets that field.
    Loss,
}

impl Axis {
    /// The axis name in specs, JSON lines and tables.
    pub fn name(self) -> &'static str {
        match self {
            Axis::NMax => "n_max",
            Axis::BearingNoiseDeg => "bearing_noise_deg",
            Axis::RangeNoise => "range_noise",
            Axis::Disturbance => "disturbance",
            Axis::NVehicles => "n_vehicles",
            Axis::Loss => "loss",
        }
    }

    /// Whether the values are integers (`n_max`, `n_vehicles`).
    pub fn is_integer(self) -> bool {
        matches!(self, Axis::NMax | Axis::NVehicles)
    }

    /// Sets this axis to `value` in `cfg`.
    ///
    /// # Errors
    /// `Err(reason)` if the configuration cannot express the value; the job
    /// is then skipped and `reason` reported.
    pub fn apply(self, cfg: &mut ScenarioConfig, value: f64) -> std::result::Result<(), String> {
        if !value.is_finite() || value < 0.0 {
            return Err(format!("{} = {value}: must be finite and ≥ 0", self.name()));
        }
        if self.is_integer() && value.fract() != 0.0 {
            return Err(format!("{} = {value}: must be an integer", self.name()));
        }
        match self {
            Axis::NMax => cfg.fleet.n_max = value as usize,
            Axis::BearingNoiseDeg => cfg.bounds.bearing_noise_deg = value,
            Axis::RangeNoise => cfg.bounds.range_noise = value,
            Axis::Disturbance => {
                cfg.bounds.disturbance = value;
                if let VehicleSection::Drone { disturbance } = &mut cfg.vehicles {
                    *disturbance = value;
                }
            }
            Axis::NVehicles => truncate_fleet(cfg, value as usize)?,
            // Independent loss; the loss-tolerant mode whenever p > 0, as
            // `scenarios run --loss`.
            Axis::Loss => cfg
                .link
                .set_loss(value)
                .map_err(|_| format!("loss = {value}: must be a probability"))?,
        }
        Ok(())
    }
}

/// Keeps the first `n` vehicles of `cfg` (`n` ≤ the file's fleet).
fn truncate_fleet(cfg: &mut ScenarioConfig, n: usize) -> std::result::Result<(), String> {
    let have = cfg.fleet.n_vehicles;
    if n < 2 {
        return Err(format!(
            "n_vehicles = {n}: a fleet needs at least 2 vehicles"
        ));
    }
    if n > have {
        return Err(format!(
            "n_vehicles = {n}: the base configuration describes {have} vehicles \
             (offsets and initial positions per vehicle); give a base file with more"
        ));
    }
    cfg.fleet.n_vehicles = n;
    cfg.fleet.offsets.truncate(n);
    cfg.initial.positions.truncate(n);
    cfg.initial.guess.truncate(n);
    cfg.initial.radius.truncate(n);
    cfg.sensors.gps.retain(|&g| g <= n);
    Ok(())
}

/// One axis of a sweep: every value is tried with every value of the others.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// The parameter.
    pub axis: Axis,
    /// Its values.
    pub values: Vec<f64>,
}

/// A seed range: `first, first + 1, …, first + count − 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeedSpec {
    /// First seed.
    pub first: u64,
    /// Number of seeds per configuration.
    pub count: u64,
}

/// A whole campaign: bases, axes, noise modes, seeds and run settings.
///
/// Written as TOML for `--spec FILE`:
///
/// ```toml
/// name = "my-sweep"
/// bases = ["drone"]
/// steps = 20
/// seeds = { first = 1, count = 10 }
/// noise_modes = [{ mode = "uniform" }]
/// [[axes]]
/// axis = "n_max"
/// values = [6, 20]
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Campaign name (recorded in every JSON line; merges check it).
    pub name: String,
    /// Base configurations: `auv`, `drone` (built in) or a TOML file path.
    pub bases: Vec<String>,
    /// The swept parameters.
    #[serde(default)]
    pub axes: Vec<AxisSpec>,
    /// The noise modes (default: uniform only).
    #[serde(default = "uniform_only")]
    pub noise_modes: Vec<NoiseMode>,
    /// Seeds of every configuration.
    pub seeds: SeedSpec,
    /// Run length in slots (default: the base file's `steps`).
    #[serde(default)]
    pub steps: Option<u64>,
    /// Observers (default: the base file's `variants`).
    #[serde(default)]
    pub variants: Option<Vec<Variant>>,
    /// Compute own-set areas every `area_stride` slots (default: a quarter
    /// of the run); containment is checked every slot regardless.
    #[serde(default)]
    pub area_stride: Option<u64>,
}

fn uniform_only() -> Vec<NoiseMode> {
    vec![NoiseMode::Uniform]
}

/// One point of the sweep: a base with every axis set.
#[derive(Debug, Clone, PartialEq)]
pub struct Configuration {
    /// A readable, unique id (`drone n_max=6 bearing_noise_deg=5 …`).
    pub id: String,
    /// The base (`auv`, `drone` or the file path).
    pub base: String,
    /// The axis values, in spec order.
    pub values: Vec<(Axis, f64)>,
    /// The noise mode.
    pub noise_mode: NoiseMode,
    /// The configuration to run (seed set per job).
    pub cfg: ScenarioConfig,
}

/// One run: a configuration and a seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Job {
    /// Position in the whole campaign (0-based; shards take every n-th).
    pub index: usize,
    /// Index into [`Plan::configurations`].
    pub configuration: usize,
    /// The seed.
    pub seed: u64,
}

/// Configurations the spec asked for but that cannot run, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Skipped {
    /// The configuration id.
    pub id: String,
    /// Why it was skipped.
    pub reason: String,
    /// Runs not made.
    pub runs: u64,
}

/// The expansion of a [`SweepSpec`].
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Runnable configurations.
    pub configurations: Vec<Configuration>,
    /// Every job, configuration-major.
    pub jobs: Vec<Job>,
    /// What was skipped.
    pub skipped: Vec<Skipped>,
}

/// Most runs one campaign may plan (guards against a typo with 10¹² jobs).
pub const MAX_JOBS: u64 = 10_000_000;

fn format_value(axis: Axis, v: f64) -> String {
    if axis.is_integer() {
        format!("{}", v as u64)
    } else {
        format!("{v}")
    }
}

fn load_base(base: &str) -> Result<ScenarioConfig> {
    match base {
        "auv" => ScenarioConfig::builtin(Kind::Auv),
        "drone" => ScenarioConfig::builtin(Kind::Drone),
        path => ScenarioConfig::from_file(Path::new(path)),
    }
}

impl SweepSpec {
    /// Parses a TOML spec.
    ///
    /// # Errors
    /// [`ScenarioError::Parse`] naming `origin` and the offending key.
    pub fn from_toml_str(text: &str, origin: &Path) -> Result<SweepSpec> {
        toml::from_str(text).map_err(|e| ScenarioError::Parse {
            path: origin.to_path_buf(),
            message: e.to_string(),
        })
    }

    /// Reads a TOML spec file.
    ///
    /// # Errors
    /// [`ScenarioError::Io`] or as [`SweepSpec::from_toml_str`].
    pub fn from_file(path: &Path) -> Result<SweepSpec> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::io(path, e))?;
        Self::from_toml_str(&text, path)
    }

    /// The names of the built-in presets ([`SweepSpec::preset`]).
    pub const PRESETS: [&'static str; 5] = ["ci", "default", "soak", "soak-fleet", "large"];

    /// A built-in preset: `ci`, `default`, `soak`, `soak-fleet` or `large`.
    ///
    /// # Errors
    /// [`ScenarioError::Usage`] for another name.
    pub fn preset(name: &str) -> Result<SweepSpec> {
        let ax = |axis, values: &[f64]| AxisSpec {
            axis,
            values: values.to_vec(),
        };
        let all_modes = vec![
            NoiseMode::Uniform,
            NoiseMode::Extremes,
            NoiseMode::Push {
                vehicle: 2,
                signs: [1, 1],
            },
        ];
        let stress_modes = vec![
            NoiseMode::Uniform,
            NoiseMode::Extremes,
            NoiseMode::Push {
                vehicle: 2,
                signs: [1, 1],
            },
            NoiseMode::Push {
                vehicle: 1,
                signs: [-1, 1],
            },
        ];
        match name {
            // 8 runs, a few seconds in debug: the paper's drones and the
            // narrow variant of the noise-mode study.
            "ci" => Ok(SweepSpec {
                name: "ci".into(),
                bases: vec!["drone".into()],
                axes: vec![
                    ax(Axis::NMax, &[6.0]),
                    ax(Axis::BearingNoiseDeg, &[5.0, 30.0]),
                    ax(Axis::Disturbance, &[0.25]),
                ],
                noise_modes: vec![NoiseMode::Uniform],
                seeds: SeedSpec {
                    first: 2006,
                    count: 4,
                },
                steps: Some(8),
                variants: None,
                area_stride: Some(4),
            }),
            // 32 drone and 32 AUV configurations × 3 noise modes (uniform,
            // extremes, vehicle 2 pushed) × 4 seeds = 768 runs.
            "default" => Ok(SweepSpec {
                name: "default".into(),
                bases: vec!["drone".into(), "auv".into()],
                axes: vec![
                    ax(Axis::NMax, &[6.0, 20.0]),
                    ax(Axis::BearingNoiseDeg, &[5.0, 30.0]),
                    ax(Axis::RangeNoise, &[0.01]),
                    ax(Axis::Disturbance, &[0.1, 0.25]),
                    ax(Axis::NVehicles, &[2.0, 3.0]),
                    ax(Axis::Loss, &[0.0, 0.2]),
                ],
                noise_modes: all_modes,
                seeds: SeedSpec {
                    first: 2000,
                    count: 4,
                },
                steps: Some(20),
                variants: None,
                area_stride: Some(5),
            }),
            // 10,752 short runs sized for one 2-core machine (≈ 40 min with 2
            // workers): 192 drone and 192 AUV configurations of two vehicles ×
            // 4 noise modes (uniform, extremes, vehicle 2 pushed (+,+),
            // vehicle 1 pushed (−,+)) × 14 seeds, 10 slots, the CCG and CZ
            // observers. Larger fleets cost ×3–10 per run: `soak-fleet`.
            "soak" => Ok(SweepSpec {
                name: "soak".into(),
                bases: vec!["drone".into(), "auv".into()],
                axes: vec![
                    ax(Axis::NMax, &[6.0, 20.0]),
                    ax(Axis::BearingNoiseDeg, &[2.0, 10.0, 30.0]),
                    ax(Axis::RangeNoise, &[0.01, 0.1]),
                    ax(Axis::Disturbance, &[0.1, 0.25]),
                    ax(Axis::NVehicles, &[2.0]),
                    ax(Axis::Loss, &[0.0, 0.2]),
                ],
                noise_modes: stress_modes.clone(),
                seeds: SeedSpec {
                    first: 10_001,
                    count: 28,
                },
                steps: Some(10),
                variants: Some(vec![Variant::Ccg, Variant::ConstrainedZonotope]),
                area_stride: Some(5),
            }),
            // The same sweep for fleets of three (drones, AUVs) and four
            // (AUVs) vehicles: 1,152 runs, 10 slots.
            "soak-fleet" => Ok(SweepSpec {
                name: "soak-fleet".into(),
                bases: vec!["drone".into(), "auv".into()],
                axes: vec![
                    ax(Axis::NMax, &[6.0, 20.0]),
                    ax(Axis::BearingNoiseDeg, &[2.0, 10.0, 30.0]),
                    ax(Axis::RangeNoise, &[0.01]),
                    ax(Axis::Disturbance, &[0.1, 0.25]),
                    ax(Axis::NVehicles, &[3.0, 4.0]),
                    ax(Axis::Loss, &[0.0, 0.2]),
                ],
                noise_modes: stress_modes,
                seeds: SeedSpec {
                    first: 20_001,
                    count: 4,
                },
                steps: Some(10),
                variants: Some(vec![Variant::Ccg, Variant::ConstrainedZonotope]),
                area_stride: Some(5),
            }),
            // ≥ 10⁵ runs of full length, for a cluster job array (`--shard i/n`).
            "large" => Ok(SweepSpec {
                name: "large".into(),
                bases: vec!["drone".into(), "auv".into()],
                axes: vec![
                    ax(Axis::NMax, &[6.0, 10.0, 20.0, 100.0]),
                    ax(Axis::BearingNoiseDeg, &[2.0, 5.0, 10.0, 30.0]),
                    ax(Axis::RangeNoise, &[0.01, 0.1]),
                    ax(Axis::Disturbance, &[0.1, 0.25]),
                    ax(Axis::NVehicles, &[2.0, 3.0, 4.0]),
                    ax(Axis::Loss, &[0.0, 0.1, 0.3]),
                ],
                noise_modes: all_modes,
                seeds: SeedSpec {
                    first: 1,
                    count: 64,
                },
                steps: None,
                variants: None,
                area_stride: Some(10),
            }),
            other => Err(ScenarioError::Usage(format!(
                "unknown campaign preset `{other}` (expected ci, default, soak, soak-fleet or large)"
            ))),
        }
    }

    /// Expands the spec into configurations and jobs.
    ///
    /// Axis values a configuration cannot express, unsupported noise modes,
    /// and combinations that fail [`ScenarioConfig::validate`] are listed in
    /// [`Plan::skipped`].
    ///
    /// # Errors
    /// [`ScenarioError::Usage`] for an empty spec (no bases, an axis without
    /// values, no seeds) or more than [`MAX_JOBS`] runs; errors loading a
    /// base file.
    pub fn plan(&self) -> Result<Plan> {
        self.check()?;
        let mut plan = Plan {
            configurations: Vec::new(),
            jobs: Vec::new(),
            skipped: Vec::new(),
        };
        for base in &self.bases {
            let (base_cfg, tag) = self.base_config(base)?;
            // Odometer over the axes.
            let mut idx = vec![0usize; self.axes.len()];
            loop {
                let values: Vec<(Axis, f64)> = self
                    .axes
                    .iter()
                    .zip(&idx)
                    .map(|(a, &i)| (a.axis, a.values[i]))
                    .collect();
                self.add_configurations(&mut plan, base, &base_cfg, &tag, &values)?;
                if !self.next_combination(&mut idx) {
                    break;
                }
            }
        }
        Ok(plan)
    }

    /// An error for this campaign.
    fn usage(&self, m: String) -> ScenarioError {
        ScenarioError::Usage(format!("campaign `{}`: {m}", self.name))
    }

    /// The spec's own checks: something to sweep, at most [`MAX_JOBS`] runs,
    /// a seed range that fits.
    fn check(&self) -> Result<()> {
        let usage = |m: String| Err(self.usage(m));
        if self.bases.is_empty() {
            return usage("`bases` is empty".into());
        }
        if self.seeds.count == 0 {
            return usage("`seeds.count` must be at least 1".into());
        }
        if self.noise_modes.is_empty() {
            return usage("`noise_modes` is empty".into());
        }
        for a in &self.axes {
            if a.values.is_empty() {
                return usage(format!("axis `{}` has no values", a.axis.name()));
            }
        }
        if self.steps == Some(0) || self.area_stride == Some(0) {
            return usage("`steps` and `area_stride` must be at least 1".into());
        }
        let combos: u64 = self
            .axes
            .iter()
            .map(|a| a.values.len() as u64)
            .try_fold(1u64, |acc, n| acc.checked_mul(n))
            .and_then(|c| c.checked_mul(self.bases.len() as u64))
            .and_then(|c| c.checked_mul(self.noise_modes.len() as u64))
            .unwrap_or(u64::MAX);
        if combos.saturating_mul(self.seeds.count) > MAX_JOBS {
            return usage(format!("more than {MAX_JOBS} runs"));
        }
        if self.seeds.first.checked_add(self.seeds.count - 1).is_none() {
            return usage("the seed range overflows u64".into());
        }
        Ok(())
    }

    /// The base configuration `base` (`auv`, `drone` or a file) with the
    /// spec's run length, observers and area stride, and its tag in ids.
    fn base_config(&self, base: &str) -> Result<(ScenarioConfig, String)> {
        let mut base_cfg = load_base(base)?;
        if let Some(s) = self.steps {
            base_cfg.steps = s;
            base_cfg.quick_steps = base_cfg.quick_steps.min(s);
        }
        if let Some(v) = &self.variants {
            base_cfg.variants = v.clone();
        }
        base_cfg.area.stride = self
            .area_stride
            .unwrap_or_else(|| (base_cfg.steps / 4).max(1));
        base_cfg.figure.set_step = base_cfg.figure.set_step.min(base_cfg.steps);
        let tag = match base {
            "auv" | "drone" => base.to_string(),
            path => Path::new(path)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| path.to_string()),
        };
        Ok((base_cfg, tag))
    }

    /// The configurations of one combination of axis values, one per noise
    /// mode: planned with a job per seed, or skipped with the reason.
    fn add_configurations(
        &self,
        plan: &mut Plan,
        base: &str,
        base_cfg: &ScenarioConfig,
        tag: &str,
        values: &[(Axis, f64)],
    ) -> Result<()> {
        for &mode in &self.noise_modes {
            let mut id = tag.to_string();
            for (a, v) in values {
                let _ = write!(id, " {}={}", a.name(), format_value(*a, *v));
            }
            let _ = write!(id, " noise={}", mode.label());
            let mut cfg = base_cfg.clone();
            // The file of the configuration carries its noise mode:
            // a failing run's written file reproduces it alone.
            cfg.noise_mode = mode;
            let reason = values
                .iter()
                .find_map(|(a, v)| a.apply(&mut cfg, *v).err())
                .or_else(|| mode.supported(cfg.fleet.n_vehicles).err())
                .or_else(|| cfg.validate().err().map(|e| format!("invalid: {e}")));
            if let Some(reason) = reason {
                plan.skipped.push(Skipped {
                    id,
                    reason,
                    runs: self.seeds.count,
                });
                continue;
            }
            if plan.configurations.iter().any(|c| c.id == id) {
                return Err(self.usage(format!("configuration `{id}` is listed twice")));
            }
            let c = plan.configurations.len();
            for s in 0..self.seeds.count {
                plan.jobs.push(Job {
                    index: plan.jobs.len(),
                    configuration: c,
                    seed: self.seeds.first + s,
                });
            }
            plan.configurations.push(Configuration {
                id,
                base: base.to_string(),
                values: values.to_vec(),
                noise_mode: mode,
                cfg,
            });
        }
        Ok(())
    }

    /// Advances the odometer `idx` over the axes' values; `false` after the
    /// last combination.
    fn next_combination(&self, idx: &mut [usize]) -> bool {
        for (d, i) in idx.iter_mut().enumerate() {
            *i += 1;
            if *i < self.axes[d].values.len() {
                return true;
            }
            *i = 0;
        }
        false
    }
}

/// A shard of a campaign: job `j` belongs to shard `j mod n`.
///
/// A shard is addressed by its index alone, so one command line serves every
/// task of a job array: `--shard i/n`, `--shard-index i --shard-count n`, or
/// `--shard-index-env VAR --shard-count n` with the index read from `VAR`
/// (`SLURM_ARRAY_TASK_ID` in a Slurm job array, `JOB_COMPLETION_INDEX` in a
/// Kubernetes Indexed Job).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, `0 ≤ index < count`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole campaign.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `i/n` (0-based `i < n`, as a job array's task id).
    ///
    /// # Errors
    /// [`ScenarioError::Usage`] for anything else.
    pub fn parse(text: &str) -> Result<Shard> {
        let bad = || {
            ScenarioError::Usage(format!(
                "--shard `{text}`: expected i/n with 0 ≤ i < n (e.g. 0/8)"
            ))
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Shard `index` of `count`.
    ///
    /// # Errors
    /// [`ScenarioError::Usage`] unless `index < count`.
    pub fn new(index: usize, count: usize) -> Result<Shard> {
        if index >= count {
            return Err(ScenarioError::Usage(format!(
                "shard index {index} of {count} shards: expected 0 ≤ index < count"
            )));
        }
        Ok(Shard { index, count })
    }

    /// The shard whose index is `text`, the value of the environment
    /// variable `var` (a job array's 0-based task index), of `count`.
    ///
    /// # Errors
    /// [`ScenarioError::Usage`] naming `var` if `text` is not a number below
    /// `count`.
    pub fn from_index_text(var: &str, text: &str, count: usize) -> Result<Shard> {
        let index: usize = text.trim().parse().map_err(|_| {
            ScenarioError::Usage(format!(
                "--shard-index-env {var}: `{text}` is not a shard index (0, 1, …)"
            ))
        })?;
        Shard::new(index, count).map_err(|e| ScenarioError::Usage(format!("{var}={text}: {e}")))
    }

    /// The shard whose index is in the environment variable `var`, of
    /// `count` ([`Shard::from_index_text`]).
    ///
    /// # Errors
    /// [`ScenarioError::Usage`] if `var` is not set or not an index below
    /// `count`.
    pub fn from_env(var: &str, count: usize) -> Result<Shard> {
        let text = std::env::var(var).map_err(|_| {
            ScenarioError::Usage(format!(
                "--shard-index-env {var}: the variable is not set (run inside the job array, \
                 or give --shard-index)"
            ))
        })?;
        Shard::from_index_text(var, &text, count)
    }

    /// Whether job `index` is in this shard.
    pub fn contains(self, index: usize) -> bool {
        index % self.count.max(1) == self.index
    }
}
