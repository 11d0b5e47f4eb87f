//! `simplify_exact` on sets with second-order-cone and orthant blocks: never
//! `Unbounded`, and exact.
//!
//! Before the residuals of a substitution were taken exactly, an exact
//! elimination whose pivot row held a coordinate without a finite bound (an
//! orthant or cone coordinate that interval propagation cannot bound) gave
//! every row of `G` it touched an infinite rounding residual, and
//! `simplify_exact` failed with `Unbounded` on bounded sets whose certified
//! interval hull is finite; constraint rows so touched were silently dropped.
#![allow(clippy::unwrap_used, unreachable_pub)]

use ccg_core::faer::{Mat, mat};
use ccg_core::testkit::{Witnessed, random_direction, random_witnessed};
use ccg_core::{Block, Ccg, Containment, SupportSolver};
use ccg_reduce::ReduceError;
use ccg_reduce::nd::simplify_exact;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

/// `{(s + b, u₁) : s − t = 0.1, t + u₁ + u₂ = 1, t − u₁ − u₂ = 1, s ≥ 0,
/// ‖(u₁, u₂)‖ ≤ t, |b| ≤ 1}`: `t = 1`, `s = 1.1`, `u₂ = −u₁`, so the set is
/// `[0.1, 2.1] × [−1/√2, 1/√2]`. Interval propagation bounds none of `s`,
/// `t`, `u`; the orthant bound of `s` is implied (`s = 0.1 + t`), and its
/// elimination substitutes `t` into the first row of `G`.
fn cone_segment() -> Ccg {
    let g = Mat::from_fn(2, 5, |i, j| match (i, j) {
        (0, 0) | (0, 4) | (1, 2) => 1.0,
        _ => 0.0,
    });
    let a = mat![
        [1.0, -1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 1.0, 1.0, 0.0],
        [0.0, 1.0, -1.0, -1.0, 0.0]
    ];
    let blocks = [
        Block::NonNegative(1),
        Block::SecondOrderCone(3),
        Block::Linf(1),
    ];
    Ccg::new(
        g.as_ref(),
        &[0.0, 0.0],
        a.as_ref(),
        &[0.1, 1.0, 1.0],
        &blocks,
    )
    .unwrap()
}

/// Certified supports of `s` and `x` agree in `k` random directions where
/// both are finite; returns how many were compared.
fn assert_same_supports(x: &Ccg, s: &Ccg, rng: &mut StdRng, k: usize) -> usize {
    let mut sx = SupportSolver::new(x).unwrap();
    let mut ss = SupportSolver::new(s).unwrap();
    let mut compared = 0;
    for _ in 0..k {
        let d = random_direction(rng, x.dim());
        let (hx, hs) = (sx.support(&d).unwrap(), ss.support(&d).unwrap());
        if hx.upper.is_finite() && hs.upper.is_finite() {
            let tol = 1e-6 * (1.0 + hx.upper.abs());
            assert!(
                (hx.upper - hs.upper).abs() <= tol,
                "d = {d:?}: {hx:?} vs {hs:?}"
            );
            compared += 1;
        }
        // The simplification contains the set: unbounded stays unbounded.
        if hx.upper == f64::INFINITY && hx.certificate == ccg_core::Certificate::Unbounded {
            assert_eq!(hs.upper, f64::INFINITY, "d = {d:?}");
        }
    }
    compared
}

#[test]
fn bounded_cone_and_orthant_set_simplifies_exactly() {
    let x = cone_segment();
    let hull = x.interval_hull().unwrap();
    assert!(hull.lo.iter().chain(&hull.hi).all(|v| v.is_finite()));
    let s = simplify_exact(&x).unwrap();
    // The orthant coordinate and its row are gone.
    assert_eq!((s.n_generators(), s.n_constraints()), (4, 2));
    let mut rng = StdRng::seed_from_u64(1);
    assert_eq!(assert_same_supports(&x, &s, &mut rng, 24), 24);
    for p in [[1.1, 0.0], [0.2, 0.6], [2.0, -0.7]] {
        assert!(matches!(
            s.contains_point(&p).unwrap(),
            Containment::Inside { .. }
        ));
    }
}

fn mix_rows(z: &Ccg, m: &Mat<f64>) -> Ccg {
    let a = m * z.a();
    let b: Vec<f64> = (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|k| m[(i, k)] * z.b()[k]).sum())
        .collect();
    Ccg::new(z.g(), z.c(), a.as_ref(), &b, z.blocks()).unwrap()
}

/// A ball written as a cone (`G = r[0 I]`, `t = 1`) with member witnesses.
fn cone_disc(rng: &mut StdRng, dim: usize) -> Witnessed {
    let r = 10f64.powf(rng.random_range(-1.0..1.0));
    let g = Mat::from_fn(dim, dim + 1, |i, j| if j == i + 1 { r } else { 0.0 });
    let c: Vec<f64> = (0..dim).map(|_| rng.random_range(-3.0..3.0)).collect();
    let a = Mat::from_fn(1, dim + 1, |_, j| if j == 0 { 1.0 } else { 0.0 });
    let set = Ccg::new(
        g.as_ref(),
        &c,
        a.as_ref(),
        &[1.0],
        &[Block::SecondOrderCone(dim + 1)],
    )
    .unwrap();
    let witnesses = (0..4)
        .map(|_| {
            let u: Vec<f64> = (0..dim).map(|_| rng.random_range(-1.0..1.0)).collect();
            let n = u.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-12);
            let s = rng.random_range(0.0..0.9) / n;
            std::iter::once(1.0)
                .chain(u.iter().map(|v| v * s))
                .collect()
        })
        .collect();
    Witnessed { set, witnesses }
}

/// Identity plus noise; half the time with two nearly dependent rows.
fn mixing(rng: &mut StdRng, n: usize) -> Mat<f64> {
    let mut m = Mat::from_fn(n, n, |i, j| {
        f64::from(u8::from(i == j)) + rng.random_range(-0.5..0.5)
    });
    if n >= 2 && rng.random_range(0..2u8) == 0 {
        let eps = 10f64.powf(rng.random_range(-4.0..-2.0));
        for j in 0..n {
            m[(1, j)] = m[(0, j)] + eps * m[(1, j)];
        }
    }
    m
}

/// Sweep: random bounded sets with cone discs, orthant slacks and mixed
/// rows; every simplification succeeds, keeps the members and is exact.
#[test]
fn cone_and_orthant_sets_sweep() {
    let mut rng = StdRng::seed_from_u64(2012);
    let mut compared = 0;
    for case in 0..60 {
        let dim = rng.random_range(2..=3usize);
        let ng = rng.random_range(dim + 1..=8);
        let nc = rng.random_range(0..=(ng - dim).min(3));
        let mut w =
            random_witnessed(&mut rng, dim, ng, nc).minkowski_sum(&cone_disc(&mut rng, dim));
        if case % 3 != 0 {
            w = w.minkowski_sum(&cone_disc(&mut rng, dim));
        }
        for _ in 0..rng.random_range(1..=2usize) {
            let h = random_direction(&mut rng, dim);
            w = w.intersect_halfspace(&h, rng.random_range(0.0..0.5)).0;
        }
        let set = if case % 2 == 0 {
            let m = mixing(&mut rng, w.set.n_constraints());
            mix_rows(&w.set, &m)
        } else {
            w.set.clone()
        };
        let s = simplify_exact(&set).unwrap_or_else(|e| panic!("case {case}: {e}"));
        for p in w.sample_points(&mut rng, 4) {
            assert!(
                !matches!(s.contains_point(&p).unwrap(), Containment::Outside),
                "case {case}: member {p:?} outside"
            );
        }
        compared += assert_same_supports(&set, &s, &mut rng, 4);
    }
    assert!(compared >= 200, "only {compared} finite comparisons");
}

/// Sweep: random blocks of every kind (orthants and cones in `G` too) and
/// random rows, bounded or not: `simplify_exact` never reports
/// `Unbounded` (it is not a property it has to decide) and stays exact.
#[test]
fn random_blocks_of_every_kind_never_unbounded() {
    let mut rng = StdRng::seed_from_u64(77);
    let mut compared = 0;
    for case in 0..200 {
        let dim = rng.random_range(1..=3usize);
        let (mut blocks, mut xi) = (Vec::new(), Vec::new());
        for _ in 0..rng.random_range(1..=4usize) {
            let k = rng.random_range(1..=3usize);
            let (blk, lo, hi) = match rng.random_range(0..5u8) {
                0 => (Block::Linf(k), -0.9, 0.9),
                1 => (Block::L2(k), -0.5, 0.5),
                2 => (Block::L1(k), -0.3, 0.3),
                3 => (Block::NonNegative(k), 0.1, 1.0),
                _ => (Block::SecondOrderCone(k + 1), -0.4, 0.4),
            };
            if let Block::SecondOrderCone(_) = blk {
                xi.push(1.0);
            }
            for _ in 0..k {
                xi.push(rng.random_range(lo..hi));
            }
            blocks.push(blk);
        }
        let ng = xi.len();
        let nc = rng.random_range(0..=ng.min(4));
        let sparse = case % 2 == 0;
        let entry = |rng: &mut StdRng| {
            if sparse && rng.random_range(0..3u8) == 0 {
                0.0
            } else {
                rng.random_range(-1.0..1.0)
            }
        };
        let a = Mat::from_fn(nc, ng, |_, _| entry(&mut rng));
        let g = Mat::from_fn(dim, ng, |_, _| entry(&mut rng));
        let b: Vec<f64> = (0..nc)
            .map(|i| (0..ng).map(|j| a[(i, j)] * xi[j]).sum())
            .collect();
        let set = Ccg::new(g.as_ref(), &vec![0.0; dim], a.as_ref(), &b, &blocks).unwrap();
        let s = match simplify_exact(&set) {
            Ok(s) => s,
            Err(ReduceError::Empty { .. }) => panic!("case {case}: a member exists"),
            Err(e) => panic!("case {case}: {e}"),
        };
        let p: Vec<f64> = (0..dim)
            .map(|i| (0..ng).map(|j| g[(i, j)] * xi[j]).sum())
            .collect();
        assert!(
            !matches!(s.contains_point(&p).unwrap(), Containment::Outside),
            "case {case}: the member {p:?} is outside"
        );
        compared += assert_same_supports(&set, &s, &mut rng, 3);
    }
    assert!(compared >= 200, "only {compared} finite comparisons");
}
