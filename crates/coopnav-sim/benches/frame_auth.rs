//! What authentication and the content checks cost a receiver per frame:
//! the tag alone, a whole genuine frame decoded and checked, a forged frame
//! rejected at its tag, an oversized frame rejected at its length, and a
//! receiver's whole slot with the largest valid frame of the loss-tolerant
//! AUV fleet (full input history) after the sets have grown.
//!
//! `cargo bench -p coopnav-sim --bench frame_auth`
#![allow(clippy::unwrap_used, unreachable_pub)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

use coopnav::auth::{Credentials, Domain, FleetKey, FrameAuth};
use coopnav::frame;
use coopnav::{SlotInput, Variant, broadcaster};
use coopnav_sim::{SimFleet, SimSetup};

fn bench_frame_auth(c: &mut Criterion) {
    let mut group = c.benchmark_group("frame_auth");
    for (label, setup) in [
        ("paper", SimSetup::auv_paper(Variant::Ccg, 1)),
        (
            "tolerant",
            SimSetup::auv_paper(Variant::Ccg, 1).loss_tolerant(),
        ),
    ] {
        let config = setup.config.clone();
        let auth = FrameAuth::new(&setup.credentials, &config);
        let mut fleet = SimFleet::new(setup).unwrap();
        // Past the first round, so the history is full.
        for _ in 0..12 {
            fleet.step().unwrap();
        }
        let nodes: Vec<coopnav::Node> = fleet.live_nodes(0).map(|(_, n)| n.clone()).collect();
        let k = nodes[0].slot() + 1;
        let s = broadcaster(k, config.n_vehicles);
        let genuine = nodes[s]
            .clone()
            .step(SlotInput {
                k,
                ..SlotInput::default()
            })
            .unwrap()
            .broadcast
            .unwrap();
        assert_eq!(genuine.len(), frame::max_frame_bytes(&config));
        let body = &genuine[..genuine.len() - frame::FRAME_TAG_BYTES];
        group.bench_function(format!("{label}/tag_{}B", genuine.len()), |b| {
            b.iter(|| black_box(auth.tag(Domain::Frame, black_box(body))))
        });
        group.bench_function(format!("{label}/decode_genuine"), |b| {
            b.iter(|| black_box(frame::decode(&auth, &config, k, black_box(&genuine)).is_ok()))
        });
        let forger = FrameAuth::new(
            &Credentials {
                key: FleetKey::from_bytes([9; 32]),
                mission: fleet.setup().credentials.mission,
            },
            &config,
        );
        let mut forged = genuine.clone();
        let tag = forger.tag(Domain::Frame, body);
        let at = forged.len() - frame::FRAME_TAG_BYTES;
        forged[at..].copy_from_slice(&tag);
        group.bench_function(format!("{label}/reject_forged"), |b| {
            b.iter(|| black_box(frame::decode(&auth, &config, k, black_box(&forged)).is_err()))
        });
        let huge = vec![0xCF; 65_536];
        group.bench_function(format!("{label}/reject_oversized_64KiB"), |b| {
            b.iter(|| black_box(frame::decode(&auth, &config, k, black_box(&huge)).is_err()))
        });
        let receiver = (s + 1) % config.n_vehicles;
        group.bench_function(format!("{label}/receiver_slot_largest_frame"), |b| {
            b.iter(|| {
                let mut node = nodes[receiver].clone();
                black_box(
                    node.step(SlotInput {
                        k,
                        received: vec![genuine.clone()],
                        ..SlotInput::default()
                    })
                    .is_ok(),
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_frame_auth);
criterion_main!(benches);
