//! Certificates for a floating-point hull: what makes its cones a bound.
//!
//! Let `S` be a complex of oriented simplices `σ = (w_1, …, w_n)` and `o` a
//! point. If
//! 1. `S` is a closed oriented pseudomanifold (every ridge lies in exactly
//!    two simplices, with opposite induced orientations),
//! 2. no cone determinant `D_σ = det[w_1 − o, …, w_n − o]` is certified
//!    negative, and
//! 3. one ray from `o`, chosen to meet no cone of uncertain sign and decided
//!    with margins, crosses `S` exactly once,
//!
//! then the radial projection of `S` from `o` has degree one: every ray from
//! `o` meets `S`, and the cones `conv(o, σ)` cover every direction once, up
//! to the *degenerate* cones (determinant enclosing 0), whose possible
//! overlap is bounded by [`degenerate_pad`]. [`super::cover`] turns this
//! into an inner and an outer volume bound.
//!
//! Every determinant is enclosed rigorously ([`super::det`]), the
//! differences `w_i − o` with their rounding.

use std::collections::HashMap;

use super::det::{det_bounds, diff_with_radius, gamma};

/// Certified cone determinants `[lo, hi]` of every facet from `o` (`None`
/// if one is not finite). An enclosure containing 0 marks a *degenerate*
/// cone (a sliver or a tiny facet): see [`degenerate_pad`].
pub(crate) fn cone_dets(
    points: &[Vec<f64>],
    facets: &[Vec<usize>],
    o: &[f64],
) -> Option<Vec<(f64, f64)>> {
    let n = o.len();
    let mut out = Vec::with_capacity(facets.len());
    let (mut m, mut r) = (Vec::with_capacity(n * n), Vec::with_capacity(n * n));
    for f in facets {
        m.clear();
        r.clear();
        for &v in f {
            diff_with_radius(&points[v], o, &mut m, &mut r);
        }
        let (lo, hi) = det_bounds(&m, &r, n);
        if !(lo.is_finite() && hi.is_finite()) {
            return None;
        }
        out.push((lo, hi));
    }
    Some(out)
}

/// A bound on the volume of the region the rays from `o` through the
/// degenerate cones (enclosure containing 0) sweep within `rho_max` of `o`:
/// each such cone scaled about `o` by `rho_max / ρ_min(σ)` (`ρ_min` the
/// distance of its nearest vertex) covers that part of its rays, and has
/// volume at most `|D_σ|·(rho_max/ρ_min)ⁿ / n!`. The outer bound adds it
/// (those rays may meet the boundary only there, where no plane was
/// checked); the inner bound subtracts it (a degenerate cone of the wrong
/// orientation could make others overlap only there).
pub(crate) fn degenerate_pad(
    points: &[Vec<f64>],
    facets: &[Vec<usize>],
    dets: &[(f64, f64)],
    o: &[f64],
    rho_max: f64,
) -> f64 {
    let n = o.len();
    let mut pad = 0.0;
    for (f, &(lo, hi)) in facets.iter().zip(dets) {
        if lo > 0.0 {
            continue;
        }
        let rho_min = f
            .iter()
            .map(|&v| {
                points[v]
                    .iter()
                    .zip(o)
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
                    .sqrt()
            })
            .fold(f64::INFINITY, f64::min)
            * (1.0 - 4.0 * f64::EPSILON);
        if rho_min.is_nan() || rho_min <= 0.0 {
            return f64::INFINITY;
        }
        let ratio = (rho_max / rho_min) * (1.0 + 4.0 * f64::EPSILON);
        pad += lo.abs().max(hi.abs()) * ratio.powi(n as i32);
    }
    pad * (1.0 + gamma(facets.len() + 2 * n)) / factorial(n)
}

/// Whether the oriented simplices form a closed oriented pseudomanifold.
pub(crate) fn closed_oriented(facets: &[Vec<usize>]) -> bool {
    let mut ridges: HashMap<Vec<usize>, (u8, i8)> = HashMap::new();
    for f in facets {
        for t in 0..f.len() {
            let mut ridge: Vec<usize> = f
                .iter()
                .enumerate()
                .filter(|&(s, _)| s != t)
                .map(|(_, &v)| v)
                .collect();
            // Induced orientation (−1)^t times the parity of sorting.
            let mut sign: i8 = if t % 2 == 0 { 1 } else { -1 };
            for i in 0..ridge.len() {
                for j in i + 1..ridge.len() {
                    if ridge[i] > ridge[j] {
                        sign = -sign;
                    }
                }
            }
            ridge.sort_unstable();
            let e = ridges.entry(ridge).or_insert((0, 0));
            e.0 = e.0.saturating_add(1);
            e.1 += sign;
        }
    }
    !facets.is_empty() && ridges.values().all(|&(count, sum)| count == 2 && sum == 0)
}

/// The signed number of crossings (`+1` for a positive cone, `−1` for a
/// negative one) of a ray from `o` with the simplices: the degree of the
/// radial projection of a closed oriented complex. The rays tried go through
/// the centroids of the largest certified cones (so one crossing is clear),
/// and a ray is used only if every crossing test is decided with a margin
/// and it meets no cone of uncertain sign; `None` if no ray qualifies.
pub(crate) fn ray_degree(
    points: &[Vec<f64>],
    facets: &[Vec<usize>],
    dets: &[(f64, f64)],
    o: &[f64],
) -> Option<i64> {
    let n = o.len();
    let mut order: Vec<usize> = (0..facets.len()).filter(|&f| dets[f].0 > 0.0).collect();
    order.sort_by(|&a, &b| dets[b].0.total_cmp(&dets[a].0));
    let margin = 1e-9;
    let m = n + 1;
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let (mut a, mut b) = (vec![0.0; m * m], vec![0.0; m]);
    'rays: for &f0 in order.iter().take(8) {
        // Through the centroid, nudged off any symmetric position by a
        // thousandth of the simplex's size.
        let mut dir: Vec<f64> = (0..n)
            .map(|k| facets[f0].iter().map(|&v| points[v][k]).sum::<f64>() / n as f64 - o[k])
            .collect();
        let size = facets[f0]
            .iter()
            .map(|&v| {
                points[v]
                    .iter()
                    .zip(&points[facets[f0][0]])
                    .map(|(a, b)| (a - b).abs())
                    .sum::<f64>()
            })
            .fold(0.0, f64::max);
        for x in dir.iter_mut() {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            *x += 1e-3 * size * ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
        }
        let dnorm = dir.iter().map(|v| v * v).sum::<f64>().sqrt();
        let unit: Vec<f64> = dir.iter().map(|v| v / dnorm).collect();
        let mut count = 0;
        for (f, det) in facets.iter().zip(dets) {
            // Far from the ray: a simplex lies in the ball of its diameter
            // around any vertex, so a vertex farther than that from the
            // line (with a 1 % margin) proves no crossing.
            let mut diam: f64 = 0.0;
            for (i, &v) in f.iter().enumerate() {
                for &w in &f[i + 1..] {
                    let d2: f64 = points[v]
                        .iter()
                        .zip(&points[w])
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum();
                    diam = diam.max(d2.sqrt());
                }
            }
            let w0: Vec<f64> = points[f[0]].iter().zip(o).map(|(a, b)| a - b).collect();
            let along: f64 = w0.iter().zip(&unit).map(|(a, b)| a * b).sum();
            let off2: f64 = w0
                .iter()
                .zip(&unit)
                .map(|(a, b)| (a - along * b).powi(2))
                .sum();
            if off2.sqrt() > 1.01 * diam + 1e-9 * along.abs() {
                continue;
            }
            // o + s·dir = Σ λ_i w_i, Σ λ_i = 1: n + 1 unknowns.
            for k in 0..n {
                for (i, &v) in f.iter().enumerate() {
                    a[k * m + i] = points[v][k] - o[k];
                }
                a[k * m + n] = -dir[k];
                b[k] = 0.0;
            }
            for i in 0..n {
                a[n * m + i] = 1.0;
            }
            a[n * m + n] = 0.0;
            b[n] = 1.0;
            let degenerate = det.0 <= 0.0 && det.1 >= 0.0;
            if degenerate {
                // A sliver: the ray misses it if it misses its affine hull by
                // a clear margin; otherwise this ray is not used.
                if line_misses_flat(points, f, o, &unit) {
                    continue;
                }
                continue 'rays;
            }
            let Some(x) = solve(&mut a, &mut b, m) else {
                // Parallel to the ray: no crossing.
                continue;
            };
            let crosses = x[..n].iter().all(|&l| l > margin) && x[n] > margin;
            let clear = crosses || x[..n].iter().any(|&l| l < -margin) || x[n] < -margin;
            if !clear {
                continue 'rays;
            }
            if crosses {
                if det.0 > 0.0 {
                    count += 1;
                } else if det.1 < 0.0 {
                    count -= 1;
                } else {
                    continue 'rays;
                }
            }
        }
        return Some(count);
    }
    None
}

/// Whether the line `o + s·u` misses the affine hull of the points `f` by a
/// clear margin (`10⁻⁹` of their distance from `o`): the residual of
/// `w_1 − o` after projecting out an orthonormal basis of the edges and
/// `u` (rank-revealing Gram–Schmidt, twice).
fn line_misses_flat(points: &[Vec<f64>], f: &[usize], o: &[f64], u: &[f64]) -> bool {
    let w1 = &points[f[0]];
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let project = |v: &mut Vec<f64>, basis: &[Vec<f64>]| {
        for _ in 0..2 {
            for b in basis {
                let d: f64 = v.iter().zip(b).map(|(x, y)| x * y).sum();
                v.iter_mut().zip(b).for_each(|(x, y)| *x -= d * y);
            }
        }
    };
    let mut scale: f64 = 0.0;
    let mut candidates: Vec<Vec<f64>> = vec![u.to_vec()];
    for &v in &f[1..] {
        candidates.push(points[v].iter().zip(w1).map(|(a, b)| a - b).collect());
    }
    for mut c in candidates {
        let before = c.iter().map(|x| x * x).sum::<f64>().sqrt();
        scale = scale.max(before);
        project(&mut c, &basis);
        let after = c.iter().map(|x| x * x).sum::<f64>().sqrt();
        if after > 1e-7 * before && after > 0.0 {
            basis.push(c.iter().map(|x| x / after).collect());
        }
    }
    let mut r: Vec<f64> = w1.iter().zip(o).map(|(a, b)| a - b).collect();
    let dist = r.iter().map(|x| x * x).sum::<f64>().sqrt();
    project(&mut r, &basis);
    r.iter().map(|x| x * x).sum::<f64>().sqrt() > 1e-9 * dist.max(scale)
}

/// Gaussian elimination with partial pivoting (`a` row-major, destroyed).
pub(crate) fn solve(a: &mut [f64], b: &mut [f64], m: usize) -> Option<Vec<f64>> {
    for k in 0..m {
        let p = (k..m).max_by(|&x, &y| a[x * m + k].abs().total_cmp(&a[y * m + k].abs()))?;
        if a[p * m + k] == 0.0 {
            return None;
        }
        for j in 0..m {
            a.swap(k * m + j, p * m + j);
        }
        b.swap(k, p);
        for i in k + 1..m {
            let f = a[i * m + k] / a[k * m + k];
            for j in k..m {
                a[i * m + j] -= f * a[k * m + j];
            }
            b[i] -= f * b[k];
        }
    }
    let mut x = vec![0.0; m];
    for i in (0..m).rev() {
        let s: f64 = (i + 1..m).map(|j| a[i * m + j] * x[j]).sum();
        x[i] = (b[i] - s) / a[i * m + i];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// `n!` as a float (exact for `n ≤ 18`).
pub(crate) fn factorial(n: usize) -> f64 {
    (1..=n).map(|k| k as f64).product()
}
