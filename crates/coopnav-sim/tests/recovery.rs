//! Recovery after a broken assumption: data that breaks its bounds for a
//! while makes the sets lose the truth; with a recovery policy the node
//! re-acquires the vehicles it keeps failing on and is back to full
//! containment once the data respects its bounds again.
#![allow(clippy::unwrap_used, unreachable_pub)]

use coopnav::{NodeEvent, Recovery, Variant};
use coopnav_sim::{SimFleet, SimSetup};

/// Drones with a true disturbance of 0.3 against an assumed 0.1 in slots
/// 1–8, then within the bound. Returns the slots (after the bad stretch) with
/// any containment failure, and the re-acquisitions.
fn run(recovery: Option<Recovery>, seed: u64) -> (Vec<u64>, usize) {
    let mut setup = SimSetup::drone_paper(Variant::Ccg, seed);
    setup.config.recovery = recovery;
    setup.disturbance = 0.3;
    let mut fleet = SimFleet::new(setup).unwrap();
    let mut failing = Vec::new();
    let mut reacquired = 0;
    for k in 1..=24u64 {
        if k == 9 {
            for v in fleet.vehicles_mut() {
                v.set_w_max(0.1).unwrap();
            }
        }
        let report = fleet.step().unwrap();
        reacquired += report
            .observer(0)
            .flat_map(|r| &r.output.events)
            .filter(|e| matches!(e, NodeEvent::Reacquired { .. }))
            .count();
        if k > 8 && !fleet.all_contain_truth().unwrap() {
            failing.push(k);
        }
    }
    (failing, reacquired)
}

#[test]
fn nodes_recover_full_containment_once_the_data_respects_its_bounds() {
    let policy = Recovery {
        after_faults: 2,
        area: ([0.0, 0.0], 30.0),
        whole_fleet: true,
    };
    // Seed 3 (measured): without a policy the truth is lost from slot 9 to
    // slot 20; with it, only in slot 9, the first slot after the bad stretch.
    let (failing, reacquired) = run(Some(policy), 3);
    assert!(reacquired > 0);
    assert!(
        failing.iter().all(|&k| k <= 10),
        "failures at {failing:?} ({reacquired} re-acquisitions)"
    );
    let (without, _) = run(None, 3);
    assert!(
        without.iter().any(|&k| k >= 15),
        "without recovery: {without:?}"
    );
}
