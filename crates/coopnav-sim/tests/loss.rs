//! The invariant of the loss-tolerant mode: at every slot, every running
//! node's set contains the true fleet state, whatever frames reached whichever
//! node, and every real desynchronization is reported. Once frames arrive
//! again the nodes return to bit-identical controller states.
#![allow(clippy::unwrap_used, unreachable_pub)]

use coopnav::{NodeEvent, Variant};
use coopnav_sim::{GilbertElliott, Link, Loss, NoiseMode, Restart, SimFleet, SimSetup};
use proptest::prelude::*;

fn run_checked(mut fleet: SimFleet, steps: u64, label: &str) -> SimFleet {
    for _ in 0..steps {
        fleet.step().unwrap();
        assert!(
            fleet.all_contain_truth().unwrap(),
            "{label}: truth outside a set at slot {}",
            fleet.slot()
        );
    }
    assert_eq!(
        fleet.counters().unreported_desync,
        0,
        "{label}: a desynchronization went unreported"
    );
    fleet
}

fn setup(drone: bool, variant: Variant, seed: u64) -> SimSetup {
    let s = if drone {
        SimSetup::drone_paper(variant, seed)
    } else {
        SimSetup::auv_paper(variant, seed)
    };
    s.loss_tolerant()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10, ..ProptestConfig::default() })]

    #[test]
    fn sound_under_random_and_bursty_loss(
        seed in 0u64..10_000,
        p in 0.0f64..0.9,
        drone in any::<bool>(),
        cz in any::<bool>(),
        bursty in any::<bool>(),
        extremes in any::<bool>(),
    ) {
        let variant = if cz { Variant::ConstrainedZonotope } else { Variant::Ccg };
        let mut s = setup(drone, variant, seed);
        s.link.loss = if bursty {
            Loss::Bursts(GilbertElliott { good_to_bad: 0.2, bad_to_good: 0.3, loss_good: p / 4.0, loss_bad: 0.9 })
        } else {
            Loss::Independent(p)
        };
        if extremes {
            s.noise_mode = NoiseMode::Extremes;
        }
        run_checked(SimFleet::new(s).unwrap(), 12, &format!("seed {seed} p {p:.2}"));
    }
}

#[test]
fn a_node_that_receives_nothing_at_all_stays_sound() {
    for drone in [false, true] {
        let mut s = setup(drone, Variant::Ccg, 3);
        s.link = Link::lossy(1.0);
        let fleet = run_checked(SimFleet::new(s).unwrap(), 16, "total loss");
        assert!(fleet.counters().delivered_messages == 0);
    }
}

#[test]
fn corrupted_and_late_frames_are_rejected_and_the_sets_stay_sound() {
    let mut s = setup(false, Variant::Ccg, 21);
    s.link = Link {
        loss: Loss::Independent(0.1),
        corrupt: 0.3,
        late: 0.2,
    };
    let fleet = run_checked(SimFleet::new(s).unwrap(), 16, "corrupt and late");
    assert!(fleet.counters().rejected_messages > 5);
}

#[test]
fn nodes_resynchronize_and_the_widening_stops_once_frames_arrive_again() {
    for drone in [false, true] {
        let s = setup(drone, Variant::Ccg, 8);
        let n = s.config.n_vehicles as u64;
        let mut fleet = SimFleet::new(s).unwrap();
        fleet.set_link(Link::lossy(0.6));
        let mut fleet = run_checked(fleet, 10, "lossy phase");
        fleet.set_link(Link::default());
        let mut resync_events = 0;
        for _ in 0..(3 * n + 2) {
            let report = fleet.step().unwrap();
            assert!(fleet.all_contain_truth().unwrap());
            resync_events += report
                .observer(0)
                .flat_map(|r| &r.output.events)
                .filter(|e| matches!(e, NodeEvent::Resynchronized { .. }))
                .count();
            // The receivers of slot 11's frame adopt its sender's state; a
            // node whose own vehicle's adopted input was farther than the
            // rate limit from what it applied ramps to it (and says so), so
            // the whole fleet is synchronized one round later at the latest.
            if fleet.slot() >= 11 + n {
                assert!(
                    fleet.synchronized(),
                    "not synchronized at slot {}",
                    fleet.slot()
                );
                assert!(fleet.live_nodes(0).all(|(_, node)| node.in_sync()));
            }
        }
        // After a lossless stretch every input older than a round is
        // confirmed: the replay window is at most about one round long.
        for (_, node) in fleet.live_nodes(0) {
            let (checkpoint, logged) = node.replay_window().unwrap();
            assert!(
                logged as u64 <= n + 1,
                "window {logged} at checkpoint {checkpoint}"
            );
        }
        let _ = resync_events;
    }
}

#[test]
fn restarted_and_late_joining_nodes_are_sound_and_resynchronize() {
    let mut s = setup(false, Variant::Ccg, 5);
    s.restarts = vec![
        Restart {
            vehicle: 2,
            down_from: 5,
            up_at: Some(9),
            own_radius: 1.0,
            area: ([0.0, 0.0], 40.0),
        },
        Restart {
            vehicle: 3,
            down_from: 1,
            up_at: Some(6),
            own_radius: 2.0,
            area: ([0.0, 0.0], 40.0),
        },
    ];
    let fleet = run_checked(SimFleet::new(s).unwrap(), 20, "restart");
    assert!(fleet.synchronized());
    assert_eq!(fleet.live_nodes(0).count(), 4);
}

#[test]
fn a_vehicle_that_never_starts_leaves_the_others_sound() {
    let mut s = setup(false, Variant::Ccg, 6);
    s.restarts = vec![Restart {
        vehicle: 2,
        down_from: 1,
        up_at: None,
        own_radius: 1.0,
        area: ([0.0, 0.0], 40.0),
    }];
    let fleet = run_checked(SimFleet::new(s).unwrap(), 14, "absent vehicle");
    assert_eq!(fleet.live_nodes(0).count(), 3);
}

#[test]
fn without_loss_the_guarantee_costs_little_area() {
    // The loss-tolerant mode at p = 0 against the paper's mode, same seeds.
    let area = |tolerant: bool| -> f64 {
        let mut total = 0.0;
        for seed in 0..2 {
            let s = SimSetup::auv_paper(Variant::Ccg, seed);
            let s = if tolerant { s.loss_tolerant() } else { s };
            let mut fleet = SimFleet::new(s).unwrap();
            for _ in 0..14 {
                fleet.step().unwrap();
                if fleet.slot() >= 6 {
                    for (i, node) in fleet.live_nodes(0) {
                        total += node
                            .position_set(i)
                            .unwrap()
                            .area_bounds(0.03, 48)
                            .unwrap()
                            .outer;
                    }
                }
            }
        }
        total
    };
    let ratio = area(true) / area(false);
    assert!(
        ratio < 1.10,
        "loss-tolerant mode costs {:.1} % area at p = 0",
        100.0 * (ratio - 1.0)
    );
}
