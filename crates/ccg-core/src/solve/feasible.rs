//! Primal certificates of non-emptiness: a checked point instead of the
//! solver's word.
//!
//! Given `ξ` (from any solve, successful or not) for `Z = (G, c, A, b, C)`,
//! the point proves `Z ≠ ∅` if some *exact* correction `ξ' = ξ − δ` satisfies
//! `Aξ' = b` and `ξ' ∈ C`. The residual `r = Aξ − b` is only known up to
//! rounding, and `δ` is computed in floating point, so the argument goes
//! through a right inverse that is checked, not trusted:
//!
//! 1. The rows are brought to unit size by powers of two `D` (exactly: rows
//!    below `2⁻⁵⁰⁰` are first multiplied by `2⁶⁰⁰`, which is exact and keeps
//!    the solution set), so that nothing below depends on the magnitude of
//!    `A` or `b`. Rows that are exactly `0 = 0`, and rows that are exact
//!    power-of-two multiples of an earlier row (offsets included), are
//!    dropped: they hold whenever the kept rows do.
//! 2. `X̃ ≈ Ãᵀ(ÃÃᵀ)⁻¹` for `Ã = D⁻¹A`, from a Householder QR of `Ãᵀ` (its
//!    accuracy degrades with `cond(A)`, not `cond(A)²`; any `X̃` will do, its
//!    quality only decides whether the check passes).
//! 3. `ρ ≥ ‖I − D⁻¹AX̃‖_F`, with the rounding error bound of every entry
//!    (`γ_n (|A||X̃|)_{ik} + nη₀`, see `rounding`). If `ρ < 1/2`, `D⁻¹AX̃` is
//!    invertible with `‖(D⁻¹AX̃)⁻¹‖₂ ≤ 1/(1 − ρ)`, and `δ = X̃(D⁻¹AX̃)⁻¹D⁻¹r`
//!    solves `Aδ = r` exactly with `‖δ‖₂ ≤ ‖X̃‖_F ‖D⁻¹r‖₂ / (1 − ρ)`.
//! 4. `‖D⁻¹r‖₂` is bounded with the rounding error of each residual entry,
//!    relative to the magnitudes `Σ_j |A_ij ξ_j| + |b_i|`, plus the error
//!    `b_err_i` of an offset that is itself rounded.
//! 5. Each block then needs its margin to absorb `δ`: a ball block
//!    `‖ξ_j‖ + κ_j‖δ‖₂ ≤ 1` (`κ_j = 1` for ℓ∞ and ℓ2, `√k` for ℓ1), an orthant
//!    `min_i ξ_i ≥ ‖δ‖₂`, a second-order cone `ξ_0 − ‖ξ_{1..}‖₂ ≥ √2‖δ‖₂`.
//!
//! Before the bound is taken, `ξ` is projected onto `Aξ = b` with the same
//! `X̃` (at most two steps `ξ ← ξ − X̃D⁻¹r`, kept only while they shrink the
//! residual): a solver's point that is feasible to `1e-8` then leaves a
//! residual of rounding size, and the slack `1 − t*` of a strictly interior
//! point absorbs it even when `A` is ill-conditioned.
//!
//! A cone block on the boundary of its cone (an active half-space slack)
//! leaves no margin for `δ`. If the first check fails, it is repeated with
//! every cone block *fixed*: its entries are pushed exactly into the cone
//! (an orthant entry raised to `0`, a cone head raised to the rounded-up norm
//! of its tail), left out of the correction (`δ` lives on the ball columns
//! only, through a right inverse of those columns), and checked exactly.

use std::cell::OnceCell;
use std::collections::HashMap;

use faer::Mat;

use crate::block::Block;
use crate::ccg::Ccg;
use crate::rounding::{
    ETA, add_up, div_up, dot_error, mul_up, norm2_up, pow2_floor, sub_down, sum_up,
};

/// Largest number of equality rows the primal check handles (it is
/// `O(n_c² n_g)` with dense matrices; larger sets are not certified
/// non-empty).
const MAX_ROWS: usize = 400;

/// Rows whose largest entry is below this are pre-scaled by [`TINY_ROW_SCALE`].
const TINY_ROW: f64 = 3.054936363499605e-151; // 2⁻⁵⁰⁰

/// Exact pre-scaling of tiny rows (`2⁶⁰⁰`).
const TINY_ROW_SCALE: f64 = 4.149515568880993e180;

/// A point proved to be in the set: `ξ` within `delta` (2-norm) of an exact
/// member whose ball blocks have norm at most `1 − margin`.
#[derive(Debug, Clone)]
pub(crate) struct CertifiedPoint {
    /// Certified scale margin `1 − max_j ‖ξ'_j‖` over the ball blocks (`1`
    /// when the set has none).
    pub margin: f64,
    /// The (projected) floating-point point that was checked.
    pub xi: Vec<f64>,
    /// Upper bound of `‖ξ − ξ'‖₂` for the exact member `ξ'`.
    pub delta: f64,
}

/// A checked right inverse `X̃` of the scaled rows over some free columns.
struct RightInverse {
    /// Free column indices (the columns `X̃` acts on).
    free: Vec<usize>,
    /// `X̃`, `n_free × m`.
    x: Mat<f64>,
    /// Upper bound of `‖X̃‖_F`.
    x_norm: f64,
    /// Upper bound of `‖I − D⁻¹AX̃‖_F` (`< 1/2`).
    rho: f64,
}

/// The primal check of one set (with optional offset errors), caching the
/// right inverses it builds.
pub(crate) struct PrimalCheck {
    n_g: usize,
    blocks: Vec<(Block, std::ops::Range<usize>)>,
    /// Kept rows, pre-scaled, row-major (`m × n_g`).
    rows: Vec<Vec<f64>>,
    /// Their offsets and offset errors (pre-scaled).
    rhs: Vec<f64>,
    rhs_err: Vec<f64>,
    /// `1/D_i`, a power of two.
    inv_scale: Vec<f64>,
    /// `false` if some row can never be certified (a zero row with a
    /// non-zero or inexact offset, too many rows, non-finite data).
    usable: bool,
    all_free: OnceCell<Option<RightInverse>>,
    balls_free: OnceCell<Option<RightInverse>>,
}

impl PrimalCheck {
    /// Prepares the check for `set`, whose exact offsets lie within `b_err`
    /// of `set.b()` (empty: exact).
    pub(crate) fn new(set: &Ccg, b_err: &[f64]) -> Self {
        let n_g = set.n_generators();
        let a = set.a();
        let mut usable = true;
        let mut rows = Vec::new();
        let mut rhs = Vec::new();
        let mut rhs_err = Vec::new();
        let mut inv_scale = Vec::new();
        let mut seen: HashMap<Vec<u64>, ()> = HashMap::new();
        for i in 0..set.n_constraints() {
            let mut row: Vec<f64> = (0..n_g).map(|j| a[(i, j)]).collect();
            let mut bi = set.b()[i];
            let mut ei = b_err.get(i).copied().unwrap_or(0.0);
            let mut big = row.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            if big == 0.0 {
                if bi != 0.0 || ei != 0.0 {
                    usable = false;
                }
                continue;
            }
            if big < TINY_ROW {
                // Exact: every entry is scaled up, far from overflow.
                row.iter_mut().for_each(|v| *v *= TINY_ROW_SCALE);
                bi *= TINY_ROW_SCALE;
                ei = mul_up(ei, TINY_ROW_SCALE);
                big *= TINY_ROW_SCALE;
            }
            let inv = 1.0 / pow2_floor(big);
            // An exact power-of-two multiple of a kept row (same offset too)
            // adds nothing: normalise sign and scale, compare bits.
            if ei == 0.0 {
                let lead = row.iter().find(|v| **v != 0.0).copied().unwrap_or(1.0);
                let sign = if lead < 0.0 { -inv } else { inv };
                let exact = |v: f64| {
                    let w = v * sign;
                    // `+0` and `−0` are the same coefficient.
                    (w / sign == v).then_some(if w == 0.0 { 0 } else { w.to_bits() })
                };
                let key: Option<Vec<u64>> = row
                    .iter()
                    .copied()
                    .chain(std::iter::once(bi))
                    .map(exact)
                    .collect();
                if let Some(key) = key
                    && seen.insert(key, ()).is_some()
                {
                    continue;
                }
            }
            rows.push(row);
            rhs.push(bi);
            rhs_err.push(ei);
            inv_scale.push(inv);
        }
        if rows.len() > MAX_ROWS || !rhs.iter().chain(&rhs_err).all(|v| v.is_finite()) {
            usable = false;
        }
        PrimalCheck {
            n_g,
            blocks: set.block_ranges().collect(),
            rows,
            rhs,
            rhs_err,
            inv_scale,
            usable,
            all_free: OnceCell::new(),
            balls_free: OnceCell::new(),
        }
    }

    /// Certifies `xi` (after projection), first with every column free, then
    /// with the cone blocks fixed; `None` if neither check passes.
    pub(crate) fn certify(&self, xi: &[f64]) -> Option<CertifiedPoint> {
        if !self.usable || xi.len() != self.n_g || !xi.iter().all(|v| v.is_finite()) {
            return None;
        }
        if self.rows.is_empty() {
            return self.check_blocks(xi.to_vec(), 0.0, false);
        }
        if let Some(inv) = self
            .all_free
            .get_or_init(|| self.right_inverse(|_| true))
            .as_ref()
            && let Some(p) = self.attempt(inv, xi.to_vec(), false)
        {
            return Some(p);
        }
        let has_cone = self.blocks.iter().any(|(b, _)| !b.is_ball());
        if !has_cone {
            return None;
        }
        let inv = self
            .balls_free
            .get_or_init(|| self.right_inverse(|blk| blk.is_ball()))
            .as_ref()?;
        let mut fixed = xi.to_vec();
        for (blk, range) in &self.blocks {
            push_into_cone(*blk, &mut fixed[range.clone()]);
        }
        self.attempt(inv, fixed, true)
    }

    /// Projects, bounds the correction and checks the blocks.
    fn attempt(
        &self,
        inv: &RightInverse,
        mut xi: Vec<f64>,
        cones_fixed: bool,
    ) -> Option<CertifiedPoint> {
        self.project(inv, &mut xi);
        let r_norm = self.scaled_residual_bound(&xi)?;
        let delta = if r_norm == 0.0 {
            0.0
        } else {
            div_up(mul_up(inv.x_norm, r_norm), sub_down(1.0, inv.rho))
        };
        if !delta.is_finite() {
            return None;
        }
        self.check_blocks(xi, delta, cones_fixed)
    }

    /// The fl residual `D⁻¹(Aξ − b)` of the kept rows (an estimate).
    fn scaled_residual(&self, xi: &[f64]) -> Vec<f64> {
        self.rows
            .iter()
            .zip(&self.rhs)
            .zip(&self.inv_scale)
            .map(|((row, bi), inv)| {
                let s: f64 = row.iter().zip(xi).map(|(a, x)| a * x).sum::<f64>() - bi;
                s * inv
            })
            .collect()
    }

    /// Up to two projection steps `ξ_free ← ξ_free − X̃ D⁻¹ r`, each kept only
    /// if it shrinks the residual (a heuristic: the bound below is rigorous
    /// for whatever point comes out).
    fn project(&self, inv: &RightInverse, xi: &mut Vec<f64>) {
        let size = |r: &[f64]| r.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let mut r = self.scaled_residual(xi);
        let mut current = size(&r);
        for _ in 0..2 {
            if current == 0.0 || !current.is_finite() {
                return;
            }
            let mut next = xi.clone();
            for (k, &j) in inv.free.iter().enumerate() {
                let d: f64 = (0..r.len()).map(|i| inv.x[(k, i)] * r[i]).sum();
                next[j] -= d;
            }
            let r_next = self.scaled_residual(&next);
            let s = size(&r_next);
            if !(s < current) {
                return;
            }
            *xi = next;
            r = r_next;
            current = s;
        }
    }

    /// Upper bound of `‖D⁻¹(Aξ − b_exact)‖₂` (rigorous).
    fn scaled_residual_bound(&self, xi: &[f64]) -> Option<f64> {
        let mut bounds = Vec::with_capacity(self.rows.len());
        for (i, row) in self.rows.iter().enumerate() {
            let bi = self.rhs[i];
            let mut s = -bi;
            let mut mag = bi.abs();
            let mut terms = usize::from(bi != 0.0);
            for (a, x) in row.iter().zip(xi) {
                if *a != 0.0 && *x != 0.0 {
                    let p = a * x;
                    s += p;
                    mag += p.abs();
                    terms += 1;
                }
            }
            let e = add_up(add_up(s.abs(), dot_error(terms, mag)), self.rhs_err[i]);
            bounds.push(scale_up(e, self.inv_scale[i]));
        }
        let n = norm2_up(&bounds);
        n.is_finite().then_some(n)
    }

    /// `X̃` for the scaled rows over the columns of the blocks `free` accepts,
    /// with its checked `ρ`; `None` if the columns cannot carry the rows.
    fn right_inverse(&self, free: impl Fn(Block) -> bool) -> Option<RightInverse> {
        let cols: Vec<usize> = self
            .blocks
            .iter()
            .filter(|(blk, _)| free(*blk))
            .flat_map(|(_, r)| r.clone())
            .collect();
        let (m, nf) = (self.rows.len(), cols.len());
        if nf < m || m == 0 {
            return None;
        }
        // Ãᵀ (nf × m), each row of Ã scaled by its power of two.
        let at = Mat::from_fn(nf, m, |k, i| self.rows[i][cols[k]] * self.inv_scale[i]);
        let qr = at.qr();
        let q = qr.compute_thin_Q();
        let r = qr.thin_R();
        let mut y = q.transpose().to_owned();
        r.solve_upper_triangular_in_place(y.as_mut());
        let x = y.transpose().to_owned();
        if !(0..nf).all(|k| (0..m).all(|i| x[(k, i)].is_finite())) {
            return None;
        }
        // ρ ≥ ‖I − D⁻¹ A_F X̃‖_F with the error of every entry.
        let a_f = Mat::from_fn(m, nf, |i, k| self.rows[i][cols[k]]);
        let a_abs = Mat::from_fn(m, nf, |i, k| self.rows[i][cols[k]].abs());
        let x_abs = Mat::from_fn(nf, m, |k, i| x[(k, i)].abs());
        let prod = a_f.as_ref() * x.as_ref();
        let mag = a_abs.as_ref() * x_abs.as_ref();
        let mut entries = Vec::with_capacity(m * m);
        for i in 0..m {
            let inv = self.inv_scale[i];
            for k in 0..m {
                let target = if i == k { 1.0 } else { 0.0 };
                let diff = (target - prod[(i, k)] * inv).abs();
                // The scaled product may have lost η₀ in the subnormal range.
                let err = add_up(scale_up(dot_error(nf, mag[(i, k)]), inv), ETA);
                entries.push(add_up(add_up(diff, err), diff * f64::EPSILON));
            }
        }
        let rho = norm2_up(&entries);
        if !(rho < 0.5) {
            return None;
        }
        let flat: Vec<f64> = (0..nf)
            .flat_map(|k| (0..m).map(move |i| (k, i)))
            .map(|(k, i)| x[(k, i)])
            .collect();
        let x_norm = norm2_up(&flat);
        x_norm.is_finite().then_some(RightInverse {
            free: cols,
            x,
            x_norm,
            rho,
        })
    }

    /// The block test of step 5 for `ξ` and a correction of 2-norm at most
    /// `delta`. With `cones_fixed`, cone blocks are not corrected and must lie
    /// in their cones exactly.
    fn check_blocks(&self, xi: Vec<f64>, delta: f64, cones_fixed: bool) -> Option<CertifiedPoint> {
        let mut worst = 0.0_f64;
        let sqrt2 = std::f64::consts::SQRT_2.next_up();
        for (blk, range) in &self.blocks {
            let v = &xi[range.clone()];
            let k = v.len();
            match blk {
                Block::Linf(_) => {
                    let n = v.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()));
                    worst = worst.max(add_up(n, delta));
                }
                Block::L2(_) => {
                    worst = worst.max(add_up(norm2_up(v), delta));
                }
                Block::L1(_) => {
                    let n = sum_up(&v.iter().map(|x| x.abs()).collect::<Vec<_>>());
                    let kappa = (k as f64).sqrt().next_up();
                    worst = worst.max(add_up(n, mul_up(kappa, delta)));
                }
                Block::NonNegative(_) => {
                    let need = if cones_fixed { 0.0 } else { delta };
                    if v.iter().any(|&x| x < need) {
                        return None;
                    }
                }
                Block::SecondOrderCone(_) => {
                    let (h, t) = v.split_first()?;
                    let slack = if cones_fixed {
                        0.0
                    } else {
                        mul_up(sqrt2, delta)
                    };
                    if *h < add_up(norm2_up(t), slack) {
                        return None;
                    }
                }
            }
        }
        let margin = sub_down(1.0, worst);
        (margin > 0.0).then_some(CertifiedPoint { margin, xi, delta })
    }
}

/// `x·s` for a power of two `s`, rounded up (a subnormal result may have
/// lost up to `η₀`).
fn scale_up(x: f64, s: f64) -> f64 {
    let v = x * s;
    if v.is_nan() {
        f64::INFINITY
    } else if v < f64::MIN_POSITIVE && x != 0.0 {
        v + ETA
    } else {
        v
    }
}

/// Moves a cone block's entries exactly into the cone (balls untouched).
fn push_into_cone(blk: Block, v: &mut [f64]) {
    match blk {
        Block::NonNegative(_) => v.iter_mut().for_each(|x| *x = x.max(0.0)),
        Block::SecondOrderCone(_) => {
            if let Some((h, t)) = v.split_first_mut() {
                *h = h.max(norm2_up(t));
            }
        }
        _ => {}
    }
}

/// The certified scale margin of `xi` for `set` (exact offsets), or `None`;
/// see [`PrimalCheck`].
#[cfg(test)]
fn primal_margin(set: &Ccg, xi: &[f64]) -> Option<f64> {
    PrimalCheck::new(set, &[]).certify(xi).map(|p| p.margin)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checked_point_absorbs_small_residual_only() {
        // Disc ∩ disc: ξ = (ξ₁, ξ₂) with ξ₁ − ξ₂ = (1, 0), ‖ξ_i‖₂ ≤ 1.
        let a = Ccg::ball_l2(&[0.0, 0.0], 1.0).unwrap();
        let b = Ccg::ball_l2(&[1.0, 0.0], 1.0).unwrap();
        let z = a.intersect(&b).unwrap();
        // Exact point ξ = (0.5, 0, −0.5, 0) and a perturbed one.
        let m = primal_margin(&z, &[0.5, 0.0, -0.5, 0.0]).unwrap();
        assert!((m - 0.5).abs() < 1e-12, "{m}");
        let m = primal_margin(&z, &[0.5 + 1e-9, 0.0, -0.5, 0.0]).unwrap();
        assert!(m > 0.5 - 1e-8 && m <= 0.5, "{m}");
        // Far from feasible: the projection lands on the constraint, but in
        // a point outside the discs.
        assert!(primal_margin(&z, &[1.9, 0.0, -0.5, 0.0]).is_none());
        // Not finite: no certificate.
        assert!(primal_margin(&z, &[f64::NAN, 0.0, -0.5, 0.0]).is_none());
    }

    #[test]
    fn ill_conditioned_rows_are_certified() {
        // Two nearly parallel rows (cond ≈ 1e7): a Gram-matrix inverse loses
        // cond² = 1e14, the QR keeps enough.
        let a = faer::mat![[1.0, 1.0, 0.0], [1.0, 1.0 + 1e-7, 0.0]];
        let xi = [0.25, -0.25, 0.1];
        let b: Vec<f64> = (0..2)
            .map(|i| (0..3).map(|j| a[(i, j)] * xi[j]).sum())
            .collect();
        let g = Mat::<f64>::identity(3, 3);
        let z = Ccg::new(g.as_ref(), &[0.0; 3], a.as_ref(), &b, &[Block::Linf(3)]).unwrap();
        let m = primal_margin(&z, &xi).unwrap();
        assert!(m > 0.7, "{m}");
    }

    #[test]
    fn duplicate_rows_are_dropped_but_inconsistent_ones_are_not() {
        let a = faer::mat![[1.0, 2.0], [2.0, 4.0], [-0.5, -1.0]];
        let g = Mat::<f64>::identity(2, 2);
        let z = Ccg::new(
            g.as_ref(),
            &[0.0; 2],
            a.as_ref(),
            &[0.5, 1.0, -0.25],
            &[Block::Linf(2)],
        )
        .unwrap();
        assert!(primal_margin(&z, &[0.1, 0.2]).is_some());
        let bad = Ccg::new(
            g.as_ref(),
            &[0.0; 2],
            a.as_ref(),
            &[0.5, 1.0, -0.2500001],
            &[Block::Linf(2)],
        )
        .unwrap();
        assert!(primal_margin(&bad, &[0.1, 0.2]).is_none());
    }

    #[test]
    fn active_orthant_slack_is_fixed_not_corrected() {
        // ξ₁ + s = 0.5 with s ≥ 0 at s = 0: no margin for a correction of s.
        let a = faer::mat![[1.0, 1.0]];
        let g = faer::mat![[1.0, 0.0]];
        let z = Ccg::new(
            g.as_ref(),
            &[0.0],
            a.as_ref(),
            &[0.5],
            &[Block::Linf(1), Block::NonNegative(1)],
        )
        .unwrap();
        let m = primal_margin(&z, &[0.5 + 1e-12, -1e-12]).unwrap();
        assert!((m - 0.5).abs() < 1e-9, "{m}");
    }
}
