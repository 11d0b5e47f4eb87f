//! Set-in-set containment (certified yes, certified no with a witness,
//! undecided) and the outer H- and V-representations in low dimension.
#![cfg(feature = "testkit")]
#![allow(clippy::unwrap_used, unreachable_pub)]

use ccg_core::faer::Mat;
use ccg_core::testkit::{
    Witnessed, arb_direction, arb_witnessed_dim, sample_points, support_scale,
};
use ccg_core::{Ccg, Containment, SetContainment, VolumeOptions};
use proptest::prelude::*;
use rand::SeedableRng;
use rand::rngs::StdRng;

fn fail(msg: String) -> TestCaseError {
    TestCaseError::fail(msg)
}

fn opts() -> VolumeOptions {
    VolumeOptions {
        max_directions: Some(48),
        ..Default::default()
    }
}

/// A `NotInside` witness must be certified in `x` and outside `y`.
fn check_witness(y: &Ccg, x: &Ccg, w: &[f64]) -> Result<(), String> {
    if !matches!(x.contains_point(w).unwrap(), Containment::Inside { .. }) {
        return Err(format!("witness {w:?} not certified in X"));
    }
    if matches!(y.contains_point(w).unwrap(), Containment::Inside { .. }) {
        return Err(format!("witness {w:?} inside Y"));
    }
    Ok(())
}

#[test]
fn containment_yes_no_and_undecided() {
    let o = opts();
    let disc = Ccg::ball_l2(&[0.0, 0.0], 2.0).unwrap();
    let square = Ccg::interval(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
    // The square's corners are inside the disc: yes by its box.
    assert_eq!(
        disc.contains_set(&square, &o).unwrap(),
        SetContainment::Inside
    );
    // A smaller disc inside a square: the box test fails, the cover works.
    let small = Ccg::ball_l2(&[0.1, 0.0], 0.8).unwrap();
    assert_eq!(
        square.contains_set(&small, &o).unwrap(),
        SetContainment::Inside
    );
    // A triangle inside a rotated square (in 3-D, a simplex in a ball).
    let simplex = Ccg::interval(&[0.0; 3], &[0.5; 3])
        .unwrap()
        .intersect_halfspace(&[1.0, 1.0, 1.0], 0.5)
        .unwrap();
    let ball = Ccg::ball_l2(&[0.1, 0.1, 0.1], 0.45).unwrap();
    assert_eq!(
        ball.contains_set(&simplex, &VolumeOptions::default())
            .unwrap(),
        SetContainment::Inside
    );
    // Not inside: a witness, checked.
    for x in [
        square.translate(&[1.5, 0.0]).unwrap(),
        Ccg::ball_l2(&[0.0, 0.0], 2.1).unwrap(),
        Ccg::ball_l2(&[5.0, 5.0], 0.1).unwrap(),
    ] {
        match disc.contains_set(&x, &o).unwrap() {
            SetContainment::NotInside { witness } => check_witness(&disc, &x, &witness).unwrap(),
            other => panic!("expected NotInside, got {other:?}"),
        }
    }
    // Touching from inside: never a wrong answer.
    let inner = Ccg::ball_l2(&[0.0, 0.0], 2.0).unwrap();
    let answer = disc.contains_set(&inner, &o).unwrap();
    assert!(
        !matches!(answer, SetContainment::NotInside { .. }),
        "{answer:?}"
    );
    // The empty set is inside anything.
    let empty = square
        .intersect(&square.translate(&[5.0, 0.0]).unwrap())
        .unwrap();
    assert_eq!(
        square.contains_set(&empty, &o).unwrap(),
        SetContainment::Inside
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// A ⊆ A ⊕ W for a small box W: never `NotInside`; and A + t for a large
    /// shift t is never `Inside`, and its witness holds.
    #[test]
    fn prop_contains_set_is_never_wrong(
        a in (2usize..=3).prop_flat_map(|n| arb_witnessed_dim(n, 5, 1)),
        r in 0.05f64..0.5,
    ) {
        let n = a.set.dim();
        let w = Ccg::ball_linf(&vec![0.0; n], r).unwrap();
        let big = a.set.minkowski_sum(&w).unwrap();
        let o = opts();
        let yes = big.contains_set(&a.set, &o).map_err(|e| fail(e.to_string()))?;
        prop_assert!(!matches!(yes, SetContainment::NotInside { .. }), "{yes:?}");
        let hull = a.set.interval_hull().unwrap();
        let width: f64 = hull.lo.iter().zip(&hull.hi).map(|(l, h)| h - l).fold(0.0, f64::max);
        let mut t = vec![0.0; n];
        t[0] = 2.0 * width + 3.0 * r + 1.0;
        let shifted = a.set.translate(&t).unwrap();
        match big.contains_set(&shifted, &o).map_err(|e| fail(e.to_string()))? {
            SetContainment::Inside => prop_assert!(false, "a disjoint shift reported inside"),
            SetContainment::NotInside { witness } => check_witness(&big, &shifted, &witness).map_err(fail)?,
            _ => {}
        }
    }

    /// Every certified half-space of the outer H-representation holds at
    /// every sampled member, and the V-representation's hull reaches every
    /// member in every tested direction.
    #[test]
    fn prop_outer_representations_contain_members(
        (a, d) in (2usize..=3).prop_flat_map(|n| (arb_witnessed_dim(n, 6, 2), arb_direction(n))),
        seed in any::<u64>(),
    ) {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut members = a.points();
        members.extend(sample_points(&a, &mut rng, 8));
        let p = a.set.outer_hpolytope(&opts()).map_err(|e| fail(e.to_string()))?;
        let scale = support_scale(&a.set, &d);
        for m in &members {
            prop_assert!(!p.excludes(m), "member {m:?} excluded");
            for (n_i, h) in p.normals.iter().zip(&p.offsets) {
                let v: f64 = n_i.iter().zip(m).map(|(x, y)| x * y).sum();
                let s = n_i.iter().map(|x| x.abs()).sum::<f64>() * (1.0 + m.iter().fold(0.0_f64, |a, x| a.max(x.abs())));
                prop_assert!(v <= h + 1e-9 * s, "member {m:?} beyond {n_i:?}·x ≤ {h}");
            }
        }
        if let Ok(points) = a.set.outer_vertex_set(&opts()) {
            let reach = points
                .iter()
                .map(|q| q.iter().zip(&d).map(|(x, y)| x * y).sum::<f64>())
                .fold(f64::NEG_INFINITY, f64::max);
            let best = members
                .iter()
                .map(|q| q.iter().zip(&d).map(|(x, y)| x * y).sum::<f64>())
                .fold(f64::NEG_INFINITY, f64::max);
            prop_assert!(reach >= best - 1e-9 * scale, "vertex set reaches {reach} < member {best}");
        }
        let z = p.to_ccg().map_err(|e| fail(e.to_string()))?;
        let hz = z.support(&d).unwrap().upper;
        let hs = a.set.support(&d).unwrap().estimate;
        prop_assert!(hz >= hs - 1e-6 * scale, "{hz} < {hs}");
    }
}

#[test]
fn hrep_of_polytopes_converges_to_their_facets() {
    // A box: its 2n faces.
    let b = Ccg::interval(&[0.0, -1.0, 2.0], &[1.0, 1.0, 5.0]).unwrap();
    let p = b.outer_hpolytope(&VolumeOptions::default()).unwrap();
    assert!(p.converged, "{p:?}");
    assert!(!p.excludes(&[0.5, 0.0, 3.0]) && p.excludes(&[1.1, 0.0, 3.0]));
    // A zonotope in the plane with three generators: a hexagon, 6 facets
    // beyond the 4 box faces.
    let g = Mat::from_fn(2, 3, |i, j| [[1.0, 0.5, -0.3], [0.2, 1.0, 0.8]][i][j]);
    let z = Ccg::zonotope(g.as_ref(), &[0.0, 0.0]).unwrap();
    let p = z.outer_hpolytope(&VolumeOptions::default()).unwrap();
    assert!(p.converged);
    let area = p.to_ccg().unwrap().area_bounds(1e-6, 256).unwrap();
    let exact = z.area_bounds(1e-6, 256).unwrap();
    assert!(
        area.outer >= exact.inner && area.inner <= exact.outer * (1.0 + 1e-6),
        "{area:?} {exact:?}"
    );
    assert!(
        area.inner >= exact.inner * (1.0 - 1e-5),
        "{area:?} {exact:?}"
    );
    // The vertex set of the hexagon: near its vertices (the sums ±g₁ ± g₂ ± g₃
    // on its boundary), and reaching every one of them.
    let v = z.outer_vertex_set(&VolumeOptions::default()).unwrap();
    let mut sums = Vec::new();
    for mask in 0..8 {
        let s = |i: usize| if mask >> i & 1 == 1 { 1.0 } else { -1.0 };
        sums.push([
            s(0) * g[(0, 0)] + s(1) * g[(0, 1)] + s(2) * g[(0, 2)],
            s(0) * g[(1, 0)] + s(1) * g[(1, 1)] + s(2) * g[(1, 2)],
        ]);
    }
    for q in &v[1..] {
        assert!(
            sums.iter()
                .any(|c| (q[0] - c[0]).abs() + (q[1] - c[1]).abs() < 1e-3),
            "{q:?} is no vertex of the hexagon"
        );
    }
    for k in 0..12 {
        let t = std::f64::consts::PI * k as f64 / 6.0 + 0.1;
        let d = [t.cos(), t.sin()];
        let reach = v
            .iter()
            .map(|q| d[0] * q[0] + d[1] * q[1])
            .fold(f64::NEG_INFINITY, f64::max);
        let best = sums
            .iter()
            .map(|q| d[0] * q[0] + d[1] * q[1])
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(reach >= best - 1e-9, "{reach} < {best}");
    }
}

#[test]
fn witnessed_helper_is_consistent() {
    // The witnesses of a random set are members (a sanity check of the
    // test's own input).
    let w: Witnessed = ccg_core::testkit::random_witnessed(&mut StdRng::seed_from_u64(3), 2, 5, 1);
    for p in w.points() {
        assert_ne!(w.set.contains_point(&p).unwrap(), Containment::Outside);
    }
}
