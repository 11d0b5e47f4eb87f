//! Pivot growth in the reduction's constraint eliminations.
//!
//! Found while measuring the real-time settings (2026-12-16): the paper's AUV
//! fleet (`SimSetup::auv_paper`, seed 1) at working order 15, template share
//! 0.5 and a broadcast polygon of 8 → 16 directions. In slot 41 node 1 reduced
//! its fleet set from order 32 to 14, and its own set's certified area went
//! from 0.45 m² to 6.7·10²¹ m²; 36 skipped updates followed. A chain of
//! Scott eliminations through pivots that were tiny against the rest of
//! their rows had grown entries of `G`, `A` and `b` to 10¹⁶ and the range of
//! a row to 10⁸⁰. The set was still an outer bound, but no certified support
//! on it was tight. The stored case is that reduction's input.
//!
//! Fixed at two depths: a pivot must hold a share of its row's largest
//! scaled entry (`PIVOT_SHARE`), and a `Combined` result whose entries grew
//! by more than 10⁸ is replaced by the template polytope of its certified
//! facets (`NdReduceReport::degraded_fallback`).
#![allow(clippy::unwrap_used, unreachable_pub)]

use ccg_core::Ccg;
use ccg_reduce::nd::{NdReduceOptions, reduce_outer_report};
use coopnav::Variant;
use coopnav::fleet_directions;
use coopnav_sim::{SimFleet, SimSetup};

fn stored_case() -> Ccg {
    let text = include_str!("cases/pivot-growth-auv-k41.json");
    serde_json::from_str(text).expect("the stored case parses")
}

fn max_entry(set: &Ccg) -> f64 {
    let mut v = 0.0_f64;
    for m in [set.g(), set.a()] {
        for j in 0..m.ncols() {
            for i in 0..m.nrows() {
                v = v.max(m[(i, j)].abs());
            }
        }
    }
    set.b().iter().chain(set.c()).fold(v, |a, x| a.max(x.abs()))
}

#[test]
fn the_stored_reduction_stays_tight_and_outer() {
    let set = stored_case();
    assert_eq!((set.n_generators(), set.n_constraints()), (255, 170));
    let options = NdReduceOptions {
        template_directions: fleet_directions(4, 4, 4),
        combined_template_fraction: 0.5,
        ..NdReduceOptions::default()
    };
    let (reduced, report) = reduce_outer_report(&set, 15, &options).expect("reduces");
    assert!(reduced.order() <= 15, "{report:?}");
    assert!(
        max_entry(&reduced) <= 1e6 * max_entry(&set),
        "entries grew: {} against {}",
        max_entry(&reduced),
        max_entry(&set)
    );
    // Tight: every vehicle's own set grows by at most half (before: ×10²²).
    for i in 0..4 {
        let before = set.project(&[2 * i, 2 * i + 1]).unwrap();
        let after = reduced.project(&[2 * i, 2 * i + 1]).unwrap();
        let a0 = before.area_bounds(0.05, 32).unwrap();
        let a1 = after.area_bounds(0.05, 32).unwrap();
        assert!(
            a1.outer <= 1.5 * a0.outer,
            "vehicle {i}: {} → {} m² ({report:?})",
            a0.outer,
            a1.outer
        );
        // Outer: the reduced area bounds cannot lie below the original's.
        assert!(a1.outer >= a0.inner * (1.0 - 1e-9), "vehicle {i}");
    }
    // Outer in every direction: the reduced set's certified support is at
    // least the original's primal estimate.
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    for _ in 0..24 {
        let d: Vec<f64> = (0..8)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
            })
            .collect();
        let inner = set.support(&d).unwrap().estimate;
        let outer = reduced.support(&d).unwrap().upper;
        assert!(
            outer >= inner - 1e-7 * (1.0 + inner.abs()),
            "{outer} < {inner}"
        );
    }
}

#[test]
fn threads_do_not_change_the_reduction() {
    let set = stored_case();
    let mut options = NdReduceOptions {
        template_directions: fleet_directions(4, 4, 4),
        combined_template_fraction: 0.5,
        ..NdReduceOptions::default()
    };
    let (one, _) = reduce_outer_report(&set, 15, &options).unwrap();
    options.threads = 3;
    let (three, _) = reduce_outer_report(&set, 15, &options).unwrap();
    let bits = |s: &Ccg| serde_json::to_string(s).unwrap();
    assert_eq!(bits(&one), bits(&three));
}

#[test]
fn the_fleet_that_met_it_keeps_its_sets_small() {
    let mut setup = SimSetup::auv_paper(Variant::Ccg, 1);
    setup.config = setup.config.with_working_order(15);
    setup.config.reduction.template_fraction = 0.5;
    setup.config.polygon.initial_directions = 8;
    setup.config.polygon.max_directions = 16;
    setup.threads = 1;
    let mut fleet = SimFleet::new(setup).unwrap();
    let mut faults = 0;
    for _ in 0..42 {
        let report = fleet.step().unwrap();
        for out in report.observer(0).map(|r| &r.output) {
            faults += out
                .events
                .iter()
                .filter(|e| matches!(e, coopnav::NodeEvent::Fault { .. }))
                .count();
        }
        assert!(fleet.all_contain_truth().unwrap());
    }
    assert_eq!(faults, 0, "skipped updates with consistent data");
    for (i, node) in fleet.live_nodes(0) {
        let area = node
            .position_set(i)
            .unwrap()
            .area_bounds(0.05, 32)
            .unwrap()
            .outer;
        assert!(area < 10.0, "node {i}: own set {area} m² at k = 42");
    }
}
