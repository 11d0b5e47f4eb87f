//! # `ord_red` in n dimensions: sound order reduction in `ℝⁿ`
//!
//! [RS, Alg. 1] reduces its estimate `X ⊂ ℝⁿ` (there `n = 2N`) whenever
//! `order(X) = ⌈n_g/n⌉ ≥ 2n_max`, to a CCG of order `≤ n_max` that
//! **contains** `X` (Sec. 2.5.2; Remark 3 only says "polynomial"). This module
//! provides [`reduce_outer`] (a guaranteed outer bound meeting the order target)
//! and [`simplify_exact`] (never enlarges the set), built from the steps below.
//! Notation: `X = (G, c, A, b, C)`, `ξ ∈ C = C_1 × … × C_p`, `n_g` generators,
//! `n_c` constraints, generator budget `B = n · target_order`.
//!
//! ## 1. Exact steps [Scott16, §4.2]
//! * **Trivial rows/columns**: columns zero in `G` and `A`, rows `0 = 0`.
//! * **Interval propagation** on `Aξ = b`: for each row `i` and column `j`,
//!   `ξ_j ∈ (b_i − Σ_{l≠j} a_il [ξ_l])/a_ij` in interval arithmetic (padded
//!   outward), swept until it stalls. The resulting ranges are implied.
//! * **Rescaling**: a box coordinate with implied range `[l, u] ⊊ [−1, 1]` is
//!   rewritten `ξ_j = m + rη` (`m = (l+u)/2`, `r = (u−l)/2`):
//!   `G' = G diag(r)`, `c' = c + G m`, `A' = A diag(r)`, `b' = b − A m`.
//!   A non-negative coordinate with a finite implied upper bound becomes a box
//!   coordinate the same way. The set is unchanged.
//! * **Exact constraint elimination**: let `R_j` be the range of `ξ_j` implied
//!   by the rows when every *other* coordinate ranges over its explicit bound
//!   (after rescaling, its tight box; ℓ2/ℓ1 coordinates over `[−1, 1]`). If
//!   `R_j ⊆ [−1, 1]` (for `ξ_j ≥ 0`: `R_j ⊆ [0, ∞)`) the bound of `ξ_j` is
//!   inactive, `ξ_j` is effectively free, and eliminating a row by `ξ_j` is
//!   exact. This also removes constraints proven redundant (a slack column with
//!   zero `G` column disappears with its row).
//!
//! ## 2. Scott's constraint elimination [Scott16, §4.2, eqs. (27)–(29)]
//! Pick a row `i` and a **box or non-negative** column `j` with `a_ij ≠ 0`;
//! with `Λ_G = G e_j e_iᵀ/a_ij`, `Λ_A = A e_j e_iᵀ/a_ij`:
//!
//! `c' = c + Λ_G b,  G' = G − Λ_G A,  A' = A − Λ_A A,  b' = b − Λ_A b`,
//!
//! then delete row `i` and column `j`. The bound `|ξ_j| ≤ 1` is dropped, so the
//! result is an **outer bound** (exact in case 1). Order of elimination:
//! increasing `H_j = r_j²(‖g_j‖² + 1)`, `r_j = max(0, max|R_j| − 1)` (Scott's
//! Hausdorff-error proxy of App. A.8 with the coupling through `A` ignored).
//! ℓ2/ℓ1 coordinates are never eliminated (that would change the block's norm);
//! when only such coordinates remain in the rows to be eliminated, their block
//! is **boxed** first (`‖ξ‖₂ ≤ 1 ⊂ ‖ξ‖_∞ ≤ 1`: an outer bound).
//!
//! ## 3. Generator reduction of the lifted zonotope [Scott16, §4.3]
//! `X = {x : (x, 0) ∈ X⁺}` with `X⁺ = [c; −b] + [G; A] C ⊂ ℝ^{n+n_c}`.
//! `X⁺` is a Minkowski sum over *units*: each box column, and each ℓ2/ℓ1
//! block as a whole. Keep the units with the largest sort key and replace the
//! others by the box `diag(Σ_{u absorbed} σ_{C_u}(M_{k,u}))` (one box generator
//! per lifted row `k`; `σ` is the dual norm: `|·|`, `‖·‖₂`, `‖·‖_∞`). A box
//! containing each absorbed summand gives `X⁺' ⊇ X⁺`, hence an outer bound.
//! ℓ2 blocks are therefore *kept as they are* when they rank high (they keep
//! their curvature); only when absorbed do they contribute their interval hull,
//! which is tighter than boxing them first. Sort keys, on lifted rows
//! normalised by their total radius ([`NdReduceOptions::normalize_lifted_rows`]):
//! * \[Girard05\]: `‖m‖₁ − ‖m‖_∞` — the excess of a generator's box over itself;
//! * \[Combastel03\]: `‖m‖₂`.
//!
//! With `m` constraints kept, the result has `kept + n + m ≤ B` generators;
//! [`NdReduceOptions::constraint_fraction`] sets `m ≤ ⌊f (B − n)⌋`, step 2
//! eliminates down to that (or until `n_g ≤ B`, when no step 3 is needed).
//!
//! ## 4. Template polytope [RS, §2.5.2; Scott16, Thm. 1]
//! `P = {x ∈ B : dᵀx ≤ h̄(d), d ∈ D}` with `B` the certified interval hull and
//! `h̄(d) ≥ h_X(d)` certified support values (weak duality, [`ccg_core::SupportSolver`]);
//! Thm. 1 writes `P ∩ B` as a constrained zonotope with `n + |D|` generators,
//! so `|D| ≤ n(target − 1)` (for `n = 2`: the paper's `2n_max − 2` sides).
//! One conic solve per facet: the accurate but expensive method.
//!
//! **Adaptive planar facets.** When the caller's directions span coordinate
//! pairs (directions supported on exactly two coordinates, for example the
//! pairs `(2i, 2i + 1)` of a state of points in the plane, listed first),
//! the first facets are the sides of the adaptive enclosing polygon
//! ([`crate::planar::enclosing_polygon`], up to 8 sides, two thirds of the
//! facet budget) of each pair's projection `π_{ab} X`, lifted to
//! `n_0 x_a + n_1 x_b ≤ h`. Fixed directions are blind to a thin set at an
//! arbitrary angle (a range–bearing sector inside a fixed octagon: ×3 in area);
//! the polygon's chord normals find its long sides. Then come the caller's
//! directions outside those pairs (relative directions), then the rest.
//!
//! ## 5. Combined
//! The Scott result `Z` (budget `B − T`) intersected with `T` certified
//! template half-spaces (`±e_i` and the caller's directions), each written with
//! a box slack `s = (h̄ − σ)/2 (1 + η)` where `σ ≤ min_Z dᵀx`: `X ⊆ Z` and
//! `X ⊆` every half-space, so `X ⊆ Z ∩ P`. The template restores the
//! extents along the caller's directions that elimination loosened.
//!
//! The reductions of Raghuraman & Koeln (2022) are **inner** approximations
//! and are not used.
//!
//! # Soundness
//! Every step is exact or an outer bound in exact arithmetic. In floating
//! point: propagated bounds are padded outward (relative `1e-12` of the row's
//! magnitude); support values are certified upper bounds; the absorbed-box
//! radii are rounded up. The "bound is implied" test of the exact elimination
//! accepts `R_j` exceeding the unit bound by a relative `1e-9` (the tight box
//! after rescaling touches `R_j` by construction), so an "exact" elimination
//! may enlarge `ξ_j`'s range by that much. Every substitution carries a
//! rigorous bound of its rounding residual per row, which the result absorbs
//! by inflating box columns by a certified factor (no generator) or by
//! padding generators (see the working form's *Rounding residuals*).
//! Substitutions whose residual would be infinite are not made. Rows reading `0 = b` with
//! `|b| > 1e-9·scale` prove emptiness ([`ReduceError::Empty`]).
//!
//! References: \[RS\] the paper, \[Scott16\] Scott, Raimondo, Marseglia & Braatz
//! (2016), Automatica 69; \[Girard05\], HSCC, LNCS 3414; \[Combastel03\],
//! ECC; see `docs/references.md`.

mod absorb;
mod eliminate;
mod scott;
mod simplify;
mod template;
mod work;

use ccg_core::Ccg;

use crate::error::{ReduceError, Result};
use scott::ScottStats;
use work::Work;

/// Which zonotope generator sort ranks the units of the lifted zonotope.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GeneratorSort {
    /// \[Girard05\]: key `‖m‖₁ − ‖m‖_∞`.
    #[default]
    Girard,
    /// \[Combastel03\]: key `‖m‖₂`.
    Combastel,
}

/// Order in which the Scott methods eliminate constraints that are not
/// provably exact (exact eliminations always come first).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EliminationOrder {
    /// Oldest generator column first (lowest column index: the exact
    /// operations of `ccg-core` append new generators at the end). The bounds
    /// of old generators — the initial box, early disturbances — are the ones
    /// most likely inactive after many intersections have shrunk the set far
    /// inside them, so dropping them loses least. Measured on observer-like
    /// sets: mean support-width overestimation 1.25–1.45 against 4.6–11 for
    /// [`EliminationOrder::ScottProxy`] at the same settings (see
    /// `docs/performance.md`, "ccg-reduce (n-D)").
    #[default]
    OldestFirst,
    /// Increasing `H_j = r_j²(‖g_j‖² + 1)`, `r_j = max(0, max|R_j| − 1)` the
    /// excess of the row-implied range over the unit bound: Scott's
    /// Hausdorff-error proxy [Scott16, App. A.8] with the coupling through
    /// `A` ignored. Interval propagation makes `R_j` very loose in the long
    /// coupling rows of `∩_R`, which is why this order does poorly there.
    ScottProxy,
}

/// The reduction pipeline used by [`reduce_outer`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum NdMethod {
    /// Exact steps, Scott16 constraint elimination (eqs. 27–29) and generator
    /// reduction of the lifted zonotope (Scott16 §4.3) with \[Girard05\]'s
    /// sort. Linear algebra and interval propagation only: no conic solve.
    ScottGirard,
    /// As [`NdMethod::ScottGirard`] with \[Combastel03\]'s sort.
    ScottCombastel,
    /// Template polytope: certified interval hull and certified support values
    /// in the template directions, written by Scott16 Thm. 1. One conic solve
    /// per facet.
    TemplatePolytope,
    /// [`NdMethod::ScottGirard`] intersected with certified half-spaces in the
    /// directions `±e_i` and the template directions (a share
    /// [`NdReduceOptions::combined_template_fraction`] of the budget).
    /// The default: on observer-like sets it is the most accurate method and
    /// needs fewer conic solves than [`NdMethod::TemplatePolytope`].
    ///
    /// **Small budgets.** When the template share of the budget cannot hold
    /// all `2n` box faces (`⌊f·B⌋ < 2n` or `⌊(B − n)/2⌋ < 2n`, i.e. a target
    /// order below 8 with the default `f = 0.25`), the result is that of
    /// [`NdMethod::TemplatePolytope`] instead
    /// ([`NdReduceReport::template_only`]). Truncating the box faces left whole
    /// coordinates bounded only by the Scott part, whose reduced budget made it
    /// loose: on a 6-dimensional set reduced to order 6 (`B = 36`, 9 of the
    /// 12 box faces kept) the projection on the last coordinate pair grew by
    /// up to ×1700 in one reduction, against at most ×5.7 for the template
    /// polytope with fixed directions and close to ×1 with its adaptive
    /// planar facets. Both results are outer bounds; the switch only decides
    /// which one is returned.
    #[default]
    Combined,
}

/// Options of [`reduce_outer`].
#[derive(Debug, Clone, PartialEq)]
pub struct NdReduceOptions {
    /// Extra template directions (each of length n) for the template-polytope
    /// and combined steps, chosen by the caller, who knows what the
    /// coordinates mean (e.g. the directions of each coordinate pair and of
    /// differences between pairs).
    ///
    /// Each direction is used with both signs. Directions supported on exactly
    /// two coordinates mark a coordinate pair for the adaptive planar facets
    /// (module documentation, step 4), in the order given: list them first.
    /// Empty: [`NdMethod::TemplatePolytope`] and
    /// [`NdMethod::Combined`] fall back to the octagonal directions
    /// `(e_i ± e_k)/√2`, `i < k`.
    pub template_directions: Vec<Vec<f64>>,
    /// Which pipeline. Default: [`NdMethod::Combined`] (use
    /// [`NdMethod::ScottGirard`] when no conic solve can be afforded).
    pub method: NdMethod,
    /// Share `f` of the generator budget left to constraints in the Scott
    /// methods: at most `⌊f (B − n)⌋` constraints are kept. Default `0.8`
    /// (measured best of 0.2–1.0 on observer-like sets: smaller values
    /// eliminate more constraints heuristically, which costs more than
    /// absorbing generators into the lifted box; `1.0` leaves no room for
    /// generators).
    pub constraint_fraction: f64,
    /// Order of the non-exact constraint eliminations. Default
    /// [`EliminationOrder::OldestFirst`].
    pub elimination_order: EliminationOrder,
    /// Normalise the lifted rows by their total radius before ranking the
    /// units (the ranking is otherwise at the mercy of the arbitrary scaling of
    /// the rows of `[A b]`). Default `true`.
    pub normalize_lifted_rows: bool,
    /// Share of the generator budget given to template half-spaces in
    /// [`NdMethod::Combined`] (at most half of `B − n`). Default `0.25`.
    pub combined_template_fraction: f64,
    /// Threads for the certified support queries of [`NdMethod::Combined`]
    /// (each with its own solver). The result does not depend on it. Default 1.
    pub threads: usize,
}

impl Default for NdReduceOptions {
    fn default() -> Self {
        NdReduceOptions {
            template_directions: Vec::new(),
            method: NdMethod::default(),
            constraint_fraction: 0.8,
            elimination_order: EliminationOrder::default(),
            normalize_lifted_rows: true,
            combined_template_fraction: 0.25,
            threads: 1,
        }
    }
}

/// What one [`reduce_outer`] call did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NdReduceReport {
    /// Constraint eliminations proven exact.
    pub exact_eliminations: usize,
    /// Scott-heuristic (enlarging) eliminations.
    pub heuristic_eliminations: usize,
    /// ℓ2/ℓ1 blocks replaced by boxes to allow elimination.
    pub boxed_blocks: usize,
    /// Generators absorbed into the lifted box.
    pub absorbed_generators: usize,
    /// Template half-spaces in the result.
    pub template_facets: usize,
    /// Certified support queries (conic solves) made.
    pub support_queries: usize,
    /// The method failed (for instance a rounding residual met an unbounded
    /// coordinate, or the budget could not be met) and the result is the
    /// certified interval hull of the input instead.
    pub fallback_box: bool,
    /// [`NdMethod::Combined`] met a budget too small for the `2n` box faces
    /// and returned the [`NdMethod::TemplatePolytope`] result.
    pub template_only: bool,
    /// Half-spaces taken from adaptive enclosing polygons of the projections
    /// on coordinate pairs ([`NdMethod::TemplatePolytope`]).
    pub planar_facets: usize,
    /// [`NdMethod::Combined`]: the Scott part came out numerically degraded
    /// (entries over `10⁸` times the input's, from pivot growth), so the
    /// result is the template polytope of the certified facets instead.
    pub degraded_fallback: bool,
}

/// Outer bound of `set` with order(result) ≤ target_order (order = ⌈n_g / n⌉).
///
/// Sets already within the target are returned unchanged. See the module
/// documentation for the methods.
///
/// # Soundness
/// The result contains `set` (see the module's *Soundness* section for the
/// floating-point caveats); it is never an inner approximation.
///
/// # Errors
/// `InvalidArgument` for `target_order = 0`, malformed template directions or
/// a target that cannot be met (cone blocks that cannot be absorbed);
/// [`ReduceError::Empty`] when the set is proved empty;
/// [`ReduceError::Unbounded`] when a template method meets an unbounded set;
/// solver errors of `ccg-core`.
///
/// # Examples
/// ```
/// use ccg_core::Ccg;
/// use ccg_reduce::nd::{NdReduceOptions, reduce_outer};
/// // A box in ℝ⁴ cut by many random-ish half-spaces: order grows, then is reduced.
/// let mut x = Ccg::interval(&[-1.0; 4], &[1.0; 4]).unwrap();
/// for k in 0..12 {
///     let t = k as f64;
///     let h = [t.cos(), t.sin(), (0.5 * t).cos(), (0.3 * t).sin()];
///     x = x.minkowski_sum(&Ccg::ball_linf(&[0.0; 4], 0.05).unwrap()).unwrap();
///     x = x.intersect_halfspace(&h, 1.0).unwrap();
/// }
/// let y = reduce_outer(&x, 3, &NdReduceOptions::default()).unwrap();
/// assert!(y.order() <= 3);
/// let d = [0.3, -0.2, 0.9, 0.1];
/// assert!(y.support(&d).unwrap().upper >= x.support(&d).unwrap().estimate - 1e-6);
/// ```
pub fn reduce_outer(set: &Ccg, target_order: usize, options: &NdReduceOptions) -> Result<Ccg> {
    Ok(reduce_outer_report(set, target_order, options)?.0)
}

/// [`reduce_outer`], also returning what was done.
///
/// # Soundness
/// As [`reduce_outer`]: the result contains `set`.
///
/// # Errors
/// As [`reduce_outer`].
pub fn reduce_outer_report(
    set: &Ccg,
    target_order: usize,
    options: &NdReduceOptions,
) -> Result<(Ccg, NdReduceReport)> {
    if target_order == 0 {
        return Err(ReduceError::InvalidArgument {
            op: "reduce_outer",
            reason: "target order must be at least 1".into(),
        });
    }
    let frac_ok = |f: f64| f.is_finite() && (0.0..=1.0).contains(&f);
    if !frac_ok(options.constraint_fraction) || !frac_ok(options.combined_template_fraction) {
        return Err(ReduceError::InvalidArgument {
            op: "reduce_outer",
            reason: "fractions must lie in [0, 1]".into(),
        });
    }
    let mut report = NdReduceReport::default();
    let n = set.dim();
    if n == 0 || set.order() <= target_order {
        return Ok((set.clone(), report));
    }
    let budget = n * target_order;
    if matches!(
        options.method,
        NdMethod::TemplatePolytope | NdMethod::Combined
    ) {
        // Caller errors first, so that the fallback below never hides them.
        template::signed_directions(n, &directions_or_default(n, options))?;
    }
    let primary = match options.method {
        NdMethod::ScottGirard => {
            scott_reduce(set, budget, GeneratorSort::Girard, options, &mut report)
        }
        NdMethod::ScottCombastel => {
            scott_reduce(set, budget, GeneratorSort::Combastel, options, &mut report)
        }
        NdMethod::TemplatePolytope => template_method(set, budget, options, &mut report),
        NdMethod::Combined => combined(set, budget, options, &mut report),
    };
    let primary = primary.and_then(|out| {
        if out.n_generators() <= budget {
            Ok(out)
        } else {
            Err(ReduceError::InvalidArgument {
                op: "reduce_outer",
                reason: "the generator budget could not be met".into(),
            })
        }
    });
    match primary {
        Ok(out) => Ok((out, report)),
        Err(e @ ReduceError::Empty { .. }) => Err(e),
        Err(e) => {
            // A cheaper sound reduction: the certified interval hull of the
            // ORIGINAL set (`n ≤ budget` generators), computed without any
            // substitution.
            let (bx, _) = template::certified_facets(set, &[]).map_err(|_| e.clone())?;
            report.support_queries += 2 * n;
            report.fallback_box = true;
            Ok((Ccg::interval(&bx.lo, &bx.hi)?, report))
        }
    }
}

/// Exact simplifications only (never enlarges the set): drop zero/redundant generators, eliminate free variables, remove constraints proven redundant by interval propagation, exact constraint elimination where interval propagation proves the eliminated variable's bound inactive.
///
/// Also rescales box coordinates to their implied ranges (exact), which is
/// what makes more bounds provably inactive. See the module docs, step 1.
///
/// # Soundness
/// The result contains `set` and equals it up to the floating-point caveats
/// of the module's *Soundness* section (a relative `1e-9` in the
/// implied-bound test, and the outward padding of the rigorously bounded
/// rounding residuals of the substitutions). When that padding would need
/// more generators than the simplification removed, `set` is returned as it
/// is, so the representation never grows.
///
/// # Errors
/// [`ReduceError::Empty`] if interval propagation proves the set empty.
///
/// # Examples
/// ```
/// use ccg_core::Ccg;
/// // A square cut by a half-space that misses it: the slack row is redundant.
/// let sq = Ccg::interval(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
/// let cut = sq.intersect_halfspace(&[1.0, 0.0], 5.0).unwrap();
/// let s = ccg_reduce::nd::simplify_exact(&cut).unwrap();
/// assert_eq!((s.n_generators(), s.n_constraints()), (2, 0));
/// ```
pub fn simplify_exact(set: &Ccg) -> Result<Ccg> {
    let mut w = Work::from_ccg(set);
    simplify::exact_rounds(&mut w)?;
    let out = w.to_ccg()?;
    if out.n_generators() > set.n_generators() || out.n_constraints() > set.n_constraints() {
        // The outward padding of the rounding residuals needs more generators
        // than the simplification saved: the input itself is the better
        // exact answer.
        return Ok(set.clone());
    }
    Ok(out)
}

fn template_method(
    set: &Ccg,
    budget: usize,
    options: &NdReduceOptions,
    report: &mut NdReduceReport,
) -> Result<Ccg> {
    let n = set.dim();
    let simplified = simplify_exact(set)?;
    let caller = directions_or_default(n, options);
    let dirs = template::signed_directions(n, &caller)?;
    let max_facets = budget - n;
    // Adaptive polygons on the caller's coordinate pairs take up to two
    // thirds of the facets (at most octagons); the caller's directions
    // outside those pairs (relative directions) come next, then the rest.
    let pairs = template::coordinate_pairs(&caller);
    let sides = if pairs.is_empty() {
        0
    } else {
        (2 * max_facets / (3 * pairs.len())).min(8)
    };
    let given = if sides >= 3 {
        template::planar_facets(&simplified, &pairs, sides)
    } else {
        Vec::new()
    };
    report.planar_facets = given.len();
    let (outside, inside): (Vec<Vec<f64>>, Vec<Vec<f64>>) = dirs
        .into_iter()
        .partition(|d| sides < 3 || !template::within_pairs(d, &pairs));
    let dirs: Vec<Vec<f64>> = outside.into_iter().chain(inside).collect();
    report.support_queries = 2 * n + dirs.len();
    let p = template::template_polytope(&simplified, given, &dirs, max_facets)?;
    report.template_facets = p.n_constraints();
    Ok(p)
}

fn directions_or_default(n: usize, options: &NdReduceOptions) -> Vec<Vec<f64>> {
    if !options.template_directions.is_empty() {
        return options.template_directions.clone();
    }
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let mut out = Vec::new();
    for i in 0..n {
        for k in i + 1..n {
            for sign in [1.0, -1.0] {
                let mut d = vec![0.0; n];
                d[i] = s;
                d[k] = sign * s;
                out.push(d);
            }
        }
    }
    out
}

/// Scott-style pipeline to at most `budget` generators.
fn scott_reduce(
    set: &Ccg,
    budget: usize,
    sort: GeneratorSort,
    options: &NdReduceOptions,
    report: &mut NdReduceReport,
) -> Result<Ccg> {
    let n = set.dim();
    let mut stats = ScottStats::default();
    let mut w = Work::from_ccg(set);
    stats.exact_eliminations += simplify::exact_rounds(&mut w)?.eliminated;
    let room = budget.saturating_sub(n);
    let max_rows =
        ((options.constraint_fraction * room as f64).floor() as usize).min(room.saturating_sub(1));
    if w.n_alive_cols() > budget {
        scott::eliminate_constraints(
            &mut w,
            max_rows,
            budget,
            options.elimination_order,
            &mut stats,
        )?;
    }
    // The rounding padding of `to_ccg` may need generators of its own; the
    // lifted reduction absorbs it into its box, which needs one generator
    // per lifted row: eliminate down to the row target first if needed.
    if w.n_padded_cols() > budget && n + w.n_alive_constraints() >= budget {
        scott::eliminate_constraints(&mut w, max_rows, 0, options.elimination_order, &mut stats)?;
    }
    let out = if w.n_padded_cols() > budget {
        // Lifted reduction, then exact clean-up (rows relaxed by the absorbed
        // box often get inactive slacks). The clean-up frees generators, so
        // the internal budget is raised while the cleaned result still fits.
        // An internal budget whose cleaned result overshoots is bisected
        // against the last one that fitted: jumping by the whole slack and
        // stopping at the first overshoot returned order 2 for order-3
        // requests on zonotopes cut by a few half-spaces in ℝ³.
        let mut inner = budget;
        let (mut fits, mut over) = (budget, usize::MAX);
        let mut slack = 0;
        let mut best: Option<(Ccg, ScottStats)> = None;
        for _ in 0..8 {
            let mut s = stats;
            let z = scott::lifted_reduce(&w, inner, sort, options.normalize_lifted_rows, &mut s)?;
            let s_raw = s;
            let mut w2 = Work::from_ccg(&z);
            s.exact_eliminations += simplify::exact_rounds(&mut w2)?.eliminated;
            let cleaned = w2.to_ccg()?;
            let ng = cleaned.n_generators();
            if ng > budget {
                // The clean-up's own rounding padding did not fit: keep the
                // lifted result as it is (it fits when `inner ≤ budget`).
                if best.is_none() && z.n_generators() <= budget {
                    best = Some((z, s_raw));
                }
                over = inner;
            } else {
                best = Some((cleaned, s));
                fits = inner;
                slack = budget - ng;
                if slack * 20 < budget || inner >= w.n_alive_cols() {
                    break;
                }
            }
            let next = if over == usize::MAX {
                fits + slack
            } else {
                fits + (over - fits) / 2
            };
            if next <= fits || next >= over {
                break;
            }
            inner = next;
        }
        match best {
            Some((z, s)) => {
                stats = s;
                z
            }
            None => {
                return Err(ReduceError::InvalidArgument {
                    op: "reduce_outer",
                    reason: "the generator budget could not be met".into(),
                });
            }
        }
    } else {
        w.to_ccg()?
    };
    report.exact_eliminations += stats.exact_eliminations;
    report.heuristic_eliminations += stats.heuristic_eliminations;
    report.boxed_blocks += stats.boxed_blocks;
    report.absorbed_generators += stats.absorbed_generators;
    Ok(out)
}

fn combined(
    set: &Ccg,
    budget: usize,
    options: &NdReduceOptions,
    report: &mut NdReduceReport,
) -> Result<Ccg> {
    let n = set.dim();
    let room = budget - n;
    // Total template half-spaces: the 2n box faces first, then the caller's.
    let share =
        ((options.combined_template_fraction * budget as f64).floor() as usize).min(room / 2);
    if options.combined_template_fraction > 0.0 && share < 2 * n {
        // Not even the box faces fit: truncating them would leave whole
        // coordinates to the starved Scott part (see `NdMethod::Combined`).
        report.template_only = true;
        return template_method(set, budget, options, report);
    }
    let simplified = simplify_exact(set)?;
    let extra = template::signed_directions(n, &directions_or_default(n, options))?;
    let t_max = share.min(2 * n + extra.len());
    let n_extra = t_max.saturating_sub(2 * n);
    let (bx, dir_facets) =
        template::certified_facets_on(&simplified, &extra[..n_extra], options.threads)?;
    report.support_queries += 2 * n + n_extra;
    let mut facets: Vec<template::Facet> = Vec::with_capacity(t_max);
    for i in 0..n {
        let mut e = vec![0.0; n];
        e[i] = 1.0;
        facets.push((e.clone(), bx.hi[i]));
        e[i] = -1.0;
        facets.push((e, -bx.lo[i]));
    }
    facets.truncate(t_max);
    facets.extend(dir_facets);
    let z = scott_reduce(
        &simplified,
        budget - facets.len(),
        GeneratorSort::Girard,
        options,
        report,
    )?;
    let out = template::intersect_facets(&z, &facets)?;
    if degraded(set, &out) {
        // The Scott part lost its numbers (pivot growth in a long
        // elimination chain): its bounds, though sound, are useless to the
        // solver. The template polytope of the facets at hand is sound too
        // and costs no further solve.
        report.degraded_fallback = true;
        let p = template::polytope_from_facets(&bx, facets.into_iter().skip(2 * n), budget - n)?;
        report.template_facets = p.n_constraints();
        return Ok(p);
    }
    report.template_facets = out.n_constraints() - z.n_constraints();
    Ok(out)
}

/// Largest entry growth of a reduction's `G`, `c`, `A` or `b` over the input's
/// accepted before its result counts as numerically degraded.
const DEGRADED_GROWTH: f64 = 1e8;

/// Whether `out` carries entries so much larger than `input`'s (or
/// non-finite ones) that certified queries on it lose their tightness.
fn degraded(input: &Ccg, out: &Ccg) -> bool {
    fn max_abs(m: faer::MatRef<'_, f64>) -> f64 {
        let mut v = 0.0_f64;
        for j in 0..m.ncols() {
            for i in 0..m.nrows() {
                v = v.max(m[(i, j)].abs());
            }
        }
        v
    }
    let vec_max = |v: &[f64]| v.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    let scale_in = max_abs(input.g())
        .max(max_abs(input.a()))
        .max(vec_max(input.b()))
        .max(vec_max(input.c()))
        .max(1.0);
    let scale_out = max_abs(out.g())
        .max(max_abs(out.a()))
        .max(vec_max(out.b()))
        .max(vec_max(out.c()));
    !scale_out.is_finite() || scale_out > DEGRADED_GROWTH * scale_in
}
