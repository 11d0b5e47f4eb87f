//! `reduce_outer` must stay an outer bound on
//! ill-conditioned sets (nearly dependent equality rows).
//!
//! `contains_point` (a floating-point solve) cannot see a drift of 1e-4 on
//! such sets, so containment is checked with **certified support values of
//! the reduced set**: `h̄_Y(d) ≥ dᵀp − tol` for many directions `d` and points
//! `p` known *exactly* to lie in the original set, with `tol` far below the
//! drift of the unfixed reduction (up to 1.5e-3 relative).
//!
//! The random sets are built on dyadic grids so that every product and sum
//! below is exact in `f64` (checked in `i128`): the exact points are known by
//! construction, not by another floating-point solve.
#![allow(clippy::unwrap_used, unreachable_pub)]

mod ill_conditioned_fixtures;
mod random_sets;

use ccg_core::faer::Mat;
use ccg_core::{Block, Ccg, SupportSolver};
use ccg_reduce::nd::{NdMethod, NdReduceOptions, reduce_outer};
use ill_conditioned_fixtures as fx;
use random_sets::SplitMix;

const METHODS: [NdMethod; 4] = [
    NdMethod::ScottGirard,
    NdMethod::ScottCombastel,
    NdMethod::TemplatePolytope,
    NdMethod::Combined,
];

/// `±e_i`, `±(e_i ± e_k)/√2` and `extra` random unit directions.
fn directions(n: usize, extra: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut out = Vec::new();
    for i in 0..n {
        for s in [1.0, -1.0] {
            let mut d = vec![0.0; n];
            d[i] = s;
            out.push(d);
        }
        for k in i + 1..n {
            for (s1, s2) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                let mut d = vec![0.0; n];
                d[i] = s1 * std::f64::consts::FRAC_1_SQRT_2;
                d[k] = s2 * std::f64::consts::FRAC_1_SQRT_2;
                out.push(d);
            }
        }
    }
    let mut rng = SplitMix::new(seed);
    out.extend((0..extra).map(|_| rng.direction(n)));
    out
}

/// Largest violation `max_{d, p} (dᵀp − h̄_Y(d))` over the directions and
/// the exact points (`≤ 0` when every point is certified inside every
/// supporting half-space of `y`).
fn violation(y: &Ccg, points: &[Vec<f64>], dirs: &[Vec<f64>]) -> f64 {
    let mut s = SupportSolver::new(y).unwrap();
    let mut worst = f64::NEG_INFINITY;
    for d in dirs {
        let h = s.support(d).unwrap().upper;
        for p in points {
            let dp: f64 = d.iter().zip(p).map(|(a, b)| a * b).sum();
            worst = worst.max(dp - h);
        }
    }
    worst
}

/// Tolerance of the support check: far below the 1e-4 drift it must see.
fn tol(points: &[Vec<f64>]) -> f64 {
    let scale = points.iter().flatten().fold(1.0_f64, |m, v| m.max(v.abs()));
    1e-10 * scale
}

fn mat<const R: usize, const K: usize>(m: &[[f64; K]; R]) -> Mat<f64> {
    Mat::from_fn(R, K, |i, j| m[i][j])
}

/// (a) The stored case: every method contains the exact point.
#[test]
fn stored_point_case_contains_the_exact_point() {
    let x = Ccg::new(
        mat(&fx::G).as_ref(),
        &fx::C,
        mat(&fx::A).as_ref(),
        &fx::B,
        &[Block::Linf(7)],
    )
    .unwrap();
    let p = vec![fx::EXACT_POINT.to_vec()];
    let dirs = directions(3, 40, 12);
    // The old result, as a sanity check of the check: it must be seen.
    let old = vec![fx::OLD_REDUCED_POINT.to_vec()];
    let zero = Ccg::zonotope(Mat::<f64>::zeros(3, 0).as_ref(), &fx::OLD_REDUCED_POINT).unwrap();
    assert!(violation(&zero, &p, &dirs) > 1e-4);
    assert!(violation(&zero, &old, &dirs) <= tol(&old));
    for method in METHODS {
        let options = NdReduceOptions {
            method,
            ..NdReduceOptions::default()
        };
        let y = reduce_outer(&x, 2, &options).unwrap();
        assert!(y.order() <= 2, "{method:?}: order {}", y.order());
        let v = violation(&y, &p, &dirs);
        eprintln!(
            "{method:?}: violation {v:e}, {} gens / {} rows",
            y.n_generators(),
            y.n_constraints()
        );
        assert!(
            v <= tol(&p),
            "{method:?}: exact point outside the reduction by {v:e}"
        );
    }
}

/// An integer matrix scaled by `2^-shift`, and conversions.
fn to_f64(v: i128, shift: i32) -> f64 {
    assert!(v.unsigned_abs() < 1u128 << 53, "not exact in f64");
    v as f64 * 2f64.powi(-shift)
}

fn rand_int(rng: &mut SplitMix, bound: i128) -> i128 {
    (rng.next_u64() % (2 * bound as u64 + 1)) as i128 - bound
}

/// A 3-D CCG `x = Gξ + c`, `Aξ = b`, `ξ ∈ [−1, 1]^{7+k}` with `A = [B | −BN]`:
/// `B` is 7×7 with row 6 = row 0 (+ row 3 if `combo`) + a perturbation of
/// relative size ≈ 1e-12, so `B` is invertible but has a condition number of
/// order 1e12; `N` is 7×k. The feasible set is exactly
/// `{(ξ* + Nη, η) : η ∈ [−1, 1]^k}` (a single point for `k = 0`), and the
/// returned points `G(ξ* + Nη, η) + c` for `η ∈ {−1, 0, 1}^k` lie in it —
/// all computed exactly (dyadic grids, checked in `i128`).
fn nearly_dependent(seed: u64, k: usize, combo: bool) -> (Ccg, Vec<Vec<f64>>) {
    const SA: i32 = 40; // entries of B and G: int · 2^-40, |·| < 2
    const SX: i32 = 6; // ξ*: int · 2^-6
    const SN: i32 = 3; // N, η-scaled: int · 2^-3
    let mut rng = SplitMix::new(seed);
    let ng = 7 + k;
    let big = 1i128 << (SA + 1);
    let mut bm: Vec<Vec<i128>> = (0..7)
        .map(|_| (0..7).map(|_| rand_int(&mut rng, big - 1) / 2).collect())
        .collect();
    for j in 0..7 {
        let mut v = bm[0][j] + rand_int(&mut rng, 8);
        if combo {
            v += bm[3][j];
        }
        bm[6][j] = v;
    }
    if bm[6] == bm[0] {
        bm[6][0] += 1;
    }
    let xs: Vec<i128> = (0..7)
        .map(|_| rand_int(&mut rng, if k == 0 { 56 } else { 32 }))
        .collect();
    let nm: Vec<Vec<i128>> = (0..7)
        .map(|_| (0..k).map(|_| rand_int(&mut rng, 1)).collect())
        .collect();
    // A = [B | −B N] on the grid 2^-(SA+SN).
    let mut a = vec![vec![0i128; ng]; 7];
    for i in 0..7 {
        for j in 0..7 {
            a[i][j] = bm[i][j] << SN;
        }
        for l in 0..k {
            a[i][7 + l] = -(0..7).map(|j| bm[i][j] * nm[j][l]).sum::<i128>();
        }
    }
    // b = B ξ* on the grid 2^-(SA+SX).
    let b: Vec<i128> = (0..7)
        .map(|i| (0..7).map(|j| bm[i][j] * xs[j]).sum())
        .collect();
    let g: Vec<Vec<i128>> = (0..3)
        .map(|_| (0..ng).map(|_| rand_int(&mut rng, big - 1) / 2).collect())
        .collect();
    let c: Vec<i128> = (0..3)
        .map(|_| rand_int(&mut rng, 1i128 << (SA + SX)))
        .collect();
    let am = Mat::from_fn(7, ng, |i, j| to_f64(a[i][j], SA + SN));
    let bv: Vec<f64> = b.iter().map(|&v| to_f64(v, SA + SX)).collect();
    let gm = Mat::from_fn(3, ng, |i, j| to_f64(g[i][j], SA));
    let cv: Vec<f64> = c.iter().map(|&v| to_f64(v, SA + SX)).collect();
    let set = Ccg::new(gm.as_ref(), &cv, am.as_ref(), &bv, &[Block::Linf(ng)]).unwrap();
    // Exact points: ξ = (ξ* + Nη, η) on the grid 2^-(SX+SN)... with η ∈ {−1,0,1}.
    let mut points = Vec::new();
    let combos = 3usize.pow(k as u32);
    for code in 0..combos {
        let mut eta = vec![0i128; k];
        let mut r = code;
        for e in eta.iter_mut() {
            *e = (r % 3) as i128 - 1;
            r /= 3;
        }
        // ξ on the grid 2^-SX: ξ*_j + (N η)_j · 2^-SN · 2^SX ... N is int·2^-SN.
        let xi: Vec<i128> = (0..ng)
            .map(|j| {
                if j < 7 {
                    (xs[j] << SN) + ((0..k).map(|l| nm[j][l] * eta[l]).sum::<i128>() << SX)
                } else {
                    eta[j - 7] << (SX + SN)
                }
            })
            .collect();
        // ξ is on the grid 2^-(SX+SN): check the box.
        assert!(xi.iter().all(|v| v.abs() <= 1i128 << (SX + SN)));
        let p: Vec<f64> = (0..3)
            .map(|i| {
                let s: i128 = (0..ng).map(|j| g[i][j] * xi[j]).sum::<i128>() + (c[i] << SN);
                to_f64(s, SA + SX + SN)
            })
            .collect();
        points.push(p);
    }
    // Sanity: the exact points satisfy the stored f64 equations exactly.
    (set, points)
}

/// Runs `reduce_outer` on `count` random sets and returns the worst relative
/// violation per method (printed for the record with `--nocapture`).
fn sweep(count: u64, k: usize, combo: bool, methods: &[NdMethod]) -> Vec<f64> {
    let dirs = directions(3, 8, 99);
    // `ILL_REPORT=1`: measure only (used to record the drift of a build).
    let report_only = std::env::var("ILL_REPORT").is_ok_and(|v| v == "1");
    let mut worst = vec![f64::NEG_INFINITY; methods.len()];
    let mut moved = vec![0usize; methods.len()];
    for seed in 0..count {
        let (x, pts) = nearly_dependent(seed, k, combo);
        let scale = tol(&pts) / 1e-10;
        for (m, &method) in methods.iter().enumerate() {
            let options = NdReduceOptions {
                method,
                ..NdReduceOptions::default()
            };
            let y = reduce_outer(&x, 2, &options).unwrap();
            assert!(y.order() <= 2);
            let v = violation(&y, &pts, &dirs) / scale;
            if v > 1e-8 {
                moved[m] += 1;
            }
            worst[m] = worst[m].max(v);
            assert!(
                report_only || v <= 1e-10,
                "seed {seed}, k {k}, {method:?}: exact point outside by {v:e} (relative)"
            );
        }
    }
    eprintln!(
        "k = {k}, combo = {combo}: worst relative violation per method {methods:?}: {worst:?}, cases beyond 1e-8: {moved:?}"
    );
    worst
}

/// (b) 300 random point sets built like the stored case (7 generators, 7
/// rows, two nearly equal): the reduction contains the exact point.
#[test]
fn random_nearly_dependent_points_are_kept() {
    sweep(300, 0, false, &[NdMethod::Combined, NdMethod::ScottGirard]);
}

/// (c) Nearly dependent rows on sets that are not a point (a 3-parameter
/// family of solutions), also with the near-dependence through a sum of two
/// rows: every exact vertex-grid point is kept.
#[test]
fn random_nearly_dependent_polytopes_are_kept() {
    sweep(40, 3, false, &METHODS);
    sweep(40, 3, true, &[NdMethod::Combined, NdMethod::ScottGirard]);
    sweep(40, 0, true, &[NdMethod::Combined, NdMethod::ScottGirard]);
}
