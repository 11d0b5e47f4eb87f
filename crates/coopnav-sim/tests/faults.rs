//! Injected faults are detected and neither crash the node nor unsoundly
//! shrink the set in other steps.
#![allow(clippy::unwrap_used, unreachable_pub)]

use coopnav::{FleetConfig, Node, NodeError, SlotInput, Variant};
use coopnav_sim::{SimFleet, SimSetup};

#[test]
fn a_measurement_outside_its_bound_is_skipped_and_counted() {
    let mut setup = SimSetup::auv_paper(Variant::Ccg, 9);
    setup.faults.bad_range_at = vec![6];
    let mut fleet = SimFleet::new(setup).unwrap();
    for _ in 0..9 {
        fleet.step().unwrap();
        assert!(fleet.all_contain_truth().unwrap(), "slot {}", fleet.slot());
    }
    let faults: usize = fleet
        .live_nodes(0)
        .map(|(_, n)| n.faults().range_bearing)
        .sum();
    assert!(faults >= 1, "the broken measurement must be detected");
}

#[test]
fn a_corrupt_message_is_rejected_at_the_boundary() {
    let mut setup = SimSetup::auv_paper(Variant::Ccg, 2);
    setup.faults.corrupt_message_at = vec![3];
    let mut fleet = SimFleet::new(setup).unwrap();
    for _ in 0..6 {
        fleet.step().unwrap();
        assert!(fleet.all_contain_truth().unwrap());
    }
    assert_eq!(fleet.counters().rejected_messages, 3);
    assert!(ccg_reduce::message::decode(&[1, 2, 3]).is_err());
}

#[test]
fn contract_violations_are_errors_and_leave_the_node_unchanged() {
    let config: FleetConfig = SimSetup::auv_paper(Variant::Ccg, 0).config;
    let mut node = Node::new(
        1,
        config.clone(),
        &coopnav::auth::Credentials::for_simulation(0),
    )
    .unwrap();
    let before = node.fleet_set().clone();
    let err = node
        .step(SlotInput {
            k: 2,
            ..SlotInput::default()
        })
        .unwrap_err();
    assert!(matches!(
        err,
        NodeError::SlotOutOfOrder {
            expected: 1,
            got: 2
        }
    ));
    assert_eq!(node.fleet_set(), &before);
    let bad = SlotInput {
        k: 1,
        measurements: vec![coopnav::Measurement::RelativePosition {
            other: 9,
            y: [0.0, 0.0],
        }],
        ..SlotInput::default()
    };
    assert!(matches!(node.step(bad), Err(NodeError::Input(_))));
    assert_eq!(node.slot(), 0);
    let mut broken = config;
    broken.offsets.pop();
    assert!(matches!(
        Node::new(0, broken, &coopnav::auth::Credentials::for_simulation(0)),
        Err(NodeError::Config {
            field: "offsets",
            ..
        })
    ));
}
