//! n-D order reduction: soundness (outer bounds), order targets, exactness.

use ccg_core::faer::Mat;
use ccg_core::{Ccg, Containment, SupportSolver};
use ccg_reduce::nd::synthetic::{ObserverLikeConfig, SplitMix, observer_like};
use ccg_reduce::{
    NdMethod, NdReduceOptions, fleet_directions, reduce_outer_report, simplify_exact,
};

const METHODS: [NdMethod; 4] = [
    NdMethod::ScottGirard,
    NdMethod::ScottCombastel,
    NdMethod::TemplatePolytope,
    NdMethod::Combined,
];

#[test]
#[ignore]
fn report_observer_like() {
    let frac: f64 = std::env::var("FRAC")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.25);
    let norm = std::env::var("NORM").map(|v| v != "0").unwrap_or(true);
    for (nv, steps, target) in [(3usize, 12usize, 20usize), (4, 20, 28), (3, 12, 8)] {
        let cfg = ObserverLikeConfig {
            n_vehicles: nv,
            steps,
            ..Default::default()
        };
        let s = observer_like(&cfg).unwrap();
        let x = &s.set;
        println!(
            "N={nv} steps={steps}: n_g={} n_c={} order={}",
            x.n_generators(),
            x.n_constraints(),
            x.order()
        );
        let mut rng = SplitMix::new(7);
        let dirs: Vec<Vec<f64>> = (0..30).map(|_| rng.direction(x.dim())).collect();
        let mut sx = SupportSolver::new(x).unwrap();
        let hx: Vec<(f64, f64)> = dirs
            .iter()
            .map(|d| {
                let neg: Vec<f64> = d.iter().map(|v| -v).collect();
                (
                    sx.support(d).unwrap().upper,
                    sx.support(&neg).unwrap().upper,
                )
            })
            .collect();
        for m in METHODS {
            let opts = NdReduceOptions {
                method: m,
                template_directions: fleet_directions(nv, 4, 4),
                constraint_fraction: frac,
                normalize_lifted_rows: norm,
                ..Default::default()
            };
            let t = std::time::Instant::now();
            let (y, rep) = reduce_outer_report(x, target, &opts).unwrap();
            let dt = t.elapsed();
            let mut sy = SupportSolver::new(&y).unwrap();
            let mut ratio = 0.0;
            for (d, (hp, hm)) in dirs.iter().zip(&hx) {
                let neg: Vec<f64> = d.iter().map(|v| -v).collect();
                let w = sy.support(d).unwrap().upper + sy.support(&neg).unwrap().upper;
                ratio += w / (hp + hm);
            }
            println!(
                "  {m:?}: {:?} order {} ng {} nc {} width ratio {:.3} {rep:?}",
                dt,
                y.order(),
                y.n_generators(),
                y.n_constraints(),
                ratio / dirs.len() as f64
            );
        }
    }
}
