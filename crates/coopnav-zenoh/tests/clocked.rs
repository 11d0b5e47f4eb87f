//! A clocked mission on 127.0.0.1: `launch --clocked` gives every process
//! the same start `t₀`; the vehicles run their slots by their own clocks,
//! the world publishes what their sensors see and applies their commands.
//! Containment must hold in every check, and every vehicle must have run
//! every slot. Nothing here depends on how fast the machine is: a vehicle
//! that falls behind runs its slots late, without readings, and stays
//! sound.
#![allow(clippy::unwrap_used, unreachable_pub)]

use std::process::Command;

use coopnav_zenoh::world::Summary;

#[test]
fn clocked_vehicles_with_the_world_as_a_participant_stay_sound() {
    let steps = 12;
    let dir = std::env::temp_dir().join(format!("coopnav-zenoh-clocked-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let summary_path = dir.join("summary.json");
    let out = Command::new(env!("CARGO_BIN_EXE_coopnav-zenoh"))
        .arg("launch")
        .args(["--config", "auv", "--variant", "ccg", "--n-max", "4"])
        .args(["--loss", "0.2", "--steps", &steps.to_string()])
        .args(["--summary", summary_path.to_str().unwrap()])
        .args(["--slot-timeout", "30", "--join-timeout", "20", "--quiet"])
        .arg("--clocked")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    eprintln!("{stdout}\n{stderr}");
    assert!(out.status.success(), "launch failed: {:?}", out.status);
    let summary: Summary =
        serde_json::from_str(&std::fs::read_to_string(&summary_path).unwrap()).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(summary.slots, steps);
    assert_eq!(summary.started, [0, 1, 2, 3]);
    assert!(summary.lost.is_empty(), "lost: {:?}", summary.lost);
    // The sets of every report checked, none outside (undecided counts
    // neither way: the certificate could not decide).
    assert!(summary.containment_checks > 0);
    assert_eq!(summary.containment_outside, 0);
    // The world drew the link for every receiver it sent a reading.
    assert!(summary.frames_delivered + summary.frames_lost > 0);
    // Every vehicle ran every slot by its clock; the readings reached
    // them (one at least: 48 readings each 125 ms late is no machine's).
    let mut with_reading = 0;
    for i in 0..4 {
        let line = format!("vehicle {i}: {steps} slots by its clock: ");
        let at = stderr
            .find(&line)
            .unwrap_or_else(|| panic!("no `{line}` in the vehicles' output"));
        let n: u64 = stderr[at + line.len()..]
            .split_whitespace()
            .next()
            .unwrap()
            .parse()
            .unwrap();
        with_reading += n;
    }
    assert!(with_reading > 0);
}
