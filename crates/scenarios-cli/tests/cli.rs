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
