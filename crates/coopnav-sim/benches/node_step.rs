//! One TDMA slot of a whole fleet (every node stepped once: one broadcast,
//! N − 1 receptions), at the paper's sizes (N = 4, n_max = 100, n_transmit = 4)
//! and for larger fleets. The fleet is first run for `warm` slots so the sets
//! have realistic sizes; each iteration steps a clone of that state.
//!
//! `cargo bench -p coopnav-sim --bench node_step`
#![allow(clippy::unwrap_used, unreachable_pub)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

use coopnav::Variant;
use coopnav_sim::{SimFleet, SimSetup};

fn warmed(setup: SimSetup, warm: usize) -> Vec<coopnav::Node> {
    let mut fleet = SimFleet::new(setup).expect("valid setup");
    for _ in 0..warm {
        fleet.step().expect("step");
    }
    fleet.live_nodes(0).map(|(_, n)| n.clone()).collect()
}

fn bench_node_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("node_step");
    group.sample_size(10);
    for (label, setup) in [
        ("auv_n4_k8", SimSetup::auv_paper(Variant::Ccg, 1)),
        (
            "auv_n4_k8_cz",
            SimSetup::auv_paper(Variant::ConstrainedZonotope, 1),
        ),
        ("circle_n8_k8", SimSetup::circle(8, Variant::Ccg, 1)),
        ("circle_n16_k8", SimSetup::circle(16, Variant::Ccg, 1)),
    ] {
        let n = setup.config.n_vehicles;
        let nodes = warmed(setup.clone(), 8);
        // Measure a receiving node's slot: the prediction, the message and
        // range–bearing updates with their emptiness test, and the control.
        let k = nodes[0].slot() + 1;
        let s = coopnav::broadcaster(k, n);
        let mut sender = nodes[s].clone();
        let out = sender
            .step(coopnav::SlotInput {
                k,
                ..Default::default()
            })
            .expect("broadcast");
        let frame = out.broadcast.expect("a broadcast");
        let receiver = (s + 1) % n;
        let truth_rel = {
            let a = nodes[receiver].x_hat()[receiver];
            let b = nodes[receiver].x_hat()[s];
            [a[0] - b[0], a[1] - b[1]]
        };
        let y = ccg_core::measure::RangeBearing::of_position(truth_rel);
        group.bench_function(format!("{label}/receive"), |bench| {
            bench.iter(|| {
                let mut node = nodes[receiver].clone();
                let out = node.step(coopnav::SlotInput {
                    k,
                    received: vec![frame.clone()],
                    measurements: vec![coopnav::Measurement::RangeBearingTo { other: s, y }],
                    applied_inputs: None,
                });
                black_box(out.is_ok())
            })
        });
        group.bench_function(format!("{label}/broadcast"), |bench| {
            bench.iter(|| {
                let mut node = nodes[s].clone();
                black_box(
                    node.step(coopnav::SlotInput {
                        k,
                        ..Default::default()
                    })
                    .is_ok(),
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_node_step);
criterion_main!(benches);
