//! Compact frames (version 3, `Precision::Compact`): their size against the
//! acoustic targets, round trips in both modes, the slot under the tag,
//! content checks, a fuzzed decoder, and fleets that stay sound and
//! synchronized on them.
#![allow(clippy::unwrap_used, unreachable_pub)]

use ccg_reduce::message::{self, Precision};
use ccg_reduce::planar::Polygon;
use coopnav::auth::{Credentials, FrameAuth};
use coopnav::frame::{self, ControlGrid, RejectReason, SyncData};
use coopnav::{FleetConfig, Node, NodeEvent, SlotInput, Variant};
use coopnav_sim::{Link, Restart, SimFleet, SimSetup};
use proptest::prelude::*;

fn creds() -> Credentials {
    Credentials::for_simulation(0)
}

fn auth(config: &FleetConfig) -> FrameAuth {
    FrameAuth::new(&creds(), config)
}

fn compact(config: FleetConfig) -> FleetConfig {
    FleetConfig {
        precision: Precision::Compact,
        ..config
    }
}

fn paper() -> FleetConfig {
    compact(FleetConfig::auv_paper(Variant::Ccg))
}

fn tolerant() -> FleetConfig {
    compact(FleetConfig::auv_paper(Variant::Ccg).loss_tolerant())
}

/// The frame vehicle 0 broadcasts in slot 1, and a node of vehicle 1.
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

fn square(center: [f64; 2], r: f64) -> Polygon {
    Polygon::new(
        center,
        vec![[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]],
        vec![r; 4],
    )
    .unwrap()
}

/// A loss-tolerant state as a compact sender holds it: rounded to the grid,
/// the sender's `x̂` the polygon's centre.
fn state(config: &FleetConfig, sender: usize, polygon: &Polygon, history: usize) -> SyncData {
    let grid = ControlGrid::of(config);
    let n = config.n_vehicles;
    let mut x_hat: Vec<[f64; 2]> = (0..n)
        .map(|j| [100.0 + 7.123_456 * j as f64, -50.0 - 3.3 * j as f64])
        .collect();
    x_hat[sender] = polygon.center();
    grid.round_positions(&mut x_hat, Some(polygon.center()));
    let mut inputs: Vec<[f64; 2]> = (0..n).map(|j| [0.31 - 0.1 * j as f64, 0.2]).collect();
    grid.round_inputs(&mut inputs);
    let mut hist: Vec<[f64; 2]> = (0..history).map(|t| [0.3 + 0.01 * t as f64, 0.2]).collect();
    grid.round_inputs(&mut hist);
    SyncData::State {
        authoritative: true,
        x_hat,
        inputs,
        history: hist,
    }
}

#[test]
fn compact_frames_meet_the_acoustic_targets() {
    // n_transmit = 4, the 8-byte tag included.
    assert_eq!(coopnav::broadcast_bytes(&paper()), 55);
    assert!(coopnav::broadcast_bytes(&paper()) <= 64);
    let t = tolerant();
    assert_eq!(t.n_vehicles, 4);
    assert!(matches!(
        t.sync,
        coopnav::SyncMode::LossTolerant { input_history: 7 }
    ));
    assert_eq!(coopnav::broadcast_bytes(&t), 116);
    assert!(coopnav::broadcast_bytes(&t) <= 128);
    // The frames sent are those sizes (the history is full from slot h on).
    let (_, bytes) = frame_of_slot_one(&paper());
    assert_eq!(bytes.len(), 55);
    let setup = SimSetup::auv_paper(Variant::Ccg, 3).loss_tolerant();
    let mut setup = setup;
    setup.config.precision = Precision::Compact;
    let mut fleet = SimFleet::new(setup).unwrap();
    let mut largest = 0;
    for _ in 0..12 {
        let report = fleet.step().unwrap();
        for out in report.observer(0).map(|r| &r.output) {
            if let Some(b) = &out.broadcast {
                largest = largest.max(b.len());
            }
        }
    }
    assert_eq!(largest, 116);
    // The drone experiment (N = 3, h = 5).
    let d = compact(FleetConfig::drone_paper(Variant::Ccg));
    assert_eq!(coopnav::broadcast_bytes(&d), 55);
    assert_eq!(coopnav::broadcast_bytes(&d.loss_tolerant()), 98);
}

#[test]
fn both_modes_round_trip_and_are_applied() {
    for config in [paper(), tolerant()] {
        let (receiver, bytes) = frame_of_slot_one(&config);
        assert_eq!(bytes[1], frame::COMPACT_FRAME_VERSION);
        let decoded = frame::decode(&auth(&config), &config, 1, &bytes).unwrap();
        assert_eq!((decoded.sender, decoded.k), (0, 1));
        let mut node = receiver.clone();
        let out = node
            .step(SlotInput {
                k: 1,
                received: vec![bytes],
                ..SlotInput::default()
            })
            .unwrap();
        assert!(rejections(&out).is_empty());
        assert!(
            !out.events
                .iter()
                .any(|e| matches!(e, NodeEvent::MessageMissing { .. }))
        );
        if let SyncData::State { x_hat, .. } = &decoded.sync {
            // The receiver adopted the sender's state bit for bit.
            assert_eq!(node.x_hat(), &x_hat[..]);
            assert_eq!(x_hat[0], decoded.polygon.center());
        }
    }
}

#[test]
fn hand_built_frames_round_trip_bit_for_bit_at_any_slot() {
    let config = tolerant();
    let a = auth(&config);
    let polygon = message::decode(&message::encode(
        &square([1234.567, -89.01], 3.0),
        Precision::Compact,
    ))
    .unwrap();
    let bytes = message::encode(&polygon, Precision::Compact);
    for k in [1u64, 4, 65_535, 65_536, 65_537, 1 << 33] {
        let sender = coopnav::broadcaster(k, config.n_vehicles);
        let sync = state(&config, sender, &polygon, 7);
        let f = frame::encode(&a, &config, sender, k, &bytes, &sync);
        assert_eq!(f.len(), frame::frame_bytes(&config, bytes.len()));
        let got = frame::decode(&a, &config, k, &f).unwrap();
        assert_eq!(got.k, k);
        assert_eq!(got.polygon, polygon);
        let meant = frame::Frame {
            sender,
            k,
            polygon: polygon.clone(),
            sync,
        };
        assert!(frame::check_own(&a, &config, &f, &meant).is_ok());
        // The slot is bound by the tag: the same bytes 2¹⁶ slots later fail
        // it, and so do nearby slots' frames offered now, once read as
        // stale or future.
        assert_eq!(
            frame::decode(&a, &config, k + 65_536, &f),
            Err(RejectReason::Authentication)
        );
        assert_eq!(
            frame::decode(&a, &config, k + 1, &f),
            Err(RejectReason::Stale { got: k, now: k + 1 })
        );
        assert_eq!(
            frame::decode(&a, &config, k - 1, &f),
            Err(RejectReason::Future { got: k, now: k - 1 })
        );
    }
}

#[test]
fn the_precision_is_part_of_the_configuration() {
    let f32_config = FleetConfig {
        precision: Precision::F32,
        ..tolerant()
    };
    assert_ne!(
        auth(&f32_config).config_fingerprint(),
        auth(&tolerant()).config_fingerprint()
    );
    let (_, bytes) = frame_of_slot_one(&tolerant());
    // A receiver of another precision reads another layout.
    assert!(matches!(
        frame::decode(&auth(&f32_config), &f32_config, 1, &bytes),
        Err(RejectReason::Header(_))
    ));
    let (_, wide) = frame_of_slot_one(&f32_config);
    assert!(frame::decode(&auth(&tolerant()), &tolerant(), 1, &wide).is_err());
}

#[test]
fn content_checks_still_apply() {
    let config = tolerant();
    let a = auth(&config);
    let polygon = message::decode(&message::encode(
        &square([0.0, 0.0], 1.0),
        Precision::Compact,
    ))
    .unwrap();
    let good = message::encode(&polygon, Precision::Compact);
    // Vehicle 0 broadcasts in slot 1.
    let sync = state(&config, 0, &polygon, 3);
    assert!(
        frame::decode(
            &a,
            &config,
            1,
            &frame::encode(&a, &config, 0, 1, &good, &sync)
        )
        .is_ok()
    );
    let out_of_bounds = |sync: &SyncData, poly: &[u8]| {
        matches!(
            frame::decode(
                &a,
                &config,
                1,
                &frame::encode(&a, &config, 0, 1, poly, sync)
            ),
            Err(RejectReason::OutOfBounds(_))
        )
    };
    // An f32 polygon does not even fit a compact frame.
    let wide = frame::encode(
        &a,
        &config,
        0,
        1,
        &message::encode(&polygon, Precision::F32),
        &sync,
    );
    assert!(matches!(
        frame::decode(&a, &config, 1, &wide),
        Err(RejectReason::Length(_))
    ));
    // An input beyond the speed limit, a history beyond the rate limit.
    let SyncData::State {
        x_hat,
        inputs,
        history,
        ..
    } = sync.clone()
    else {
        unreachable!()
    };
    let mut fast = inputs.clone();
    fast[2] = [0.9, 0.9];
    let fast = SyncData::State {
        authoritative: true,
        x_hat: x_hat.clone(),
        inputs: fast,
        history: history.clone(),
    };
    assert!(out_of_bounds(&fast, &good));
    let mut jumpy = history.clone();
    jumpy[1] = [jumpy[0][0] + 0.2, jumpy[0][1]];
    let jumpy = SyncData::State {
        authoritative: true,
        x_hat,
        inputs,
        history: jumpy,
    };
    assert!(out_of_bounds(&jumpy, &good));
    // A polygon far beyond the operating bounds.
    let far = message::encode(&square([2e9, 0.0], 1.0), Precision::Compact);
    assert!(out_of_bounds(&sync, &far));
}

#[test]
fn inputs_at_the_limits_are_carried_and_accepted() {
    // Inputs the limiter puts on the speed disc and rate-limited steps,
    // rounded to the grid, pass the content checks.
    let config = tolerant();
    let grid = ControlGrid::of(&config);
    let a = auth(&config);
    let polygon = message::decode(&message::encode(
        &square([5.0, 5.0], 1.0),
        Precision::Compact,
    ))
    .unwrap();
    let v = config.max_speed;
    let dv = config.max_speed_change;
    let mut sync = state(&config, 0, &polygon, 7);
    if let SyncData::State {
        inputs, history, ..
    } = &mut sync
    {
        let s = std::f64::consts::FRAC_1_SQRT_2 * v;
        inputs[0] = [grid.input(s), grid.input(s)];
        inputs[1] = [grid.input(v), 0.0];
        for (t, u) in history.iter_mut().enumerate() {
            *u = [grid.input(-0.9 + t as f64 * dv), 0.0];
        }
    }
    let f = frame::encode(
        &a,
        &config,
        0,
        1,
        &message::encode(&polygon, Precision::Compact),
        &sync,
    );
    assert!(frame::decode(&a, &config, 1, &f).is_ok());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// A frame altered in any byte, truncated or extended is never accepted,
    /// and decoding never panics.
    #[test]
    fn altered_frames_are_never_accepted(
        at in 0usize..200,
        mask in 1u8..=255,
        cut in 0usize..200,
        loss_tolerant in any::<bool>(),
    ) {
        let config = if loss_tolerant { tolerant() } else { paper() };
        let (_, bytes) = frame_of_slot_one(&config);
        let a = auth(&config);
        let mut flipped = bytes.clone();
        let i = at % flipped.len();
        flipped[i] ^= mask;
        prop_assert!(frame::decode(&a, &config, 1, &flipped).is_err());
        let cut = cut % bytes.len();
        prop_assert!(frame::decode(&a, &config, 1, &bytes[..cut]).is_err());
        let mut longer = bytes.clone();
        longer.push(mask);
        prop_assert!(frame::decode(&a, &config, 1, &longer).is_err());
    }

    /// Arbitrary content behind a valid header, tagged with the fleet key
    /// (what only an insider could send): decoding never panics, and what
    /// it accepts passes the content checks.
    #[test]
    fn tagged_garbage_never_panics(
        content in proptest::collection::vec(any::<u8>(), 0..130),
        slot in 0u64..200_000,
        loss_tolerant in any::<bool>(),
    ) {
        let config = if loss_tolerant { tolerant() } else { paper() };
        let a = auth(&config);
        let sender = coopnav::broadcaster(slot, config.n_vehicles);
        // The polygon part arbitrary too: `content` is written where the
        // message goes, with no sync data after it.
        let f = frame::encode(&a, &config, sender, slot, &content, &SyncData::Digest(0));
        if let Ok(got) = frame::decode(&a, &config, slot, &f) {
            prop_assert!(got.polygon.sides() <= config.broadcast_sides());
        }
        let _ = frame::decode(&a, &config, slot, &content);
    }
}

/// Runs `steps` slots, checking at each that every set contains the truth.
fn run_checked(mut fleet: SimFleet, steps: u64, label: &str) -> SimFleet {
    for _ in 0..steps {
        let report = fleet.step().unwrap();
        for out in report.observer(0).map(|r| &r.output) {
            assert!(
                !out.events
                    .iter()
                    .any(|e| matches!(e, NodeEvent::FrameWithheld { .. })),
                "{label}: a frame was withheld"
            );
        }
        assert!(
            fleet.all_contain_truth().unwrap(),
            "{label}: truth outside a set at slot {}",
            fleet.slot()
        );
    }
    assert_eq!(fleet.counters().unreported_desync, 0, "{label}");
    fleet
}

#[test]
fn compact_fleets_contain_the_truth_in_the_papers_mode() {
    for (drone, steps) in [(false, 24), (true, 12)] {
        let mut s = if drone {
            SimSetup::drone_paper(Variant::Ccg, 2)
        } else {
            SimSetup::auv_paper(Variant::Ccg, 2)
        };
        s.config.precision = Precision::Compact;
        let fleet = run_checked(SimFleet::new(s).unwrap(), steps, "paper mode");
        assert!(fleet.synchronized());
        assert!(fleet.live_nodes(0).all(|(_, n)| n.in_sync()));
    }
}

#[test]
fn compact_fleets_contain_the_truth_under_loss_and_restarts() {
    for (seed, p) in [(1u64, 0.0), (2, 0.3), (3, 0.6)] {
        let mut s = SimSetup::auv_paper(Variant::Ccg, seed).loss_tolerant();
        s.config.precision = Precision::Compact;
        s.link = Link::lossy(p);
        let fleet = run_checked(SimFleet::new(s).unwrap(), 16, &format!("p = {p}"));
        if p == 0.0 {
            assert!(
                fleet.synchronized(),
                "without loss the states are identical"
            );
        }
    }
    let mut s = SimSetup::drone_paper(Variant::Ccg, 4).loss_tolerant();
    s.config.precision = Precision::Compact;
    s.link = Link::lossy(0.3);
    s.restarts = vec![Restart {
        vehicle: 2,
        down_from: 3,
        up_at: Some(6),
        own_radius: 1.0,
        area: ([0.0, 0.0], 40.0),
    }];
    run_checked(SimFleet::new(s).unwrap(), 14, "drone restart");
    // Once frames arrive again the states become bit-identical.
    let mut s = SimSetup::auv_paper(Variant::Ccg, 9).loss_tolerant();
    s.config.precision = Precision::Compact;
    s.link = Link::lossy(0.5);
    let mut fleet = run_checked(SimFleet::new(s).unwrap(), 8, "lossy start");
    fleet.set_link(Link::default());
    let fleet = run_checked(fleet, 8, "perfect link after loss");
    assert!(fleet.synchronized());
}
