//! Soundness of the certified queries on random non-empty CCGs with known
//! members (see `ccg_core::testkit`): certified support values never lie below
//! a member's value or a closed form, dual gaps are small, members are never
//! reported outside, points beyond a support line are never reported inside,
//! and planar outer polygons and areas contain what they must.
#![cfg(feature = "testkit")]
#![allow(clippy::unwrap_used, unreachable_pub)]

use ccg_core::faer::{Mat, mat};
use ccg_core::testkit::{
    DUAL_GAP_REL_TOL, SOUNDNESS_REL_TOL, SUPPORT_REL_TOL, Witnessed, arb_direction, arb_matrix,
    arb_witnessed, arb_witnessed_dim, box_support, check_hull_contains, check_members_not_outside,
    check_support_bound, dot, ellipsoid_support, generator_box, sample_points, support_scale,
    unconstrained_support,
};
use ccg_core::{Ccg, CcgError, Certificate, Containment, Emptiness, SupportSolver};
use proptest::prelude::*;
use rand::SeedableRng;
use rand::rngs::StdRng;

const MAX_DIM: usize = 8;
const MAX_GENS: usize = 40;
const MAX_CONS: usize = 20;

/// Cases per property: 48, or `CCG_PROPTEST_CASES` for a longer soak run.
fn cases() -> u32 {
    std::env::var("CCG_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(48)
}

fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// A random witnessed set with `k` directions of its dimension.
fn set_and_dirs(k: usize) -> impl Strategy<Value = (Witnessed, Vec<Vec<f64>>)> {
    arb_witnessed(MAX_DIM, MAX_GENS, MAX_CONS).prop_flat_map(move |w| {
        let n = w.set.dim();
        (Just(w), proptest::collection::vec(arb_direction(n), k))
    })
}

/// Members to test against: the witness points and random convex combinations.
fn members(w: &Witnessed, seed: u64, k: usize) -> Vec<Vec<f64>> {
    let mut pts = w.points();
    pts.extend(sample_points(w, &mut rng(seed), k));
    pts
}

fn fail(msg: String) -> TestCaseError {
    TestCaseError::fail(msg)
}

/// Convex hull (counter-clockwise, monotone chain) of planar points.
fn convex_hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p = points.to_vec();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

/// A planar witnessed set: a random witnessed set mapped by a random `2 × n` matrix.
fn arb_planar() -> impl Strategy<Value = Witnessed> {
    arb_witnessed(MAX_DIM, MAX_GENS, MAX_CONS).prop_flat_map(|w| {
        let n = w.set.dim();
        (Just(w), arb_matrix(2, n)).prop_map(|(w, r)| w.linear_map(r.as_ref()))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    /// The real soundness test: `upper ≥ dᵀx` for every known member `x`, the
    /// estimate never exceeds the bound by more than solver tolerance, and a
    /// `Dual` certificate has a small gap.
    #[test]
    fn prop_support_sound_and_tight((w, dirs) in set_and_dirs(3), seed in any::<u64>()) {
        let pts = members(&w, seed, 12);
        for d in &dirs {
            let s = w.set.support(d).map_err(|e| fail(format!("support failed: {e}")))?;
            check_support_bound(&w.set, d, &s, &pts).map_err(fail)?;
            let scale = support_scale(&w.set, d);
            if s.estimate.is_finite() {
                prop_assert!(s.estimate <= s.upper + DUAL_GAP_REL_TOL * scale,
                    "estimate {} above upper {}", s.estimate, s.upper);
            }
            prop_assert!(s.certificate != Certificate::Unbounded, "bounded set reported unbounded");
        }
    }

    /// A reused [`SupportSolver`] agrees with fresh [`Ccg::support`] calls.
    #[test]
    fn prop_support_solver_reuse_matches_fresh((w, dirs) in set_and_dirs(4), seed in any::<u64>()) {
        let pts = members(&w, seed, 6);
        let mut solver = SupportSolver::new(&w.set).unwrap();
        for d in &dirs {
            let reused = solver.support(d).unwrap();
            let fresh = w.set.support(d).unwrap();
            check_support_bound(&w.set, d, &reused, &pts).map_err(fail)?;
            let scale = support_scale(&w.set, d);
            if reused.certificate == fresh.certificate && fresh.certificate != Certificate::Fallback {
                prop_assert!((reused.upper - fresh.upper).abs() <= SUPPORT_REL_TOL * scale,
                    "reused {} vs fresh {}", reused.upper, fresh.upper);
            }
        }
    }

    /// Box closed form `dᵀc + ‖Gᵀd‖₁`: directly (closed-form path) and through
    /// the solver on `Z ∩ B` with a box `B ⊇ Z` (same set, dual path).
    #[test]
    fn prop_support_box_closed_form(
        (g, c, dirs) in (1..=MAX_DIM, 1..=16usize).prop_flat_map(|(n, k)| (
            arb_matrix(n, k),
            proptest::collection::vec(-5.0..5.0f64, n),
            proptest::collection::vec(arb_direction(n), 2),
        ))
    ) {
        let z = Ccg::zonotope(g.as_ref(), &c).unwrap();
        let (lo, hi) = generator_box(&z);
        let lo: Vec<f64> = lo.iter().map(|v| v - 0.5).collect();
        let hi: Vec<f64> = hi.iter().map(|v| v + 0.5).collect();
        let boxed = z.intersect(&Ccg::interval(&lo, &hi).unwrap()).unwrap();
        for d in &dirs {
            let exact = box_support(g.as_ref(), &c, d);
            let scale = support_scale(&z, d);
            let direct = z.support(d).unwrap();
            prop_assert_eq!(direct.certificate, Certificate::ClosedForm);
            prop_assert!(direct.upper >= exact - SOUNDNESS_REL_TOL * scale);
            prop_assert!(direct.upper <= exact + 1e-12 * scale);
            let solved = boxed.support(d).unwrap();
            prop_assert!(solved.upper >= exact - SOUNDNESS_REL_TOL * scale,
                "solved {} below exact {exact}", solved.upper);
            if solved.certificate == Certificate::Dual {
                prop_assert!(solved.upper <= exact + SUPPORT_REL_TOL * scale,
                    "solved {} far above exact {exact}", solved.upper);
            }
        }
    }

    /// Ellipsoid closed form `dᵀc + ‖Gᵀd‖₂`, directly and through the solver.
    #[test]
    fn prop_support_ellipsoid_closed_form(
        (g, c, dirs) in (1..=MAX_DIM, 1..=12usize).prop_flat_map(|(n, k)| (
            arb_matrix(n, k),
            proptest::collection::vec(-5.0..5.0f64, n),
            proptest::collection::vec(arb_direction(n), 2),
        ))
    ) {
        let e = Ccg::ellipsoid(g.as_ref(), &c).unwrap();
        let (lo, hi) = generator_box(&e);
        let lo: Vec<f64> = lo.iter().map(|v| v - 0.5).collect();
        let hi: Vec<f64> = hi.iter().map(|v| v + 0.5).collect();
        let boxed = e.intersect(&Ccg::interval(&lo, &hi).unwrap()).unwrap();
        for d in &dirs {
            let exact = ellipsoid_support(g.as_ref(), &c, d);
            let scale = support_scale(&e, d);
            let direct = e.support(d).unwrap();
            prop_assert!(direct.upper >= exact - SOUNDNESS_REL_TOL * scale);
            prop_assert!(direct.upper <= exact + 1e-12 * scale);
            let solved = boxed.support(d).unwrap();
            prop_assert!(solved.upper >= exact - SOUNDNESS_REL_TOL * scale,
                "solved {} below exact {exact}", solved.upper);
            if solved.certificate == Certificate::Dual {
                prop_assert!(solved.upper <= exact + SUPPORT_REL_TOL * scale,
                    "solved {} far above exact {exact}", solved.upper);
            }
        }
    }

    /// Mixed-block sets without constraints: the closed form `dᵀc + Σ‖G_jᵀd‖_*`.
    #[test]
    fn prop_support_unconstrained_closed_form(
        (w, dirs) in arb_witnessed(MAX_DIM, MAX_GENS, 0).prop_flat_map(|w| {
            let n = w.set.dim();
            (Just(w), proptest::collection::vec(arb_direction(n), 3))
        })
    ) {
        for d in &dirs {
            let exact = unconstrained_support(&w.set, d).unwrap();
            let scale = support_scale(&w.set, d);
            let s = w.set.support(d).unwrap();
            prop_assert_eq!(s.certificate, Certificate::ClosedForm);
            prop_assert!(s.upper >= exact - SOUNDNESS_REL_TOL * scale);
            prop_assert!(s.upper <= exact + 1e-12 * scale, "{} vs {exact}", s.upper);
        }
    }

    /// Non-empty sets are never certified empty.
    #[test]
    fn prop_emptiness_nonempty_never_empty(w in arb_witnessed(MAX_DIM, MAX_GENS, MAX_CONS)) {
        let e = w.set.emptiness().unwrap();
        prop_assert!(!e.is_empty(), "non-empty set certified empty: {e:?}");
    }

    /// Sets separated by a hyperplane never intersect "non-emptily"; a
    /// certified-empty support is `Err(EmptySet)`, never a wrong number.
    #[test]
    fn prop_emptiness_disjoint_never_nonempty(
        (z, w) in (1..=MAX_DIM).prop_flat_map(|n| (
            arb_witnessed_dim(n, 16, 8),
            arb_witnessed_dim(n, 16, 8),
        )),
        gap in 0.01..2.0f64,
    ) {
        let (_, z_hi) = generator_box(&z.set);
        let (w_lo, _) = generator_box(&w.set);
        let mut t = vec![0.0; z.set.dim()];
        t[0] = z_hi[0] - w_lo[0] + gap;
        let far = w.set.translate(&t).unwrap();
        let both = z.set.intersect(&far).unwrap();
        let e = both.emptiness().unwrap();
        let nonempty = matches!(e, Emptiness::NonEmpty { .. });
        prop_assert!(!nonempty, "disjoint sets: {:?}", e);
        let mut d = vec![0.0; z.set.dim()];
        d[0] = 1.0;
        match both.support(&d) {
            Ok(s) => prop_assert!(!s.upper.is_nan()),
            Err(CcgError::EmptySet { .. }) => {}
            Err(other) => return Err(fail(format!("unexpected error {other}"))),
        }
        let p = z.points()[0].clone();
        let inside = matches!(both.contains_point(&p).unwrap(), Containment::Inside { .. });
        prop_assert!(!inside, "a point of a disjoint intersection reported inside");
    }

    /// Members are never reported outside.
    #[test]
    fn prop_contains_point_members_not_outside(
        w in arb_witnessed(MAX_DIM, MAX_GENS, MAX_CONS),
        seed in any::<u64>(),
    ) {
        let pts = sample_points(&w, &mut rng(seed), 3);
        check_members_not_outside(&w.set, &pts).map_err(fail)?;
    }

    /// Points beyond a certified support line are never reported inside.
    #[test]
    fn prop_contains_point_beyond_support_not_inside(
        (w, dirs) in set_and_dirs(2),
        seed in any::<u64>(),
        push in 1e-3..1.0f64,
    ) {
        let pts = sample_points(&w, &mut rng(seed), 1);
        for d in &dirs {
            let s = w.set.support(d).unwrap();
            let scale = support_scale(&w.set, d);
            let x = &pts[0];
            let step = (s.upper - dot(d, x) + push * scale) / dot(d, d);
            let p: Vec<f64> = x.iter().zip(d).map(|(xi, di)| xi + step * di).collect();
            let ans = w.set.contains_point(&p).unwrap();
            let inside = matches!(ans, Containment::Inside { .. });
            prop_assert!(!inside, "point beyond the support line reported {:?}", ans);
        }
    }

    /// The centre is a member (never outside) and lies in the interval hull.
    #[test]
    fn prop_center_inside(w in arb_witnessed(MAX_DIM, MAX_GENS, MAX_CONS)) {
        let c = w.set.center().unwrap();
        check_members_not_outside(&w.set, std::slice::from_ref(&c)).map_err(fail)?;
        let hull = w.set.interval_hull().unwrap();
        for i in 0..c.len() {
            let tol = 1e-6 * (1.0 + hull.hi[i].abs() + hull.lo[i].abs());
            prop_assert!(hull.lo[i] - tol <= c[i] && c[i] <= hull.hi[i] + tol);
        }
    }

    /// The interval hull contains every known member.
    #[test]
    fn prop_interval_hull_contains_members(
        w in arb_witnessed(MAX_DIM, MAX_GENS, MAX_CONS),
        seed in any::<u64>(),
    ) {
        check_hull_contains(&w.set, &members(&w, seed, 12)).map_err(fail)?;
    }

    /// The outer polygon contains every member of a planar set. Its vertex
    /// `k` is where the support lines `k` and `k + 1` of the uniform angles
    /// `2πk/K` meet, so edge `(v_k, v_{k+1})` lies on line `k + 1`; each member
    /// is checked against that line's normal (robust even when the edge is
    /// tiny, e.g. for a segment).
    #[test]
    fn prop_outer_polygon_contains_members(w in arb_planar(), seed in any::<u64>()) {
        const K: usize = 12;
        let pts = members(&w, seed, 12);
        let poly = w.set.outer_polygon(K).unwrap();
        prop_assert_eq!(poly.len(), K);
        for k in 0..K {
            let theta = 2.0 * std::f64::consts::PI * ((k + 1) % K) as f64 / K as f64;
            let d = [theta.cos(), theta.sin()];
            let tol = SOUNDNESS_REL_TOL * support_scale(&w.set, &d);
            let (a, b) = (poly[k], poly[(k + 1) % K]);
            let level = dot(&d, &a).max(dot(&d, &b));
            for p in &pts {
                prop_assert!(dot(&d, p) <= level + tol,
                    "member {:?} outside outer edge {:?} -> {:?}", p, a, b);
            }
        }
    }

    /// `inner ≤ outer`, and the outer area is at least the area of the convex
    /// hull of known members.
    #[test]
    fn prop_area_bounds_bracket_members(w in arb_planar(), seed in any::<u64>()) {
        let pts = members(&w, seed, 24);
        let ab = w.set.area_bounds(1e-2, 256).unwrap();
        let planar: Vec<[f64; 2]> = pts.iter().map(|p| [p[0], p[1]]).collect();
        let member_area = ccg_core::polygon_area(&convex_hull(&planar));
        let scale = support_scale(&w.set, &[1.0, 1.0]);
        let tol = SOUNDNESS_REL_TOL * scale * scale;
        prop_assert!(ab.outer >= member_area - tol, "outer {} < member hull {member_area}", ab.outer);
        prop_assert!(ab.inner <= ab.outer + tol, "{ab:?}");
        prop_assert!(ab.outer.is_finite() && ab.inner >= 0.0);
    }
}

// ----------------------------------------------------------------------
// Regressions (bugs found while writing this suite)
// ----------------------------------------------------------------------

/// `a·b` exactly as `p + e` (TwoProduct with FMA).
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

/// Regression: `upper` ignored the rounding error of `Gᵀd`. With cancellation
/// (`g₀d₀ + g₁d₁ ≈ 0`) the rounded value can be far below the exact one, and
/// the "certified" upper bound of a one-generator zonotope came out as
/// `f64::MIN_POSITIVE` while the exact support was `≈ 1e-17`. Checked against
/// the exact value (error-free products), for the closed form and the dual path.
#[test]
fn regression_support_covers_rounding_of_gtd() {
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut cancelled = 0;
    for _ in 0..2000 {
        let (g0, g1, d0) = (next(), next(), next());
        if g1.abs() < 1e-3 {
            continue;
        }
        let d1 = -(g0 * d0) / g1;
        let (p0, e0) = two_prod(g0, d0);
        let (p1, e1) = two_prod(g1, d1);
        // p0 + p1 is exact here (Sterbenz), so this is the exact value up to
        // the rounding of a sum of tiny terms.
        let exact = ((p0 + p1) + (e0 + e1)).abs();
        if p0 + p1 != (g0 * d0 + g1 * d1) || exact == 0.0 {
            continue;
        }
        cancelled += 1;
        let g = mat![[g0], [g1]];
        let z = Ccg::zonotope(g.as_ref(), &[0.0, 0.0]).unwrap();
        let s = z.support(&[d0, d1]).unwrap();
        assert!(
            s.upper >= exact,
            "closed form {} < exact {exact:e}",
            s.upper
        );
        // Same set with a redundant constraint row: the dual path.
        let a = mat![[1.0]];
        let zc = Ccg::constrained_zonotope(g.as_ref(), &[0.0, 0.0], a.as_ref(), &[0.0]).unwrap();
        let s = zc.support(&[d0, d1]).unwrap();
        assert!(s.upper >= 0.0, "dual path {} < exact 0", s.upper);
        let wide = Ccg::new(
            Mat::from_fn(2, 2, |i, j| if j == 0 { g[(i, 0)] } else { 0.0 }).as_ref(),
            &[0.0, 0.0],
            mat![[0.0, 1.0]].as_ref(),
            &[0.0],
            &[ccg_core::Block::Linf(2)],
        )
        .unwrap();
        let s = wide.support(&[d0, d1]).unwrap();
        assert!(s.upper >= exact, "dual path {} < exact {exact:e}", s.upper);
    }
    assert!(cancelled > 100, "too few cancelling cases: {cancelled}");
}

/// Regression: `interval(lo, hi)` rounded its half-widths to nearest, so the
/// box could miss `lo` by an ulp (`[0.1, 0.3]` became `[0.1 + 2.8e-17, 0.3]`),
/// and so could `ball_linf`. Now the boxes cover their bounds exactly.
#[test]
fn regression_boxes_cover_their_bounds() {
    let cases = [
        (0.1, 0.3),
        (-0.7, 0.1),
        (1e-3, 2.0 / 3.0),
        (0.2, 0.3),
        (-1e300, 1e300),
    ];
    for (lo, hi) in cases {
        let b = Ccg::interval(&[lo], &[hi]).unwrap();
        let (c, r) = (b.c()[0], b.g()[(0, 0)]);
        // c − r ≤ lo and c + r ≥ hi, checked without rounding (as rationals
        // via two-sum): (c + r) − hi ≥ 0 and lo − (c − r) ≥ 0.
        let covers = |a: f64, bb: f64, t: f64| {
            let s = a + bb;
            let v = s - a;
            let e = (a - (s - v)) + (bb - v);
            s > t || (s == t && e >= 0.0)
        };
        assert!(
            covers(c, r, hi) && covers(-c, r, -lo),
            "[{lo}, {hi}] -> c {c}, r {r}"
        );
        let hull = b.interval_hull().unwrap();
        assert!(hull.lo[0] <= lo && hull.hi[0] >= hi, "{hull:?}");
        assert!(!matches!(
            b.contains_point(&[lo]).unwrap(),
            Containment::Outside
        ));
    }
    let bl = Ccg::ball_linf(&[0.1], 0.2).unwrap();
    assert_eq!(bl.c()[0], 0.1);
    assert_eq!(bl.g()[(0, 0)], 0.2);
}

/// Regression: `area_bounds` of a very thin set kept bisecting the angular
/// gaps at its tips until consecutive support angles coincided, and returned
/// `outer = NaN` (found by `prop_area_bounds_bracket_members`).
#[test]
fn regression_area_bounds_of_thin_ellipse_is_finite() {
    let g = mat![
        [0.08868688970253294, -0.03314166369709451],
        [-0.038412809436133837, 0.01435459532139356]
    ];
    let e = Ccg::ellipsoid(g.as_ref(), &[-3.459653022506064, 1.4984739313151754]).unwrap();
    let ab = e.area_bounds(1e-2, 256).unwrap();
    assert!(ab.outer.is_finite() && ab.inner.is_finite(), "{ab:?}");
    assert!(ab.inner <= ab.outer && ab.outer < 1e-6, "{ab:?}");
    // A segment (zero area) as well.
    let seg = Ccg::zonotope(mat![[1.0], [2.0]].as_ref(), &[0.0, 0.0]).unwrap();
    let ab = seg.area_bounds(1e-3, 512).unwrap();
    assert!(
        ab.outer.is_finite() && ab.outer >= 0.0 && ab.outer < 1e-3,
        "{ab:?}"
    );
}

/// Outer areas stay outer bounds when many nearly parallel support lines
/// meet at vertices far from the origin (their intersections amplify
/// rounding).
#[test]
fn outer_area_of_a_far_square_is_an_upper_bound() {
    for c in [[1e3, 0.0], [0.0, -2e4], [3e4, 3e4]] {
        let sq = Ccg::interval(&[c[0], c[1]], &[c[0] + 1.0, c[1] + 1.0])
            .unwrap()
            .intersect_halfspace(&[1.0, 1.0], c[0] + c[1] + 1.5)
            .unwrap();
        // The unit square minus the corner triangle x + y > 1.5: area 0.875.
        let ab = sq.area_bounds(1e-9, 1024).unwrap();
        // Far from the origin the certificates are only tight relative to `|dᵀc|`.
        assert!(ab.outer >= 0.875 && ab.outer < 1.0, "{c:?}: {ab:?}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    /// Free intervals (ℓ∞ columns with no entry in `A`, here a box added to
    /// a constrained set, as a disturbance after the last intersection or a
    /// decoupled vehicle): the certified value is an upper bound for every
    /// member, it equals `h_W(d) + dᵀm + Σ|dᵢ| rᵢ` to the certified gaps,
    /// and its own gap stays small.
    #[test]
    fn supports_with_free_intervals_are_certified(
        (w, dirs) in set_and_dirs(4),
        seed in any::<u64>(),
    ) {
        let n = w.set.dim();
        let mut r = rng(seed);
        let mid: Vec<f64> = (0..n).map(|_| rand::RngExt::random_range(&mut r, -2.0..2.0)).collect();
        let rad: Vec<f64> = (0..n).map(|_| rand::RngExt::random_range(&mut r, 0.0..0.5)).collect();
        let lo: Vec<f64> = mid.iter().zip(&rad).map(|(m, q)| m - q).collect();
        let hi: Vec<f64> = mid.iter().zip(&rad).map(|(m, q)| m + q).collect();
        let sum = w.set.minkowski_sum(&Ccg::interval(&lo, &hi).unwrap()).unwrap();
        let corners: Vec<Vec<f64>> = members(&w, seed, 6)
            .into_iter()
            .flat_map(|p| {
                let (lo, hi) = (lo.clone(), hi.clone());
                [p.iter().zip(&lo).map(|(x, l)| x + l).collect::<Vec<f64>>(),
                 p.iter().zip(&hi).map(|(x, h)| x + h).collect()]
            })
            .collect();
        for d in &dirs {
            let got = sum.support(d).unwrap();
            check_support_bound(&sum, d, &got, &corners).map_err(fail)?;
            let base = w.set.support(d).unwrap();
            let want = base.upper + dot(d, &mid) + d.iter().zip(&rad).map(|(a, q)| a.abs() * q).sum::<f64>();
            let tol = SUPPORT_REL_TOL * support_scale(&sum, d);
            prop_assert!((got.upper - want).abs() <= tol, "{} vs {want}", got.upper);
            if got.certificate == Certificate::Dual {
                prop_assert!(got.upper - got.estimate <= DUAL_GAP_REL_TOL * support_scale(&sum, d));
            }
        }
    }
}
