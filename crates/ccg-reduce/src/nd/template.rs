//! Template polytopes from certified support values [RS, §2.5.2; Scott16,
//! Thm. 1] and their use as extra half-spaces (the combined method).

use ccg_core::faer::Mat;
use ccg_core::{Block, Ccg, IntervalHull, SupportSolver};

use crate::error::{ReduceError, Result};

/// `d` and `−d` for every caller direction (validated, duplicates and zero
/// directions removed), in the caller's order.
pub(crate) fn signed_directions(n: usize, dirs: &[Vec<f64>]) -> Result<Vec<Vec<f64>>> {
    let mut out: Vec<Vec<f64>> = Vec::new();
    let mut seen: Vec<Vec<f64>> = Vec::new();
    for (idx, d) in dirs.iter().enumerate() {
        if d.len() != n {
            return Err(ReduceError::InvalidArgument {
                op: "reduce_outer (template directions)",
                reason: format!("direction {idx} has length {}, expected {n}", d.len()),
            });
        }
        if !d.iter().all(|v| v.is_finite()) {
            return Err(ReduceError::InvalidArgument {
                op: "reduce_outer (template directions)",
                reason: format!("direction {idx} is not finite"),
            });
        }
        let norm = d.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm == 0.0 {
            continue;
        }
        for sign in [1.0, -1.0] {
            let unit: Vec<f64> = d.iter().map(|v| sign * v / norm).collect();
            let dup = seen.iter().any(|s| {
                s.iter()
                    .zip(&unit)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max)
                    < 1e-12
            });
            if !dup {
                seen.push(unit);
                out.push(d.iter().map(|v| sign * v).collect());
            }
        }
    }
    Ok(out)
}

/// A half-space `dᵀx ≤ h` as `(d, h)`.
pub(crate) type Facet = (Vec<f64>, f64);

/// Certified interval hull and certified support values of `set` in
/// `dirs`, from one [`SupportSolver`]. A direction whose bound is not finite is
/// dropped (no half-space is a sound answer).
pub(crate) fn certified_facets(set: &Ccg, dirs: &[Vec<f64>]) -> Result<(IntervalHull, Vec<Facet>)> {
    certified_facets_on(set, dirs, 1)
}

/// [`certified_facets`] on up to `threads` scoped threads, each with its own
/// [`SupportSolver`]. A support value depends on the set and the direction
/// only (every solve starts afresh), so the result is the same bit for bit
/// whatever the number of threads.
pub(crate) fn certified_facets_on(
    set: &Ccg,
    dirs: &[Vec<f64>],
    threads: usize,
) -> Result<(IntervalHull, Vec<Facet>)> {
    let n = set.dim();
    let mut all: Vec<Vec<f64>> = Vec::with_capacity(2 * n + dirs.len());
    for i in 0..n {
        for sign in [1.0, -1.0] {
            let mut e = vec![0.0; n];
            e[i] = sign;
            all.push(e);
        }
    }
    all.extend(dirs.iter().cloned());
    let values = support_values(set, &all, threads.max(1))?;
    let lo: Vec<f64> = (0..n).map(|i| -values[2 * i + 1]).collect();
    let hi: Vec<f64> = (0..n).map(|i| values[2 * i]).collect();
    if !lo.iter().chain(&hi).all(|v| v.is_finite()) {
        return Err(ReduceError::Unbounded {
            op: "reduce_outer (template box)",
            what: "the set".into(),
        });
    }
    let facets = dirs
        .iter()
        .zip(&values[2 * n..])
        .filter(|(_, h)| h.is_finite())
        .map(|(d, &h)| (d.clone(), h))
        .collect();
    Ok((IntervalHull { lo, hi }, facets))
}

/// Certified upper bounds `h̄(d)` for every `d` in `dirs`, in order; thread
/// `t` of `threads` takes the directions `t, t + threads, …`.
fn support_values(set: &Ccg, dirs: &[Vec<f64>], threads: usize) -> Result<Vec<f64>> {
    let run = |t: usize, step: usize| -> Result<Vec<(usize, f64)>> {
        let mut solver = SupportSolver::new(set)?;
        (t..dirs.len())
            .step_by(step)
            .map(|k| Ok((k, solver.support(&dirs[k])?.upper)))
            .collect()
    };
    let threads = threads.min(dirs.len()).max(1);
    let parts: Vec<Result<Vec<(usize, f64)>>> = if threads == 1 {
        vec![run(0, 1)]
    } else {
        std::thread::scope(|scope| {
            let handles: Vec<_> = (0..threads)
                .map(|t| scope.spawn(move || run(t, threads)))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
                .collect()
        })
    };
    let mut values = vec![f64::INFINITY; dirs.len()];
    for part in parts {
        for (k, v) in part? {
            values[k] = v;
        }
    }
    Ok(values)
}

/// Coordinate pairs `(a, b)` spanned by the caller's directions: the
/// supports `{a, b}` (entries above `1e-12` of the direction's largest) of
/// exactly two coordinates, in the caller's order, each kept only if it is
/// disjoint from the pairs kept before. When the directions of the pairs
/// `(2i, 2i + 1)` come first, those are the pairs; a difference direction
/// `(e_{2i} − e_{2j})/√2` overlaps them and is skipped.
pub(crate) fn coordinate_pairs(dirs: &[Vec<f64>]) -> Vec<[usize; 2]> {
    let mut pairs: Vec<[usize; 2]> = Vec::new();
    for d in dirs {
        let big = d.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let support: Vec<usize> = (0..d.len()).filter(|&i| d[i].abs() > 1e-12 * big).collect();
        if let [a, b] = support[..]
            && pairs.iter().all(|p| !p.contains(&a) && !p.contains(&b))
        {
            pairs.push([a, b]);
        }
    }
    pairs
}

/// Whether a direction's support lies inside one of `pairs`.
pub(crate) fn within_pairs(d: &[f64], pairs: &[[usize; 2]]) -> bool {
    let big = d.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    pairs
        .iter()
        .any(|p| (0..d.len()).all(|i| p.contains(&i) || d[i].abs() <= 1e-12 * big))
}

/// Half-spaces of `set` adapted to its shape: for each coordinate pair
/// `(a, b)`, the sides of the adaptive enclosing polygon
/// ([`crate::planar::enclosing_polygon`]) of the projection `π_{ab} X` with
/// `sides` sides. A side `nᵀ(p − c) ≤ o` of that polygon is the half-space
/// `n_0 x_a + n_1 x_b ≤ o + nᵀc` of `X`. A pair whose polygon fails (an
/// unbounded or empty projection, a failed solve) contributes nothing.
///
/// Fixed template directions are blind to a thin set at an arbitrary angle
/// (an own-position sector of the drone experiment, 0.6 m × 0.02 m at some
/// bearing, inside a fixed octagon: ×3 in area); the polygon's chord-normal
/// refinement finds its long sides.
///
/// # Soundness
/// `π_{ab} X` is computed exactly (rows of `G` and `c`), and every polygon
/// side lies on a certified support line of it, `nᵀp ≤ h ≤ o + nᵀc` exactly
/// (see [`crate::planar`]). Since `h_{π X}(n) = h_X(πᵀ n)`, the lifted
/// half-space contains `X`. The offset `o + nᵀc` is evaluated in floating
/// point and padded upward by `1e-12` of its terms' magnitudes (far above the
/// `3ε` its three roundings can lose).
pub(crate) fn planar_facets(set: &Ccg, pairs: &[[usize; 2]], sides: usize) -> Vec<Facet> {
    let n = set.dim();
    let mut out = Vec::new();
    if sides < 3 {
        return out;
    }
    for &[a, b] in pairs {
        let Ok(proj) = set.project(&[a, b]) else {
            continue;
        };
        let Ok(poly) = crate::planar::enclosing_polygon(&proj, sides) else {
            continue;
        };
        let c = poly.center();
        for (nk, &o) in poly.normals().iter().zip(poly.offsets()) {
            let terms = [o, nk[0] * c[0], nk[1] * c[1]];
            let h = terms.iter().sum::<f64>();
            let mag: f64 = terms.iter().map(|t| t.abs()).sum();
            let h = h + 1e-12 * mag + f64::MIN_POSITIVE;
            if !h.is_finite() || !nk.iter().all(|v| v.is_finite()) {
                continue;
            }
            let mut d = vec![0.0; n];
            d[a] = nk[0];
            d[b] = nk[1];
            out.push((d, h));
        }
    }
    out
}

/// Template polytope `{x ∈ B : dᵀx ≤ h(d), d ∈ D}` as a constrained zonotope
/// by [Scott16, Thm. 1] ([`Ccg::from_halfspaces`]), where `B` is the certified
/// interval hull and `h(d)` are certified support values. The `given` facets
/// (already certified, e.g. [`planar_facets`]) come first, then `dirs`.
/// Facets redundant on `B` are skipped. At most `max_facets` facets are used
/// (in that order).
///
/// # Soundness
/// Every half-space contains the set because `h(d)` is a certified upper
/// bound of the support function (for `given`: by the caller's guarantee);
/// so does `B`; Thm. 1 is exact for `P ∩ B`.
pub(crate) fn template_polytope(
    set: &Ccg,
    given: Vec<Facet>,
    dirs: &[Vec<f64>],
    max_facets: usize,
) -> Result<Ccg> {
    let (bx, facets) = certified_facets(set, dirs)?;
    polytope_from_facets(&bx, given.into_iter().chain(facets), max_facets)
}

/// `{x ∈ bx : dᵀx ≤ h, (d, h) ∈ facets}` by [Scott16, Thm. 1], at most
/// `max_facets` facets (in order), skipping those redundant on `bx`.
///
/// # Soundness
/// An outer bound of any set that lies in `bx` and in every facet's
/// half-space; Thm. 1 is exact for the polytope.
pub(crate) fn polytope_from_facets(
    bx: &IntervalHull,
    facets: impl IntoIterator<Item = Facet>,
    max_facets: usize,
) -> Result<Ccg> {
    let n = bx.lo.len();
    let mut rows: Vec<Facet> = Vec::new();
    for (d, h) in facets {
        if rows.len() >= max_facets {
            break;
        }
        // Redundant on the box: max over B of dᵀx ≤ h.
        let box_max: f64 = (0..n)
            .map(|i| {
                if d[i] >= 0.0 {
                    d[i] * bx.hi[i]
                } else {
                    d[i] * bx.lo[i]
                }
            })
            .sum();
        if box_max <= h {
            continue;
        }
        rows.push((d, h));
    }
    let hm = Mat::from_fn(rows.len(), n, |i, j| rows[i].0[j]);
    let k: Vec<f64> = rows.iter().map(|r| r.1).collect();
    Ok(Ccg::from_halfspaces(hm.as_ref(), &k, Some(bx))?)
}

/// Lower and upper bounds of `dᵀx` over `set` ignoring its equality
/// constraints (a relaxation, hence valid bounds): `dᵀc ∓ Σ_j σ_{C_j}(G_jᵀd)`.
fn relaxed_range(set: &Ccg, d: &[f64]) -> (f64, f64) {
    let g = set.g();
    let dc: f64 = d.iter().zip(set.c()).map(|(a, b)| a * b).sum();
    let (mut up, mut down) = (0.0_f64, 0.0_f64);
    let mut y = Vec::new();
    let mut ny = Vec::new();
    for (blk, range) in set.block_ranges() {
        y.clear();
        ny.clear();
        for j in range {
            let v: f64 = (0..set.dim()).map(|i| d[i] * g[(i, j)]).sum();
            y.push(v);
            ny.push(-v);
        }
        up += blk.support(&y);
        down += blk.support(&ny);
    }
    let slack = 1e-12 * (dc.abs() + up.abs() + down.abs()) + f64::MIN_POSITIVE;
    (dc - down - slack, dc + up + slack)
}

/// `set ∩ {x : dᵀx ≤ h}` for each facet, each with a *box* slack
/// `s = (h − σ)/2 (1 + η)`, `η ∈ [−1, 1]`, where `σ ≤ min_{x∈set} dᵀx` (the
/// trick of [Scott16, Thm. 1]): one generator and one row per facet, and the
/// result stays a box/ball CCG. Facets redundant on the relaxation of `set`
/// are skipped, as are facets that would cut the relaxation away entirely
/// (only possible through rounding, since `set ⊇ X ≠ ∅`; skipping is sound).
pub(crate) fn intersect_facets(set: &Ccg, facets: &[Facet]) -> Result<Ccg> {
    let (n, ng, nc) = (set.dim(), set.n_generators(), set.n_constraints());
    let mut rows: Vec<(Vec<f64>, f64, f64)> = Vec::new();
    for (d, h) in facets {
        let (sigma, upper) = relaxed_range(set, d);
        if upper <= *h || sigma > *h || !sigma.is_finite() {
            continue;
        }
        rows.push((d.clone(), *h, sigma));
    }
    if rows.is_empty() {
        return Ok(set.clone());
    }
    let m = rows.len();
    let (g0, a0) = (set.g(), set.a());
    let g = Mat::from_fn(n, ng + m, |i, j| if j < ng { g0[(i, j)] } else { 0.0 });
    let dg: Vec<Vec<f64>> = rows
        .iter()
        .map(|(d, _, _)| {
            (0..ng)
                .map(|j| (0..n).map(|i| d[i] * g0[(i, j)]).sum())
                .collect()
        })
        .collect();
    let a = Mat::from_fn(nc + m, ng + m, |i, j| {
        if i < nc {
            if j < ng { a0[(i, j)] } else { 0.0 }
        } else {
            let r = i - nc;
            if j < ng {
                dg[r][j]
            } else if j - ng == r {
                0.5 * (rows[r].1 - rows[r].2)
            } else {
                0.0
            }
        }
    });
    let mut b = set.b().to_vec();
    for (d, h, sigma) in &rows {
        let dc: f64 = d.iter().zip(set.c()).map(|(x, y)| x * y).sum();
        b.push(h - dc - 0.5 * (h - sigma));
    }
    let mut blocks = set.blocks().to_vec();
    blocks.push(Block::Linf(m));
    Ok(Ccg::new(g.as_ref(), set.c(), a.as_ref(), &b, &blocks)?)
}
