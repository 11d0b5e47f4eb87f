//! The only module that talks to Clarabel: problem assembly, solver reuse and
//! the certification of every bound taken from a solve.
//!
//! # Conic encoding
//! Variables are `(ξ, u, t)`: the generator coefficients, one auxiliary vector
//! per ℓ1 block (`|ξ_i| ≤ u_i`, `Σu ≤ 1`) and, for the emptiness test only, the
//! scale `t`. Rows, in Clarabel's form `A x + s = b, s ∈ K`:
//!
//! | constraint | rows | cone |
//! |---|---|---|
//! | `Aξ = b` (+ extra equalities) | `A`, `b` | zero |
//! | `‖ξ‖_∞ ≤ 1` (or `≤ t`) | `±ξ_i (−t) + s = 1 (0)` | non-negative, `2k` |
//! | `‖ξ‖₂ ≤ 1` (or `≤ t`) | `(−t) + s₀ = 1 (0)`, `−ξ_i + s_i = 0` | second order, `k + 1` |
//! | `‖ξ‖₁ ≤ 1` (or `≤ t`) | `ξ_i − u_i + s = 0`, `−ξ_i − u_i + s = 0`, `Σu (−t) + s = 1 (0)` | non-negative, `2k + 1` |
//! | second-order cone | `−ξ_i + s_i = 0` | second order, `k` |
//! | `ξ ≥ 0` | `−ξ_i + s_i = 0` | non-negative, `k` |
//!
//! Presolve and zero dropping are disabled so that `q` can be updated in
//! place between support queries on the same set (the KKT structure and its
//! symbolic factorisation are reused; Clarabel has no warm start).
//!
//! # Centring and scaling
//! The problem is posed in generator space, so it is centred by
//! construction: the centre `c` never enters a solve (a point `p` enters
//! [`crate::Ccg::contains_point`] only as `p − c`). Equality rows whose
//! largest entry lies outside `[2⁻¹⁶, 2¹⁶]`, and an objective outside that
//! range, are scaled by powers of two before the solve (Clarabel's own
//! equilibration is bounded to `[10⁻⁴, 10⁴]` and its tolerances are partly
//! absolute); the multipliers are scaled back. Ordinary sets are solved
//! exactly as given. Nothing is trusted from the scaled solve: every
//! certificate is evaluated on the original data, in the original
//! coordinates (`certify`, `feasible`).

mod certify;
mod feasible;

pub(crate) use certify::{Certifier, dot_error_bounds};
pub(crate) use feasible::PrimalCheck;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

use crate::block::Block;
use crate::ccg::Ccg;
use crate::error::{CcgError, Result};
use crate::rounding::{exponent, ldexp};

/// Rows (and objectives) whose largest entry has a binary exponent outside
/// `±SCALE_EXP` are scaled to `[1, 2)` before the solve.
const SCALE_EXP: i32 = 16;

/// The exponent `k` such that `2^k·v` has its largest entry in `[1, 2)`, or
/// `0` when the largest entry is already within `2^{±SCALE_EXP}` (or zero).
fn scale_exponent<'a>(v: impl IntoIterator<Item = &'a f64>) -> i32 {
    let big = v.into_iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let e = exponent(big);
    if big == 0.0 || !big.is_finite() || (-SCALE_EXP..=SCALE_EXP).contains(&e) {
        0
    } else {
        -e
    }
}

/// Outcome class of one conic solve, in our own words (no Clarabel types leak).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SolveStatus {
    /// Solved to the requested or reduced accuracy.
    Solved,
    /// The solver claims primal infeasibility (to be certified by the caller).
    Infeasible,
    /// The solver claims dual infeasibility (unbounded objective).
    Unbounded,
    /// Anything else: iteration limit, numerical error, lack of progress.
    Failed(&'static str),
}

fn map_status(s: SolverStatus) -> SolveStatus {
    match s {
        SolverStatus::Solved | SolverStatus::AlmostSolved => SolveStatus::Solved,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            SolveStatus::Infeasible
        }
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => SolveStatus::Unbounded,
        SolverStatus::MaxIterations => SolveStatus::Failed("iteration limit"),
        SolverStatus::MaxTime => SolveStatus::Failed("time limit"),
        SolverStatus::NumericalError => SolveStatus::Failed("numerical error"),
        SolverStatus::InsufficientProgress => SolveStatus::Failed("insufficient progress"),
        SolverStatus::CallbackTerminated => SolveStatus::Failed("terminated by callback"),
        SolverStatus::Unsolved => SolveStatus::Failed("not solved"),
    }
}

/// Result of one solve: primal `ξ`, the equality multipliers `λ`, the scale `t`.
#[derive(Debug, Clone)]
pub(crate) struct RawSolution {
    pub status: SolveStatus,
    /// Generator coefficients `ξ` (length `n_g`).
    pub xi: Vec<f64>,
    /// Multipliers of the equality rows (length `n_eq`), same sign as the `λ` of
    /// the weak-duality bound.
    pub lambda: Vec<f64>,
    /// The scale variable of the emptiness problem, if present.
    pub t: Option<f64>,
    /// Whether Clarabel only reached its reduced accuracy (`AlmostSolved`,
    /// feasibility `1e-4`): the point may then lie measurably outside the set.
    pub reduced_accuracy: bool,
}

/// What the assembled problem is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Mode {
    /// `max (Gᵀd)ᵀξ` over the set's generator domain.
    Support,
    /// `min t` with every ball block scaled to radius `t` (Scott's test).
    Scaled,
}

/// An assembled conic problem for one CCG (plus optional extra equalities),
/// holding a Clarabel solver whose `q` is updated in place.
pub(crate) struct ConicProblem {
    solver: DefaultSolver<f64>,
    n_xi: usize,
    n_eq: usize,
    n_vars: usize,
    t_index: Option<usize>,
    /// Each equality row was multiplied by `2^row_exp[i]` for the solver.
    row_exp: Vec<i32>,
    /// The objective of the last solve was multiplied by `2^obj_exp`.
    obj_exp: i32,
}

/// Solver settings used everywhere: quiet, no presolve and no zero dropping
/// (so data updates are allowed), Clarabel's default tolerances (`1e-8`),
/// and **no iterative refinement** of the KKT solves.
///
/// Refinement was two thirds of the triangular solves in the scenarios'
/// profile; without it the AUV scenario ran 30–40 % faster (even one
/// refinement step cost +55 %) with certified areas identical to 4 digits.
/// Soundness does not depend on it: every bound is re-derived from the
/// returned multipliers (see `certify`), and a solve that fails for lack of
/// accuracy falls back like any other failed solve. What it can cost is
/// tightness: a certified support may then sit up to ≈ `1e-5` of the support
/// scale above the optimum. Support queries therefore check their gap and
/// re-solve with refinement when it exceeds `1e-6` of the scale
/// ([`ConicProblem::set_refinement`]). The default tolerances stay, because
/// the certificate pays for the dual residual in full.
pub(crate) fn settings() -> DefaultSettings<f64> {
    let mut s = DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        .max_iter(200)
        .build()
        .unwrap_or_default();
    s.verbose = false;
    s.presolve_enable = false;
    s.input_sparse_dropzeros = false;
    s.iterative_refinement_enable = false;
    s
}

impl ConicProblem {
    /// Assembles the problem for `set`, with extra equality rows `E ξ = f`
    /// appended after `Aξ = b` (given as dense rows over `ξ`).
    pub(crate) fn new(set: &Ccg, extra_rows: &[(Vec<f64>, f64)], mode: Mode) -> Result<Self> {
        let n_xi = set.n_generators();
        let n_aux: usize = set
            .blocks()
            .iter()
            .map(|b| if let Block::L1(k) = b { *k } else { 0 })
            .sum();
        let t_index = match mode {
            Mode::Scaled => Some(n_xi + n_aux),
            Mode::Support => None,
        };
        let n_vars = n_xi + n_aux + usize::from(t_index.is_some());

        let mut rows: Vec<usize> = Vec::new();
        let mut cols: Vec<usize> = Vec::new();
        let mut vals: Vec<f64> = Vec::new();
        let mut rhs: Vec<f64> = Vec::new();
        let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
        let mut push = |r: usize, c: usize, v: f64| {
            rows.push(r);
            cols.push(c);
            vals.push(v);
        };

        // Equalities, badly scaled rows brought to unit size.
        let a = set.a();
        let mut r = 0;
        let mut row_exp = Vec::with_capacity(set.n_constraints() + extra_rows.len());
        let mut row = vec![0.0; n_xi];
        for i in 0..set.n_constraints() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = a[(i, j)];
            }
            let k = scale_exponent(&row);
            for (j, &v) in row.iter().enumerate() {
                if v != 0.0 {
                    push(r, j, ldexp(v, k));
                }
            }
            rhs.push(ldexp(set.b()[i], k));
            row_exp.push(k);
            r += 1;
        }
        for (row, f) in extra_rows {
            let k = scale_exponent(row);
            for (j, &v) in row.iter().enumerate() {
                if v != 0.0 {
                    push(r, j, ldexp(v, k));
                }
            }
            rhs.push(ldexp(*f, k));
            row_exp.push(k);
            r += 1;
        }
        let n_eq = r;
        if n_eq > 0 {
            cones.push(SupportedConeT::ZeroConeT(n_eq));
        }

        let mut nonneg_run = 0usize;
        let flush = |cones: &mut Vec<SupportedConeT<f64>>, run: &mut usize| {
            if *run > 0 {
                cones.push(SupportedConeT::NonnegativeConeT(*run));
                *run = 0;
            }
        };
        // Right-hand side of a "≤ radius" row: 1 for support, 0 (with −t) when scaled.
        let radius_rhs = if t_index.is_some() { 0.0 } else { 1.0 };
        let mut aux = n_xi;
        for (blk, range) in set.block_ranges() {
            match blk {
                Block::Linf(_) => {
                    for j in range {
                        for sign in [1.0, -1.0] {
                            push(r, j, sign);
                            if let Some(t) = t_index {
                                push(r, t, -1.0);
                            }
                            rhs.push(radius_rhs);
                            r += 1;
                            nonneg_run += 1;
                        }
                    }
                }
                Block::L2(k) => {
                    flush(&mut cones, &mut nonneg_run);
                    if let Some(t) = t_index {
                        push(r, t, -1.0);
                    }
                    rhs.push(radius_rhs);
                    r += 1;
                    for j in range {
                        push(r, j, -1.0);
                        rhs.push(0.0);
                        r += 1;
                    }
                    cones.push(SupportedConeT::SecondOrderConeT(k + 1));
                }
                Block::L1(k) => {
                    for (off, j) in range.enumerate() {
                        let u = aux + off;
                        push(r, j, 1.0);
                        push(r, u, -1.0);
                        rhs.push(0.0);
                        push(r + 1, j, -1.0);
                        push(r + 1, u, -1.0);
                        rhs.push(0.0);
                        r += 2;
                        nonneg_run += 2;
                    }
                    for off in 0..k {
                        push(r, aux + off, 1.0);
                    }
                    if let Some(t) = t_index {
                        push(r, t, -1.0);
                    }
                    rhs.push(radius_rhs);
                    r += 1;
                    nonneg_run += 1;
                    aux += k;
                }
                Block::SecondOrderCone(k) => {
                    flush(&mut cones, &mut nonneg_run);
                    for j in range {
                        push(r, j, -1.0);
                        rhs.push(0.0);
                        r += 1;
                    }
                    cones.push(SupportedConeT::SecondOrderConeT(k));
                }
                Block::NonNegative(_) => {
                    for j in range {
                        push(r, j, -1.0);
                        rhs.push(0.0);
                        r += 1;
                        nonneg_run += 1;
                    }
                }
            }
        }
        if let Some(t) = t_index {
            // t ≥ 0 (implied by any ball block; explicit for cone-only sets).
            push(r, t, -1.0);
            rhs.push(0.0);
            r += 1;
            nonneg_run += 1;
        }
        flush(&mut cones, &mut nonneg_run);

        let a_csc = CscMatrix::new_from_triplets(r, n_vars, rows, cols, vals);
        let p = CscMatrix::<f64>::zeros((n_vars, n_vars));
        let mut q = vec![0.0; n_vars];
        if let Some(t) = t_index {
            q[t] = 1.0;
        }
        let solver = DefaultSolver::new(&p, &q, &a_csc, &rhs, &cones, settings()).map_err(|e| {
            CcgError::SolveFailed {
                query: "assemble",
                reason: e.to_string(),
            }
        })?;
        Ok(ConicProblem {
            solver,
            n_xi,
            n_eq,
            n_vars,
            t_index,
            row_exp,
            obj_exp: 0,
        })
    }

    /// Turns iterative refinement of the KKT solves on or off for the next
    /// solves (off by default, see [`settings`]).
    pub(crate) fn set_refinement(&mut self, on: bool) -> Result<()> {
        let mut s = settings();
        s.iterative_refinement_enable = on;
        self.solver
            .update_settings(s)
            .map_err(|e| CcgError::SolveFailed {
                query: "settings",
                reason: e.to_string(),
            })
    }

    /// Sets iterative refinement and the iteration limit for the next solves
    /// (the retry of an undecided emptiness test).
    pub(crate) fn retune(&mut self, refinement: bool, max_iter: u32) -> Result<()> {
        let mut s = settings();
        s.iterative_refinement_enable = refinement;
        s.max_iter = max_iter;
        self.solver
            .update_settings(s)
            .map_err(|e| CcgError::SolveFailed {
                query: "settings",
                reason: e.to_string(),
            })
    }

    /// Solves `min qᵀx` where `q` is `q_xi` on the `ξ` variables (and `1` on
    /// `t` in scaled mode). Reuses the assembled KKT structure. A badly
    /// scaled `q_xi` (support mode) is scaled by a power of two first; the
    /// returned multipliers belong to the original rows and objective.
    pub(crate) fn solve(&mut self, q_xi: Option<&[f64]>) -> Result<RawSolution> {
        if let Some(q_xi) = q_xi {
            let mut q = vec![0.0; self.n_vars];
            self.obj_exp = if self.t_index.is_none() {
                scale_exponent(q_xi)
            } else {
                0
            };
            for (qi, v) in q.iter_mut().zip(q_xi) {
                *qi = ldexp(*v, self.obj_exp);
            }
            if let Some(t) = self.t_index {
                q[t] = 1.0;
            }
            self.solver
                .update_q(&q)
                .map_err(|e| CcgError::SolveFailed {
                    query: "update",
                    reason: e.to_string(),
                })?;
        }
        self.solver.solve();
        let sol = &self.solver.solution;
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        let xi = sol.x[..self.n_xi].to_vec();
        // Row i was multiplied by 2^k_i and the objective by 2^o: the
        // multiplier of the original row is 2^(k_i − o) times the solver's.
        let lambda: Vec<f64> = sol.z[..self.n_eq]
            .iter()
            .zip(&self.row_exp)
            .map(|(z, k)| ldexp(*z, k - self.obj_exp))
            .collect();
        let t = self.t_index.map(|t| sol.x[t]);
        let reduced_accuracy = sol.status == SolverStatus::AlmostSolved;
        let mut status = map_status(sol.status);
        if status == SolveStatus::Solved && !(finite(&xi) && finite(&lambda)) {
            status = SolveStatus::Failed("non-finite solution");
        }
        Ok(RawSolution {
            status,
            xi,
            lambda,
            t,
            reduced_accuracy,
        })
    }
}

/// A direction `δ ∈ ℝ^{n_c}` with `Aᵀδ` strictly inside the cone on every
/// cone block of `set` whose `A` columns are not all zero, for the multiplier
/// repair of [`certify::Certifier`]:
///
/// ```math
/// \max_{\delta, m}\ m \quad\text{s.t.}\quad A_K^\top\delta - m\,\tau_K \in K,\ \ \|\delta\|_\infty \le 1,\ \ m \le 1,
/// ```
///
/// with `τ` the centre direction of each cone (`1` on orthant columns,
/// `(1, 0, …, 0)` on a second-order cone). `None` when the set has no such
/// block or the solve returns nothing finite. The caller checks the margin of
/// `Aᵀδ` itself (the solver's word is not trusted), and every bound built
/// from `δ` is re-evaluated with outward rounding.
pub(crate) fn interior_dual_direction(set: &Ccg) -> Option<Vec<f64>> {
    let nc = set.n_constraints();
    let a = set.a();
    let involved: Vec<(Block, std::ops::Range<usize>)> = set
        .block_ranges()
        .filter(|(blk, range)| {
            !blk.is_ball() && range.clone().any(|j| (0..nc).any(|i| a[(i, j)] != 0.0))
        })
        .collect();
    if nc == 0 || involved.is_empty() {
        return None;
    }
    let m_index = nc;
    let n_vars = nc + 1;
    let mut rows = Vec::new();
    let mut cols = Vec::new();
    let mut vals = Vec::new();
    let mut rhs = Vec::new();
    let mut cones = Vec::new();
    let mut r = 0usize;
    let mut nonneg_run = 0usize;
    // Cone rows: slack = A_Jᵀδ − m τ_J ∈ K_J, i.e. −A_Jᵀδ + m τ_J + slack = 0.
    for (blk, range) in &involved {
        for (off, j) in range.clone().enumerate() {
            for i in 0..nc {
                let v = a[(i, j)];
                if v != 0.0 {
                    rows.push(r);
                    cols.push(i);
                    vals.push(-v);
                }
            }
            let centre = matches!(blk, Block::NonNegative(_)) || off == 0;
            if centre {
                rows.push(r);
                cols.push(m_index);
                vals.push(1.0);
            }
            rhs.push(0.0);
            r += 1;
        }
        match blk {
            Block::NonNegative(k) => nonneg_run += k,
            Block::SecondOrderCone(k) => {
                if nonneg_run > 0 {
                    cones.push(SupportedConeT::NonnegativeConeT(nonneg_run));
                    nonneg_run = 0;
                }
                cones.push(SupportedConeT::SecondOrderConeT(*k));
            }
            _ => {}
        }
    }
    // Box on δ and m ≤ 1.
    for i in 0..nc {
        for sign in [1.0, -1.0] {
            rows.push(r);
            cols.push(i);
            vals.push(sign);
            rhs.push(1.0);
            r += 1;
            nonneg_run += 1;
        }
    }
    rows.push(r);
    cols.push(m_index);
    vals.push(1.0);
    rhs.push(1.0);
    r += 1;
    nonneg_run += 1;
    cones.push(SupportedConeT::NonnegativeConeT(nonneg_run));

    let a_csc = CscMatrix::new_from_triplets(r, n_vars, rows, cols, vals);
    let p = CscMatrix::<f64>::zeros((n_vars, n_vars));
    let mut q = vec![0.0; n_vars];
    q[m_index] = -1.0;
    let mut solver = DefaultSolver::new(&p, &q, &a_csc, &rhs, &cones, settings()).ok()?;
    solver.solve();
    let delta = solver.solution.x[..nc].to_vec();
    delta.iter().all(|v| v.is_finite()).then_some(delta)
}

/// Interval hull of `{x : Hx ≤ k}` by `2n` linear programs on one assembled
/// problem, certified from their multipliers.
///
/// For the face `s·x_i` (`s = ±1`) the solver's multipliers `z ≥ 0` (clamped)
/// give, for every `x` of the polytope, `s·x_i = zᵀHx − rᵀx ≤ kᵀz + |r|ᵀ|x|`
/// with the residual `r = Hᵀz − s·e_i`. The term `|x|` needs a bound: the
/// faces are certified under the hypothesis `x ∈ B_M`, the estimated box
/// doubled around its centre. If the certified box lies strictly inside
/// `B_M`, the hypothesis holds for the whole polytope (it is convex: a point
/// outside `B_M` would put a point of `P ∩ ∂B_M` outside the certified box),
/// provided `P ∩ B_M` is not empty: one point of it is checked (`Hx ≤ k`
/// with rounding), the mean of the LP solutions.
/// Every sum is rounded outward. Emptiness and unboundedness are the
/// solver's claims (no certificate exists without a bound on `x`).
pub(crate) fn lp_box(h: faer::MatRef<'_, f64>, k: &[f64]) -> Result<crate::IntervalHull> {
    let (m, n) = (h.nrows(), h.ncols());
    let mut rows = Vec::new();
    let mut cols = Vec::new();
    let mut vals = Vec::new();
    for i in 0..m {
        for j in 0..n {
            if h[(i, j)] != 0.0 {
                rows.push(i);
                cols.push(j);
                vals.push(h[(i, j)]);
            }
        }
    }
    let a = CscMatrix::new_from_triplets(m, n, rows, cols, vals);
    let p = CscMatrix::<f64>::zeros((n, n));
    let cones = [SupportedConeT::NonnegativeConeT(m)];
    let mut solver =
        DefaultSolver::new(&p, &vec![0.0; n], &a, k, &cones, settings()).map_err(|e| {
            CcgError::SolveFailed {
                query: "polytope box",
                reason: e.to_string(),
            }
        })?;
    let mut lo = vec![0.0; n];
    let mut hi = vec![0.0; n];
    let mut duals: Vec<(usize, f64, Vec<f64>)> = Vec::with_capacity(2 * n);
    let mut mean = vec![0.0; n];
    for i in 0..n {
        for sign in [1.0, -1.0] {
            let mut q = vec![0.0; n];
            q[i] = -sign;
            solver.update_q(&q).map_err(|e| CcgError::SolveFailed {
                query: "polytope box",
                reason: e.to_string(),
            })?;
            solver.solve();
            let sol = &solver.solution;
            match map_status(sol.status) {
                SolveStatus::Solved => {}
                SolveStatus::Unbounded => {
                    return Err(CcgError::Unbounded {
                        op: "from_halfspaces",
                    });
                }
                SolveStatus::Infeasible => {
                    return Err(CcgError::EmptySet {
                        op: "from_halfspaces",
                    });
                }
                SolveStatus::Failed(why) => {
                    return Err(CcgError::SolveFailed {
                        query: "polytope box",
                        reason: why.into(),
                    });
                }
            }
            let v = sol.x[i];
            if sign > 0.0 {
                hi[i] = v;
            } else {
                lo[i] = v;
            }
            duals.push((i, sign, sol.z.iter().map(|z| z.max(0.0)).collect()));
            for (mj, xj) in mean.iter_mut().zip(&sol.x) {
                *mj += xj / (2 * n) as f64;
            }
        }
    }
    // The hypothesis box B_M: the estimate doubled (plus 1e-6 relative).
    let reach: Vec<f64> = (0..n)
        .map(|i| {
            let mid = 0.5 * lo[i] + 0.5 * hi[i];
            let half = (hi[i] - lo[i]).abs() + 1e-6 * (1.0 + mid.abs());
            mid.abs() + 2.0 * half
        })
        .collect();
    let (mut clo, mut chi) = (vec![0.0; n], vec![0.0; n]);
    for (i, sign, z) in duals {
        let (kz, kz_err) = crate::rounding::dot_with_error(k, &z);
        let mut bound = crate::rounding::add_up(kz, kz_err);
        for j in 0..n {
            let col: Vec<f64> = (0..m).map(|r| h[(r, j)]).collect();
            let target = if j == i { sign } else { 0.0 };
            let (hz, err) = crate::rounding::dot_with_error(&col, &z);
            let r = crate::rounding::add_up((hz - target).abs(), err);
            let r = crate::rounding::add_up(r, (hz - target).abs() * f64::EPSILON);
            bound = crate::rounding::add_up(bound, crate::rounding::mul_up(r, reach[j]));
        }
        if sign > 0.0 {
            chi[i] = bound;
        } else {
            clo[i] = -bound;
        }
    }
    let inside = (0..n).all(|i| -reach[i] < clo[i] && clo[i] <= chi[i] && chi[i] < reach[i]);
    // A point of P inside the hypothesis box, checked with rounding.
    let member = (0..n).all(|j| mean[j].abs() < reach[j])
        && (0..m).all(|r| {
            let row: Vec<f64> = (0..n).map(|j| h[(r, j)]).collect();
            let (v, err) = crate::rounding::dot_with_error(&row, &mean);
            crate::rounding::add_up(v, err) <= k[r]
        });
    if !inside || !member {
        return Err(CcgError::SolveFailed {
            query: "polytope box",
            reason: "the bounding box of the polytope could not be certified".into(),
        });
    }
    Ok(crate::IntervalHull { lo: clo, hi: chi })
}
