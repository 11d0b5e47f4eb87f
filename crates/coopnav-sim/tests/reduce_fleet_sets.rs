//! `ccg_reduce::nd::reduce_outer` on the observer's own fleet sets `X_k`,
//! taken from the fleet harness (`coopnav_sim`): every method keeps the
//! true fleet state and is an outer bound meeting the order target, and
//! Scott's elimination keeps ℓ2 blocks. (`ccg-reduce` knows no fleets: its
//! own tests use random sets.)
#![allow(clippy::unwrap_used, unreachable_pub)]

use ccg_core::{Block, Ccg, Containment, SupportSolver};
use ccg_reduce::nd::{NdMethod, NdReduceOptions, reduce_outer, reduce_outer_report};
use coopnav::{Variant, fleet_directions};
use coopnav_sim::{SimFleet, SimSetup};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};

const METHODS: [NdMethod; 4] = [
    NdMethod::ScottGirard,
    NdMethod::ScottCombastel,
    NdMethod::TemplatePolytope,
    NdMethod::Combined,
];

/// A fleet set and the true fleet state at the same slot.
struct FleetSet {
    set: Ccg,
    truth: Vec<f64>,
    n_vehicles: usize,
}

/// Runs `setup` until node `node`'s fleet set has order `≥ order` (at most
/// `max_slots` slots) and returns that set with the truth. The setups'
/// `n_max` must be large enough that the node has not reduced it yet.
fn fleet_set(setup: SimSetup, node: usize, order: usize, max_slots: usize) -> FleetSet {
    let n_vehicles = setup.config.n_vehicles;
    assert!(
        order < 2 * setup.config.n_max,
        "the node would reduce first"
    );
    let mut fleet = SimFleet::new(setup).unwrap();
    for _ in 0..max_slots {
        fleet.step().unwrap();
        let set = fleet.node(0, node).unwrap().fleet_set();
        if set.order() >= order {
            return FleetSet {
                set: set.clone(),
                truth: fleet.truth().iter().flatten().copied().collect(),
                n_vehicles,
            };
        }
    }
    panic!("order {order} not reached in {max_slots} slots");
}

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

/// `h_outer(d).upper ≥ h_inner(d).estimate − tol` for `k` random directions.
fn assert_outer(inner: &Ccg, outer: &Ccg, seed: u64, k: usize, what: &str) {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut si = SupportSolver::new(inner).unwrap();
    let mut so = SupportSolver::new(outer).unwrap();
    for _ in 0..k {
        let d = direction(&mut rng, inner.dim());
        let hi = si.support(&d).unwrap();
        let ho = so.support(&d).unwrap();
        let tol = 1e-6 * (1.0 + hi.estimate.abs());
        assert!(
            ho.upper >= hi.estimate - tol,
            "{what}: h_reduced(d) = {} < h_original(d) = {} (d = {d:?})",
            ho.upper,
            hi.estimate
        );
    }
}

fn assert_not_outside(set: &Ccg, p: &[f64], what: &str) {
    let verdict = set.contains_point(p).unwrap();
    assert!(
        !matches!(verdict, Containment::Outside),
        "{what}: point {p:?} of the original is certified outside the reduction"
    );
}

#[test]
fn fleet_sets_keep_the_truth() {
    // Drones (N = 3, no GPS) and AUVs (N = 4, node 0 with GPS), each run to
    // order ≥ 24 (below their trigger 2 n_max), then halved.
    let cases = [
        ("drones", SimSetup::drone_paper(Variant::Ccg, 3)),
        ("AUVs", SimSetup::auv_paper(Variant::Ccg, 3)),
    ];
    for (name, setup) in cases {
        let s = fleet_set(setup, 0, 24, 40);
        assert_not_outside(&s.set, &s.truth, &format!("{name}: fleet set"));
        let target = s.set.order() / 2;
        for method in METHODS {
            let options = NdReduceOptions {
                method,
                template_directions: fleet_directions(s.n_vehicles, 4, 4),
                ..NdReduceOptions::default()
            };
            let (y, report) = reduce_outer_report(&s.set, target, &options).unwrap();
            let what = format!("{name}, {method:?} {report:?}");
            assert!(y.order() <= target, "{what}");
            assert_not_outside(&y, &s.truth, &what);
            assert_outer(&s.set, &y, 3, 6, &what);
        }
    }
}

#[test]
fn scott_keeps_l2_blocks_and_sets_within_target_are_untouched() {
    // Two AUVs (the leader with GPS): range–bearing CCGs and GPS discs give
    // the fleet set ℓ2 blocks. Order ≥ 10, so that the mild reduction below
    // stays above the small-budget threshold (order 8), where `Combined`
    // switches to template polytopes.
    let s = fleet_set(SimSetup::circle(2, Variant::Ccg, 1), 0, 10, 30);
    let same = reduce_outer(&s.set, s.set.order(), &NdReduceOptions::default()).unwrap();
    assert_eq!(same, s.set);
    // A mild reduction keeps some ℓ2 (disc) blocks as they are.
    let y = reduce_outer(&s.set, s.set.order() - 1, &NdReduceOptions::default()).unwrap();
    assert!(
        y.blocks().iter().any(|b| matches!(b, Block::L2(_))),
        "{:?}",
        y.blocks()
    );
}
