//! Frames as an attacker on the channel would send them: forged without the
//! fleet key, replayed from this or another mission, relabelled, oversized,
//! and (with the key, as a faulty or compromised sender) with content the
//! configuration rules out. None may change a receiver's state or set.
#![allow(clippy::unwrap_used, unreachable_pub)]

use ccg_reduce::message::{self, Precision};
use ccg_reduce::planar::Polygon;
use coopnav::auth::{Credentials, FleetKey, FrameAuth, MissionId};
use coopnav::frame::{self, RejectReason, SelfCheckError, SyncData};
use coopnav::{FleetConfig, Measurement, Node, NodeEvent, SlotInput, Variant, broadcaster};
use coopnav_sim::{Link, SimFleet, SimSetup};
use proptest::prelude::*;

fn creds(mission: u64) -> Credentials {
    Credentials {
        key: FleetKey::for_simulation(1),
        mission: MissionId::for_simulation(mission),
    }
}

/// A fleet of nodes stepped by hand: the slot's broadcaster first, then the
/// receivers with whatever `deliver` hands them besides the genuine frame.
struct HandFleet {
    nodes: Vec<Node>,
}

impl HandFleet {
    fn new(config: &FleetConfig, credentials: &Credentials) -> HandFleet {
        HandFleet {
            nodes: (0..config.n_vehicles)
                .map(|i| Node::new(i, config.clone(), credentials).unwrap())
                .collect(),
        }
    }

    /// Slot `k`: the genuine frame goes through `deliver(genuine)`, which
    /// returns what each receiver gets. Returns the genuine frame and every
    /// receiver's events.
    fn step(
        &mut self,
        k: u64,
        deliver: &mut dyn FnMut(&[u8]) -> Vec<Vec<u8>>,
    ) -> (Vec<u8>, Vec<Vec<NodeEvent>>) {
        let n = self.nodes.len();
        let s = broadcaster(k, n);
        let out = self.nodes[s]
            .step(SlotInput {
                k,
                measurements: own_fix(s),
                ..SlotInput::default()
            })
            .unwrap();
        let genuine = out.broadcast.expect("the broadcaster sends");
        let received = deliver(&genuine);
        let mut events = Vec::new();
        for i in (0..n).filter(|&i| i != s) {
            let out = self.nodes[i]
                .step(SlotInput {
                    k,
                    received: received.clone(),
                    measurements: own_fix(i),
                    ..SlotInput::default()
                })
                .unwrap();
            events.push(out.events);
        }
        (genuine, events)
    }

    /// Every node's set, controller bits, fault counts and sync flag.
    fn state(&self) -> Vec<String> {
        self.nodes
            .iter()
            .map(|n| {
                format!(
                    "{:?} {:?} {:?} {}",
                    n.fleet_set(),
                    n.controller_bits(),
                    n.faults(),
                    n.in_sync()
                )
            })
            .collect()
    }
}

/// Vehicle 0 has a GPS fix near its initial guess; the others measure nothing.
fn own_fix(i: usize) -> Vec<Measurement> {
    if i == 0 {
        vec![Measurement::Position { y: [0.0, 0.0] }]
    } else {
        Vec::new()
    }
}

fn rejected(events: &[NodeEvent]) -> Vec<RejectReason> {
    events
        .iter()
        .filter_map(|e| match e {
            NodeEvent::FrameRejected { reason, .. } => Some(reason.clone()),
            _ => None,
        })
        .collect()
}

fn configs() -> [FleetConfig; 2] {
    [
        FleetConfig::auv_paper(Variant::Ccg),
        FleetConfig::auv_paper(Variant::Ccg).loss_tolerant(),
    ]
}

/// A well-formed frame of slot `k` from the slot's broadcaster whose polygon
/// is a square far from the truth, tagged under `auth` (the wrong key, or the
/// right one for an insider).
fn shifted_frame(auth: &FrameAuth, config: &FleetConfig, k: u64, genuine: &[u8]) -> Vec<u8> {
    let honest = frame::decode(auth, config, k, genuine).ok();
    let sync = match honest {
        Some(f) => f.sync,
        None => match config.sync {
            coopnav::SyncMode::Lossless => SyncData::Digest(0),
            coopnav::SyncMode::LossTolerant { .. } => SyncData::State {
                authoritative: true,
                x_hat: vec![[40.0, 40.0]; config.n_vehicles],
                inputs: vec![[0.0, 0.0]; config.n_vehicles],
                history: Vec::new(),
            },
        },
    };
    let square = Polygon::new(
        [40.0, 40.0],
        vec![[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]],
        vec![1.0; 4],
    )
    .unwrap();
    let polygon = message::encode(&square, config.precision);
    let s = broadcaster(k, config.n_vehicles);
    frame::encode(auth, config, s, k, &polygon, &sync)
}

/// The attacks an outsider without the key can mount in slot `k`, given the
/// genuine frame, the genuine frames of earlier slots and a recording of
/// another mission.
fn outsider_frames(
    config: &FleetConfig,
    k: u64,
    genuine: &[u8],
    earlier: &[Vec<u8>],
    other_mission: &[Vec<u8>],
) -> Vec<Vec<u8>> {
    let wrong_key = Credentials {
        key: FleetKey::from_bytes([7; 32]),
        mission: creds(0).mission,
    };
    let mut attacks = vec![shifted_frame(
        &FrameAuth::new(&wrong_key, config),
        config,
        k,
        genuine,
    )];
    // The forgery of the CRC era: the genuine header and tag, other content.
    let mut spliced = shifted_frame(&FrameAuth::new(&wrong_key, config), config, k, genuine);
    if spliced.len() == genuine.len() {
        let tag_at = genuine.len() - frame::FRAME_TAG_BYTES;
        spliced[tag_at..].copy_from_slice(&genuine[tag_at..]);
        attacks.push(spliced);
    }
    // Relabelled: another sender, another slot.
    let mut relabelled = genuine.to_vec();
    relabelled[3] = ((usize::from(relabelled[3]) + 1) % config.n_vehicles) as u8;
    attacks.push(relabelled);
    let mut reslotted = genuine.to_vec();
    reslotted[4] = reslotted[4].wrapping_add(1);
    attacks.push(reslotted);
    // Replays: of this mission's last slots and of another mission's same slot.
    attacks.extend(earlier.iter().rev().take(3).cloned());
    if let Some(f) = other_mission.get(k as usize - 1) {
        attacks.push(f.clone());
    }
    // Oversized (the 2,700-side frame of the field test) and empty.
    attacks.push(vec![0xCF; 2700 * 24]);
    attacks.push(Vec::new());
    attacks
}

/// A recording of mission `mission`: every slot's genuine frame.
fn record_mission(config: &FleetConfig, mission: u64, slots: u64) -> Vec<Vec<u8>> {
    let mut fleet = HandFleet::new(config, &creds(mission));
    (1..=slots)
        .map(|k| fleet.step(k, &mut |g| vec![g.to_vec()]).0)
        .collect()
}

#[test]
fn outsider_frames_before_instead_of_or_after_the_genuine_one_change_nothing() {
    const SLOTS: u64 = 14;
    for config in configs() {
        let other = record_mission(&config, 99, SLOTS);
        for order in ["before", "after", "instead"] {
            let mut clean = HandFleet::new(&config, &creds(0));
            let mut attacked = HandFleet::new(&config, &creds(0));
            let mut earlier: Vec<Vec<u8>> = Vec::new();
            for k in 1..=SLOTS {
                let (genuine, _) = clean.step(k, &mut |g| {
                    if order == "instead" {
                        Vec::new()
                    } else {
                        vec![g.to_vec()]
                    }
                });
                let mut n_attacks = 0;
                let (also, events) = attacked.step(k, &mut |g| {
                    let attacks = outsider_frames(&config, k, g, &earlier, &other);
                    n_attacks = attacks.len();
                    match order {
                        "before" => attacks.into_iter().chain([g.to_vec()]).collect(),
                        "after" => [g.to_vec()].into_iter().chain(attacks).collect(),
                        _ => attacks,
                    }
                });
                assert_eq!(genuine, also, "the broadcasters stay identical");
                for ev in &events {
                    let r = rejected(ev);
                    assert_eq!(r.len(), n_attacks, "slot {k}, {order}: {r:?}");
                    assert!(
                        r.iter().all(|r| matches!(
                            r,
                            RejectReason::Authentication
                                | RejectReason::Length(_)
                                | RejectReason::Stale { .. }
                        )),
                        "{r:?}"
                    );
                }
                assert_eq!(
                    clean.state(),
                    attacked.state(),
                    "slot {k}, attack frames {order} the genuine one"
                );
                earlier.push(genuine);
            }
        }
    }
}

#[test]
fn a_recording_of_one_mission_never_verifies_in_another() {
    for config in configs() {
        let a = record_mission(&config, 1, 12);
        let b_auth = FrameAuth::new(&creds(2), &config);
        for (k, f) in a.iter().enumerate() {
            assert_eq!(
                frame::decode(&b_auth, &config, k as u64 + 1, f),
                Err(RejectReason::Authentication)
            );
        }
        // And in its own mission, at its own slot, every frame verifies.
        let a_auth = FrameAuth::new(&creds(1), &config);
        for (k, f) in a.iter().enumerate() {
            assert!(frame::decode(&a_auth, &config, k as u64 + 1, f).is_ok());
        }
    }
}

/// An edit of `(x̂, u, history)` of a loss-tolerant frame.
type StateEdit = fn(&mut Vec<[f64; 2]>, &mut Vec<[f64; 2]>, &mut Vec<[f64; 2]>);

/// A frame of slot 1 tagged with the right key, with `edit` applied to its
/// decoded content first: what a faulty or compromised member could send.
fn insider_frame(config: &FleetConfig, edit: impl FnOnce(&mut Vec<u8>, &mut SyncData)) -> Vec<u8> {
    let auth = FrameAuth::new(&creds(0), config);
    let mut sender = Node::new(0, config.clone(), &creds(0)).unwrap();
    let genuine = sender
        .step(SlotInput {
            k: 1,
            ..SlotInput::default()
        })
        .unwrap()
        .broadcast
        .unwrap();
    let f = frame::decode(&auth, config, 1, &genuine).unwrap();
    let mut polygon = message::encode(&f.polygon, config.precision);
    let mut sync = f.sync;
    edit(&mut polygon, &mut sync);
    frame::encode(&auth, config, 0, 1, &polygon, &sync)
}

#[test]
fn content_outside_the_configuration_is_rejected_and_not_applied() {
    let tolerant = FleetConfig::auv_paper(Variant::Ccg).loss_tolerant();
    let paper = FleetConfig::auv_paper(Variant::Ccg);
    let many_sides = |p: &mut Vec<u8>, _: &mut SyncData| {
        let sides = 40;
        let normals = (0..sides)
            .map(|i| {
                let a = std::f64::consts::TAU * f64::from(i) / f64::from(sides);
                [a.cos(), a.sin()]
            })
            .collect();
        let big = Polygon::new([0.0, 0.0], normals, vec![30.0; sides as usize]).unwrap();
        *p = message::encode(&big, Precision::F64);
    };
    let f32_polygon = |p: &mut Vec<u8>, _: &mut SyncData| {
        let decoded = message::decode(p).unwrap();
        *p = message::encode(&decoded, Precision::F32);
    };
    let far_polygon = |p: &mut Vec<u8>, _: &mut SyncData| {
        let far = Polygon::new(
            [3e9, 0.0],
            vec![[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]],
            vec![1.0; 4],
        )
        .unwrap();
        *p = message::encode(&far, Precision::F64);
    };
    let state_edit = |f: StateEdit| {
        move |_: &mut Vec<u8>, s: &mut SyncData| {
            if let SyncData::State {
                x_hat,
                inputs,
                history,
                ..
            } = s
            {
                f(x_hat, inputs, history);
            }
        }
    };
    let cases: Vec<(&str, FleetConfig, Vec<u8>)> = vec![
        (
            "40 sides",
            tolerant.clone(),
            insider_frame(&tolerant, many_sides),
        ),
        (
            "40 sides, paper",
            paper.clone(),
            insider_frame(&paper, many_sides),
        ),
        (
            "f32 polygon",
            paper.clone(),
            insider_frame(&paper, f32_polygon),
        ),
        (
            "far polygon",
            paper.clone(),
            insider_frame(&paper, far_polygon),
        ),
        (
            "input of 1.7e37 m/s in the history",
            tolerant.clone(),
            insider_frame(
                &tolerant,
                state_edit(|_, u, h| {
                    h.push(u[0]);
                    h.push([1.7e37, 0.0]);
                }),
            ),
        ),
        (
            "input beyond the speed limit",
            tolerant.clone(),
            insider_frame(&tolerant, state_edit(|_, u, _| u[2] = [1e3, 1e3])),
        ),
        (
            "history beyond the rate limit",
            tolerant.clone(),
            insider_frame(
                &tolerant,
                state_edit(|_, _, h| {
                    h.clear();
                    h.extend([[0.0, 0.0], [0.5, 0.0]]);
                }),
            ),
        ),
        (
            "history longer than the configuration's",
            tolerant.clone(),
            insider_frame(&tolerant, state_edit(|_, _, h| *h = vec![[0.0, 0.0]; 8])),
        ),
        (
            "x̂ beyond the operating bound",
            tolerant.clone(),
            insider_frame(&tolerant, state_edit(|x, _, _| x[1] = [2e9, 0.0])),
        ),
        (
            "a state of 3 vehicles",
            tolerant.clone(),
            insider_frame(
                &tolerant,
                state_edit(|x, u, _| {
                    x.pop();
                    u.pop();
                }),
            ),
        ),
    ];
    for (what, config, bytes) in cases {
        let receiver = Node::new(1, config.clone(), &creds(0)).unwrap();
        let mut lonely = receiver.clone();
        lonely
            .step(SlotInput {
                k: 1,
                ..SlotInput::default()
            })
            .unwrap();
        let mut node = receiver.clone();
        let out = node
            .step(SlotInput {
                k: 1,
                received: vec![bytes],
                ..SlotInput::default()
            })
            .unwrap();
        let r = rejected(&out.events);
        assert!(
            matches!(
                r[..],
                [RejectReason::OutOfBounds(_)
                    | RejectReason::Malformed(_)
                    | RejectReason::Length(_)]
            ),
            "{what}: {r:?}"
        );
        assert_eq!(node.fleet_set(), lonely.fleet_set(), "{what}");
        assert_eq!(node.controller_bits(), lonely.controller_bits(), "{what}");
    }
}

#[test]
fn a_sender_withholds_a_frame_that_does_not_carry_its_state() {
    let config = FleetConfig::auv_paper(Variant::Ccg).loss_tolerant();
    let auth = FrameAuth::new(&creds(0), &config);
    let mut sender = Node::new(0, config.clone(), &creds(0)).unwrap();
    let genuine = sender
        .step(SlotInput {
            k: 1,
            ..SlotInput::default()
        })
        .unwrap()
        .broadcast
        .unwrap();
    let meant = frame::decode(&auth, &config, 1, &genuine).unwrap();
    assert_eq!(frame::check_own(&auth, &config, &genuine, &meant), Ok(()));
    // A bit flipped in memory after the state was taken and before the tag
    // was computed: the tag vouches for it, the self-check does not.
    let polygon = message::encode(&meant.polygon, config.precision);
    let SyncData::State {
        authoritative,
        x_hat,
        inputs,
        history,
    } = meant.sync.clone()
    else {
        unreachable!()
    };
    let mut flipped = x_hat.clone();
    flipped[1][0] = f64::from(f32::from_bits((flipped[1][0] as f32).to_bits() ^ 1));
    let low_bit = frame::encode(
        &auth,
        &config,
        0,
        1,
        &polygon,
        &SyncData::State {
            authoritative,
            x_hat: flipped,
            inputs: inputs.clone(),
            history: history.clone(),
        },
    );
    assert!(frame::decode(&auth, &config, 1, &low_bit).is_ok());
    assert_eq!(
        frame::check_own(&auth, &config, &low_bit, &meant),
        Err(SelfCheckError::Differs("synchronization data"))
    );
    let mut exponent = inputs;
    exponent[0][1] = f64::from(f32::from_bits(
        (exponent[0][1] as f32).to_bits() ^ (1 << 30),
    ));
    let exponent_flip = frame::encode(
        &auth,
        &config,
        0,
        1,
        &polygon,
        &SyncData::State {
            authoritative,
            x_hat,
            inputs: exponent,
            history,
        },
    );
    assert!(matches!(
        frame::check_own(&auth, &config, &exponent_flip, &meant),
        Err(SelfCheckError::Rejected(_) | SelfCheckError::Differs(_))
    ));
}

#[test]
fn honest_lossy_runs_reject_no_frame() {
    for (setup, slots) in [
        (SimSetup::auv_paper(Variant::Ccg, 3).loss_tolerant(), 24),
        (SimSetup::drone_paper(Variant::Ccg, 5).loss_tolerant(), 18),
        (SimSetup::auv_paper(Variant::Ccg, 8), 12),
    ] {
        let tolerant = setup.config.sync != coopnav::SyncMode::Lossless;
        let mut fleet = SimFleet::new(setup).unwrap();
        if tolerant {
            fleet.set_link(Link::lossy(0.3));
        }
        for _ in 0..slots {
            let report = fleet.step().unwrap();
            for (i, out) in report.observer(0).map(|r| (r.vehicle, &r.output)) {
                let r = rejected(&out.events);
                assert!(r.is_empty(), "node {i}: {r:?}");
                assert!(
                    !out.events
                        .iter()
                        .any(|e| matches!(e, NodeEvent::FrameWithheld { .. }))
                );
            }
        }
        assert!(fleet.all_contain_truth().unwrap());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// No change to any byte of a frame verifies, whatever the tag is
    /// rewritten to without the key; nor does a frame tagged with any other key.
    #[test]
    fn no_altered_or_foreign_frame_verifies(
        at in 0usize..400,
        mask in 1u8..=255,
        tag in any::<[u8; 8]>(),
        key in any::<[u8; 32]>(),
        tolerant in any::<bool>(),
    ) {
        let config = &configs()[usize::from(tolerant)];
        let auth = FrameAuth::new(&creds(0), config);
        let genuine = insider_frame(config, |_, _| {});
        let mut altered = genuine.clone();
        let body = altered.len() - frame::FRAME_TAG_BYTES;
        altered[at % body] ^= mask;
        let verdict = frame::decode(&auth, config, 1, &altered);
        prop_assert!(matches!(verdict, Err(RejectReason::Authentication | RejectReason::Header(_))), "{:?}", verdict);
        altered[body..].copy_from_slice(&tag);
        prop_assert!(frame::decode(&auth, config, 1, &altered).is_err());
        let forger = FrameAuth::new(&Credentials { key: FleetKey::from_bytes(key), mission: creds(0).mission }, config);
        let forged = shifted_frame(&forger, config, 1, &genuine);
        prop_assert_eq!(frame::decode(&auth, config, 1, &forged), Err(RejectReason::Authentication));
    }
}
