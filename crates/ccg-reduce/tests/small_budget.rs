//! Reductions to a small order must not blow up any vehicle's set (issue 12,
//! defect 4, last bullet: with `n_max = 6` on three vehicles, `Combined` kept
//! only 9 of the 12 box faces and the last vehicle's own set grew by up to
//! ×1700 in one reduction).
//!
//! Observer-like sets of three vehicles, receiver 2 with a thin own sector
//! (range ±0.01 m, bearing ±5° at about 7 m: 0.6 m × 0.02 m at an arbitrary
//! angle), reduced to order 6 with the observer's template directions.

use ccg_core::Ccg;
use ccg_reduce::nd::synthetic::{
    ObserverLikeConfig, SplitMix, observer_like, range_bearing, selector,
};
use ccg_reduce::nd::{NdReduceOptions, fleet_directions, reduce_outer_report};

/// Largest accepted growth of a vehicle's projected area in one reduction.
/// Measured: at most ×1.5 on these sets (×3–×12 with fixed template directions
/// only, ×1700 before the fix on the drone runs).
const MAX_GROWTH: f64 = 2.0;

fn area(set: &Ccg, i: usize) -> f64 {
    set.project(&[2 * i, 2 * i + 1])
        .unwrap()
        .area_bounds(0.02, 64)
        .unwrap()
        .outer
}

fn narrow_set(seed: u64) -> (Ccg, Vec<f64>) {
    let cfg = ObserverLikeConfig {
        n_vehicles: 3,
        steps: 5,
        receiver: 2,
        gps: false,
        w: 0.25,
        bearing_noise: 5f64.to_radians(),
        seed,
        ..Default::default()
    };
    let s = observer_like(&cfg).unwrap();
    // The receiver's own camera: a thin sector around its true position.
    let p = [s.truth[4], s.truth[5]];
    let rho = p[0].hypot(p[1]);
    let mut rng = SplitMix::new(seed);
    let (vr, vb) = (rng.uniform(-0.01, 0.01), rng.uniform(-0.087, 0.087));
    let alpha = p[1].atan2(p[0]) + vb;
    let b = 5f64.to_radians();
    let y = range_bearing((rho + vr - 0.01, rho + vr + 0.01), (alpha - b, alpha + b)).unwrap();
    let set = s.set.intersect_mapped(selector(3, 2).as_ref(), &y).unwrap();
    (set, s.truth)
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
        let mut rng = SplitMix::new(100 + seed);
        for _ in 0..20 {
            let d = rng.direction(6);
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
