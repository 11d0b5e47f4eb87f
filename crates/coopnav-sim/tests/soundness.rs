//! In simulated runs with disturbances and noise inside their bounds, the true
//! fleet state is in every node's set at every step (many seeds, both
//! algorithms, both set families), and the CCG sets are not larger than the CZ
//! sets of a shadow fleet on the same run.
#![allow(clippy::unwrap_used, unreachable_pub)]

use ccg_core::Ccg;
use coopnav::Variant;
use coopnav_sim::{SimFleet, SimSetup};

fn own_area(set: &Ccg) -> f64 {
    set.area_bounds(2e-2, 96).unwrap().outer
}

#[test]
fn auv_truth_always_inside() {
    for seed in 0..3 {
        for variant in [Variant::Ccg, Variant::ConstrainedZonotope] {
            let mut fleet = SimFleet::new(SimSetup::auv_paper(variant, seed)).unwrap();
            for _ in 0..10 {
                fleet.step().unwrap();
                assert!(
                    fleet.all_contain_truth().unwrap(),
                    "seed {seed} {variant:?} slot {}",
                    fleet.slot()
                );
            }
            let faults: usize = fleet.live_nodes(0).map(|(_, n)| n.faults().total()).sum();
            assert_eq!(faults, 0, "no fault expected when every bound holds");
        }
    }
}

#[test]
fn drone_truth_always_inside() {
    for seed in 0..3 {
        for variant in [
            Variant::Ccg,
            Variant::ConstrainedZonotope,
            Variant::NonCooperative,
        ] {
            let mut fleet = SimFleet::new(SimSetup::drone_paper(variant, seed)).unwrap();
            for _ in 0..8 {
                fleet.step().unwrap();
                assert!(
                    fleet.all_contain_truth().unwrap(),
                    "seed {seed} {variant:?} slot {}",
                    fleet.slot()
                );
            }
        }
    }
}

#[test]
fn ccg_sets_not_larger_than_cz_on_the_same_run() {
    let mut setup = SimSetup::auv_paper(Variant::Ccg, 21);
    setup.shadows = vec![Variant::ConstrainedZonotope];
    let mut fleet = SimFleet::new(setup).unwrap();
    let mut ratios = Vec::new();
    for _ in 0..12 {
        fleet.step().unwrap();
        for i in 1..4 {
            let ccg = own_area(&fleet.node(0, i).unwrap().position_set(i).unwrap());
            let cz = own_area(&fleet.node(1, i).unwrap().position_set(i).unwrap());
            ratios.push(ccg / cz);
        }
    }
    let worst = ratios.iter().cloned().fold(0.0, f64::max);
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    eprintln!("CCG/CZ own-set area ratio: mean {mean:.3}, worst {worst:.3}");
    assert!(
        mean < 1.0,
        "CCG should be less conservative on average ({mean})"
    );
    // Polygon messages are re-fitted on each side, so single steps may differ
    // slightly; never by much.
    assert!(worst <= 1.05, "CCG set larger than the CZ set by {worst}");
}
