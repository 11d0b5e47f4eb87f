//! Where a reduction's time goes as the fleet grows: node 0's fleet set at
//! the slot its order first reaches the real-time trigger (`2 × 15`), then
//! one `ord_red` of it at `FleetConfig::real_time()`'s options, timed by
//! part, and the certified support queries it makes timed one by one.
//!
//! `cargo run --release -p coopnav-sim --example scale_profile -- [n…]`
//! (default `4 8 16 32`; `n = 4` is the paper's AUVs, any other `n`
//! `SimSetup::circle(n, …)`).
//!
//! The fleet runs with its reduction disabled until the capture, so the set
//! is that of a first reduction (its constraints not yet mixed by earlier
//! reductions).
#![allow(clippy::unwrap_used, unreachable_pub)]

use std::time::Instant;

use ccg_core::{Ccg, SupportSolver};
use ccg_reduce::nd::{NdReduceOptions, reduce_outer_report, simplify_exact};
use coopnav::{FleetConfig, Variant, fleet_directions};
use coopnav_sim::{SimFleet, SimSetup};

const TARGET: usize = 15;

fn density(m: ccg_core::faer::MatRef<'_, f64>) -> f64 {
    let mut nz = 0usize;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if m[(i, j)] != 0.0 {
                nz += 1;
            }
        }
    }
    nz as f64 / (m.nrows() * m.ncols()).max(1) as f64
}

fn capture(n: usize) -> (Ccg, f64) {
    let mut setup = if n == 4 {
        SimSetup::auv_paper(Variant::Ccg, 1)
    } else {
        SimSetup::circle(n, Variant::Ccg, 1)
    };
    let rt: FleetConfig = setup.config.clone().real_time();
    setup.config = rt;
    setup.config.n_max = 1 << 16;
    setup.config.reduction.working_order = Some(1 << 16);
    let started = Instant::now();
    let mut fleet = SimFleet::new(setup).unwrap();
    loop {
        fleet.step().unwrap();
        let set = fleet.node(0, 0).unwrap().fleet_set();
        if set.order() >= 2 * TARGET {
            return (set.clone(), started.elapsed().as_secs_f64());
        }
    }
}

fn main() {
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("a fleet size"))
        .collect();
    let sizes = if sizes.is_empty() {
        vec![4, 8, 16, 32]
    } else {
        sizes
    };
    println!(
        "| N | n_g / n_c | density G / A | simplify | supports (count × median) | support total | reduction total |"
    );
    println!("|---|---|---|---|---|---|---|");
    for n in sizes {
        let (set, sim) = capture(n);
        eprintln!(
            "N = {n}: captured {} × {} in {sim:.1} s",
            set.n_generators(),
            set.n_constraints()
        );
        let t = Instant::now();
        let simple = simplify_exact(&set).unwrap();
        let t_simplify = t.elapsed().as_secs_f64();
        let options = NdReduceOptions {
            template_directions: fleet_directions(n, 4, 4),
            combined_template_fraction: 0.5,
            ..NdReduceOptions::default()
        };
        let t = Instant::now();
        let (_, report) = reduce_outer_report(&set, TARGET, &options).unwrap();
        let t_reduce = t.elapsed().as_secs_f64();
        // The same number of supports, timed one by one on the simplified set.
        let dims = 2 * n;
        let mut dirs: Vec<Vec<f64>> = Vec::new();
        for i in 0..dims {
            for s in [1.0, -1.0] {
                let mut e = vec![0.0; dims];
                e[i] = s;
                dirs.push(e);
            }
        }
        for d in fleet_directions(n, 4, 4) {
            dirs.push(d.clone());
            dirs.push(d.iter().map(|v| -v).collect());
        }
        dirs.truncate(report.support_queries);
        let t = Instant::now();
        let mut solver = SupportSolver::new(&simple).unwrap();
        let mut each: Vec<f64> = dirs
            .iter()
            .map(|d| {
                let t = Instant::now();
                solver.support(d).unwrap();
                t.elapsed().as_secs_f64()
            })
            .collect();
        let t_supports = t.elapsed().as_secs_f64();
        each.sort_by(f64::total_cmp);
        println!(
            "| {n} | {} / {} → {} / {} | {:.2} / {:.2} | {:.0} ms | {} × {:.2} ms | {:.0} ms | {:.0} ms |",
            set.n_generators(),
            set.n_constraints(),
            simple.n_generators(),
            simple.n_constraints(),
            density(simple.g()),
            density(simple.a()),
            1e3 * t_simplify,
            each.len(),
            1e3 * each[each.len() / 2],
            1e3 * t_supports,
            1e3 * t_reduce,
        );
    }
}
