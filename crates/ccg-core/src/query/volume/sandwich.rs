//! The n-D sandwich: certified points inside, certified half-spaces outside,
//! refined along the facet normals of the inner hull.
//!
//! Each support query in direction `d` gives a certified half-space
//! `dᵀx ≤ h̄(d)` of the outer polytope and, from the solver's support point
//! pulled a little towards a certified interior point `o` (by `θ = 10⁻⁵`,
//! then `10⁻⁴`, `10⁻³`), a point certified inside by
//! [`Ccg::contains_point`]. The next directions are the outward normals of
//! the inner hull's facets, largest cone first: a query either finds a point
//! beyond the facet or proves it a face of the set (the support value meets
//! the facet's plane within `10⁻⁷` of the set's size), so on polytopes the
//! refinement ends with every facet confirmed; on curved sets both bounds
//! converge as the number of directions grows. This is the n-D form of the
//! rule [`Ccg::area_bounds`] uses in the plane.

use std::collections::HashSet;

use crate::ccg::Ccg;
use crate::error::{CcgError, Result};
use crate::query::emptiness::Containment;
use crate::query::support::SupportSolver;

use super::cover::{Cover, box_volume, cover};
use super::hull::{Hull, facet_plane, quickhull};

/// Largest pull-in factor tried for a support point.
const MAX_PULL: f64 = 1e-3;
/// Relative tolerance (of the set's size) for a facet to count as confirmed.
const CONFIRM: f64 = 1e-7;
/// Relative tolerance of the inner hull.
const HULL_TOL: f64 = 1e-12;

/// What a sandwich run found.
#[derive(Debug, Clone)]
pub(crate) struct Sandwich {
    /// Certified half-spaces `dᵀx ≤ h` containing the set (the box faces first).
    pub halfspaces: Vec<(Vec<f64>, f64)>,
    /// Points certified inside the set.
    pub points: Vec<Vec<f64>>,
    /// Each point before the pull: the solver's support point (on the
    /// boundary up to its tolerance). Facet normals are taken from these, so
    /// that on polytopes they are the faces' normals up to `10⁻⁹`, not
    /// tilted by the pull.
    pub raw: Vec<Vec<f64>>,
    /// A point certified inside, if one was found, and its scale margin.
    pub apex: Option<Vec<f64>>,
    pub apex_margin: f64,
    /// The certified interval hull.
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    /// Support queries made.
    pub queries: usize,
    /// Indices into `halfspaces` of the facet normals confirmed as faces of
    /// the set (their support value met the inner facet's plane).
    pub confirmed: Vec<usize>,
    /// Every facet of the last inner hull was confirmed by a support query.
    pub converged: bool,
    /// Last certified bounds (inner, outer).
    pub inner_volume: f64,
    pub outer_volume: f64,
    /// The hull, apex and cover behind the last bounds, when certified.
    pub cover: Option<(Hull, Vec<f64>, Cover)>,
}

/// Budget and stopping rule of a run.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Budget {
    pub max_directions: usize,
    /// Stop when `(outer − inner) ≤ rel_gap · outer`; `None`: do not compute
    /// the bounds on the way (only at the end if `final_bounds`).
    pub rel_gap: Option<f64>,
    pub final_bounds: bool,
    pub max_facets: usize,
}

/// A deterministic direction generator (SplitMix64, uniform in the cube,
/// normalised).
struct Directions(u64);

impl Directions {
    fn next(&mut self, n: usize) -> Vec<f64> {
        loop {
            let v: Vec<f64> = (0..n)
                .map(|_| {
                    self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
                    let mut z = self.0;
                    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
                    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
                    z ^= z >> 31;
                    2.0 * ((z >> 11) as f64 / (1u64 << 53) as f64) - 1.0
                })
                .collect();
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm > 1e-3 {
                return v.iter().map(|x| x / norm).collect();
            }
        }
    }
}

impl Sandwich {
    /// Runs the refinement on `set`.
    ///
    /// # Errors
    /// [`CcgError::Unbounded`] for a set unbounded in some direction;
    /// [`CcgError::EmptySet`] when a query proves it empty; solver setup
    /// errors.
    pub(crate) fn run(set: &Ccg, budget: Budget) -> Result<Sandwich> {
        let n = set.dim();
        let mut solver = SupportSolver::new(set)?;
        let mut s = Sandwich {
            halfspaces: Vec::new(),
            points: Vec::new(),
            raw: Vec::new(),
            apex: None,
            apex_margin: 0.0,
            lo: vec![0.0; n],
            hi: vec![0.0; n],
            queries: 0,
            confirmed: Vec::new(),
            converged: false,
            inner_volume: 0.0,
            outer_volume: f64::INFINITY,
            cover: None,
        };
        // The box faces first: they bound the outer polytope.
        let mut e = vec![0.0; n];
        for k in 0..n {
            e[k] = 1.0;
            s.hi[k] = s.query(&mut solver, &e)?;
            e[k] = -1.0;
            s.lo[k] = -s.query(&mut solver, &e)?;
            e[k] = 0.0;
        }
        if let Some((o, margin)) = s.certified_apex(set)? {
            s.apex = Some(o);
            s.apex_margin = margin;
        }
        // Support points of the box faces, once an apex exists to pull them in.
        for k in 0..n {
            for sign in [1.0, -1.0] {
                e[k] = sign;
                s.query_point(set, &mut solver, &e)?;
                e[k] = 0.0;
            }
        }
        let mut dirs = Directions(0x005e_ed0f_d1e5 + n as u64);
        for _ in 0..2 * n {
            if s.queries >= budget.max_directions {
                break;
            }
            let d = dirs.next(n);
            s.query_point(set, &mut solver, &d)?;
        }
        let size =
            s.lo.iter()
                .zip(&s.hi)
                .map(|(l, h)| h - l)
                .fold(0.0_f64, f64::max);
        let tol = CONFIRM * size.max(f64::MIN_POSITIVE);
        let mut confirmed: HashSet<Vec<usize>> = HashSet::new();
        // Facets already queried: a facet whose query found nothing new (its
        // support point was already a vertex) is not queried again.
        let mut queried: HashSet<Vec<usize>> = HashSet::new();
        s.outer_volume = box_volume(&s.lo, &s.hi);
        loop {
            let left = budget.max_directions.saturating_sub(s.queries);
            let Some(hull) = s.inner_hull(budget.max_facets) else {
                // A flat box: the set has no volume, nothing to refine.
                let thin =
                    s.lo.iter()
                        .zip(&s.hi)
                        .map(|(l, h)| h - l)
                        .fold(f64::INFINITY, f64::min);
                if left == 0 || thin <= 1e-9 * size {
                    break;
                }
                // Too few or flat points: widen with fixed directions.
                for _ in 0..left.min(n + 1) {
                    let d = dirs.next(n);
                    s.query_point(set, &mut solver, &d)?;
                }
                continue;
            };
            let apex = hull.interior.clone();
            let mut unconfirmed = 0usize;
            let mut open: Vec<(f64, Vec<f64>, f64, Vec<usize>)> = Vec::new();
            for f in &hull.facets {
                let mut key = f.clone();
                key.sort_unstable();
                if confirmed.contains(&key) {
                    continue;
                }
                unconfirmed += 1;
                if queried.contains(&key) {
                    continue;
                }
                let Some((a, b)) =
                    facet_plane(&s.raw, f, &apex).or_else(|| facet_plane(&s.points, f, &apex))
                else {
                    continue;
                };
                // Cone size from the apex: (b − aᵀo) times the facet's spread.
                let height = b - a.iter().zip(&apex).map(|(x, y)| x * y).sum::<f64>();
                let spread = f
                    .iter()
                    .map(|&v| {
                        s.points[v]
                            .iter()
                            .zip(&s.points[f[0]])
                            .map(|(x, y)| (x - y).abs())
                            .sum::<f64>()
                    })
                    .fold(0.0, f64::max);
                open.push((height * spread.powi(n as i32 - 1), a, b, key));
            }
            s.converged = unconfirmed == 0;
            let stalled = open.is_empty();
            open.sort_by(|x, y| y.0.total_cmp(&x.0));
            for (_, a, b, key) in open.into_iter().take(left) {
                let h = s.query_point(set, &mut solver, &a)?;
                if h <= b + tol {
                    confirmed.insert(key.clone());
                    s.confirmed.push(s.halfspaces.len() - 1);
                }
                queried.insert(key);
            }
            // The bounds of this hull, whose facets now have their own
            // support planes (the new points wait for the next hull).
            if budget.rel_gap.is_some() || budget.final_bounds {
                s.bounds(set, &hull)?;
            }
            let done = s.converged
                || stalled
                || s.queries >= budget.max_directions
                || budget
                    .rel_gap
                    .is_some_and(|g| s.outer_volume - s.inner_volume <= g * s.outer_volume);
            if done {
                break;
            }
        }
        // The last points improve the inner bound.
        if (budget.rel_gap.is_some() || budget.final_bounds)
            && let Some(hull) = s.inner_hull(budget.max_facets)
        {
            s.bounds(set, &hull)?;
        }
        Ok(s)
    }

    /// One certified support value in direction `d` (a half-space of the
    /// outer polytope).
    fn query(&mut self, solver: &mut SupportSolver<'_>, d: &[f64]) -> Result<f64> {
        let b = solver.support(d)?;
        self.queries += 1;
        if !b.upper.is_finite() {
            return Err(CcgError::Unbounded {
                op: "volume / outer polytope",
            });
        }
        self.halfspaces.push((d.to_vec(), b.upper));
        Ok(b.upper)
    }

    /// [`Sandwich::query`] plus the support point, pulled towards the apex
    /// and certified inside.
    fn query_point(&mut self, set: &Ccg, solver: &mut SupportSolver<'_>, d: &[f64]) -> Result<f64> {
        let b = solver.support(d)?;
        self.queries += 1;
        if !b.upper.is_finite() {
            return Err(CcgError::Unbounded {
                op: "volume / outer polytope",
            });
        }
        self.halfspaces.push((d.to_vec(), b.upper));
        if let (Some(p), Some(o)) = (b.point, self.apex.as_ref()) {
            // The scale of o + (1 − θ)(p − o) is at most 1 − θ·margin(o):
            // twice the pull the Inside test needs, then ten times more.
            let first =
                (2.0 * crate::EMPTINESS_TOL / self.apex_margin.max(1e-3)).clamp(1e-7, MAX_PULL);
            // A per-point jitter of the pull keeps the pulled points of one
            // face of a polytope off a common plane (a homothety would keep
            // them coplanar, which the hull handles badly).
            let k = self.points.len() as u64;
            let jitter = 1.0
                + 0.5
                    * ((k.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 11) as f64 / (1u64 << 53) as f64);
            for theta in [first, 10.0 * first, 100.0 * first] {
                let theta = theta * jitter;
                if theta > MAX_PULL * 1.5 {
                    break;
                }
                let q: Vec<f64> = p
                    .iter()
                    .zip(o)
                    .map(|(x, c)| c + (1.0 - theta) * (x - c))
                    .collect();
                if !q.iter().all(|v| v.is_finite()) {
                    break;
                }
                if let Containment::Inside { .. } = set.contains_point(&q)? {
                    self.points.push(q);
                    self.raw.push(p.clone());
                    break;
                }
            }
        }
        Ok(b.upper)
    }

    /// The set's centre if certified inside, else the box centre if it is,
    /// with its scale margin.
    fn certified_apex(&self, set: &Ccg) -> Result<Option<(Vec<f64>, f64)>> {
        let mut candidates = Vec::new();
        match set.center() {
            Ok(c) => candidates.push(c),
            Err(CcgError::SolveFailed { .. }) => {}
            Err(e) => return Err(e),
        }
        candidates.push(
            self.lo
                .iter()
                .zip(&self.hi)
                .map(|(l, h)| 0.5 * l + 0.5 * h)
                .collect(),
        );
        for c in candidates {
            if !c.iter().all(|v| v.is_finite()) {
                continue;
            }
            if let Containment::Inside { margin } = set.contains_point(&c)? {
                return Ok(Some((c, margin)));
            }
        }
        Ok(None)
    }

    fn inner_hull(&self, max_facets: usize) -> Option<Hull> {
        if self.points.len() <= self.lo.len() {
            return None;
        }
        quickhull(&self.points, HULL_TOL, max_facets)
    }

    /// Certified bounds from an inner hull ([`cover`]), kept when better than
    /// the best so far (every one is certified, so the best of each holds).
    /// Apexes tried: the set's certified centre, the hull's own interior
    /// point and the centroid of the points, the last two once certified
    /// inside. The centre can lie on the boundary (a set with orthant blocks
    /// is centred only in its ball coordinates): its cones are then fine for
    /// the inner bound but give the facets through it no scale.
    fn bounds(&mut self, set: &Ccg, hull: &Hull) -> Result<()> {
        let boxed = box_volume(&self.lo, &self.hi);
        self.outer_volume = self.outer_volume.min(boxed);
        let n = self.lo.len();
        let centroid: Vec<f64> = (0..n)
            .map(|k| self.points.iter().map(|p| p[k]).sum::<f64>() / self.points.len() as f64)
            .collect();
        let mut apexes: Vec<Vec<f64>> = self.apex.iter().cloned().collect();
        apexes.push(hull.interior.clone());
        apexes.push(centroid);
        for (k, o) in apexes.into_iter().enumerate() {
            let Some(c) = cover(&self.points, &hull.facets, &o, &self.halfspaces) else {
                continue;
            };
            if (k > 0 || self.apex.is_none())
                && !matches!(set.contains_point(&o)?, Containment::Inside { .. })
            {
                continue;
            }
            self.inner_volume = self.inner_volume.max(c.inner.min(boxed));
            if let Some(outer) = c.outer {
                if outer < self.outer_volume {
                    self.outer_volume = outer;
                    self.cover = Some((hull.clone(), o, c));
                }
                return Ok(());
            }
        }
        Ok(())
    }
}
