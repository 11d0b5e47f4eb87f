//! The coupling window (`coopnav::Reduction::window`): every node's set
//! still holds the truth in every slot (paper and loss-tolerant modes, with
//! frame loss), the coupled part stays within the window's budget whatever
//! the fleet size, and a window that covers the fleet is the paper's
//! observer bit for bit.
#![allow(clippy::unwrap_used, unreachable_pub)]

use ccg_reduce::coupling::{coupled_points, joint_generators};
use coopnav::{NodeEvent, Variant};
use coopnav_sim::{Link, SimFleet, SimSetup};

/// A circle fleet of `n` at the real-time settings with window `k`.
fn windowed(n: usize, variant: Variant, seed: u64, k: usize) -> SimSetup {
    let mut setup = SimSetup::circle(n, variant, seed);
    setup.config = setup.config.clone().real_time().with_working_order(6);
    setup.config.reduction.window = Some(k);
    setup
}

/// Runs `slots` slots, checking the truth in every node after each, and
/// returns the number of reductions and the largest coupled part seen.
fn run_checked(fleet: &mut SimFleet, slots: usize) -> (usize, usize, usize) {
    let (mut reductions, mut joint, mut coupled) = (0, 0, 0);
    for _ in 0..slots {
        let report = fleet.step().unwrap();
        assert!(
            fleet.all_contain_truth().unwrap(),
            "truth lost in slot {}",
            fleet.slot()
        );
        reductions += report
            .nodes
            .iter()
            .flat_map(|r| &r.output.events)
            .filter(|e| matches!(e, NodeEvent::Reduced { .. }))
            .count();
        for (_, node) in fleet.live_nodes(0) {
            let set = node.fleet_set();
            joint = joint.max(joint_generators(set));
            coupled = coupled.max(coupled_points(set).unwrap().len());
        }
    }
    (reductions, joint, coupled)
}

#[test]
fn windowed_nodes_keep_the_truth() {
    for (seed, variant) in [
        (0, Variant::Ccg),
        (1, Variant::ConstrainedZonotope),
        (2, Variant::Ccg),
    ] {
        let mut fleet = SimFleet::new(windowed(7, variant, seed, 2)).unwrap();
        let (reductions, _, coupled) = run_checked(&mut fleet, 24);
        assert!(reductions > 0, "seed {seed}: no reduction to test");
        assert!(
            coupled < 7,
            "seed {seed}: the window never decoupled anyone"
        );
    }
}

#[test]
fn windowed_nodes_keep_the_truth_on_a_lossy_link() {
    let mut setup = windowed(6, Variant::Ccg, 5, 2).loss_tolerant();
    setup.link = Link::lossy(0.25);
    let mut fleet = SimFleet::new(setup).unwrap();
    let (reductions, _, _) = run_checked(&mut fleet, 24);
    assert!(reductions > 0);
}

/// The coupled part is bounded by the window, not by the fleet: after every
/// slot it is below the trigger `2 · order · 2 (K + 1)` = 72 generators at
/// N = 6 and N = 12 alike, while the full observer at N = 12 carries more.
#[test]
fn the_coupled_part_does_not_grow_with_the_fleet() {
    for n in [6, 12] {
        let mut fleet = SimFleet::new(windowed(n, Variant::Ccg, 3, 2)).unwrap();
        let (_, joint, coupled) = run_checked(&mut fleet, 18);
        assert!(joint < 72, "N = {n}: {joint} coupled generators");
        assert!(coupled <= 3 + 4, "N = {n}: {coupled} coupled vehicles");
    }
    let mut full = windowed(12, Variant::Ccg, 3, 2);
    full.config.reduction.window = None;
    let (_, joint, coupled) = run_checked(&mut SimFleet::new(full).unwrap(), 18);
    assert!(joint > 72 && coupled == 12, "{joint}, {coupled}");
}

/// Every node's fleet set after `slots` slots of `setup`.
fn fleet_sets_after(setup: SimSetup, slots: usize) -> Vec<ccg_core::Ccg> {
    let mut fleet = SimFleet::new(setup).unwrap();
    for _ in 0..slots {
        fleet.step().unwrap();
    }
    fleet
        .live_nodes(0)
        .map(|(_, n)| n.fleet_set().clone())
        .collect()
}

/// A window of N − 1 or more couples the whole fleet: the paper's observer.
#[test]
fn a_window_over_the_whole_fleet_is_the_full_observer() {
    let run = |window: Option<usize>| {
        let mut setup = SimSetup::auv_paper(Variant::Ccg, 4);
        setup.config = setup.config.clone().real_time();
        setup.config.reduction.window = window;
        fleet_sets_after(setup, 12)
    };
    assert_eq!(run(None), run(Some(3)));
}

/// The reduction's threads change no set (they are not fingerprinted): the
/// window's decoupling and reduction on two threads give the one-thread
/// fleet bit for bit.
#[test]
fn threads_change_no_windowed_set() {
    let run = |threads: usize| {
        let mut setup = windowed(7, Variant::Ccg, 8, 2);
        setup.config.reduction.threads = threads;
        fleet_sets_after(setup, 20)
    };
    assert_eq!(run(1), run(2));
}
