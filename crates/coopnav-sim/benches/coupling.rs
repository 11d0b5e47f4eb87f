//! The coupling window's reduction (`ccg_reduce::coupling::reduce_coupled`)
//! on the fleet sets it meets: node 0's set at `FleetConfig::real_time()`
//! (window 4) in the slot before one of its reductions, for N = 8, 16 and
//! 32, so the coupled part holds nearly twice the window's budget and its
//! stale vehicles are still coupled. `decouple` alone is the first part
//! of it (the certified hulls of the stale vehicles).
//!
//! `cargo bench -p coopnav-sim --bench coupling`
//!
//! The per-window slot times over a mission are the example:
//! `cargo run --release -p coopnav-sim --example long_mission -- 16 400 1 real-time`.
#![allow(clippy::unwrap_used, unreachable_pub)]

use std::hint::black_box;
use std::time::Duration;

use ccg_core::Ccg;
use ccg_reduce::coupling::{coupled_points, decouple, joint_generators, reduce_coupled};
use ccg_reduce::nd::NdReduceOptions;
use coopnav::{Variant, broadcaster, window_directions};
use coopnav_sim::{SimFleet, SimSetup};
use criterion::{Criterion, criterion_group, criterion_main};

/// Node 0's set just before its first reduction after slot 40, the slot it
/// was taken in, and the window of the next slot.
fn before_a_reduction(n: usize) -> (Ccg, Vec<usize>) {
    let mut setup = SimSetup::circle(n, Variant::Ccg, 1);
    setup.config = setup.config.clone().real_time();
    setup.threads = 1;
    let mut fleet = SimFleet::new(setup).unwrap();
    let mut last: Option<Ccg> = None;
    loop {
        fleet.step().unwrap();
        let set = fleet.node(0, 0).unwrap().fleet_set().clone();
        if let Some(prev) = last.take()
            && fleet.slot() > 40
            && joint_generators(&set) < joint_generators(&prev)
        {
            // `prev` was reduced in this slot: the window of this slot.
            let k = fleet.slot();
            let mut keep: Vec<usize> = (0..4).map(|b| broadcaster(k - b, n)).collect();
            keep.push(0);
            keep.sort_unstable();
            keep.dedup();
            return (prev, keep);
        }
        last = Some(set);
    }
}

fn bench_coupling(c: &mut Criterion) {
    let mut group = c.benchmark_group("coupling");
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    let options = NdReduceOptions {
        combined_template_fraction: 0.5,
        ..NdReduceOptions::default()
    };
    for n in [8, 16, 32] {
        let (set, keep) = before_a_reduction(n);
        let stale: Vec<usize> = coupled_points(&set)
            .unwrap()
            .into_iter()
            .filter(|m| !keep.contains(m))
            .collect();
        eprintln!(
            "N = {n}: {} generators ({} coupled), {} constraints, {} stale vehicles",
            set.n_generators(),
            joint_generators(&set),
            set.n_constraints(),
            stale.len()
        );
        group.bench_function(format!("reduce_coupled/N{n}"), |b| {
            b.iter(|| {
                black_box(reduce_coupled(&set, &keep, 15, &options, window_directions).unwrap())
            });
        });
        group.bench_function(format!("decouple/N{n}"), |b| {
            b.iter(|| black_box(decouple(&set, &stale).unwrap()));
        });
    }
    group.finish();
}

criterion_group!(benches, bench_coupling);
criterion_main!(benches);
