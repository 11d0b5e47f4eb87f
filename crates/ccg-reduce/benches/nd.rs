//! Criterion benchmarks of the n-D `ord_red` at the sizes the fleet state
//! reaches, plus (with `ND_REPORT=1`) a one-shot quality report: time, order
//! and overestimation of every method on observer-like sets.
//!
//! ```text
//! cargo bench -p ccg-reduce --bench nd                 # criterion medians
//! ND_REPORT=1 cargo bench -p ccg-reduce --bench nd -- --list   # report only
//! ```
//!
//! Sets (see `ccg_reduce::nd::synthetic`): receiver 0 with GPS, hexagon and
//! range–bearing updates from the others, `‖w‖_∞ ≤ 0.1`, run until the
//! paper's trigger `order ≥ 2 n_max` [RS, Alg. 1]:
//! * drones: N = 3 (n = 6), bearing ±30°, n_max = 20 → reduce 240+ → 120 generators;
//! * AUVs:   N = 4 (n = 8), bearing ±10°, n_max = 100 → reduce 1600+ → 800 generators;
//! * AUVs, early: N = 4 after 20 steps (≈450 generators) reduced to order 28.

use std::hint::black_box;
use std::time::{Duration, Instant};

use ccg_core::{Ccg, SupportSolver};
use ccg_reduce::nd::synthetic::{ObserverLikeConfig, ObserverLikeSim, SplitMix, selector};
use ccg_reduce::nd::{
    NdMethod, NdReduceOptions, fleet_directions, reduce_outer_report, simplify_exact,
};
use criterion::{Criterion, criterion_group, criterion_main};

struct Case {
    name: &'static str,
    n_vehicles: usize,
    set: Ccg,
    sim: ObserverLikeSim,
    target: usize,
}

/// Runs the synthetic observer until `order ≥ trigger` (or `cfg.steps` steps).
fn case(name: &'static str, cfg: ObserverLikeConfig, trigger: usize, target: usize) -> Case {
    let (mut sim, x) = ObserverLikeSim::new(&cfg).expect("synthetic set");
    let mut sets = [x];
    for _ in 0..cfg.steps {
        sim.step(&mut sets).expect("synthetic step");
        if sets[0].order() >= trigger {
            break;
        }
    }
    let [set] = sets;
    Case {
        name,
        n_vehicles: cfg.n_vehicles,
        set,
        sim,
        target,
    }
}

fn cases() -> Vec<Case> {
    let drones = ObserverLikeConfig {
        n_vehicles: 3,
        steps: 200,
        bearing_noise: 30f64.to_radians(),
        ..Default::default()
    };
    let auv = ObserverLikeConfig {
        n_vehicles: 4,
        steps: 200,
        ..Default::default()
    };
    vec![
        case("drones N=3, 240+ gens -> order 20", drones, 40, 20),
        case(
            "AUV N=4, 20 steps -> order 28",
            ObserverLikeConfig {
                steps: 20,
                ..auv.clone()
            },
            usize::MAX,
            28,
        ),
        case("AUV N=4, 1600+ gens -> order 100", auv, 200, 100),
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
                .linear_map(selector(n_vehicles, i).as_ref())
                .expect("projection");
            p.area_bounds(2e-2, 64).expect("area").outer
        })
        .collect()
}

/// Prints a markdown table of time, order and overestimation per method.
fn report(cases: &[Case]) {
    println!(
        "| set | method | time | n_g / n_c → n_g / n_c | order | support width ratio mean / max | per-vehicle area ratio mean / max | area ratio after 4 more updates mean / max | truth inside |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for c in cases {
        let x = &c.set;
        let mut rng = SplitMix::new(11);
        let dirs: Vec<Vec<f64>> = (0..40).map(|_| rng.direction(x.dim())).collect();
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
                y.contains_point(c.sim.truth()).expect("containment"),
                ccg_core::Containment::Outside
            );
            // The same 4 further updates applied to the set and its reduction.
            let later = if x.n_generators() < 1000 {
                let mut sim = c.sim.clone();
                let mut sets = [x.clone(), y.clone()];
                for _ in 0..4 {
                    sim.step(&mut sets).expect("synthetic step");
                }
                let (a0, a1) = (areas(&sets[0], c.n_vehicles), areas(&sets[1], c.n_vehicles));
                let r: Vec<f64> = a1.iter().zip(&a0).map(|(a, b)| a / b).collect();
                format!("{:.3} / {:.3}", mean(&r), max(&r))
            } else {
                "—".to_string()
            };
            println!(
                "| {} | {m:?} | {:.1} ms | {} / {} → {} / {} | {} | {:.3} / {:.3} | {:.3} / {:.3} | {later} | {inside} |",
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
            eprintln!("    {:?}", rep);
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
