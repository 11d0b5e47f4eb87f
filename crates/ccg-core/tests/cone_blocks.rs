//! Regression tests (soundness review of 2026-12-15): second-order-cone and orthant
//! blocks used to give `+∞` support (`Certificate::Fallback`) because the
//! solver's multipliers left the cone residual `G_jᵀd − A_jᵀλ` a rounding
//! error outside the dual cone. The multiplier repair must give finite,
//! tight and sound bounds.
#![cfg(all(feature = "testkit", feature = "serde"))]
#![allow(clippy::unwrap_used, unreachable_pub)]

use ccg_core::faer::Mat;
use ccg_core::testkit::{
    SOUNDNESS_REL_TOL, Witnessed, check_hull_contains, random_direction, random_witnessed,
    sampled_max, support_scale,
};
use ccg_core::{Block, Ccg, Certificate, SupportSolver};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

/// The smallest case of the issue: the unit disc written as a cone,
/// `{(x, y) : ‖(x, y)‖ ≤ t, t = 1}`.
const UNIT_DISC_AS_CONE: &str = r#"{"dim":2,"generators":[[0.0,1.0,0.0],[0.0,0.0,1.0]],"center":[0.0,0.0],"constraints":[[1.0,0.0,0.0]],"offsets":[1.0],"blocks":[{"kind":"second_order_cone","size":3}]}"#;

fn unit_disc() -> Ccg {
    serde_json::from_str(UNIT_DISC_AS_CONE).unwrap()
}

#[test]
fn unit_disc_as_cone_support_is_certified_and_tight() {
    let disc = unit_disc();
    let mut solver = SupportSolver::new(&disc).unwrap();
    let mut rng = StdRng::seed_from_u64(12);
    for k in 0..72 {
        let a = 2.0 * std::f64::consts::PI * k as f64 / 72.0;
        let len = 10f64.powf(rng.random_range(-3.0..3.0));
        let d = [len * a.cos(), len * a.sin()];
        let norm = d[0].hypot(d[1]);
        let s = solver.support(&d).unwrap();
        assert_eq!(s.certificate, Certificate::Dual, "d = {d:?}: {s:?}");
        assert!(s.upper >= norm, "d = {d:?}: upper {} < ‖d‖ {norm}", s.upper);
        assert!(
            s.upper <= norm * (1.0 + 1e-6),
            "d = {d:?}: upper {} too loose (‖d‖ = {norm})",
            s.upper
        );
    }
}

#[test]
fn unit_disc_as_cone_hull_polygon_and_area() {
    let disc = unit_disc();
    let hull = disc.interval_hull().unwrap();
    for i in 0..2 {
        assert!(hull.hi[i] >= 1.0 && hull.hi[i] <= 1.0 + 1e-6, "{hull:?}");
        assert!(hull.lo[i] <= -1.0 && hull.lo[i] >= -1.0 - 1e-6, "{hull:?}");
    }
    let area = disc.area_bounds(1e-4, 512).unwrap();
    let pi = std::f64::consts::PI;
    assert!(area.inner <= pi && pi <= area.outer, "{area:?}");
    assert!(area.outer - area.inner <= 1e-3 * pi, "{area:?}");
    let poly = disc.outer_polygon(16).unwrap();
    assert!(poly.iter().all(|v| v[0].is_finite() && v[1].is_finite()));
    // Every vertex of an outer polygon of the unit disc lies outside it.
    assert!(poly.iter().all(|v| v[0].hypot(v[1]) >= 1.0));
}

/// `[−1, 1]² ∩ {x + y ≤ 0.5} ∩ {x − y ≤ 0.3}`, once with each slack in its own
/// row and once with the rows mixed, so that each orthant column appears in
/// both rows (the single-row shift of the old repair no longer applies).
fn cut_square(mix: Option<[[f64; 2]; 2]>) -> Ccg {
    let sq = Ccg::interval(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
    let z = sq
        .intersect_halfspace(&[1.0, 1.0], 0.5)
        .unwrap()
        .intersect_halfspace(&[1.0, -1.0], 0.3)
        .unwrap();
    match mix {
        None => z,
        Some(m) => mix_rows(&z, &Mat::from_fn(2, 2, |i, j| m[i][j])),
    }
}

/// The same set with equality rows `M A ξ = M b` (`M` invertible).
fn mix_rows(z: &Ccg, m: &Mat<f64>) -> Ccg {
    let a = m * z.a();
    let b: Vec<f64> = (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|k| m[(i, k)] * z.b()[k]).sum())
        .collect();
    Ccg::new(z.g(), z.c(), a.as_ref(), &b, z.blocks()).unwrap()
}

#[test]
fn orthant_columns_shared_by_rows_give_finite_tight_support() {
    let plain = cut_square(None);
    for m in [[[1.0, 2.0], [-0.7, 1.0]], [[1.0, 1.0], [1.0, 1.0 + 1e-4]]] {
        let mixed = cut_square(Some(m));
        assert_eq!(mixed.blocks().last(), Some(&Block::NonNegative(2)));
        let mut sp = SupportSolver::new(&plain).unwrap();
        let mut sm = SupportSolver::new(&mixed).unwrap();
        for k in 0..24 {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 24.0;
            let d = [a.cos(), a.sin()];
            let hp = sp.support(&d).unwrap();
            let hm = sm.support(&d).unwrap();
            assert!(hm.upper.is_finite(), "M = {m:?}, d = {d:?}: {hm:?}");
            assert_eq!(
                hm.certificate,
                Certificate::Dual,
                "M = {m:?}, d = {d:?}: {hm:?} vs {hp:?}"
            );
            // Both are certified upper bounds of the same value, each within
            // its small gap.
            assert!((hm.upper - hp.upper).abs() <= 1e-6, "{hm:?} vs {hp:?}");
        }
        let hull = mixed.interval_hull().unwrap();
        assert!(hull.hi.iter().chain(&hull.lo).all(|v| v.is_finite()));
        // Exact area: the square minus the two cut corners (1.125 and
        // 1.445) plus their overlap (0.36). The outer bound is certified; the
        // inner one uses solver points (within 1e-8 of the set).
        let exact = 4.0 - 1.125 - 1.445 + 0.36;
        let area = mixed.area_bounds(1e-4, 256).unwrap();
        assert!(
            area.outer >= exact && area.outer <= exact * (1.0 + 1e-4),
            "{area:?}"
        );
        assert!(area.inner <= exact * (1.0 + 1e-6), "{area:?}");
    }
}

/// A ball of radius `r` around `c` written as a cone: `G = r·[0 I]`,
/// `ξ = (t, u)` in the second-order cone with `t = 1`; witnesses `(1, u)` with
/// `‖u‖ ≤ 0.9`.
fn cone_disc<R: rand::Rng>(rng: &mut R, dim: usize) -> Witnessed {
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

/// A random invertible mixing matrix: identity plus noise, and with
/// probability ½ two nearly dependent rows (condition number up to ~1e4).
fn mixing<R: rand::Rng>(rng: &mut R, n: usize) -> Mat<f64> {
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

/// Sweep: bounded random sets with second-order-cone blocks (Minkowski sums
/// with cone discs), orthant slacks (half-spaces through the witnesses) and
/// equality rows mixed by a random, possibly ill-conditioned matrix (so each
/// orthant column appears in many rows). Every certified support must be
/// finite and at least the value at every known member.
#[test]
fn cone_and_orthant_sweep_is_finite_and_sound() {
    let mut rng = StdRng::seed_from_u64(2012);
    let (mut total, mut infinite, mut fallback) = (0usize, 0usize, 0usize);
    for case in 0..40 {
        let dim = rng.random_range(2..=3usize);
        let ng = rng.random_range(dim + 1..=8);
        let nc = rng.random_range(0..=(ng - dim).min(3));
        let base = random_witnessed(&mut rng, dim, ng, nc);
        let mut w = base.minkowski_sum(&cone_disc(&mut rng, dim));
        if case % 3 != 0 {
            w = w.minkowski_sum(&cone_disc(&mut rng, dim));
        }
        for _ in 0..rng.random_range(1..=2usize) {
            let h = random_direction(&mut rng, dim);
            w = w.intersect_halfspace(&h, rng.random_range(0.0..0.5)).0;
        }
        let m = mixing(&mut rng, w.set.n_constraints());
        let w = Witnessed {
            set: mix_rows(&w.set, &m),
            witnesses: w.witnesses,
        };
        let members = w.sample_points(&mut rng, 24);
        let mut solver = SupportSolver::new(&w.set).unwrap();
        for _ in 0..8 {
            let d = random_direction(&mut rng, dim);
            let s = solver.support(&d).unwrap();
            total += 1;
            if !s.upper.is_finite() {
                infinite += 1;
            }
            if s.certificate == Certificate::Fallback {
                fallback += 1;
            }
            let best = sampled_max(&members, &d);
            let scale = support_scale(&w.set, &d);
            assert!(
                s.upper >= best - SOUNDNESS_REL_TOL * scale,
                "case {case}: upper {} below member value {best} (d = {d:?})",
                s.upper
            );
        }
        check_hull_contains(&w.set, &members).unwrap();
    }
    println!("cone sweep: {total} directions, {infinite} infinite, {fallback} fallback");
    assert_eq!(infinite, 0, "{infinite} of {total} supports were +∞");
}
