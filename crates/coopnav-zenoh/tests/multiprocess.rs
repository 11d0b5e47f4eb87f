//! Multi-process runs on 127.0.0.1: the `coopnav-zenoh` binary launches a
//! world and one process per vehicle (frames go vehicle → vehicle); the
//! results are compared with the in-process runs of the same experiment:
//! the harness `coopnav_sim::SimFleet` with the `scenarios` truth, node by
//! node and slot by slot, and `scenarios::run::run`, record by record.
#![allow(clippy::unwrap_used, unreachable_pub)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use coopnav::Variant;
use coopnav_sim::{Restart, SimFleet};
use coopnav_zenoh::RunOptions;
use coopnav_zenoh::world::{SlotRecord, Summary};
use serde_json::Value;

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

/// The harness with the truth of `scenarios run` (vehicle models, sensors,
/// noise, link), as the world builds it.
fn in_process(opts: &RunOptions, restarts: Vec<Restart>) -> Vec<Vec<NodeState>> {
    let resolved = opts.resolve().unwrap();
    let (mut setup, dynamics) = resolved.world().unwrap();
    setup.restarts = restarts;
    let mut fleet = SimFleet::with_vehicles(setup, dynamics).unwrap();
    (0..resolved.steps())
        .map(|_| {
            let report = fleet.step().unwrap();
            report
                .observer(0)
                .map(|r| {
                    let i = &r.vehicle;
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

/// `scenarios run` of the same experiment, as JSON (without its timing),
/// with the options the `scenarios run` command takes from the file (the
/// set figure's slot among them, whose areas are refined).
fn scenarios_run(opts: &RunOptions) -> Value {
    let resolved = opts.resolve().unwrap();
    let valid = resolved.scenario.validated().unwrap();
    let mut run = scenarios::RunOptions::from_config(&valid, false);
    run.threads = 1;
    let result = scenarios::run::run_valid(valid, &run, &mut |_| {}).unwrap();
    let mut v = serde_json::to_value(&result).unwrap();
    v.as_object_mut().unwrap().remove("timing");
    v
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

/// Asserts that the multi-process run recorded what `scenarios run` did:
/// truth, applied inputs, tracking, and every record of the observer
/// (containment checks and failures, areas, events, synchronization, set
/// sizes, frame bytes), except `skip` (fields that legitimately differ).
fn assert_same_run(zenoh: &Value, scenarios: &Value, skip: &[&str]) {
    let z = zenoh.as_object().unwrap();
    let s = scenarios.as_object().unwrap();
    for (key, value) in s {
        if key == "timing" || skip.contains(&key.as_str()) {
            continue;
        }
        if key == "variants" {
            // Every observer: the driving one and the shadow fleets.
            let (zs, ss) = (z["variants"].as_array().unwrap(), value.as_array().unwrap());
            assert_eq!(zs.len(), ss.len(), "number of observers");
            for (f, (zv, sv)) in zs.iter().zip(ss).enumerate() {
                for (field, v) in sv.as_object().unwrap() {
                    if skip.contains(&field.as_str()) {
                        continue;
                    }
                    assert_eq!(
                        &zv[field], v,
                        "variants[{f}].{field}: over Zenoh vs scenarios run"
                    );
                }
            }
            continue;
        }
        assert_eq!(&z[key], value, "{key}: over Zenoh vs scenarios run");
    }
}

/// The observers of a recorded run, driving first.
fn observers(result: &Value) -> Vec<String> {
    result["variants"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v["variant"].as_str().unwrap().to_string())
        .collect()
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

struct Launched {
    records: Vec<SlotRecord>,
    summary: Summary,
    result: Value,
    stdout: String,
}

/// Runs `launch` with `extra` arguments; returns the per-slot records, the
/// summary and the `scenarios` record of the run.
fn launch(name: &str, opts: &RunOptions, extra: &[&str]) -> Launched {
    let dir: PathBuf =
        std::env::temp_dir().join(format!("coopnav-zenoh-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = |f: &str| dir.join(f).to_str().unwrap().to_string();
    let started = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_coopnav-zenoh"))
        .arg("launch")
        .args(opts.to_args())
        .args(["--log", &file("slots.jsonl")])
        .args(["--summary", &file("summary.json")])
        .args(["--result", &file("result.json")])
        .args(["--slot-timeout", "30", "--join-timeout", "20"])
        .args(extra)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    eprintln!(
        "{name}: launch took {:.1} s\n{stdout}\n{}",
        started.elapsed().as_secs_f64(),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.status.success(),
        "launch failed: {}\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap();
    let records: Vec<SlotRecord> = read("slots.jsonl")
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let summary: Summary = serde_json::from_str(&read("summary.json")).unwrap();
    let result: Value = serde_json::from_str(&read("result.json")).unwrap();
    // Best effort: the files are small.
    let _ = std::fs::remove_dir_all(&dir);
    Launched {
        records,
        summary,
        result,
        stdout,
    }
}

fn auv(steps: u64) -> RunOptions {
    RunOptions {
        steps: Some(steps),
        seed: Some(11),
        // Small sets keep the debug build fast; reduction still runs.
        n_max: Some(6),
        ..RunOptions::default()
    }
}

#[test]
fn lock_step_run_matches_the_in_process_run_bit_for_bit() {
    let opts = auv(8);
    let run = launch("paper", &opts, &[]);
    assert_eq!(run.records.len(), 8);
    assert_same(&over_zenoh(&run.records), &in_process(&opts, Vec::new()));
    // The file's observers: CCG drives, CZ runs as a shadow fleet; every
    // variant's record is that of `scenarios run`.
    assert_eq!(observers(&run.result), ["ccg", "cz"]);
    assert_same_run(&run.result, &scenarios_run(&opts), &[]);
    let s = &run.summary;
    assert_eq!(s.started, vec![0, 1, 2, 3]);
    assert!(s.lost.is_empty());
    assert_eq!(s.synchronized_slots, 8);
    // Two checks per node and slot, slot 0 (the priors) included.
    assert_eq!(s.containment_checks, 2 * 4 * 9);
    assert_eq!(s.containment_outside, 0);
    assert_eq!(s.frames_published, 8);
    assert_eq!(s.shadow_frames_published, 8);
    assert!(s.frame_bytes_in > 0);
    assert_eq!(s.observers, ["ccg", "cz"]);
    assert_eq!(s.processes.len(), 5);
    assert_eq!(s.final_areas.len(), 4);
    assert!(
        s.final_areas
            .iter()
            .all(|(_, a)| 0.0 < a[1] && a[0] <= a[1])
    );
    // The summary of `scenarios run`.
    assert!(run.stdout.contains("Containment: 100%"), "{}", run.stdout);
    assert!(run.stdout.contains("| agent |"), "{}", run.stdout);
    assert!(
        run.stdout.contains("CCG/CZ mean-area ratio"),
        "{}",
        run.stdout
    );
}

#[test]
fn lossy_run_matches_the_in_process_run_bit_for_bit() {
    // 30 % independent loss: the loss-tolerant mode, as `scenarios run --loss 0.3`;
    // `--variant cz,ccg`: CZ drives, CCG is the shadow fleet.
    let opts = RunOptions {
        loss: Some(0.3),
        variants: vec![Variant::ConstrainedZonotope, Variant::Ccg],
        ..auv(8)
    };
    let run = launch("lossy", &opts, &[]);
    assert_same(&over_zenoh(&run.records), &in_process(&opts, Vec::new()));
    assert_eq!(observers(&run.result), ["cz", "ccg"]);
    assert_same_run(&run.result, &scenarios_run(&opts), &[]);
    assert!(run.summary.frames_lost > 0, "the link model lost nothing");
    assert_eq!(run.summary.containment_outside, 0);
}

#[test]
fn the_whole_link_model_is_reproduced() {
    // Bursty loss, corruption and late frames from a scenario file's [link].
    let dir = std::env::temp_dir().join(format!("coopnav-zenoh-link-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path: &Path = &dir.join("auv-link.toml");
    let toml = format!(
        "{}\n[link]\ncorrupt = 0.2\nlate = 0.2\nmode = \"tolerant\"\n\
         bursts = {{ good_to_bad = 0.3, bad_to_good = 0.5, loss_good = 0.0, loss_bad = 0.8 }}\n",
        scenarios::config::AUV_TOML
    );
    std::fs::write(path, toml).unwrap();
    let opts = RunOptions {
        config: path.to_str().unwrap().to_string(),
        ..auv(10)
    };
    let run = launch("link", &opts, &[]);
    assert_same(&over_zenoh(&run.records), &in_process(&opts, Vec::new()));
    assert_same_run(&run.result, &scenarios_run(&opts), &[]);
    // A corrupted frame fails its tag.
    assert!(
        run.summary.events.rejected_authentication > 0,
        "nothing corrupted: {:?}",
        run.summary.events
    );
    assert_eq!(run.summary.containment_outside, 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_certificate_of_another_fleet_reaches_no_node() {
    // An intruder with a certificate of the fleet's own authority that
    // names vehicle 0 of fleet 2, this fleet's key and mission, publishing
    // fleet 2's frames on fleet 0's frame key and subscribed to everything:
    // its TLS links come up, the access control drops everything on them.
    let opts = auv(6);
    let run = launch("other-fleet", &opts, &["--intruder", "other-fleet:2"]);
    assert!(
        !run.stdout.contains("intruder: has received"),
        "the intruder received samples: {}",
        run.stdout
    );
    // The world, subscribed to every frame key, saw the fleet's own six.
    assert_eq!(run.summary.frames_published, 6);
    assert_eq!(run.summary.events.rejected_authentication, 0);
    assert_eq!(run.summary.events.rejected_other, 0);
    assert_same(&over_zenoh(&run.records), &in_process(&opts, Vec::new()));
    assert_same_run(&run.result, &scenarios_run(&opts), &[]);
    assert_eq!(run.summary.containment_outside, 0);
}

#[test]
fn a_member_with_a_wrong_key_is_rejected_frame_by_frame() {
    // An intruder holding vehicle 0's certificate (it passes TLS and the
    // access control) but another fleet key, publishing frames of this
    // fleet's configuration under its key on vehicle 0's frame key every
    // 50 ms: every node rejects every one of them (the tag), and nothing of
    // them counts: the run is the in-process one, bit for bit, but for the
    // count of rejected frames.
    let opts = auv(8);
    let run = launch("wrong-key", &opts, &["--intruder", "wrong-key"]);
    let s = &run.summary;
    assert!(s.events.rejected_authentication > 0, "{s:?}");
    for v in 0..4 {
        let rejected: u32 = run
            .records
            .iter()
            .flat_map(|r| r.vehicles.iter().filter(|x| x.vehicle == v))
            .map(|x| x.events.rejected_authentication)
            .sum();
        assert!(rejected > 0, "vehicle {v} saw no forged frame");
    }
    assert_eq!(s.synchronized_slots, 8);
    assert_same(&over_zenoh(&run.records), &in_process(&opts, Vec::new()));
    assert_same_run(&run.result, &scenarios_run(&opts), &["link", "counters"]);
    assert_eq!(s.containment_outside, 0);
}

#[test]
fn a_forged_end_does_not_stop_a_vehicle() {
    // An intruder with the world's certificate but no fleet key publishes
    // the unsealed end of the first slice (`c7 03 02`) and an end sealed
    // under a key of its own on vehicle 3's sense key every 50 ms. Vehicle
    // 3 drops them and runs to the end.
    let opts = auv(8);
    let run = launch("forged-end", &opts, &["--intruder", "forged-end"]);
    let s = &run.summary;
    assert!(s.lost.is_empty(), "{s:?}");
    assert!(
        run.records
            .iter()
            .all(|r| r.vehicles.iter().any(|v| v.vehicle == 3)),
        "vehicle 3 stopped reporting"
    );
    assert!(s.vehicle_control_rejected > 0, "{s:?}");
    assert_eq!(s.processes.len(), 5, "a vehicle did not say bye");
    assert_same(&over_zenoh(&run.records), &in_process(&opts, Vec::new()));
    assert_same_run(&run.result, &scenarios_run(&opts), &[]);
}

#[test]
fn a_vehicle_with_another_n_max_is_refused() {
    // Vehicle 3 is started with n_max 5 instead of 6: the world refuses it
    // (it is no member of the run), its process exits with an error, and
    // the others run as with a vehicle that never starts.
    let opts = RunOptions {
        loss_tolerant: true,
        ..auv(6)
    };
    let run = launch("refused", &opts, &["--vehicle-n-max", "3:5"]);
    assert_eq!(run.summary.refused, vec![3]);
    assert_eq!(run.summary.started, vec![0, 1, 2]);
    assert_eq!(run.summary.never_started, vec![3]);
    assert!(run.stdout.contains("vehicle 3 refused"), "{}", run.stdout);
    assert!(
        run.stdout
            .contains("launch: vehicle 3 exited with exit status: 6"),
        "{}",
        run.stdout
    );
    assert_eq!(run.summary.containment_outside, 0);
    let never = Restart {
        vehicle: 3,
        down_from: 1,
        up_at: None,
        own_radius: 1.0,
        area: ([0.0, 0.0], 100.0),
    };
    assert_same(&over_zenoh(&run.records), &in_process(&opts, vec![never]));
}

#[test]
fn a_vehicle_that_never_starts_leaves_the_others_sound() {
    let opts = RunOptions {
        loss_tolerant: true,
        ..auv(8)
    };
    let run = launch("never", &opts, &["--skip", "3", "--join-timeout", "4"]);
    assert_eq!(run.summary.never_started, vec![3]);
    assert_eq!(run.summary.containment_outside, 0);
    assert_eq!(run.summary.containment_checks, 2 * 3 * 9);
    let restart = Restart {
        vehicle: 3,
        down_from: 1,
        up_at: None,
        own_radius: 1.0,
        area: ([0.0, 0.0], 100.0),
    };
    assert_same(&over_zenoh(&run.records), &in_process(&opts, vec![restart]));
}

#[test]
fn realtime_run_keeps_the_slot_clock_and_stays_sound() {
    // Loss-tolerant: a node late for its deadline (a loaded machine) keeps
    // the sets sound; how many are late is reported, not asserted.
    let opts = RunOptions {
        loss_tolerant: true,
        ..auv(6)
    };
    let run = launch("realtime", &opts, &["--realtime"]);
    assert_eq!(run.records.len(), 6);
    // Six slots of 0.5 s: slot 6 starts 2.5 s after slot 1.
    assert!(
        run.summary.wall_s >= 2.45,
        "slots ran faster than the clock: {}",
        run.summary.wall_s
    );
    assert_eq!(run.summary.containment_outside, 0);
    let late: usize = run.records.iter().map(|r| r.late.len()).sum();
    assert_eq!(late as u64, run.summary.late_reports);
}

#[test]
fn a_vehicle_killed_and_restarted_rejoins_soundly_and_resynchronizes() {
    // Vehicle 2 is killed with SIGKILL before slot 4 and restarted (a new
    // process, `Node::join`) at slot 7; loss-tolerant mode.
    let opts = RunOptions {
        loss_tolerant: true,
        ..auv(12)
    };
    let run = launch("restart", &opts, &["--restart", "2:4:7"]);
    assert_eq!(run.summary.rejoined, vec![2]);
    assert_eq!(run.summary.containment_outside, 0);
    let reporting: Vec<Vec<usize>> = run
        .records
        .iter()
        .map(|r| r.vehicles.iter().map(|v| v.vehicle).collect())
        .collect();
    assert_eq!(reporting[3], vec![0, 1, 3], "vehicle 2 reported while down");
    assert_eq!(reporting[6], vec![0, 1, 2, 3], "vehicle 2 did not rejoin");
    assert!(
        run.records.last().unwrap().synchronized,
        "no resynchronization"
    );
    let restart = Restart {
        vehicle: 2,
        down_from: 4,
        up_at: Some(7),
        own_radius: 1.0,
        area: ([0.0, 0.0], 100.0),
    };
    assert_same(&over_zenoh(&run.records), &in_process(&opts, vec![restart]));
}

/// A paper experiment with its file's settings (`n_max`, seed, observers),
/// over its first `steps` slots or all of them, every set of every fleet
/// checked every slot, against both in-process runs in this same build:
/// `SimFleet` node by node and slot by slot, `scenarios run` record by
/// record, and the summary's final areas bit for bit (the last slot is the
/// set figure's: `scenarios run` moves it there when `--steps` cuts the run
/// short, and refines its areas).
fn paper_experiment_matches_scenarios_run(config: &str, steps: Option<u64>) -> Launched {
    let opts = RunOptions {
        config: config.into(),
        steps,
        ..RunOptions::default()
    };
    let run = launch(config, &opts, &["--quiet"]);
    assert_same(&over_zenoh(&run.records), &in_process(&opts, Vec::new()));
    let scenarios = scenarios_run(&opts);
    assert_same_run(&run.result, &scenarios, &[]);
    let slots = opts.resolve().unwrap().steps();
    assert_eq!(run.records.len() as u64, slots, "{config}");
    assert_eq!(run.summary.synchronized_slots, slots, "{config}");
    assert_eq!(run.summary.containment_outside, 0, "{config}");
    assert!(run.summary.containment_checks > 0, "{config}");
    let last = scenarios["variants"][0]["areas"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .clone();
    assert_eq!(run.summary.final_areas.len(), opts_vehicles(&opts));
    for (i, [inner, outer]) in &run.summary.final_areas {
        let want = |f: &str| last[*i][f].as_f64().unwrap().to_bits();
        assert_eq!(
            (inner.to_bits(), outer.to_bits()),
            (want("inner"), want("outer")),
            "{config}: final area of vehicle {i}"
        );
    }
    run
}

/// The drone experiment end to end, as `scenarios run` runs it (20 slots,
/// `n_max` 20, so the nodes reduce; CCG drives, CZ and the non-cooperative
/// observer are shadow fleets).
#[test]
fn the_full_drone_experiment_matches_scenarios_run() {
    let run = paper_experiment_matches_scenarios_run("drone", None);
    assert_eq!(run.records.len(), 20);
    assert_eq!(observers(&run.result), ["ccg", "cz", "noncoop"]);
    assert!(run.stdout.contains("Cooperative gain"), "{}", run.stdout);
}

/// The AUV experiment (Medusa vehicles, `n_max` 100, CZ shadow) over its
/// first 10 slots. All 40 take about 75 s in the test profile, most of it
/// the world checking sets of up to 888 generators, and they add no code
/// path the 10 do not run (no reduction before slot 40); the full run is in
/// the README, by hand.
#[test]
fn the_auv_experiment_matches_scenarios_run_over_its_first_slots() {
    let run = paper_experiment_matches_scenarios_run("auv", Some(10));
    assert_eq!(observers(&run.result), ["ccg", "cz"]);
}

/// The number of vehicles of `opts`' experiment.
fn opts_vehicles(opts: &RunOptions) -> usize {
    opts.resolve().unwrap().fleet.n_vehicles
}
