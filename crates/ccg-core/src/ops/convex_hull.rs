//! The convex hull of two CCGs, in closed form.

use faer::Mat;

use crate::block::Block;
use crate::ccg::Ccg;
use crate::error::{Result, ensure_dim};

/// Columns and rows of a CCG being assembled column by column.
struct Builder {
    n: usize,
    /// Per column: its `G` entries, its non-zero `A` entries and its kind.
    g: Vec<Vec<f64>>,
    a: Vec<Vec<(usize, f64)>>,
    blocks: Vec<Block>,
    b: Vec<f64>,
}

impl Builder {
    fn column(&mut self, g: Vec<f64>, a: Vec<(usize, f64)>) -> usize {
        self.g.push(g);
        self.a.push(a);
        self.g.len() - 1
    }
    fn row(&mut self, b: f64) -> usize {
        self.b.push(b);
        self.b.len() - 1
    }
    fn finish(self, c: Vec<f64>) -> Result<Ccg> {
        let (ng, nc) = (self.g.len(), self.b.len());
        let g = Mat::from_fn(self.n, ng, |i, j| self.g[j][i]);
        let mut a = Mat::zeros(nc, ng);
        for (j, entries) in self.a.iter().enumerate() {
            for &(i, v) in entries {
                a[(i, j)] += v;
            }
        }
        Ccg::new(g.as_ref(), &c, a.as_ref(), &self.b, &self.blocks)
    }
}

impl Ccg {
    /// The convex hull `conv(X ∪ Y)` of two CCGs in `ℝⁿ`, in closed form
    /// \[Silvestre23\]: with `λ = (1 + μ)/2`, `μ ∈ [−1, 1]`, a point of the hull
    /// is `λx + (1 − λ)y`, and writing `ζ_x = λξ_x`, `ζ_y = (1 − λ)ξ_y`,
    ///
    /// ```math
    /// z = G_x\zeta_x + G_y\zeta_y + \tfrac{c_x - c_y}{2}\mu + \tfrac{c_x + c_y}{2},\quad
    /// A_x\zeta_x - \tfrac{b_x}{2}\mu = \tfrac{b_x}{2},\quad
    /// A_y\zeta_y + \tfrac{b_y}{2}\mu = \tfrac{b_y}{2},
    /// ```
    ///
    /// with every block of `X` scaled by `λ` and every block of `Y` by `1 − λ`:
    /// * an ℓ∞ coordinate keeps its box and gets the rows `±ζ_i − μ/2 + σ_± = −1/2`
    ///   (`Y`: `±ζ_i + μ/2 + σ_± = −1/2`) with box slacks `σ_± ∈ [−1, 1]`, so
    ///   `|ζ_i| ≤ λ` (two slacks per box coordinate, as [RK22, Thm. 5]);
    /// * an ℓ2 block becomes a second-order cone `(t, ζ)` with the row
    ///   `t − μ/2 = 1/2` (`‖ζ‖₂ ≤ λ`);
    /// * an ℓ1 block becomes `ζ = p − q` with `(p, q, s) ≥ 0` and the row
    ///   `1ᵀp + 1ᵀq + s − μ/2 = 1/2` (`‖ζ‖₁ ≤ λ`);
    /// * cone and orthant blocks are unchanged (`λK = K`).
    ///
    /// Sizes: `n_g = n_gx + n_gy + 1 + 2·(box coordinates) + (ℓ2 blocks) + (ℓ1
    /// sizes + ℓ1 blocks)`, `n_c = n_cx + n_cy + 2·(box coordinates) + (ℓ2 and
    /// ℓ1 blocks)`. A constrained zonotope stays a constrained zonotope.
    ///
    /// # Comparison
    /// CORA's `conZonotope/convHull` (`exact:Raghuraman`) and ZonoOpt's
    /// `convex_hull` build the same constrained zonotope for two constrained
    /// zonotopes [RK22, Thm. 5]. Here ℓ2 and ℓ1 blocks keep their shape (an
    /// ellipsoid's hull is not boxed), and cone blocks are allowed. ZonoOpt's
    /// inexact zonotope hull (Girard's outer zonotope) has no counterpart.
    ///
    /// # Soundness
    /// Exact for bounded sets, in exact arithmetic; the centre terms
    /// `(c_x ± c_y)/2` are rounded once, as in [`Ccg::translate`]. When a set
    /// has cone or orthant blocks the formula gives the *closed* convex hull
    /// (at `λ = 0` the recession directions of `X` remain): an outer bound.
    /// An empty `X` (or `Y`) gives `Y` (or `X`) up to that closure: at `λ = 0`
    /// every row of `X` reads `A_xζ_x = 0`, met by `ζ_x = 0`.
    ///
    /// # Errors
    /// [`crate::CcgError::DimensionMismatch`] if the dimensions differ.
    ///
    /// # Examples
    /// ```
    /// use ccg_core::Ccg;
    /// let a = Ccg::ball_l2(&[0.0, 0.0], 1.0).unwrap();
    /// let b = Ccg::ball_l2(&[4.0, 0.0], 1.0).unwrap();
    /// let hull = a.convex_hull(&b).unwrap();
    /// // A stadium: width 6 along x, 2 along y.
    /// let h = hull.support(&[1.0, 0.0]).unwrap().upper;
    /// assert!((h - 5.0).abs() < 1e-6 && h >= 5.0);
    /// let h = hull.support(&[0.0, 1.0]).unwrap().upper;
    /// assert!((h - 1.0).abs() < 1e-6);
    /// ```
    pub fn convex_hull(&self, other: &Ccg) -> Result<Ccg> {
        ensure_dim("convex_hull", self.dim(), other.dim())?;
        let n = self.dim();
        let mut out = Builder {
            n,
            g: Vec::new(),
            a: Vec::new(),
            blocks: Vec::new(),
            b: Vec::new(),
        };
        // Rows of X, then of Y: right-hand sides b/2; μ's entries come later.
        let rows_x: Vec<usize> = self.b().iter().map(|&v| out.row(0.5 * v)).collect();
        let rows_y: Vec<usize> = other.b().iter().map(|&v| out.row(0.5 * v)).collect();
        // μ first among the new box columns would break block contiguity;
        // it is added as a box column after the two sets.
        let mut mu_entries: Vec<(usize, f64)> = Vec::new();
        for (&r, &v) in rows_x.iter().zip(self.b()) {
            mu_entries.push((r, -0.5 * v));
        }
        for (&r, &v) in rows_y.iter().zip(other.b()) {
            mu_entries.push((r, 0.5 * v));
        }
        let mut box_rows: Vec<(usize, f64)> = Vec::new();
        for (set, rows, sign) in [(self, &rows_x, -1.0), (other, &rows_y, 1.0)] {
            scaled_blocks(set, rows, sign, &mut out, &mut mu_entries, &mut box_rows);
        }
        // μ: one box column.
        let cd: Vec<f64> = self
            .c()
            .iter()
            .zip(other.c())
            .map(|(x, y)| 0.5 * x - 0.5 * y)
            .collect();
        out.column(cd, mu_entries);
        out.blocks.push(Block::Linf(1));
        // The box slacks of the ℓ∞ rows: σ ∈ [−1, 1], coefficient 1.
        for (r, _) in &box_rows {
            out.column(vec![0.0; n], vec![(*r, 1.0)]);
        }
        if !box_rows.is_empty() {
            out.blocks.push(Block::Linf(box_rows.len()));
        }
        let c: Vec<f64> = self
            .c()
            .iter()
            .zip(other.c())
            .map(|(x, y)| 0.5 * x + 0.5 * y)
            .collect();
        out.finish(c)
    }
}

/// Appends the columns of `set`'s blocks scaled by `λ` (`sign = −1`, the
/// first set) or `1 − λ` (`sign = +1`): `μ` enters each new row with
/// coefficient `sign/2`, the right-hand side is `−1/2` for the box rows and
/// `1/2` for the cone-head and ℓ1 rows.
fn scaled_blocks(
    set: &Ccg,
    rows: &[usize],
    sign: f64,
    out: &mut Builder,
    mu: &mut Vec<(usize, f64)>,
    box_rows: &mut Vec<(usize, f64)>,
) {
    let n = set.dim();
    let (g, a) = (set.g(), set.a());
    let col = |j: usize, scale: f64| -> (Vec<f64>, Vec<(usize, f64)>) {
        let gc = (0..n).map(|i| scale * g[(i, j)]).collect();
        let ac = rows
            .iter()
            .enumerate()
            .filter(|&(i, _)| a[(i, j)] != 0.0)
            .map(|(i, &r)| (r, scale * a[(i, j)]))
            .collect();
        (gc, ac)
    };
    for (blk, range) in set.block_ranges() {
        match blk {
            Block::Linf(k) => {
                for j in range {
                    let (gc, mut ac) = col(j, 1.0);
                    // ±ζ_j + sign·μ/2 + σ = −1/2.
                    for s in [1.0, -1.0] {
                        let r = out.row(-0.5);
                        ac.push((r, s));
                        mu.push((r, 0.5 * sign));
                        box_rows.push((r, s));
                    }
                    out.column(gc, ac);
                }
                out.blocks.push(Block::Linf(k));
            }
            Block::L2(k) => {
                // (t, ζ) ∈ SOC with t + sign·μ/2 = 1/2.
                let r = out.row(0.5);
                out.column(vec![0.0; n], vec![(r, 1.0)]);
                mu.push((r, 0.5 * sign));
                for j in range {
                    let (gc, ac) = col(j, 1.0);
                    out.column(gc, ac);
                }
                out.blocks.push(Block::SecondOrderCone(k + 1));
            }
            Block::L1(k) => {
                // ζ = p − q, (p, q, s) ≥ 0, 1ᵀp + 1ᵀq + s + sign·μ/2 = 1/2.
                let r = out.row(0.5);
                mu.push((r, 0.5 * sign));
                for scale in [1.0, -1.0] {
                    for j in range.clone() {
                        let (gc, mut ac) = col(j, scale);
                        ac.push((r, 1.0));
                        out.column(gc, ac);
                    }
                }
                out.column(vec![0.0; n], vec![(r, 1.0)]);
                out.blocks.push(Block::NonNegative(2 * k + 1));
            }
            Block::SecondOrderCone(k) | Block::NonNegative(k) => {
                for j in range {
                    let (gc, ac) = col(j, 1.0);
                    out.column(gc, ac);
                }
                out.blocks.push(blk.with_size(k));
            }
        }
    }
}
