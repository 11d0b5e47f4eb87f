//! Convex hull and Pontryagin difference: soundness against sampled members
//! and support values, exactness where the closed forms say so.
#![cfg(feature = "testkit")]
#![allow(clippy::unwrap_used, unreachable_pub)]

use ccg_core::faer::Mat;
use ccg_core::testkit::{
    SUPPORT_REL_TOL, Witnessed, arb_direction, arb_witnessed_dim, check_members_not_outside,
    sample_points, support_scale,
};
use ccg_core::{Block, Ccg, CcgError, Emptiness, PontryaginMethod};
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

fn fail(msg: String) -> TestCaseError {
    TestCaseError::fail(msg)
}

/// Members of a witnessed set: its witnesses and a few samples.
fn members(w: &Witnessed, seed: u64, k: usize) -> Vec<Vec<f64>> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut m = w.points();
    m.extend(sample_points(w, &mut rng, k));
    m
}

fn max_dot(points: &[Vec<f64>], d: &[f64]) -> f64 {
    points
        .iter()
        .map(|p| p.iter().zip(d).map(|(a, b)| a * b).sum::<f64>())
        .fold(f64::NEG_INFINITY, f64::max)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Convex combinations of members of X and Y are members of conv(X ∪ Y),
    /// and its support is max(h_X, h_Y) (exactness).
    #[test]
    fn prop_convex_hull_members_and_support(
        (x, y, d) in (1usize..=3).prop_flat_map(|n| (
            arb_witnessed_dim(n, 6, 2),
            arb_witnessed_dim(n, 6, 2),
            arb_direction(n),
        )),
        seed in any::<u64>(),
    ) {
        let hull = x.set.convex_hull(&y.set).map_err(|e| fail(e.to_string()))?;
        let (mx, my) = (members(&x, seed, 4), members(&y, seed ^ 1, 4));
        let mut rng = StdRng::seed_from_u64(seed);
        let mut mixed = Vec::new();
        for p in &mx {
            let q = &my[rng.random_range(0..my.len())];
            let l: f64 = rng.random_range(0.0..=1.0);
            mixed.push(p.iter().zip(q).map(|(a, b)| l * a + (1.0 - l) * b).collect::<Vec<f64>>());
        }
        check_members_not_outside(&hull, &mixed).map_err(fail)?;
        let h = hull.support(&d).map_err(|e| fail(e.to_string()))?;
        let (hx, hy) = (x.set.support(&d).unwrap(), y.set.support(&d).unwrap());
        let scale = support_scale(&x.set, &d) + support_scale(&y.set, &d);
        let best = max_dot(&mixed, &d).max(max_dot(&mx, &d)).max(max_dot(&my, &d));
        prop_assert!(h.upper >= best - 1e-9 * scale, "{h:?} below a member ({best})");
        let exact = hx.estimate.max(hy.estimate);
        prop_assert!(
            h.upper <= hx.upper.max(hy.upper) + SUPPORT_REL_TOL * scale,
            "hull support {} above max(h_X, h_Y) = {}", h.upper, hx.upper.max(hy.upper)
        );
        prop_assert!(h.upper >= exact - SUPPORT_REL_TOL * scale);
    }

    /// Z = A ⊕ W with a zonotope W: A ⊆ Z ⊖ W (members of A stay in the
    /// difference, both methods), the exact difference satisfies
    /// h_{Z⊖W} + h_W ≤ h_Z, and the template result contains the exact one.
    #[test]
    fn prop_pontryagin_difference(
        (a, d) in (2usize..=3).prop_flat_map(|n| (arb_witnessed_dim(n, 5, 2), arb_direction(n))),
        gens in 1usize..=3,
        seed in any::<u64>(),
    ) {
        let n = a.set.dim();
        let mut rng = StdRng::seed_from_u64(seed);
        let g = Mat::from_fn(n, gens, |_, _| rng.random_range(-0.5..0.5));
        let c: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let w = Ccg::zonotope(g.as_ref(), &c).unwrap();
        let z = a.set.minkowski_sum(&w).unwrap();
        let exact = z.pontryagin_difference(&w, &PontryaginMethod::Exact).map_err(|e| fail(e.to_string()))?;
        let outer = z
            .pontryagin_difference(&w, &PontryaginMethod::Template(Vec::new()))
            .map_err(|e| fail(e.to_string()))?;
        let ma = members(&a, seed, 3);
        check_members_not_outside(&exact, &ma).map_err(fail)?;
        check_members_not_outside(&outer, &ma).map_err(fail)?;
        let scale = support_scale(&z, &d);
        let he = exact.support(&d).unwrap();
        let hz = z.support(&d).unwrap();
        let hw = w.support(&d).unwrap();
        prop_assert!(
            he.upper + hw.estimate <= hz.upper + SUPPORT_REL_TOL * scale,
            "h_D {} + h_W {} > h_Z {}", he.upper, hw.estimate, hz.upper
        );
        let ho = outer.support(&d).unwrap();
        prop_assert!(ho.upper >= he.estimate - SUPPORT_REL_TOL * scale, "{ho:?} < {he:?}");
        prop_assert!(ho.upper >= max_dot(&ma, &d) - 1e-9 * scale);
    }
}

#[test]
fn convex_hull_closed_forms() {
    // Two discs: a stadium.
    let a = Ccg::ball_l2(&[0.0, 0.0], 1.0).unwrap();
    let b = Ccg::ball_l2(&[4.0, 2.0], 0.5).unwrap();
    let hull = a.convex_hull(&b).unwrap();
    for k in 0..16 {
        let t = std::f64::consts::PI * k as f64 / 8.0;
        let d = [t.cos(), t.sin()];
        let exact = (1.0_f64).max(4.0 * d[0] + 2.0 * d[1] + 0.5);
        let h = hull.support(&d).unwrap().upper;
        assert!(h >= exact && h <= exact + 1e-6, "d = {d:?}: {h} vs {exact}");
    }
    // Two boxes stay a constrained zonotope; the hull of a box and a point.
    let b1 = Ccg::interval(&[0.0, 0.0, 0.0], &[1.0, 1.0, 1.0]).unwrap();
    let p = Ccg::point(&[3.0, 0.5, 0.5]).unwrap();
    let cone = b1.convex_hull(&p).unwrap();
    assert!(cone.is_constrained_zonotope());
    let area = cone.volume_bounds(&Default::default()).unwrap();
    // The cube plus a pyramid of height 2 on its unit face: 1 + 2/3.
    let exact = 1.0 + 2.0 / 3.0;
    assert!(area.inner <= exact && exact <= area.outer, "{area:?}");
    // ℓ1 blocks keep their shape: conv(B₁, B₁ + (2, 0)) in the plane.
    let d1 = Ccg::ball_l1(&[0.0, 0.0], 1.0).unwrap();
    let d2 = d1.translate(&[2.0, 0.0]).unwrap();
    let hexagon = d1.convex_hull(&d2).unwrap();
    let area = hexagon.area_bounds(1e-6, 256).unwrap();
    assert!(
        area.inner <= 6.0 && 6.0 <= area.outer && area.outer < 6.0 + 1e-4,
        "{area:?}"
    );
}

#[test]
fn convex_hull_with_an_empty_set_and_cones() {
    let a = Ccg::ball_l2(&[0.0, 0.0], 1.0).unwrap();
    let far = Ccg::ball_l2(&[5.0, 0.0], 1.0).unwrap();
    let empty = a.intersect(&far).unwrap();
    assert_eq!(empty.emptiness().unwrap(), Emptiness::Empty);
    let b = Ccg::interval(&[2.0, -1.0], &[3.0, 1.0]).unwrap();
    let hull = empty.convex_hull(&b).unwrap();
    for d in [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [1.0, -1.0]] {
        let (h, hb) = (
            hull.support(&d).unwrap().upper,
            b.support(&d).unwrap().upper,
        );
        assert!((h - hb).abs() < 1e-6, "d = {d:?}: {h} vs {hb}");
    }
    // A ray (orthant block) and a point: the closed hull is unbounded along
    // the ray and bounded across it.
    let ray = Ccg::new(
        Mat::from_fn(2, 1, |i, _| if i == 0 { 1.0 } else { 0.0 }).as_ref(),
        &[0.0, 0.0],
        Mat::zeros(0, 1).as_ref(),
        &[],
        &[Block::NonNegative(1)],
    )
    .unwrap();
    let p = Ccg::point(&[0.0, 1.0]).unwrap();
    let hull = ray.convex_hull(&p).unwrap();
    assert!(hull.support(&[1.0, 0.0]).unwrap().upper.is_infinite());
    let up = hull.support(&[0.0, 1.0]).unwrap().upper;
    assert!((up - 1.0).abs() < 1e-6, "{up}");
    assert!(matches!(
        a.convex_hull(&Ccg::ball_l2(&[0.0; 3], 1.0).unwrap()),
        Err(CcgError::DimensionMismatch { .. })
    ));
}

#[test]
fn pontryagin_closed_forms_and_errors() {
    let z = Ccg::interval(&[-2.0, -1.0, 0.0], &[2.0, 1.0, 3.0]).unwrap();
    let w = Ccg::interval(&[-0.5, -0.25, 0.0], &[0.5, 0.25, 1.0]).unwrap();
    for method in [
        PontryaginMethod::Exact,
        PontryaginMethod::Template(Vec::new()),
    ] {
        let d = z.pontryagin_difference(&w, &method).unwrap();
        let hull = d.interval_hull().unwrap();
        let (lo, hi) = ([-1.5, -0.75, 0.0], [1.5, 0.75, 2.0]);
        for k in 0..3 {
            assert!(
                hull.lo[k] <= lo[k] + 1e-9 && hull.lo[k] >= lo[k] - 1e-6,
                "{method:?} {hull:?}"
            );
            assert!(
                hull.hi[k] >= hi[k] - 1e-9 && hull.hi[k] <= hi[k] + 1e-6,
                "{method:?} {hull:?}"
            );
        }
    }
    // A disc minus a square: the exact result is the disc's intersection of
    // four shifted copies.
    let disc = Ccg::ball_l2(&[0.0, 0.0], 2.0).unwrap();
    let sq = Ccg::ball_linf(&[0.0, 0.0], 0.5).unwrap();
    let d = disc
        .pontryagin_difference(&sq, &PontryaginMethod::Exact)
        .unwrap();
    // Along x: 2 − 0.5 = 1.5; along the diagonal: 2 − 0.5·√2.
    let hx = d.support(&[1.0, 0.0]).unwrap().upper;
    assert!((hx - (4.0f64 - 0.25).sqrt() + 0.5).abs() < 1e-6, "{hx}");
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let hd = d.support(&[s, s]).unwrap().upper;
    assert!((hd - (2.0 - 0.5 * 2f64.sqrt())).abs() < 1e-6, "{hd}");
    // Too big a subtrahend: empty.
    let big = Ccg::ball_linf(&[0.0, 0.0], 3.0).unwrap();
    let e = disc
        .pontryagin_difference(&big, &PontryaginMethod::Template(Vec::new()))
        .unwrap();
    assert_eq!(e.emptiness().unwrap(), Emptiness::Empty);
    let e = disc
        .pontryagin_difference(&big, &PontryaginMethod::Exact)
        .unwrap();
    assert_eq!(e.emptiness().unwrap(), Emptiness::Empty);
    // Not a zonotope; too many generators for the exact method.
    assert!(matches!(
        disc.pontryagin_difference(&disc, &PontryaginMethod::Exact),
        Err(CcgError::InvalidArgument { .. })
    ));
    let many = Ccg::zonotope(
        Mat::from_fn(2, 11, |i, j| 0.01 * (i + j + 1) as f64).as_ref(),
        &[0.0, 0.0],
    )
    .unwrap();
    assert!(matches!(
        disc.pontryagin_difference(&many, &PontryaginMethod::Exact),
        Err(CcgError::InvalidArgument { .. })
    ));
    let t = disc
        .pontryagin_difference(&many, &PontryaginMethod::Template(vec![vec![1.0, 2.0]]))
        .unwrap();
    assert!(t.support(&[1.0, 0.0]).unwrap().upper < 2.0);
}
