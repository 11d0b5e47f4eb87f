//! Weak-duality certificates: sound bounds from any multipliers.
//!
//! For `Z = (G, c, A, b, C)` and any `λ ∈ ℝ^{n_c}`, Lagrangian duality gives
//!
//! $$ \sup_{\xi \in C,\ A\xi = b} g^\top\xi \;\le\; b^\top\lambda + \sum_j \sigma_{C_j}(g_j - A_j^\top\lambda), $$
//!
//! whatever the accuracy of `λ`. With `g = Gᵀd` this bounds `h_Z(d) − dᵀc`;
//! with `g = 0` a negative right-hand side proves `Z = ∅`.
//! The evaluation below rounds every step outward, so the returned number is an
//! upper bound of the exact right-hand side, hence of the supremum.

use crate::block::{Block, up};
use crate::ccg::Ccg;

/// An evaluated weak-duality bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DualBound {
    /// The bound, rounded upward (may be `+∞`).
    pub value: f64,
}

/// `γ_m`: the relative error bound of an `m`-term floating-point dot product.
fn gamma(m: usize) -> f64 {
    let mu = (m + 2) as f64 * f64::EPSILON;
    mu / (1.0 - mu).max(0.5)
}

/// Evaluates `bᵀλ + Σ_j σ_{C_j}(g_j − A_jᵀλ)` rounded upward.
///
/// Cone blocks contribute `+∞` unless their residual lies in the polar cone
/// with margin; for a non-negative column whose `A` column has a single
/// non-zero, `λ` is first repaired (shifted on that row) so that its residual
/// is strictly non-positive — a different `λ` is as valid as any other.
pub(crate) fn dual_bound(set: &Ccg, g: &[f64], lambda: &[f64]) -> DualBound {
    dual_bound_inexact(set, g, None, lambda)
}

/// As [`dual_bound`] for a `g` known only up to `|g_j − ĝ_j| ≤ g_err_j`
/// (e.g. `g = Gᵀd` computed in floating point, see [`dot_error_bounds`]): the
/// bound holds for every `g` in that range.
pub(crate) fn dual_bound_inexact(
    set: &Ccg,
    g: &[f64],
    g_err: Option<&[f64]>,
    lambda: &[f64],
) -> DualBound {
    debug_assert_eq!(g.len(), set.n_generators());
    debug_assert_eq!(lambda.len(), set.n_constraints());
    if !lambda.iter().all(|v| v.is_finite()) {
        return DualBound {
            value: f64::INFINITY,
        };
    }
    let mut lambda = lambda.to_vec();
    let mut best = evaluate(set, g, g_err, &lambda);
    for _ in 0..3 {
        if best.1.is_empty() {
            break;
        }
        for &(j, needed) in &best.1 {
            if let Some((r, a)) = single_nonzero(set, j) {
                lambda[r] += needed / a;
            }
        }
        let next = evaluate(set, g, g_err, &lambda);
        if next.0 < best.0 || best.0.is_infinite() {
            best = next;
        } else {
            break;
        }
    }
    DualBound { value: best.0 }
}

/// Componentwise bounds on the rounding error of `mᵀx` as computed by
/// `mat_t_vec`: `|fl((mᵀx)_j) − (mᵀx)_j| ≤ γ_{r+1} Σ_i |m_ij x_i|` (plus an
/// underflow allowance when any product is non-zero). Zero for columns whose
/// products all vanish, so exactly known entries stay exact.
pub(crate) fn dot_error_bounds(m: faer::MatRef<'_, f64>, x: &[f64]) -> Vec<f64> {
    let gam = gamma(m.nrows() + 1);
    (0..m.ncols())
        .map(|j| {
            let mut mag = 0.0;
            let mut any = false;
            for (i, xi) in x.iter().enumerate() {
                let v = m[(i, j)];
                if v != 0.0 && *xi != 0.0 {
                    any = true;
                    mag += (v * xi).abs();
                }
            }
            if any {
                gam * mag + (m.nrows() + 1) as f64 * f64::MIN_POSITIVE
            } else {
                0.0
            }
        })
        .collect()
}

fn single_nonzero(set: &Ccg, j: usize) -> Option<(usize, f64)> {
    let a = set.a();
    let mut found = None;
    for i in 0..a.nrows() {
        let v = a[(i, j)];
        if v != 0.0 {
            if found.is_some() {
                return None;
            }
            found = Some((i, v));
        }
    }
    found
}

/// Returns the bound and the non-negative columns whose residual is not
/// provably `≤ 0`, with the decrease of `y_j` needed (`> 0`).
fn evaluate(
    set: &Ccg,
    g: &[f64],
    g_err: Option<&[f64]>,
    lambda: &[f64],
) -> (f64, Vec<(usize, f64)>) {
    let a = set.a();
    let nc = set.n_constraints();
    let gam = gamma(nc + 1);
    let mut total = 0.0_f64;
    let mut mag = 0.0_f64;
    for (bi, li) in set.b().iter().zip(lambda) {
        total += bi * li;
        mag += (bi * li).abs();
    }
    let mut violations = Vec::new();
    let mut y = Vec::new();
    let mut e = Vec::new();
    for (blk, range) in set.block_ranges() {
        y.clear();
        e.clear();
        for j in range.clone() {
            let mut yj = g[j];
            let mut mj = g[j].abs();
            for i in 0..nc {
                let p = a[(i, j)] * lambda[i];
                yj -= p;
                mj += p.abs();
            }
            y.push(yj);
            let input_err = g_err.map_or(0.0, |err| err[j]);
            e.push(gam * mj + input_err + f64::MIN_POSITIVE);
        }
        let k = y.len();
        let sigma = match blk {
            Block::Linf(_) => up(y.iter().zip(&e).map(|(v, ev)| v.abs() + ev).sum(), k),
            Block::L2(_) => up(
                y.iter()
                    .zip(&e)
                    .map(|(v, ev)| (v.abs() + ev).powi(2))
                    .sum::<f64>()
                    .sqrt(),
                k + 2,
            ),
            Block::L1(_) => y
                .iter()
                .zip(&e)
                .fold(0.0_f64, |m, (v, ev)| m.max(v.abs() + ev)),
            Block::NonNegative(_) => {
                let mut s = 0.0;
                for (off, (v, ev)) in y.iter().zip(&e).enumerate() {
                    if v + ev > 0.0 {
                        s = f64::INFINITY;
                        violations.push((range.start + off, v + 2.0 * ev + 1e-300));
                    }
                }
                s
            }
            Block::SecondOrderCone(_) => {
                let head = -y[0] - e[0];
                let tail = up(
                    y[1..]
                        .iter()
                        .zip(&e[1..])
                        .map(|(v, ev)| (v.abs() + ev).powi(2))
                        .sum::<f64>()
                        .sqrt(),
                    k + 2,
                );
                if head >= tail { 0.0 } else { f64::INFINITY }
            }
        };
        total += sigma;
        mag += sigma.abs();
    }
    if total.is_nan() {
        return (f64::INFINITY, violations);
    }
    let value = total + gamma(set.n_generators() + nc) * mag + f64::MIN_POSITIVE;
    (value, violations)
}
