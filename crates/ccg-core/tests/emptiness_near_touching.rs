//! Regression tests (soundness review of 2026-12-15): emptiness said `Undecided` on
//! clearly non-empty near-touching sets (scale `t*` between 0.05 and 0.95)
//! whenever the solve reported failure. Such sets must come out `NonEmpty`
//! (re-solve, or a checked primal point), and never `Empty`.
#![cfg(feature = "testkit")]
#![allow(clippy::unwrap_used, unreachable_pub)]

use ccg_core::faer::Mat;
use ccg_core::testkit::random_witnessed;
use ccg_core::{Block, Ccg, Emptiness};
use rand::rngs::StdRng;
use rand::{Rng, RngExt, SeedableRng};

fn unit_vec<R: Rng>(rng: &mut R, dim: usize, linf: bool) -> Vec<f64> {
    let u: Vec<f64> = (0..dim).map(|_| rng.random_range(-1.0..1.0)).collect();
    let n = if linf {
        u.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
    } else {
        u.iter().map(|v| v * v).sum::<f64>().sqrt()
    };
    u.iter().map(|v| v / n.max(1e-12)).collect()
}

fn offset(c: &[f64], u: &[f64], s: f64) -> Vec<f64> {
    c.iter().zip(u).map(|(a, b)| a + s * b).collect()
}

/// A ball of radius `r` written with a second-order-cone block (`t = 1`).
fn cone_ball(c: &[f64], r: f64) -> Ccg {
    let n = c.len();
    let g = Mat::from_fn(n, n + 1, |i, j| if j == i + 1 { r } else { 0.0 });
    let a = Mat::from_fn(1, n + 1, |_, j| if j == 0 { 1.0 } else { 0.0 });
    Ccg::new(
        g.as_ref(),
        c,
        a.as_ref(),
        &[1.0],
        &[Block::SecondOrderCone(n + 1)],
    )
    .unwrap()
}

/// `t*` of `box(c1, r1) ∩ ball₂(c1 + u, r2)`: the `t` with
/// `dist₂(u, [−t r1, t r1]ⁿ) = t r2`, by bisection.
fn box_disc_tstar(u: &[f64], r1: f64, r2: f64) -> f64 {
    let f = |t: f64| {
        let d: f64 = u
            .iter()
            .map(|v| (v.abs() - t * r1).max(0.0).powi(2))
            .sum::<f64>()
            .sqrt();
        d - t * r2
    };
    let (mut lo, mut hi) = (0.0, 1e6);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    hi
}

/// One near-touching case of family `fam` with scale `t*` (when known) in
/// `[0.05, 0.95]`.
fn case<R: Rng>(rng: &mut R, fam: usize) -> (Ccg, f64) {
    let dim = rng.random_range(2..=4usize);
    let tstar: f64 = rng.random_range(0.05..0.95);
    let r1 = 10f64.powf(rng.random_range(-2.0..2.0));
    let r2 = r1 * 10f64.powf(rng.random_range(-1.0..1.0));
    let c1: Vec<f64> = (0..dim).map(|_| rng.random_range(-10.0..10.0)).collect();
    match fam {
        0 => {
            let u = unit_vec(rng, dim, false);
            let c2 = offset(&c1, &u, tstar * (r1 + r2));
            let z = Ccg::ball_l2(&c1, r1).unwrap();
            (z.intersect(&Ccg::ball_l2(&c2, r2).unwrap()).unwrap(), tstar)
        }
        1 => {
            let u = unit_vec(rng, dim, true);
            let c2 = offset(&c1, &u, tstar * (r1 + r2));
            let z = Ccg::ball_linf(&c1, r1).unwrap();
            (
                z.intersect(&Ccg::ball_linf(&c2, r2).unwrap()).unwrap(),
                tstar,
            )
        }
        2 => {
            // Box ∩ disc: pick the offset, then read t* off the geometry and
            // rescale the offset to the drawn t*.
            let u = unit_vec(rng, dim, false);
            let t1 = box_disc_tstar(&u, r1, r2);
            let u: Vec<f64> = u.iter().map(|v| v * tstar / t1).collect();
            let z = Ccg::ball_linf(&c1, r1).unwrap();
            let y = Ccg::ball_l2(&offset(&c1, &u, 1.0), r2).unwrap();
            (z.intersect(&y).unwrap(), box_disc_tstar(&u, r1, r2))
        }
        3 => {
            // Cone-written balls: the scale does not act on cones, so this
            // is a pure feasibility problem with an interior.
            let u = unit_vec(rng, dim, false);
            let c2 = offset(&c1, &u, tstar * (r1 + r2));
            // (Its scale margin is 1, so no t* to compare with.)
            let z = cone_ball(&c1, r1).intersect(&cone_ball(&c2, r2)).unwrap();
            (z, f64::NAN)
        }
        4 => {
            // Z ∩ (Z + p₀ − p₁) for witnesses p₀, p₁ of a random CCG: p₀ lies
            // in both with block norms ≤ 0.95, so t* ≤ 0.95.
            let ng = rng.random_range(dim + 2..=12);
            let nc = rng.random_range(0..=3usize.min(ng - dim));
            let w = random_witnessed(rng, dim, ng, nc);
            let p = w.points();
            let v: Vec<f64> = p[0]
                .iter()
                .zip(&p[p.len() - 1])
                .map(|(a, b)| a - b)
                .collect();
            (
                w.set.intersect(&w.set.translate(&v).unwrap()).unwrap(),
                f64::NAN,
            )
        }
        _ => {
            // Disc ∩ disc with nearly dependent equality rows.
            let u = unit_vec(rng, dim, false);
            let c2 = offset(&c1, &u, tstar * (r1 + r2));
            let z = Ccg::ball_l2(&c1, r1)
                .unwrap()
                .intersect(&Ccg::ball_l2(&c2, r2).unwrap())
                .unwrap();
            let nc = z.n_constraints();
            let eps = 10f64.powf(rng.random_range(-6.0..-2.0));
            let m = Mat::from_fn(nc, nc, |i, j| {
                if i == j {
                    1.0
                } else if i == 1 && j == 0 {
                    1.0 - eps
                } else {
                    0.0
                }
            });
            let a = &m * z.a();
            let b: Vec<f64> = (0..nc)
                .map(|i| (0..nc).map(|k| m[(i, k)] * z.b()[k]).sum())
                .collect();
            (
                Ccg::new(z.g(), z.c(), a.as_ref(), &b, z.blocks()).unwrap(),
                tstar,
            )
        }
    }
}

#[test]
fn near_touching_sets_are_decided_non_empty() {
    let mut rng = StdRng::seed_from_u64(1203);
    let mut bad = Vec::new();
    let mut total = 0;
    for fam in 0..6 {
        for i in 0..30 {
            let (set, tstar) = case(&mut rng, fam);
            total += 1;
            match set.emptiness().unwrap() {
                Emptiness::NonEmpty { margin } => {
                    if tstar.is_finite() {
                        // The certified margin is at most the true one.
                        assert!(
                            margin <= 1.0 - tstar + 1e-6,
                            "family {fam} case {i}: margin {margin} > 1 − t* = {}",
                            1.0 - tstar
                        );
                    }
                }
                v => bad.push(format!("family {fam} case {i} (t* = {tstar:.3}): {v:?}")),
            }
        }
    }
    println!("near-touching: {} of {total} not NonEmpty", bad.len());
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn near_touching_points_are_inside() {
    // `contains_point` runs the same test with the point rows added.
    let mut rng = StdRng::seed_from_u64(77);
    for _ in 0..30 {
        let dim = rng.random_range(2..=3usize);
        let r = 10f64.powf(rng.random_range(-1.0..1.0));
        let c: Vec<f64> = (0..dim).map(|_| rng.random_range(-5.0..5.0)).collect();
        let u = unit_vec(&mut rng, dim, false);
        let p = offset(&c, &u, r * rng.random_range(0.05..0.95));
        for z in [Ccg::ball_l2(&c, r).unwrap(), cone_ball(&c, r)] {
            let v = z.contains_point(&p).unwrap();
            assert!(
                matches!(v, ccg_core::Containment::Inside { .. }),
                "{p:?} in ball({c:?}, {r}): {v:?}"
            );
        }
    }
}
