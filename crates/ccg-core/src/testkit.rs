//! Proptest strategies, witnesses and oracles for soundness tests (feature `testkit`).
//!
//! # Non-empty random sets with known members
//! A random CCG is only useful in a soundness test if some of its points are
//! known *for certain*. The generators here never guess: they draw the
//! generator coefficients first and build the set around them.
//!
//! 1. Draw the block layout (mixed [`Block::Linf`], [`Block::L2`],
//!    [`Block::L1`]), a dense `G`, `c` and a dense `A`.
//! 2. Draw `ξ₀` strictly inside the block product (each block norm
//!    `≤` [`WITNESS_NORM`]) and set `b = Aξ₀`: the set is non-empty by
//!    construction and `Gξ₀ + c` is a member.
//! 3. Walk from `ξ₀` along random directions of the null space of `A`, staying
//!    inside the blocks (norm `≤` [`WALK_NORM`]): more members.
//!
//! The coefficient vectors are kept as *witnesses* in a [`Witnessed`] set.
//! Convex combinations of witnesses are witnesses (the feasible set
//! `{ξ ∈ C : Aξ = b}` is convex), and every operation maps witnesses exactly:
//! `Rz` for a linear map, `z + w` for a Minkowski sum, `(z, y)` for a product,
//! `(ξ_z, s)` with the slack `s = k − hᵀz ≥ 0` for a half-space, and for an
//! intersection `Z ∩_R Y` the partner `Y` is built *through* the points `Rz_i`
//! ([`Witnessed::partner_through`]), so every witness of `Z` survives.
//!
//! Witnesses satisfy `Aξ = b` up to floating-point rounding only (`b` itself
//! is rounded), hence the small [`SOUNDNESS_REL_TOL`] in comparisons.
//!
//! Random sets have at least `n + n_c` generators (`n_g − n_c ≥ n`), so they
//! are full-dimensional for generic data and membership of a rounded member
//! point is well posed.
//!
//! # Strategies and seeds
//! The proptest strategies draw the *structure* (dimension, numbers of
//! generators and constraints) with proptest, so it shrinks, and the numbers
//! from a `u64` seed through [`rand::rngs::StdRng`]; failing seeds are
//! recorded by proptest as usual. [`random_witnessed`] and
//! [`dense_random_ccg`] expose the same generator for fixed-seed use
//! (benchmarks).

use faer::{Mat, MatRef};
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, RngExt, SeedableRng};

use crate::{Block, Ccg, Containment, SupportBound};

/// Relative tolerance of the support identities (`h_{RZ}(d) = h_Z(Rᵀd)`,
/// `h_{Z⊕W} = h_Z + h_W`, …) between two certified values, relative to
/// [`support_scale`]. Both sides are upper bounds within their certified
/// duality gaps of the same exact value.
pub const SUPPORT_REL_TOL: f64 = 1e-5;

/// Largest accepted `upper − estimate` of a [`crate::Certificate::Dual`]
/// support value, relative to [`support_scale`]: how *tight* a certified
/// bound must be (soundness is [`SOUNDNESS_REL_TOL`]'s business). The solver
/// runs without iterative refinement (see `solve::settings`) and polishes a
/// query only when its gap exceeds `1e-6` of a slightly smaller scale, so
/// gaps up to about that are normal; `1e-5` leaves a margin and still catches
/// a certificate that is loose by design.
pub const DUAL_GAP_REL_TOL: f64 = 1e-5;

/// Rounding slack, relative to [`support_scale`], when a certified upper bound
/// is compared with a value that lies below the exact support in exact
/// arithmetic (a member's `dᵀx`, a closed form). Witness points are exact
/// members only up to the rounding of `b = Aξ₀` and of `Gξ + c`, which is far
/// below this; a solver's unchecked primal value would typically violate it.
pub const SOUNDNESS_REL_TOL: f64 = 1e-10;

/// Block norm of the base witness `ξ₀` (strictly inside the unit balls, so
/// membership has a scale margin of at least `1 − WITNESS_NORM`).
pub const WITNESS_NORM: f64 = 0.9;

/// Largest block norm reached by the null-space walk from `ξ₀`.
pub const WALK_NORM: f64 = 0.95;

/// Largest block size drawn by the random generator.
pub const MAX_BLOCK_SIZE: usize = 5;

/// A CCG together with generator coefficients `ξ` known to be feasible
/// (`ξ ∈ C`, `Aξ = b` up to rounding), so that `Gξ + c` are members.
#[derive(Debug, Clone)]
pub struct Witnessed {
    /// The set.
    pub set: Ccg,
    /// Feasible generator coefficients (each of length `n_g`), at least one.
    pub witnesses: Vec<Vec<f64>>,
}

// ----------------------------------------------------------------------
// Small linear algebra helpers
// ----------------------------------------------------------------------

/// `dᵀx`.
pub fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}

fn mat_vec(m: MatRef<'_, f64>, x: &[f64]) -> Vec<f64> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)] * x[j]).sum())
        .collect()
}

fn mat_t_vec(m: MatRef<'_, f64>, x: &[f64]) -> Vec<f64> {
    (0..m.ncols())
        .map(|j| (0..m.nrows()).map(|i| m[(i, j)] * x[i]).sum())
        .collect()
}

/// `Rᵀd` for a matrix `R` and a vector `d` of length `R.nrows()`.
pub fn transpose_apply(r: MatRef<'_, f64>, d: &[f64]) -> Vec<f64> {
    mat_t_vec(r, d)
}

fn block_norm(blk: Block, x: &[f64]) -> f64 {
    match blk {
        Block::Linf(_) => x.iter().fold(0.0_f64, |m, v| m.max(v.abs())),
        Block::L2(_) => x.iter().map(|v| v * v).sum::<f64>().sqrt(),
        Block::L1(_) => x.iter().map(|v| v.abs()).sum(),
        // Distance outside the cone/orthant, shifted so that 0 means "inside".
        Block::NonNegative(_) => x.iter().fold(0.0_f64, |m, v| m.max(-v)),
        Block::SecondOrderCone(_) => match x.split_first() {
            Some((t, rest)) => (rest.iter().map(|v| v * v).sum::<f64>().sqrt() - t).max(0.0),
            None => 0.0,
        },
    }
}

/// How far `ξ` is from being a feasible coefficient vector of `set`: the
/// largest of `‖Aξ − b‖_∞`, the excess of each ball block's norm over 1 and
/// each cone block's distance outside its cone. `0` (up to rounding) for a
/// witness.
pub fn infeasibility(set: &Ccg, xi: &[f64]) -> f64 {
    assert_eq!(xi.len(), set.n_generators(), "infeasibility: wrong length");
    let res = mat_vec(set.a(), xi);
    let mut worst = res
        .iter()
        .zip(set.b())
        .fold(0.0_f64, |m, (r, b)| m.max((r - b).abs()));
    for (blk, range) in set.block_ranges() {
        let v = block_norm(blk, &xi[range]);
        let excess = if blk.is_ball() { v - 1.0 } else { v };
        worst = worst.max(excess);
    }
    worst
}

/// Scale of the support value of `set` in direction `d`:
/// `1 + Σ_i |d_i c_i| + Σ_ij |d_i G_ij|`. It bounds `|h(d)|` for sets with
/// ball blocks and the magnitude of every rounding error involved, so
/// tolerances are taken relative to it.
pub fn support_scale(set: &Ccg, d: &[f64]) -> f64 {
    let g = set.g();
    let mut s = 1.0;
    for i in 0..set.dim() {
        s += (d[i] * set.c()[i]).abs();
        for j in 0..set.n_generators() {
            s += (d[i] * g[(i, j)]).abs();
        }
    }
    s
}

// ----------------------------------------------------------------------
// Oracles
// ----------------------------------------------------------------------

/// Closed-form support of the zonotope `{Gξ + c : ‖ξ‖_∞ ≤ 1}`: `dᵀc + ‖Gᵀd‖₁`.
pub fn box_support(g: MatRef<'_, f64>, c: &[f64], d: &[f64]) -> f64 {
    dot(d, c) + mat_t_vec(g, d).iter().map(|v| v.abs()).sum::<f64>()
}

/// Closed-form support of the ellipsoid `{Gξ + c : ‖ξ‖₂ ≤ 1}`: `dᵀc + ‖Gᵀd‖₂`.
pub fn ellipsoid_support(g: MatRef<'_, f64>, c: &[f64], d: &[f64]) -> f64 {
    dot(d, c) + mat_t_vec(g, d).iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Closed-form support of a set *without constraints* whose blocks are all
/// balls: `dᵀc + Σ_j ‖G_jᵀd‖_*` (dual norms). `None` if the set has
/// constraints or cone blocks.
pub fn unconstrained_support(set: &Ccg, d: &[f64]) -> Option<f64> {
    if set.n_constraints() > 0 || !set.has_bounded_generators() {
        return None;
    }
    let y = mat_t_vec(set.g(), d);
    let mut h = dot(d, set.c());
    for (blk, range) in set.block_ranges() {
        let y = &y[range];
        h += match blk {
            Block::Linf(_) => y.iter().map(|v| v.abs()).sum::<f64>(),
            Block::L2(_) => y.iter().map(|v| v * v).sum::<f64>().sqrt(),
            _ => y.iter().fold(0.0_f64, |m, v| m.max(v.abs())),
        };
    }
    Some(h)
}

/// Closed-form interval hull `c ± Σ_j |G_ij|` of a set whose blocks are all
/// unit balls (each ball lies in the unit cube, so this box contains the set,
/// constrained or not). Returns `(lo, hi)`.
pub fn generator_box(set: &Ccg) -> (Vec<f64>, Vec<f64>) {
    let g = set.g();
    let r: Vec<f64> = (0..set.dim())
        .map(|i| (0..set.n_generators()).map(|j| g[(i, j)].abs()).sum())
        .collect();
    let lo = set.c().iter().zip(&r).map(|(c, r)| c - r).collect();
    let hi = set.c().iter().zip(&r).map(|(c, r)| c + r).collect();
    (lo, hi)
}

/// Largest `dᵀx` over the points: a lower bound of the support when the points
/// are members.
pub fn sampled_max(points: &[Vec<f64>], d: &[f64]) -> f64 {
    points
        .iter()
        .map(|p| dot(d, p))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Checks a certified support value against known members: `upper ≥ dᵀx − tol`
/// for every point (the soundness property) and, for a
/// [`crate::Certificate::Dual`] value, `upper − estimate ≤ DUAL_GAP_REL_TOL·scale`.
///
/// # Errors
/// A message naming the violated property.
pub fn check_support_bound(
    set: &Ccg,
    d: &[f64],
    bound: &SupportBound,
    members: &[Vec<f64>],
) -> Result<(), String> {
    let scale = support_scale(set, d);
    let best = sampled_max(members, d);
    if bound.upper.is_nan() || bound.upper < best - SOUNDNESS_REL_TOL * scale {
        return Err(format!(
            "certified upper {} below a member's value {best} (scale {scale}, d = {d:?})",
            bound.upper
        ));
    }
    if bound.certificate == crate::Certificate::Dual
        && bound.upper - bound.estimate > DUAL_GAP_REL_TOL * scale
    {
        return Err(format!(
            "dual certificate with gap {} > {} (upper {}, estimate {})",
            bound.upper - bound.estimate,
            DUAL_GAP_REL_TOL * scale,
            bound.upper,
            bound.estimate
        ));
    }
    Ok(())
}

/// Checks that `contains_point` never reports a member as
/// [`Containment::Outside`].
///
/// # Errors
/// A message with the point and the answer.
pub fn check_members_not_outside(set: &Ccg, members: &[Vec<f64>]) -> Result<(), String> {
    for p in members {
        match set.contains_point(p) {
            Ok(Containment::Outside) => {
                return Err(format!("member {p:?} reported Outside"));
            }
            Ok(_) => {}
            Err(e) => return Err(format!("contains_point({p:?}) failed: {e}")),
        }
    }
    Ok(())
}

/// Checks that the interval hull contains every member (up to
/// [`SOUNDNESS_REL_TOL`] per coordinate).
///
/// # Errors
/// A message naming the coordinate.
pub fn check_hull_contains(set: &Ccg, members: &[Vec<f64>]) -> Result<(), String> {
    let hull = set
        .interval_hull()
        .map_err(|e| format!("interval_hull failed: {e}"))?;
    let mut e = vec![0.0; set.dim()];
    for i in 0..set.dim() {
        e[i] = 1.0;
        let tol = SOUNDNESS_REL_TOL * support_scale(set, &e);
        e[i] = 0.0;
        for p in members {
            if p[i] < hull.lo[i] - tol || p[i] > hull.hi[i] + tol {
                return Err(format!(
                    "member coordinate {i} = {} outside hull [{}, {}]",
                    p[i], hull.lo[i], hull.hi[i]
                ));
            }
        }
    }
    Ok(())
}

// ----------------------------------------------------------------------
// Random generation
// ----------------------------------------------------------------------

fn random_block<R: Rng + ?Sized>(rng: &mut R, k: usize) -> Block {
    match rng.random_range(0..3u8) {
        0 => Block::Linf(k),
        1 => Block::L2(k),
        _ => Block::L1(k),
    }
}

/// A point of the block with norm `radius` (0 ≤ radius ≤ 1), random direction.
fn point_in_block<R: Rng + ?Sized>(rng: &mut R, blk: Block, radius: f64) -> Vec<f64> {
    let k = blk.size();
    let v: Vec<f64> = (0..k).map(|_| rng.random_range(-1.0..1.0)).collect();
    let norm = block_norm(blk, &v);
    if norm == 0.0 {
        return vec![0.0; k];
    }
    v.iter().map(|x| x * radius / norm).collect()
}

/// Orthonormal basis of the row space of `a` (modified Gram–Schmidt, twice).
fn row_basis(a: MatRef<'_, f64>) -> Vec<Vec<f64>> {
    let mut q: Vec<Vec<f64>> = Vec::new();
    for i in 0..a.nrows() {
        let mut v: Vec<f64> = (0..a.ncols()).map(|j| a[(i, j)]).collect();
        let norm0 = dot(&v, &v).sqrt();
        for _ in 0..2 {
            for u in &q {
                let p = dot(u, &v);
                v.iter_mut().zip(u).for_each(|(x, y)| *x -= p * y);
            }
        }
        let norm = dot(&v, &v).sqrt();
        if norm > 1e-10 * norm0.max(1e-300) {
            q.push(v.iter().map(|x| x / norm).collect());
        }
    }
    q
}

/// Largest `s ≥ 0` with `‖x + s·δ‖ ≤ limit` for one block (bisection; `x` is
/// inside with `‖x‖ < limit`).
fn max_step(blk: Block, x: &[f64], delta: &[f64], limit: f64) -> f64 {
    let dn = block_norm(blk, delta);
    if dn == 0.0 {
        return f64::INFINITY;
    }
    let at = |s: f64| {
        let y: Vec<f64> = x.iter().zip(delta).map(|(a, b)| a + s * b).collect();
        block_norm(blk, &y)
    };
    let (mut lo, mut hi) = (0.0, (limit + block_norm(blk, x)) / dn);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if at(mid) <= limit { lo = mid } else { hi = mid }
    }
    lo
}

/// A random non-empty CCG with `dim` rows, `n_gens` generators in mixed
/// `Linf`/`L2`/`L1` blocks (sizes `1..=MAX_BLOCK_SIZE`), `n_cons` dense
/// constraints (clamped to `n_gens`) and known witnesses: `ξ₀` and up to 8
/// null-space walks from it.
///
/// `G` entries are uniform in `±s` with a random scale `s ∈ [0.1, 10]`, `c` in
/// `±5`, `A` in `±1`.
pub fn random_witnessed<R: Rng + ?Sized>(
    rng: &mut R,
    dim: usize,
    n_gens: usize,
    n_cons: usize,
) -> Witnessed {
    let n_cons = n_cons.min(n_gens);
    let mut blocks = Vec::new();
    let mut left = n_gens;
    while left > 0 {
        let k = rng.random_range(1..=left.min(MAX_BLOCK_SIZE));
        blocks.push(random_block(rng, k));
        left -= k;
    }
    let scale = 10f64.powf(rng.random_range(-1.0..1.0));
    let g = Mat::from_fn(dim, n_gens, |_, _| scale * rng.random_range(-1.0..1.0));
    let c: Vec<f64> = (0..dim).map(|_| rng.random_range(-5.0..5.0)).collect();
    let a = Mat::from_fn(n_cons, n_gens, |_, _| rng.random_range(-1.0..1.0));

    let mut xi0 = Vec::with_capacity(n_gens);
    for &blk in &blocks {
        let r = rng.random_range(0.0..WITNESS_NORM);
        xi0.extend(point_in_block(rng, blk, r));
    }
    let b = mat_vec(a.as_ref(), &xi0);
    let set = Ccg::new(g.as_ref(), &c, a.as_ref(), &b, &blocks)
        .expect("random_witnessed: consistent data");

    let mut witnesses = vec![xi0.clone()];
    let basis = row_basis(a.as_ref());
    let walks = rng.random_range(1..=4usize);
    for _ in 0..walks {
        let mut delta: Vec<f64> = (0..n_gens).map(|_| rng.random_range(-1.0..1.0)).collect();
        for _ in 0..2 {
            for u in &basis {
                let p = dot(u, &delta);
                delta.iter_mut().zip(u).for_each(|(x, y)| *x -= p * y);
            }
        }
        if dot(&delta, &delta).sqrt() < 1e-9 {
            continue;
        }
        for sign in [1.0, -1.0] {
            let dir: Vec<f64> = delta.iter().map(|v| sign * v).collect();
            let mut step = f64::INFINITY;
            let mut start = 0;
            for &blk in &blocks {
                let r = start..start + blk.size();
                step = step.min(max_step(blk, &xi0[r.clone()], &dir[r], WALK_NORM));
                start += blk.size();
            }
            if !step.is_finite() {
                continue;
            }
            let s = step * rng.random_range(0.3..1.0);
            witnesses.push(xi0.iter().zip(&dir).map(|(x, d)| x + s * d).collect());
        }
    }
    Witnessed { set, witnesses }
}

/// A dense random non-empty CCG of mixed blocks from a fixed seed (the input
/// of the benchmarks): [`random_witnessed`] without the witnesses.
pub fn dense_random_ccg(dim: usize, n_gens: usize, n_cons: usize, seed: u64) -> Ccg {
    random_witnessed(&mut StdRng::seed_from_u64(seed), dim, n_gens, n_cons).set
}

/// A random direction of length `dim` with entries in `±1` (never zero).
pub fn random_direction<R: Rng + ?Sized>(rng: &mut R, dim: usize) -> Vec<f64> {
    loop {
        let d: Vec<f64> = (0..dim).map(|_| rng.random_range(-1.0..1.0)).collect();
        if dim == 0 || d.iter().any(|v| v.abs() > 1e-3) {
            return d;
        }
    }
}

/// A random `rows × cols` matrix with entries in `±1`.
pub fn random_matrix<R: Rng + ?Sized>(rng: &mut R, rows: usize, cols: usize) -> Mat<f64> {
    Mat::from_fn(rows, cols, |_, _| rng.random_range(-1.0..1.0))
}

// ----------------------------------------------------------------------
// Strategies
// ----------------------------------------------------------------------

/// Random non-empty witnessed CCGs of dimension `dim` with at most
/// `max(max_gens, dim)` generators and at most `max_cons` constraints, always
/// with `n_g − n_c ≥ dim`.
pub fn arb_witnessed_dim(
    dim: usize,
    max_gens: usize,
    max_cons: usize,
) -> impl Strategy<Value = Witnessed> {
    let max_gens = max_gens.max(dim).max(1);
    (dim.max(1)..=max_gens)
        .prop_flat_map(move |ng| (Just(ng), 0..=max_cons.min(ng - dim), any::<u64>()))
        .prop_map(move |(ng, nc, seed)| {
            random_witnessed(&mut StdRng::seed_from_u64(seed), dim, ng, nc)
        })
}

/// Random non-empty witnessed CCGs of dimension `1..=max_dim`; see
/// [`arb_witnessed_dim`].
pub fn arb_witnessed(
    max_dim: usize,
    max_gens: usize,
    max_cons: usize,
) -> impl Strategy<Value = Witnessed> {
    (1..=max_dim.max(1)).prop_flat_map(move |n| arb_witnessed_dim(n, max_gens, max_cons))
}

/// Random non-empty CCGs of mixed `Linf`/`L2`/`L1` blocks (dimension
/// `1..=max_dim`, up to `max_gens` generators and `max_cons` dense
/// constraints): [`arb_witnessed`] without the witnesses.
pub fn arb_ccg(max_dim: usize, max_gens: usize, max_cons: usize) -> impl Strategy<Value = Ccg> {
    arb_witnessed(max_dim, max_gens, max_cons).prop_map(|w| w.set)
}

/// Random directions of length `dim`: a coordinate axis (either sign) or
/// entries uniform in `±1`; never the zero vector.
pub fn arb_direction(dim: usize) -> impl Strategy<Value = Vec<f64>> {
    let axis = (0..dim.max(1), any::<bool>()).prop_map(move |(i, neg)| {
        let mut d = vec![0.0; dim];
        if dim > 0 {
            d[i] = if neg { -1.0 } else { 1.0 };
        }
        d
    });
    let dense = proptest::collection::vec(-1.0..1.0f64, dim).prop_map(move |mut d| {
        if dim > 0 && d.iter().all(|v| v.abs() < 1e-3) {
            d[0] = 1.0;
        }
        d
    });
    prop_oneof![1 => axis, 3 => dense]
}

/// Random `rows × cols` matrices with entries in `±1`.
pub fn arb_matrix(rows: usize, cols: usize) -> impl Strategy<Value = Mat<f64>> {
    proptest::collection::vec(-1.0..1.0f64, rows * cols)
        .prop_map(move |v| Mat::from_fn(rows, cols, |i, j| v[i * cols + j]))
}

// ----------------------------------------------------------------------
// Witnessed sets through the operations
// ----------------------------------------------------------------------

/// `k` members of `w.set`; see [`Witnessed::sample_points`].
pub fn sample_points<R: Rng + ?Sized>(w: &Witnessed, rng: &mut R, k: usize) -> Vec<Vec<f64>> {
    w.sample_points(rng, k)
}

fn cycle_pairs(a: &[Vec<f64>], b: &[Vec<f64>]) -> Vec<Vec<f64>> {
    (0..a.len().max(b.len()))
        .map(|i| [a[i % a.len()].as_slice(), b[i % b.len()].as_slice()].concat())
        .collect()
}

impl Witnessed {
    /// The member `Gξ + c` of a coefficient vector.
    pub fn point_of(&self, xi: &[f64]) -> Vec<f64> {
        let mut p = mat_vec(self.set.g(), xi);
        p.iter_mut().zip(self.set.c()).for_each(|(p, c)| *p += c);
        p
    }

    /// The members `Gξ_i + c` of the witnesses.
    pub fn points(&self) -> Vec<Vec<f64>> {
        self.witnesses.iter().map(|x| self.point_of(x)).collect()
    }

    /// `k` random feasible coefficient vectors: random convex combinations of
    /// the witnesses (a third of them single witnesses). Certain members, by
    /// convexity of `{ξ ∈ C : Aξ = b}`.
    pub fn sample_xis<R: Rng + ?Sized>(&self, rng: &mut R, k: usize) -> Vec<Vec<f64>> {
        let m = self.witnesses.len();
        (0..k)
            .map(|_| {
                if m == 1 || rng.random_range(0..3u8) == 0 {
                    return self.witnesses[rng.random_range(0..m)].clone();
                }
                let w: Vec<f64> = (0..m).map(|_| rng.random_range(0.0..1.0)).collect();
                let total: f64 = w.iter().sum::<f64>().max(1e-12);
                let mut xi = vec![0.0; self.set.n_generators()];
                for (wi, x) in w.iter().zip(&self.witnesses) {
                    xi.iter_mut().zip(x).for_each(|(a, b)| *a += wi / total * b);
                }
                xi
            })
            .collect()
    }

    /// `k` points certainly in the set (see [`Witnessed::sample_xis`]).
    pub fn sample_points<R: Rng + ?Sized>(&self, rng: &mut R, k: usize) -> Vec<Vec<f64>> {
        self.sample_xis(rng, k)
            .iter()
            .map(|x| self.point_of(x))
            .collect()
    }

    /// Largest [`infeasibility`] over the witnesses (a self-check of the kit).
    pub fn max_infeasibility(&self) -> f64 {
        self.witnesses
            .iter()
            .map(|x| infeasibility(&self.set, x))
            .fold(0.0, f64::max)
    }

    /// `RZ`; witnesses unchanged.
    ///
    /// # Panics
    /// If the operation fails (wrong sizes): the kit is for valid inputs.
    pub fn linear_map(&self, r: MatRef<'_, f64>) -> Witnessed {
        Witnessed {
            set: self.set.linear_map(r).expect("linear_map"),
            witnesses: self.witnesses.clone(),
        }
    }

    /// `RZ + t`; witnesses unchanged.
    ///
    /// # Panics
    /// If the operation fails.
    pub fn affine_map(&self, r: MatRef<'_, f64>, t: &[f64]) -> Witnessed {
        Witnessed {
            set: self.set.affine_map(r, t).expect("affine_map"),
            witnesses: self.witnesses.clone(),
        }
    }

    /// `Z + t`; witnesses unchanged.
    ///
    /// # Panics
    /// If the operation fails.
    pub fn translate(&self, t: &[f64]) -> Witnessed {
        Witnessed {
            set: self.set.translate(t).expect("translate"),
            witnesses: self.witnesses.clone(),
        }
    }

    /// Projection onto `coords`; witnesses unchanged.
    ///
    /// # Panics
    /// If the operation fails.
    pub fn project(&self, coords: &[usize]) -> Witnessed {
        Witnessed {
            set: self.set.project(coords).expect("project"),
            witnesses: self.witnesses.clone(),
        }
    }

    /// `Z ⊕ W`; witnesses `(ξ_z, ξ_w)` pairing the two lists cyclically.
    ///
    /// # Panics
    /// If the dimensions differ.
    pub fn minkowski_sum(&self, other: &Witnessed) -> Witnessed {
        Witnessed {
            set: self.set.minkowski_sum(&other.set).expect("minkowski_sum"),
            witnesses: cycle_pairs(&self.witnesses, &other.witnesses),
        }
    }

    /// `Z × Y`; witnesses `(ξ_z, ξ_y)` pairing the two lists cyclically.
    pub fn cartesian_product(&self, other: &Witnessed) -> Witnessed {
        Witnessed {
            set: self.set.cartesian_product(&other.set),
            witnesses: cycle_pairs(&self.witnesses, &other.witnesses),
        }
    }

    /// `Z ∩ {x : hᵀx ≤ k}` with `k = max_i hᵀz_i + margin` over the witness
    /// points (so every witness survives with slack `≥ margin`). Returns the
    /// set and `k`.
    ///
    /// # Panics
    /// If the operation fails (`h` zero, wrong length) or `margin < 0`.
    pub fn intersect_halfspace(&self, h: &[f64], margin: f64) -> (Witnessed, f64) {
        assert!(margin >= 0.0, "intersect_halfspace: negative margin");
        let pts = self.points();
        let k = sampled_max(&pts, h) + margin;
        let set = self
            .set
            .intersect_halfspace(h, k)
            .expect("intersect_halfspace");
        let witnesses = self
            .witnesses
            .iter()
            .zip(&pts)
            .map(|(x, p)| {
                let mut x = x.clone();
                x.push(k - dot(h, p));
                x
            })
            .collect();
        (Witnessed { set, witnesses }, k)
    }

    /// A partner `Y ⊂ ℝ^m` for [`Witnessed::intersect_mapped`] that contains
    /// `Rz_i` for every witness point `z_i` of `self`, with its `i`-th witness
    /// mapping to `Rz_i`:
    ///
    /// `Y = P ⊕ (s·W − s·w₀)`, where `P` is the zonotope with centre `Rz₀` and
    /// generators `2(Rz_i − Rz₀)` (so `Rz_i` has coefficient `½e_i`), `W` is
    /// any witnessed set of dimension `m` with first witness point `w₀`, and
    /// `s = shrink` scales it (small `s`: a tight partner that cuts `Z`).
    ///
    /// # Panics
    /// If `R` is not `m × n` or `w` is not `m`-dimensional.
    pub fn partner_through(&self, r: MatRef<'_, f64>, w: &Witnessed, shrink: f64) -> Witnessed {
        let m = r.nrows();
        assert_eq!(w.set.dim(), m, "partner_through: dim of W");
        let rz: Vec<Vec<f64>> = self.points().iter().map(|z| mat_vec(r, z)).collect();
        let k = rz.len();
        let gp = Mat::from_fn(m, k - 1, |i, j| 2.0 * (rz[j + 1][i] - rz[0][i]));
        let p = Ccg::zonotope(gp.as_ref(), &rz[0]).expect("partner zonotope");
        let w0 = w.point_of(&w.witnesses[0]);
        let eye = Mat::<f64>::identity(m, m).as_ref() * faer::Scale(shrink);
        let t: Vec<f64> = w0.iter().map(|v| -shrink * v).collect();
        let ws = w.set.affine_map(eye.as_ref(), &t).expect("partner shift");
        let set = p.minkowski_sum(&ws).expect("partner sum");
        let witnesses = (0..k)
            .map(|i| {
                let mut x = vec![0.0; k - 1];
                if i > 0 {
                    x[i - 1] = 0.5;
                }
                x.extend_from_slice(&w.witnesses[0]);
                x
            })
            .collect();
        Witnessed { set, witnesses }
    }

    /// `Z ∩_R Y`; witnesses `(ξ_{z,i}, ξ_{y,i})`, which requires the `i`-th
    /// witness of `y` to map to `R` times the `i`-th witness point of `self`
    /// (as built by [`Witnessed::partner_through`]).
    ///
    /// # Panics
    /// If the operation fails.
    pub fn intersect_mapped(&self, r: MatRef<'_, f64>, y: &Witnessed) -> Witnessed {
        Witnessed {
            set: self
                .set
                .intersect_mapped(r, &y.set)
                .expect("intersect_mapped"),
            witnesses: self
                .witnesses
                .iter()
                .zip(&y.witnesses)
                .map(|(a, b)| [a.as_slice(), b.as_slice()].concat())
                .collect(),
        }
    }

    /// `Z ∩ Y` (`R = I`), with the same requirement on `y` as
    /// [`Witnessed::intersect_mapped`].
    ///
    /// # Panics
    /// If the operation fails.
    pub fn intersect(&self, y: &Witnessed) -> Witnessed {
        Witnessed {
            set: self.set.intersect(&y.set).expect("intersect"),
            witnesses: self
                .witnesses
                .iter()
                .zip(&y.witnesses)
                .map(|(a, b)| [a.as_slice(), b.as_slice()].concat())
                .collect(),
        }
    }

    /// The same set with `extra` trivial generator columns (zero in `G` and
    /// `A`, appended as one block of a random ball kind) and one `0 = 0` row:
    /// input for [`Ccg::drop_trivial`]. Witnesses get zero coefficients.
    pub fn pad_trivial<R: Rng + ?Sized>(&self, rng: &mut R, extra: usize) -> Witnessed {
        let s = &self.set;
        let (n, ng, nc) = (s.dim(), s.n_generators(), s.n_constraints());
        let g = Mat::from_fn(
            n,
            ng + extra,
            |i, j| if j < ng { s.g()[(i, j)] } else { 0.0 },
        );
        let a = Mat::from_fn(nc + 1, ng + extra, |i, j| {
            if i < nc && j < ng { s.a()[(i, j)] } else { 0.0 }
        });
        let mut b = s.b().to_vec();
        b.push(0.0);
        let mut blocks = s.blocks().to_vec();
        blocks.push(random_block(rng, extra));
        let set = Ccg::new(g.as_ref(), s.c(), a.as_ref(), &b, &blocks).expect("pad_trivial");
        let witnesses = self
            .witnesses
            .iter()
            .map(|x| {
                let mut x = x.clone();
                x.resize(ng + extra, 0.0);
                x
            })
            .collect();
        Witnessed { set, witnesses }
    }

    /// [`Ccg::drop_trivial`]; witnesses lose the dropped coordinates (the
    /// columns zero in both `G` and `A`, outside second-order-cone blocks).
    pub fn drop_trivial(&self) -> Witnessed {
        let s = &self.set;
        let zero_col = |j: usize| {
            (0..s.dim()).all(|i| s.g()[(i, j)] == 0.0)
                && (0..s.n_constraints()).all(|i| s.a()[(i, j)] == 0.0)
        };
        let mut keep = vec![true; s.n_generators()];
        for (blk, range) in s.block_ranges() {
            if !matches!(blk, Block::SecondOrderCone(_)) {
                for j in range {
                    keep[j] = !zero_col(j);
                }
            }
        }
        let witnesses = self
            .witnesses
            .iter()
            .map(|x| {
                x.iter()
                    .zip(&keep)
                    .filter(|(_, k)| **k)
                    .map(|(v, _)| *v)
                    .collect()
            })
            .collect();
        Witnessed {
            set: s.drop_trivial(),
            witnesses,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn random_sets_have_feasible_witnesses() {
        let mut rng = StdRng::seed_from_u64(7);
        for _ in 0..50 {
            let n = rng.random_range(1..=8);
            let ng = rng.random_range(n..=30);
            let nc = rng.random_range(0..=ng - n);
            let w = random_witnessed(&mut rng, n, ng, nc);
            assert_eq!(w.set.dim(), n);
            assert_eq!(w.set.n_generators(), ng);
            assert_eq!(w.set.n_constraints(), nc);
            assert!(w.witnesses.len() >= 2 || nc == ng);
            assert!(w.max_infeasibility() < 1e-12, "{}", w.max_infeasibility());
            for x in w.sample_xis(&mut rng, 5) {
                assert!(infeasibility(&w.set, &x) < 1e-12);
            }
        }
    }

    #[test]
    fn operations_keep_witnesses_feasible() {
        let mut rng = StdRng::seed_from_u64(11);
        for _ in 0..20 {
            let z = random_witnessed(&mut rng, 3, 12, 5);
            let w = random_witnessed(&mut rng, 3, 9, 4);
            let r = random_matrix(&mut rng, 2, 3);
            let y2 = random_witnessed(&mut rng, 2, 6, 2);
            let h = random_direction(&mut rng, 3);
            let results = [
                z.linear_map(r.as_ref()),
                z.minkowski_sum(&w),
                z.cartesian_product(&w),
                z.intersect_halfspace(&h, 0.1).0,
                z.intersect_mapped(r.as_ref(), &z.partner_through(r.as_ref(), &y2, 0.2)),
                z.intersect(&z.partner_through(Mat::<f64>::identity(3, 3).as_ref(), &w, 0.3)),
                z.pad_trivial(&mut rng, 2).drop_trivial(),
            ];
            for res in &results {
                assert!(
                    res.max_infeasibility() < 1e-10,
                    "{}",
                    res.max_infeasibility()
                );
            }
            assert_eq!(
                z.pad_trivial(&mut rng, 3).drop_trivial().set.n_generators(),
                12
            );
        }
    }
}
