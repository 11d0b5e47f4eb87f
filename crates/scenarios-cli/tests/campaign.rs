//! `scenarios campaign`: the CI campaign (the `ci` preset, run as two shards
//! and merged), the plans of the presets, skipped axes, and the failure path
//! (non-zero status naming the seed and configuration).
#![allow(clippy::unwrap_used, unreachable_pub)]

// The integration tests of `scenarios` and of this crate share one helper file.
#[path = "../../scenarios/tests/common/mod.rs"]
mod common;

use std::path::PathBuf;
use std::time::Instant;

use scenarios::config::{Source, VehicleSection};
use scenarios::run::{RunOptions, RunResult, run, run_valid};
use scenarios_cli::campaign::spec::NoiseMode;
use scenarios_cli::campaign::{
    Axis, AxisSpec, CampaignOptions, ProgressMode, RunRecord, SeedSpec, Shard, SweepSpec, merge,
    read_records, report_dir, run_campaign, runs_file_name, shard_files,
};

/// The CI campaign: every run of the `ci` preset passes, shards merge into
/// the whole, and the report is written. Must stay well under 60 s in debug.
#[test]
fn ci_campaign_in_two_shards_merges_and_passes() {
    let start = Instant::now();
    let spec = SweepSpec::preset("ci").unwrap();
    let plan = spec.plan().unwrap();
    assert!(plan.skipped.is_empty(), "{:?}", plan.skipped);
    let dir = common::temp_dir("campaign-ci");
    let mut files: Vec<PathBuf> = Vec::new();
    for index in 0..2 {
        let shard = Shard { index, count: 2 };
        let report = run_campaign(
            &spec,
            &plan,
            &CampaignOptions {
                out: dir.join(format!("shard{index}")),
                shard,
                jobs: 2,
                progress: ProgressMode::Quiet,
                resume: false,
            },
        )
        .unwrap();
        assert!(report.passed(), "shard {index}: {:?}", report.reproduce);
        assert_eq!(report.runs, plan.jobs.len() / 2);
        files.push(
            dir.join(format!("shard{index}"))
                .join(runs_file_name(shard)),
        );
    }
    let merged = dir.join("merged");
    let report = merge(&files, &merged, None).unwrap();
    assert!(report.passed(), "{:?}", report.reproduce);
    assert_eq!(report.runs, plan.jobs.len());
    assert_eq!(report.jobs_total, plan.jobs.len());
    // Three observers × three drones × (steps + 1) slots per run.
    let steps = spec.steps.unwrap() as usize;
    assert_eq!(report.node_slots, plan.jobs.len() * 3 * 3 * (steps + 1));
    assert_eq!(report.checks, 2 * report.node_slots);
    for f in [
        "summary.md",
        "runs.jsonl",
        "areas.svg",
        "areas.png",
        "areas.csv",
    ] {
        assert!(merged.join(f).is_file(), "{f} missing");
    }
    let summary = std::fs::read_to_string(merged.join("summary.md")).unwrap();
    assert!(summary.contains("### `n_max`"), "{summary}");
    assert!(summary.contains("containment failures: **0**"), "{summary}");
    let records = read_records(&merged.join("runs.jsonl")).unwrap();
    assert_eq!(records.len(), plan.jobs.len());
    for (j, r) in records.iter().enumerate() {
        assert_eq!(r.job, j);
        assert!(!r.aborted, "{:?}", r.error);
        assert!(
            r.variants
                .iter()
                .all(|v| v.synchronized && v.mean_own_area.is_some())
        );
    }
    eprintln!("ci campaign: {:.1} s", start.elapsed().as_secs_f64());
}

/// A failing run makes the report fail and names the seed, the
/// configuration and the `scenarios run` line, with the config written.
#[test]
fn failures_are_reported_with_a_reproduce_command() {
    let dir = common::temp_dir("campaign-fail");
    let spec = SweepSpec::preset("ci").unwrap();
    let plan = spec.plan().unwrap();
    let conf = &plan.configurations[0];
    let job = plan.jobs[0];
    // A record of a run that aborted, and one with a failed check.
    let aborted = scenarios_cli::campaign::RunRecord::new(
        &spec.name,
        2,
        &job,
        conf,
        Err("observer `cz`, node 2, slot k = 18: the set is unbounded".into()),
        0.1,
    );
    let mut failed = aborted.clone();
    failed.job = 1;
    failed.aborted = false;
    failed.error = None;
    failed.variants = vec![scenarios_cli::campaign::VariantRecord {
        variant: "ccg".into(),
        checks: 10,
        node_slots: 5,
        failures: 1,
        first_failure: None,
        undecided: 0,
        faults: 1,
        synchronized: true,
        mean_own_area: Some(1.0),
    }];
    let file = dir.join("runs.jsonl");
    let lines: Vec<String> = [&aborted, &failed]
        .iter()
        .map(|r| serde_json::to_string(r).unwrap())
        .collect();
    std::fs::write(&file, lines.join("\n")).unwrap();
    let report = merge(&[file], &dir.join("out"), Some(&spec)).unwrap();
    assert!(!report.passed());
    assert_eq!((report.aborted, report.failed_runs), (1, 1));
    assert_eq!(report.reproduce.len(), 2);
    for line in &report.reproduce {
        assert!(line.contains(&format!("seed {}", job.seed)), "{line}");
        assert!(line.contains("scenarios run --config"), "{line}");
        assert!(line.contains(&conf.id), "{line}");
    }
    let failing: Vec<_> = std::fs::read_dir(dir.join("out/failing"))
        .unwrap()
        .collect();
    assert_eq!(failing.len(), 1, "one configuration and seed");
    let path = failing[0].as_ref().unwrap().path();
    let cfg = scenarios::ScenarioConfig::from_file(&path).unwrap();
    assert_eq!(cfg.seed, job.seed);
    assert_eq!(cfg.fleet.n_max, 6);
    let summary = std::fs::read_to_string(dir.join("out/summary.md")).unwrap();
    assert!(summary.contains("the set is unbounded"), "{summary}");
}

/// The parts of a run that depend on its draws: truth, inputs and every
/// observer's record, without its areas and polygons (the command line
/// stores the set figure's polygons, and at that slot the area is the
/// polygon's; a campaign draws none).
fn draws(r: &RunResult) -> impl PartialEq + std::fmt::Debug {
    let mut variants = r.variants.clone();
    for v in &mut variants {
        v.sets = None;
        v.areas.clear();
    }
    (r.truth.clone(), r.inputs.clone(), variants)
}

/// A failing run's `failing/*.toml` carries its noise mode (`[noise]`): the
/// printed `scenarios run --config … --seed … --steps …` line, done as the
/// command line does it, repeats the campaign's run draw for draw. Under a
/// uniform mode the same file and seed give another run, so the mode is
/// what makes it the same.
#[test]
fn a_failing_runs_file_reproduces_it_with_its_noise_mode() {
    let dir = common::temp_dir("campaign-repro-noise");
    let modes = vec![
        NoiseMode::Extremes,
        NoiseMode::Push {
            vehicle: 2,
            signs: [1, -1],
        },
    ];
    let mut spec = spec_with(Vec::new(), modes.clone());
    spec.seeds.count = 1;
    let plan = spec.plan().unwrap();
    assert_eq!(plan.configurations.len(), 2, "{:?}", plan.skipped);
    for (conf, job) in plan.configurations.iter().zip(&plan.jobs) {
        assert_eq!(conf.cfg.noise_mode, conf.noise_mode);
        // The run as the campaign makes it.
        let mut cfg = conf.cfg.clone();
        cfg.seed = job.seed;
        let mut opts = RunOptions::from_config(&cfg, false);
        opts.threads = 1;
        opts.set_step = None;
        let ran = run(&cfg, &opts, &mut |_| {}).unwrap();
        // Recorded as failed, so that the report writes its file.
        let rec = scenarios_cli::campaign::RunRecord::new(
            &spec.name,
            plan.jobs.len(),
            job,
            conf,
            Err("forced failure".into()),
            0.0,
        );
        let out = dir.join(format!("job{}", job.index));
        std::fs::create_dir_all(&out).unwrap();
        let file = out.join("runs.jsonl");
        std::fs::write(&file, serde_json::to_string(&rec).unwrap()).unwrap();
        let report = merge(&[file], &out.join("report"), None).unwrap();
        assert_eq!(report.reproduce.len(), 1);
        // `scenarios run --config PATH --seed S --steps K`, as the CLI runs it.
        let line = report.reproduce[0].lines().last().unwrap().trim();
        let words: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(words[..3], ["scenarios", "run", "--config"], "{line}");
        assert_eq!((words[4], words[6]), ("--seed", "--steps"), "{line}");
        let source = Source::parse(words[3]);
        let mut again = source.parse_config().unwrap();
        assert_eq!(again.noise_mode, conf.noise_mode);
        again.seed = words[5].parse().unwrap();
        again.steps = words[7].parse().unwrap();
        let valid = again.validated().unwrap();
        let repro = run_valid(valid, &RunOptions::from_config(&valid, false), &mut |_| {}).unwrap();
        assert_eq!(draws(&repro), draws(&ran), "{}", conf.id);
        // The same file without its noise mode is another run.
        again.noise_mode = NoiseMode::Uniform;
        let uniform = run(&again, &RunOptions::from_config(&again, false), &mut |_| {}).unwrap();
        assert_ne!(uniform.truth, ran.truth, "{}", conf.id);
    }
}

#[test]
fn presets_have_the_promised_sizes() {
    let default = SweepSpec::preset("default").unwrap().plan().unwrap();
    assert!(
        (200..1000).contains(&default.jobs.len()),
        "{}",
        default.jobs.len()
    );
    let soak = SweepSpec::preset("soak").unwrap().plan().unwrap();
    assert!(soak.jobs.len() >= 10_000, "{}", soak.jobs.len());
    assert!(soak.skipped.is_empty(), "{:?}", soak.skipped);
    let fleet = SweepSpec::preset("soak-fleet").unwrap().plan().unwrap();
    // Drones come with three vehicles at most: their four-vehicle half is skipped.
    assert!(fleet.jobs.len() >= 1000, "{}", fleet.jobs.len());
    let large = SweepSpec::preset("large").unwrap().plan().unwrap();
    assert!(large.jobs.len() >= 10_000, "{}", large.jobs.len());
    // Shards partition the jobs.
    let n = 7;
    let total: usize = (0..n)
        .map(|i| {
            let s = Shard { index: i, count: n };
            large.jobs.iter().filter(|j| s.contains(j.index)).count()
        })
        .sum();
    assert_eq!(total, large.jobs.len());
    assert!(SweepSpec::preset("huge").is_err());
}

fn spec_with(axes: Vec<AxisSpec>, modes: Vec<NoiseMode>) -> SweepSpec {
    SweepSpec {
        name: "t".into(),
        bases: vec!["drone".into()],
        axes,
        noise_modes: modes,
        seeds: SeedSpec { first: 1, count: 3 },
        steps: Some(4),
        variants: None,
        area_stride: None,
    }
}

#[test]
fn axes_set_consistent_fields_and_unsupported_values_are_skipped_with_a_reason() {
    let spec = spec_with(
        vec![
            AxisSpec {
                axis: Axis::Disturbance,
                values: vec![0.25],
            },
            AxisSpec {
                axis: Axis::NVehicles,
                values: vec![2.0, 5.0],
            },
            AxisSpec {
                axis: Axis::Loss,
                values: vec![0.0, 0.2],
            },
        ],
        vec![
            NoiseMode::Uniform,
            NoiseMode::Extremes,
            NoiseMode::Push {
                vehicle: 1,
                signs: [1, -1],
            },
            NoiseMode::Push {
                vehicle: 3,
                signs: [1, 1],
            },
        ],
    );
    let plan = spec.plan().unwrap();
    // Drone, disturbance 0.25, 2 vehicles, loss 0 or 0.2, uniform, extremes
    // or vehicle 1 pushed: 6 configurations; 5 vehicles and pushing the
    // absent vehicle 3 are skipped.
    assert_eq!(plan.configurations.len(), 6, "{:?}", plan.skipped);
    assert_eq!(plan.jobs.len(), 18);
    let lossy = plan
        .configurations
        .iter()
        .find(|c| c.values.iter().any(|(a, v)| *a == Axis::Loss && *v > 0.0))
        .unwrap();
    assert_eq!(lossy.cfg.link.loss, 0.2);
    let cfg = &plan.configurations[0].cfg;
    assert_eq!(cfg.bounds.disturbance, 0.25);
    assert_eq!(cfg.vehicles, VehicleSection::Drone { disturbance: 0.25 });
    assert_eq!(cfg.fleet.n_vehicles, 2);
    assert_eq!(cfg.initial.positions.len(), 2);
    assert_eq!(plan.skipped.len(), 2 * 2 * 4 - 6);
    let reasons: Vec<&str> = plan.skipped.iter().map(|s| s.reason.as_str()).collect();
    assert!(reasons.iter().any(|r| r.contains("describes 3 vehicles")));
    assert!(
        reasons
            .iter()
            .any(|r| r.contains("`push3(+,+)` skipped: the fleet has vehicles 1–2"))
    );
    assert!(
        plan.configurations
            .iter()
            .any(|c| c.id.contains("noise=push1(+,-)"))
    );
}

#[test]
fn bad_specs_and_arguments_are_errors_not_panics() {
    let empty_axis = spec_with(
        vec![AxisSpec {
            axis: Axis::NMax,
            values: vec![],
        }],
        vec![NoiseMode::Uniform],
    );
    assert!(empty_axis.plan().unwrap_err().to_string().contains("n_max"));
    let mut no_seeds = spec_with(vec![], vec![NoiseMode::Uniform]);
    no_seeds.seeds.count = 0;
    assert!(no_seeds.plan().is_err());
    let mut missing = spec_with(vec![], vec![NoiseMode::Uniform]);
    missing.bases = vec!["/nonexistent/base.toml".into()];
    assert!(missing.plan().is_err());
    // A fractional n_max is skipped with its reason, not truncated.
    let frac = spec_with(
        vec![AxisSpec {
            axis: Axis::NMax,
            values: vec![6.5],
        }],
        vec![NoiseMode::Uniform],
    );
    let plan = frac.plan().unwrap();
    assert!(plan.jobs.is_empty());
    assert!(plan.skipped[0].reason.contains("integer"));
    for bad in ["", "1", "2/2", "a/b", "0/0", "-1/3"] {
        assert!(Shard::parse(bad).is_err(), "{bad}");
    }
    assert_eq!(Shard::parse("3/8").unwrap(), Shard { index: 3, count: 8 });
    assert!(
        SweepSpec::from_toml_str("name = 1", std::path::Path::new("x.toml"))
            .unwrap_err()
            .to_string()
            .contains("x.toml")
    );
    let dir = common::temp_dir("campaign-bad");
    let junk = dir.join("junk.jsonl");
    std::fs::write(&junk, "{\"not\": \"a record\"}\n").unwrap();
    let err = merge(&[junk], &dir.join("out"), None)
        .unwrap_err()
        .to_string();
    assert!(err.contains("line 1"), "{err}");
    assert!(merge(&[], &dir.join("out"), None).is_err());
    // Every preset round-trips through its TOML form (`print-spec`).
    for p in SweepSpec::PRESETS {
        let spec = SweepSpec::preset(p).unwrap();
        let text = toml::to_string_pretty(&spec).unwrap();
        let back = SweepSpec::from_toml_str(&text, std::path::Path::new("p.toml")).unwrap();
        assert_eq!(back, spec);
    }
}

#[test]
fn a_stopped_campaign_resumes_where_it_stopped() {
    let spec = SweepSpec::preset("ci").unwrap();
    let plan = spec.plan().unwrap();
    let dir = common::temp_dir("campaign-resume");
    let options = |resume| CampaignOptions {
        out: dir.clone(),
        shard: Shard { index: 0, count: 1 },
        jobs: 2,
        progress: ProgressMode::Quiet,
        resume,
    };
    let full = run_campaign(&spec, &plan, &options(false)).unwrap();
    let path = dir.join("runs.jsonl");
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), plan.jobs.len());
    // Stop after three runs, the fourth line cut in the middle.
    let cut = format!(
        "{}\n{}",
        lines[..3].join("\n"),
        &lines[3][..lines[3].len() / 2]
    );
    std::fs::write(&path, cut).unwrap();
    let resumed = run_campaign(&spec, &plan, &options(true)).unwrap();
    assert!(resumed.passed());
    let after = scenarios_cli::campaign::read_records(&path).unwrap();
    let mut jobs: Vec<usize> = after.iter().map(|r| r.job).collect();
    jobs.sort_unstable();
    assert_eq!(
        jobs,
        (0..plan.jobs.len()).collect::<Vec<_>>(),
        "each job once"
    );
    // The kept runs are the stopped attempt's, unchanged.
    for line in &lines[..3] {
        assert!(std::fs::read_to_string(&path).unwrap().contains(line));
    }
    assert_eq!(full.passed(), resumed.passed());
    // Another campaign's file is refused, not mixed in.
    let other = SweepSpec {
        name: "other".into(),
        ..spec.clone()
    };
    assert!(run_campaign(&other, &other.plan().unwrap(), &options(true)).is_err());
    std::fs::remove_dir_all(&dir).ok();
}

/// Five short drone runs: enough for uneven shards, cheap in debug.
const TINY: &str = r#"
name = "tiny"
bases = ["drone"]
steps = 3
area_stride = 3

[[axes]]
axis = "n_max"
values = [6.0]

[[noise_modes]]
mode = "uniform"

[seeds]
first = 7
count = 5
"#;

/// The records of a runs file in job order (workers write them as they
/// finish) and without their wall times (the only field a second run of the
/// same job may change).
fn records_without_time(path: &std::path::Path) -> Vec<RunRecord> {
    let mut records: Vec<RunRecord> = read_records(path)
        .unwrap()
        .into_iter()
        .map(|r| RunRecord { seconds: 0.0, ..r })
        .collect();
    records.sort_by_key(|r| r.job);
    records
}

/// Shards 0..n, all writing into one folder as the tasks of a job array do,
/// merge into exactly the unsharded campaign: the same records, the same
/// tallies, the same summary and area table.
#[test]
fn shards_in_one_folder_merge_into_the_unsharded_campaign() {
    let spec = SweepSpec::from_toml_str(TINY, std::path::Path::new("tiny.toml")).unwrap();
    let plan = spec.plan().unwrap();
    assert_eq!(plan.jobs.len(), 5);
    let dir = common::temp_dir("campaign-shards");
    let options = |out: PathBuf, shard| CampaignOptions {
        out,
        shard,
        jobs: 2,
        progress: ProgressMode::Quiet,
        resume: false,
    };
    let whole_dir = dir.join("whole");
    let whole = run_campaign(&spec, &plan, &options(whole_dir.clone(), Shard::ALL)).unwrap();
    assert!(whole.passed(), "{:?}", whole.reproduce);
    assert_eq!(whole.runs, 5);

    let shared = dir.join("shared");
    let mut sizes = Vec::new();
    for index in 0..3 {
        let shard = Shard::new(index, 3).unwrap();
        let report = run_campaign(&spec, &plan, &options(shared.clone(), shard)).unwrap();
        sizes.push(report.runs);
        assert!(shared.join(runs_file_name(shard)).is_file());
        assert_eq!(
            report.summary,
            report_dir(&shared, shard).join("summary.md")
        );
    }
    assert_eq!(sizes, [2, 2, 1], "jobs j with j mod 3 = i");
    let files = shard_files(&shared).unwrap();
    assert_eq!(files.len(), 3);
    let merged = merge(&files, &shared, Some(&spec)).unwrap();

    assert_eq!(
        records_without_time(&shared.join("runs.jsonl")),
        records_without_time(&whole_dir.join("runs.jsonl"))
    );
    let tallies = |r: &scenarios_cli::campaign::Report| {
        (
            r.runs,
            r.jobs_total,
            r.node_slots,
            r.checks,
            r.failures,
            r.aborted,
        )
    };
    assert_eq!(tallies(&merged), tallies(&whole));
    // The merged summary is the whole's but for the wall time, which only a
    // run that made every job knows.
    let text = |p: PathBuf| std::fs::read_to_string(p).unwrap();
    let without_wall = |t: String| -> Vec<String> {
        t.lines()
            .filter(|l| !l.starts_with("- wall time:"))
            .map(str::to_string)
            .collect()
    };
    assert_eq!(
        without_wall(text(shared.join("summary.md"))),
        without_wall(text(whole_dir.join("summary.md")))
    );
    assert_eq!(
        text(shared.join("areas.csv")),
        text(whole_dir.join("areas.csv"))
    );

    // A task that has not written its runs file is named, not skipped.
    std::fs::remove_file(shared.join(runs_file_name(Shard::new(1, 3).unwrap()))).unwrap();
    let e = shard_files(&shared).unwrap_err().to_string();
    assert!(e.contains("shards 1 of 3 are missing"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_shard_index_comes_from_a_job_arrays_variable() {
    assert_eq!(
        Shard::from_index_text("SLURM_ARRAY_TASK_ID", "3", 4).unwrap(),
        Shard { index: 3, count: 4 }
    );
    assert_eq!(
        Shard::from_index_text("JOB_COMPLETION_INDEX", " 0\n", 2).unwrap(),
        Shard { index: 0, count: 2 }
    );
    for (text, count) in [("4", 4), ("-1", 4), ("", 4), ("one", 4), ("0", 0)] {
        let e = Shard::from_index_text("SLURM_ARRAY_TASK_ID", text, count).unwrap_err();
        assert!(e.to_string().contains("SLURM_ARRAY_TASK_ID"), "{e}");
    }
    assert!(Shard::from_env("SCENARIOS_TEST_SURELY_UNSET_VARIABLE", 2).is_err());
}
