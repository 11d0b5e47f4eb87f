//! Both volume bounds from one certified inner hull: its cones, and the
//! same cones stretched out to certified support planes.
//!
//! Let `σ = (w_1, …, w_n)` run over the facets of the hull of points
//! certified inside `Z`, seen from an apex `o` also certified inside, and
//! suppose the facets form a closed oriented complex whose radial projection
//! from `o` has degree one ([`super::certify`]).
//!
//! * **Inner.** Every cone `conv(o, σ)` lies in `Z` (convexity), and the
//!   cones do not overlap: `Σ_σ D_σ / n! ≤ vol(Z)`, `D_σ = det[w_k − o]`
//!   (degenerate cones, whose determinant encloses 0, are counted as 0 and
//!   their possible overlap subtracted: [`super::certify::degenerate_pad`]).
//! * **Outer.** For a certified half-space `dᵀx ≤ h̄` of `Z` with
//!   `dᵀ(w_k − o) > 0` for every vertex, put
//!   `T_σ = (h̄ − dᵀo) / min_k dᵀ(w_k − o)`. A point `x = o + t(y − o)` of `Z`
//!   on the ray through `y ∈ σ` has `dᵀx ≤ h̄`, hence `t ≤ T_σ`: the part of
//!   `Z` seen through `σ` lies in the cone over `σ` scaled by `T_σ` about `o`.
//!   Every ray from `o` meets some `σ`, so
//!   `vol(Z) ≤ Σ_σ T_σⁿ |D_σ| / n!` and `Z ⊆ conv({o} ∪ {o + T_σ(w_k − o)})`.
//!   Each `σ` takes the smallest `T_σ` over the half-spaces best aligned with
//!   its normal (the sandwich queries the facets' own normals, so `T_σ → 1`
//!   as it refines).
//!
//! Every quantity is rounded outward: the differences `w_k − o` carry their
//! rounding, the dot products their error bounds, `T_σ` and its power are
//! rounded up.

use super::certify::{closed_oriented, cone_dets, degenerate_pad, factorial, ray_degree};
use super::det::{diff_with_radius, gamma};
use super::hull::facet_plane;

/// Candidate half-spaces tried per facet (the best aligned with its normal).
const CANDIDATES: usize = 6;

/// Certified bounds from one hull and apex.
#[derive(Debug, Clone)]
pub(crate) struct Cover {
    pub inner: f64,
    /// `None` when some facet has no half-space with `dᵀ(w_k − o) > 0` at
    /// all its vertices (its normal was not queried yet).
    pub outer: Option<f64>,
    /// `T_σ` per facet (`∞` where none was found).
    pub scale: Vec<f64>,
}

/// Volume of the box `[lo, hi]`, rounded up.
pub(crate) fn box_volume(lo: &[f64], hi: &[f64]) -> f64 {
    let n = lo.len();
    let v: f64 = lo.iter().zip(hi).map(|(l, h)| (h - l).max(0.0)).product();
    v * (1.0 + gamma(2 * n)) + f64::MIN_POSITIVE
}

/// The bounds of the module docs for the facets `facets` of the hull of
/// `points` seen from `o`, with the certified half-spaces `halfspaces`; `None`
/// when the complex is not closed, a cone is certified negative or the degree
/// is not one.
pub(crate) fn cover(
    points: &[Vec<f64>],
    facets: &[Vec<usize>],
    o: &[f64],
    halfspaces: &[(Vec<f64>, f64)],
) -> Option<Cover> {
    let n = o.len();
    if !closed_oriented(facets) {
        return None;
    }
    let dets = cone_dets(points, facets, o)?;
    if dets.iter().any(|d| d.1 < 0.0) {
        return None;
    }
    if ray_degree(points, facets, &dets, o) != Some(1) {
        return None;
    }
    let rho_max = points
        .iter()
        .map(|p| p.iter().zip(o).map(|(a, b)| (a - b) * (a - b)).sum::<f64>())
        .fold(0.0, f64::max)
        .sqrt()
        * (1.0 + gamma(2 * n));
    let pad = degenerate_pad(points, facets, &dets, o, rho_max);
    let inner_sum: f64 = dets.iter().map(|d| d.0.max(0.0)).sum();
    let inner = (inner_sum * (1.0 - gamma(dets.len() + n)) / factorial(n) * (1.0 - gamma(2)) - pad)
        * (1.0 - gamma(2));
    // Unit normals and offsets relative to o of the half-spaces.
    let rel: Vec<(f64, f64)> = halfspaces
        .iter()
        .map(|(d, h)| {
            let (mut v, mut a) = (*h, h.abs());
            for (dk, ok) in d.iter().zip(o) {
                let t = dk * ok;
                v -= t;
                a += t.abs();
            }
            // h̄ − dᵀo, rounded up, and ‖d‖.
            let up = v + gamma(n + 1) * a + f64::MIN_POSITIVE;
            (up, d.iter().map(|x| x * x).sum::<f64>().sqrt())
        })
        .collect();
    let mut outer_sum = 0.0;
    let mut scale = Vec::with_capacity(facets.len());
    let (mut diff, mut rad) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for (f, det) in facets.iter().zip(&dets) {
        let normal = facet_plane(points, f, o).map(|p| p.0);
        // The half-spaces best aligned with the facet's normal.
        let mut cands: Vec<(f64, usize)> = halfspaces
            .iter()
            .enumerate()
            .map(|(j, (d, _))| {
                let align = match &normal {
                    Some(a) => {
                        d.iter().zip(a).map(|(x, y)| x * y).sum::<f64>()
                            / rel[j].1.max(f64::MIN_POSITIVE)
                    }
                    None => 0.0,
                };
                (align, j)
            })
            .collect();
        cands.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut best = f64::INFINITY;
        for &(_, j) in cands.iter().take(CANDIDATES.max(1)) {
            let d = &halfspaces[j].0;
            let num = rel[j].0;
            if num.is_nan() || num <= 0.0 {
                continue;
            }
            // min_k dᵀ(w_k − o), rounded down.
            let mut low = f64::INFINITY;
            for &v in f {
                diff.clear();
                rad.clear();
                diff_with_radius(&points[v], o, &mut diff, &mut rad);
                let (mut s, mut a, mut e) = (0.0, 0.0, 0.0);
                for k in 0..n {
                    let t = d[k] * diff[k];
                    s += t;
                    a += t.abs();
                    e += d[k].abs() * rad[k];
                }
                low = low.min(s - gamma(n) * a - e * (1.0 + gamma(n)) - f64::MIN_POSITIVE);
            }
            if low > 0.0 {
                best = best.min(num / low * (1.0 + 2.0 * f64::EPSILON));
            }
        }
        let piece = best.powi(n as i32) * (1.0 + gamma(2 * n)) * det.0.abs().max(det.1.abs());
        outer_sum += piece;
        scale.push(best);
    }
    let outer = outer_sum * (1.0 + gamma(facets.len() + n)) / factorial(n) * (1.0 + gamma(2))
        + f64::MIN_POSITIVE;
    Some(Cover {
        inner: inner.max(0.0),
        outer: outer.is_finite().then_some(outer),
        scale,
    })
}
