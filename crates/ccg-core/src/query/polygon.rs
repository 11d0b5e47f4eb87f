//! Planar sets: outer and inner polygons from support queries, and area bounds.
//!
//! For directions `d_k = (cos θ_k, sin θ_k)` with certified values `h_k`:
//! * the **outer polygon** `⋂_k {x : d_kᵀx ≤ h_k}` contains the set; its
//!   vertices are the intersections of consecutive support lines;
//! * the **inner polygon** `conv{x_k}` of the support points lies in the set (up
//!   to the solver's feasibility tolerance); a direction whose solve returned
//!   no primal point adds a support line but no inner vertex.
//!
//! Hence `area(inner) ≤ area(Z) ≤ area(outer)`. [`Ccg::area_bounds`] refines
//! adaptively where the gap triangles (outer vertex beyond an inner chord) are
//! largest, querying along the chord's outward normal (the sandwich rule)
//! until the relative gap is met. The refinement steers by floating-point
//! estimates; the returned bounds are then certified with every rounding
//! error accounted for (`bounds`): the outer area from the support lines,
//! the inner area from support points that are each proved to be near an
//! exact member.

use std::f64::consts::PI;

use crate::ccg::Ccg;
use crate::error::{CcgError, Result};
use crate::query::emptiness::interior_coefficients;
use crate::query::support::SupportSolver;
use crate::rounding::{add_up, dot_error, mul_up, norm2_up};
use crate::solve::PrimalCheck;

mod bounds;

/// One certified support sample of a planar set.
#[derive(Debug, Clone, PartialEq)]
pub struct SupportSample {
    /// Direction angle `θ` in radians.
    pub angle: f64,
    /// Certified upper bound of `h(d(θ))`.
    pub upper: f64,
    /// Support point: the solver's primal point (in the set up to its
    /// tolerance) when `in_set`, otherwise only the foot of the support line
    /// nearest the centre (the solve returned no usable point).
    pub point: [f64; 2],
    /// Whether `point` came from a solve, i.e. may stand for the set in an
    /// inner bound.
    pub in_set: bool,
}

/// The points of the samples that came from solves (the inner polygon).
fn inner_points(samples: &[SupportSample]) -> Vec<[f64; 2]> {
    samples
        .iter()
        .filter(|s| s.in_set)
        .map(|s| s.point)
        .collect()
}

/// Area bounds `inner ≤ area ≤ outer` of a planar set.
#[derive(Debug, Clone, PartialEq)]
pub struct AreaBounds {
    /// Area of the inner polygon (lower bound, up to solver tolerance).
    pub inner: f64,
    /// Area of the outer polygon (guaranteed upper bound).
    pub outer: f64,
    /// Number of support directions used.
    pub directions: usize,
}

impl AreaBounds {
    /// `(outer − inner) / outer` (0 for a degenerate set).
    pub fn relative_gap(&self) -> f64 {
        if self.outer > 0.0 {
            (self.outer - self.inner) / self.outer
        } else {
            0.0
        }
    }
}

/// Shoelace area of a closed polygon (vertices in order).
///
/// # Soundness
/// Rounded to nearest: not by itself a bound. The certified outer area of
/// [`Ccg::area_bounds`] pads it by the rounding of the vertices and of the
/// sum (see `outer_area`).
pub fn polygon_area(vertices: &[[f64; 2]]) -> f64 {
    let n = vertices.len();
    if n < 3 {
        return 0.0;
    }
    // Shift to the first vertex to limit cancellation.
    let o = vertices[0];
    let mut s = 0.0;
    for i in 1..n - 1 {
        let (a, b) = (vertices[i], vertices[i + 1]);
        s += (a[0] - o[0]) * (b[1] - o[1]) - (b[0] - o[0]) * (a[1] - o[1]);
    }
    0.5 * s.abs()
}

/// Smallest angular gap (radians) that [`Ccg::area_bounds`] still bisects;
/// closer support lines give ill-conditioned outer vertices.
const MIN_BISECT_ANGLE: f64 = 1e-6;

fn dir(angle: f64) -> [f64; 2] {
    [angle.cos(), angle.sin()]
}

/// Intersection of the lines `d(a)ᵀx = ha` and `d(b)ᵀx = hb`.
fn line_intersection(a: f64, ha: f64, b: f64, hb: f64) -> [f64; 2] {
    let (da, db) = (dir(a), dir(b));
    let det = da[0] * db[1] - da[1] * db[0];
    [
        (ha * db[1] - hb * da[1]) / det,
        (da[0] * hb - db[0] * ha) / det,
    ]
}

/// Vertices of the outer polygon of sorted samples (consecutive angles `< π`
/// apart): the intersections of consecutive support lines, each line moved
/// outward by the vertices' certified rounding error (of the order of
/// `u·size/sin(gap)`), so that their convex hull contains the set.
///
/// # Soundness
/// The convex hull of the returned vertices contains the set: the hull of
/// consecutive intersections of lines with gaps below `π` contains their
/// intersection, and the outward move exceeds the error of every computed
/// vertex (computed relative to a point near the set, so far from the
/// origin only the final translation's rounding, also covered, grows). If
/// some consecutive pair of lines is not certified to meet (parallel or a
/// gap of `π`), the plain intersections are returned, which contain the set
/// only up to their rounding.
pub fn outer_vertices(samples: &[SupportSample]) -> Vec<[f64; 2]> {
    let o = reference_point(samples);
    bounds::outer_vertices(&bounds::relative_lines(&lines_of(samples), o), o)
        .unwrap_or_else(|| plain_outer_vertices(samples))
}

/// The certified lines `(d_k, h_k)` of the samples, `d_k` exactly the
/// direction each query used.
fn lines_of(samples: &[SupportSample]) -> Vec<([f64; 2], f64)> {
    samples.iter().map(|s| (dir(s.angle), s.upper)).collect()
}

/// A floating-point point near the set (the mean of the sample points), so
/// that the certified geometry works with sizes, not positions.
fn reference_point(samples: &[SupportSample]) -> [f64; 2] {
    let pts: Vec<[f64; 2]> = samples
        .iter()
        .filter(|s| s.in_set)
        .map(|s| s.point)
        .collect();
    let pts = if pts.is_empty() {
        samples.iter().map(|s| s.point).collect()
    } else {
        pts
    };
    let n = pts.len().max(1) as f64;
    // Each point divided first, to stay finite near f64::MAX.
    let mean = |i: usize| pts.iter().map(|p| p[i] / n).sum::<f64>();
    let o = [mean(0), mean(1)];
    if o.iter().all(|v| v.is_finite()) {
        o
    } else {
        [0.0, 0.0]
    }
}

/// The intersections of consecutive lines, in floating point (no error
/// bound): the refinement's estimate.
fn plain_outer_vertices(samples: &[SupportSample]) -> Vec<[f64; 2]> {
    let n = samples.len();
    (0..n)
        .map(|k| {
            let (s, t) = (&samples[k], &samples[(k + 1) % n]);
            line_intersection(s.angle, s.upper, t.angle, t.upper)
        })
        .collect()
}

/// Estimate of the outer polygon's area, padded by an estimate of its
/// rounding: a vertex `v` of two lines with `det = sin(θ_t − θ_s)` is off by
/// about `ε(|h_s| + |h_t| + 2‖v‖₁)/|det|` per coordinate; 8 times that, times
/// twice the perimeter, plus `1e-12` relative. Steers the refinement only;
/// the returned bound is certified by `bounds::outer_area`.
fn estimate_outer_area(samples: &[SupportSample]) -> f64 {
    let v = plain_outer_vertices(samples);
    let n = samples.len();
    let mut worst: f64 = 0.0;
    let mut perimeter = 0.0;
    for k in 0..n {
        let (s, t) = (&samples[k], &samples[(k + 1) % n]);
        let (da, db) = (dir(s.angle), dir(t.angle));
        let det = (da[0] * db[1] - da[1] * db[0]).abs();
        let (p, q) = (v[k], v[(k + 1) % n]);
        let size = s.upper.abs() + t.upper.abs() + 2.0 * (p[0].abs() + p[1].abs());
        worst = worst.max(8.0 * f64::EPSILON * size / det);
        perimeter += (q[0] - p[0]).hypot(q[1] - p[1]);
    }
    let a = polygon_area(&v);
    a + 1e-12 * a + 2.0 * perimeter * worst
}

fn check_planar(set: &Ccg, op: &'static str) -> Result<()> {
    if set.dim() != 2 {
        return Err(CcgError::DimensionMismatch {
            op,
            expected: 2,
            found: set.dim(),
        });
    }
    Ok(())
}

/// Collects certified samples of a planar set, reusing one solver.
pub struct PlanarSampler<'a> {
    solver: SupportSolver<'a>,
}

impl<'a> PlanarSampler<'a> {
    /// Prepares sampling of a planar set.
    ///
    /// # Errors
    /// [`CcgError::DimensionMismatch`] unless `dim = 2`.
    pub fn new(set: &'a Ccg) -> Result<Self> {
        check_planar(set, "PlanarSampler")?;
        Ok(PlanarSampler {
            solver: SupportSolver::new(set)?,
        })
    }

    /// A certified sample at `angle`.
    ///
    /// # Errors
    /// [`CcgError::Unbounded`] if the set is unbounded in that direction;
    /// [`CcgError::EmptySet`] if it is proved empty.
    pub fn sample(&mut self, angle: f64) -> Result<SupportSample> {
        Ok(self.sample_with_coefficients(angle)?.0)
    }

    /// As [`PlanarSampler::sample`], with the generator coefficients of the
    /// point when it came from a solve.
    fn sample_with_coefficients(
        &mut self,
        angle: f64,
    ) -> Result<(SupportSample, Option<Vec<f64>>)> {
        let d = dir(angle);
        let (s, xi) = self.solver.support_with_coefficients(&d)?;
        if !s.upper.is_finite() {
            return Err(CcgError::Unbounded {
                op: "planar support",
            });
        }
        // Without a primal point, use the foot of the support line nearest the
        // centre: only the outer bound is then meaningful.
        let (point, in_set) = match s.point {
            Some(p) => ([p[0], p[1]], true),
            None => {
                let c = self.solver.set().c();
                let off = s.upper - (d[0] * c[0] + d[1] * c[1]);
                ([c[0] + off * d[0], c[1] + off * d[1]], false)
            }
        };
        Ok((
            SupportSample {
                angle,
                upper: s.upper,
                point,
                in_set,
            },
            xi.filter(|_| in_set),
        ))
    }

    /// Certified samples at `k ≥ 3` uniformly spaced angles starting at `offset`.
    ///
    /// # Errors
    /// As [`PlanarSampler::sample`]; `InvalidArgument` if `k < 3`.
    pub fn uniform(&mut self, k: usize, offset: f64) -> Result<Vec<SupportSample>> {
        if k < 3 {
            return Err(CcgError::InvalidArgument {
                op: "uniform samples",
                reason: format!("need at least 3 directions, got {k}"),
            });
        }
        (0..k)
            .map(|i| self.sample(offset + 2.0 * PI * i as f64 / k as f64))
            .collect()
    }
}

/// Fractions `θ` tried, smallest first, when pulling a support point toward
/// the certified interior point (`(1 − θ)ξ_k + θξ_c`) so that it has the
/// margin the member check needs.
const PULL_IN: [f64; 5] = [
    9.094947017729282e-13, // 2⁻⁴⁰
    9.313225746154785e-10, // 2⁻³⁰
    9.5367431640625e-7,    // 2⁻²⁰
    0.0009765625,          // 2⁻¹⁰
    0.0625,                // 2⁻⁴
];

/// The point `c + Gξ` of a certified `ξ` with the radius (per coordinate) within
/// which an exact member lies: the rounding of `c + Gξ` plus `‖G_i‖₂·δ` for
/// the certified correction `δ`.
fn member_of(set: &Ccg, xi: &[f64], delta: f64) -> bounds::Member {
    let g = set.g();
    let mut p = [0.0; 2];
    let mut rho = [0.0_f64; 2];
    for i in 0..2 {
        let ci = set.c()[i];
        let (mut s, mut mag, mut terms) = (ci, ci.abs(), usize::from(ci != 0.0));
        let row: Vec<f64> = (0..set.n_generators()).map(|j| g[(i, j)]).collect();
        for (gij, x) in row.iter().zip(xi) {
            if *gij != 0.0 && *x != 0.0 {
                let t = gij * x;
                s += t;
                mag += t.abs();
                terms += 1;
            }
        }
        p[i] = s;
        let r = add_up(dot_error(terms, mag), mul_up(norm2_up(&row), delta));
        rho[i] = r;
    }
    if !(p[0].is_finite() && p[1].is_finite()) {
        rho = [f64::INFINITY; 2];
    }
    bounds::Member { p, rho }
}

/// Certified `(inner, outer)` areas of `set` from sorted samples and the
/// coefficients of their points (see `bounds`).
fn certified_areas(set: &Ccg, samples: &[SupportSample], xis: &[Option<Vec<f64>>]) -> (f64, f64) {
    let o = reference_point(samples);
    let outer = bounds::outer_area(bounds::relative_lines(&lines_of(samples), o));
    let check = PrimalCheck::new(set, &[]);
    let anchor = interior_coefficients(set)
        .ok()
        .flatten()
        .and_then(|xi| check.certify(&xi));
    let Some(anchor) = anchor else {
        return (0.0, outer);
    };
    let mut members = Vec::new();
    for xi in xis.iter().flatten() {
        for theta in PULL_IN {
            let pulled: Vec<f64> = xi
                .iter()
                .zip(&anchor.xi)
                .map(|(x, c)| (1.0 - theta) * x + theta * c)
                .collect();
            if let Some(p) = check.certify(&pulled) {
                members.push(member_of(set, &p.xi, p.delta));
                break;
            }
        }
    }
    let inner = bounds::inner_area(member_of(set, &anchor.xi, anchor.delta), &members);
    (inner.min(outer), outer)
}

/// The next direction between samples `s` (angle `a`) and `t` (angle `b > a`):
/// the outward normal of the inner chord `x_s x_t` (the sandwich rule). Its
/// support line touches the set where it is farthest beyond the chord, so
/// one query either finds a new boundary point there or proves the chord an
/// edge; on polygons the refinement ends once every vertex is found. Falls
/// back to the bisector when the chord is degenerate or its normal is not
/// strictly inside `(a, b)` (rounding, or points off the boundary).
fn refinement_angle(s: &SupportSample, t: &SupportSample, a: f64, b: f64) -> f64 {
    let (p, q) = (s.point, t.point);
    let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
    let mid = 0.5 * (a + b);
    if !(dx.is_finite() && dy.is_finite()) || dx.hypot(dy) == 0.0 {
        return mid;
    }
    // Outward normal of a counter-clockwise chord: the chord rotated by −90°.
    let mut th = dy.atan2(dx) - 0.5 * PI;
    while th < a {
        th += 2.0 * PI;
    }
    while th >= a + 2.0 * PI {
        th -= 2.0 * PI;
    }
    let margin = 0.05 * (b - a);
    if th > a + margin && th < b - margin {
        th
    } else {
        mid
    }
}

/// Area of the "gap triangle" between samples `s` and `t`: the outer vertex and
/// the inner chord `x_s x_t`.
fn gap(s: &SupportSample, t: &SupportSample) -> f64 {
    let v = line_intersection(s.angle, s.upper, t.angle, t.upper);
    let (p, q) = (s.point, t.point);
    0.5 * ((q[0] - p[0]) * (v[1] - p[1]) - (v[0] - p[0]) * (q[1] - p[1])).abs()
}

impl Ccg {
    /// Outer polygon from `k` uniformly spaced certified support lines
    /// (counter-clockwise vertices). Its convex hull contains the set.
    ///
    /// # Soundness
    /// Outer bound: every edge lies on a certified support line moved
    /// outward by the certified rounding error of the vertices (see
    /// [`outer_vertices`]).
    ///
    /// # Errors
    /// Not planar, `k < 3`, unbounded or empty set.
    pub fn outer_polygon(&self, k: usize) -> Result<Vec<[f64; 2]>> {
        let samples = PlanarSampler::new(self)?.uniform(k, 0.0)?;
        Ok(outer_vertices(&samples))
    }

    /// Inner polygon: the support points of `k` uniformly spaced directions
    /// (counter-clockwise). Lies in the set up to solver tolerance; directions
    /// whose solve returned no primal point contribute no vertex.
    ///
    /// # Soundness
    /// An *inner* approximation, not a bound: its vertices are the solver's
    /// primal points, feasible to the solver's tolerance (`1e-8`).
    ///
    /// # Errors
    /// As [`Ccg::outer_polygon`].
    pub fn inner_polygon(&self, k: usize) -> Result<Vec<[f64; 2]>> {
        let samples = PlanarSampler::new(self)?.uniform(k, 0.0)?;
        Ok(inner_points(&samples))
    }

    /// Area bounds `inner ≤ area ≤ outer`, refined adaptively until
    /// `(outer − inner) ≤ rel_gap · outer` or `max_directions` is reached.
    ///
    /// # Soundness
    /// Both bounds are certified at every finite magnitude. `outer` is the
    /// area of the polygon of the certified support lines, bounded above with
    /// the error of every vertex and of the sum (lines that may be redundant
    /// are dropped, which only enlarges it); `inner` is the area of a fan of
    /// triangles around a certified interior point whose vertices are the
    /// support points, each pulled in by at most `2⁻⁴` of the way (`2⁻⁴⁰`
    /// when possible) and proved to lie within a bounded distance of an
    /// exact member, bounded below. An `inner` of `0` means no such fan could
    /// be certified (for example a set with more than 400 constraints).
    ///
    /// # Errors
    /// Not planar, unbounded or empty set; `InvalidArgument` for a non-positive
    /// or non-finite `rel_gap`.
    ///
    /// # Examples
    /// ```
    /// use ccg_core::Ccg;
    /// let disc = Ccg::ball_l2(&[0.0, 0.0], 1.0).unwrap();
    /// let a = disc.area_bounds(1e-3, 512).unwrap();
    /// assert!(a.inner <= std::f64::consts::PI && std::f64::consts::PI <= a.outer);
    /// assert!(a.relative_gap() <= 1e-3);
    /// ```
    pub fn area_bounds(&self, rel_gap: f64, max_directions: usize) -> Result<AreaBounds> {
        Ok(self.area_bounds_with_samples(rel_gap, max_directions)?.0)
    }

    /// As [`Ccg::area_bounds`], also returning the certified support samples
    /// (sorted by angle) behind the bounds: [`outer_vertices`] of them is the
    /// outer polygon and their points the inner one, so a caller that also
    /// draws the set needs no second round of support queries.
    ///
    /// # Soundness
    /// As [`Ccg::area_bounds`]; every sample's `upper` is a certified support
    /// value.
    ///
    /// # Errors
    /// As [`Ccg::area_bounds`].
    pub fn area_bounds_with_samples(
        &self,
        rel_gap: f64,
        max_directions: usize,
    ) -> Result<(AreaBounds, Vec<SupportSample>)> {
        if !(rel_gap.is_finite() && rel_gap > 0.0) {
            return Err(CcgError::InvalidArgument {
                op: "area_bounds",
                reason: format!("relative gap must be positive and finite, got {rel_gap}"),
            });
        }
        let mut sampler = PlanarSampler::new(self)?;
        let mut samples = Vec::with_capacity(8);
        let mut xis = Vec::with_capacity(8);
        for i in 0..8 {
            let (s, xi) = sampler.sample_with_coefficients(2.0 * PI * i as f64 / 8.0)?;
            samples.push(s);
            xis.push(xi);
        }
        let finish = |samples: Vec<SupportSample>, xis: &[Option<Vec<f64>>]| {
            let (inner, outer) = certified_areas(self, &samples, xis);
            let bounds = AreaBounds {
                inner,
                outer,
                directions: samples.len(),
            };
            Ok((bounds, samples))
        };
        loop {
            let inner = polygon_area(&inner_points(&samples));
            let outer = estimate_outer_area(&samples);
            if outer - inner <= rel_gap * outer || samples.len() >= max_directions.max(8) {
                return finish(samples, &xis);
            }
            // Bisect the largest gaps (up to a quarter of the edges per round).
            let n = samples.len();
            let mut gaps: Vec<(f64, usize)> = (0..n)
                .map(|k| (gap(&samples[k], &samples[(k + 1) % n]), k))
                .collect();
            gaps.sort_by(|a, b| b.0.total_cmp(&a.0));
            let budget = (max_directions.saturating_sub(n)).min(n.div_ceil(4)).max(1);
            let target = (outer - inner) / n as f64;
            let mut new = Vec::new();
            for &(g, k) in gaps.iter() {
                if new.len() >= budget || (g < 0.25 * target && !new.is_empty()) {
                    break;
                }
                let a = samples[k].angle;
                let mut b = samples[(k + 1) % n].angle;
                if b <= a {
                    b += 2.0 * PI;
                }
                // Thin sets concentrate the gap at their tips; bisecting there
                // forever makes consecutive angles coincide (the outer vertex
                // becomes NaN). Stop at a minimum angular width.
                if b - a < MIN_BISECT_ANGLE {
                    continue;
                }
                new.push(sampler.sample_with_coefficients(refinement_angle(
                    &samples[k],
                    &samples[(k + 1) % n],
                    a,
                    b,
                ))?);
            }
            if new.is_empty() {
                return finish(samples, &xis);
            }
            let mut all: Vec<(SupportSample, Option<Vec<f64>>)> =
                samples.into_iter().zip(xis).collect();
            for (mut s, xi) in new {
                s.angle = s.angle.rem_euclid(2.0 * PI);
                all.push((s, xi));
            }
            all.sort_by(|a, b| a.0.angle.total_cmp(&b.0.angle));
            (samples, xis) = all.into_iter().unzip();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shoelace_unit_square() {
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert!((polygon_area(&sq) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn samples_without_a_primal_point_add_no_inner_vertex() {
        let s = |angle: f64, point: [f64; 2], in_set: bool| SupportSample {
            angle,
            upper: 1.0,
            point,
            in_set,
        };
        // The fourth "point" is a support-line foot far outside the set.
        let samples = [
            s(0.0, [1.0, 0.0], true),
            s(0.5 * PI, [0.0, 1.0], true),
            s(PI, [-1.0, 0.0], true),
            s(1.5 * PI, [0.0, -5.0], false),
        ];
        let pts = inner_points(&samples);
        assert_eq!(pts.len(), 3);
        assert!((polygon_area(&pts) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn lines_intersect_at_corner() {
        let v = line_intersection(0.0, 1.0, PI / 2.0, 2.0);
        assert!((v[0] - 1.0).abs() < 1e-12 && (v[1] - 2.0).abs() < 1e-12);
    }
}
