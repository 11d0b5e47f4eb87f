//! Steady-state slot cost of a long mission (the real-time benchmark): the paper's
//! AUV configuration (N = 4, n_max = 100, n_transmit = 4, CCG) warmed to
//! k = 40 and k = 120 (the fleet set reduced at least once), and the same at
//! `FleetConfig::real_time` warmed to k = 120 and k = 400, then one
//! receiver's and the broadcaster's `Node::step` of slot k + 1, each on a
//! fresh clone of the warmed node (the clone is outside the measurement),
//! and at the real-time settings also their `Node::respond` (what the slot
//! waits for). `real_time_reduction/threads_T` is the reduction a node runs
//! in `Node::settle` at the real-time settings (working order 15, template
//! share 0.5), on the stored fleet set of `tests/cases/pivot-growth-auv-k41.json`
//! (order 32, 255 generators, 170 constraints), with T threads for its
//! certified support queries.
//!
//! `cargo bench -p coopnav-sim --bench long_mission`
//!
//! The per-window table over k = 1…400 (median and maximum of every step,
//! reduction share, own-set areas) is the example:
//! `cargo run --release -p coopnav-sim --example long_mission -- 4 400 1`.
#![allow(clippy::unwrap_used, unreachable_pub)]

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;

use coopnav::Variant;
use coopnav_sim::{SimFleet, SimSetup};

fn warmed(setup: SimSetup, warm: usize) -> Vec<coopnav::Node> {
    let mut fleet = SimFleet::new(setup).expect("valid setup");
    for _ in 0..warm {
        fleet.step().expect("step");
    }
    fleet.live_nodes(0).map(|(_, n)| n.clone()).collect()
}

/// Which part of a node's slot a benchmark times.
#[derive(Clone, Copy)]
enum Part {
    /// `Node::step`: the whole slot.
    Step,
    /// `Node::respond`: the slot without its reduction.
    Respond,
}

fn bench_long_mission(c: &mut Criterion) {
    let mut group = c.benchmark_group("long_mission");
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    // The paper's settings, and `FleetConfig::real_time`
    // out to k = 400.
    for (real_time, warm) in [(false, 40), (false, 120), (true, 120), (true, 400)] {
        let mut setup = SimSetup::auv_paper(Variant::Ccg, 1);
        if real_time {
            setup.config = setup.config.real_time();
        }
        setup.threads = 1;
        let n = setup.config.n_vehicles;
        let nodes = warmed(setup, warm);
        let k = nodes[0].slot() + 1;
        let s = coopnav::broadcaster(k, n);
        let label = format!(
            "auv_n4{}_k{warm}_ng{}",
            if real_time { "_real_time" } else { "" },
            nodes
                .iter()
                .map(|node| node.fleet_set().n_generators())
                .max()
                .unwrap_or(0)
        );
        let mut sender = nodes[s].clone();
        let out = sender
            .step(coopnav::SlotInput {
                k,
                ..Default::default()
            })
            .expect("broadcast");
        let frame = out.broadcast.expect("a broadcast");
        let receiver = (s + 1) % n;
        let rel = {
            let a = nodes[receiver].x_hat()[receiver];
            let b = nodes[receiver].x_hat()[s];
            [a[0] - b[0], a[1] - b[1]]
        };
        let y = ccg_core::measure::RangeBearing::of_position(rel);
        let receive_input = coopnav::SlotInput {
            k,
            received: vec![frame],
            measurements: vec![coopnav::Measurement::RangeBearingTo { other: s, y }],
            applied_inputs: None,
        };
        let broadcast_input = coopnav::SlotInput {
            k,
            ..Default::default()
        };
        // `Node::step` always; `Node::respond` (what the slot waits for) at
        // the real-time settings.
        let parts: &[Part] = if real_time {
            &[Part::Step, Part::Respond]
        } else {
            &[Part::Step]
        };
        for &part in parts {
            let suffix = match part {
                Part::Step => "",
                Part::Respond => "_respond",
            };
            let mut bench_node = |name: &str, node: &coopnav::Node, input: &coopnav::SlotInput| {
                group.bench_function(format!("{label}/{name}{suffix}"), |bench| {
                    bench.iter_batched(
                        || node.clone(),
                        |mut node| {
                            let out = match part {
                                Part::Step => node.step(input.clone()),
                                Part::Respond => node.respond(input.clone()),
                            };
                            black_box(out.is_ok())
                        },
                        BatchSize::LargeInput,
                    )
                });
            };
            bench_node("receive", &nodes[receiver], &receive_input);
            bench_node("broadcast", &nodes[s], &broadcast_input);
        }
    }
    let stored: ccg_core::Ccg =
        serde_json::from_str(include_str!("../tests/cases/pivot-growth-auv-k41.json"))
            .expect("the stored case parses");
    let config = coopnav::FleetConfig::auv_paper(Variant::Ccg).real_time();
    for threads in [1, 2] {
        let options = ccg_reduce::nd::NdReduceOptions {
            template_directions: coopnav::fleet_directions(4, 4, 4),
            combined_template_fraction: config.reduction.template_fraction,
            threads,
            ..Default::default()
        };
        group.bench_function(format!("real_time_reduction/threads_{threads}"), |bench| {
            bench.iter(|| {
                black_box(
                    ccg_reduce::nd::reduce_outer(&stored, config.reduction_order(), &options)
                        .is_ok(),
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_long_mission);
criterion_main!(benches);
