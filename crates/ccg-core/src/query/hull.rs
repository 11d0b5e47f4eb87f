//! Interval hull: the smallest box containing the set, bounded outward.

use crate::ccg::Ccg;
use crate::error::{CcgError, Result};
use crate::query::support::SupportSolver;

/// An axis-aligned box `[lo, hi]`.
#[derive(Debug, Clone, PartialEq)]
pub struct IntervalHull {
    /// Lower corner.
    pub lo: Vec<f64>,
    /// Upper corner.
    pub hi: Vec<f64>,
}

impl IntervalHull {
    /// Whether `p` lies in the box (closed).
    ///
    /// # Soundness
    /// Exact comparisons of `p` with the stored corners (no tolerance). For a
    /// certified hull of a set the box is an outer bound, so `false` proves
    /// `p` is outside the set; `true` proves nothing about the set.
    pub fn contains(&self, p: &[f64]) -> bool {
        p.len() == self.lo.len()
            && p.iter()
                .zip(self.lo.iter().zip(&self.hi))
                .all(|(x, (l, h))| *l <= *x && *x <= *h)
    }
}

impl Ccg {
    /// Interval hull `[−h(−e_i), h(e_i)]` per coordinate: `2n` certified support
    /// queries on one assembled problem.
    ///
    /// # Soundness
    /// Outer bound: each face comes from a certified support value (see
    /// [`SupportSolver::support`]), so the box contains the set even when a solve
    /// is inexact; a failed solve gives a looser (possibly infinite) face.
    /// The returned box always has `lo ≤ hi`: certified faces that cross
    /// (`h(e_i) < −h(−e_i)`) prove the set empty, which is reported as an
    /// error instead.
    ///
    /// # Errors
    /// [`crate::CcgError::EmptySet`] if the set is proved empty (by a Farkas
    /// certificate or by crossing faces).
    ///
    /// # Examples
    /// ```
    /// use ccg_core::Ccg;
    /// let disc = Ccg::ball_l2(&[1.0, -1.0], 2.0).unwrap();
    /// let hull = disc.interval_hull().unwrap();
    /// assert!(hull.lo[0] <= -1.0 && hull.hi[1] >= 1.0 && hull.hi[1] < 1.0 + 1e-9);
    /// ```
    pub fn interval_hull(&self) -> Result<IntervalHull> {
        let n = self.dim();
        let mut solver = SupportSolver::new(self)?;
        let mut lo = vec![0.0; n];
        let mut hi = vec![0.0; n];
        let mut d = vec![0.0; n];
        for i in 0..n {
            d[i] = 1.0;
            hi[i] = solver.support(&d)?.upper;
            d[i] = -1.0;
            lo[i] = -solver.support(&d)?.upper;
            d[i] = 0.0;
            // Both faces are certified: a set inside `x_i ≤ hi` and
            // `x_i ≥ lo` with `hi < lo` has no point. (NaN cannot occur:
            // certified values are numbers or `+∞`.)
            if hi[i] < lo[i] {
                return Err(CcgError::EmptySet {
                    op: "interval_hull",
                });
            }
        }
        Ok(IntervalHull { lo, hi })
    }
}
