//! The `scenarios` binary: help per subcommand, the built-in configurations,
//! and arguments rejected before anything runs.
#![allow(clippy::unwrap_used, unreachable_pub)]

use std::process::{Command, Output};

fn scenarios(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_scenarios"))
        .args(args)
        .output()
        .expect("run the scenarios binary")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn every_subcommand_has_help() {
    for (args, needle) in [
        (&["--help"][..], "reproduce"),
        (&["reproduce", "--help"], "--auv"),
        (&["run", "--help"], "--variant"),
        (&["check", "--help"], "FILE|auv|drone"),
        (&["print-config", "--help"], "measurement"),
        (&["campaign", "--help"], "--shard"),
        (&["campaign", "merge", "--help"], "FILES"),
        (&["campaign", "print-spec", "--help"], "soak"),
    ] {
        let o = scenarios(args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        assert!(stdout(&o).contains(needle), "{args:?}: {}", stdout(&o));
    }
}

#[test]
fn check_accepts_the_built_in_names_and_files() {
    let o = scenarios(&["check", "--config", "drone"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("configs/drone.toml (built in): ok"));
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/configs/auv.toml");
    let o = scenarios(&["check", "--config", file]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains(": ok (AUV"), "{}", stdout(&o));
}

#[test]
fn bad_arguments_fail_before_running() {
    for (args, needle) in [
        (
            &["run", "--config", "auv", "--steps", "5", "--quick"][..],
            "cannot be used with",
        ),
        (&["run", "--config", "auv", "--loss", "2"], "probability"),
        (&["run", "--config", "auv", "--variant", "kalman"], "kalman"),
        (&["campaign", "--preset", "huge"], "huge"),
        (&["campaign", "--shard", "3/2"], "--shard"),
        (&["frobnicate"], "frobnicate"),
    ] {
        let o = scenarios(args);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn an_invalid_override_names_the_file_and_field() {
    let o = scenarios(&["run", "--config", "auv", "--variant", "ccg,ccg"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("<built-in configs/auv.toml>") && e.contains("variants"),
        "{e}"
    );
}

#[test]
fn print_spec_and_print_config_print_toml() {
    let o = scenarios(&["campaign", "print-spec", "ci"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("name = \"ci\""), "{}", stdout(&o));
    let o = scenarios(&["print-config", "auv"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o), scenarios::config::AUV_TOML);
}

/// One command line for every task of a job array: each task takes its
/// shard index from the array's variable, all write into one folder, and
/// `merge --from` joins them (and refuses while a task is missing).
#[test]
fn a_job_array_runs_one_command_line_and_merges() {
    let dir = std::env::temp_dir().join(format!("scenarios-cli-array-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("tiny.toml");
    std::fs::write(
        &spec,
        "name = \"tiny\"\nbases = [\"drone\"]\nsteps = 2\narea_stride = 2\n\n\
         [[axes]]\naxis = \"n_max\"\nvalues = [6.0]\n\n\
         [[noise_modes]]\nmode = \"uniform\"\n\n[seeds]\nfirst = 3\ncount = 3\n",
    )
    .unwrap();
    let out = dir.join("out");
    let (spec, out_s) = (spec.to_str().unwrap(), out.to_str().unwrap());
    let task = |index: &str| {
        Command::new(env!("CARGO_BIN_EXE_scenarios"))
            .args([
                "campaign", "--spec", spec, "--out", out_s, "--quiet", "--jobs", "1",
            ])
            .args([
                "--shard-index-env",
                "SLURM_ARRAY_TASK_ID",
                "--shard-count",
                "2",
            ])
            .env("SLURM_ARRAY_TASK_ID", index)
            .output()
            .unwrap()
    };
    let merge = || scenarios(&["campaign", "merge", "--from", out_s, "--out", out_s]);
    let o = task("0");
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("runs-0-of-2.jsonl").is_file());
    assert!(out.join("shard-0-of-2/summary.md").is_file());
    let o = merge();
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("shards 1 of 2 are missing"),
        "{}",
        stderr(&o)
    );
    let o = task("1");
    assert!(o.status.success(), "{}", stderr(&o));
    let o = merge();
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(summary.contains("- runs: **3** of 3"), "{summary}");
    // An index outside the array is an error before anything runs.
    let o = task("2");
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("SLURM_ARRAY_TASK_ID=2"),
        "{}",
        stderr(&o)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn printed_configurations_parse_back_to_the_built_in_ones() {
    use scenarios::config::{Kind, ScenarioConfig};
    for (name, kind) in [("auv", Kind::Auv), ("drone", Kind::Drone)] {
        let o = scenarios(&["print-config", name]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let printed = ScenarioConfig::from_toml_str(&stdout(&o), "printed.toml").unwrap();
        assert_eq!(printed, ScenarioConfig::builtin(kind).unwrap(), "{name}");
    }
}
