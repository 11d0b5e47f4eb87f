//! The Scott reductions use the order budget asked for and stay tight on
//! the small polygons and polytopes of CORA's reduction test
//! (`testFlaky_conZonotope_reduce`: the hull of 100 uniform points, written
//! as a constrained zonotope by [Scott16, Thm. 1]).
//!
//! Measured on these sets before the rounding residuals were absorbed into
//! inflated box columns (`nd::absorb`): every residual row of `G` cost a
//! padding generator, so each reduction made two extra heuristic
//! eliminations; reducing a 10-gon from order 6 to 5 gave a support excess
//! of `8·10⁻²` instead of `2·10⁻⁸`, a 3-D polytope from order 5 to 4 `0.6–1.0`
//! instead of `4·10⁻⁹`, and order-3 requests on 2-D polygons came back with
//! order 2. The thresholds below sit between the two.
#![allow(clippy::unwrap_used, unreachable_pub)]

use ccg_core::faer::Mat;
use ccg_core::{Ccg, SupportSolver};
use ccg_reduce::nd::{NdMethod, NdReduceOptions, reduce_outer};

/// A small deterministic generator (64-bit LCG), uniform in `[0, 1)`.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// CORA's 2-D recipe: the convex hull of 100 uniform points in the unit
/// square (monotone chain), as `{x : Hx ≤ k}`, and its vertices.
fn cora_polygon(seed: u64) -> (Mat<f64>, Vec<f64>, Vec<[f64; 2]>) {
    let mut r = Lcg(seed);
    let mut p: Vec<[f64; 2]> = (0..100).map(|_| [r.next(), r.next()]).collect();
    p.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let pts: Vec<[f64; 2]> = if pass == 0 {
            p.clone()
        } else {
            p.iter().rev().copied().collect()
        };
        for q in pts {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    let m = hull.len();
    let mut h = Mat::zeros(m, 2);
    let mut k = vec![0.0; m];
    for i in 0..m {
        let (a, b) = (hull[i], hull[(i + 1) % m]);
        h[(i, 0)] = b[1] - a[1];
        h[(i, 1)] = a[0] - b[0];
        k[i] = h[(i, 0)] * a[0] + h[(i, 1)] * a[1];
    }
    (h, k, hull)
}

/// A 3-D polytope: ten random unit normals at offsets in `[0.3, 0.5]`.
fn polytope3(seed: u64) -> (Mat<f64>, Vec<f64>) {
    let mut r = Lcg(seed);
    let m = 10;
    let mut h = Mat::zeros(m, 3);
    let mut k = vec![0.0; m];
    for i in 0..m {
        let d: Vec<f64> = (0..3).map(|_| 2.0 * r.next() - 1.0).collect();
        let norm = d.iter().map(|v| v * v).sum::<f64>().sqrt();
        for j in 0..3 {
            h[(i, j)] = d[j] / norm;
        }
        k[i] = 0.3 + 0.2 * r.next();
    }
    (h, k)
}

/// Largest support excess of `y` over `x` relative to the width of `x`,
/// over 200 fixed directions, with both values certified upper bounds.
fn excess(x: &Ccg, y: &Ccg) -> f64 {
    let n = x.dim();
    let (mut sx, mut sy) = (
        SupportSolver::new(x).unwrap(),
        SupportSolver::new(y).unwrap(),
    );
    let mut r = Lcg(99);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let d: Vec<f64> = (0..n).map(|_| 2.0 * r.next() - 1.0).collect();
        let md: Vec<f64> = d.iter().map(|v| -v).collect();
        let (hx, hxm) = (sx.support(&d).unwrap(), sx.support(&md).unwrap());
        let hy = sy.support(&d).unwrap();
        // Sound: the reduction contains the set (up to solver tolerance).
        assert!(
            hy.upper >= hx.estimate - 1e-7 * (1.0 + hx.estimate.abs()),
            "{hy:?} < {hx:?}"
        );
        worst = worst.max((hy.upper - hx.upper) / (hx.upper + hxm.upper));
    }
    worst
}

fn options(method: NdMethod) -> NdReduceOptions {
    NdReduceOptions {
        method,
        ..Default::default()
    }
}

const SCOTT: [NdMethod; 2] = [NdMethod::ScottGirard, NdMethod::ScottCombastel];

#[test]
fn cora_polygons_one_order_down_stay_tight() {
    // Seeds whose polygons are decagons: order 6 in Thm. 1 form.
    for seed in [2, 4] {
        let (h, k, _) = cora_polygon(seed);
        assert_eq!(h.nrows(), 10);
        let x = Ccg::from_halfspaces(h.as_ref(), &k, None).unwrap();
        assert_eq!(x.order(), 6);
        for method in SCOTT {
            let y = reduce_outer(&x, 5, &options(method)).unwrap();
            assert_eq!(y.order(), 5, "{method:?} seed {seed}");
            let e = excess(&x, &y);
            assert!(e <= 1e-6, "{method:?} seed {seed}: excess {e:.3e}");
        }
    }
}

#[test]
fn cora_polytopes_in_3d_one_order_down_stay_tight() {
    for seed in 1..=3 {
        let (h, k) = polytope3(seed);
        let x = Ccg::from_halfspaces(h.as_ref(), &k, None).unwrap();
        assert_eq!(x.order(), 5);
        for method in SCOTT {
            let y = reduce_outer(&x, 4, &options(method)).unwrap();
            assert_eq!(y.order(), 4, "{method:?} seed {seed}");
            let e = excess(&x, &y);
            assert!(e <= 1e-6, "{method:?} seed {seed}: excess {e:.3e}");
        }
    }
}

/// Sweep: every target order between 2 and the input's on twelve polygons and
/// six polytopes is met exactly (the budget is used), and every vertex of
/// each polygon stays inside its reduction.
#[test]
fn cora_sets_sweep_uses_the_order_asked_for() {
    let mut worst: f64 = 0.0;
    for seed in 1..=12 {
        let (h, k, vertices) = cora_polygon(seed);
        let x = Ccg::from_halfspaces(h.as_ref(), &k, None).unwrap();
        for target in 2..x.order() {
            for method in SCOTT {
                let y = reduce_outer(&x, target, &options(method)).unwrap();
                assert_eq!(y.order(), target, "{method:?} seed {seed}");
                let mut s = SupportSolver::new(&y).unwrap();
                for t in 0..16 {
                    let a = std::f64::consts::PI * t as f64 / 8.0;
                    let d = [a.cos(), a.sin()];
                    let hy = s.support(&d).unwrap().upper;
                    let best = vertices
                        .iter()
                        .map(|v| d[0] * v[0] + d[1] * v[1])
                        .fold(f64::NEG_INFINITY, f64::max);
                    assert!(hy >= best - 1e-9, "{method:?} seed {seed}: {hy} < {best}");
                }
                worst = worst.max(excess(&x, &y));
            }
        }
    }
    for seed in 1..=6 {
        let (h, k) = polytope3(seed);
        let x = Ccg::from_halfspaces(h.as_ref(), &k, None).unwrap();
        for target in 2..x.order() {
            for method in SCOTT {
                let y = reduce_outer(&x, target, &options(method)).unwrap();
                assert_eq!(y.order(), target, "{method:?} seed {seed}");
                worst = worst.max(excess(&x, &y));
            }
        }
    }
    println!("worst relative support excess over the sweep: {worst:.3e}");
}

/// The lifted generator reduction (many generators, few constraints) with
/// Girard's sort: an order-3 request used to stop at order 2 when its first
/// larger internal budget overshot.
#[test]
fn lifted_reduction_uses_the_order_asked_for() {
    for seed in 1..=3u64 {
        let mut r = Lcg(seed * 7 + 3);
        let g = Mat::from_fn(3, 14, |_, _| 2.0 * r.next() - 1.0);
        let mut x = Ccg::zonotope(g.as_ref(), &[0.0; 3]).unwrap();
        for _ in 0..3 {
            let d: Vec<f64> = (0..3).map(|_| 2.0 * r.next() - 1.0).collect();
            x = x.intersect_halfspace(&d, 0.5 + r.next()).unwrap();
        }
        let e = Mat::from_fn(3, 3, |i, j| if i == j { 0.3 } else { 0.05 });
        x = x
            .minkowski_sum(&Ccg::ellipsoid(e.as_ref(), &[0.1, 0.0, 0.0]).unwrap())
            .unwrap();
        let y = reduce_outer(&x, 3, &options(NdMethod::ScottGirard)).unwrap();
        assert_eq!(y.order(), 3, "seed {seed}");
        let e = excess(&x, &y);
        assert!(e.is_finite(), "seed {seed}");
    }
}
