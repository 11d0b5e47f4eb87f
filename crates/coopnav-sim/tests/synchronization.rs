//! After any run, every node holds the same `x̂` and computes the same inputs,
//! bit for bit.
#![allow(clippy::unwrap_used, unreachable_pub)]

use coopnav::Variant;
use coopnav_sim::{SimFleet, SimSetup};

fn assert_synchronized(fleet: &SimFleet, label: &str) {
    let nodes: Vec<_> = fleet.live_nodes(0).map(|(_, node)| node).collect();
    assert_eq!(nodes.len(), fleet.setup().config.n_vehicles);
    let first = &nodes[0];
    for node in &nodes[1..] {
        for (a, b) in first.x_hat().iter().zip(node.x_hat()) {
            assert_eq!(a[0].to_bits(), b[0].to_bits(), "{label}: x̂ differs");
            assert_eq!(a[1].to_bits(), b[1].to_bits(), "{label}: x̂ differs");
        }
        for (a, b) in first.inputs().iter().zip(node.inputs()) {
            assert_eq!(a[0].to_bits(), b[0].to_bits(), "{label}: inputs differ");
            assert_eq!(a[1].to_bits(), b[1].to_bits(), "{label}: inputs differ");
        }
    }
}

#[test]
fn auv_nodes_stay_synchronized() {
    for variant in [Variant::Ccg, Variant::ConstrainedZonotope] {
        let mut fleet = SimFleet::new(SimSetup::auv_paper(variant, 11)).unwrap();
        for _ in 0..10 {
            fleet.step().unwrap();
            assert_synchronized(&fleet, variant.label());
        }
    }
}

#[test]
fn drone_nodes_stay_synchronized() {
    let mut fleet = SimFleet::new(SimSetup::drone_paper(Variant::Ccg, 5)).unwrap();
    for _ in 0..8 {
        fleet.step().unwrap();
        assert_synchronized(&fleet, "drone");
    }
}

#[test]
fn f32_messages_keep_synchronization() {
    let mut setup = SimSetup::auv_paper(Variant::Ccg, 3);
    setup.config.precision = ccg_reduce::message::Precision::F32;
    let mut fleet = SimFleet::new(setup).unwrap();
    for _ in 0..6 {
        fleet.step().unwrap();
        assert_synchronized(&fleet, "f32");
    }
    assert!(fleet.all_contain_truth().unwrap());
}
