//! Image under an interval matrix (an outer bound) and lifting (exact):
//! soundness against sampled members and support values.
#![cfg(feature = "testkit")]
#![allow(clippy::unwrap_used, unreachable_pub)]

use ccg_core::faer::{Mat, mat};
use ccg_core::testkit::{
    SUPPORT_REL_TOL, arb_direction, arb_witnessed_dim, check_members_not_outside, sample_points,
    support_scale,
};
use ccg_core::{Ccg, CcgError};
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

fn fail(msg: String) -> TestCaseError {
    TestCaseError::fail(msg)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// `R x` for sampled `R ∈ [R_lo, R_hi]` and members `x` lies in the
    /// image bound, below its certified support.
    #[test]
    fn prop_interval_map_contains_every_image(
        (x, m, d) in (1usize..=3, 1usize..=3)
            .prop_flat_map(|(n, m)| (arb_witnessed_dim(n, 6, 2), Just(m), arb_direction(m))),
        spread in 0.0f64..0.3,
        seed in any::<u64>(),
    ) {
        let n = x.set.dim();
        let mut rng = StdRng::seed_from_u64(seed);
        let centre = Mat::from_fn(m, n, |_, _| rng.random_range(-1.0..1.0));
        let width = Mat::from_fn(m, n, |_, _| spread * rng.random_range(0.0..1.0));
        let lo = Mat::from_fn(m, n, |i, j| centre[(i, j)] - width[(i, j)]);
        let hi = Mat::from_fn(m, n, |i, j| centre[(i, j)] + width[(i, j)]);
        let image = x.set.interval_map_outer(lo.as_ref(), hi.as_ref()).map_err(|e| fail(e.to_string()))?;
        prop_assert_eq!(image.dim(), m);
        let mut members = x.points();
        members.extend(sample_points(&x, &mut rng, 6));
        let mut mapped = Vec::new();
        for p in &members {
            for _ in 0..3 {
                let r = Mat::from_fn(m, n, |i, j| rng.random_range(lo[(i, j)]..=hi[(i, j)]));
                mapped.push((0..m).map(|i| (0..n).map(|j| r[(i, j)] * p[j]).sum::<f64>()).collect::<Vec<f64>>());
            }
        }
        check_members_not_outside(&image, &mapped).map_err(fail)?;
        let h = image.support(&d).unwrap().upper;
        let best = mapped
            .iter()
            .map(|q| q.iter().zip(&d).map(|(a, b)| a * b).sum::<f64>())
            .fold(f64::NEG_INFINITY, f64::max);
        prop_assert!(h >= best - 1e-9 * (1.0 + best.abs()), "{} < {}", h, best);
    }

    /// Lifting is exact: members map to members, supports match, projecting
    /// back gives the set, and the free coordinates of `lift_unbounded` are
    /// unbounded in both directions.
    #[test]
    fn prop_lift_is_exact(
        (x, d) in (1usize..=3).prop_flat_map(|n| (arb_witnessed_dim(n, 6, 2), arb_direction(n))),
        extra in 1usize..=2,
        seed in any::<u64>(),
    ) {
        let n = x.set.dim();
        let total = n + extra;
        let mut rng = StdRng::seed_from_u64(seed);
        // A random placement of the n coordinates among `total`.
        let mut slots: Vec<usize> = (0..total).collect();
        for i in (1..total).rev() {
            slots.swap(i, rng.random_range(0..=i));
        }
        let coords: Vec<usize> = slots[..n].to_vec();
        let lifted = x.set.lift(total, &coords).map_err(|e| fail(e.to_string()))?;
        prop_assert_eq!(&lifted.project(&coords).unwrap(), &x.set);
        let mut big_d = vec![0.0; total];
        for (i, &k) in coords.iter().enumerate() {
            big_d[k] = d[i];
        }
        let (hl, hx) = (lifted.support(&big_d).unwrap(), x.set.support(&d).unwrap());
        let scale = support_scale(&x.set, &d);
        prop_assert!((hl.upper - hx.upper).abs() <= SUPPORT_REL_TOL * scale, "{hl:?} vs {hx:?}");
        let members: Vec<Vec<f64>> = x.points().iter().map(|p| {
            let mut q = vec![0.0; total];
            for (i, &k) in coords.iter().enumerate() {
                q[k] = p[i];
            }
            q
        }).collect();
        check_members_not_outside(&lifted, &members).map_err(fail)?;
        let cylinder = x.set.lift_unbounded(total, &coords).unwrap();
        let free = slots[n];
        for s in [1.0, -1.0] {
            let mut e = vec![0.0; total];
            e[free] = s;
            prop_assert!(cylinder.support(&e).unwrap().upper.is_infinite());
        }
        let shifted: Vec<Vec<f64>> = members.iter().map(|q| {
            let mut q = q.clone();
            q[free] = rng.random_range(-100.0..100.0);
            q
        }).collect();
        check_members_not_outside(&cylinder, &shifted).map_err(fail)?;
        let hc = cylinder.support(&big_d).unwrap();
        prop_assert!((hc.upper - hx.upper).abs() <= SUPPORT_REL_TOL * scale, "{hc:?} vs {hx:?}");
    }
}

#[test]
fn interval_map_closed_forms_and_errors() {
    // A point-interval matrix is the linear map.
    let disc = Ccg::ball_l2(&[1.0, 0.0], 1.0).unwrap();
    let r = mat![[2.0, 1.0], [0.0, 1.0]];
    let exact = disc.linear_map(r.as_ref()).unwrap();
    let image = disc.interval_map_outer(r.as_ref(), r.as_ref()).unwrap();
    for d in [[1.0, 0.0], [0.3, -0.7], [-1.0, 2.0]] {
        let (a, b) = (
            image.support(&d).unwrap().upper,
            exact.support(&d).unwrap().upper,
        );
        assert!(a >= b - 1e-9 && a <= b + 1e-9, "{a} vs {b}");
    }
    // The square [−1, 1]² under [[1, ±0.1], [0, 1]]: x-extent 1 + 0.1.
    let sq = Ccg::interval(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
    let lo = mat![[1.0, -0.1], [0.0, 1.0]];
    let hi = mat![[1.0, 0.1], [0.0, 1.0]];
    let image = sq.interval_map_outer(lo.as_ref(), hi.as_ref()).unwrap();
    let h = image.support(&[1.0, 0.0]).unwrap().upper;
    assert!((1.1..1.1 + 1e-9).contains(&h), "{h}");
    // Errors: inverted bounds, wrong sizes, an unbounded set.
    assert!(matches!(
        sq.interval_map_outer(hi.as_ref(), lo.as_ref()),
        Err(CcgError::InvalidArgument { .. })
    ));
    assert!(matches!(
        sq.interval_map_outer(mat![[1.0]].as_ref(), mat![[1.0]].as_ref()),
        Err(CcgError::DimensionMismatch { .. })
    ));
    let cylinder = sq.lift_unbounded(3, &[0, 1]).unwrap();
    let lo3 = Mat::from_fn(1, 3, |_, _| 0.0);
    let hi3 = Mat::from_fn(1, 3, |_, _| 1.0);
    assert!(matches!(
        cylinder.interval_map_outer(lo3.as_ref(), hi3.as_ref()),
        Err(CcgError::Unbounded { .. })
    ));
}

#[test]
fn lift_errors() {
    let disc = Ccg::ball_l2(&[0.0, 0.0], 1.0).unwrap();
    assert!(matches!(
        disc.lift(3, &[0]),
        Err(CcgError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        disc.lift(3, &[0, 3]),
        Err(CcgError::InvalidArgument { .. })
    ));
    assert!(matches!(
        disc.lift(3, &[1, 1]),
        Err(CcgError::InvalidArgument { .. })
    ));
    assert_eq!(
        disc.lift(2, &[1, 0]).unwrap().project(&[1, 0]).unwrap(),
        disc
    );
    assert_eq!(disc.lift_unbounded(2, &[0, 1]).unwrap(), disc);
}
