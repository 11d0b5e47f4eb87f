//! Criterion benchmarks of the n-D `ord_red` (`ccg_reduce::nd`) on the
//! observer's own fleet sets at the sizes they reach, plus (with
//! `ND_REPORT=1`) a one-shot quality report: time, order and overestimation
//! of every method.
//!
//! ```text
//! cargo bench -p coopnav-sim --bench reduce                          # criterion medians
//! ND_REPORT=1 cargo bench -p coopnav-sim --bench reduce -- --list    # report only
//! ```
//!
//! Sets: node 0's `X_k` in the fleet harness (`coopnav_sim::SimFleet`), taken
//! in the slot its order first reaches the paper's trigger `order ≥ 2 n_max`
//! [RS, Alg. 1]. The node itself would reduce in that slot, so the runs use
//! a large `n_max` (no reduction before):
//! * drones: `SimSetup::drone_paper` (N = 3, n = 6, b = ±30°, camera and
//!   relative positions), trigger order 40 → reduce 240+ → 120 generators
//!   (n_max = 20);
//! * AUVs: `SimSetup::auv_paper` (N = 4, n = 8, b = ±10°, node 0 with GPS),
//!   trigger order 200 → reduce 1600+ → 800 generators (n_max = 100);
//! * AUVs, early: the paper's AUV setup after 20 slots (no reduction yet),
//!   reduced to order 28.
#![allow(clippy::unwrap_used, unreachable_pub)]

use std::hint::black_box;
use std::time::{Duration, Instant};

use ccg_core::{Ccg, Containment, SupportSolver};
use ccg_reduce::nd::{NdMethod, NdReduceOptions, reduce_outer_report, simplify_exact};
use coopnav::fleet_directions;
use coopnav::{Variant, selector};
use coopnav_sim::{SimFleet, SimSetup};
use criterion::{Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};

/// The node whose fleet set is taken (the AUVs' GPS vehicle).
const NODE: usize = 0;
/// An `n_max` no run reaches: the node never reduces.
const NO_REDUCTION: usize = 1 << 20;

struct Case {
    name: &'static str,
    n_vehicles: usize,
    set: Ccg,
    truth: Vec<f64>,
    target: usize,
}

/// Runs `setup` until node [`NODE`]'s order reaches `trigger` (or for
/// `max_slots` slots) and takes its fleet set.
fn case(
    name: &'static str,
    setup: SimSetup,
    trigger: usize,
    max_slots: usize,
    target: usize,
) -> Case {
    let n_vehicles = setup.config.n_vehicles;
    let started = Instant::now();
    let mut fleet = SimFleet::new(setup).expect("valid setup");
    for _ in 0..max_slots {
        fleet.step().expect("fleet step");
        if fleet.node(0, NODE).expect("node").fleet_set().order() >= trigger {
            break;
        }
    }
    let set = fleet.node(0, NODE).expect("node").fleet_set().clone();
    assert!(
        trigger == usize::MAX || set.order() >= trigger,
        "{name}: order {} < {trigger} after {max_slots} slots",
        set.order()
    );
    eprintln!(
        "{name}: slot {}, {} generators, {} constraints ({:.1} s to simulate)",
        fleet.slot(),
        set.n_generators(),
        set.n_constraints(),
        started.elapsed().as_secs_f64()
    );
    Case {
        name,
        n_vehicles,
        set,
        truth: fleet.truth().iter().flatten().copied().collect(),
        target,
    }
}

fn cases() -> Vec<Case> {
    let mut drones = SimSetup::drone_paper(Variant::Ccg, 1);
    drones.config.n_max = NO_REDUCTION;
    let auv_early = SimSetup::auv_paper(Variant::Ccg, 1);
    let mut auv = auv_early.clone();
    auv.config.n_max = NO_REDUCTION;
    vec![
        case("drones N=3, 240+ gens -> order 20", drones, 40, 400, 20),
        case(
            "AUV N=4, 20 steps -> order 28",
            auv_early,
            usize::MAX,
            20,
            28,
        ),
        case("AUV N=4, 1600+ gens -> order 100", auv, 200, 400, 100),
    ]
}

fn options(method: NdMethod, n_vehicles: usize) -> NdReduceOptions {
    NdReduceOptions {
        method,
        template_directions: fleet_directions(n_vehicles, 4, 4),
        ..NdReduceOptions::default()
    }
}

const METHODS: [NdMethod; 4] = [
    NdMethod::ScottGirard,
    NdMethod::ScottCombastel,
    NdMethod::TemplatePolytope,
    NdMethod::Combined,
];

/// A direction drawn uniformly on the unit sphere of `ℝⁿ`.
fn direction(rng: &mut StdRng, n: usize) -> Vec<f64> {
    loop {
        let v: Vec<f64> = (0..n).map(|_| StandardNormal.sample(rng)).collect();
        let norm = v.iter().map(|x: &f64| x * x).sum::<f64>().sqrt();
        if norm > 1e-9 {
            return v.iter().map(|x| x / norm).collect();
        }
    }
}

fn widths(set: &Ccg, dirs: &[Vec<f64>]) -> Vec<f64> {
    let mut s = SupportSolver::new(set).expect("solver");
    dirs.iter()
        .map(|d| {
            let neg: Vec<f64> = d.iter().map(|v| -v).collect();
            s.support(d).expect("support").upper + s.support(&neg).expect("support").upper
        })
        .collect()
}

fn areas(set: &Ccg, n_vehicles: usize) -> Vec<f64> {
    (0..n_vehicles)
        .map(|i| {
            let p = set
                .linear_map(selector(i, n_vehicles).as_ref())
                .expect("projection");
            p.area_bounds(2e-2, 64).expect("area").outer
        })
        .collect()
}

/// Prints a markdown table of time, order and overestimation per method.
fn report(cases: &[Case]) {
    println!(
        "| set | method | time | n_g / n_c → n_g / n_c | order | support width ratio mean / max | per-vehicle area ratio mean / max | truth inside |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for c in cases {
        let x = &c.set;
        let mut rng = StdRng::seed_from_u64(11);
        let dirs: Vec<Vec<f64>> = (0..40).map(|_| direction(&mut rng, x.dim())).collect();
        let wx = widths(x, &dirs);
        let ax = areas(x, c.n_vehicles);
        for m in METHODS {
            let t = Instant::now();
            let (y, rep) =
                reduce_outer_report(x, c.target, &options(m, c.n_vehicles)).expect("reduction");
            let dt = t.elapsed();
            let wy = widths(&y, &dirs);
            let ay = areas(&y, c.n_vehicles);
            let wr: Vec<f64> = wy.iter().zip(&wx).map(|(a, b)| a / b).collect();
            let ar: Vec<f64> = ay.iter().zip(&ax).map(|(a, b)| a / b).collect();
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
            let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let inside = !matches!(
                y.contains_point(&c.truth).expect("containment"),
                Containment::Outside
            );
            println!(
                "| {} | {m:?} | {:.1} ms | {} / {} → {} / {} | {} | {:.3} / {:.3} | {:.3} / {:.3} | {inside} |",
                c.name,
                dt.as_secs_f64() * 1e3,
                x.n_generators(),
                x.n_constraints(),
                y.n_generators(),
                y.n_constraints(),
                y.order(),
                mean(&wr),
                max(&wr),
                mean(&ar),
                max(&ar),
            );
            eprintln!("    {rep:?}");
        }
    }
}

fn bench(crit: &mut Criterion) {
    let cases = cases();
    if std::env::var("ND_REPORT").is_ok_and(|v| v == "1") {
        report(&cases);
    }
    let mut group = crit.benchmark_group("nd");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5));
    for c in &cases {
        let label = format!("{} [{} gens]", c.name, c.set.n_generators());
        group.bench_function(format!("simplify_exact / {label}"), |b| {
            b.iter(|| simplify_exact(black_box(&c.set)).expect("simplify"))
        });
        for m in [NdMethod::ScottGirard, NdMethod::ScottCombastel] {
            let o = options(m, c.n_vehicles);
            group.bench_function(format!("{m:?} / {label}"), |b| {
                b.iter(|| reduce_outer_report(black_box(&c.set), c.target, &o).expect("reduce"))
            });
        }
        // One conic solve per facet: only on the smaller sets.
        if c.set.n_generators() < 1000 {
            for m in [NdMethod::TemplatePolytope, NdMethod::Combined] {
                let o = options(m, c.n_vehicles);
                group.bench_function(format!("{m:?} / {label}"), |b| {
                    b.iter(|| reduce_outer_report(black_box(&c.set), c.target, &o).expect("reduce"))
                });
            }
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
