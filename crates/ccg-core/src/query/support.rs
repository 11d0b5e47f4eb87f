//! Support function `h_Z(d) = max_{x ∈ Z} dᵀx` with a certified upper bound.

use crate::block::Block;
use crate::ccg::{Ccg, dot, mat_t_vec, mat_vec};
use crate::error::{CcgError, Result, ensure_dim, ensure_finite};
use crate::rounding::{add_up, dot_with_error};
use crate::solve::{Certifier, ConicProblem, Mode, SolveStatus, dot_error_bounds};

/// How a [`SupportBound::upper`] value was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Certificate {
    /// Closed form (no equality constraints): `dᵀc + Σ_j σ_{C_j}(G_jᵀd)`, rounded up.
    ClosedForm,
    /// Weak-duality bound at the multipliers of a successful solve.
    Dual,
    /// The solve failed or was inaccurate; the bound is the weak-duality bound
    /// at the best multipliers available (the solver's, or `λ = 0`): still an
    /// upper bound, possibly loose.
    Fallback,
    /// The objective is unbounded in this direction (`upper = +∞`).
    Unbounded,
}

/// A certified support value.
///
/// `upper ≥ h_Z(d)` always holds (up to the outward rounding argued in the
/// solver module); `estimate` is the solver's primal value `dᵀx*`, which lies
/// below `h_Z(d)` up to the solver's feasibility tolerance; their difference
/// is the duality gap actually certified.
#[derive(Debug, Clone, PartialEq)]
pub struct SupportBound {
    /// Sound upper bound of `h_Z(d)`.
    pub upper: f64,
    /// The solver's primal estimate `dᵀx*` (`NaN` when no primal point exists).
    pub estimate: f64,
    /// A support point `x* = Gξ* + c` (within solver tolerance of `Z`), if found.
    pub point: Option<Vec<f64>>,
    /// How `upper` was obtained.
    pub certificate: Certificate,
}

/// Repeated support queries on one set, reusing the assembled conic problem
/// (only `q` changes between directions; the KKT structure is kept).
///
/// # Examples
/// ```
/// use ccg_core::{Ccg, SupportSolver};
/// let square = Ccg::interval(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
/// let tri = square.intersect_halfspace(&[1.0, 1.0], 0.0).unwrap();
/// let mut s = SupportSolver::new(&tri).unwrap();
/// let h = s.support(&[1.0, 0.0]).unwrap();
/// assert!(h.upper >= 1.0 && h.upper < 1.0 + 1e-6);
/// ```
pub struct SupportSolver<'a> {
    set: &'a Ccg,
    problem: Option<ConicProblem>,
    /// Weak-duality evaluation with the cone multiplier repair (its repair
    /// direction depends on the set only and is cached across directions).
    certifier: Certifier<'a>,
}

/// Relative certified gap (`upper − estimate` over `1 + |dᵀc| + ‖Gᵀd‖₁`)
/// above which a support query is re-solved with iterative refinement.
const POLISH_GAP_REL: f64 = 1e-6;

impl<'a> SupportSolver<'a> {
    /// Prepares support queries on `set`. Sets without equality constraints
    /// use the closed form and never call the solver.
    ///
    /// # Errors
    /// [`CcgError::SolveFailed`] if Clarabel rejects the assembled problem.
    pub fn new(set: &'a Ccg) -> Result<Self> {
        let problem = if set.n_constraints() > 0 && set.n_generators() > 0 {
            Some(ConicProblem::new(set, &[], Mode::Support)?)
        } else {
            None
        };
        Ok(SupportSolver {
            set,
            problem,
            certifier: Certifier::new(set),
        })
    }

    /// The set being queried.
    pub fn set(&self) -> &Ccg {
        self.set
    }

    /// Certified support value and point in direction `d`.
    ///
    /// # Soundness
    /// `upper` is the weak-duality bound `dᵀc + bᵀλ + Σ_j σ_{C_j}(G_jᵀd − A_jᵀλ)`
    /// evaluated with outward rounding at the solver's multipliers `λ` and at
    /// `λ = 0`, whichever is smaller; both are upper bounds for any `λ`. If the
    /// solver fails, the same bound is returned with [`Certificate::Fallback`].
    /// Every dot product pays the crate's error bound `γ_n Σ|a_i b_i| + nη₀`,
    /// relative to the magnitudes of `d`, `c`, `G`, `A`, `b` and `λ`, so the
    /// bound holds at every finite magnitude (far from the origin it is
    /// loose by about `u·|dᵀc|`); an overflow gives `+∞`.
    ///
    /// # Errors
    /// [`CcgError::DimensionMismatch`]/[`CcgError::NonFinite`] for a bad `d`;
    /// [`CcgError::EmptySet`] only when emptiness is *certified* (a Farkas
    /// multiplier was checked), never on the solver's word alone.
    pub fn support(&mut self, d: &[f64]) -> Result<SupportBound> {
        Ok(self.support_with_coefficients(d)?.0)
    }

    /// As [`SupportSolver::support`], also returning the generator
    /// coefficients `ξ` behind `point` (when there is a point), for callers
    /// that certify the point as a member.
    pub(crate) fn support_with_coefficients(
        &mut self,
        d: &[f64],
    ) -> Result<(SupportBound, Option<Vec<f64>>)> {
        ensure_dim("support", self.set.dim(), d.len())?;
        ensure_finite("direction", d)?;
        let set = self.set;
        // `dᵀc` and `g = Gᵀd` are rounded; their errors (relative to the
        // magnitudes of `d`, `c` and `G`) enter every bound below.
        let (dc, dc_err) = dot_with_error(d, set.c());
        let g = mat_t_vec(set.g(), d);
        let g_err = dot_error_bounds(set.g(), d);
        let Some(problem) = self.problem.as_mut() else {
            return closed_form(set, d, &g, &g_err, dc, dc_err);
        };
        let no_lambda = vec![0.0; set.n_constraints()];
        let cert = &self.certifier;
        let bound_zero = cert.bound(&g, Some(&g_err), &no_lambda).value;
        let q: Vec<f64> = g.iter().map(|v| -v).collect();
        let mut raw = problem.solve(Some(&q))?;
        let mut at_solver = cert.bound(&g, Some(&g_err), &raw.lambda).value;
        let scale = 1.0 + dc.abs() + g.iter().map(|v| v.abs()).sum::<f64>();
        if raw.status == SolveStatus::Solved && finite_vec(&raw.xi) {
            // Without iterative refinement (see `solve::settings`) a solve
            // now and then returns multipliers whose certificate is loose:
            // polish those with refinement on and keep the better bound.
            let estimate = dot(d, &point_of(set, &raw.xi));
            let gap = dc + at_solver - estimate;
            if raw.reduced_accuracy || gap.abs() > POLISH_GAP_REL * scale {
                problem.set_refinement(true)?;
                let polished = problem.solve(Some(&q));
                problem.set_refinement(false)?;
                if let Ok(p) = polished
                    && p.status == SolveStatus::Solved
                {
                    let b = cert.bound(&g, Some(&g_err), &p.lambda).value;
                    if b < at_solver && finite_vec(&p.xi) {
                        at_solver = b;
                        raw = p;
                    }
                }
            }
        }
        match raw.status {
            SolveStatus::Solved | SolveStatus::Failed(_) => {
                let inner = at_solver.min(bound_zero);
                let solved = raw.status == SolveStatus::Solved;
                let mut point = finite_vec(&raw.xi).then(|| point_of(set, &raw.xi));
                let mut estimate = point.as_ref().map_or(f64::NAN, |p| dot(d, p));
                let upper = add_up(add_up(dc, dc_err), inner);
                if estimate > upper + POLISH_GAP_REL * scale {
                    // Far beyond a certified bound (the solver's feasibility
                    // tolerance is 1e-8): the point is outside the set and
                    // must not stand for it.
                    point = None;
                    estimate = f64::NAN;
                }
                // `λ = 0` may tie with or beat the solver's multipliers (e.g.
                // on a face of a box): the solve still certified its own
                // finite bound, and `upper` is at most that.
                let certificate = if solved && at_solver.is_finite() {
                    Certificate::Dual
                } else {
                    Certificate::Fallback
                };
                let xi = point.is_some().then_some(raw.xi);
                if inner == f64::INFINITY && certificate == Certificate::Fallback {
                    // No finite certificate: +∞ is the only sound answer.
                    return Ok((
                        SupportBound {
                            upper: f64::INFINITY,
                            estimate,
                            point,
                            certificate,
                        },
                        xi,
                    ));
                }
                Ok((
                    SupportBound {
                        upper,
                        estimate,
                        point,
                        certificate,
                    },
                    xi,
                ))
            }
            SolveStatus::Infeasible => {
                let zero = vec![0.0; set.n_generators()];
                if cert.bound(&zero, None, &raw.lambda).value < 0.0 {
                    return Err(CcgError::EmptySet { op: "support" });
                }
                Ok((
                    SupportBound {
                        upper: add_up(add_up(dc, dc_err), bound_zero),
                        estimate: f64::NAN,
                        point: None,
                        certificate: Certificate::Fallback,
                    },
                    None,
                ))
            }
            SolveStatus::Unbounded => Ok((
                SupportBound {
                    upper: f64::INFINITY,
                    estimate: f64::INFINITY,
                    point: None,
                    certificate: Certificate::Unbounded,
                },
                None,
            )),
        }
    }
}

fn finite_vec(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn point_of(set: &Ccg, xi: &[f64]) -> Vec<f64> {
    let mut p = mat_vec(set.g(), xi);
    for (pi, ci) in p.iter_mut().zip(set.c()) {
        *pi += ci;
    }
    p
}

/// Closed form for sets without equality constraints: each block maximised on
/// its own. `g_err` bounds the rounding error of `g = Gᵀd`; the block values
/// are taken at the worst `g` in that range and summed with upward rounding.
fn closed_form(
    set: &Ccg,
    d: &[f64],
    g: &[f64],
    g_err: &[f64],
    dc: f64,
    dc_err: f64,
) -> Result<(SupportBound, Option<Vec<f64>>)> {
    if set.n_generators() == 0 && set.b().iter().any(|&v| v != 0.0) {
        // Rows `0 = b` with b ≠ 0: exactly empty.
        return Err(CcgError::EmptySet { op: "support" });
    }
    let mut upper = add_up(dc, dc_err);
    let mut xi = vec![0.0; set.n_generators()];
    let mut bounded = true;
    let mut worst = Vec::new();
    for (blk, range) in set.block_ranges() {
        let y = &g[range.clone()];
        // The worst case of the exact `y` within its error bounds: larger
        // magnitudes for the balls and the cone tail, larger values for the
        // orthant and the cone head (all σ's are monotone in these).
        worst.clear();
        worst.extend(
            y.iter()
                .zip(&g_err[range.clone()])
                .enumerate()
                .map(|(k, (&v, &e))| {
                    let signed = matches!(blk, Block::NonNegative(_))
                        || (matches!(blk, Block::SecondOrderCone(_)) && k == 0);
                    match (e > 0.0, signed) {
                        (false, _) => v,
                        (true, true) => (v + e).next_up(),
                        (true, false) => (v.abs() + e).next_up(),
                    }
                }),
        );
        let s = blk.support(&worst);
        if s.is_infinite() {
            bounded = false;
        }
        upper = add_up(upper, s);
        let x = &mut xi[range];
        match blk {
            Block::Linf(_) => {
                for (xi, yi) in x.iter_mut().zip(y) {
                    *xi = if *yi >= 0.0 { 1.0 } else { -1.0 };
                }
            }
            Block::L2(_) => {
                let n = y.iter().map(|v| v * v).sum::<f64>().sqrt();
                if n > 0.0 {
                    for (xi, yi) in x.iter_mut().zip(y) {
                        *xi = yi / n;
                    }
                }
            }
            Block::L1(_) => {
                if let Some((i, v)) = y
                    .iter()
                    .enumerate()
                    .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
                {
                    x[i] = if *v >= 0.0 { 1.0 } else { -1.0 };
                }
            }
            Block::SecondOrderCone(_) | Block::NonNegative(_) => {}
        }
    }
    if !bounded {
        return Ok((
            SupportBound {
                upper: f64::INFINITY,
                estimate: f64::INFINITY,
                point: None,
                certificate: Certificate::Unbounded,
            },
            None,
        ));
    }
    let p = point_of(set, &xi);
    Ok((
        SupportBound {
            upper,
            estimate: dot(d, &p),
            point: Some(p),
            certificate: Certificate::ClosedForm,
        },
        Some(xi),
    ))
}

impl Ccg {
    /// Certified support value `h_Z(d)` and a support point; see
    /// [`SupportSolver::support`]. For many directions on one set, build a
    /// [`SupportSolver`] once instead.
    ///
    /// # Paper
    /// The support function underlies every query of \[RS\] (areas, `ord_red`, the
    /// transmitted polygon).
    ///
    /// # Soundness
    /// The returned `upper` never lies below the true value, whatever the
    /// accuracy of the solve.
    ///
    /// # Errors
    /// As [`SupportSolver::support`].
    ///
    /// # Examples
    /// ```
    /// use ccg_core::Ccg;
    /// let disc = Ccg::ball_l2(&[0.0, 0.0], 2.0).unwrap();
    /// let h = disc.support(&[3.0, 4.0]).unwrap();
    /// assert!((h.upper - 10.0).abs() < 1e-9 && h.upper >= 10.0);
    /// ```
    pub fn support(&self, d: &[f64]) -> Result<SupportBound> {
        SupportSolver::new(self)?.support(d)
    }
}
