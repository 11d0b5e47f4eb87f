//! Planar test sets shared by `tests/planar.rs`, `tests/message.rs` and
//! `benches/planar.rs` (included with `#[path]`): range–bearing slivers and
//! observer-like chains of updates. Built here, not from `ccg-core::testkit`.
#![allow(dead_code)]

use ccg_core::faer::Mat;
use ccg_core::{Ccg, IntervalHull};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

/// Range–bearing measurement set ([Silvestre22], the convex hull of the annular sector) around the origin:
/// `conv{ρ u(α) : ρ ∈ [ρ_min, ρ_max], α ∈ [α_min, α_max]}` as the trapezoid
/// `M x ≤ m` (Thm. 1) intersected with the disc of radius `ρ_max`, `0 < Δ < π`.
pub fn range_bearing(rho_min: f64, rho_max: f64, alpha_min: f64, alpha_max: f64) -> Ccg {
    let delta = alpha_max - alpha_min;
    let am = 0.5 * (alpha_min + alpha_max);
    let (nm, u_lo, u_hi) = (
        [am.cos(), am.sin()],
        [alpha_min.cos(), alpha_min.sin()],
        [alpha_max.cos(), alpha_max.sin()],
    );
    let h = Mat::from_fn(4, 2, |i, j| match i {
        0 => nm[j],
        1 => -nm[j],
        2 => [alpha_min.sin(), -alpha_min.cos()][j],
        _ => [-alpha_max.sin(), alpha_max.cos()][j],
    });
    let k = [rho_max, -rho_min * (0.5 * delta).cos(), 0.0, 0.0];
    let far = rho_max / (0.5 * delta).cos();
    let pts = [
        [rho_min * u_lo[0], rho_min * u_lo[1]],
        [rho_min * u_hi[0], rho_min * u_hi[1]],
        [far * u_lo[0], far * u_lo[1]],
        [far * u_hi[0], far * u_hi[1]],
    ];
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in pts {
        for i in 0..2 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    let pad = 1e-6 * (1.0 + rho_max);
    let bbox = IntervalHull {
        lo: vec![lo[0] - pad, lo[1] - pad],
        hi: vec![hi[0] + pad, hi[1] + pad],
    };
    let trap = Ccg::from_halfspaces(h.as_ref(), &k, Some(&bbox)).expect("trapezoid");
    trap.intersect(&Ccg::ball_l2(&[0.0, 0.0], rho_max).expect("disc"))
        .expect("range-bearing set")
}

/// Area of `conv(sector)`: `(Δ/2)ρ_max² − ½ρ_min² sin Δ` ([Silvestre22], the convex hull of the annular sector).
pub fn range_bearing_area(rho_min: f64, rho_max: f64, delta: f64) -> f64 {
    0.5 * delta * rho_max * rho_max - 0.5 * rho_min * rho_min * delta.sin()
}

/// The AUV measurement set of [RS]: ρ ∈ [7.06, 7.08] m, bearing ±10° around `bearing`.
pub fn auv_sliver(bearing: f64) -> Ccg {
    let b = 10f64.to_radians();
    range_bearing(7.06, 7.08, bearing - b, bearing + b)
}

/// The drone measurement set of [RS]: ρ ∈ [7.06, 7.08] m, bearing ±30° around `bearing`.
pub fn drone_sliver(bearing: f64) -> Ccg {
    let b = 30f64.to_radians();
    range_bearing(7.06, 7.08, bearing - b, bearing + b)
}

/// A point of the annular sector (hence of the range–bearing set), for `s, t ∈ [0, 1]`.
pub fn sector_point(
    rho_min: f64,
    rho_max: f64,
    alpha_min: f64,
    alpha_max: f64,
    s: f64,
    t: f64,
) -> [f64; 2] {
    let r = rho_min + s * (rho_max - rho_min);
    let a = alpha_min + t * (alpha_max - alpha_min);
    [r * a.cos(), r * a.sin()]
}

/// Result of [`observer_chain`]: the set and the true position it must contain.
pub struct Chain {
    /// The estimated position set.
    pub set: Ccg,
    /// The true position at the end.
    pub truth: [f64; 2],
}

/// An observer-like chain in the plane: a vehicle starts in a 4 m box, moves
/// by known steps with a bounded disturbance (`⊕ W`, a ±`w` box), and each step
/// intersects its set with a range–bearing measurement set from one of three
/// beacons (range ±`r`, bearing ±`b`), the true measurement noise being drawn
/// within those bounds. Each step adds 10 generators (2 from `W`, 8 from the
/// measurement set), so `steps` steps give `2 + 10·steps` generators.
pub fn observer_chain(seed: u64, steps: usize, r: f64, b_deg: f64, w: f64) -> Chain {
    let mut rng = StdRng::seed_from_u64(seed);
    let beacons = [[0.0, 0.0], [30.0, 5.0], [10.0, 25.0]];
    let mut truth = [
        12.0 + rng.random_range(-1.0..1.0),
        8.0 + rng.random_range(-1.0..1.0),
    ];
    let mut set = Ccg::interval(
        &[
            truth[0] - 2.0 + rng.random_range(-0.5..0.5),
            truth[1] - 2.0 + rng.random_range(-0.5..0.5),
        ],
        &[
            truth[0] + 2.0 + rng.random_range(-0.5..0.5),
            truth[1] + 2.0 + rng.random_range(-0.5..0.5),
        ],
    )
    .expect("box");
    // Make sure the truth is inside the initial box.
    set = set
        .minkowski_sum(&Ccg::interval(&[-0.6, -0.6], &[0.6, 0.6]).expect("pad"))
        .expect("sum");
    let b = b_deg.to_radians();
    for k in 0..steps {
        let u = [0.3 * (0.4 * k as f64).cos(), 0.3 * (0.4 * k as f64).sin()];
        let dist = [rng.random_range(-w..w), rng.random_range(-w..w)];
        truth = [truth[0] + u[0] + dist[0], truth[1] + u[1] + dist[1]];
        set = set
            .translate(&u)
            .expect("predict")
            .minkowski_sum(&Ccg::interval(&[-w, -w], &[w, w]).expect("W"))
            .expect("predict");
        let q = beacons[k % beacons.len()];
        let rel = [truth[0] - q[0], truth[1] - q[1]];
        let y_r = rel[0].hypot(rel[1]) + rng.random_range(-r..r);
        let y_b = rel[1].atan2(rel[0]) + rng.random_range(-b..b);
        let meas = range_bearing(y_r - r, y_r + r, y_b - b, y_b + b)
            .translate(&q)
            .expect("shift");
        set = set.intersect(&meas).expect("update");
    }
    Chain { set, truth }
}

/// Steps of [`observer_chain`] for about `n_g` generators.
pub fn steps_for_generators(n_g: usize) -> usize {
    n_g.saturating_sub(2).div_ceil(10).max(1)
}
