//! Certified volume bounds in `ℝⁿ` (`1 ≤ n ≤ 8`, meant for `n ≤ 6`).
//!
//! Points certified inside the set ([`Ccg::contains_point`], `Inside`: the
//! solver's support points pulled a little towards a certified interior point
//! `o`) span an **inner polytope** `Q`. Its facets `σ`, seen from `o`, are
//! checked to wrap `o` exactly once (see the module `certify`), so
//! * the cones `conv(o, σ)` lie in the set and do not overlap:
//!   `inner = Σ_σ D_σ / n! ≤ vol(Z)` (`D_σ = det[w_k − o]`, enclosed
//!   rigorously and rounded down);
//! * for a certified support half-space `dᵀx ≤ h̄(d)` with `dᵀ(w_k − o) > 0`
//!   at every vertex of `σ`, the part of `Z` seen through `σ` lies in the
//!   cone scaled by `T_σ = (h̄ − dᵀo) / min_k dᵀ(w_k − o)` about `o`:
//!   `vol(Z) ≤ outer = Σ_σ T_σⁿ |D_σ| / n!`, rounded up (the module `cover`).
//!
//! Hence `inner ≤ vol(Z) ≤ outer`, with no solver tolerance on either side.
//! [`Ccg::volume_bounds`] refines along the outward normals of the inner
//! hull's facets, largest cone first (the n-D form of the sandwich rule of
//! [`Ccg::area_bounds`]): each query gives the facet its own support plane
//! (`T_σ → 1`) and either a point beyond it or the facet confirmed as a face
//! of the set. On polytopes (boxes, simplices, zonotopes) the bounds meet up
//! to the pull towards `o` (a relative `10⁻⁵`); on curved sets both converge
//! as the budget grows, the outer one more slowly. Measured on the unit ball
//! with the default budget: relative gaps 0.003 in 2-D, 0.15 in 3-D, 0.6 in
//! 4-D, above 0.9 in 5-D and 6-D (where the budget must grow for a useful
//! outer bound); boxes, simplices and zonotopes reach `10⁻⁵` up to 4-D.
//!
//! # Cost
//! One support query and one to three point-containment solves per
//! direction, plus one inner hull per round. The number of facets grows
//! quickly with the dimension, which is why the default budget
//! ([`VolumeOptions::default`]) shrinks per dimension beyond four and
//! [`VolumeOptions::max_facets`] caps every hull; a failed or capped hull
//! falls back to a weaker bound (the interval hull's volume outside, the
//! last certified inner volume inside), never to a wrong one.

mod certify;
pub(crate) mod cover;
mod det;
pub(crate) mod hull;
pub(crate) mod sandwich;

use crate::ccg::Ccg;
use crate::error::{CcgError, Result};
use sandwich::{Budget, Sandwich};

/// Largest dimension [`Ccg::volume_bounds`] accepts.
pub const MAX_VOLUME_DIM: usize = 8;

/// Options of [`Ccg::volume_bounds`].
#[derive(Debug, Clone, PartialEq)]
pub struct VolumeOptions {
    /// Stop once `(outer − inner) ≤ rel_gap · outer`. Default `10⁻²`.
    pub rel_gap: f64,
    /// Largest number of support directions; `None` (the default) picks
    /// `64n` up to four dimensions and fewer beyond (`160` in 5-D, `120` in
    /// 6-D, `96` above). Measured on the 2-core build machine (release
    /// build): 0.06 s for the unit ball in 4-D, 0.03 s for a zonotope with
    /// six generators.
    pub max_directions: Option<usize>,
    /// Largest number of facets of any hull built on the way. Default
    /// `200 000`.
    pub max_facets: usize,
}

impl Default for VolumeOptions {
    fn default() -> Self {
        VolumeOptions {
            rel_gap: 1e-2,
            max_directions: None,
            max_facets: 200_000,
        }
    }
}

impl VolumeOptions {
    /// The validated budget of a sandwich run in dimension `n` (in one
    /// dimension the interval hull and the span of the certified points are
    /// the bounds: no refinement).
    pub(crate) fn budget(&self, op: &'static str, n: usize) -> Result<Budget> {
        if n == 0 || n > MAX_VOLUME_DIM {
            return Err(CcgError::InvalidArgument {
                op,
                reason: format!("dimension must be 1..={MAX_VOLUME_DIM}, got {n}"),
            });
        }
        if !(self.rel_gap.is_finite() && self.rel_gap > 0.0) {
            return Err(CcgError::InvalidArgument {
                op,
                reason: format!(
                    "relative gap must be positive and finite, got {}",
                    self.rel_gap
                ),
            });
        }
        let max_directions = self.directions_for(n);
        if max_directions == 0 || self.max_facets == 0 {
            return Err(CcgError::InvalidArgument {
                op,
                reason: "the direction and facet budgets must be positive".into(),
            });
        }
        Ok(Budget {
            max_directions: if n == 1 { 6 } else { max_directions },
            rel_gap: (n > 1).then_some(self.rel_gap),
            final_bounds: n > 1,
            max_facets: self.max_facets,
        })
    }

    /// The direction budget for dimension `n`.
    pub fn directions_for(&self, n: usize) -> usize {
        self.max_directions.unwrap_or(match n {
            0..=4 => 64 * n.max(1),
            5 => 160,
            6 => 120,
            _ => 96,
        })
    }
}

/// Volume bounds `inner ≤ vol ≤ outer` of a set in `ℝⁿ`.
#[derive(Debug, Clone, PartialEq)]
pub struct VolumeBounds {
    /// Certified lower bound (volume of the hull of certified inner points).
    pub inner: f64,
    /// Certified upper bound (the scaled cones of the inner hull, or the
    /// interval hull's volume when their certificate failed).
    pub outer: f64,
    /// Number of support directions used.
    pub directions: usize,
    /// Number of points certified inside.
    pub inner_points: usize,
    /// Every facet of the inner hull was confirmed as a face of the set: the
    /// set is (up to `10⁻⁷` of its size) the inner polytope.
    pub converged: bool,
}

impl VolumeBounds {
    /// `(outer − inner) / outer` (0 for a set of zero volume).
    pub fn relative_gap(&self) -> f64 {
        if self.outer > 0.0 {
            (self.outer - self.inner) / self.outer
        } else {
            0.0
        }
    }
}

impl Ccg {
    /// Volume bounds `inner ≤ vol(Z) ≤ outer`, refined until
    /// `(outer − inner) ≤ rel_gap · outer` or the direction budget is spent.
    /// See the module documentation for the method.
    ///
    /// # Soundness
    /// Both bounds are certified. `inner` is the volume of cones whose
    /// vertices were all certified inside the set by [`Ccg::contains_point`]
    /// (`Inside`), each determinant enclosed rigorously and the facet
    /// complex checked closed and wrapping the apex once; when a check fails
    /// it is 0. `outer` is the volume of the same cones scaled out to
    /// certified support planes (weak-duality bounds, [`Ccg::support`]), every
    /// dot product, ratio and power rounded up; when the certificate fails it
    /// is the volume of the certified interval hull. Each bound is the best
    /// of the rounds, every one of which is certified.
    ///
    /// # Errors
    /// [`CcgError::InvalidArgument`] for `n = 0`, `n > MAX_VOLUME_DIM`, a
    /// non-positive or non-finite `rel_gap` or a zero budget;
    /// [`CcgError::Unbounded`] for an unbounded set; solver setup errors. A
    /// set proved empty has bounds `0 ≤ vol ≤ 0`.
    ///
    /// # Examples
    /// ```
    /// use ccg_core::{Ccg, VolumeOptions};
    /// let ball = Ccg::ball_l2(&[0.0; 3], 1.0).unwrap();
    /// let v = ball.volume_bounds(&VolumeOptions::default()).unwrap();
    /// let exact = 4.0 / 3.0 * std::f64::consts::PI;
    /// assert!(v.inner <= exact && exact <= v.outer);
    /// assert!(v.relative_gap() < 0.2);
    /// ```
    pub fn volume_bounds(&self, options: &VolumeOptions) -> Result<VolumeBounds> {
        let n = self.dim();
        let budget = options.budget("volume_bounds", n)?;
        let s = match Sandwich::run(self, budget) {
            Ok(s) => s,
            Err(CcgError::EmptySet { .. }) => {
                return Ok(VolumeBounds {
                    inner: 0.0,
                    outer: 0.0,
                    directions: 0,
                    inner_points: 0,
                    converged: true,
                });
            }
            Err(e) => return Err(e),
        };
        let (inner, outer) = if n == 1 {
            interval_bounds(&s)
        } else {
            (s.inner_volume, s.outer_volume)
        };
        Ok(VolumeBounds {
            inner: inner.min(outer),
            outer,
            directions: s.queries,
            inner_points: s.points.len(),
            converged: s.converged,
        })
    }
}

/// In one dimension: the certified points' span and the interval hull.
fn interval_bounds(s: &Sandwich) -> (f64, f64) {
    let (lo, hi) = s
        .points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
            (l.min(p[0]), h.max(p[0]))
        });
    let inner = if hi > lo {
        ((hi - lo) * (1.0 - 2.0 * f64::EPSILON)).max(0.0)
    } else {
        0.0
    };
    (inner, cover::box_volume(&s.lo, &s.hi))
}
