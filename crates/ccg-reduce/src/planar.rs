//! `ord_red` in the plane [RS, Sec. 2.5.2, Alg. 1]: adaptive enclosing polygons
//! from certified support lines, and their constrained-zonotope form.
//!
//! [RS, Sec. 2.5.2] reduces a planar CCG to order `n_max`: "It amounts to find
//! an enclosing polygon with `2n_max − 2` sides". A polygon `P = {x : Hx ≤ k}` with `m` sides becomes,
//! by [Scott16, Thm. 1] with a box `B ⊇ P`, a constrained zonotope with
//! `G ∈ ℝ^{2×(2+m)}` and `A ∈ ℝ^{m×(2+m)}`; for `m = 2n_max − 2` its order is
//! `⌈(2 + m)/2⌉ = n_max` ([`Ccg::order`]).
//!
//! # Algorithm ([`enclosing_polygon`])
//! 1. **Certified support lines.** `K₀` uniformly spaced directions
//!    `d_k = (cos θ_k, sin θ_k)` give certified values `h_k ≥ h_Z(d_k)` and
//!    support points `x_k` ([`PlanarSampler`], one reused solver for all
//!    directions), hence the outer polygon `Q = ⋂_k {x : d_kᵀx ≤ h_k} ⊇ Z` and
//!    the inner polygon `conv{x_k} ⊆ Z` (up to the solver's tolerance).
//! 2. **Adaptive refinement.** Until `K_max` directions are used or
//!    `area(Q) − area(inner) ≤ tol·area(Q)`, the angular gaps with the largest
//!    *gap triangle* (the corner of two consecutive lines against the chord of
//!    their support points) are split at the outward normal of that chord (the
//!    "sandwich" rule of Rote, 1992; the bisector when the normal falls outside
//!    the gap). The chord normal finds a flat edge of the set in one step, and
//!    thin slivers get their directions clustered near the normals of their
//!    long sides, where a uniform template is blind.
//! 3. **Selection.** Among the lines of `Q` (redundant ones dropped), choose
//!    `m` whose intersection has the least area. For a choice `S` whose
//!    consecutive normals are less than `π` apart, `P_S` is `Q` plus one
//!    *pocket* per pair `(a, b)` of consecutive chosen lines, the region
//!    between `Q` and their corner `v(a, b)`:
//!
//!    $$ \operatorname{area}(P_S) = \operatorname{area}(Q) + \sum_{(a,b)\ \text{consecutive in}\ S} \operatorname{pocket}(a, b). $$
//!
//!    Pocket areas come from prefix sums of the shoelace terms of `Q`
//!    (`O(K²)` in all), and a dynamic programme over the cyclic order, started
//!    from every line of one half-open arc of length `π` (every bounded choice
//!    has a line there), returns the **minimum-area choice among the candidate
//!    lines** in `O(K³ m)` (cf. Aggarwal, Chang & Yap, 1985, for the exact
//!    minimum-area circumscribed `m`-gon). The greedy rule used here
//!    (drop the line whose removal adds the smallest triangle) is
//!    [`Selection::Greedy`]; a fixed template of `m` uniform directions is
//!    [`Selection::Uniform`] (for comparison only).
//! 4. **Polishing** (optional, [`PolygonOptions::polish_rounds`]): directions
//!    halfway between each chosen line and its neighbouring candidates are
//!    sampled, and the selection is repeated.
//! 5. The centre is the area centroid of the chosen polygon, and the offsets are
//!    taken relative to it, rounded up.
//!
//! With the defaults (`K₀ = 12`, `K_max = 32`, `tol = 1 %`, no polishing) a
//! hexagon costs 18–30 support queries, and the selection itself well under a
//! millisecond. Where the directions are matters more than how many there are:
//! 256 *uniform* directions give a hexagon 7.1 % above the AUV sliver's area
//! (bearing 100°), the 27 adaptive ones of the default 3.2 %, because the chord
//! normals hit the sliver's flat side exactly.
//!
//! # Soundness
//! Every side of the result lies on a certified support line `d_kᵀx ≤ h_k` with
//! `h_k ≥ h_Z(d_k)`, so the polygon contains `Z` **whatever the accuracy of the
//! solver**: an inexact solve only loosens a line. Selection, areas and vertices
//! only decide *which* certified lines are kept; they never move a line inward.
//! The change of origin to the centre is rounded upward
//! (`o_k ≥ h_k − d_kᵀc` exactly), and [`Polygon::to_ccg`] pads the half-plane
//! offsets and the box so that the floating-point evaluation of Thm. 1 cannot
//! shrink the set.
//!
//! # Example
//! ```
//! use ccg_core::Ccg;
//! use ccg_reduce::planar::{enclosing_polygon, reduce_planar};
//! let disc = Ccg::ball_l2(&[1.0, 2.0], 1.0).unwrap();
//! let hexagon = enclosing_polygon(&disc, 6).unwrap();
//! assert_eq!(hexagon.sides(), 6);
//! // The regular hexagon around the unit disc has area 2√3 ≈ 3.464.
//! assert!(hexagon.area() >= std::f64::consts::PI && hexagon.area() < 3.47);
//! let cz = reduce_planar(&disc, 4).unwrap();
//! assert!(cz.is_constrained_zonotope() && cz.order() <= 4);
//! ```

use std::f64::consts::PI;

use ccg_core::{Ccg, CcgError, IntervalHull, PlanarSampler, polygon_area};
use faer::Mat;

use crate::error::{ReduceError, Result};

const EPS: f64 = f64::EPSILON;
const TAU: f64 = 2.0 * PI;

/// Normals whose Euclidean norm is within this of 1 count as unit normals and
/// are kept bit for bit (f32-rounded unit vectors are within `1e-7`).
pub const NORMAL_TOL: f64 = 1e-6;

/// The reason [`Polygon::build`] gives for an empty intersection.
const EMPTY_POLYGON: &str = "the polygon is empty";

/// Largest number of sides a [`Polygon`] may have (the message header stores it in a `u16`).
pub const MAX_SIDES: usize = u16::MAX as usize;

type P2 = [f64; 2];

fn cross(a: P2, b: P2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn dot(a: P2, b: P2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// A bound on the rounding error of [`dot`].
fn dot_err(a: P2, b: P2) -> f64 {
    3.0 * EPS * ((a[0] * b[0]).abs() + (a[1] * b[1]).abs())
}

fn dir(angle: f64) -> P2 {
    [angle.cos(), angle.sin()]
}

/// Intersection of the lines `naᵀx = ha` and `nbᵀx = hb` (not parallel).
fn meet(na: P2, ha: f64, nb: P2, hb: f64) -> P2 {
    let det = cross(na, nb);
    [
        (ha * nb[1] - hb * na[1]) / det,
        (na[0] * hb - nb[0] * ha) / det,
    ]
}

/// Counter-clockwise angle from `a` to `b`, in `[0, 2π)`.
fn ccw_gap(a: P2, b: P2) -> f64 {
    let g = cross(a, b).atan2(dot(a, b));
    if g < 0.0 { g + TAU } else { g }
}

/// Whether the counter-clockwise turn from unit vector `a` to unit vector `b`
/// lies in `(δ, π − δ)` with `sin δ = 10⁻¹⁰`, so that lines with these normals
/// meet at a representable point and the cone they span is pointed. (Turns
/// within `δ` of `π` count as unbounded: the vertex would lie `10¹⁰` times
/// farther out than the offsets.)
fn turns_less_than_pi(a: P2, b: P2) -> bool {
    cross(a, b) > 1e-10
}

/// An upper bound of `a − b` (exact `a − b ≤` result).
fn sub_up(a: f64, b: f64) -> f64 {
    (a - b).next_up()
}

/// An upper bound of `a + b`.
fn add_up(a: f64, b: f64) -> f64 {
    (a + b).next_up()
}

/// Area centroid of a convex polygon (vertex mean if the area vanishes).
fn centroid(vertices: &[P2]) -> P2 {
    let n = vertices.len();
    if n == 0 {
        return [0.0, 0.0];
    }
    let o = vertices[0];
    let (mut a2, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for i in 1..n.saturating_sub(1) {
        let p = [vertices[i][0] - o[0], vertices[i][1] - o[1]];
        let q = [vertices[i + 1][0] - o[0], vertices[i + 1][1] - o[1]];
        let w = cross(p, q);
        a2 += w;
        cx += w * (p[0] + q[0]);
        cy += w * (p[1] + q[1]);
    }
    let spread = vertices
        .iter()
        .map(|v| (v[0] - o[0]).abs() + (v[1] - o[1]).abs())
        .fold(0.0, f64::max);
    if a2.abs() > 1e-12 * spread * spread && a2.abs() > 0.0 {
        [o[0] + cx / (3.0 * a2), o[1] + cy / (3.0 * a2)]
    } else {
        let (sx, sy) = vertices.iter().fold((0.0, 0.0), |(sx, sy), v| {
            (sx + v[0] - o[0], sy + v[1] - o[1])
        });
        [o[0] + sx / n as f64, o[1] + sy / n as f64]
    }
}

// ---------------------------------------------------------------------------
// Polygon
// ---------------------------------------------------------------------------

/// A convex polygon `{x : n_kᵀ(x − c) ≤ o_k, k = 1..m}`: unit normals `n_k`
/// sorted by angle (counter-clockwise), offsets `o_k` relative to the centre `c`.
///
/// This is the set \[RS\] transmits (Sec. 2.5.2: `6n − 4` numbers for
/// `m = 2n − 2` sides, see [`crate::message`]) and the output of `ord_red` in the
/// plane before its conversion to a constrained zonotope ([`Polygon::to_ccg`]).
/// The centre is the synchronized point estimate `p̂ = centre(X^send)` of
/// [RS, Alg. 1]; for polygons made by [`enclosing_polygon`] it is the area
/// centroid, so it lies inside.
///
/// Invariants (checked by [`Polygon::new`]): `3 ≤ m ≤` [`MAX_SIDES`]; all data
/// finite; every normal has unit length within [`NORMAL_TOL`]; consecutive
/// normals are less than `π` apart (so the polygon is bounded); the polygon is
/// non-empty. Redundant half-planes are allowed (they are simply inactive).
///
/// # Examples
/// ```
/// use ccg_reduce::planar::Polygon;
/// // The square [-1, 1]² around the centre (3, 4).
/// let sq = Polygon::new(
///     [3.0, 4.0],
///     vec![[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]],
///     vec![1.0, 1.0, 1.0, 1.0],
/// )
/// .unwrap();
/// assert_eq!(sq.sides(), 4);
/// assert!((sq.area() - 4.0).abs() < 1e-12);
/// assert!(sq.contains([3.5, 4.9]) && !sq.contains([4.5, 4.0]));
/// assert!(sq.support([1.0, 1.0]) >= 9.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    center: P2,
    normals: Vec<P2>,
    offsets: Vec<f64>,
    /// `R ≥ max_{x ∈ P} ‖x − c‖_∞`, a rigorous bound (used by [`Polygon::support`]).
    radius: f64,
    /// The sides used for the weak-duality bounds, in angular order (the
    /// active ones; all sides if that cannot be established).
    active: Vec<usize>,
}

/// Whether [`Polygon::build`] may rescale non-unit normals.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Normals {
    /// Rescale normals that are not unit within [`NORMAL_TOL`].
    Rescale,
    /// Reject them.
    Strict,
}

impl Polygon {
    /// Builds the polygon `{x : n_kᵀ(x − c) ≤ o_k}` and checks it.
    ///
    /// The sides are sorted by the angle of their normals. A normal whose norm
    /// differs from 1 by at most [`NORMAL_TOL`] is kept bit for bit; any other
    /// non-zero normal is divided by its norm, together with its offset (exact up
    /// to the rounding of that division).
    ///
    /// # Errors
    /// [`ReduceError::InvalidArgument`] if the lengths differ, there are fewer
    /// than 3 or more than [`MAX_SIDES`] sides, a value is NaN or infinite, a
    /// normal is zero, two consecutive normals are `π` or more apart (an
    /// unbounded polygon), or the polygon is empty.
    pub fn new(center: [f64; 2], normals: Vec<[f64; 2]>, offsets: Vec<f64>) -> Result<Polygon> {
        Polygon::build(center, normals, offsets, Normals::Rescale).map_err(|reason| {
            ReduceError::InvalidArgument {
                op: "Polygon::new",
                reason,
            }
        })
    }

    /// The checking constructor behind [`Polygon::new`] and the message decoder.
    pub(crate) fn build(
        center: P2,
        normals: Vec<P2>,
        offsets: Vec<f64>,
        policy: Normals,
    ) -> std::result::Result<Polygon, String> {
        let m = normals.len();
        if offsets.len() != m {
            return Err(format!("{m} normals but {} offsets", offsets.len()));
        }
        if m < 3 {
            return Err(format!("a polygon needs at least 3 sides, got {m}"));
        }
        if m > MAX_SIDES {
            return Err(format!("at most {MAX_SIDES} sides are supported, got {m}"));
        }
        if !center.iter().all(|v| v.is_finite()) {
            return Err("the centre is not finite".into());
        }
        let mut sides = Vec::with_capacity(m);
        for (k, (mut n, mut o)) in normals.into_iter().zip(offsets).enumerate() {
            if !(n[0].is_finite() && n[1].is_finite() && o.is_finite()) {
                return Err(format!("side {k} is not finite"));
            }
            let norm = n[0].hypot(n[1]);
            if norm == 0.0 {
                return Err(format!("normal {k} is zero"));
            }
            if (norm - 1.0).abs() > NORMAL_TOL {
                match policy {
                    Normals::Rescale => {
                        n = [n[0] / norm, n[1] / norm];
                        o /= norm;
                    }
                    Normals::Strict => {
                        return Err(format!("normal {k} has norm {norm}, not 1"));
                    }
                }
            }
            sides.push((n[1].atan2(n[0]), n, o));
        }
        sides.sort_by(|a, b| a.0.total_cmp(&b.0));
        let normals: Vec<P2> = sides.iter().map(|s| s.1).collect();
        let offsets: Vec<f64> = sides.iter().map(|s| s.2).collect();
        // Bounded: every counter-clockwise turn between consecutive normals < π.
        for k in 0..m {
            let (a, b) = (normals[k], normals[(k + 1) % m]);
            let gap = ccw_gap(a, b);
            let ok = if gap < 0.5 * PI {
                true
            } else if gap > 1.5 * PI {
                // Exactly-equal normals give gap 0 and land in the first branch;
                // a turn of nearly 2π means the normals leave a half-plane uncovered.
                false
            } else {
                turns_less_than_pi(a, b)
            };
            if !ok {
                return Err(format!(
                    "unbounded: normals {k} and {} are {gap:.6} rad apart (need < π)",
                    (k + 1) % m
                ));
            }
        }
        let mut poly = Polygon {
            center,
            normals,
            offsets,
            radius: f64::INFINITY,
            active: (0..m).collect(),
        };
        poly.radius = poly
            .rigorous_radius()
            .ok_or_else(|| "unbounded or too large for f64 geometry".to_string())?;
        let b = poly.relative_box();
        if !b.iter().all(|v| v.is_finite()) {
            return Err("too large for f64 geometry".into());
        }
        if b[0] > b[1] || b[2] > b[3] {
            return Err(EMPTY_POLYGON.into());
        }
        let slack = 1e-12 * (1.0 + poly.radius);
        let vertices = poly.clip(slack);
        if vertices.is_empty() {
            return Err(EMPTY_POLYGON.into());
        }
        poly.restrict_to_active(&vertices);
        Ok(poly)
    }

    /// Restricts the dual bounds to the sides that touch the polygon (within
    /// `10⁻⁹` of its size), which makes them tight when some sides are
    /// redundant. Any subset of the sides gives valid bounds; if the subset
    /// would not bound the polygon, all sides are kept.
    fn restrict_to_active(&mut self, vertices: &[P2]) {
        let tol = 1e-9 * (1.0 + self.radius);
        let active: Vec<usize> = (0..self.sides())
            .filter(|&k| {
                let (n, o) = (self.normals[k], self.offsets[k]);
                vertices.iter().any(|v| o - dot(n, *v) <= tol)
            })
            .collect();
        if active.len() < 3 || active.len() == self.sides() {
            return;
        }
        let bounded = (0..active.len()).all(|t| {
            let (a, b) = (
                self.normals[active[t]],
                self.normals[active[(t + 1) % active.len()]],
            );
            turns_less_than_pi(a, b) || (ccw_gap(a, b) < 0.5 * PI)
        });
        if !bounded {
            return;
        }
        let all = std::mem::replace(&mut self.active, active);
        match self.rigorous_radius() {
            Some(r) if r <= self.radius => self.radius = r,
            _ => self.active = all,
        }
    }

    /// The centre `c` (the synchronized point estimate of [RS, Alg. 1]).
    pub fn center(&self) -> [f64; 2] {
        self.center
    }
    /// The unit normals `n_k`, sorted counter-clockwise by angle.
    pub fn normals(&self) -> &[[f64; 2]] {
        &self.normals
    }
    /// The offsets `o_k` relative to the centre.
    pub fn offsets(&self) -> &[f64] {
        &self.offsets
    }
    /// Number of sides `m` (half-planes, redundant ones included).
    pub fn sides(&self) -> usize {
        self.normals.len()
    }

    /// Weak-duality bound on `max_{x∈P} dᵀ(x − c)` from the two consecutive
    /// active normals whose cone holds `d`: returns `(value, ρ)` with
    /// `max dᵀ(x − c) ≤ value + ρ·max‖x − c‖_∞` exactly.
    fn dual_parts(&self, d: P2) -> (f64, f64) {
        let act = &self.active;
        let m = act.len();
        let dn = d[0].abs() + d[1].abs();
        let mut best: Option<(f64, usize, usize, f64, f64)> = None;
        for t in 0..m {
            let (i, j) = (act[t], act[(t + 1) % m]);
            let (ni, nj) = (self.normals[i], self.normals[j]);
            let det = cross(ni, nj);
            if det.is_nan() || det <= 0.0 {
                continue;
            }
            let a = cross(d, nj) / det;
            let b = cross(ni, d) / det;
            let score = a.min(b);
            if best.is_none_or(|(s, ..)| score > s) {
                best = Some((score, i, j, a, b));
            }
        }
        let Some((_, i, j, a, b)) = best else {
            return (f64::INFINITY, 0.0);
        };
        let (a, b) = (a.max(0.0), b.max(0.0));
        let (ni, nj) = (self.normals[i], self.normals[j]);
        // d = a n_i + b n_j + r; r is computed with an error below the second term.
        let r = [d[0] - a * ni[0] - b * nj[0], d[1] - a * ni[1] - b * nj[1]];
        let rho = r[0].abs()
            + r[1].abs()
            + 4.0 * EPS * (dn + a * (ni[0].abs() + ni[1].abs()) + b * (nj[0].abs() + nj[1].abs()));
        let (ta, tb) = (a * self.offsets[i], b * self.offsets[j]);
        let value = (ta + tb + 3.0 * EPS * (ta.abs() + tb.abs())).next_up();
        (value, rho.next_up())
    }

    /// `R ≥ max_{x∈P} ‖x − c‖_∞`: with `±e_iᵀ(x − c) ≤ v + ρR` for the four axis
    /// directions, `R ≤ max(v)/(1 − max ρ)`.
    fn rigorous_radius(&self) -> Option<f64> {
        let axes = [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]];
        let mut v_max = 0.0_f64;
        let mut rho_max = 0.0_f64;
        for e in axes {
            let (v, rho) = self.dual_parts(e);
            v_max = v_max.max(v);
            rho_max = rho_max.max(rho);
        }
        if !(v_max.is_finite() && rho_max < 0.5) {
            return None;
        }
        let r = (v_max / (1.0 - rho_max)) * (1.0 + 4.0 * EPS);
        r.is_finite().then(|| r.next_up())
    }

    /// Certified upper bound of `max_{x∈P} dᵀ(x − c)`.
    pub(crate) fn support_relative(&self, d: P2) -> f64 {
        let (v, rho) = self.dual_parts(d);
        let t = rho * self.radius;
        let bound = (v + t + 2.0 * EPS * (v.abs() + t)).next_up();
        // In the direction of a side's own normal, its offset is a bound too (exact).
        self.normals
            .iter()
            .zip(&self.offsets)
            .filter(|(n, _)| **n == d)
            .fold(bound, |b, (_, &o)| b.min(o))
    }

    /// Certified upper bound of the support function `h_P(d) = max_{x∈P} dᵀx`.
    ///
    /// Computed by weak duality from the two consecutive normals whose cone
    /// contains `d` (`d = a n_i + b n_j`, `a, b ≥ 0`, so
    /// `dᵀx ≤ a(n_iᵀc + o_i) + b(n_jᵀc + o_j)`), with every rounding error
    /// bounded; exact up to a few ulps when both sides are active.
    ///
    /// # Soundness
    /// Never below the true value (for finite `d`; `NaN` propagates).
    pub fn support(&self, d: [f64; 2]) -> f64 {
        let s = self.support_relative(d);
        let dc = dot(d, self.center);
        add_up(s, dc + dot_err(d, self.center)).next_up()
    }

    /// The bounding box relative to the centre: `[x_lo, x_hi, y_lo, y_hi]`.
    fn relative_box(&self) -> [f64; 4] {
        [
            -self.support_relative([-1.0, 0.0]),
            self.support_relative([1.0, 0.0]),
            -self.support_relative([0.0, -1.0]),
            self.support_relative([0.0, 1.0]),
        ]
    }

    /// Vertices relative to the centre: the box clipped by every half-plane
    /// (Sutherland–Hodgman), offsets relaxed by `slack`.
    fn clip(&self, slack: f64) -> Vec<P2> {
        let b = self.relative_box();
        let mut poly = vec![[b[0], b[2]], [b[1], b[2]], [b[1], b[3]], [b[0], b[3]]];
        let mut next = Vec::with_capacity(poly.len() + 4);
        for (n, &o) in self.normals.iter().zip(&self.offsets) {
            next.clear();
            let k = poly.len();
            for i in 0..k {
                let p = poly[i];
                let q = poly[(i + 1) % k];
                let sp = dot(*n, p) - o - slack;
                let sq = dot(*n, q) - o - slack;
                if sp <= 0.0 {
                    next.push(p);
                }
                if (sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0) {
                    let t = sp / (sp - sq);
                    next.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
                }
            }
            next.dedup();
            if next.len() > 1 && next.first() == next.last() {
                next.pop();
            }
            std::mem::swap(&mut poly, &mut next);
            if poly.is_empty() {
                break;
            }
        }
        poly
    }

    /// Vertices relative to the centre; a numerically degenerate (zero-width)
    /// polygon is clipped with offsets relaxed by `10⁻¹²` of its size.
    fn relative_vertices(&self) -> Vec<P2> {
        let rel = self.clip(0.0);
        if rel.is_empty() {
            self.clip(1e-12 * (1.0 + self.radius))
        } else {
            rel
        }
    }

    /// The vertices, counter-clockwise (computed in floating point by clipping
    /// the bounding box; accurate to rounding, not certified).
    pub fn vertices(&self) -> Vec<[f64; 2]> {
        self.relative_vertices()
            .iter()
            .map(|v| [self.center[0] + v[0], self.center[1] + v[1]])
            .collect()
    }

    /// The area (shoelace formula on the vertices).
    pub fn area(&self) -> f64 {
        polygon_area(&self.relative_vertices())
    }

    /// The area centroid of the polygon (vertex mean for a degenerate polygon).
    pub fn centroid(&self) -> [f64; 2] {
        let c = centroid(&self.relative_vertices());
        [self.center[0] + c[0], self.center[1] + c[1]]
    }

    /// Whether `p` satisfies every half-plane, evaluated in floating point
    /// (points within rounding of the boundary may go either way).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        let y = [p[0] - self.center[0], p[1] - self.center[1]];
        self.normals
            .iter()
            .zip(&self.offsets)
            .all(|(n, &o)| dot(*n, y) <= o)
    }

    /// The polygon as a constrained zonotope, by [Scott16, Thm. 1] with the
    /// polygon's bounding box `B` (certified by [`Polygon::support`], padded
    /// outward by `1e-9` of its width): `G ∈ ℝ^{2×(2+m)}`, `A ∈ ℝ^{m×(2+m)}`,
    /// order `⌈(2 + m)/2⌉`.
    ///
    /// # Paper
    /// The receiver's reconstruction in [RS, Sec. 2.5.2] ("the receiver rebuilds
    /// the set with Theorem 1"); for `m = 2n − 2` this is the paper's
    /// `G ∈ ℝ^{2×2n}`.
    ///
    /// # Soundness
    /// Outer bound of the polygon: Thm. 1 is exact (`P ∩ B = P`), the absolute
    /// offsets `o_k + n_kᵀc` are rounded up, and each is padded by
    /// `32ε(|o_k| + |n_k|ᵀ(|c| + |c_B| + h_B))`, which dominates the rounding
    /// of the theorem's floating-point evaluation.
    ///
    /// # Errors
    /// [`ReduceError::Core`] if the constrained zonotope cannot be built (not
    /// expected for a valid polygon).
    ///
    /// # Examples
    /// ```
    /// use ccg_reduce::planar::Polygon;
    /// let tri = Polygon::new(
    ///     [0.0, 0.0],
    ///     vec![[1.0, 0.0], [0.0, 1.0], [-1.0, -1.0]],
    ///     vec![1.0, 1.0, 1.0],
    /// )
    /// .unwrap();
    /// let cz = tri.to_ccg().unwrap();
    /// assert_eq!((cz.n_generators(), cz.n_constraints()), (5, 3));
    /// let h = cz.support(&[1.0, 1.0]).unwrap().upper;
    /// assert!(h >= 2.0 && h < 2.0 + 1e-6);
    /// ```
    pub fn to_ccg(&self) -> Result<Ccg> {
        let b = self.relative_box();
        let c = self.center;
        let lo_rel = [b[0], b[2]];
        let hi_rel = [b[1], b[3]];
        let mut lo = [0.0; 2];
        let mut hi = [0.0; 2];
        for i in 0..2 {
            let width = hi_rel[i] - lo_rel[i];
            let pad =
                1e-9 * width + 64.0 * EPS * (1.0 + c[i].abs() + lo_rel[i].abs() + hi_rel[i].abs());
            lo[i] = (c[i] + lo_rel[i]).next_down() - pad;
            hi[i] = (c[i] + hi_rel[i]).next_up() + pad;
        }
        let cb = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
        let hb = [0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1])];
        let m = self.sides();
        let h = Mat::from_fn(m, 2, |i, j| self.normals[i][j]);
        let k: Vec<f64> = self
            .normals
            .iter()
            .zip(&self.offsets)
            .map(|(n, &o)| {
                let abs = add_up(o, dot(*n, c) + dot_err(*n, c)).next_up();
                let scale = o.abs()
                    + n[0].abs() * (c[0].abs() + cb[0].abs() + hb[0])
                    + n[1].abs() * (c[1].abs() + cb[1].abs() + hb[1]);
                abs + 32.0 * EPS * scale
            })
            .collect();
        let bbox = IntervalHull {
            lo: lo.to_vec(),
            hi: hi.to_vec(),
        };
        Ok(Ccg::from_halfspaces(h.as_ref(), &k, Some(&bbox))?)
    }
}

// ---------------------------------------------------------------------------
// Enclosing polygons
// ---------------------------------------------------------------------------

/// How the sides of an enclosing polygon are chosen among the certified lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Selection {
    /// The minimum-area subset of the candidate lines (cyclic dynamic programme). Default.
    Optimal,
    /// Greedy edge removal: repeatedly drop the line whose removal adds the
    /// smallest triangle (greedy edge removal).
    Greedy,
    /// A fixed template of `sides` uniformly spaced directions (no adaptation;
    /// for comparison only, it is far too loose for thin sets).
    Uniform,
}

/// Tuning of [`enclosing_polygon_with`]. Construct with `PolygonOptions::default()`
/// and change fields.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct PolygonOptions {
    /// Uniformly spaced initial directions `K₀` (rounded up to an even number,
    /// at least 8 and at least `sides + 2`). Default 12.
    pub initial_directions: usize,
    /// Total directions after adaptive refinement `K_max` (before polishing; at
    /// least `K₀ + sides`). Default 32.
    pub max_directions: usize,
    /// Refinement stops early once `area(Q) − area(inner) ≤ refine_tolerance · area(Q)`,
    /// `Q` being the outer polygon of all certified lines and `inner` the polygon
    /// of their support points. Default `0.01`.
    pub refine_tolerance: f64,
    /// Rounds of polishing: each samples 2 new directions per chosen side,
    /// halfway to its neighbouring candidates, and selects again. Default 0:
    /// one round costs `2m` more queries (+40 % for a hexagon) and gains 0.1–0.3 %
    /// of area on the range–bearing slivers, nothing on observer-like sets.
    pub polish_rounds: usize,
    /// How the sides are chosen. Default [`Selection::Optimal`].
    pub selection: Selection,
}

impl Default for PolygonOptions {
    fn default() -> Self {
        PolygonOptions {
            initial_directions: 12,
            max_directions: 32,
            refine_tolerance: 0.01,
            polish_rounds: 0,
            selection: Selection::Optimal,
        }
    }
}

/// One certified support line `nᵀx ≤ h` (absolute coordinates, padded).
#[derive(Debug, Clone)]
struct Line {
    /// Angle of the normal in `[0, 2π)`, exactly the angle passed to the sampler.
    angle: f64,
    n: P2,
    /// Certified `h ≥ h_Z(n)` plus the degeneracy pad.
    h: f64,
    /// Support point (approximately in the set), absolute.
    point: P2,
}

/// The candidate lines of one set, sorted by angle, with a local origin for
/// well-conditioned geometry.
struct Candidates<'s, 'a> {
    sampler: &'s mut PlanarSampler<'a>,
    lines: Vec<Line>,
    origin: P2,
    pad: f64,
}

impl Candidates<'_, '_> {
    fn sample(&mut self, angle: f64) -> Result<()> {
        let angle = angle.rem_euclid(TAU);
        let s = self.sampler.sample(angle)?;
        self.lines.push(Line {
            angle: s.angle,
            n: dir(s.angle),
            h: if self.pad > 0.0 {
                add_up(s.upper, self.pad)
            } else {
                s.upper
            },
            point: s.point,
        });
        Ok(())
    }

    fn sort(&mut self) {
        self.lines.sort_by(|a, b| a.angle.total_cmp(&b.angle));
        self.lines.dedup_by(|a, b| a.angle == b.angle);
    }

    /// Offset of line `i` relative to the local origin (approximate: geometry only).
    fn hs(&self, i: usize) -> f64 {
        self.lines[i].h - dot(self.lines[i].n, self.origin)
    }

    fn vertex(&self, i: usize, j: usize) -> P2 {
        meet(self.lines[i].n, self.hs(i), self.lines[j].n, self.hs(j))
    }

    /// Indices of the non-redundant lines, in angular order. Lines that touch
    /// `Q` only at a vertex (within `10⁻⁹` of the set's size) are kept: they
    /// are the candidates for cutting corners.
    fn prune(&self) -> Vec<usize> {
        let mut alive: Vec<usize> = (0..self.lines.len()).collect();
        let size = (0..self.lines.len())
            .map(|i| self.hs(i).abs())
            .fold(0.0, f64::max);
        let tau = 1e-9 * size;
        let mut changed = true;
        while changed && alive.len() > 3 {
            changed = false;
            let mut idx = 0;
            while idx < alive.len() && alive.len() > 3 {
                let len = alive.len();
                let p = alive[(idx + len - 1) % len];
                let i = alive[idx];
                let q = alive[(idx + 1) % len];
                if turns_less_than_pi(self.lines[p].n, self.lines[q].n) {
                    let v = self.vertex(p, q);
                    if dot(self.lines[i].n, v) - self.hs(i) < -tau {
                        alive.remove(idx);
                        changed = true;
                        continue;
                    }
                }
                idx += 1;
            }
        }
        alive
    }

    /// Area of the gap triangle between consecutive lines `i` and `j`.
    fn gap_area(&self, i: usize, j: usize) -> f64 {
        let (a, b) = (&self.lines[i], &self.lines[j]);
        if !turns_less_than_pi(a.n, b.n) {
            return f64::INFINITY;
        }
        let v = self.vertex(i, j);
        let p = [a.point[0] - self.origin[0], a.point[1] - self.origin[1]];
        let q = [b.point[0] - self.origin[0], b.point[1] - self.origin[1]];
        0.5 * cross([q[0] - p[0], q[1] - p[1]], [v[0] - p[0], v[1] - p[1]]).abs()
    }

    /// The direction to sample between consecutive lines `i` and `j`: the
    /// outward normal of the chord between their support points (the
    /// "sandwich" rule, which finds the normal of a flat edge in one step), or
    /// the bisector when that normal does not lie strictly between them.
    fn split_angle(&self, i: usize, j: usize) -> Option<f64> {
        let a = self.lines[i].angle;
        let mut b = self.lines[j].angle;
        if b <= a {
            b += TAU;
        }
        if b - a <= 1e-9 {
            return None;
        }
        let (p, q) = (self.lines[i].point, self.lines[j].point);
        let e = [q[0] - p[0], q[1] - p[1]];
        let margin = 0.02 * (b - a);
        if e[0] != 0.0 || e[1] != 0.0 {
            let mut t = (-e[0]).atan2(e[1]);
            while t < a {
                t += TAU;
            }
            if t > a + margin && t < b - margin {
                return Some(t);
            }
        }
        Some(0.5 * (a + b))
    }

    /// Area of the outer polygon `Q` of all candidates and of the inner polygon
    /// of their support points (a lower bound of the set's area up to the
    /// solver's tolerance).
    fn areas(&self) -> (f64, f64) {
        let alive = self.prune();
        let m = alive.len();
        let outer: Vec<P2> = (0..m)
            .map(|t| self.vertex(alive[t], alive[(t + 1) % m]))
            .collect();
        let inner: Vec<P2> = self
            .lines
            .iter()
            .map(|l| [l.point[0] - self.origin[0], l.point[1] - self.origin[1]])
            .collect();
        (polygon_area(&outer), polygon_area(&inner))
    }

    /// Bisects the angular gaps with the largest gap triangles until `max`
    /// lines, or until `area(Q) − area(inner) ≤ tol · area(Q)`.
    fn refine(&mut self, max: usize, tol: f64) -> Result<()> {
        while self.lines.len() < max {
            let (outer, inner) = self.areas();
            if outer - inner <= tol * outer {
                break;
            }
            let n = self.lines.len();
            let mut gaps: Vec<(f64, usize)> =
                (0..n).map(|k| (self.gap_area(k, (k + 1) % n), k)).collect();
            gaps.sort_by(|a, b| b.0.total_cmp(&a.0));
            let total: f64 = gaps.iter().map(|g| g.0).filter(|g| g.is_finite()).sum();
            let budget = (max - n).min(n.div_ceil(4)).max(1);
            let mut angles = Vec::with_capacity(budget);
            for &(g, k) in gaps.iter().take(budget) {
                if g.is_nan() || g <= 0.0 || (g <= 1e-6 * total / n as f64 && !angles.is_empty()) {
                    break;
                }
                if let Some(angle) = self.split_angle(k, (k + 1) % n) {
                    angles.push(angle);
                }
            }
            if angles.is_empty() {
                break;
            }
            for a in angles {
                self.sample(a)?;
            }
            self.sort();
        }
        Ok(())
    }

    /// Samples halfway between each chosen line and its neighbouring candidates.
    fn polish(&mut self, chosen: &[usize]) -> Result<()> {
        let n = self.lines.len();
        let mut angles = Vec::with_capacity(2 * chosen.len());
        for &i in chosen {
            let a = self.lines[i].angle;
            let mut prev = self.lines[(i + n - 1) % n].angle;
            if prev >= a {
                prev -= TAU;
            }
            let mut next = self.lines[(i + 1) % n].angle;
            if next <= a {
                next += TAU;
            }
            if a - prev > 1e-9 {
                angles.push(0.5 * (prev + a));
            }
            if next - a > 1e-9 {
                angles.push(0.5 * (a + next));
            }
        }
        for a in angles {
            self.sample(a)?;
        }
        self.sort();
        Ok(())
    }

    /// Pocket areas, flat: `pocket[a·(M+1) + s]` between alive lines `alive[a]`
    /// and `alive[(a + s) % M]` (`∞` when they are `π` or more apart), and the
    /// reach of each line (the largest finite `s`).
    fn pockets(&self, alive: &[usize]) -> (Vec<f64>, Vec<usize>) {
        let m = alive.len();
        let w: Vec<P2> = (0..m)
            .map(|t| self.vertex(alive[t], alive[(t + 1) % m]))
            .collect();
        // prefix[t] = Σ_{u<t} cross(w_u, w_{u+1}), unrolled twice.
        let mut prefix = vec![0.0; 2 * m + 1];
        for t in 0..2 * m {
            prefix[t + 1] = prefix[t] + cross(w[t % m], w[(t + 1) % m]);
        }
        let angle = |u: usize| self.lines[alive[u % m]].angle + TAU * (u / m) as f64;
        let mut pocket = vec![f64::INFINITY; m * (m + 1)];
        let mut reach = vec![1; m];
        for a in 0..m {
            let row = &mut pocket[a * (m + 1)..(a + 1) * (m + 1)];
            row[1] = 0.0;
            for s in 2..=m {
                let b = a + s;
                if angle(b) - angle(a) >= PI
                    || !turns_less_than_pi(self.lines[alive[a]].n, self.lines[alive[b % m]].n)
                {
                    break;
                }
                let v = self.vertex(alive[a], alive[b % m]);
                let chain = prefix[b - 1] - prefix[a];
                // The pocket is traversed clockwise (it lies outside Q).
                let area2 = chain + cross(w[(b - 1) % m], v) + cross(v, w[a]);
                row[s] = (-0.5 * area2).max(0.0);
                reach[a] = s;
            }
        }
        (pocket, reach)
    }

    /// Minimum-area choice of `k` of the alive lines (positions into `alive`),
    /// by a dynamic programme over the cyclic order for every start line in
    /// one half-open arc of length `π` (every bounded choice has a line there).
    fn select_optimal(&self, alive: &[usize], k: usize) -> Option<Vec<usize>> {
        let m = alive.len();
        if k >= m {
            return Some((0..m).collect());
        }
        let (pocket, reach) = self.pockets(alive);
        let width = m + 1;
        let angle = |u: usize| self.lines[alive[u % m]].angle + TAU * (u / m) as f64;
        // The arc [θ_a, θ_a + π) holding the fewest lines.
        let (mut arc_start, mut arc_len) = (0, usize::MAX);
        let mut end = 0;
        for a in 0..m {
            end = end.max(a);
            while end < a + m && angle(end) - angle(a) < PI {
                end += 1;
            }
            if end - a < arc_len {
                (arc_start, arc_len) = (a, end - a);
            }
        }
        let mut best: Option<(f64, Vec<usize>)> = None;
        let mut dp = vec![f64::INFINITY; (k + 1) * width];
        let mut parent = vec![usize::MAX; (k + 1) * width];
        for s in (arc_start..arc_start + arc_len).map(|u| u % m) {
            dp.fill(f64::INFINITY);
            dp[width] = 0.0; // One line chosen: the start, at position 0.
            for j in 2..=k {
                let (done, todo) = dp.split_at_mut(j * width);
                let prev_row = &done[(j - 1) * width..];
                let row = &mut todo[..width];
                let par = &mut parent[j * width..(j + 1) * width];
                for u0 in (j - 2)..m {
                    let prev = prev_row[u0];
                    if prev == f64::INFINITY {
                        continue;
                    }
                    let a = (s + u0) % m;
                    let prow = &pocket[a * width..(a + 1) * width];
                    let last = (u0 + reach[a]).min(m - 1);
                    for u in (u0 + 1)..=last {
                        let v = prev + prow[u - u0];
                        if v < row[u] {
                            row[u] = v;
                            par[u] = u0;
                        }
                    }
                }
            }
            for u in (k - 1)..m {
                let a = (s + u) % m;
                if m - u > reach[a] {
                    continue;
                }
                let v = dp[k * width + u] + pocket[a * width + (m - u)];
                if v < best.as_ref().map_or(f64::INFINITY, |b| b.0) {
                    let mut chosen = Vec::with_capacity(k);
                    let mut cur = u;
                    chosen.push((s + cur) % m);
                    for j in (2..=k).rev() {
                        cur = parent[j * width + cur];
                        chosen.push((s + cur) % m);
                    }
                    chosen.sort_unstable();
                    best = Some((v, chosen));
                }
            }
        }
        best.map(|b| b.1)
    }

    /// Greedy edge removal down to `k` lines (positions into `alive`); may stop
    /// early at 4 lines when no removal keeps the polygon bounded.
    fn select_greedy(&self, alive: &[usize], k: usize) -> Vec<usize> {
        let mut cur: Vec<usize> = (0..alive.len()).collect();
        while cur.len() > k {
            let len = cur.len();
            let mut best = (f64::INFINITY, usize::MAX);
            for idx in 0..len {
                let p = alive[cur[(idx + len - 1) % len]];
                let i = alive[cur[idx]];
                let q = alive[cur[(idx + 1) % len]];
                if !turns_less_than_pi(self.lines[p].n, self.lines[q].n) {
                    continue;
                }
                let (a, b, v) = (self.vertex(p, i), self.vertex(i, q), self.vertex(p, q));
                let cost =
                    0.5 * cross([b[0] - a[0], b[1] - a[1]], [v[0] - a[0], v[1] - a[1]]).abs();
                if cost < best.0 {
                    best = (cost, idx);
                }
            }
            if best.1 == usize::MAX {
                break;
            }
            cur.remove(best.1);
        }
        cur
    }
}

/// Pads the offsets of a degenerate set (a point or a segment) so that every
/// width is at least `1e-10·(1 + max|h|)`; returns the pad (0 for fat sets).
///
/// # Errors
/// [`CcgError::EmptySet`] if two opposite certified lines cross
/// (`h(d) + h(−d) < 0`, which no non-empty set allows).
fn degeneracy_pad(lines: &[Line]) -> Result<f64> {
    let k = lines.len();
    let scale = 1.0 + lines.iter().map(|l| l.h.abs()).fold(0.0, f64::max);
    let mut w_min = f64::INFINITY;
    for i in 0..k / 2 {
        let w = lines[i].h + lines[i + k / 2].h;
        if add_up(w, 4.0 * EPS * scale) < 0.0 {
            return Err(CcgError::EmptySet {
                op: "enclosing_polygon",
            }
            .into());
        }
        w_min = w_min.min(w);
    }
    let target = 1e-10 * scale;
    Ok(if w_min < target {
        0.5 * (target - w_min.max(0.0)) + 0.5 * target
    } else {
        0.0
    })
}

/// Outer enclosing polygon of a planar set with exactly `sides ≥ 3` sides,
/// adapted to the set; see the [module documentation](self) for the algorithm.
/// Uses [`PolygonOptions::default`] (typically 18–30 certified support
/// queries on one reused solver).
///
/// # Paper
/// The polygon of `ord_red` [RS, Sec. 2.5.2] ("an enclosing polygon with
/// `2n_max − 2` sides") and the transmitted set `X^send`; the reduction of
/// Silvestre (2023) (`[Silvestre23]` in `docs/references.md`) is not published
/// in detail; this construction is ours.
///
/// # Soundness
/// Outer bound, whatever the solver's accuracy: every side lies on a certified
/// support line (see the [module documentation](self)). A degenerate set (a
/// point or a segment) is padded by a width of `1e-10·(1 + max|h|)` so that the
/// polygon is bounded and non-empty.
///
/// # Errors
/// [`ReduceError::InvalidArgument`] if `sides < 3` or `sides >` [`MAX_SIDES`];
/// [`ReduceError::Core`] if the set is not planar, unbounded, or certified empty.
///
/// # Examples
/// ```
/// use ccg_core::Ccg;
/// use ccg_reduce::planar::enclosing_polygon;
/// let sq = Ccg::interval(&[0.0, 0.0], &[2.0, 1.0]).unwrap();
/// let p = enclosing_polygon(&sq, 4).unwrap();
/// assert!(p.area() >= 2.0 && p.area() < 2.0 + 1e-6);
/// assert!(p.contains([0.0, 0.0]) && p.contains([2.0, 1.0]));
/// ```
pub fn enclosing_polygon(set: &Ccg, sides: usize) -> Result<Polygon> {
    enclosing_polygon_with(set, sides, &PolygonOptions::default())
}

/// [`enclosing_polygon`] with explicit [`PolygonOptions`].
///
/// # Soundness
/// As [`enclosing_polygon`], for every choice of options.
///
/// # Errors
/// As [`enclosing_polygon`].
///
/// # Examples
/// ```
/// use ccg_core::Ccg;
/// use ccg_reduce::planar::{PolygonOptions, Selection, enclosing_polygon_with};
/// let disc = Ccg::ball_l2(&[0.0, 0.0], 1.0).unwrap();
/// let mut opts = PolygonOptions::default();
/// opts.selection = Selection::Greedy;
/// let p = enclosing_polygon_with(&disc, 8, &opts).unwrap();
/// // The regular octagon around the unit disc has area 8 tan(π/8) ≈ 3.314;
/// // greedy removal comes close.
/// assert!(p.area() >= std::f64::consts::PI && p.area() < 3.4);
/// ```
pub fn enclosing_polygon_with(set: &Ccg, sides: usize, opts: &PolygonOptions) -> Result<Polygon> {
    Ok(enclosing_polygon_report(set, sides, opts)?.0)
}

/// What [`enclosing_polygon_report`] measured on the way.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct PolygonReport {
    /// Certified support queries made (conic solves, unless the set has a closed form).
    pub directions: usize,
    /// Area of the outer polygon `Q` of all certified lines: an upper bound of
    /// the set's area (up to the rounding of the shoelace formula).
    pub outer_area: f64,
    /// Area of the polygon of the support points: a lower bound of the set's
    /// area up to the solver's feasibility tolerance.
    pub inner_area: f64,
}

/// [`enclosing_polygon_with`], also returning a [`PolygonReport`] (number of
/// support queries, and area bounds of the set obtained for free).
///
/// # Soundness
/// As [`enclosing_polygon`].
///
/// # Errors
/// As [`enclosing_polygon`].
///
/// # Examples
/// ```
/// use ccg_core::Ccg;
/// use ccg_reduce::planar::{PolygonOptions, enclosing_polygon_report};
/// let disc = Ccg::ball_l2(&[0.0, 0.0], 1.0).unwrap();
/// let (p, report) = enclosing_polygon_report(&disc, 6, &PolygonOptions::default()).unwrap();
/// let pi = std::f64::consts::PI;
/// assert!(report.inner_area <= pi && pi <= report.outer_area);
/// assert!(report.outer_area <= p.area());
/// ```
pub fn enclosing_polygon_report(
    set: &Ccg,
    sides: usize,
    opts: &PolygonOptions,
) -> Result<(Polygon, PolygonReport)> {
    if !(3..=MAX_SIDES).contains(&sides) {
        return Err(ReduceError::InvalidArgument {
            op: "enclosing_polygon",
            reason: format!("sides must be in 3..={MAX_SIDES}, got {sides}"),
        });
    }
    let mut sampler = PlanarSampler::new(set)?;
    if opts.selection == Selection::Uniform {
        let samples = sampler.uniform(sides, 0.0)?;
        let lines: Vec<Line> = samples
            .into_iter()
            .map(|s| Line {
                angle: s.angle,
                n: dir(s.angle),
                h: s.upper,
                point: s.point,
            })
            .collect();
        let pad = if sides.is_multiple_of(2) {
            degeneracy_pad(&lines)?
        } else {
            0.0
        };
        let lines: Vec<Line> = lines
            .into_iter()
            .map(|mut l| {
                l.h = if pad > 0.0 { add_up(l.h, pad) } else { l.h };
                l
            })
            .collect();
        let inner: Vec<P2> = lines.iter().map(|l| l.point).collect();
        let poly = polygon_from_lines(&lines, None)?;
        let report = PolygonReport {
            directions: sides,
            outer_area: poly.area(),
            inner_area: polygon_area(&inner),
        };
        return Ok((poly, report));
    }
    let k0 = {
        let k = opts.initial_directions.max(8).max(sides + 2);
        k + k % 2
    };
    let mut cands = Candidates {
        sampler: &mut sampler,
        lines: Vec::with_capacity(opts.max_directions.max(k0) + 4 * sides),
        origin: [0.0, 0.0],
        pad: 0.0,
    };
    for i in 0..k0 {
        cands.sample(TAU * i as f64 / k0 as f64)?;
    }
    let pad = degeneracy_pad(&cands.lines)?;
    if pad > 0.0 {
        for l in &mut cands.lines {
            l.h = add_up(l.h, pad);
        }
        cands.pad = pad;
    }
    let npts = cands.lines.len() as f64;
    let (sx, sy) = cands
        .lines
        .iter()
        .fold((0.0, 0.0), |(x, y), l| (x + l.point[0], y + l.point[1]));
    cands.origin = [sx / npts, sy / npts];
    cands.refine(opts.max_directions.max(k0 + sides), opts.refine_tolerance)?;
    let mut chosen = choose(&cands, sides, opts.selection);
    for _ in 0..opts.polish_rounds {
        let picked = chosen.clone();
        cands.polish(&picked)?;
        chosen = choose(&cands, sides, opts.selection);
    }
    let (outer_area, inner_area) = cands.areas();
    let mut report = PolygonReport {
        directions: cands.lines.len(),
        outer_area,
        inner_area,
    };
    if chosen.len() > sides {
        // Greedy stuck at a parallelogram with 3 sides requested.
        let four: Vec<Line> = chosen.iter().map(|&i| cands.lines[i].clone()).collect();
        report.directions += four.len();
        return Ok((triangle_around(&mut cands, &four)?, report));
    }
    let mut lines: Vec<Line> = chosen.iter().map(|&i| cands.lines[i].clone()).collect();
    if lines.len() < sides {
        fill(&cands.lines, &chosen, sides, &mut lines);
    }
    Ok((polygon_from_lines(&lines, Some(cands.origin))?, report))
}

/// Runs the selection on the pruned candidates; returns line indices, sorted.
fn choose(cands: &Candidates<'_, '_>, sides: usize, selection: Selection) -> Vec<usize> {
    let alive = cands.prune();
    let pos = match selection {
        Selection::Optimal => cands
            .select_optimal(&alive, sides)
            .unwrap_or_else(|| cands.select_greedy(&alive, sides)),
        _ => cands.select_greedy(&alive, sides),
    };
    let mut idx: Vec<usize> = pos.into_iter().map(|p| alive[p]).collect();
    idx.sort_unstable();

    idx
}

/// Adds redundant certified lines until there are `sides` (the set has fewer
/// non-redundant lines, e.g. a triangle asked for a hexagon): each new line is
/// the candidate farthest in angle from the lines already kept.
fn fill(all: &[Line], chosen: &[usize], sides: usize, lines: &mut Vec<Line>) {
    let mut used: Vec<bool> = vec![false; all.len()];
    for &i in chosen {
        used[i] = true;
    }
    while lines.len() < sides {
        let mut best = (-1.0, usize::MAX);
        for (i, l) in all.iter().enumerate() {
            if used[i] {
                continue;
            }
            let d = lines
                .iter()
                .map(|m| {
                    let g = (l.angle - m.angle).rem_euclid(TAU);
                    g.min(TAU - g)
                })
                .fold(f64::INFINITY, f64::min);
            if d > best.0 {
                best = (d, i);
            }
        }
        if best.1 == usize::MAX {
            break;
        }
        used[best.1] = true;
        lines.push(all[best.1].clone());
    }
}

/// A triangle around a set whose candidate polygon was reduced to a
/// parallelogram (no edge can be dropped): keep two adjacent sides and add the
/// certified line opposite to their corner; the smallest of the four.
fn triangle_around(cands: &mut Candidates<'_, '_>, four: &[Line]) -> Result<Polygon> {
    let mut best: Option<(f64, Polygon)> = None;
    let m = four.len();
    for i in 0..m {
        let (a, b) = (&four[i], &four[(i + 1) % m]);
        let bis = [a.n[0] + b.n[0], a.n[1] + b.n[1]];
        let angle = (-bis[1]).atan2(-bis[0]);
        let before = cands.lines.len();
        cands.sample(angle)?;
        let third = cands.lines[before].clone();
        cands.lines.truncate(before);
        let p = polygon_from_lines(&[a.clone(), b.clone(), third], Some(cands.origin))?;
        let area = p.area();
        if best.as_ref().is_none_or(|(ba, _)| area < *ba) {
            best = Some((area, p));
        }
    }
    best.map(|b| b.1)
        .ok_or_else(|| ReduceError::InvalidArgument {
            op: "enclosing_polygon",
            reason: "no enclosing triangle found".into(),
        })
}

/// The polygon of certified absolute lines, centred at its area centroid, with
/// offsets rounded up.
fn polygon_from_lines(lines: &[Line], origin: Option<P2>) -> Result<Polygon> {
    let rel = |c: P2| -> Result<Polygon> {
        let normals = lines.iter().map(|l| l.n).collect();
        let offsets = lines
            .iter()
            .map(|l| {
                let nc = dot(l.n, c);
                add_up(sub_up(l.h, nc), dot_err(l.n, c)).next_up()
            })
            .collect();
        Polygon::build(c, normals, offsets, Normals::Strict).map_err(|reason| {
            if reason == EMPTY_POLYGON {
                // Certified support lines with an empty intersection: no
                // non-empty set lies below all of them.
                ReduceError::Core(CcgError::EmptySet {
                    op: "enclosing_polygon",
                })
            } else {
                ReduceError::InvalidArgument {
                    op: "enclosing_polygon",
                    reason,
                }
            }
        })
    };
    let origin = origin.unwrap_or_else(|| {
        let k = lines.len() as f64;
        let (x, y) = lines
            .iter()
            .fold((0.0, 0.0), |(x, y), l| (x + l.point[0], y + l.point[1]));
        [x / k, y / k]
    });
    let provisional = rel(origin)?;
    rel(provisional.centroid())
}

/// `ord_red` in the plane [RS, Alg. 1]: an enclosing polygon with
/// `2·n_max − 2` sides ([`enclosing_polygon`]) as a constrained zonotope
/// ([`Polygon::to_ccg`]) with `2n_max` generators, i.e. of order `n_max`.
///
/// The reduction is always performed (Alg. 1 calls it when
/// `order(X) ≥ 2n_max`); the result is a constrained zonotope even when the
/// input has ℓ2 blocks.
///
/// # Paper
/// [RS, Sec. 2.5.2]: "outputs a CCG with an order lower or equal to `2n_max`
/// that overbounds the original set. It amounts to find an enclosing polygon
/// with `2n_max − 2` sides". The result meets the stricter bound `n_max`.
///
/// # Soundness
/// Outer bound of `set` (see [`enclosing_polygon`] and [`Polygon::to_ccg`]).
///
/// # Errors
/// [`ReduceError::InvalidArgument`] if `n_max < 3` (a polygon needs at least 4 =
/// 2·3 − 2 sides for this construction; `n_max = 2` would ask for a 2-gon);
/// otherwise as [`enclosing_polygon`].
///
/// # Examples
/// ```
/// use ccg_core::Ccg;
/// use ccg_reduce::planar::reduce_planar;
/// let disc = Ccg::ball_l2(&[0.0, 0.0], 1.0).unwrap();
/// let square = Ccg::interval(&[-0.8, -0.8], &[0.8, 0.8]).unwrap();
/// let cap = disc.intersect(&square).unwrap();
/// let reduced = reduce_planar(&cap, 4).unwrap();
/// assert_eq!((reduced.n_generators(), reduced.n_constraints()), (8, 6));
/// assert_eq!(reduced.order(), 4);
/// ```
pub fn reduce_planar(set: &Ccg, n_max: usize) -> Result<Ccg> {
    reduce_planar_with(set, n_max, &PolygonOptions::default())
}

/// [`reduce_planar`] with explicit [`PolygonOptions`].
///
/// # Soundness
/// Outer bound, as [`reduce_planar`].
///
/// # Errors
/// As [`reduce_planar`].
pub fn reduce_planar_with(set: &Ccg, n_max: usize, opts: &PolygonOptions) -> Result<Ccg> {
    if n_max < 3 {
        return Err(ReduceError::InvalidArgument {
            op: "reduce_planar",
            reason: format!("n_max must be at least 3, got {n_max}"),
        });
    }
    let sides = 2 * n_max - 2;
    enclosing_polygon_with(set, sides, opts)?.to_ccg()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Polygon {
        Polygon::new(
            [0.5, 0.5],
            vec![[0.0, -1.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]],
            vec![0.5, 0.5, 0.5, 0.5],
        )
        .unwrap()
    }

    #[test]
    fn square_geometry() {
        let sq = square();
        assert!((sq.area() - 1.0).abs() < 1e-14);
        let c = sq.centroid();
        assert!((c[0] - 0.5).abs() < 1e-14 && (c[1] - 0.5).abs() < 1e-14);
        let h = sq.support([1.0, 2.0]);
        assert!((3.0..3.0 + 1e-12).contains(&h));
        assert_eq!(sq.vertices().len(), 4);
    }

    #[test]
    fn rejects_unbounded_and_empty() {
        let strip = Polygon::new(
            [0.0, 0.0],
            vec![[1.0, 0.0], [-1.0, 0.0], [1.0, 0.0]],
            vec![1.0, 1.0, 2.0],
        );
        assert!(strip.is_err());
        let empty = Polygon::new(
            [0.0, 0.0],
            vec![[1.0, 0.0], [0.0, 1.0], [-1.0, -1.0]],
            vec![-1.0, -1.0, -1.0],
        );
        assert!(empty.is_err());
        let same = Polygon::new(
            [0.0, 0.0],
            vec![[1.0, 0.0], [1.0, 0.0], [1.0, 0.0]],
            vec![1.0, 1.0, 1.0],
        );
        assert!(same.is_err());
    }

    #[test]
    fn rescales_non_unit_normals() {
        let tri = Polygon::new(
            [0.0, 0.0],
            vec![[2.0, 0.0], [0.0, 3.0], [-1.0, -1.0]],
            vec![2.0, 3.0, 1.0],
        )
        .unwrap();
        assert!(
            tri.offsets()
                .iter()
                .any(|&o| (o - 1.0 / 2f64.sqrt()).abs() < 1e-15)
        );
        // x ≤ 1, y ≤ 1, x + y ≥ −√2·(1/√2): vertices (1, 1), (1, −2), (−2, 1).
        assert!((tri.area() - 4.5).abs() < 1e-12);
    }

    #[test]
    fn redundant_sides_are_allowed() {
        let p = Polygon::new(
            [0.0, 0.0],
            vec![[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0], [0.6, 0.8]],
            vec![1.0, 1.0, 1.0, 1.0, 10.0],
        )
        .unwrap();
        assert!((p.area() - 4.0).abs() < 1e-12);
        assert_eq!(p.vertices().len(), 4);
    }
}

#[cfg(test)]
mod dp_tests {
    use super::*;

    /// Minimum area over all `k`-subsets of the alive lines, by enumeration.
    fn brute(c: &Candidates<'_, '_>, alive: &[usize], k: usize) -> f64 {
        let m = alive.len();
        let mut best = f64::INFINITY;
        let mut idx: Vec<usize> = (0..k).collect();
        loop {
            let lines: Vec<Line> = idx.iter().map(|&p| c.lines[alive[p]].clone()).collect();
            if let Ok(p) = polygon_from_lines(&lines, Some(c.origin)) {
                best = best.min(p.area());
            }
            let Some(i) = (0..k).rev().find(|&i| idx[i] < m - k + i) else {
                return best;
            };
            idx[i] += 1;
            for j in i + 1..k {
                idx[j] = idx[j - 1] + 1;
            }
        }
    }

    fn check(set: &Ccg, directions: usize, offset: f64) {
        let mut sampler = PlanarSampler::new(set).unwrap();
        let mut c = Candidates {
            sampler: &mut sampler,
            lines: vec![],
            origin: [0.0, 0.0],
            pad: 0.0,
        };
        for i in 0..directions {
            c.sample(offset + TAU * i as f64 / directions as f64)
                .unwrap();
        }
        c.sort();
        c.origin = c.lines[0].point;
        let alive = c.prune();
        for k in [3, 4, 5] {
            let dp = c.select_optimal(&alive, k).unwrap();
            let greedy = c.select_greedy(&alive, k);
            let area = |pos: &[usize]| {
                let lines: Vec<Line> = pos.iter().map(|&p| c.lines[alive[p]].clone()).collect();
                polygon_from_lines(&lines, Some(c.origin)).map_or(f64::INFINITY, |p| p.area())
            };
            let (a, b) = (area(&dp), brute(&c, &alive, k));
            assert!(a <= b * (1.0 + 1e-9), "k={k}: DP {a} > brute force {b}");
            if greedy.len() == k {
                let g = area(&greedy);
                assert!(a <= g * (1.0 + 1e-9), "k={k}: DP {a} > greedy {g}");
            }
        }
    }

    #[test]
    fn dp_matches_brute_force() {
        let boxed = Ccg::interval(&[0.0, 0.0], &[2.0, 1.0]).unwrap();
        check(&boxed, 16, 0.0);
        let ellipse = Ccg::ellipsoid(
            Mat::from_fn(2, 2, |i, j| [[3.0, 1.0], [0.5, 0.4]][i][j]).as_ref(),
            &[1.0, -2.0],
        )
        .unwrap();
        check(&ellipse, 14, 0.1);
        let g = Mat::from_fn(2, 5, |i, j| ((3 * i + 7 * j) as f64).sin());
        check(&Ccg::zonotope(g.as_ref(), &[4.0, 4.0]).unwrap(), 15, 0.05);
    }
}
