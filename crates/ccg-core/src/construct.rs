//! Constructors: points, boxes, zonotopes, constrained zonotopes, ellipsoids,
//! ℓ1/ℓ2 balls and H-polytopes (via [Scott16, Thm. 1]).

use faer::{Mat, MatRef};

use crate::block::Block;
use crate::ccg::{Ccg, ensure_finite_mat};
use crate::error::{CcgError, Result, ensure_dim, ensure_finite};
use crate::query::hull::IntervalHull;
use crate::solve::lp_box;

fn check_radius(op: &'static str, r: f64) -> Result<()> {
    if !r.is_finite() {
        return Err(CcgError::NonFinite { what: "radius" });
    }
    if r < 0.0 {
        return Err(CcgError::InvalidArgument {
            op,
            reason: format!("radius must be non-negative, got {r}"),
        });
    }
    Ok(())
}

/// `(lo + hi) / 2` without overflow.
fn midpoint(lo: f64, hi: f64) -> f64 {
    if lo == hi { lo } else { 0.5 * lo + 0.5 * hi }
}

/// The smallest float `r ≥ 0` with `[c − r, c + r] ⊇ [lo, hi]` in exact
/// arithmetic (the rounded half-width `(hi − lo)/2` can fall one ulp short).
fn covering_radius(lo: f64, c: f64, hi: f64) -> f64 {
    let mut r = (hi - c).max(c - lo).max(0.0);
    // `c + r ≥ hi` and `c − r ≤ lo` exactly, checked with error-free sums.
    let covers = |r: f64| exact_ge(c, r, hi) && exact_ge(-c, r, -lo);
    while !covers(r) && r.is_finite() {
        r = r.next_up();
    }
    r
}

/// Whether `a + b ≥ t` holds exactly (TwoSum: `a + b = s + e` exactly).
fn exact_ge(a: f64, b: f64, t: f64) -> bool {
    let s = a + b;
    let bb = s - a;
    let e = (a - (s - bb)) + (b - bb);
    s > t || (s == t && e >= 0.0)
}

impl Ccg {
    /// The single point `{c}` (no generators).
    ///
    /// # Errors
    /// [`CcgError::NonFinite`] for NaN/∞ coordinates.
    pub fn point(c: &[f64]) -> Result<Ccg> {
        ensure_finite("point", c)?;
        Ok(Ccg::from_parts_unchecked(
            Mat::zeros(c.len(), 0),
            c.to_vec(),
            Mat::zeros(0, 0),
            Vec::new(),
            Vec::new(),
        ))
    }

    /// The box `[lo, hi] = (diag((hi − lo)/2), (hi + lo)/2, ·, ·, B_∞)`;
    /// zero-width coordinates get no generator.
    ///
    /// # Errors
    /// Mismatched lengths, non-finite bounds, or `lo_i > hi_i`.
    ///
    /// # Examples
    /// ```
    /// use ccg_core::Ccg;
    /// let b = Ccg::interval(&[0.0, 1.0], &[2.0, 1.0]).unwrap();
    /// assert_eq!(b.n_generators(), 1);
    /// ```
    pub fn interval(lo: &[f64], hi: &[f64]) -> Result<Ccg> {
        ensure_dim("interval", lo.len(), hi.len())?;
        ensure_finite("interval lower bound", lo)?;
        ensure_finite("interval upper bound", hi)?;
        if let Some(i) = (0..lo.len()).find(|&i| lo[i] > hi[i]) {
            return Err(CcgError::InvalidArgument {
                op: "interval",
                reason: format!("lo[{i}] = {} > hi[{i}] = {}", lo[i], hi[i]),
            });
        }
        let n = lo.len();
        let widths: Vec<usize> = (0..n).filter(|&i| hi[i] > lo[i]).collect();
        let c: Vec<f64> = (0..n).map(|i| midpoint(lo[i], hi[i])).collect();
        let g = Mat::from_fn(n, widths.len(), |i, j| {
            if widths[j] == i {
                covering_radius(lo[i], c[i], hi[i])
            } else {
                0.0
            }
        });
        Ok(Ccg::from_parts_unchecked(
            g,
            c,
            Mat::zeros(0, widths.len()),
            Vec::new(),
            vec![Block::Linf(widths.len())],
        ))
    }

    /// The zonotope `{Gξ + c : ‖ξ‖_∞ ≤ 1}`.
    ///
    /// # Errors
    /// Size mismatch or non-finite data.
    pub fn zonotope(g: MatRef<'_, f64>, c: &[f64]) -> Result<Ccg> {
        Ccg::new(
            g,
            c,
            Mat::zeros(0, g.ncols()).as_ref(),
            &[],
            &[Block::Linf(g.ncols())],
        )
    }

    /// The constrained zonotope `{Gξ + c : Aξ = b, ‖ξ‖_∞ ≤ 1}` \[Scott16\].
    ///
    /// # Errors
    /// Size mismatch or non-finite data.
    pub fn constrained_zonotope(
        g: MatRef<'_, f64>,
        c: &[f64],
        a: MatRef<'_, f64>,
        b: &[f64],
    ) -> Result<Ccg> {
        Ccg::new(g, c, a, b, &[Block::Linf(g.ncols())])
    }

    /// The ellipsoid `{Gξ + c : ‖ξ‖₂ ≤ 1}` [RS, eq. (3)].
    ///
    /// # Errors
    /// Size mismatch or non-finite data.
    pub fn ellipsoid(g: MatRef<'_, f64>, c: &[f64]) -> Result<Ccg> {
        Ccg::new(
            g,
            c,
            Mat::zeros(0, g.ncols()).as_ref(),
            &[],
            &[Block::L2(g.ncols())],
        )
    }

    /// The Euclidean ball `(rI, c, ·, ·, B₂)` of radius `r ≥ 0` (a point if `r = 0`).
    ///
    /// # Errors
    /// Negative or non-finite radius, non-finite centre.
    pub fn ball_l2(c: &[f64], r: f64) -> Result<Ccg> {
        check_radius("ball_l2", r)?;
        if r == 0.0 {
            return Ccg::point(c);
        }
        let n = c.len();
        let g = Mat::<f64>::identity(n, n).as_ref() * faer::Scale(r);
        Ccg::ellipsoid(g.as_ref(), c)
    }

    /// The ℓ1 ball (cross-polytope) `(rI, c, ·, ·, B₁)` of radius `r ≥ 0`.
    ///
    /// # Errors
    /// Negative or non-finite radius, non-finite centre.
    pub fn ball_l1(c: &[f64], r: f64) -> Result<Ccg> {
        check_radius("ball_l1", r)?;
        if r == 0.0 {
            return Ccg::point(c);
        }
        let n = c.len();
        let g = Mat::<f64>::identity(n, n).as_ref() * faer::Scale(r);
        Ccg::new(
            g.as_ref(),
            c,
            Mat::zeros(0, n).as_ref(),
            &[],
            &[Block::L1(n)],
        )
    }

    /// The ℓ∞ ball (box) of radius `r ≥ 0` around `c`.
    ///
    /// # Errors
    /// Negative or non-finite radius, non-finite centre.
    pub fn ball_linf(c: &[f64], r: f64) -> Result<Ccg> {
        check_radius("ball_linf", r)?;
        if r == 0.0 {
            return Ccg::point(c);
        }
        // `(rI, c)` directly: going through `c ± r` would round the corners.
        let n = c.len();
        let g = Mat::<f64>::identity(n, n).as_ref() * faer::Scale(r);
        Ccg::zonotope(g.as_ref(), c)
    }

    /// The H-polytope `{x : Hx ≤ k}` intersected with a box `B` as a constrained
    /// zonotope, by [Scott16, Thm. 1]:
    ///
    /// ```math
    /// \big([\operatorname{diag}(h_B)\ 0],\ c_B,\ [H\operatorname{diag}(h_B)\ \ \operatorname{diag}(\tfrac{k-\sigma}{2})],\ \tfrac{k+\sigma}{2} - Hc_B,\ B_\infty\big)
    /// ```
    ///
    /// with `c_B`, `h_B` the box centre and half-widths (rounded so that the box
    /// covers `B`) and `σ ≤ Hc_B − |H|h_B` a lower bound of each row's minimum
    /// over the box (the floating-point value lowered by its rounding-error
    /// bound; the theorem holds for any lower bound). The result is exactly
    /// `P ∩ B`, so `P` may be unbounded when a box is given. Rows with
    /// `σ_i = k_i` get no slack.
    ///
    /// Without a box, the interval hull of `P` is computed by `2n` linear
    /// programs and certified from their multipliers (every rounding
    /// accounted for relative to the magnitudes of `H`, `k` and the box), so
    /// the result still equals `P`; that `P` is empty or unbounded is then
    /// the solver's claim.
    ///
    /// # Errors
    /// Size mismatch, non-finite data, [`CcgError::EmptySet`] if `P ∩ B = ∅` is
    /// evident from one row, [`CcgError::Unbounded`] if no box is given and `P`
    /// is unbounded.
    ///
    /// # Examples
    /// ```
    /// use ccg_core::Ccg;
    /// use faer::mat;
    /// // The triangle x ≥ 0, y ≥ 0, x + y ≤ 1.
    /// let h = mat![[-1.0, 0.0], [0.0, -1.0], [1.0, 1.0]];
    /// let tri = Ccg::from_halfspaces(h.as_ref(), &[0.0, 0.0, 1.0], None).unwrap();
    /// let a = tri.area_bounds(1e-4, 256).unwrap();
    /// assert!(a.inner <= 0.5 + 1e-6 && a.outer >= 0.5 - 1e-9 && a.outer < 0.5 + 1e-3);
    /// ```
    pub fn from_halfspaces(
        h: MatRef<'_, f64>,
        k: &[f64],
        bounding_box: Option<&IntervalHull>,
    ) -> Result<Ccg> {
        ensure_dim(
            "from_halfspaces (rows of H vs len of k)",
            h.nrows(),
            k.len(),
        )?;
        ensure_finite_mat("H", h)?;
        ensure_finite("k", k)?;
        let n = h.ncols();
        let computed;
        let bbox = match bounding_box {
            Some(b) => {
                ensure_dim("from_halfspaces (box lower corner)", n, b.lo.len())?;
                ensure_dim("from_halfspaces (box upper corner)", n, b.hi.len())?;
                ensure_finite("box", b.lo.iter().chain(&b.hi))?;
                b
            }
            None => {
                computed = lp_box(h, k)?;
                &computed
            }
        };
        let m = h.nrows();
        if let Some(i) = (0..n).find(|&i| bbox.lo[i] > bbox.hi[i]) {
            return Err(CcgError::InvalidArgument {
                op: "from_halfspaces",
                reason: format!("box has lo > hi in coordinate {i}"),
            });
        }
        let cb: Vec<f64> = (0..n).map(|i| midpoint(bbox.lo[i], bbox.hi[i])).collect();
        let hb: Vec<f64> = (0..n)
            .map(|i| covering_radius(bbox.lo[i], cb[i], bbox.hi[i]))
            .collect();
        let mut sigma = vec![0.0; m];
        let gam = 2.0 * (n + 3) as f64 * f64::EPSILON;
        for i in 0..m {
            let mut hc = 0.0;
            let mut spread = 0.0;
            let mut mag = 0.0;
            for j in 0..n {
                hc += h[(i, j)] * cb[j];
                spread += h[(i, j)].abs() * hb[j];
                mag += (h[(i, j)] * cb[j]).abs();
            }
            // A rigorous lower bound of min_B H_i x (Scott's theorem needs any
            // σ ≤ min, not the exact one), so that `EmptySet` is a proof.
            let row_zero = (0..n).all(|j| h[(i, j)] == 0.0);
            let err = if row_zero {
                0.0
            } else {
                gam * (mag + spread) + (2 * n + 1) as f64 * f64::MIN_POSITIVE
            };
            sigma[i] = (hc - spread) - err;
            if sigma[i] > k[i] {
                return Err(CcgError::EmptySet {
                    op: "from_halfspaces",
                });
            }
        }
        let slack_rows: Vec<usize> = (0..m).filter(|&i| sigma[i] < k[i]).collect();
        let ng = n + slack_rows.len();
        let g = Mat::from_fn(n, ng, |i, j| if i == j { hb[i] } else { 0.0 });
        let mut a = Mat::zeros(m, ng);
        let mut b = vec![0.0; m];
        for i in 0..m {
            let mut hc = 0.0;
            for j in 0..n {
                a[(i, j)] = h[(i, j)] * hb[j];
                hc += h[(i, j)] * cb[j];
            }
            b[i] = 0.5 * (k[i] + sigma[i]) - hc;
        }
        for (s, &i) in slack_rows.iter().enumerate() {
            a[(i, n + s)] = 0.5 * (k[i] - sigma[i]);
        }
        Ok(Ccg::from_parts_unchecked(g, cb, a, b, vec![Block::Linf(ng)]).drop_trivial())
    }
}
