//! The frame at the node's boundary: what is accepted, what is rejected, and
//! that nothing of a rejected frame is applied.
#![allow(clippy::unwrap_used, unreachable_pub)]

use coopnav::auth::{Credentials, FrameAuth};
use coopnav::frame::{self, RejectReason};
use coopnav::{FleetConfig, Node, NodeEvent, SlotInput, Variant};
use coopnav_sim::{SimFleet, SimSetup};
use proptest::prelude::*;

/// The credentials every node of these tests holds.
fn creds() -> Credentials {
    Credentials::for_simulation(0)
}

fn auth(config: &FleetConfig) -> FrameAuth {
    FrameAuth::new(&creds(), config)
}

/// A node of vehicle 1 at slot 0 and the frame vehicle 0 broadcasts in slot 1.
fn frame_of_slot_one(config: &FleetConfig) -> (Node, Vec<u8>) {
    let mut sender = Node::new(0, config.clone(), &creds()).unwrap();
    let out = sender
        .step(SlotInput {
            k: 1,
            ..SlotInput::default()
        })
        .unwrap();
    (
        Node::new(1, config.clone(), &creds()).unwrap(),
        out.broadcast.unwrap(),
    )
}

fn rejections(out: &coopnav::SlotOutput) -> Vec<RejectReason> {
    out.events
        .iter()
        .filter_map(|e| match e {
            NodeEvent::FrameRejected { reason, .. } => Some(reason.clone()),
            _ => None,
        })
        .collect()
}

fn step_with(node: &Node, k: u64, bytes: Vec<u8>) -> (Node, coopnav::SlotOutput) {
    let mut node = node.clone();
    let out = node
        .step(SlotInput {
            k,
            received: vec![bytes],
            ..SlotInput::default()
        })
        .unwrap();
    (node, out)
}

#[test]
fn both_modes_round_trip_and_report_their_size() {
    for config in [
        FleetConfig::auv_paper(Variant::Ccg),
        FleetConfig::auv_paper(Variant::Ccg).loss_tolerant(),
    ] {
        let (receiver, bytes) = frame_of_slot_one(&config);
        // The input history is still short in slot 1: at most the full size.
        assert!(bytes.len() <= coopnav::broadcast_bytes(&config));
        let decoded = frame::decode(&auth(&config), &config, 1, &bytes).unwrap();
        assert_eq!(decoded.sender, 0);
        assert_eq!(decoded.k, 1);
        let (_, out) = step_with(&receiver, 1, bytes);
        assert!(rejections(&out).is_empty());
        assert!(
            !out.events
                .iter()
                .any(|e| matches!(e, NodeEvent::MessageMissing { .. }))
        );
    }
}

#[test]
fn frames_of_another_fleet_configuration_slot_or_sender_are_rejected_and_not_applied() {
    let config = FleetConfig::auv_paper(Variant::Ccg).loss_tolerant();
    let (receiver, bytes) = frame_of_slot_one(&config);
    let (lonely, _) = step_with(&receiver, 1, Vec::new());
    let unchanged =
        |node: &Node| node.fleet_set() == lonely.fleet_set() && node.x_hat() == lonely.x_hat();

    // Another fleet (same configuration, other fleet id).
    let other_fleet = FleetConfig {
        fleet_id: 7,
        ..config.clone()
    };
    let (_, foreign) = frame_of_slot_one(&other_fleet);
    let (node, out) = step_with(&receiver, 1, foreign);
    assert!(matches!(
        rejections(&out)[..],
        [RejectReason::Authentication]
    ));
    assert!(unchanged(&node));

    // Another configuration (n_max differs).
    let other_config = FleetConfig {
        n_max: 50,
        ..config.clone()
    };
    let (_, foreign) = frame_of_slot_one(&other_config);
    let (node, out) = step_with(&receiver, 1, foreign);
    assert!(matches!(
        rejections(&out)[..],
        [RejectReason::Authentication]
    ));
    assert!(unchanged(&node));

    // The paper's mode.
    let (_, paper) = frame_of_slot_one(&FleetConfig::auv_paper(Variant::Ccg));
    assert!(matches!(
        frame::decode(&auth(&config), &config, 1, &paper),
        Err(RejectReason::Authentication)
    ));

    // Stale and future slots: slot 1's frame offered in slot 2, and a slot-2
    // frame offered in slot 1.
    let third = Node::new(2, config.clone(), &creds()).unwrap();
    let (at_one, _) = step_with(&third, 1, bytes.clone());
    let (_, out) = step_with(&at_one, 2, bytes.clone());
    assert!(matches!(
        rejections(&out)[..],
        [RejectReason::Stale { got: 1, now: 2 }]
    ));
    assert!(
        out.events
            .iter()
            .any(|e| matches!(e, NodeEvent::MessageMissing { k: 2, from: 1 }))
    );
    assert!(matches!(
        frame::decode(&auth(&config), &config, 0, &bytes),
        Err(RejectReason::Future { .. })
    ));

    // Wrong sender: vehicle 2's node broadcasting out of turn in slot 1.
    let polygon = ccg_reduce::message::encode(
        &frame::decode(&auth(&config), &config, 1, &bytes)
            .unwrap()
            .polygon,
        config.precision,
    );
    let sync = frame::decode(&auth(&config), &config, 1, &bytes)
        .unwrap()
        .sync;
    let spoofed = frame::encode(&auth(&config), &config, 2, 1, &polygon, &sync);
    let (node, out) = step_with(&receiver, 1, spoofed);
    assert!(matches!(
        rejections(&out)[..],
        [RejectReason::WrongSender {
            expected: 0,
            got: 2
        }]
    ));
    assert!(unchanged(&node));

    // Truncated and bit-flipped.
    for bad in [
        bytes[..bytes.len() - 1].to_vec(),
        bytes[..10].to_vec(),
        Vec::new(),
    ] {
        let (node, out) = step_with(&receiver, 1, bad);
        assert_eq!(rejections(&out).len(), 1);
        assert!(unchanged(&node));
    }
    let mut flipped = bytes.clone();
    flipped[30] ^= 0x10;
    let (node, out) = step_with(&receiver, 1, flipped);
    assert!(matches!(
        rejections(&out)[..],
        [RejectReason::Authentication]
    ));
    assert!(unchanged(&node));

    // A duplicate: the first copy is applied, the second rejected.
    let mut node = receiver.clone();
    let out = node
        .step(SlotInput {
            k: 1,
            received: vec![bytes.clone(), bytes.clone()],
            ..SlotInput::default()
        })
        .unwrap();
    assert_eq!(rejections(&out).len(), 1);
}

#[test]
fn paper_mode_reports_a_broken_assumption_within_one_round() {
    // One loss at vehicle 2 in slot 1: it knows at once, and the others see a
    // digest that differs from theirs when it broadcasts (slot 3).
    let setup = SimSetup::auv_paper(Variant::Ccg, 4);
    let mut fleet = SimFleet::new(setup).unwrap();
    fleet.set_link(coopnav_sim::Link::lossy(1.0));
    let report = fleet.step().unwrap();
    fleet.set_link(coopnav_sim::Link::default());
    let desync_at = |report: &coopnav_sim::SlotReport, node: usize| {
        report.observer(0).any(|r| {
            r.vehicle == node
                && r.output
                    .events
                    .iter()
                    .any(|e| matches!(e, NodeEvent::Desynchronized { .. }))
        })
    };
    for i in 1..4 {
        assert!(
            desync_at(&report, i),
            "node {i} missed slot 1 and must say so"
        );
    }
    // Vehicle 0 received nothing to miss (it broadcast); vehicle 1's frame in
    // slot 2 carries a digest of a state that differs from vehicle 0's.
    let report = fleet.step().unwrap();
    assert!(
        desync_at(&report, 0),
        "the digest mismatch is detected within one round"
    );
    assert!(fleet.live_nodes(0).all(|(_, n)| !n.in_sync()));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Whatever the bytes, decoding never panics, and a frame altered in any
    /// byte is never accepted.
    #[test]
    fn corrupted_frames_are_never_accepted(at in 0usize..400, mask in 1u8..=255, cut in 0usize..400, tolerant in any::<bool>()) {
        let config = if tolerant {
            FleetConfig::auv_paper(Variant::Ccg).loss_tolerant()
        } else {
            FleetConfig::auv_paper(Variant::Ccg)
        };
        let (_, bytes) = frame_of_slot_one(&config);
        let mut flipped = bytes.clone();
        let i = at % flipped.len();
        flipped[i] ^= mask;
        prop_assert!(frame::decode(&auth(&config), &config, 1, &flipped).is_err());
        let cut = cut % bytes.len();
        prop_assert!(frame::decode(&auth(&config), &config, 1, &bytes[..cut]).is_err());
        let mut longer = bytes.clone();
        longer.push(mask);
        prop_assert!(frame::decode(&auth(&config), &config, 1, &longer).is_err());
    }
}

#[test]
fn a_frame_reports_only_inputs_an_f32_carries_exactly() {
    // A joiner whose vehicle applied an input that is not an f32: its frame
    // must not report that input (receivers would take it as exact).
    let config = FleetConfig::auv_paper(Variant::Ccg).loss_tolerant();
    let prior = coopnav::JoinPrior {
        k: 0,
        boxes: vec![([0.0, 0.0], 20.0); 4],
        own_input: [0.1, 0.2],
    };
    let mut node = Node::join(0, config.clone(), &creds(), &prior).unwrap();
    let out = node
        .step(SlotInput {
            k: 1,
            ..SlotInput::default()
        })
        .unwrap();
    let frame = frame::decode(&auth(&config), &config, 1, &out.broadcast.unwrap()).unwrap();
    let frame::SyncData::State { history, .. } = frame.sync else {
        panic!("a loss-tolerant frame");
    };
    assert!(history.is_empty(), "{history:?}");
}
