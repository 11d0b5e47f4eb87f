//! Weak-duality certificates: sound bounds from any multipliers.
//!
//! For `Z = (G, c, A, b, C)` and any `λ ∈ ℝ^{n_c}`, Lagrangian duality gives
//!
//! ```math
//! \sup_{\xi \in C,\ A\xi = b} g^\top\xi \;\le\; b^\top\lambda + \sum_j \sigma_{C_j}(g_j - A_j^\top\lambda),
//! ```
//!
//! whatever the accuracy of `λ`. With `g = Gᵀd` this bounds `h_Z(d) − dᵀc`;
//! with `g = 0` a negative right-hand side proves `Z = ∅`.
//! The evaluation below rounds every step outward with the error model of
//! `rounding` (`γ_n Σ|terms| + nη₀` per residual entry, relative to the
//! magnitudes of `g`, `A`, `λ` and `b`), so the returned number is an upper
//! bound of the exact right-hand side, hence of the supremum. The offsets `b`
//! may be known only to within `b_err` (a right-hand side `p − c` of
//! [`crate::Ccg::contains_point`] rounded once): the term `bᵀλ` then pays
//! `Σ b_err_i |λ_i|`.

use std::sync::OnceLock;

use crate::block::Block;
use crate::ccg::{Ccg, mat_t_vec};
use crate::rounding::{add_up, dot_error, max_abs_up, norm2_up, sub_down, sum_up};

/// An evaluated weak-duality bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DualBound {
    /// The bound, rounded upward (may be `+∞`).
    pub value: f64,
}

/// Weak-duality bounds on one set, with a **multiplier repair** for the
/// unbounded blocks (second-order cones and orthants).
///
/// # Why a repair is needed
/// For a cone block `K_j` the block term is `σ_{K_j}(y_j) = 0` if
/// `−y_j ∈ K_j` (`K_j` is self-dual) and `+∞` otherwise, with
/// `y_j = g_j − A_jᵀλ`. At an optimal `λ*` the residual of an *active* cone
/// block lies on the boundary of `−K_j` (the unit disc written as
/// `{(t, x) : ‖x‖ ≤ t, t = 1}` has `y = (−λ, d)`, optimal at `λ = ‖d‖`, where
/// `−y` is on the cone's boundary). An interior-point solver returns `λ`
/// within `1e-9` of `λ*`, on either side, and after outward rounding the
/// membership test fails: the certificate is `+∞`.
///
/// # The repair
/// Any `λ` gives a valid bound, so `λ` may be moved. Let `δ` be a direction
/// with `w = Aᵀδ` strictly inside the cone on every cone block (`w_j > 0` on
/// orthant columns, `w_{j,0} > ‖w_{j,1..}‖₂` on second-order cones). Then
/// `−(g_j − A_jᵀ(λ + sδ)) = −y_j + s·w_j`, and by the triangle inequality the
/// cone margin (`min` of the orthant entries, `head − ‖tail‖₂` for the cone)
/// grows by at least `s` times the margin of `w_j`. So `s` is chosen from the
/// measured violation divided by the margin of `w` (times a safety factor), and
/// the bound is evaluated at `λ + sδ`; the price is
/// `s·(bᵀδ + Σ_balls ‖A_jᵀδ‖_*)`, of the order of the solver's dual residual.
/// `δ` depends on `(A, C)` only: it is found once per set by a small conic
/// problem (`max m` s.t. `A_Kᵀδ − m·τ ∈ K`, `‖δ‖_∞ ≤ 1`, with `τ` the
/// cone's centre direction) and cached.
///
/// # Soundness
/// The repair only *proposes* multipliers. Every proposal is evaluated by the
/// outward-rounded evaluation (cone membership checked with the rounding
/// error bound of each residual entry as margin), and the smallest evaluated
/// value is returned, so the result is an upper bound of the weak-duality
/// right-hand side for one exactly known `λ`, whatever the solver returned.
/// When no strictly interior `δ` exists (a cone column absent from `A`, or a
/// recession direction of the cone in the null space of `A`), unrepaired
/// violations give `+∞`, which is sound.
pub(crate) struct Certifier<'a> {
    set: &'a Ccg,
    /// Entrywise bound on the error of the stored `b` (empty: exact).
    b_err: Vec<f64>,
    /// `Aᵀδ` for the cached interior direction `δ` (outer `None`: not yet
    /// computed; inner `None`: no usable direction).
    interior: OnceLock<Option<Interior>>,
}

/// A repair direction `δ` and `w = Aᵀδ`, with the margin of `w` per cone block.
struct Interior {
    delta: Vec<f64>,
    w: Vec<f64>,
}

/// Safety factors tried on the step `s` (the first finite bound wins; later
/// ones cost more).
const STEP_FACTORS: [f64; 5] = [2.0, 8.0, 64.0, 1024.0, 65536.0];

impl<'a> Certifier<'a> {
    /// A certifier for `set`; the repair direction is computed on first need.
    pub(crate) fn new(set: &'a Ccg) -> Self {
        Self::with_rhs_error(set, Vec::new())
    }

    /// A certifier for the set whose exact offsets lie within `b_err` of the
    /// stored `b` (entrywise; an empty vector means `b` is exact).
    pub(crate) fn with_rhs_error(set: &'a Ccg, b_err: Vec<f64>) -> Self {
        debug_assert!(b_err.is_empty() || b_err.len() == set.n_constraints());
        Certifier {
            set,
            b_err,
            interior: OnceLock::new(),
        }
    }

    /// The certified bound `bᵀλ' + Σ_j σ_{C_j}(g_j − A_jᵀλ')`, rounded upward,
    /// minimised over `λ' ∈ {λ, repairs of λ}` (see the type's docs). `g` may
    /// be inexact by `g_err` componentwise.
    pub(crate) fn bound(&self, g: &[f64], g_err: Option<&[f64]>, lambda: &[f64]) -> DualBound {
        let set = self.set;
        debug_assert_eq!(g.len(), set.n_generators());
        debug_assert_eq!(lambda.len(), set.n_constraints());
        if !lambda.iter().all(|v| v.is_finite()) || !g.iter().all(|v| v.is_finite()) {
            return DualBound {
                value: f64::INFINITY,
            };
        }
        let first = evaluate(set, &self.b_err, g, g_err, lambda);
        if first.violations.is_empty() {
            return DualBound { value: first.value };
        }
        let mut best = first.value;
        // 1. Orthant columns with a single non-zero in `A`: shift `λ` on that
        //    row (no solve needed).
        let mut shifted = lambda.to_vec();
        let mut current = first;
        for _ in 0..3 {
            let mut moved = false;
            for v in &current.violations {
                if let Violation::Column { j, need } = *v
                    && let Some((r, a)) = single_nonzero(set, j)
                {
                    shifted[r] += need / a;
                    moved = true;
                }
            }
            if !moved {
                break;
            }
            let next = evaluate(set, &self.b_err, g, g_err, &shifted);
            let done = next.violations.is_empty();
            best = best.min(next.value);
            current = next;
            if done {
                return DualBound { value: best };
            }
        }
        // 2. The interior direction, from the solver's `λ`.
        if let Some(int) = self.interior() {
            let start = evaluate(set, &self.b_err, g, g_err, lambda);
            if let Some(step) = int.step(&start.violations) {
                for f in STEP_FACTORS {
                    let s = f * step;
                    let cand: Vec<f64> = lambda
                        .iter()
                        .zip(&int.delta)
                        .map(|(l, d)| l + s * d)
                        .collect();
                    let e = evaluate(set, &self.b_err, g, g_err, &cand);
                    if e.value < best {
                        best = e.value;
                    }
                    if e.violations.is_empty() {
                        break;
                    }
                }
            }
        }
        DualBound { value: best }
    }

    fn interior(&self) -> Option<&Interior> {
        self.interior
            .get_or_init(|| {
                let delta = super::interior_dual_direction(self.set)?;
                let w = mat_t_vec(self.set.a(), &delta);
                let int = Interior { delta, w };
                int.usable(self.set).then_some(int)
            })
            .as_ref()
    }
}

impl Interior {
    /// Margin of `w` on a cone block (`min w_j` on an orthant, `w_0 − ‖w_{1..}‖₂`
    /// on a second-order cone).
    fn margin(&self, blk: Block, range: std::ops::Range<usize>) -> f64 {
        let w = &self.w[range];
        match blk {
            Block::NonNegative(_) => w.iter().copied().fold(f64::INFINITY, f64::min),
            Block::SecondOrderCone(_) => match w.split_first() {
                Some((h, t)) => h - t.iter().map(|v| v * v).sum::<f64>().sqrt(),
                None => f64::INFINITY,
            },
            _ => f64::INFINITY,
        }
    }

    /// Whether `w` is strictly inside every cone block whose `A` columns are
    /// not all zero (relative margin `1e-9`; blocks absent from `A` cannot be
    /// repaired by any `λ` and are left alone).
    fn usable(&self, set: &Ccg) -> bool {
        let wmax = self.w.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if !wmax.is_finite() || wmax <= 0.0 || !self.delta.iter().all(|v| v.is_finite()) {
            return false;
        }
        set.block_ranges().all(|(blk, range)| {
            blk.is_ball()
                || column_block_is_zero(set, range.clone())
                || self.margin(blk, range) > 1e-9 * wmax
        })
    }

    /// The step `s` after which `−y + s·w` has, on every violated block, the
    /// violation's size as margin (before the safety factors), or `None` if a
    /// violated block cannot be moved.
    fn step(&self, violations: &[Violation]) -> Option<f64> {
        let mut s = 0.0_f64;
        for v in violations {
            let (need, m) = match v {
                Violation::Column { j, need } => (*need, self.w[*j]),
                Violation::Cone { range, need } => (
                    *need,
                    self.margin(Block::SecondOrderCone(range.len()), range.clone()),
                ),
            };
            if !m.is_finite() || m <= 0.0 {
                return None;
            }
            s = s.max(need / m);
        }
        (s.is_finite() && s > 0.0).then_some(s)
    }
}

fn column_block_is_zero(set: &Ccg, range: std::ops::Range<usize>) -> bool {
    let a = set.a();
    range
        .into_iter()
        .all(|j| (0..a.nrows()).all(|i| a[(i, j)] == 0.0))
}

/// Componentwise bounds on the rounding error of `mᵀx` as computed by
/// `mat_t_vec`: `|fl((mᵀx)_j) − (mᵀx)_j| ≤ γ_r Σ_i |m_ij x_i| + rη₀` (see
/// `rounding`). Zero for columns whose products all vanish, so exactly known
/// entries stay exact.
pub(crate) fn dot_error_bounds(m: faer::MatRef<'_, f64>, x: &[f64]) -> Vec<f64> {
    (0..m.ncols())
        .map(|j| {
            let mut mag = 0.0;
            let mut terms = 0;
            for (i, xi) in x.iter().enumerate() {
                let v = m[(i, j)];
                if v != 0.0 && *xi != 0.0 {
                    terms += 1;
                    mag += (v * xi).abs();
                }
            }
            dot_error(terms, mag)
        })
        .collect()
}

fn single_nonzero(set: &Ccg, j: usize) -> Option<(usize, f64)> {
    let a = set.a();
    let mut found = None;
    for i in 0..a.nrows() {
        let v = a[(i, j)];
        if v != 0.0 {
            if found.is_some() {
                return None;
            }
            found = Some((i, v));
        }
    }
    found
}

/// A cone-block residual not provably inside the polar cone.
#[derive(Debug, Clone)]
enum Violation {
    /// Orthant column `j`: `y_j` must decrease by `need > 0`.
    Column { j: usize, need: f64 },
    /// Second-order cone on `range`: `head − ‖tail‖` falls short by `need > 0`.
    Cone {
        range: std::ops::Range<usize>,
        need: f64,
    },
}

/// An evaluated bound and the cone blocks that made it infinite.
struct Evaluated {
    value: f64,
    violations: Vec<Violation>,
}

/// Evaluates the bound at `λ` with outward rounding.
///
/// Each residual `y_j = g_j − Σ_i A_ij λ_i` is computed in floating point with
/// the error bound `e_j = γ(|g_j| + Σ_i |A_ij λ_i|) + err(g_j) + n_j·η₀`
/// ([`dot_error`], `n_j` the number of non-zero terms), so the exact residual
/// lies in `[y_j − e_j, y_j + e_j]`. Ball blocks take the dual norm of the
/// entrywise worst magnitude `|y_j| + e_j`; an orthant column needs
/// `y_j + e_j ≤ 0`; a cone needs `−y_0 − e_0 ≥ ‖(|y_i| + e_i)_{i ≥ 1}‖₂`
/// (rounded up). Exactly zero residuals (no non-zero term) are exactly zero.
/// The total `bᵀλ + Σ_j σ_j` is accumulated upward, with the error bound of
/// `bᵀλ` and `Σ_i b_err_i |λ_i|` for inexact offsets.
fn evaluate(
    set: &Ccg,
    b_err: &[f64],
    g: &[f64],
    g_err: Option<&[f64]>,
    lambda: &[f64],
) -> Evaluated {
    let a = set.a();
    let nc = set.n_constraints();
    let mut blam = 0.0_f64;
    let mut mag = 0.0_f64;
    let mut terms = 0;
    let mut rhs_slack = 0.0_f64;
    for (i, (bi, li)) in set.b().iter().zip(lambda).enumerate() {
        if *bi != 0.0 && *li != 0.0 {
            let p = bi * li;
            blam += p;
            mag += p.abs();
            terms += 1;
        }
        if let Some(err) = b_err.get(i)
            && *err != 0.0
        {
            rhs_slack = add_up(rhs_slack, (err * li.abs()).next_up());
        }
    }
    let mut total = add_up(add_up(blam, dot_error(terms, mag)), rhs_slack);
    let mut violations = Vec::new();
    let mut y = Vec::new();
    let mut e = Vec::new();
    let mut worst = Vec::new();
    for (blk, range) in set.block_ranges() {
        y.clear();
        e.clear();
        for j in range.clone() {
            let mut yj = g[j];
            let mut mj = g[j].abs();
            let mut nz = usize::from(g[j] != 0.0);
            for i in 0..nc {
                let (aij, li) = (a[(i, j)], lambda[i]);
                if aij != 0.0 && li != 0.0 {
                    let p = aij * li;
                    nz += 1;
                    yj -= p;
                    mj += p.abs();
                }
            }
            y.push(yj);
            let input_err = g_err.map_or(0.0, |err| err[j]);
            e.push(add_up(dot_error(nz, mj), input_err));
        }
        worst.clear();
        worst.extend(y.iter().zip(&e).map(|(v, ev)| add_up(v.abs(), *ev)));
        let sigma = match blk {
            Block::Linf(_) => sum_up(&worst),
            Block::L2(_) => norm2_up(&worst),
            Block::L1(_) => max_abs_up(&worst),
            Block::NonNegative(_) => {
                let mut s = 0.0;
                for (off, (v, ev)) in y.iter().zip(&e).enumerate() {
                    let hi = add_up(*v, *ev);
                    if hi > 0.0 || hi.is_nan() {
                        s = f64::INFINITY;
                        violations.push(Violation::Column {
                            j: range.start + off,
                            need: add_up(hi, *ev) + 1e-300,
                        });
                    }
                }
                s
            }
            Block::SecondOrderCone(_) => {
                let head = sub_down(-y[0], e[0]);
                let tail = norm2_up(&worst[1..]);
                if head >= tail {
                    0.0
                } else {
                    violations.push(Violation::Cone {
                        range: range.clone(),
                        need: add_up(tail - head, sum_up(&e)) + 1e-300,
                    });
                    f64::INFINITY
                }
            }
        };
        total = add_up(total, sigma);
    }
    let value = if total.is_nan() { f64::INFINITY } else { total };
    Evaluated { value, violations }
}
