//! Coupling in a state of planar points `x = (p⁰, …, p^{N−1}) ∈ ℝ^{2N}`:
//! which points a CCG couples, an exact Minkowski sum with a box that keeps
//! the uncoupled points small, the sound decoupling of points, and an order
//! reduction of the coupled points alone. A caller that needs only some of
//! the points coupled (an observer of many agents may keep its own point and
//! those it heard from last) keeps the work of a reduction bounded by their
//! number, not by the dimension of the state; the policy of which points to
//! keep is the caller's.
//!
//! # Separable columns
//! A generator column is *separable* when it lies in an ℓ∞ block, is zero in
//! `A` and has one non-zero entry in `G`: it is an interval on one
//! coordinate, independent of every constraint, so `X = X_J ⊕ Z` exactly,
//! with `X_J` the set of the other columns and `Z` the box of the separable
//! ones. A point is *coupled* when a column of `X_J` moves it. A decoupled
//! point is a box in `Z`; [`minkowski_sum_box_merged`] adds a box (for
//! instance a disturbance) into the separable column of each coordinate,
//! an exact Minkowski sum of intervals, so a decoupled point costs two
//! generators for as long as it stays decoupled.
//!
//! # The reduction of the coupled points
//! [`reduce_coupled`] decouples every coupled point outside the caller's
//! `keep` list, `X ← P_m X ⊕ box(π_m X)` (with `P_m` zeroing point `m`'s
//! coordinates and the box the certified interval hull of its projection),
//! projects `X_J` on its coupled coordinates, reduces it with
//! [`reduce_outer`] to the target order *in its own dimension*, and embeds
//! it back beside `Z`. Its cost depends on the number of coupled points, not
//! on the dimension of the state.

use ccg_core::faer::Mat;
use ccg_core::{Block, Ccg};

use crate::error::{ReduceError, Result};
use crate::nd::{NdReduceOptions, reduce_outer};

/// For each column of `set`, the coordinate of its interval if it is
/// separable (ℓ∞ block, zero in `A`, one non-zero row in `G`).
fn separable_rows(set: &Ccg) -> Vec<Option<usize>> {
    let (g, a) = (set.g(), set.a());
    let mut out = vec![None; set.n_generators()];
    for (blk, range) in set.block_ranges() {
        if !matches!(blk, Block::Linf(_)) {
            continue;
        }
        for j in range {
            if (0..a.nrows()).any(|r| a[(r, j)] != 0.0) {
                continue;
            }
            let mut rows = (0..g.nrows()).filter(|&r| g[(r, j)] != 0.0);
            if let (Some(r), None) = (rows.next(), rows.next()) {
                out[j] = Some(r);
            }
        }
    }
    out
}

fn invalid(op: &'static str, reason: String) -> ReduceError {
    ReduceError::InvalidArgument { op, reason }
}

/// The number of planar points of a state `set ⊂ ℝ^{2N}`.
fn points_of(set: &Ccg, op: &'static str) -> Result<usize> {
    if !set.dim().is_multiple_of(2) {
        return Err(invalid(
            op,
            format!(
                "a state of planar points has an even dimension, not {}",
                set.dim()
            ),
        ));
    }
    Ok(set.dim() / 2)
}

/// The points (coordinates `(2m, 2m + 1)`) moved by a non-separable column
/// of `set`, in increasing order.
///
/// # Errors
/// [`ReduceError::InvalidArgument`] for an odd dimension.
pub fn coupled_points(set: &Ccg) -> Result<Vec<usize>> {
    let n_points = points_of(set, "coupled_points")?;
    let sep = separable_rows(set);
    let g = set.g();
    Ok((0..n_points)
        .filter(|&m| {
            (0..set.n_generators())
                .any(|j| sep[j].is_none() && (g[(2 * m, j)] != 0.0 || g[(2 * m + 1, j)] != 0.0))
        })
        .collect())
}

/// The number of non-separable generators of `set` (those of `X_J`, the
/// part a reduction of the coupled points works on).
pub fn joint_generators(set: &Ccg) -> usize {
    separable_rows(set).iter().filter(|r| r.is_none()).count()
}

/// `set ⊕ (centre + [−radius, radius])` coordinate by coordinate, with each
/// coordinate's radius added to that coordinate's separable column if it
/// has one, and a new column otherwise.
///
/// # Soundness
/// `[−g, g] ⊕ [−r, r] = [−(|g| + r), |g| + r]`; the merged radius is rounded
/// up. The centre `c + centre` is rounded to nearest, and the radius of the
/// coordinate is widened by a bound of that rounding (`ε (|c| + |centre|)`),
/// so the result contains the exact sum.
///
/// # Errors
/// [`ReduceError::InvalidArgument`] if `centre` or `radius` is not `n`
/// long, not finite, or a radius is negative.
///
/// # Examples
/// ```
/// use ccg_core::Ccg;
/// use ccg_reduce::coupling::minkowski_sum_box_merged;
/// let x = Ccg::interval(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
/// let y = minkowski_sum_box_merged(&x, &[3.0, 0.0], &[0.5, 0.5]).unwrap();
/// assert_eq!(y.n_generators(), 2); // merged, not appended
/// assert!(y.support(&[1.0, 0.0]).unwrap().upper >= 4.5);
/// ```
pub fn minkowski_sum_box_merged(set: &Ccg, centre: &[f64], radius: &[f64]) -> Result<Ccg> {
    let n = set.dim();
    let op = "minkowski_sum_box_merged";
    if centre.len() != n || radius.len() != n {
        return Err(invalid(
            op,
            format!("centre and radius must have {n} entries"),
        ));
    }
    if !centre.iter().chain(radius).all(|v| v.is_finite()) || radius.iter().any(|&r| r < 0.0) {
        return Err(invalid(
            op,
            "centre and radius must be finite, radii non-negative".into(),
        ));
    }
    let sep = separable_rows(set);
    let mut g = set.g().to_owned();
    let mut c = set.c().to_vec();
    let mut owner: Vec<Option<usize>> = vec![None; n];
    for (j, r) in sep.iter().enumerate() {
        if let Some(r) = *r {
            owner[r].get_or_insert(j);
        }
    }
    let mut new_cols: Vec<(usize, f64)> = Vec::new();
    for i in 0..n {
        // `c + centre` rounds only when `centre ≠ 0`.
        let rounding = if centre[i] == 0.0 {
            0.0
        } else {
            f64::EPSILON * (c[i].abs() + centre[i].abs())
        };
        c[i] += centre[i];
        if radius[i] == 0.0 && rounding == 0.0 {
            continue;
        }
        let r = (radius[i] + rounding).next_up();
        match owner[i] {
            Some(j) => {
                let v = (g[(i, j)].abs() + r).next_up();
                g[(i, j)] = v;
            }
            None => new_cols.push((i, r)),
        }
    }
    let ng = set.n_generators();
    let total = ng + new_cols.len();
    let g = Mat::from_fn(n, total, |i, j| {
        if j < ng {
            g[(i, j)]
        } else if new_cols[j - ng].0 == i {
            new_cols[j - ng].1
        } else {
            0.0
        }
    });
    let a = zero_padded(set.a(), total);
    let mut blocks = set.blocks().to_vec();
    if !new_cols.is_empty() {
        blocks.push(Block::Linf(new_cols.len()));
    }
    Ok(Ccg::new(g.as_ref(), &c, a.as_ref(), set.b(), &blocks)?)
}

/// `P X ⊕ B`: every point of `points` replaced by the certified interval
/// hull of its projection, as one separable column per coordinate; columns
/// left zero in `G` and `A` (the points' old separable columns; a ball or
/// cone block only as a whole) are dropped.
/// A point whose hull has an infinite face stays as it is.
///
/// # Soundness
/// `X ⊆ π_{−m} X × π_m X ⊆ π_{−m} X × box(π_m X)`, and `P X ⊕ B` is that
/// product. A column zero in `G` and `A` moves nothing and is constrained
/// by nothing, so dropping it changes nothing. The hull is certified ([`Ccg::interval_hull`]); its centre and
/// radius are rounded so that `[mid − r, mid + r] ⊇ [lo, hi]`.
///
/// # Errors
/// [`ReduceError::InvalidArgument`] for an odd dimension or a point out of
/// range; the errors of the certified hull.
pub fn decouple(set: &Ccg, points: &[usize]) -> Result<Ccg> {
    decouple_on(set, points, 1)
}

/// [`decouple`] with the certified hulls computed on up to `threads`
/// scoped threads, each with its own solver on its share of the points.
/// A support value depends on the set and the direction only, so the
/// result is the same bit for bit whatever the number of threads.
///
/// # Soundness
/// As [`decouple`].
///
/// # Errors
/// As [`decouple`].
pub fn decouple_on(set: &Ccg, points: &[usize], threads: usize) -> Result<Ccg> {
    let n_points = points_of(set, "decouple")?;
    if let Some(&m) = points.iter().find(|&&m| m >= n_points) {
        return Err(invalid(
            "decouple",
            format!("point {m} out of range for {n_points} points"),
        ));
    }
    if points.is_empty() {
        return Ok(set.clone());
    }
    let coords: Vec<usize> = points.iter().flat_map(|&m| [2 * m, 2 * m + 1]).collect();
    let hull = hull_on(set, &coords, threads)?;
    let n = set.dim();
    let mut centre = vec![0.0; n];
    let mut radius = vec![0.0; n];
    let mut zeroed = vec![false; n];
    for (k, &i) in coords.iter().enumerate() {
        let (lo, hi) = (hull.lo[k], hull.hi[k]);
        if !(lo.is_finite() && hi.is_finite()) {
            continue;
        }
        let mid = 0.5 * lo + 0.5 * hi;
        zeroed[i] = true;
        centre[i] = mid;
        radius[i] = (hi - mid).max(mid - lo).next_up();
    }
    let (g0, a0) = (set.g(), set.a());
    let ng = set.n_generators();
    // Columns left zero in `G` and `A` move nothing and are constrained by
    // nothing: dropped (an ℓ∞ coordinate alone, or a whole block).
    let used = |j: usize| {
        (0..n).any(|i| !zeroed[i] && g0[(i, j)] != 0.0)
            || (0..a0.nrows()).any(|r| a0[(r, j)] != 0.0)
    };
    let mut keep: Vec<usize> = Vec::with_capacity(ng);
    for (blk, range) in set.block_ranges() {
        if matches!(blk, Block::Linf(_)) {
            keep.extend(range.filter(|&j| used(j)));
        } else if range.clone().any(used) {
            keep.extend(range);
        }
    }
    let mut c = set.c().to_vec();
    for i in 0..n {
        if zeroed[i] {
            c[i] = 0.0;
        }
    }
    let g = Mat::from_fn(n, keep.len(), |i, j| {
        if zeroed[i] { 0.0 } else { g0[(i, keep[j])] }
    });
    let a = Mat::from_fn(a0.nrows(), keep.len(), |r, j| a0[(r, keep[j])]);
    let blocks = kept_blocks(set, &keep);
    let projected = Ccg::new(g.as_ref(), &c, a.as_ref(), set.b(), &blocks)?;
    minkowski_sum_box_merged(&projected, &centre, &radius)
}

/// The certified interval hull of the coordinates `coords` of `set`, split
/// over up to `threads` scoped threads (in order).
fn hull_on(set: &Ccg, coords: &[usize], threads: usize) -> Result<ccg_core::IntervalHull> {
    let threads = threads.clamp(1, coords.len().max(1));
    if threads == 1 {
        return Ok(set.project(coords)?.interval_hull()?);
    }
    let chunk = coords.len().div_ceil(threads);
    let parts: Vec<Result<ccg_core::IntervalHull>> = std::thread::scope(|scope| {
        let handles: Vec<_> = coords
            .chunks(chunk)
            .map(|part| scope.spawn(move || Ok(set.project(part)?.interval_hull()?)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    });
    let mut hull = ccg_core::IntervalHull {
        lo: Vec::with_capacity(coords.len()),
        hi: Vec::with_capacity(coords.len()),
    };
    for part in parts {
        let part = part?;
        hull.lo.extend(part.lo);
        hull.hi.extend(part.hi);
    }
    Ok(hull)
}

/// `A` with zero columns appended up to `cols` (new generators that no
/// constraint involves).
fn zero_padded(a: ccg_core::faer::MatRef<'_, f64>, cols: usize) -> Mat<f64> {
    Mat::from_fn(
        a.nrows(),
        cols,
        |i, j| if j < a.ncols() { a[(i, j)] } else { 0.0 },
    )
}

/// The blocks of the columns `keep` (increasing) of `set`: ℓ∞ blocks keep
/// their selected columns, any other block must be kept whole (it is, since
/// only ℓ∞ columns are ever dropped or split off).
/// A block none of whose columns is kept is left out.
fn kept_blocks(set: &Ccg, keep: &[usize]) -> Vec<Block> {
    let mut out = Vec::new();
    for (blk, range) in set.block_ranges() {
        let count = keep.iter().filter(|j| range.contains(j)).count();
        if count == 0 {
            continue;
        }
        out.push(match blk {
            Block::Linf(_) => Block::Linf(count),
            other => other,
        });
    }
    out
}

/// `X` with every coupled point outside `keep` decoupled ([`decouple`])
/// and the coupled part `X_J` reduced to order `target` in its own
/// dimension (module docs), with the template directions
/// `directions(m)` for its `m` coupled points (in the coordinates of the
/// coupled points in increasing order, `2m` long each). The caller decides
/// when: for instance once [`joint_generators`] reaches twice the budget
/// `2 · target · |keep|`.
///
/// # Soundness
/// Decoupling is an outer bound ([`decouple`]); the split `X = X_J ⊕ Z` is
/// exact; [`reduce_outer`] returns an outer bound of `π_J X_J`, and `X_J` is
/// zero outside the coupled coordinates, so embedding the reduced set back
/// beside `Z` contains `X`.
///
/// # Errors
/// [`ReduceError::InvalidArgument`] for an odd dimension or a point of
/// `keep` out of range; the errors of [`decouple`] and [`reduce_outer`].
///
/// # Examples
/// ```
/// use ccg_core::Ccg;
/// use ccg_reduce::coupling::{coupled_points, reduce_coupled};
/// use ccg_reduce::nd::NdReduceOptions;
/// // Three points in the plane, all coupled by half-spaces on their sum.
/// let mut x = Ccg::interval(&[-1.0; 6], &[1.0; 6]).unwrap();
/// for k in 0..10 {
///     let t = k as f64;
///     x = x.minkowski_sum(&Ccg::ball_linf(&[0.0; 6], 0.05).unwrap()).unwrap();
///     x = x.intersect_halfspace(&[t.cos(), t.sin(), 1.0, 0.5, -t.sin(), 0.2], 2.0).unwrap();
/// }
/// let none = |_m: usize| Vec::new();
/// let y = reduce_coupled(&x, &[0, 2], 3, &NdReduceOptions::default(), none).unwrap();
/// // Point 1 is now a box beside the rest.
/// assert!(!coupled_points(&y).unwrap().contains(&1));
/// let d = [0.3, -0.2, 0.9, 0.1, 0.4, -0.7];
/// assert!(y.support(&d).unwrap().upper >= x.support(&d).unwrap().estimate - 1e-6);
/// ```
pub fn reduce_coupled(
    set: &Ccg,
    keep: &[usize],
    target: usize,
    options: &NdReduceOptions,
    directions: impl Fn(usize) -> Vec<Vec<f64>>,
) -> Result<Ccg> {
    let n_points = points_of(set, "reduce_coupled")?;
    if let Some(&m) = keep.iter().find(|&&m| m >= n_points) {
        return Err(invalid(
            "reduce_coupled",
            format!("point {m} out of range for {n_points} points"),
        ));
    }
    let stale: Vec<usize> = coupled_points(set)?
        .into_iter()
        .filter(|m| !keep.contains(m))
        .collect();
    let set = decouple_on(set, &stale, options.threads)?;
    let coupled = coupled_points(&set)?;
    if coupled.is_empty() {
        return Ok(set);
    }
    let sep = separable_rows(&set);
    let joint: Vec<usize> = (0..set.n_generators())
        .filter(|&j| sep[j].is_none())
        .collect();
    let coords: Vec<usize> = coupled.iter().flat_map(|&m| [2 * m, 2 * m + 1]).collect();
    let (g0, a0) = (set.g(), set.a());
    let gj = Mat::from_fn(coords.len(), joint.len(), |i, j| g0[(coords[i], joint[j])]);
    let aj = Mat::from_fn(a0.nrows(), joint.len(), |r, j| a0[(r, joint[j])]);
    let cj: Vec<f64> = coords.iter().map(|&i| set.c()[i]).collect();
    let part = Ccg::new(
        gj.as_ref(),
        &cj,
        aj.as_ref(),
        set.b(),
        &kept_blocks(&set, &joint),
    )?;
    let local = NdReduceOptions {
        template_directions: directions(coupled.len()),
        ..options.clone()
    };
    let reduced = reduce_outer(&part, target, &local)?;
    // Embed: the reduced part on the coupled coordinates, then `Z`.
    let n = set.dim();
    let separable: Vec<usize> = (0..set.n_generators())
        .filter(|&j| sep[j].is_some())
        .collect();
    let (gr, nr) = (reduced.g(), reduced.n_generators());
    let mut row_of = vec![None; n];
    for (k, &i) in coords.iter().enumerate() {
        row_of[i] = Some(k);
    }
    let total = nr + separable.len();
    let g = Mat::from_fn(n, total, |i, j| {
        if j < nr {
            row_of[i].map_or(0.0, |k| gr[(k, j)])
        } else {
            g0[(i, separable[j - nr])]
        }
    });
    let a = zero_padded(reduced.a(), total);
    let mut c = set.c().to_vec();
    for (k, &i) in coords.iter().enumerate() {
        c[i] = reduced.c()[k];
    }
    let mut blocks = reduced.blocks().to_vec();
    if !separable.is_empty() {
        blocks.push(Block::Linf(separable.len()));
    }
    Ok(Ccg::new(g.as_ref(), &c, a.as_ref(), reduced.b(), &blocks)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ccg_core::Containment;
    use ccg_core::testkit::{
        SOUNDNESS_REL_TOL, SUPPORT_REL_TOL, Witnessed, random_direction, random_witnessed,
        support_scale,
    };
    use proptest::prelude::*;
    use rand::rngs::StdRng;
    use rand::{RngExt, SeedableRng};

    /// A state of 4 planar points in ℝ⁸: a dense witnessed core plus a
    /// separable box on every coordinate, with members drawn from both.
    fn points_like(seed: u64, n_gens: usize, n_cons: usize) -> (Ccg, Vec<Vec<f64>>) {
        let mut rng = StdRng::seed_from_u64(seed);
        let w: Witnessed = random_witnessed(&mut rng, 8, n_gens, n_cons);
        let radius: Vec<f64> = (0..8).map(|_| rng.random_range(0.01..0.5)).collect();
        let lo: Vec<f64> = radius.iter().map(|r| -r).collect();
        let set = w
            .set
            .minkowski_sum(&Ccg::interval(&lo, &radius).unwrap())
            .unwrap();
        let members = w
            .sample_points(&mut rng, 12)
            .into_iter()
            .map(|p| {
                p.iter()
                    .zip(&radius)
                    .map(|(x, r)| x + r * rng.random_range(-1.0..=1.0))
                    .collect()
            })
            .collect();
        (set, members)
    }

    /// Two diagonal directions per point.
    pub(super) fn pair_directions(m: usize) -> Vec<Vec<f64>> {
        (0..m)
            .flat_map(|i| {
                [[1.0, 1.0], [1.0, -1.0]].map(|[a, b]| {
                    let mut d = vec![0.0; 2 * m];
                    d[2 * i] = a;
                    d[2 * i + 1] = b;
                    d
                })
            })
            .collect()
    }

    fn assert_members(set: &Ccg, members: &[Vec<f64>]) {
        for p in members {
            assert_ne!(
                set.contains_point(p).unwrap(),
                Containment::Outside,
                "member {p:?} lost"
            );
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        /// Merging a box into the separable columns is the exact Minkowski
        /// sum: members of the sum stay in, supports add, no column is added
        /// where one could be merged into.
        #[test]
        fn add_box_merged_is_the_minkowski_sum(seed in any::<u64>()) {
            let (set, members) = points_like(seed, 14, 4);
            let mut rng = StdRng::seed_from_u64(seed ^ 0x5eed);
            let centre: Vec<f64> = (0..8).map(|_| rng.random_range(-3.0..3.0)).collect();
            let radius: Vec<f64> = (0..8).map(|_| rng.random_range(0.0..0.3)).collect();
            let out = minkowski_sum_box_merged(&set, &centre, &radius).unwrap();
            prop_assert_eq!(out.n_generators(), set.n_generators());
            let moved: Vec<Vec<f64>> = members
                .iter()
                .map(|p| {
                    p.iter()
                        .zip(&centre)
                        .zip(&radius)
                        .map(|((x, c), r)| x + c + r * rng.random_range(-1.0..=1.0))
                        .collect()
                })
                .collect();
            assert_members(&out, &moved);
            for _ in 0..4 {
                let d = random_direction(&mut rng, 8);
                // h_{X ⊕ B}(d) = h_X(d) + dᵀm + Σ|dᵢ| rᵢ: the merged set's
                // certified value never lies below a member of the sum, and
                // agrees with the sum of the parts' certified values to the
                // solver's gaps.
                let base = set.support(&d).unwrap();
                let shift = d.iter().zip(&centre).map(|(a, b)| a * b).sum::<f64>()
                    + d.iter().zip(&radius).map(|(a, b)| a.abs() * b).sum::<f64>();
                let got = out.support(&d).unwrap().upper;
                let scale = support_scale(&out, &d);
                let best = moved
                    .iter()
                    .map(|p| p.iter().zip(&d).map(|(a, b)| a * b).sum::<f64>())
                    .fold(f64::NEG_INFINITY, f64::max);
                prop_assert!(got >= best - SOUNDNESS_REL_TOL * scale, "{got} below {best}");
                let expect = base.upper + shift;
                prop_assert!((got - expect).abs() <= SUPPORT_REL_TOL * scale, "{got} vs {expect}");
            }
        }

        /// Decoupling keeps every member, leaves the point separable, and
        /// its interval hull is the one it had.
        #[test]
        fn decouple_is_an_outer_bound(seed in any::<u64>(), m in 0usize..4) {
            let (set, members) = points_like(seed, 16, 5);
            let out = decouple(&set, &[m]).unwrap();
            assert_members(&out, &members);
            prop_assert!(!coupled_points(&out).unwrap().contains(&m));
            let before = set.project(&[2 * m, 2 * m + 1]).unwrap().interval_hull().unwrap();
            let after = out.project(&[2 * m, 2 * m + 1]).unwrap().interval_hull().unwrap();
            for a in 0..2 {
                prop_assert!(after.lo[a] <= before.lo[a] && after.hi[a] >= before.hi[a]);
                let width = before.hi[a] - before.lo[a];
                prop_assert!(after.hi[a] - after.lo[a] <= width * (1.0 + 1e-6) + 1e-9);
            }
        }

        /// The windowed reduction keeps every member, couples only the
        /// window, and meets the window's budget.
        #[test]
        fn reduce_windowed_is_an_outer_bound(seed in any::<u64>()) {
            let (set, members) = points_like(seed, 40, 10);
            let window = [1usize, 2];
            let options = NdReduceOptions::default();
            let dirs = |m: usize| crate::coupling::tests::pair_directions(m);
            let out = reduce_coupled(&set, &window, 2, &options, dirs).unwrap();
            assert_members(&out, &members);
            for v in coupled_points(&out).unwrap() {
                prop_assert!(window.contains(&v), "point {v} still coupled");
            }
            prop_assert!(joint_generators(&out) <= 2 * 2 * window.len());
        }
    }

    /// The hulls on two threads give the same set bit for bit.
    #[test]
    fn decoupling_on_threads_is_bit_identical() {
        let (set, _) = points_like(5, 24, 7);
        let one = decouple(&set, &[0, 2, 3]).unwrap();
        assert_eq!(decouple_on(&set, &[0, 2, 3], 2).unwrap(), one);
        assert_eq!(decouple_on(&set, &[0, 2, 3], 5).unwrap(), one);
    }

    #[test]
    fn bad_input_is_an_error() {
        let odd = Ccg::interval(&[0.0; 3], &[1.0; 3]).unwrap();
        assert!(coupled_points(&odd).is_err());
        let (set, _) = points_like(3, 12, 3);
        assert!(minkowski_sum_box_merged(&set, &[0.0; 7], &[0.0; 8]).is_err());
        assert!(minkowski_sum_box_merged(&set, &[0.0; 8], &[-1.0; 8]).is_err());
        assert!(minkowski_sum_box_merged(&set, &[f64::NAN; 8], &[0.0; 8]).is_err());
        assert!(decouple(&set, &[4]).is_err());
        let dirs = |m: usize| vec![vec![1.0; 2 * m]];
        assert!(reduce_coupled(&set, &[9], 2, &NdReduceOptions::default(), dirs).is_err());
    }
}
