//! The [`Ccg`] type: a constrained convex generator (CCG).

use faer::{Mat, MatRef};

use crate::block::{Block, concat_blocks, push_block};
use crate::error::{CcgError, Result, ensure_dim, ensure_finite};

/// A constrained convex generator [RS, Def. 1]:
///
/// ```math
/// \mathcal Z = \{ G\xi + c : A\xi = b,\ \xi \in C_1 \times \dots \times C_p \} \subset \mathbb R^n
/// ```
///
/// with `G ∈ ℝ^{n×n_g}` (the paper prints `n_c × n_g`, a misprint), `c ∈ ℝⁿ`,
/// `A ∈ ℝ^{n_c×n_g}`, `b ∈ ℝ^{n_c}` and blocks `C_j` ([`Block`]) whose sizes sum to `n_g`.
///
/// A `Ccg` is immutable: every operation returns a new set. All data are
/// finite (checked on construction). Matrices are dense `faer` matrices; the
/// solver layer converts them to sparse form, keeping only non-zeros.
///
/// # Examples
/// ```
/// use ccg_core::Ccg;
/// let disc = Ccg::ball_l2(&[1.0, 2.0], 0.5).unwrap();
/// assert_eq!(disc.dim(), 2);
/// assert_eq!(disc.n_generators(), 2);
/// assert_eq!(disc.order(), 1);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Ccg {
    g: Mat<f64>,
    c: Vec<f64>,
    a: Mat<f64>,
    b: Vec<f64>,
    blocks: Vec<Block>,
}

impl Ccg {
    /// Builds a CCG from its parts, checking sizes and finiteness.
    ///
    /// # Errors
    /// [`CcgError::DimensionMismatch`] if `G` has not `c.len()` rows, `A` has not
    /// `b.len()` rows, `A` and `G` have different numbers of columns (unless `A`
    /// has no rows), or the block sizes do not sum to `n_g`;
    /// [`CcgError::NonFinite`] for NaN or infinite entries.
    pub fn new(
        g: MatRef<'_, f64>,
        c: &[f64],
        a: MatRef<'_, f64>,
        b: &[f64],
        blocks: &[Block],
    ) -> Result<Ccg> {
        ensure_dim("Ccg::new (rows of G vs len of c)", c.len(), g.nrows())?;
        ensure_dim("Ccg::new (rows of A vs len of b)", b.len(), a.nrows())?;
        let n_g = g.ncols();
        if a.nrows() > 0 {
            ensure_dim("Ccg::new (columns of A vs columns of G)", n_g, a.ncols())?;
        }
        let total: usize = blocks.iter().map(Block::size).sum();
        ensure_dim("Ccg::new (sum of block sizes vs columns of G)", n_g, total)?;
        ensure_finite("c", c)?;
        ensure_finite("b", b)?;
        ensure_finite_mat("G", g)?;
        ensure_finite_mat("A", a)?;
        let a = if a.nrows() == 0 {
            Mat::zeros(0, n_g)
        } else {
            a.to_owned()
        };
        let mut merged = Vec::with_capacity(blocks.len());
        for &blk in blocks {
            push_block(&mut merged, blk);
        }
        Ok(Ccg {
            g: g.to_owned(),
            c: c.to_vec(),
            a,
            b: b.to_vec(),
            blocks: merged,
        })
    }

    /// Internal constructor for data already known to be consistent.
    pub(crate) fn from_parts_unchecked(
        g: Mat<f64>,
        c: Vec<f64>,
        a: Mat<f64>,
        b: Vec<f64>,
        blocks: Vec<Block>,
    ) -> Ccg {
        debug_assert_eq!(g.nrows(), c.len());
        debug_assert_eq!(a.nrows(), b.len());
        debug_assert_eq!(a.ncols(), g.ncols());
        debug_assert_eq!(blocks.iter().map(Block::size).sum::<usize>(), g.ncols());
        Ccg { g, c, a, b, blocks }
    }

    /// Dimension `n` of the ambient space.
    pub fn dim(&self) -> usize {
        self.c.len()
    }
    /// Number of generators `n_g` (columns of `G`).
    pub fn n_generators(&self) -> usize {
        self.g.ncols()
    }
    /// Number of equality constraints `n_c` (rows of `A`).
    pub fn n_constraints(&self) -> usize {
        self.a.nrows()
    }
    /// Order `⌈n_g / n⌉` as defined after [RS, Alg. 1] (0 for a 0-dimensional set).
    pub fn order(&self) -> usize {
        if self.dim() == 0 {
            0
        } else {
            self.n_generators().div_ceil(self.dim())
        }
    }
    /// Generator matrix `G` (`n × n_g`).
    pub fn g(&self) -> MatRef<'_, f64> {
        self.g.as_ref()
    }
    /// Centre vector `c` (length `n`).
    pub fn c(&self) -> &[f64] {
        &self.c
    }
    /// Constraint matrix `A` (`n_c × n_g`).
    pub fn a(&self) -> MatRef<'_, f64> {
        self.a.as_ref()
    }
    /// Constraint offsets `b` (length `n_c`).
    pub fn b(&self) -> &[f64] {
        &self.b
    }
    /// Generator blocks `C_1, …, C_p`, in column order.
    pub fn blocks(&self) -> &[Block] {
        &self.blocks
    }
    /// Column ranges of the blocks, in order.
    pub fn block_ranges(&self) -> impl Iterator<Item = (Block, std::ops::Range<usize>)> + '_ {
        let mut start = 0;
        self.blocks.iter().map(move |&b| {
            let r = start..start + b.size();
            start += b.size();
            (b, r)
        })
    }
    /// Whether every block is a unit ball (so `ξ` ranges over a bounded set and
    /// the CCG is bounded).
    pub fn has_bounded_generators(&self) -> bool {
        self.blocks.iter().all(Block::is_ball)
    }
    /// Whether the set is a constrained zonotope (only `Linf` blocks).
    pub fn is_constrained_zonotope(&self) -> bool {
        self.blocks.iter().all(|b| matches!(b, Block::Linf(_)))
    }

    // ------------------------------------------------------------------
    // Exact operations [RS, Def. 2]
    // ------------------------------------------------------------------

    /// Linear map `R Z = (R G, R c, A, b, C)` [RS, Def. 2]. Exact.
    ///
    /// # Errors
    /// [`CcgError::DimensionMismatch`] if `R` has not `n` columns;
    /// [`CcgError::NonFinite`] if `R` has NaN/∞ entries;
    /// [`CcgError::Overflow`] if an entry of `RG` or `Rc` overflows.
    pub fn linear_map(&self, r: MatRef<'_, f64>) -> Result<Ccg> {
        ensure_dim("linear_map (columns of R)", self.dim(), r.ncols())?;
        ensure_finite_mat("R", r)?;
        let g = r * self.g.as_ref();
        let c = mat_vec(r, &self.c);
        Ccg::from_parts_unchecked(g, c, self.a.clone(), self.b.clone(), self.blocks.clone())
            .finite_or_overflow("linear_map", self.magnitude().max(max_abs_mat(r)))
    }

    /// Affine map `R Z + t` [RS, Def. 2]. Exact.
    ///
    /// # Errors
    /// As [`Ccg::linear_map`], and a mismatch if `t` has not `R.nrows()` entries
    /// ([`CcgError::Overflow`] also if `Rc + t` overflows).
    pub fn affine_map(&self, r: MatRef<'_, f64>, t: &[f64]) -> Result<Ccg> {
        ensure_dim("affine_map (len of t)", r.nrows(), t.len())?;
        ensure_finite("t", t)?;
        let mut out = self.linear_map(r)?;
        for (ci, ti) in out.c.iter_mut().zip(t) {
            *ci += ti;
        }
        let inputs = self.magnitude().max(max_abs_mat(r));
        let inputs = t.iter().fold(inputs, |m, v| m.max(v.abs()));
        out.finite_or_overflow("affine_map", inputs)
    }

    /// Translation `Z + t`. Exact.
    ///
    /// # Errors
    /// Dimension mismatch or non-finite `t`; [`CcgError::Overflow`] if
    /// `c + t` overflows.
    pub fn translate(&self, t: &[f64]) -> Result<Ccg> {
        ensure_dim("translate", self.dim(), t.len())?;
        ensure_finite("t", t)?;
        let mut out = self.clone();
        for (ci, ti) in out.c.iter_mut().zip(t) {
            *ci += ti;
        }
        let inputs = t.iter().fold(self.magnitude(), |m, v| m.max(v.abs()));
        out.finite_or_overflow("translate", inputs)
    }

    /// Projection onto the coordinates `coords` (in that order): the linear map by
    /// the selector matrix. Exact; costs no solve.
    ///
    /// # Errors
    /// [`CcgError::InvalidArgument`] if a coordinate is out of range.
    pub fn project(&self, coords: &[usize]) -> Result<Ccg> {
        if let Some(&bad) = coords.iter().find(|&&i| i >= self.dim()) {
            return Err(CcgError::InvalidArgument {
                op: "project",
                reason: format!("coordinate {bad} out of range for dimension {}", self.dim()),
            });
        }
        let g = Mat::from_fn(coords.len(), self.n_generators(), |i, j| {
            self.g[(coords[i], j)]
        });
        let c = coords.iter().map(|&i| self.c[i]).collect();
        Ok(Ccg::from_parts_unchecked(
            g,
            c,
            self.a.clone(),
            self.b.clone(),
            self.blocks.clone(),
        ))
    }

    /// Minkowski sum `Z ⊕ W` [RS, Def. 2]:
    /// `([G_z G_w], c_z + c_w, blkdiag(A_z, A_w), [b_z; b_w], {C_z, C_w})`. Exact.
    ///
    /// # Errors
    /// [`CcgError::DimensionMismatch`] if the dimensions differ;
    /// [`CcgError::Overflow`] if `c_z + c_w` overflows.
    pub fn minkowski_sum(&self, other: &Ccg) -> Result<Ccg> {
        ensure_dim("minkowski_sum", self.dim(), other.dim())?;
        let g = hcat(self.g.as_ref(), other.g.as_ref());
        let c = self.c.iter().zip(&other.c).map(|(x, y)| x + y).collect();
        let a = blkdiag(self.a.as_ref(), other.a.as_ref());
        let b = [self.b.as_slice(), other.b.as_slice()].concat();
        Ccg::from_parts_unchecked(g, c, a, b, concat_blocks(&self.blocks, &other.blocks))
            .finite_or_overflow("minkowski_sum", self.magnitude().max(other.magnitude()))
    }

    /// Cartesian product `Z × Y = (blkdiag(G_z, G_y), [c_z; c_y], blkdiag(A_z, A_y), [b_z; b_y])`. Exact.
    pub fn cartesian_product(&self, other: &Ccg) -> Ccg {
        let g = blkdiag(self.g.as_ref(), other.g.as_ref());
        let c = [self.c.as_slice(), other.c.as_slice()].concat();
        let a = blkdiag(self.a.as_ref(), other.a.as_ref());
        let b = [self.b.as_slice(), other.b.as_slice()].concat();
        Ccg::from_parts_unchecked(g, c, a, b, concat_blocks(&self.blocks, &other.blocks))
    }

    /// Generalized intersection `Z ∩_R Y = {z ∈ Z : R z ∈ Y}`:
    ///
    /// ```math
    /// \Big([G_z\ 0],\ c_z,\ \begin{bmatrix} A_z & 0 \\ 0 & A_y \\ R G_z & -G_y \end{bmatrix},
    ///    \begin{bmatrix} b_z \\ b_y \\ c_y - R c_z \end{bmatrix},\ \{C_z, C_y\}\Big)
    /// ```
    ///
    /// Exact.
    ///
    /// # Paper
    /// [RS, Def. 2]; the coupling rows `[R G_z, −G_y]`, `c_y − R c_z` are from
    /// [Scott16, Prop. 1].
    ///
    /// # Deviation from the paper
    /// \[RS\] prints Def. 2 without the coupling rows; without them the two sets are
    /// only stacked and nothing is intersected.
    ///
    /// # Errors
    /// [`CcgError::DimensionMismatch`] unless `R` is `m × n` with `m = dim(Y)`, `n = dim(Z)`;
    /// [`CcgError::Overflow`] if `R G_z` or `c_y − R c_z` overflows.
    pub fn intersect_mapped(&self, r: MatRef<'_, f64>, y: &Ccg) -> Result<Ccg> {
        ensure_dim(
            "intersect_mapped (columns of R vs dim Z)",
            self.dim(),
            r.ncols(),
        )?;
        ensure_dim("intersect_mapped (rows of R vs dim Y)", y.dim(), r.nrows())?;
        ensure_finite_mat("R", r)?;
        let (ngz, ngy) = (self.n_generators(), y.n_generators());
        let (ncz, ncy, m) = (self.n_constraints(), y.n_constraints(), y.dim());
        let mut g = Mat::zeros(self.dim(), ngz + ngy);
        g.as_mut()
            .submatrix_mut(0, 0, self.dim(), ngz)
            .copy_from(self.g.as_ref());
        let rg = r * self.g.as_ref();
        let mut a = Mat::zeros(ncz + ncy + m, ngz + ngy);
        a.as_mut()
            .submatrix_mut(0, 0, ncz, ngz)
            .copy_from(self.a.as_ref());
        a.as_mut()
            .submatrix_mut(ncz, ngz, ncy, ngy)
            .copy_from(y.a.as_ref());
        a.as_mut()
            .submatrix_mut(ncz + ncy, 0, m, ngz)
            .copy_from(rg.as_ref());
        for i in 0..m {
            for j in 0..ngy {
                a[(ncz + ncy + i, ngz + j)] = -y.g[(i, j)];
            }
        }
        let rc = mat_vec(r, &self.c);
        let mut b = Vec::with_capacity(ncz + ncy + m);
        b.extend_from_slice(&self.b);
        b.extend_from_slice(&y.b);
        b.extend(y.c.iter().zip(&rc).map(|(cy, rcz)| cy - rcz));
        let inputs = self.magnitude().max(y.magnitude()).max(max_abs_mat(r));
        Ccg::from_parts_unchecked(
            g,
            self.c.clone(),
            a,
            b,
            concat_blocks(&self.blocks, &y.blocks),
        )
        .finite_or_overflow("intersect_mapped", inputs)
    }

    /// Intersection `Z ∩ Y` (both in ℝⁿ): [`Ccg::intersect_mapped`] with `R = I`. Exact.
    ///
    /// # Errors
    /// Dimension mismatch.
    pub fn intersect(&self, y: &Ccg) -> Result<Ccg> {
        ensure_dim("intersect", self.dim(), y.dim())?;
        let eye = Mat::<f64>::identity(self.dim(), self.dim());
        self.intersect_mapped(eye.as_ref(), y)
    }

    /// Intersection with the half-space `{x : hᵀx ≤ k}`, exact, with one
    /// non-negative slack `s`: rows `[A 0; hᵀG 1] (ξ, s) = (b, k − hᵀc)`.
    ///
    /// # Errors
    /// Dimension mismatch, non-finite `h` or `k`, or `h = 0`;
    /// [`CcgError::Overflow`] if `hᵀG` or `k − hᵀc` overflows.
    pub fn intersect_halfspace(&self, h: &[f64], k: f64) -> Result<Ccg> {
        ensure_dim("intersect_halfspace", self.dim(), h.len())?;
        ensure_finite("h", h)?;
        ensure_finite("k", [k].iter())?;
        if h.iter().all(|&v| v == 0.0) {
            return Err(CcgError::InvalidArgument {
                op: "intersect_halfspace",
                reason: "the normal h is zero".into(),
            });
        }
        let ng = self.n_generators();
        let nc = self.n_constraints();
        let mut g = Mat::zeros(self.dim(), ng + 1);
        g.as_mut()
            .submatrix_mut(0, 0, self.dim(), ng)
            .copy_from(self.g.as_ref());
        let mut a = Mat::zeros(nc + 1, ng + 1);
        a.as_mut()
            .submatrix_mut(0, 0, nc, ng)
            .copy_from(self.a.as_ref());
        for j in 0..ng {
            a[(nc, j)] = (0..self.dim()).map(|i| h[i] * self.g[(i, j)]).sum();
        }
        a[(nc, ng)] = 1.0;
        let mut b = self.b.clone();
        b.push(k - dot(h, &self.c));
        let blocks = concat_blocks(&self.blocks, &[Block::NonNegative(1)]);
        let inputs = h
            .iter()
            .fold(self.magnitude().max(k.abs()), |m, v| m.max(v.abs()));
        Ccg::from_parts_unchecked(g, self.c.clone(), a, b, blocks)
            .finite_or_overflow("intersect_halfspace", inputs)
    }

    /// Drops the generator columns in `drop` (sorted or not) together with their
    /// block entries. Used by exact simplifications (zero columns).
    pub(crate) fn without_columns(&self, drop: &[bool]) -> Ccg {
        debug_assert_eq!(drop.len(), self.n_generators());
        let keep: Vec<usize> = (0..drop.len()).filter(|&j| !drop[j]).collect();
        let g = Mat::from_fn(self.dim(), keep.len(), |i, j| self.g[(i, keep[j])]);
        let a = Mat::from_fn(self.n_constraints(), keep.len(), |i, j| {
            self.a[(i, keep[j])]
        });
        let mut blocks = Vec::new();
        for (blk, range) in self.block_ranges() {
            let kept = range.filter(|&j| !drop[j]).count();
            push_block(&mut blocks, blk.with_size(kept));
        }
        Ccg::from_parts_unchecked(g, self.c.clone(), a, self.b.clone(), blocks)
    }

    /// Exact simplification: removes generator columns that are zero in both `G`
    /// and `A`, and constraint rows that read `0 = 0`.
    ///
    /// Dropping such a column is exact for box, non-negative, ℓ2 and ℓ1 blocks:
    /// the coordinate affects nothing, and setting it to `0` (always admissible)
    /// leaves the most room to the block's other coordinates, as the norms are
    /// monotone. Second-order-cone blocks are left untouched.
    pub fn drop_trivial(&self) -> Ccg {
        let ng = self.n_generators();
        let zero_col = |j: usize| {
            (0..self.dim()).all(|i| self.g[(i, j)] == 0.0)
                && (0..self.n_constraints()).all(|i| self.a[(i, j)] == 0.0)
        };
        let mut drop = vec![false; ng];
        for (blk, range) in self.block_ranges() {
            if !matches!(blk, Block::SecondOrderCone(_)) {
                for j in range {
                    drop[j] = zero_col(j);
                }
            }
        }
        let mut out = if drop.iter().any(|&d| d) {
            self.without_columns(&drop)
        } else {
            self.clone()
        };
        let keep_rows: Vec<usize> = (0..out.n_constraints())
            .filter(|&i| (0..out.n_generators()).any(|j| out.a[(i, j)] != 0.0) || out.b[i] != 0.0)
            .collect();
        if keep_rows.len() != out.n_constraints() {
            let a = Mat::from_fn(keep_rows.len(), out.n_generators(), |i, j| {
                out.a[(keep_rows[i], j)]
            });
            let b = keep_rows.iter().map(|&i| out.b[i]).collect();
            out.a = a;
            out.b = b;
        }
        out
    }
}

/// Largest magnitude of a matrix's entries.
fn max_abs_mat(m: MatRef<'_, f64>) -> f64 {
    let mut big = 0.0_f64;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            big = big.max(m[(i, j)].abs());
        }
    }
    big
}

impl Ccg {
    /// Largest magnitude of the set's data.
    fn magnitude(&self) -> f64 {
        let v = |x: &[f64]| x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        max_abs_mat(self.g.as_ref())
            .max(max_abs_mat(self.a.as_ref()))
            .max(v(&self.c))
            .max(v(&self.b))
    }

    /// `Ok(self)` if every entry is finite, else [`CcgError::Overflow`] of
    /// `op` with the given input magnitude.
    fn finite_or_overflow(self, op: &'static str, inputs: f64) -> Result<Ccg> {
        if self.magnitude().is_finite() {
            Ok(self)
        } else {
            Err(CcgError::Overflow {
                op,
                magnitude: inputs,
            })
        }
    }
}

pub(crate) fn ensure_finite_mat(what: &'static str, m: MatRef<'_, f64>) -> Result<()> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if !m[(i, j)].is_finite() {
                return Err(CcgError::NonFinite { what });
            }
        }
    }
    Ok(())
}

pub(crate) fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

pub(crate) fn mat_vec(m: MatRef<'_, f64>, x: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; m.nrows()];
    for j in 0..m.ncols() {
        let xj = x[j];
        if xj != 0.0 {
            for i in 0..m.nrows() {
                out[i] += m[(i, j)] * xj;
            }
        }
    }
    out
}

/// `mᵀ x`.
pub(crate) fn mat_t_vec(m: MatRef<'_, f64>, x: &[f64]) -> Vec<f64> {
    (0..m.ncols())
        .map(|j| (0..m.nrows()).map(|i| m[(i, j)] * x[i]).sum())
        .collect()
}

fn hcat(x: MatRef<'_, f64>, y: MatRef<'_, f64>) -> Mat<f64> {
    let mut out = Mat::zeros(x.nrows(), x.ncols() + y.ncols());
    out.as_mut()
        .submatrix_mut(0, 0, x.nrows(), x.ncols())
        .copy_from(x);
    out.as_mut()
        .submatrix_mut(0, x.ncols(), y.nrows(), y.ncols())
        .copy_from(y);
    out
}

pub(crate) fn blkdiag(x: MatRef<'_, f64>, y: MatRef<'_, f64>) -> Mat<f64> {
    let mut out = Mat::zeros(x.nrows() + y.nrows(), x.ncols() + y.ncols());
    out.as_mut()
        .submatrix_mut(0, 0, x.nrows(), x.ncols())
        .copy_from(x);
    out.as_mut()
        .submatrix_mut(x.nrows(), x.ncols(), y.nrows(), y.ncols())
        .copy_from(y);
    out
}
