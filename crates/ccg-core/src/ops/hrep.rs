//! Halfspace (H-) and vertex (V-) representations of a CCG in low
//! dimension, both outer, from the n-D sandwich of [`crate::query::volume`].

use faer::Mat;

use crate::ccg::Ccg;
use crate::error::{CcgError, Result};
use crate::query::hull::IntervalHull;
use crate::query::volume::VolumeOptions;
use crate::query::volume::sandwich::Sandwich;

/// A polytope `{x : d_iᵀx ≤ h_i}` containing a set, with certified offsets.
#[derive(Debug, Clone, PartialEq)]
pub struct HPolytope {
    /// The normals `d_i` (not normalised: each is the direction queried).
    pub normals: Vec<Vec<f64>>,
    /// The certified offsets `h_i ≥ h_Z(d_i)`.
    pub offsets: Vec<f64>,
    /// The refinement confirmed every facet of its inner polytope: the set
    /// is, up to `10⁻⁷` of its size, this polytope (an exact H-representation
    /// of a polytope), and only the confirmed facets and the box faces are
    /// listed.
    pub converged: bool,
}

impl HPolytope {
    /// Dimension `n`.
    pub fn dim(&self) -> usize {
        self.normals.first().map_or(0, Vec::len)
    }

    /// Whether `p` is proved outside the set: some `d_iᵀp > h_i` beyond the
    /// rounding of the dot product.
    ///
    /// # Soundness
    /// `true` is a proof (the half-spaces contain the set); `false` proves
    /// nothing.
    pub fn excludes(&self, p: &[f64]) -> bool {
        p.len() == self.dim()
            && self.normals.iter().zip(&self.offsets).any(|(d, &h)| {
                let (mut v, mut a) = (-h, h.abs());
                for (x, y) in d.iter().zip(p) {
                    v += x * y;
                    a += (x * y).abs();
                }
                v > (d.len() as f64 + 2.0) * f64::EPSILON * a
            })
    }

    /// The polytope as a constrained zonotope [Scott16, Thm. 1], with the
    /// box of its coordinate half-spaces.
    ///
    /// # Soundness
    /// Exact for the polytope (Thm. 1 with a rigorous lower bound of every
    /// row over the box, see [`Ccg::from_halfspaces`]), hence an outer bound
    /// of the set it was computed from.
    ///
    /// # Errors
    /// [`CcgError::InvalidArgument`] if the half-spaces hold no face of the
    /// box (`±e_i`) for some coordinate; errors of [`Ccg::from_halfspaces`].
    pub fn to_ccg(&self) -> Result<Ccg> {
        let n = self.dim();
        let (mut lo, mut hi) = (vec![f64::NEG_INFINITY; n], vec![f64::INFINITY; n]);
        for (d, &h) in self.normals.iter().zip(&self.offsets) {
            let nz: Vec<usize> = (0..n).filter(|&k| d[k] != 0.0).collect();
            if let [k] = nz[..] {
                // d_k x_k ≤ h.
                let v = h / d[k];
                let v = if d[k] > 0.0 {
                    v.next_up()
                } else {
                    v.next_down()
                };
                if d[k] > 0.0 {
                    hi[k] = hi[k].min(v);
                } else {
                    lo[k] = lo[k].max(v);
                }
            }
        }
        if lo.iter().chain(&hi).any(|v| !v.is_finite()) {
            return Err(CcgError::InvalidArgument {
                op: "HPolytope::to_ccg",
                reason: "every coordinate needs both box faces".into(),
            });
        }
        let h = Mat::from_fn(self.normals.len(), n, |i, j| self.normals[i][j]);
        Ccg::from_halfspaces(h.as_ref(), &self.offsets, Some(&IntervalHull { lo, hi }))
    }
}

impl Ccg {
    /// An outer H-representation: the certified support half-spaces of the
    /// n-D sandwich ([`Ccg::volume_bounds`]), refined along the inner hull's
    /// facet normals until every facet is confirmed or the budget of
    /// `options` is spent. For a polytope the refinement converges to its
    /// facets ([`HPolytope::converged`]): the result is then its H-
    /// representation (up to `10⁻⁷` of its size, and the box faces).
    ///
    /// # Comparison
    /// CORA's `conZonotope/polytope` is exact: it enumerates the halfspaces
    /// of the lifted zonotope `⟨[c; −b], [G; A]⟩` (a number exponential in
    /// the generators) and keeps their slice at the constraint coordinates 0
    /// (in 2-D, the hull of the vertices). ZonoOpt has no H-representation;
    /// its Python `get_vertices` (for plotting) refines vertices along the
    /// facet normals of their hull, the rule used here, with SciPy's linear
    /// programs and Qhull taken at their word. Here the result is a certified
    /// outer polytope in any dimension up to [`crate::MAX_VOLUME_DIM`], exact
    /// (to the tolerance above) only after convergence, at a cost set by the
    /// budget rather than by the number of faces.
    ///
    /// # Soundness
    /// Every offset is a certified support value (weak duality, rounded up),
    /// so the polytope contains the set. Listing only the confirmed facets
    /// after convergence drops certified half-spaces, which only enlarges it.
    ///
    /// # Errors
    /// As [`Ccg::volume_bounds`]: [`CcgError::Unbounded`], bad options,
    /// dimension outside `1..=MAX_VOLUME_DIM`.
    ///
    /// # Examples
    /// ```
    /// use ccg_core::{Ccg, VolumeOptions};
    /// let tri = Ccg::interval(&[0.0, 0.0], &[1.0, 1.0]).unwrap()
    ///     .intersect_halfspace(&[1.0, 1.0], 1.0).unwrap();
    /// let p = tri.outer_hpolytope(&VolumeOptions::default()).unwrap();
    /// assert!(p.excludes(&[0.6, 0.6]) && !p.excludes(&[0.2, 0.2]));
    /// ```
    pub fn outer_hpolytope(&self, options: &VolumeOptions) -> Result<HPolytope> {
        let mut budget = options.budget("outer_hpolytope", self.dim())?;
        budget.rel_gap = None;
        budget.final_bounds = false;
        let s = Sandwich::run(self, budget)?;
        let n = self.dim();
        let keep: Vec<usize> = if s.converged {
            // The box faces (first 2n) and the confirmed facets.
            (0..2 * n).chain(s.confirmed.iter().copied()).collect()
        } else {
            (0..s.halfspaces.len()).collect()
        };
        let mut normals = Vec::with_capacity(keep.len());
        let mut offsets = Vec::with_capacity(keep.len());
        for i in keep {
            let (d, h) = &s.halfspaces[i];
            let dup = normals
                .iter()
                .zip(&offsets)
                .any(|(e, g): (&Vec<f64>, &f64)| e == d && *g <= *h);
            if !dup {
                normals.push(d.clone());
                offsets.push(*h);
            }
        }
        Ok(HPolytope {
            normals,
            offsets,
            converged: s.converged,
        })
    }

    /// An outer V-representation: points whose convex hull contains the set
    /// (`2 ≤ n ≤ MAX_VOLUME_DIM`). They are the vertices `w_k` of the
    /// certified inner hull scaled about its apex `o` out to the certified
    /// support planes (`o + T_k(w_k − o)`, `T_k` the largest scale `T_σ` of
    /// the facets at `w_k`; [`crate::query::volume`]), and `o`. For a
    /// polytope, after convergence, they are its vertices up to the pull of
    /// the inner points (a relative `10⁻⁵`), with duplicates.
    ///
    /// # Soundness
    /// In exact arithmetic the hull of the points contains the set (every
    /// scaled cone lies in it). The points are rounded to nearest; a caller
    /// that needs a certificate (as [`Ccg::contains_set`] does) must allow
    /// for that rounding.
    ///
    /// # Errors
    /// As [`Ccg::outer_hpolytope`]; [`CcgError::SolveFailed`] when no
    /// certified inner hull was found within the budget (a flat set).
    pub fn outer_vertex_set(&self, options: &VolumeOptions) -> Result<Vec<Vec<f64>>> {
        Ok(vertex_cover(self, options, "outer_vertex_set")?.0)
    }
}

/// The scaled hull vertices and the apex, and the apex alone.
pub(crate) fn vertex_cover(
    set: &Ccg,
    options: &VolumeOptions,
    op: &'static str,
) -> Result<(Vec<Vec<f64>>, Vec<f64>)> {
    if set.dim() < 2 {
        return Err(CcgError::InvalidArgument {
            op,
            reason: "needs dimension 2 or more".into(),
        });
    }
    let budget = options.budget(op, set.dim())?;
    let s = Sandwich::run(set, budget)?;
    let Some((hull, apex, cover)) = s.cover.as_ref() else {
        return Err(CcgError::SolveFailed {
            query: op,
            reason: "no certified inner hull within the budget".into(),
        });
    };
    let mut scale = vec![0.0_f64; s.points.len()];
    for (f, &t) in hull.facets.iter().zip(&cover.scale) {
        for &v in f {
            scale[v] = scale[v].max(t);
        }
    }
    let mut points = vec![apex.clone()];
    for (v, &t) in scale.iter().enumerate() {
        if t > 0.0 {
            points.push(
                s.points[v]
                    .iter()
                    .zip(apex)
                    .map(|(w, o)| o + t * (w - o))
                    .collect(),
            );
        }
    }
    Ok((points, apex.clone()))
}
