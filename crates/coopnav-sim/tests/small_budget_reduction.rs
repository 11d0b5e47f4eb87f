//! Reductions to a small order must not blow up any vehicle's set (soundness
//! review of 2026-12-15: with `n_max = 6` on three vehicles, `Combined` kept
//! only 9 of the 12 box faces and the last vehicle's own set grew by up to
//! ×1700 in one reduction).
//!
//! Fleet sets of the drone experiment with bearing noise ±5° and disturbance
//! 0.25 (every drone's own camera sector is thin: 0.6 m × 0.02 m at about
//! 7 m), taken from the harness before any reduction and reduced to order 6
//! with the observer's template directions.
#![allow(clippy::unwrap_used, unreachable_pub)]

use ccg_core::Ccg;
use ccg_core::measure::RangeBearingNoise;
use ccg_reduce::nd::{NdReduceOptions, reduce_outer_report};
use coopnav::{Variant, fleet_directions};
use coopnav_sim::{SimFleet, SimSetup};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

/// Largest accepted growth of a vehicle's projected area in one reduction.
/// Measured: at most ×1.5 on such sets (×3–×12 with fixed template
/// directions only, ×1700 before the fix on the drone runs).
const MAX_GROWTH: f64 = 2.0;

fn area(set: &Ccg, i: usize) -> f64 {
    set.project(&[2 * i, 2 * i + 1])
        .unwrap()
        .area_bounds(0.02, 64)
        .unwrap()
        .outer
}

/// Node 2's fleet set after 5 slots, and the true state.
fn narrow_set(seed: u64) -> (Ccg, Vec<f64>) {
    let mut setup = SimSetup::drone_paper(Variant::Ccg, seed);
    setup.config.n_max = 1000;
    setup.config.bounds.disturbance = 0.25;
    setup.config.bounds.range_bearing = RangeBearingNoise::symmetric(0.01, 5f64.to_radians());
    setup.noise = setup.config.bounds.range_bearing;
    setup.disturbance = 0.25;
    let mut fleet = SimFleet::new(setup).unwrap();
    for _ in 0..5 {
        fleet.step().unwrap();
    }
    let set = fleet.node(0, 2).unwrap().fleet_set().clone();
    (set, fleet.truth().into_iter().flatten().collect())
}

#[test]
fn small_budget_reductions_keep_every_vehicle_tight() {
    let options = NdReduceOptions {
        template_directions: fleet_directions(3, 4, 4),
        ..NdReduceOptions::default()
    };
    let mut worst: f64 = 0.0;
    for seed in 1..=4 {
        let (set, truth) = narrow_set(seed);
        assert!(set.order() >= 12, "seed {seed}: order {}", set.order());
        let (out, report) = reduce_outer_report(&set, 6, &options).unwrap();
        assert!(out.order() <= 6);
        assert!(report.template_only && !report.fallback_box, "{report:?}");
        assert!(report.planar_facets >= 9, "{report:?}");
        // An outer bound: the truth stays in, supports do not shrink.
        assert!(!matches!(
            out.contains_point(&truth).unwrap(),
            ccg_core::Containment::Outside
        ));
        let mut rng = StdRng::seed_from_u64(100 + seed);
        for _ in 0..20 {
            let mut d: Vec<f64> = (0..6).map(|_| rng.random_range(-1.0..1.0)).collect();
            let norm = d.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-12);
            d.iter_mut().for_each(|v| *v /= norm);
            let inner = set.support(&d).unwrap().estimate;
            assert!(out.support(&d).unwrap().upper >= inner - 1e-7 * (1.0 + inner.abs()));
        }
        for i in 0..3 {
            let growth = area(&out, i) / area(&set, i);
            worst = worst.max(growth);
            assert!(
                growth <= MAX_GROWTH,
                "seed {seed}, vehicle {i}: area ×{growth:.2} in one reduction"
            );
        }
    }
    eprintln!("largest growth of a vehicle's area in one reduction: ×{worst:.3}");
}
