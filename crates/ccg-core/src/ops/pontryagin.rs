//! The Pontryagin (Minkowski) difference `Z ⊖ W = {x : x + W ⊆ Z}` with a
//! zonotope or box `W`.

use faer::Mat;

use crate::block::Block;
use crate::ccg::Ccg;
use crate::error::{CcgError, Result, ensure_dim};
use crate::query::hull::IntervalHull;
use crate::query::support::SupportSolver;

/// Most generators of `W` the exact method accepts: the representation
/// doubles with each one.
pub const MAX_EXACT_GENERATORS: usize = 10;

/// How [`Ccg::pontryagin_difference`] computes.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum PontryaginMethod {
    /// Exact: one intersection per generator of `W`
    /// (`Z ⊖ [−g, g] = (Z + g) ∩ (Z − g)`), so `2^m` copies of `Z` for `m`
    /// generators (at most [`MAX_EXACT_GENERATORS`]).
    Exact,
    /// Outer bound: the template polytope `{x : dᵀx ≤ h̄_Z(d) − h_W(d)}`
    /// over the coordinate directions `±e_i` and these directions (each with
    /// both signs; empty: the octagonal directions `(e_i ± e_k)/√2`).
    Template(Vec<Vec<f64>>),
}

impl Ccg {
    /// The Pontryagin difference `Z ⊖ W = {x : x + W ⊆ Z} = ⋂_{w ∈ W} (Z − w)`
    /// with a zonotope or box `W = ⟨c_w, G_w⟩` (ℓ∞ blocks, no constraints).
    ///
    /// * [`PontryaginMethod::Exact`]: `Z ⊖ W = (Z − c_w) ⊖ ⨁_j [−g_j, g_j]`
    ///   and, for a convex `Z` and a segment, `Z ⊖ [−g, g] = (Z − g) ∩ (Z + g)`
    ///   (a point of the segment is a convex combination of its ends), one
    ///   exact intersection per generator.
    /// * [`PontryaginMethod::Template`]: since `(Z ⊖ W) ⊕ W ⊆ Z`,
    ///   `h_{Z⊖W}(d) ≤ h_Z(d) − h_W(d)` in every direction, so
    ///   `{x : dᵀx ≤ h̄_Z(d) − h_W(d)}` over a set of directions contains
    ///   `Z ⊖ W` ([Scott16, Thm. 1] writes it as a constrained zonotope with
    ///   the certified box). Exact when `Z` is a polytope whose facet normals
    ///   are among the directions.
    ///
    /// An empty difference (the template's box has `lo > hi`, or a row
    /// proves it) is returned as the empty set `{c : 0 = 1}`.
    ///
    /// # Comparison
    /// CORA's `conZonotope/minkDiff` (`exact`) intersects `Z − v` over the
    /// vertices `v` of `W` (`2^m` sets for a zonotope, built the same way by
    /// ZonoOpt's `pontry_diff` with `exact = true`: one intersection per
    /// generator). Both offer inner approximations (`inner:Vinod`, ZonoOpt's
    /// `exact = false`), which are not offered here; the template method is
    /// an outer bound instead.
    ///
    /// # Soundness
    /// `Exact`: exact in exact arithmetic; each translation by `±g` is
    /// rounded once, as [`Ccg::translate`]. `Template`: an outer bound; the
    /// offsets are certified support values of `Z` (weak duality, rounded up)
    /// minus `h_W(d) = dᵀc_w + Σ_j |dᵀg_j|` rounded down, and a zero-width or
    /// inverted box is certified by the same bounds.
    ///
    /// # Errors
    /// [`CcgError::DimensionMismatch`] for different dimensions;
    /// [`CcgError::InvalidArgument`] if `W` is not a zonotope, has more than
    /// [`MAX_EXACT_GENERATORS`] generators for `Exact`, or a template
    /// direction is zero, non-finite or of the wrong length;
    /// [`CcgError::Unbounded`] if `Z` is unbounded along a template
    /// direction (`Template`).
    ///
    /// # Examples
    /// ```
    /// use ccg_core::{Ccg, PontryaginMethod};
    /// let z = Ccg::interval(&[-2.0, -2.0], &[2.0, 2.0]).unwrap();
    /// let w = Ccg::interval(&[-0.5, -1.0], &[0.5, 1.0]).unwrap();
    /// let d = z.pontryagin_difference(&w, &PontryaginMethod::Exact).unwrap();
    /// let hull = d.interval_hull().unwrap();
    /// assert!((hull.hi[0] - 1.5).abs() < 1e-6 && (hull.hi[1] - 1.0).abs() < 1e-6);
    /// ```
    pub fn pontryagin_difference(&self, w: &Ccg, method: &PontryaginMethod) -> Result<Ccg> {
        ensure_dim("pontryagin_difference", self.dim(), w.dim())?;
        if w.n_constraints() > 0 || !w.blocks().iter().all(|b| matches!(b, Block::Linf(_))) {
            return Err(CcgError::InvalidArgument {
                op: "pontryagin_difference",
                reason: "the subtrahend must be a zonotope or a box (ℓ∞ blocks, no constraints)"
                    .into(),
            });
        }
        let n = self.dim();
        let gens: Vec<Vec<f64>> = (0..w.n_generators())
            .map(|j| (0..n).map(|i| w.g()[(i, j)]).collect::<Vec<f64>>())
            .filter(|g| g.iter().any(|v| *v != 0.0))
            .collect();
        match method {
            PontryaginMethod::Exact => {
                if gens.len() > MAX_EXACT_GENERATORS {
                    return Err(CcgError::InvalidArgument {
                        op: "pontryagin_difference",
                        reason: format!(
                            "{} generators: the exact difference needs 2^{} copies (at most {MAX_EXACT_GENERATORS} generators; use the template method)",
                            gens.len(),
                            gens.len()
                        ),
                    });
                }
                let neg: Vec<f64> = w.c().iter().map(|v| -v).collect();
                let mut z = self.translate(&neg)?;
                for g in &gens {
                    let minus: Vec<f64> = g.iter().map(|v| -v).collect();
                    z = z.translate(g)?.intersect(&z.translate(&minus)?)?;
                }
                Ok(z)
            }
            PontryaginMethod::Template(extra) => template(self, w.c(), &gens, extra),
        }
    }
}

/// `h_W(d) = dᵀc_w + Σ_j |dᵀg_j|`, rounded down.
fn support_lower(d: &[f64], c: &[f64], gens: &[Vec<f64>]) -> f64 {
    let mut v = 0.0;
    let mut a = 0.0;
    for (x, y) in d.iter().zip(c) {
        v += x * y;
        a += (x * y).abs();
    }
    for g in gens {
        let (mut s, mut sa) = (0.0, 0.0);
        for (x, y) in d.iter().zip(g) {
            s += x * y;
            sa += (x * y).abs();
        }
        // |dᵀg| ≥ |s| − error(s).
        v += (s.abs() - (d.len() + 2) as f64 * f64::EPSILON * sa).max(0.0);
        a += sa;
    }
    v - (d.len() + gens.len() + 3) as f64 * f64::EPSILON * a - f64::MIN_POSITIVE
}

fn template(z: &Ccg, c_w: &[f64], gens: &[Vec<f64>], extra: &[Vec<f64>]) -> Result<Ccg> {
    let n = z.dim();
    let mut dirs: Vec<Vec<f64>> = Vec::new();
    if extra.is_empty() {
        let s = std::f64::consts::FRAC_1_SQRT_2;
        for i in 0..n {
            for k in i + 1..n {
                for sign in [1.0, -1.0] {
                    let mut d = vec![0.0; n];
                    d[i] = s;
                    d[k] = sign * s;
                    dirs.push(d);
                }
            }
        }
    } else {
        for d in extra {
            ensure_dim("pontryagin_difference (template direction)", n, d.len())?;
            if !d.iter().all(|v| v.is_finite()) || d.iter().all(|v| *v == 0.0) {
                return Err(CcgError::InvalidArgument {
                    op: "pontryagin_difference",
                    reason: "template directions must be finite and non-zero".into(),
                });
            }
            dirs.push(d.clone());
        }
    }
    let mut solver = SupportSolver::new(z)?;
    let mut offset = |d: &[f64]| -> Result<f64> {
        let h = solver.support(d)?.upper;
        if !h.is_finite() {
            return Err(CcgError::Unbounded {
                op: "pontryagin_difference (template)",
            });
        }
        // h̄_Z(d) − h_W(d), rounded up.
        let v = h - support_lower(d, c_w, gens);
        Ok(v + v.abs() * f64::EPSILON + f64::MIN_POSITIVE)
    };
    let mut lo = vec![0.0; n];
    let mut hi = vec![0.0; n];
    let mut e = vec![0.0; n];
    for i in 0..n {
        e[i] = 1.0;
        hi[i] = offset(&e)?;
        e[i] = -1.0;
        lo[i] = -offset(&e)?;
        e[i] = 0.0;
    }
    if (0..n).any(|i| lo[i] > hi[i]) {
        return Ok(empty(n));
    }
    let mut rows: Vec<(Vec<f64>, f64)> = Vec::with_capacity(2 * dirs.len());
    for d in &dirs {
        let minus: Vec<f64> = d.iter().map(|v| -v).collect();
        rows.push((d.clone(), offset(d)?));
        rows.push((minus.clone(), offset(&minus)?));
    }
    let h = Mat::from_fn(rows.len(), n, |i, j| rows[i].0[j]);
    let k: Vec<f64> = rows.iter().map(|r| r.1).collect();
    match Ccg::from_halfspaces(h.as_ref(), &k, Some(&IntervalHull { lo, hi })) {
        Err(CcgError::EmptySet { .. }) => Ok(empty(n)),
        other => other,
    }
}

/// The empty set of `ℝⁿ`: `{c : 0 = 1}` (no generators).
fn empty(n: usize) -> Ccg {
    Ccg::from_parts_unchecked(
        Mat::zeros(n, 0),
        vec![0.0; n],
        Mat::zeros(1, 0),
        vec![1.0],
        Vec::new(),
    )
}
