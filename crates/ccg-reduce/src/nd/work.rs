//! The mutable working form of a CCG used by every n-D reduction: the lifted
//! matrix `M = [G; A]` stored by rows, the lifted centre `z = [c; −b]`, one
//! kind per generator column, and the explicit/implied bounds of each column.
//!
//! Rows `0..n` are the rows of `G` (`x_k = M_kᵀξ + z_k`), rows `n..n+n_c`
//! are the rows of `A` (`M_kᵀξ + z_k = 0`, i.e. `A_iξ = b_i`). With this
//! sign convention Scott's elimination [Scott16, eqs. (27)–(29)] is one
//! uniform Gaussian pivot on the lifted system (see [`Work::eliminate`]).
//!
//! Deleted rows and columns are only flagged; [`Work::to_ccg`] compacts.
//!
//! ## Rounding residuals
//! Every substitution (Scott elimination, rescaling) is computed in floating
//! point, and on nearly dependent rows its rounding error is amplified by the
//! pivot growth: the computed rows are then *not* an outer description of the
//! input. [`Work`] therefore carries a rigorous a-posteriori bound `res_k`
//! per lifted row `k` with the invariant
//!
//! > for every point `x = Gξ + c` of the **original** set, written in the
//! > current coordinates `η` (the original `ξ` after the exact column
//! > changes of [`Work::rescale`] and with the eliminated coordinates
//! > dropped), `|M_kᵀη + z_k − t_k| ≤ res_k`, with `t_k = x_k` for the rows of
//! > `G` and `t_k = 0` for the rows of `A`,
//!
//! together with `|η_j| ≤ β_j = max(|lo_j|, |hi_j|)` for those points. Each
//! elimination `M_k ← M_k − f M_i` with the *computed* multiplier `f` is an
//! exact row operation up to the rounding of its own arithmetic, so
//! `res_k ← res_k + |f| res_i + Σ_l err_kl β_l + err_kz`, where `err_kl` is
//! the rounding error of the entry, taken exactly (a fused multiply–add for
//! the product, TwoSum for the difference) and so `0` when the operation was
//! exact, and the pivot column gets `|M_kj − f M_ij| β_j` (that exact
//! remainder is set to zero). A cone tail's `β` is bounded by its head's
//! (`|u_i| ≤ ‖u‖ ≤ t`). An elimination that would leave some residual
//! infinite (a rounding error meeting a coordinate without a finite bound)
//! is refused, so that no row is lost. Interval propagation treats row `k` as
//! `M_kᵀη + z_k ∈ [−res_k, res_k]`, and [`Work::to_ccg`] (like the lifted
//! reduction) absorbs the residuals into a spanning set of box columns
//! inflated by a certified factor ([`super::absorb`]: no new generator), or,
//! when that check fails, pads them outward: one box generator per row, or,
//! when the row has a box column of its own, a widened coefficient of that
//! column. Sums of the non-negative error terms are rounded up by a relative
//! `1e-10` (valid for fewer than `10⁵` terms).

use ccg_core::faer::Mat;
use ccg_core::{Block, Ccg};

use super::absorb::absorb;
use crate::error::{ReduceError, Result};

/// What constrains one generator column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// A box coordinate `ξ_j ∈ [−1, 1]` (one coordinate of an `Linf` block).
    Box,
    /// `ξ_j ≥ 0` (one coordinate of a `NonNegative` block).
    NonNeg,
    /// A coordinate of the `ℓ2` block with the given group index.
    L2(usize),
    /// A coordinate of the `ℓ1` block with the given group index.
    L1(usize),
    /// A coordinate of the second-order-cone block with the given group index
    /// (`head`: the `t` coordinate).
    Soc { group: usize, head: bool },
}

impl Kind {
    pub(crate) fn group(self) -> Option<usize> {
        match self {
            Kind::L2(g) | Kind::L1(g) | Kind::Soc { group: g, .. } => Some(g),
            Kind::Box | Kind::NonNeg => None,
        }
    }
}

/// Relative tolerance of the "bound is implied" test (see the module docs of
/// [`crate::nd`], *Soundness*).
pub(crate) const IMPLIED_TOL: f64 = 1e-9;
/// Relative outward padding of every propagated bound (covers the rounding of
/// the interval sums).
const PROP_PAD: f64 = 1e-12;
/// Twice the unit roundoff, `2u = 2⁻⁵²`: the error bound per rounded
/// subtract-multiply, relative to `|result| + |product|`.
pub(crate) const TWO_U: f64 = f64::EPSILON;
/// Upward rounding of a float sum of non-negative error terms.
pub(crate) fn round_up(x: f64) -> f64 {
    x * (1.0 + 1e-10) + f64::MIN_POSITIVE
}

/// The working form.
#[derive(Debug, Clone)]
pub(crate) struct Work {
    /// Ambient dimension `n`.
    pub n: usize,
    /// Lifted rows `[G; A]`, each of length `ncols`.
    pub m: Vec<Vec<f64>>,
    /// Lifted centre `[c; −b]`.
    pub z: Vec<f64>,
    pub kind: Vec<Kind>,
    pub col_alive: Vec<bool>,
    /// Alive flags of the lifted rows (the first `n` are always alive).
    pub row_alive: Vec<bool>,
    /// Explicit bounds of each column (the block's own constraint, or the
    /// box after rescaling).
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    /// Rigorous rounding residual of each lifted row (see the module docs):
    /// `0` for rows never touched by a rounding substitution.
    pub res: Vec<f64>,
    /// Bounds of `|η_j|` over the original set implied by the last interval
    /// propagation ([`Work::record_implied`]); `∞` when unknown.
    pub implied_abs: Vec<f64>,
}

impl Work {
    pub(crate) fn from_ccg(set: &Ccg) -> Work {
        let n = set.dim();
        let nc = set.n_constraints();
        let ng = set.n_generators();
        let (g, a) = (set.g(), set.a());
        let mut m = Vec::with_capacity(n + nc);
        for i in 0..n {
            m.push((0..ng).map(|j| g[(i, j)]).collect::<Vec<f64>>());
        }
        for i in 0..nc {
            m.push((0..ng).map(|j| a[(i, j)]).collect::<Vec<f64>>());
        }
        let mut z = set.c().to_vec();
        z.extend(set.b().iter().map(|v| -v));
        let mut kind = Vec::with_capacity(ng);
        let (mut lo, mut hi) = (Vec::with_capacity(ng), Vec::with_capacity(ng));
        for (group, (blk, range)) in set.block_ranges().enumerate() {
            for (off, _) in range.enumerate() {
                let (k, l, h) = match blk {
                    Block::Linf(_) => (Kind::Box, -1.0, 1.0),
                    Block::NonNegative(_) => (Kind::NonNeg, 0.0, f64::INFINITY),
                    Block::L2(_) => (Kind::L2(group), -1.0, 1.0),
                    Block::L1(_) => (Kind::L1(group), -1.0, 1.0),
                    Block::SecondOrderCone(_) => {
                        let head = off == 0;
                        let l = if head { 0.0 } else { f64::NEG_INFINITY };
                        (Kind::Soc { group, head }, l, f64::INFINITY)
                    }
                };
                kind.push(k);
                lo.push(l);
                hi.push(h);
            }
        }
        Work {
            n,
            m,
            z,
            kind,
            col_alive: vec![true; ng],
            row_alive: vec![true; n + nc],
            lo,
            hi,
            res: vec![0.0; n + nc],
            implied_abs: vec![f64::INFINITY; ng],
        }
    }

    /// Records the ranges of [`Work::propagate`] (rigorous over the original
    /// set, residuals included) as bounds of `|η_j|` for the rounding
    /// analysis of later eliminations.
    pub(crate) fn record_implied(&mut self, ilo: &[f64], ihi: &[f64]) {
        for j in 0..self.ncols() {
            let b = ilo[j].abs().max(ihi[j].abs());
            if b < self.implied_abs[j] {
                self.implied_abs[j] = b;
            }
        }
    }

    /// `β_j = max(|lo_j|, |hi_j|)` (or the propagated bound if smaller): a
    /// bound of `|η_j|` over the original set. A coordinate of a cone's
    /// tail is also bounded by its head's bound (`|u_i| ≤ ‖u‖₂ ≤ t`).
    pub(crate) fn beta(&self, j: usize) -> f64 {
        let own = self.lo[j]
            .abs()
            .max(self.hi[j].abs())
            .min(self.implied_abs[j]);
        match self.kind[j] {
            Kind::Soc { group, head: false } => {
                let head = (0..j)
                    .rev()
                    .find(|&h| self.kind[h] == Kind::Soc { group, head: true });
                match head {
                    Some(h) => own.min(self.beta(h)),
                    None => own,
                }
            }
            _ => own,
        }
    }

    /// Alive columns after [`Work::to_ccg`] (padding columns included).
    pub(crate) fn n_padded_cols(&self) -> usize {
        if absorb(self).is_some() {
            return self.n_alive_cols();
        }
        self.n_alive_cols() + self.padding_plan().iter().filter(|p| p.is_none()).count()
    }

    /// For each lifted row with a positive residual: `Some(j)` if the
    /// alive box column `j` is non-zero in that row only (its coefficient can
    /// absorb the residual), `None` if a new box generator is needed.
    fn padding_plan(&self) -> Vec<Option<usize>> {
        let nc = self.ncols();
        let mut count = vec![0usize; nc];
        let mut last = vec![usize::MAX; nc];
        for k in 0..self.m.len() {
            if !self.row_alive[k] {
                continue;
            }
            for (j, &v) in self.m[k].iter().enumerate() {
                if v != 0.0 {
                    count[j] += 1;
                    last[j] = k;
                }
            }
        }
        let mut used = vec![false; nc];
        let mut plan = Vec::new();
        for k in 0..self.m.len() {
            if !self.row_alive[k] || self.res[k] == 0.0 {
                continue;
            }
            let own = (0..nc).find(|&j| {
                self.col_alive[j]
                    && !used[j]
                    && self.kind[j] == Kind::Box
                    && count[j] == 1
                    && last[j] == k
            });
            if let Some(j) = own {
                used[j] = true;
            }
            plan.push(own);
        }
        plan
    }

    pub(crate) fn ncols(&self) -> usize {
        self.kind.len()
    }
    /// Alive constraint rows (lifted indices `≥ n`).
    pub(crate) fn alive_constraint_rows(&self) -> Vec<usize> {
        (self.n..self.m.len())
            .filter(|&k| self.row_alive[k])
            .collect()
    }
    pub(crate) fn n_alive_cols(&self) -> usize {
        self.col_alive.iter().filter(|&&a| a).count()
    }
    pub(crate) fn n_alive_constraints(&self) -> usize {
        (self.n..self.m.len())
            .filter(|&k| self.row_alive[k])
            .count()
    }

    /// Back to a [`Ccg`] (alive rows and columns, in order; adjacent `Linf`
    /// columns are merged into one block by [`Ccg::new`]).
    ///
    /// # Soundness
    /// The rounding residuals are absorbed by inflating a spanning set of box
    /// columns when a rigorous check allows it (see [`super::absorb`]: no new
    /// generator). Otherwise they are padded outward: a row `k` with `res_k > 0`
    /// reads `M_kᵀη + z_k + e_k = t_k` with some `|e_k| ≤ res_k`; if an alive
    /// box column `j` appears in that row only, `{M_kj η_j + e_k : |η_j| ≤ 1}
    /// = [−(|M_kj| + res_k), |M_kj| + res_k]`, so its coefficient is widened
    /// (rounded up); otherwise a box generator `res_k e_k` is appended. The
    /// result therefore contains the original set (see the module docs).
    ///
    /// # Errors
    /// [`ReduceError::Unbounded`] if a row of `G` has an infinite residual
    /// (not produced by [`Work::eliminate`], which refuses such a
    /// substitution); errors of [`Ccg::new`].
    pub(crate) fn to_ccg(&self) -> Result<Ccg> {
        if (0..self.n).any(|k| !self.res[k].is_finite()) {
            return Err(ReduceError::Unbounded {
                op: "reduce_outer (rounding residual of an unbounded coordinate)",
                what: "the set".into(),
            });
        }
        let mut widened = self.clone();
        if let Some(abs) = absorb(self) {
            // The residuals fit in the inflated box columns (`absorb`).
            for (j, values) in &abs.cols {
                for (&k, &v) in abs.rows.iter().zip(values) {
                    widened.m[k][*j] = v;
                }
            }
            return widened.finish_ccg(&[]);
        }
        let mut extra: Vec<usize> = Vec::new();
        let res_rows: Vec<usize> = (0..self.m.len())
            .filter(|&k| self.row_alive[k] && self.res[k] != 0.0)
            .collect();
        for (&k, own) in res_rows.iter().zip(self.padding_plan()) {
            match own {
                Some(j) => {
                    let v = widened.m[k][j];
                    let wide = (v.abs() + self.res[k]) * (1.0 + TWO_U) + f64::MIN_POSITIVE;
                    widened.m[k][j] = wide.copysign(v);
                }
                None => extra.push(k),
            }
        }
        widened.finish_ccg(&extra)
    }

    /// [`Work::to_ccg`] without padding, plus one box generator `res_k e_k`
    /// for every lifted row `k` in `extra`.
    fn finish_ccg(&self, extra: &[usize]) -> Result<Ccg> {
        let cols: Vec<usize> = (0..self.ncols()).filter(|&j| self.col_alive[j]).collect();
        let rows = self.alive_constraint_rows();
        let nb = cols.len();
        let value = |k: usize, j: usize| -> f64 {
            if j < nb {
                self.m[k][cols[j]]
            } else if extra[j - nb] == k {
                round_up(self.res[k])
            } else {
                0.0
            }
        };
        let g = Mat::from_fn(self.n, nb + extra.len(), value);
        let a = Mat::from_fn(rows.len(), nb + extra.len(), |i, j| value(rows[i], j));
        let c: Vec<f64> = self.z[..self.n].to_vec();
        let b: Vec<f64> = rows.iter().map(|&k| -self.z[k]).collect();
        let mut blocks: Vec<Block> = Vec::new();
        let mut idx = 0;
        while idx < cols.len() {
            let kd = self.kind[cols[idx]];
            let mut end = idx + 1;
            match kd.group() {
                Some(gr) => {
                    while end < cols.len() && self.kind[cols[end]].group() == Some(gr) {
                        end += 1;
                    }
                }
                None => {
                    while end < cols.len() && self.kind[cols[end]] == kd {
                        end += 1;
                    }
                }
            }
            let size = end - idx;
            blocks.push(match kd {
                Kind::Box => Block::Linf(size),
                Kind::NonNeg => Block::NonNegative(size),
                Kind::L2(_) => Block::L2(size),
                Kind::L1(_) => Block::L1(size),
                Kind::Soc { .. } => Block::SecondOrderCone(size),
            });
            idx = end;
        }
        if !extra.is_empty() {
            blocks.push(Block::Linf(extra.len()));
        }
        Ok(Ccg::new(g.as_ref(), &c, a.as_ref(), &b, &blocks)?)
    }

    /// For each column, the intersection over the alive constraint rows of the
    /// interval that the row implies for `ξ_j` when every *other* column
    /// ranges over `(lo, hi)` (the row's own bound of `ξ_j` is not used).
    /// Columns in no row get `(−∞, ∞)`. Padded outward.
    pub(crate) fn row_implied(&self, lo: &[f64], hi: &[f64]) -> (Vec<f64>, Vec<f64>) {
        self.row_implied_sparse(&self.row_supports(), lo, hi)
    }

    /// Alive columns with a non-zero entry, for every lifted row (empty for
    /// dead rows and for the rows of `G`).
    pub(crate) fn row_supports(&self) -> Vec<Vec<usize>> {
        (0..self.m.len())
            .map(|k| {
                if k < self.n || !self.row_alive[k] {
                    return Vec::new();
                }
                let row = &self.m[k];
                (0..self.ncols())
                    .filter(|&j| row[j] != 0.0 && self.col_alive[j])
                    .collect()
            })
            .collect()
    }

    /// [`Work::row_implied`] with precomputed row supports.
    pub(crate) fn row_implied_sparse(
        &self,
        supports: &[Vec<usize>],
        lo: &[f64],
        hi: &[f64],
    ) -> (Vec<f64>, Vec<f64>) {
        let nc = self.ncols();
        let mut rlo = vec![f64::NEG_INFINITY; nc];
        let mut rhi = vec![f64::INFINITY; nc];
        let mut nz: Vec<usize> = Vec::new();
        let mut tlo: Vec<f64> = Vec::new();
        let mut thi: Vec<f64> = Vec::new();
        for k in self.n..self.m.len() {
            if !self.row_alive[k] {
                continue;
            }
            let row = &self.m[k];
            nz.clear();
            tlo.clear();
            thi.clear();
            let (mut slo, mut shi, mut mag) = (0.0_f64, 0.0_f64, 0.0_f64);
            let (mut inf_lo, mut inf_hi) = (0usize, 0usize);
            for &j in &supports[k] {
                let a = row[j];
                let (p, q) = (a * lo[j], a * hi[j]);
                let (l, h) = if p <= q { (p, q) } else { (q, p) };
                nz.push(j);
                tlo.push(l);
                thi.push(h);
                if l.is_finite() {
                    slo += l;
                    mag += l.abs();
                } else {
                    inf_lo += 1;
                }
                if h.is_finite() {
                    shi += h;
                    mag += h.abs();
                } else {
                    inf_hi += 1;
                }
            }
            // Row: Σ a_j ξ_j = b with b = −z_k.
            let b = -self.z[k];
            // The row holds up to its rounding residual: b ± res_k.
            let pad_abs =
                PROP_PAD * (mag + b.abs()) + self.res[k] * (1.0 + 1e-10) + f64::MIN_POSITIVE;
            for (t, &j) in nz.iter().enumerate() {
                // rest = Σ_{l≠j} a_l ξ_l ∈ [rest_lo, rest_hi].
                let rest_lo = if tlo[t].is_finite() {
                    if inf_lo == 0 {
                        slo - tlo[t]
                    } else {
                        f64::NEG_INFINITY
                    }
                } else if inf_lo == 1 {
                    slo
                } else {
                    f64::NEG_INFINITY
                };
                let rest_hi = if thi[t].is_finite() {
                    if inf_hi == 0 {
                        shi - thi[t]
                    } else {
                        f64::INFINITY
                    }
                } else if inf_hi == 1 {
                    shi
                } else {
                    f64::INFINITY
                };
                // a ξ_j = b − rest ∈ [b − rest_hi, b − rest_lo].
                let (u_lo, u_hi) = (b - rest_hi - pad_abs, b - rest_lo + pad_abs);
                let a = self.m[k][j];
                let (l, h) = if a > 0.0 {
                    (u_lo / a, u_hi / a)
                } else {
                    (u_hi / a, u_lo / a)
                };
                let (l, h) = (
                    l - l.abs() * 4.0 * f64::EPSILON,
                    h + h.abs() * 4.0 * f64::EPSILON,
                );
                if l > rlo[j] {
                    rlo[j] = l;
                }
                if h < rhi[j] {
                    rhi[j] = h;
                }
            }
        }
        (rlo, rhi)
    }

    /// Interval propagation on `Aξ = b` [Scott16, §4.2]:
    /// Jacobi sweeps starting from the explicit bounds, returning the implied
    /// bounds `(ilo, ihi)` (each a superset of the true range of `ξ_j` over the
    /// feasible set).
    ///
    /// # Errors
    /// [`ReduceError::Empty`] when a range becomes empty beyond the padding.
    pub(crate) fn propagate(&self, sweeps: usize) -> Result<(Vec<f64>, Vec<f64>)> {
        let mut ilo = self.lo.clone();
        let mut ihi = self.hi.clone();
        let supports = self.row_supports();
        for _ in 0..sweeps {
            let (rlo, rhi) = self.row_implied_sparse(&supports, &ilo, &ihi);
            let mut changed = false;
            for j in 0..self.ncols() {
                if !self.col_alive[j] {
                    continue;
                }
                let width = ihi[j] - ilo[j];
                let thresh = if width.is_finite() {
                    1e-9 * width.max(1e-300)
                } else {
                    0.0
                };
                let big = if width.is_finite() { 1e-3 * width } else { 0.0 };
                if rlo[j] > ilo[j] + big || rhi[j] < ihi[j] - big {
                    changed = true;
                }
                if rlo[j] > ilo[j] + thresh {
                    ilo[j] = rlo[j];
                }
                if rhi[j] < ihi[j] - thresh {
                    ihi[j] = rhi[j];
                }
                if ilo[j] > ihi[j] {
                    return Err(ReduceError::Empty {
                        op: "interval propagation",
                    });
                }
            }
            if !changed {
                break;
            }
        }
        Ok((ilo, ihi))
    }

    /// Exact rescaling [Scott16, §4.2]: every box column
    /// whose implied range `[l, u]` is strictly inside `[−1, 1]` is rewritten
    /// `ξ_j = m + rη`, `η ∈ [−1, 1]` (`m = (l+u)/2`, `r = (u−l)/2`); every
    /// non-negative column with a finite implied upper bound becomes such a
    /// box column. The set is unchanged (the new bounds are implied).
    /// Returns the number of rewritten columns.
    pub(crate) fn rescale(&mut self, ilo: &[f64], ihi: &[f64]) -> usize {
        let mut count = 0;
        let mut scale: Vec<(usize, f64, f64)> = Vec::new();
        for j in 0..self.ncols() {
            if !self.col_alive[j] {
                continue;
            }
            let (l, u) = match self.kind[j] {
                Kind::Box => {
                    let l = ilo[j].max(self.lo[j]);
                    let u = ihi[j].min(self.hi[j]);
                    let w = self.hi[j] - self.lo[j];
                    if l <= self.lo[j] + 1e-3 * w && u >= self.hi[j] - 1e-3 * w {
                        continue;
                    }
                    (l, u)
                }
                Kind::NonNeg => {
                    if !ihi[j].is_finite() {
                        continue;
                    }
                    (ilo[j].max(0.0), ihi[j])
                }
                _ => continue,
            };
            if !(l.is_finite() && u.is_finite()) || u < l {
                continue;
            }
            let mid = 0.5 * (l + u);
            // [mid − rad, mid + rad] ⊇ [l, u] rigorously (rounded up), so the
            // new coordinate really ranges in [−1, 1].
            let rad = if u == l {
                0.0
            } else {
                (u - mid).max(mid - l) * (1.0 + TWO_U) + f64::MIN_POSITIVE
            };
            scale.push((j, mid, rad));
            self.kind[j] = Kind::Box;
            self.lo[j] = -1.0;
            self.hi[j] = 1.0;
            // New coordinate: the old implied bound no longer applies.
            self.implied_abs[j] = f64::INFINITY;
            count += 1;
        }
        // One row-wise pass (the rows are contiguous).
        for k in 0..self.m.len() {
            if !self.row_alive[k] {
                continue;
            }
            let row = &mut self.m[k];
            let mut shift = 0.0;
            // Rounding of the products v·rad (times |η| ≤ 1), of the products
            // v·mid and of their sum into z_k: ≤ (terms + 2)·u·(Σ|v·mid| + |z|)
            // + u·Σ|v·rad|.
            let (mut abs_shift, mut abs_scaled, mut terms) = (0.0_f64, 0.0_f64, 0usize);
            for &(j, mid, rad) in &scale {
                let v = row[j];
                if v != 0.0 {
                    shift += v * mid;
                    row[j] = v * rad;
                    abs_shift += (v * mid).abs();
                    abs_scaled += row[j].abs();
                    terms += 1;
                }
            }
            if terms > 0 {
                let z_old = self.z[k];
                self.z[k] += shift;
                let err =
                    (terms as f64 + 2.0) * TWO_U * (abs_shift + z_old.abs() + self.z[k].abs())
                        + TWO_U * abs_scaled;
                self.res[k] = round_up(self.res[k] + err);
            }
        }
        for &(j, _, rad) in &scale {
            if rad == 0.0 {
                self.col_alive[j] = false;
            }
        }
        count
    }

    /// For every column, the alive constraint rows in which it is non-zero
    /// (computed row-wise; goes stale after an elimination).
    pub(crate) fn column_rows(&self) -> Vec<Vec<usize>> {
        let mut out = vec![Vec::new(); self.ncols()];
        for k in self.n..self.m.len() {
            if !self.row_alive[k] {
                continue;
            }
            for (j, &v) in self.m[k].iter().enumerate() {
                if v != 0.0 && self.col_alive[j] {
                    out[j].push(k);
                }
            }
        }
        out
    }

    /// Alive constraint rows in which column `j` has a non-zero coefficient.
    pub(crate) fn rows_of(&self, j: usize) -> Vec<usize> {
        (self.n..self.m.len())
            .filter(|&k| self.row_alive[k] && self.m[k][j] != 0.0)
            .collect()
    }

    /// Deletes alive columns that are zero in every alive row (exact for box,
    /// non-negative, ℓ2 and ℓ1 coordinates: see [`Ccg::drop_trivial`]) and
    /// constraint rows that became `0 = 0`.
    ///
    /// # Errors
    /// [`ReduceError::Empty`] for a row `0 = b` with `|b|` clearly non-zero.
    pub(crate) fn drop_trivial(&mut self) -> Result<()> {
        let mut used = vec![false; self.ncols()];
        for k in 0..self.m.len() {
            if !self.row_alive[k] {
                continue;
            }
            for (u, &v) in used.iter_mut().zip(&self.m[k]) {
                if v != 0.0 {
                    *u = true;
                }
            }
        }
        for j in 0..self.ncols() {
            if self.col_alive[j] && !used[j] && !matches!(self.kind[j], Kind::Soc { .. }) {
                self.col_alive[j] = false;
            }
        }
        for k in self.n..self.m.len() {
            if !self.row_alive[k] {
                continue;
            }
            let mut mag = 0.0_f64;
            let mut any = false;
            for j in 0..self.ncols() {
                let v = self.m[k][j];
                if v != 0.0 {
                    if self.col_alive[j] {
                        any = true;
                        break;
                    }
                    mag = mag.max(v.abs());
                }
            }
            if !any {
                // 0 = b up to the row's rounding residual: empty only if
                // |b| exceeds it (and the relative tolerance).
                let scale = 1.0 + mag + self.z[k].abs();
                if self.z[k].abs() > 1e-9 * scale + self.res[k] {
                    return Err(ReduceError::Empty {
                        op: "simplify (row 0 = b)",
                    });
                }
                self.row_alive[k] = false;
            }
        }
        Ok(())
    }

    /// Replaces the `ℓ2`/`ℓ1` block `group` by the box of the same columns
    /// (`‖ξ‖₂ ≤ 1 ⊂ ‖ξ‖_∞ ≤ 1`, `‖ξ‖₁ ≤ 1 ⊂ ‖ξ‖_∞ ≤ 1`): an outer bound.
    pub(crate) fn box_group(&mut self, group: usize) {
        for j in 0..self.ncols() {
            if matches!(self.kind[j], Kind::L2(g) | Kind::L1(g) if g == group) {
                self.kind[j] = Kind::Box;
                self.lo[j] = -1.0;
                self.hi[j] = 1.0;
            }
        }
    }
}
