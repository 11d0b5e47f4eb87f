//! The fleet-set reduction must not make the CCG observer's own sets larger
//! than the CZ observer's (soundness review of 2026-12-15).
//!
//! Configuration: the stored case `drone-narrow.toml`, on single integrators —
//! the drone experiment with `n_max = 6`, bearing noise ±5° and disturbance
//! 0.25 in both the observer's bounds and the truth, the CZ observer as a
//! shadow fleet (same truth, same measurements, the CCG fleet's inputs).
//!
//! Each CCG measurement set lies inside its CZ counterpart, so only the
//! approximations can reverse the order: the reduction `reduce_outer` (every
//! slot or two with `n_max = 6`) and the broadcast hexagon. Before the fix,
//! `NdMethod::Combined` truncated its `2n = 12` box faces to the 9 that fit in a
//! quarter of the budget `B = 36`, so the last vehicle's coordinates were bounded
//! only by the starved Scott part: its own set grew by up to ×1700 in one
//! reduction, and CCG/CZ reached ×210–×1136 on agent 3 (seeds 2006, 2010 of the
//! scenario runner). With small budgets the reduction is now a template polytope
//! whose facets include adaptive polygons of every vehicle's projection.
#![allow(clippy::unwrap_used, unreachable_pub)]

use std::time::Instant;

use ccg_core::measure::RangeBearingNoise;
use coopnav::Variant;
use coopnav_sim::{SimFleet, SimSetup};

/// The stated bound: on every agent-slot with `k ≥ 4`, the CCG own-set area
/// (certified outer bound) is at most this factor times the CZ one. Measured
/// after the fix: at most 0.96 over seeds 2006, 2010, 2020 of the scenario
/// runner (drone dynamics) and at most 0.962 here (3 seeds × 17 slots × 3
/// agents; run with `--nocapture` for the table); before it, up to ×1136
/// there and ×7.1 here (seed 2006, k = 6, agent 2).
const MAX_CCG_OVER_CZ: f64 = 1.5;

fn drone_narrow(seed: u64) -> SimSetup {
    let mut setup = SimSetup::drone_paper(Variant::Ccg, seed);
    let c = &mut setup.config;
    c.n_max = 6;
    c.bounds.disturbance = 0.25;
    c.bounds.range_bearing = RangeBearingNoise::symmetric(0.01, 5f64.to_radians());
    c.initial_guess = vec![[20.0 / 3.0, 0.0], [-10.0 / 3.0, -5.0], [-10.0 / 3.0, 5.0]];
    c.initial_radius = vec![5.0; 3];
    setup.noise = setup.config.bounds.range_bearing;
    setup.disturbance = 0.25;
    setup.truth = vec![[8.0, 1.0], [-2.0, -6.5], [-4.5, 6.0]];
    setup.shadows = vec![Variant::ConstrainedZonotope];
    setup
}

/// Certified outer area of node `i`'s own-position set in fleet `f`.
fn own_area(fleet: &SimFleet, f: usize, i: usize) -> f64 {
    let node = fleet.node(f, i).expect("node running");
    node.position_set(i)
        .unwrap()
        .area_bounds(0.05, 32)
        .unwrap()
        .outer
}

#[test]
fn ccg_own_sets_stay_within_cz_on_drone_narrow() {
    let start = Instant::now();
    let mut worst = (0.0_f64, 0, 0, 0);
    for seed in [2006, 2010, 2020] {
        let mut fleet = SimFleet::new(drone_narrow(seed)).unwrap();
        let mut means = [[0.0_f64; 3]; 2];
        let mut count = 0.0;
        for _ in 0..20 {
            fleet.step().unwrap();
            let k = fleet.slot();
            assert!(fleet.all_contain_truth().unwrap(), "seed {seed} k {k}");
            if k < 4 {
                continue;
            }
            count += 1.0;
            for i in 0..3 {
                let (ccg, cz) = (own_area(&fleet, 0, i), own_area(&fleet, 1, i));
                means[0][i] += ccg;
                means[1][i] += cz;
                let ratio = ccg / cz;
                if ratio > worst.0 {
                    worst = (ratio, seed, k, i + 1);
                }
                assert!(
                    ratio <= MAX_CCG_OVER_CZ,
                    "seed {seed}, k = {k}, agent {}: CCG {ccg:.4} m² vs CZ {cz:.4} m² (×{ratio:.2})",
                    i + 1
                );
            }
        }
        for i in 0..3 {
            eprintln!(
                "seed {seed} agent {}: mean own area CCG {:.4} m², CZ {:.4} m²",
                i + 1,
                means[0][i] / count,
                means[1][i] / count
            );
        }
        let faults: usize = fleet.live_nodes(0).map(|(_, n)| n.faults().total()).sum();
        assert_eq!(faults, 0, "seed {seed}: consistent bounds give no fault");
    }
    eprintln!(
        "largest CCG/CZ own-area ratio ×{:.3} (seed {}, k = {}, agent {}); {:.1} s",
        worst.0,
        worst.1,
        worst.2,
        worst.3,
        start.elapsed().as_secs_f64()
    );
}
