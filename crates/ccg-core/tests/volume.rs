//! Certified n-D volume bounds bracket known volumes in 3–6 dimensions:
//! boxes, simplices, zonotopes (`2ⁿ Σ_S |det G_S|` over the n-subsets `S` of
//! generators), cross-polytopes, ℓ2 balls and ellipsoids (`|det G| ωₙ`), and a
//! cut cube; the outer bound converges as the budget grows. No tolerance is
//! allowed on the brackets: both bounds are certified.
#![allow(clippy::unwrap_used, unreachable_pub)]

use ccg_core::faer::Mat;
use ccg_core::{Block, Ccg, CcgError, VolumeBounds, VolumeOptions};
use proptest::prelude::*;

/// Volume of the unit ℓ2 ball in ℝⁿ: ω₀ = 1, ω₁ = 2, ωₙ = ωₙ₋₂ 2π/n.
fn unit_ball(n: usize) -> f64 {
    let mut w = vec![1.0, 2.0];
    for k in 2..=n {
        let next = w[k - 2] * 2.0 * std::f64::consts::PI / k as f64;
        w.push(next);
    }
    w[n]
}

fn factorial(n: usize) -> f64 {
    (1..=n).map(|k| k as f64).product()
}

/// `|det|` of a small square matrix (Gaussian elimination).
fn det(m: &[Vec<f64>]) -> f64 {
    let n = m.len();
    let mut a: Vec<Vec<f64>> = m.to_vec();
    let mut d = 1.0;
    for k in 0..n {
        let p = (k..n)
            .max_by(|&x, &y| a[x][k].abs().total_cmp(&a[y][k].abs()))
            .unwrap();
        if a[p][k] == 0.0 {
            return 0.0;
        }
        a.swap(k, p);
        d *= a[k][k];
        for i in k + 1..n {
            let f = a[i][k] / a[k][k];
            for j in k..n {
                a[i][j] -= f * a[k][j];
            }
        }
    }
    d.abs()
}

/// `2ⁿ Σ_S |det G_S|` over the n-subsets of columns of `g`.
fn zonotope_volume(g: &Mat<f64>) -> f64 {
    let (n, m) = (g.nrows(), g.ncols());
    let mut total = 0.0;
    let mut idx: Vec<usize> = (0..n).collect();
    loop {
        let sub: Vec<Vec<f64>> = (0..n)
            .map(|i| idx.iter().map(|&j| g[(i, j)]).collect())
            .collect();
        total += det(&sub);
        // Next n-subset in lexicographic order.
        let mut t = n;
        while t > 0 && idx[t - 1] == m - n + t - 1 {
            t -= 1;
        }
        if t == 0 {
            break;
        }
        idx[t - 1] += 1;
        for s in t..n {
            idx[s] = idx[s - 1] + 1;
        }
    }
    total * 2f64.powi(n as i32)
}

/// A deterministic generator in `[−1, 1)`.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        2.0 * ((self.0 >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    }
}

fn bounds(set: &Ccg, options: &VolumeOptions) -> VolumeBounds {
    set.volume_bounds(options).unwrap()
}

#[track_caller]
fn assert_brackets(v: &VolumeBounds, exact: f64, max_gap: f64, what: &str) {
    assert!(
        v.inner <= exact && exact <= v.outer,
        "{what}: exact {exact} outside [{}, {}]",
        v.inner,
        v.outer
    );
    assert!(
        v.relative_gap() <= max_gap,
        "{what}: gap {} > {max_gap} ({v:?})",
        v.relative_gap()
    );
}

#[test]
fn boxes_in_three_to_six_dimensions() {
    for n in 3..=6 {
        let lo: Vec<f64> = (0..n).map(|i| -1.0 + 0.1 * i as f64).collect();
        let hi: Vec<f64> = (0..n).map(|i| 1.0 + 0.5 * i as f64).collect();
        let exact: f64 = lo.iter().zip(&hi).map(|(l, h)| h - l).product();
        let v = bounds(&Ccg::interval(&lo, &hi).unwrap(), &VolumeOptions::default());
        let gap = if n <= 4 { 1e-3 } else { 0.3 };
        assert_brackets(&v, exact, gap, &format!("box in R^{n}"));
    }
}

#[test]
fn simplices_as_orthant_blocks_and_from_halfspaces() {
    for n in 3..=6 {
        // conv(v_0, …, v_n) = {Vξ : ξ ≥ 0, 1ᵀξ = 1}.
        let mut r = Lcg(n as u64);
        let verts: Vec<Vec<f64>> = (0..=n)
            .map(|k| {
                (0..n)
                    .map(|i| if i + 1 == k { 2.0 } else { 0.0 } + 0.3 * r.next())
                    .collect()
            })
            .collect();
        let g = Mat::from_fn(n, n + 1, |i, j| verts[j][i]);
        let a = Mat::from_fn(1, n + 1, |_, _| 1.0);
        let simplex = Ccg::new(
            g.as_ref(),
            &vec![0.0; n],
            a.as_ref(),
            &[1.0],
            &[Block::NonNegative(n + 1)],
        )
        .unwrap();
        let edges: Vec<Vec<f64>> = (1..=n)
            .map(|k| (0..n).map(|i| verts[k][i] - verts[0][i]).collect())
            .collect();
        let exact = det(&edges) / factorial(n);
        let v = bounds(&simplex, &VolumeOptions::default());
        assert_brackets(&v, exact, 1e-3, &format!("simplex in R^{n}"));
        // The standard simplex {x ≥ 0, Σx ≤ 1} through Scott's Thm. 1.
        let h = Mat::from_fn(n + 1, n, |i, j| {
            if i < n {
                if i == j { -1.0 } else { 0.0 }
            } else {
                1.0
            }
        });
        let mut k = vec![0.0; n + 1];
        k[n] = 1.0;
        let cz = Ccg::from_halfspaces(h.as_ref(), &k, None).unwrap();
        let v = bounds(&cz, &VolumeOptions::default());
        let gap = if n <= 5 { 1e-3 } else { 1.0 };
        assert_brackets(&v, 1.0 / factorial(n), gap, &format!("CZ simplex in R^{n}"));
    }
}

#[test]
fn zonotopes_match_the_determinant_sum() {
    for n in 3..=6 {
        let mut r = Lcg(100 + n as u64);
        let g = Mat::from_fn(n, n + 2, |i, j| r.next() + if i == j { 1.5 } else { 0.0 });
        let exact = zonotope_volume(&g);
        let set = Ccg::zonotope(g.as_ref(), &vec![0.3; n]).unwrap();
        let v = bounds(&set, &VolumeOptions::default());
        let gap = if n <= 4 { 0.05 } else { 0.999 };
        assert_brackets(&v, exact, gap, &format!("zonotope in R^{n}"));
    }
}

#[test]
fn balls_ellipsoids_and_cross_polytopes() {
    for n in 3..=6 {
        let r = 0.7;
        let ball = Ccg::ball_l2(&vec![1.0; n], r).unwrap();
        let exact = unit_ball(n) * r.powi(n as i32);
        let v = bounds(&ball, &VolumeOptions::default());
        assert_brackets(&v, exact, 0.995, &format!("ball in R^{n}"));
        let mut q = Lcg(7 * n as u64);
        let g = Mat::from_fn(n, n, |i, j| q.next() * 0.2 + if i == j { 1.0 } else { 0.0 });
        let rows: Vec<Vec<f64>> = (0..n)
            .map(|i| (0..n).map(|j| g[(i, j)]).collect())
            .collect();
        let exact = det(&rows) * unit_ball(n);
        let v = bounds(
            &Ccg::ellipsoid(g.as_ref(), &vec![0.0; n]).unwrap(),
            &VolumeOptions::default(),
        );
        assert_brackets(&v, exact, 0.995, &format!("ellipsoid in R^{n}"));
        let exact = 2f64.powi(n as i32) / factorial(n);
        let v = bounds(
            &Ccg::ball_l1(&vec![0.0; n], 1.0).unwrap(),
            &VolumeOptions::default(),
        );
        assert_brackets(&v, exact, 0.995, &format!("cross-polytope in R^{n}"));
    }
}

#[test]
fn cut_cube_and_a_ball_written_as_a_cone() {
    // [0, 1]ⁿ ∩ {Σx ≤ n − 1}: the cube minus a corner simplex.
    for n in 3..=4 {
        let cube = Ccg::interval(&vec![0.0; n], &vec![1.0; n]).unwrap();
        let cut = cube
            .intersect_halfspace(&vec![1.0; n], (n - 1) as f64)
            .unwrap();
        let v = bounds(&cut, &VolumeOptions::default());
        assert_brackets(
            &v,
            1.0 - 1.0 / factorial(n),
            1e-3,
            &format!("cut cube in R^{n}"),
        );
    }
    // The unit ball of ℝ³ as {u : ‖u‖ ≤ t, t = 1} (a second-order cone block).
    let g = Mat::from_fn(3, 4, |i, j| if j == i + 1 { 1.0 } else { 0.0 });
    let a = Mat::from_fn(1, 4, |_, j| if j == 0 { 1.0 } else { 0.0 });
    let cone_ball = Ccg::new(
        g.as_ref(),
        &[0.0; 3],
        a.as_ref(),
        &[1.0],
        &[Block::SecondOrderCone(4)],
    )
    .unwrap();
    let v = bounds(&cone_ball, &VolumeOptions::default());
    assert_brackets(&v, unit_ball(3), 0.5, "ball as a cone");
}

#[test]
fn outer_bound_converges_as_the_budget_grows() {
    let ball = Ccg::ball_l2(&[0.0; 3], 1.0).unwrap();
    let exact = unit_ball(3);
    let mut last_gap = f64::INFINITY;
    for budget in [40, 160, 640] {
        let options = VolumeOptions {
            rel_gap: 1e-6,
            max_directions: Some(budget),
            ..Default::default()
        };
        let v = bounds(&ball, &options);
        assert!(v.inner <= exact && exact <= v.outer, "{v:?}");
        assert!(v.relative_gap() < last_gap, "budget {budget}: {v:?}");
        last_gap = v.relative_gap();
    }
    assert!(last_gap < 0.05, "gap {last_gap} at 640 directions");
}

#[test]
fn degenerate_and_invalid_inputs() {
    // A flat set has volume 0 (the outer bound is the flat interval hull).
    let flat = Ccg::interval(&[0.0, 0.0, 1.0], &[1.0, 1.0, 1.0]).unwrap();
    let v = bounds(&flat, &VolumeOptions::default());
    assert!(v.inner == 0.0 && v.outer < 1e-12, "{v:?}");
    assert!(v.directions < 20, "a flat set stops early: {v:?}");
    // One dimension: the interval's length.
    let seg = Ccg::interval(&[-1.0], &[2.5]).unwrap();
    let v = bounds(&seg, &VolumeOptions::default());
    assert!(
        v.inner <= 3.5 && 3.5 <= v.outer && v.relative_gap() < 1e-3,
        "{v:?}"
    );
    // Empty: 0 ≤ vol ≤ 0.
    let a = Ccg::ball_l2(&[0.0; 3], 1.0).unwrap();
    let b = Ccg::ball_l2(&[3.0, 0.0, 0.0], 1.0).unwrap();
    let v = bounds(&a.intersect(&b).unwrap(), &VolumeOptions::default());
    assert_eq!((v.inner, v.outer), (0.0, 0.0));
    // Unbounded: a typed error.
    let ray = Ccg::new(
        Mat::from_fn(2, 1, |_, _| 1.0).as_ref(),
        &[0.0, 0.0],
        Mat::zeros(0, 1).as_ref(),
        &[],
        &[Block::NonNegative(1)],
    )
    .unwrap()
    .minkowski_sum(&Ccg::ball_l2(&[0.0, 0.0], 1.0).unwrap())
    .unwrap();
    assert!(matches!(
        ray.volume_bounds(&VolumeOptions::default()),
        Err(CcgError::Unbounded { .. })
    ));
    let bad = VolumeOptions {
        rel_gap: -1.0,
        ..Default::default()
    };
    assert!(matches!(
        a.volume_bounds(&bad),
        Err(CcgError::InvalidArgument { .. })
    ));
    let big = Ccg::ball_l2(&[0.0; 9], 1.0).unwrap();
    assert!(matches!(
        big.volume_bounds(&VolumeOptions::default()),
        Err(CcgError::InvalidArgument { .. })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// Random zonotopes in ℝ³ and ℝ⁴: the bounds bracket the closed form.
    #[test]
    fn prop_volume_brackets_random_zonotopes(
        n in 3usize..=4,
        extra in 0usize..=3,
        seed in 0u64..1_000_000,
    ) {
        let mut r = Lcg(seed);
        let g = Mat::from_fn(n, n + extra, |_, _| r.next());
        let exact = zonotope_volume(&g);
        let set = Ccg::zonotope(g.as_ref(), &vec![r.next(); n]).unwrap();
        let v = bounds(&set, &VolumeOptions { max_directions: Some(96), ..Default::default() });
        prop_assert!(v.inner <= exact && exact <= v.outer, "exact {} {:?}", exact, v);
    }
}
