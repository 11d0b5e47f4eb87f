//! Multi-process runs on 127.0.0.1: the `coopnav-zenoh` binary launches a
//! world and one process per vehicle; the results are compared with the
//! in-process harness `coopnav::sim::SimFleet`.

use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

use coopnav::sim::{Restart, SimFleet};
use coopnav_zenoh::RunOptions;
use coopnav_zenoh::world::{SlotRecord, Summary};

/// What the in-process harness gives per slot and node.
#[derive(Debug, PartialEq)]
struct NodeState {
    vehicle: usize,
    x_hat_bits: Vec<[u64; 2]>,
    inputs_bits: Vec<[u64; 2]>,
    order: u32,
    n_generators: u32,
    n_constraints: u32,
}

fn bits(v: &[[f64; 2]]) -> Vec<[u64; 2]> {
    v.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect()
}

fn in_process(opts: &RunOptions, restarts: Vec<Restart>) -> Vec<Vec<NodeState>> {
    let mut setup = opts.setup().unwrap();
    setup.restarts = restarts;
    let mut fleet = SimFleet::new(setup).unwrap();
    (0..opts.steps)
        .map(|_| {
            let report = fleet.step().unwrap();
            report.outputs[0]
                .iter()
                .map(|(i, _)| {
                    let node = fleet.node(0, *i).unwrap();
                    let set = node.fleet_set();
                    NodeState {
                        vehicle: *i,
                        x_hat_bits: bits(node.x_hat()),
                        inputs_bits: bits(node.inputs()),
                        order: set.order() as u32,
                        n_generators: set.n_generators() as u32,
                        n_constraints: set.n_constraints() as u32,
                    }
                })
                .collect()
        })
        .collect()
}

/// Asserts equality slot by slot, showing the first difference only.
fn assert_same(zenoh: &[Vec<NodeState>], sim: &[Vec<NodeState>]) {
    assert_eq!(zenoh.len(), sim.len(), "number of slots");
    for (k, (z, s)) in zenoh.iter().zip(sim).enumerate() {
        assert_eq!(
            z,
            s,
            "slot {}: over Zenoh (left) vs in-process (right)",
            k + 1
        );
    }
}

fn over_zenoh(records: &[SlotRecord]) -> Vec<Vec<NodeState>> {
    records
        .iter()
        .map(|r| {
            r.vehicles
                .iter()
                .map(|v| NodeState {
                    vehicle: v.vehicle,
                    x_hat_bits: v.x_hat_bits.clone(),
                    inputs_bits: v.inputs_bits.clone(),
                    order: v.order,
                    n_generators: v.n_generators,
                    n_constraints: v.n_constraints,
                })
                .collect()
        })
        .collect()
}

/// Runs `launch` with `extra` arguments; returns the per-slot records and the summary.
fn launch(name: &str, opts: &RunOptions, extra: &[&str]) -> (Vec<SlotRecord>, Summary) {
    let dir: PathBuf =
        std::env::temp_dir().join(format!("coopnav-zenoh-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let log = dir.join("slots.jsonl");
    let summary = dir.join("summary.json");
    let started = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_coopnav-zenoh"))
        .arg("launch")
        .args(opts.to_args())
        .args(["--log", log.to_str().unwrap()])
        .args(["--summary", summary.to_str().unwrap()])
        .args(["--slot-timeout", "30", "--join-timeout", "20"])
        .args(extra)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    eprintln!(
        "{name}: launch took {:.1} s\n{stdout}",
        started.elapsed().as_secs_f64()
    );
    assert!(
        out.status.success(),
        "launch failed: {}\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let records: Vec<SlotRecord> = std::fs::read_to_string(&log)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let summary: Summary =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    // Best effort: the files are small.
    let _ = std::fs::remove_dir_all(&dir);
    (records, summary)
}

fn auv(steps: u64) -> RunOptions {
    RunOptions {
        steps,
        seed: 11,
        // Small sets keep the debug build fast; reduction still runs.
        n_max: Some(6),
        ..RunOptions::default()
    }
}

#[test]
fn lock_step_run_matches_the_in_process_harness_bit_for_bit() {
    let opts = auv(8);
    let (records, summary) = launch("paper", &opts, &[]);
    assert_eq!(records.len(), 8);
    assert_same(&over_zenoh(&records), &in_process(&opts, Vec::new()));
    assert_eq!(summary.started, vec![0, 1, 2, 3]);
    assert!(summary.lost.is_empty());
    assert_eq!(summary.synchronized_slots, 8);
    assert_eq!(summary.containment_checks, 32);
    assert_eq!(summary.containment_outside, 0);
    assert_eq!(summary.frames_published, 8);
    assert!(summary.frame_bytes_in > 0);
    assert_eq!(summary.processes.len(), 5);
    assert_eq!(summary.final_areas.len(), 4);
    assert!(
        summary
            .final_areas
            .iter()
            .all(|(_, a)| 0.0 < a[1] && a[0] <= a[1])
    );
}

#[test]
fn lossy_loss_tolerant_run_matches_the_in_process_harness_bit_for_bit() {
    let opts = RunOptions {
        loss: 0.3,
        loss_tolerant: true,
        ..auv(8)
    };
    let (records, summary) = launch("lossy", &opts, &[]);
    assert_same(&over_zenoh(&records), &in_process(&opts, Vec::new()));
    assert!(summary.frames_lost > 0, "the link model lost nothing");
    assert_eq!(summary.containment_outside, 0);
}

#[test]
fn frames_of_another_fleet_are_rejected_not_applied() {
    let opts = auv(8);
    let (records, summary) = launch("intruder", &opts, &["--intruder", "2"]);
    assert!(
        summary.events.rejected_other_fleet > 0,
        "no foreign frame reached a node: {summary:?}"
    );
    // Nothing of them was applied: the run is the harness's, bit for bit.
    assert_same(&over_zenoh(&records), &in_process(&opts, Vec::new()));
    assert_eq!(summary.containment_outside, 0);
}

#[test]
fn a_vehicle_that_never_starts_leaves_the_others_sound() {
    let opts = RunOptions {
        loss_tolerant: true,
        ..auv(8)
    };
    let (records, summary) = launch("never", &opts, &["--skip", "3", "--join-timeout", "4"]);
    assert_eq!(summary.never_started, vec![3]);
    assert_eq!(summary.containment_outside, 0);
    assert_eq!(summary.containment_checks, 24);
    let restart = Restart {
        vehicle: 3,
        down_from: 1,
        up_at: None,
        own_radius: 1.0,
        area: ([0.0, 0.0], 100.0),
    };
    assert_same(&over_zenoh(&records), &in_process(&opts, vec![restart]));
}

#[test]
fn realtime_run_keeps_the_slot_clock_and_stays_sound() {
    // Loss-tolerant: a node late for its deadline (a loaded machine) keeps
    // the sets sound; how many are late is reported, not asserted.
    let opts = RunOptions {
        loss_tolerant: true,
        ..auv(6)
    };
    let (records, summary) = launch("realtime", &opts, &["--realtime"]);
    assert_eq!(records.len(), 6);
    // Six slots of 0.5 s: slot 6 starts 2.5 s after slot 1.
    assert!(
        summary.wall_s >= 2.45,
        "slots ran faster than the clock: {}",
        summary.wall_s
    );
    assert_eq!(summary.containment_outside, 0);
    let late: usize = records.iter().map(|r| r.late.len()).sum();
    assert_eq!(late as u64, summary.late_reports);
}

#[test]
fn both_paper_experiments_match_the_in_process_harness() {
    // The paper's configurations (n_max = 100 and 20), 20 slots each.
    for (name, scenario) in [
        ("auv20", coopnav_zenoh::Scenario::Auv),
        ("drone20", coopnav_zenoh::Scenario::Drone),
    ] {
        let opts = RunOptions {
            scenario,
            steps: 20,
            seed: 3,
            ..RunOptions::default()
        };
        let (records, summary) = launch(name, &opts, &["--check-every", "5"]);
        assert_eq!(
            over_zenoh(&records),
            in_process(&opts, Vec::new()),
            "{name}"
        );
        assert_eq!(summary.synchronized_slots, 20, "{name}");
        assert_eq!(summary.containment_outside, 0, "{name}");
        assert!(summary.containment_checks > 0, "{name}");
    }
}

#[test]
fn a_vehicle_killed_and_restarted_rejoins_soundly_and_resynchronizes() {
    // Vehicle 2 is killed with SIGKILL before slot 4 and restarted (a new
    // process, `Node::join`) at slot 7; loss-tolerant mode.
    let opts = RunOptions {
        loss_tolerant: true,
        ..auv(12)
    };
    let (records, summary) = launch("restart", &opts, &["--restart", "2:4:7"]);
    assert_eq!(summary.rejoined, vec![2]);
    assert_eq!(summary.containment_outside, 0);
    let reporting: Vec<Vec<usize>> = records
        .iter()
        .map(|r| r.vehicles.iter().map(|v| v.vehicle).collect())
        .collect();
    assert_eq!(reporting[3], vec![0, 1, 3], "vehicle 2 reported while down");
    assert_eq!(reporting[6], vec![0, 1, 2, 3], "vehicle 2 did not rejoin");
    assert!(records.last().unwrap().synchronized, "no resynchronization");
    let restart = Restart {
        vehicle: 2,
        down_from: 4,
        up_at: Some(7),
        own_radius: 1.0,
        area: ([0.0, 0.0], 100.0),
    };
    assert_same(&over_zenoh(&records), &in_process(&opts, vec![restart]));
}
