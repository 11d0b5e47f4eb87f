//! Convex hulls of point sets in `ℝⁿ` (`n ≥ 2`) by quickhull (Barber, Dobkin
//! & Huhdanpaa, 1996), with simplicial facets.
//!
//! The hull is computed in floating point with a distance tolerance; nothing
//! here is trusted as is. The callers certify what they use: the cone
//! volumes from an interior point, the closedness of the facet complex and
//! (for outer bounds) that every facet plane leaves the bounded set on the
//! inner side ([`super::certify`]).

use std::collections::HashMap;

use super::det::det_bounds;

/// A convex hull: oriented simplicial facets (indices into the points) and
/// the interior point the orientation refers to.
#[derive(Debug, Clone)]
pub(crate) struct Hull {
    /// Each facet's `n` vertex indices, ordered so that
    /// `det[v_1 − o, …, v_n − o] > 0` in floating point.
    pub facets: Vec<Vec<usize>>,
    /// The interior point `o` (centroid of the initial simplex).
    pub interior: Vec<f64>,
}

struct Facet {
    verts: Vec<usize>,
    normal: Vec<f64>,
    offset: f64,
    /// `neighbors[t]`: the facet across the ridge without `verts[t]`.
    neighbors: Vec<usize>,
    outside: Vec<usize>,
    alive: bool,
    mark: usize,
}

/// The hull of `points` (all of dimension `n ≥ 2`), or `None` if the points
/// span less than `n` dimensions, the hull needs more than `max_facets`
/// facets, or the floating-point facet complex lost its consistency.
/// Points within `tol_rel` times the points' extent of a facet plane count
/// as on it.
pub(crate) fn quickhull(points: &[Vec<f64>], tol_rel: f64, max_facets: usize) -> Option<Hull> {
    let n = points.first()?.len();
    if n < 2 || points.len() < n + 1 || points.iter().any(|p| p.len() != n) {
        return None;
    }
    if points.iter().flatten().any(|v| !v.is_finite()) {
        return None;
    }
    let extent = extent(points);
    if extent == 0.0 {
        return None;
    }
    let eps = tol_rel * extent;
    let simplex = initial_simplex(points, eps)?;
    let interior: Vec<f64> = (0..n)
        .map(|k| simplex.iter().map(|&i| points[i][k]).sum::<f64>() / (n + 1) as f64)
        .collect();
    let mut q = Quick {
        points,
        n,
        eps,
        interior,
        facets: Vec::new(),
        round: 0,
    };
    // The n + 1 facets of the simplex: facet k omits simplex vertex k.
    let mut ids = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let verts: Vec<usize> = simplex
            .iter()
            .enumerate()
            .filter(|&(t, _)| t != k)
            .map(|(_, &v)| v)
            .collect();
        ids.push(q.push_facet(verts, true)?);
    }
    q.link(&ids)?;
    let in_simplex = |i: usize| simplex.contains(&i);
    let all: Vec<usize> = (0..points.len()).filter(|&i| !in_simplex(i)).collect();
    q.assign(&all, &ids);
    let mut pending: Vec<usize> = ids;
    let mut alive = n + 1;
    while let Some(f) = pending.pop() {
        if !q.facets[f].alive || q.facets[f].outside.is_empty() {
            continue;
        }
        let (removed, created) = q.add_point(f)?;
        alive = alive + created.len() - removed;
        if alive > max_facets {
            return None;
        }
        pending.extend(created);
    }
    let facets = q
        .facets
        .into_iter()
        .filter(|f| f.alive)
        .map(|f| f.verts)
        .collect();
    Some(Hull {
        facets,
        interior: q.interior,
    })
}

fn extent(points: &[Vec<f64>]) -> f64 {
    let n = points[0].len();
    let mut e: f64 = 0.0;
    for k in 0..n {
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                (l.min(p[k]), h.max(p[k]))
            });
        e = e.max(hi - lo).max(lo.abs()).max(hi.abs());
    }
    e
}

/// `n + 1` affinely independent points, each the farthest from the affine
/// hull of the ones before.
fn initial_simplex(points: &[Vec<f64>], eps: f64) -> Option<Vec<usize>> {
    let n = points[0].len();
    let first = (0..points.len()).min_by(|&a, &b| points[a][0].total_cmp(&points[b][0]))?;
    let mut chosen = vec![first];
    let mut basis: Vec<Vec<f64>> = Vec::new();
    for _ in 0..n {
        let o = &points[first];
        let residual = |p: &Vec<f64>| {
            let mut v: Vec<f64> = p.iter().zip(o).map(|(a, b)| a - b).collect();
            for _ in 0..2 {
                for b in &basis {
                    let d: f64 = v.iter().zip(b).map(|(x, y)| x * y).sum();
                    v.iter_mut().zip(b).for_each(|(x, y)| *x -= d * y);
                }
            }
            v
        };
        let (best, dist) = (0..points.len())
            .filter(|i| !chosen.contains(i))
            .map(|i| {
                let v = residual(&points[i]);
                (i, v.iter().map(|x| x * x).sum::<f64>().sqrt())
            })
            .max_by(|a, b| a.1.total_cmp(&b.1))?;
        if dist.is_nan() || dist <= 4.0 * eps {
            return None;
        }
        let v = residual(&points[best]);
        basis.push(v.iter().map(|x| x / dist).collect());
        chosen.push(best);
    }
    Some(chosen)
}

/// The outward unit normal `a` and offset `b` (`aᵀx ≤ b` inside) of the
/// hyperplane through the points `verts`, oriented away from `interior`
/// (floating point; not a certificate).
pub(crate) fn facet_plane(
    points: &[Vec<f64>],
    verts: &[usize],
    interior: &[f64],
) -> Option<(Vec<f64>, f64)> {
    let n = interior.len();
    let p0 = &points[*verts.first()?];
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let project_out = |v: &mut Vec<f64>, basis: &[Vec<f64>]| {
        for _ in 0..2 {
            for b in basis {
                let d: f64 = v.iter().zip(b).map(|(x, y)| x * y).sum();
                v.iter_mut().zip(b).for_each(|(x, y)| *x -= d * y);
            }
        }
    };
    for &v in &verts[1..] {
        let mut e: Vec<f64> = points[v].iter().zip(p0).map(|(a, b)| a - b).collect();
        project_out(&mut e, &basis);
        let norm = e.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm == 0.0 || !norm.is_finite() {
            return None;
        }
        basis.push(e.iter().map(|x| x / norm).collect());
    }
    let mut best: Option<Vec<f64>> = None;
    let mut best_norm = 0.0;
    for k in 0..n {
        let mut r = vec![0.0; n];
        r[k] = 1.0;
        project_out(&mut r, &basis);
        let norm = r.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > best_norm {
            best_norm = norm;
            best = Some(r);
        }
    }
    let mut normal: Vec<f64> = best?.iter().map(|x| x / best_norm).collect();
    let to_inside: f64 = normal
        .iter()
        .zip(interior.iter().zip(p0))
        .map(|(a, (x, y))| a * (x - y))
        .sum();
    if to_inside > 0.0 {
        normal.iter_mut().for_each(|x| *x = -*x);
    }
    let offset = normal.iter().zip(p0).map(|(a, b)| a * b).sum();
    Some((normal, offset))
}

struct Quick<'a> {
    points: &'a [Vec<f64>],
    n: usize,
    eps: f64,
    interior: Vec<f64>,
    facets: Vec<Facet>,
    round: usize,
}

impl Quick<'_> {
    fn dist(&self, f: usize, p: usize) -> f64 {
        let fc = &self.facets[f];
        fc.normal
            .iter()
            .zip(&self.points[p])
            .map(|(a, b)| a * b)
            .sum::<f64>()
            - fc.offset
    }

    /// A facet on `verts`, with its outward unit normal. With `orient`, the
    /// vertices are ordered so that its cone from the interior point is
    /// positively oriented (used for the well-shaped initial simplex only);
    /// otherwise the order is kept: a facet made from a horizon ridge of a
    /// consistently oriented facet by putting the new point in the removed
    /// vertex's slot induces the same orientation on that ridge, so the
    /// complex stays consistently oriented without a sign test that could
    /// fail on slivers.
    fn push_facet(&mut self, mut verts: Vec<usize>, orient: bool) -> Option<usize> {
        let n = self.n;
        let o = &self.interior;
        if orient {
            let mut m = Vec::with_capacity(n * n);
            for &v in &verts {
                m.extend(self.points[v].iter().zip(o).map(|(a, b)| a - b));
            }
            let (lo, hi) = det_bounds(&m, &[], n);
            if 0.5 * (lo + hi) < 0.0 {
                verts.swap(0, 1);
            }
        }
        let (normal, offset) = facet_plane(self.points, &verts, o)?;
        self.facets.push(Facet {
            verts,
            normal,
            offset,
            neighbors: vec![usize::MAX; n],
            outside: Vec::new(),
            alive: true,
            mark: 0,
        });
        Some(self.facets.len() - 1)
    }

    /// Links the facets `ids` with each other along their shared ridges
    /// (slots whose neighbor is still unset).
    fn link(&mut self, ids: &[usize]) -> Option<()> {
        let mut open: HashMap<Vec<usize>, (usize, usize)> = HashMap::new();
        for &f in ids {
            for t in 0..self.n {
                if self.facets[f].neighbors[t] != usize::MAX {
                    continue;
                }
                let mut ridge: Vec<usize> = self.facets[f]
                    .verts
                    .iter()
                    .enumerate()
                    .filter(|&(s, _)| s != t)
                    .map(|(_, &v)| v)
                    .collect();
                ridge.sort_unstable();
                match open.remove(&ridge) {
                    Some((g, s)) => {
                        self.facets[f].neighbors[t] = g;
                        self.facets[g].neighbors[s] = f;
                    }
                    None => {
                        open.insert(ridge, (f, t));
                    }
                }
            }
        }
        open.is_empty().then_some(())
    }

    /// Assigns each point to the facet of `ids` it is farthest outside of.
    fn assign(&mut self, pts: &[usize], ids: &[usize]) {
        for &p in pts {
            let mut best = None;
            let mut best_d = self.eps;
            for &f in ids {
                let d = self.dist(f, p);
                if d > best_d {
                    best_d = d;
                    best = Some(f);
                }
            }
            if let Some(f) = best {
                self.facets[f].outside.push(p);
            }
        }
    }

    /// Adds the farthest outside point of facet `f` to the hull; returns the
    /// number of facets removed and the new ones.
    fn add_point(&mut self, f: usize) -> Option<(usize, Vec<usize>)> {
        let p = *self.facets[f]
            .outside
            .iter()
            .max_by(|&&a, &&b| self.dist(f, a).total_cmp(&self.dist(f, b)))?;
        self.round += 1;
        let round = self.round;
        // Visible facets by a walk over the neighbours.
        let mut visible = vec![f];
        self.facets[f].mark = round;
        let mut k = 0;
        while k < visible.len() {
            let g = visible[k];
            k += 1;
            for t in 0..self.n {
                let h = self.facets[g].neighbors[t];
                if self.facets[h].mark == round || !self.facets[h].alive {
                    continue;
                }
                if self.dist(h, p) > self.eps {
                    self.facets[h].mark = round;
                    visible.push(h);
                }
            }
        }
        // Horizon ridges: a visible facet's slot whose neighbour is not visible.
        let mut created = Vec::new();
        for &g in &visible {
            for t in 0..self.n {
                let h = self.facets[g].neighbors[t];
                if self.facets[h].mark == round {
                    continue;
                }
                let mut verts = self.facets[g].verts.clone();
                verts[t] = p;
                let nf = self.push_facet(verts, false)?;
                // The new facet meets `h` across the ridge without `p`.
                let slot = self.facets[nf].verts.iter().position(|&v| v == p)?;
                self.facets[nf].neighbors[slot] = h;
                let back = self.facets[h].neighbors.iter().position(|&x| x == g)?;
                self.facets[h].neighbors[back] = nf;
                created.push(nf);
            }
        }
        self.link(&created)?;
        let mut orphans = Vec::new();
        for &g in &visible {
            self.facets[g].alive = false;
            orphans.extend(std::mem::take(&mut self.facets[g].outside));
        }
        orphans.retain(|&x| x != p);
        self.assign(&orphans, &created);
        Some((visible.len(), created))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_hull_has_twelve_triangles() {
        let mut pts = Vec::new();
        for i in 0..8 {
            pts.push(vec![
                f64::from(i & 1),
                f64::from((i >> 1) & 1),
                f64::from((i >> 2) & 1),
            ]);
        }
        pts.push(vec![0.5, 0.5, 0.5]);
        let h = quickhull(&pts, 1e-12, 10_000).unwrap();
        assert_eq!(h.facets.len(), 12);
        assert!(h.facets.iter().all(|f| !f.contains(&8)));
    }

    #[test]
    fn flat_points_have_no_hull() {
        let pts = vec![
            vec![0.0, 0.0, 0.0],
            vec![1.0, 0.0, 0.0],
            vec![0.0, 1.0, 0.0],
            vec![1.0, 1.0, 0.0],
        ];
        assert!(quickhull(&pts, 1e-12, 100).is_none());
    }
}
