//! The image of a CCG under an interval matrix, bounded outward.

use faer::{Mat, MatRef};

use crate::ccg::{Ccg, ensure_finite_mat};
use crate::error::{CcgError, Result, ensure_dim};

impl Ccg {
    /// An outer bound of `{Rx : R ∈ [R_lo, R_hi], x ∈ Z}` (an `m × n` interval
    /// matrix): `R_c Z ⊕ B` with `R_c` the midpoint and `B` the box of
    /// half-widths
    ///
    /// ```math
    /// r_i = \sum_j \rho_{ij} \max(|\underline{x}_j|, |\overline{x}_j|),
    /// ```
    ///
    /// `ρ = (R_hi − R_lo)/2` the radius and `[x̲, x̄]` the certified interval
    /// hull of `Z`: for `R = R_c + Δ`, `|Δ| ≤ ρ`, `Rx = R_c x + Δx` and
    /// `|(Δx)_i| ≤ r_i`. The set `{Rx}` itself is not convex in general; this
    /// is its outer bound by a convex CCG. With `R_lo = R_hi` it is
    /// [`Ccg::linear_map`] (no box).
    ///
    /// # Comparison
    /// ZonoOpt's `affine_inclusion` (after Rego et al., 2020) adds the same
    /// kind of box, sized from a zonotope enclosing `Z`; CORA multiplies an
    /// `intervalMatrix` with a `zonotope` the same way and has no such
    /// product for constrained zonotopes. Here the box comes from the
    /// certified interval hull, which is tighter than a zonotope's when `Z`
    /// has constraints, and every block kind is kept.
    ///
    /// # Soundness
    /// An outer bound. `R_c` and `ρ` are chosen so that `[R_c − ρ, R_c + ρ] ⊇
    /// [R_lo, R_hi]` exactly (`ρ` rounded up); the hull is certified; `r_i`
    /// is summed with upward rounding and also covers the rounding of the
    /// products `R_c G` and `R_c c` for sets whose blocks are balls
    /// (`|ξ| ≤ 1`), so the result contains the image of every point of `Z`
    /// computed exactly. With cone or orthant blocks the central map has the
    /// rounding of [`Ccg::linear_map`].
    ///
    /// # Errors
    /// [`CcgError::DimensionMismatch`] if the bounds are not both `m × n`;
    /// [`CcgError::NonFinite`]; [`CcgError::InvalidArgument`] if some
    /// `R_lo > R_hi`; errors of [`Ccg::interval_hull`] (an unbounded `Z` with
    /// a non-degenerate interval gives [`CcgError::Unbounded`]).
    ///
    /// # Examples
    /// ```
    /// use ccg_core::Ccg;
    /// use ccg_core::faer::mat;
    /// let square = Ccg::interval(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
    /// // A rotation by an uncertain angle, as an interval matrix.
    /// let lo = mat![[0.9, -0.45], [0.4, 0.9]];
    /// let hi = mat![[1.0, -0.4], [0.45, 1.0]];
    /// let image = square.interval_map_outer(lo.as_ref(), hi.as_ref()).unwrap();
    /// // The corner (1, 1) mapped by R_hi's first row: 1.0 − 0.4 = 0.6 ≤ h.
    /// assert!(image.support(&[1.0, 0.0]).unwrap().upper >= 0.6);
    /// ```
    pub fn interval_map_outer(&self, r_lo: MatRef<'_, f64>, r_hi: MatRef<'_, f64>) -> Result<Ccg> {
        let n = self.dim();
        ensure_dim("interval_map_outer (columns of R_lo)", n, r_lo.ncols())?;
        ensure_dim("interval_map_outer (columns of R_hi)", n, r_hi.ncols())?;
        ensure_dim(
            "interval_map_outer (rows of R_hi)",
            r_lo.nrows(),
            r_hi.nrows(),
        )?;
        ensure_finite_mat("R_lo", r_lo)?;
        ensure_finite_mat("R_hi", r_hi)?;
        let m = r_lo.nrows();
        for i in 0..m {
            for j in 0..n {
                if r_lo[(i, j)] > r_hi[(i, j)] {
                    return Err(CcgError::InvalidArgument {
                        op: "interval_map_outer",
                        reason: format!("R_lo[({i}, {j})] > R_hi[({i}, {j})]"),
                    });
                }
            }
        }
        let mid = Mat::from_fn(m, n, |i, j| {
            let (l, h) = (r_lo[(i, j)], r_hi[(i, j)]);
            if l == h { l } else { 0.5 * l + 0.5 * h }
        });
        let rad = Mat::from_fn(m, n, |i, j| {
            let (l, h, c) = (r_lo[(i, j)], r_hi[(i, j)], mid[(i, j)]);
            let r = (h - c).max(c - l).max(0.0);
            if r == 0.0 {
                0.0
            } else {
                (r * (1.0 + f64::EPSILON)).next_up()
            }
        });
        let central = self.linear_map(mid.as_ref())?;
        let wide = (0..m).any(|i| (0..n).any(|j| rad[(i, j)] > 0.0));
        // Rounding of R_c G and R_c c for ball blocks: per row,
        // γ_n (|R_c| |G| 1 + |R_c| |c|).
        let balls = self.has_bounded_generators();
        let gamma = (n as f64 + 2.0) * f64::EPSILON;
        let mut radius = vec![0.0; m];
        if wide {
            let hull = self.interval_hull()?;
            for i in 0..m {
                let mut s = 0.0;
                for j in 0..n {
                    if rad[(i, j)] > 0.0 {
                        let x = hull.lo[j].abs().max(hull.hi[j].abs());
                        if !x.is_finite() {
                            return Err(CcgError::Unbounded {
                                op: "interval_map_outer",
                            });
                        }
                        s += rad[(i, j)] * x;
                    }
                }
                radius[i] = s;
            }
        }
        if balls {
            let g = self.g();
            for i in 0..m {
                let mut e = 0.0;
                for j in 0..n {
                    let row: f64 = (0..self.n_generators()).map(|k| g[(j, k)].abs()).sum();
                    e += mid[(i, j)].abs() * (row + self.c()[j].abs());
                }
                radius[i] += gamma * e;
            }
        }
        if radius.iter().all(|&r| r == 0.0) {
            return Ok(central);
        }
        for r in radius.iter_mut() {
            if *r > 0.0 {
                *r = (*r * (1.0 + gamma * 2.0)).next_up();
            }
        }
        let noise = Ccg::zonotope(
            Mat::from_fn(m, m, |i, j| if i == j { radius[i] } else { 0.0 }).as_ref(),
            &vec![0.0; m],
        )?
        .drop_trivial();
        central.minkowski_sum(&noise)
    }
}
