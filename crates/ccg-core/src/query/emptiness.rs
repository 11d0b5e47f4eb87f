//! Emptiness, point containment and a centre point, by Scott's scaled test.
//!
//! ```math
//! t^\star = \min\{\, t : A\xi = b,\ \|\xi_j\| \le t \text{ for every ball block } j,\ \text{cone blocks as they are} \,\}
//! ```
//!
//! `Z ≠ ∅ ⇔ t* ≤ 1` [Scott16, §3]. The solver only proposes; both verdicts
//! are checked on the original data with the rounding error model of
//! `rounding` (errors relative to the magnitudes of `A`, `b`, `G`, `c` and
//! the point), so they hold at every finite magnitude:
//!
//! * emptiness needs multipliers `μ` with `bᵀμ + Σ_j σ_{C_j}(−A_jᵀμ) < 0`
//!   (the weak-duality bound on `h_Z(0)`, evaluated with outward rounding),
//!   which proves infeasibility whatever the solver's accuracy;
//! * non-emptiness needs the solver's `ξ` to pass the primal check of
//!   `solve::feasible`: an exact correction of it, bounded through a verified
//!   right inverse of `A`, stays inside the blocks. The solver's `t*` alone
//!   is never taken as proof (far from the origin its tolerances, relative
//!   to the data, can exceed the set itself).

use crate::ccg::{Ccg, mat_vec};
use crate::error::{CcgError, Result, ensure_dim, ensure_finite};
use crate::rounding::two_sum;
use crate::solve::{Certifier, ConicProblem, Mode, PrimalCheck, RawSolution, SolveStatus};

/// Tolerance of the scaled test: a set is reported non-empty when a point
/// with certified scale margin at least `EMPTINESS_TOL` was checked, and
/// empty only with a certificate. Everything in between is
/// [`Emptiness::Undecided`].
pub const EMPTINESS_TOL: f64 = 1e-6;

/// Answer of [`Ccg::emptiness`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Emptiness {
    /// Proved empty by a checked infeasibility certificate.
    Empty,
    /// An exact point of the set was proved to exist, with every ball block
    /// of norm at most `1 − margin`, `margin ≥ EMPTINESS_TOL`.
    NonEmpty {
        /// The certified scale margin (at most `1 − t*`).
        margin: f64,
    },
    /// Within tolerance of the boundary (or no certificate): the set is
    /// non-empty or empty by at most `|margin|` in scale.
    Undecided {
        /// `t* − 1` as estimated by the solver (`NaN` if unknown).
        margin: f64,
    },
}

impl Emptiness {
    /// Whether the set was proved empty.
    pub fn is_empty(&self) -> bool {
        matches!(self, Emptiness::Empty)
    }
}

/// Answer of [`Ccg::contains_point`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Containment {
    /// The point is proved to lie in the set, with certified scale margin at
    /// least `EMPTINESS_TOL`.
    Inside {
        /// The certified scale margin.
        margin: f64,
    },
    /// The point is proved outside the set (certificate checked).
    Outside,
    /// The point is within tolerance of the boundary.
    Undecided {
        /// `t* − 1`.
        margin: f64,
    },
}

/// Scaled test on `set` with extra equalities `E ξ = f`, whose exact offsets
/// lie within `extra_err` of `f`; returns the verdict and a point `ξ` (the
/// checked one when the verdict is non-empty).
fn scaled_test(
    set: &Ccg,
    extra: &[(Vec<f64>, f64)],
    extra_err: &[f64],
) -> Result<(Emptiness, Option<Vec<f64>>)> {
    let n_eq = set.n_constraints() + extra.len();
    if set.n_generators() == 0 {
        // Rows `0 = b`: exact when every offset is exactly zero. (A rounded
        // offset `fl(p − c)` is zero only when `p = c`.)
        let rhs_zero = set
            .b()
            .iter()
            .chain(extra.iter().map(|(_, f)| f))
            .all(|&v| v == 0.0)
            && extra_err.iter().all(|&e| e == 0.0);
        return Ok(if rhs_zero {
            (Emptiness::NonEmpty { margin: 1.0 }, Some(Vec::new()))
        } else {
            (Emptiness::Empty, None)
        });
    }
    if n_eq == 0 {
        // No constraints: ξ = 0 is feasible.
        return Ok((
            Emptiness::NonEmpty { margin: 1.0 },
            Some(vec![0.0; set.n_generators()]),
        ));
    }
    let mut problem = ConicProblem::new(set, extra, Mode::Scaled)?;
    // Certificate checks use the set with the extra rows folded in.
    let augmented = with_rows(set, extra);
    let b_err: Vec<f64> = if extra_err.iter().any(|&e| e != 0.0) {
        std::iter::repeat_n(0.0, set.n_constraints())
            .chain(extra_err.iter().copied())
            .collect()
    } else {
        Vec::new()
    };
    let cert = Certifier::with_rhs_error(&augmented, b_err.clone());
    let check = PrimalCheck::new(&augmented, &b_err);
    let zero = vec![0.0; set.n_generators()];
    let farkas = |raw: &RawSolution| {
        if !raw.lambda.iter().all(|v| v.is_finite()) {
            return false;
        }
        let neg: Vec<f64> = raw.lambda.iter().map(|v| -v).collect();
        cert.bound(&zero, None, &raw.lambda).value < 0.0
            || cert.bound(&zero, None, &neg).value < 0.0
    };

    let mut raw = problem.solve(None)?;
    let mut refined = false;
    if raw.reduced_accuracy {
        // Only the reduced tolerances were met: the point may be far from
        // feasible. Solve again with iterative refinement.
        problem.set_refinement(true)?;
        refined = true;
        raw = problem.solve(None)?;
    }
    if farkas(&raw) {
        return Ok((Emptiness::Empty, None));
    }
    if let Some(v) = decide(&check, &raw) {
        return Ok(v);
    }
    // Not decided on the first try: a failed solve (iteration limit, lack of
    // progress), an unchecked infeasibility claim near the boundary, or a
    // point the check could not certify. A solver hiccup is not a marginal
    // set: solve again with refinement, then with a longer iteration budget,
    // keeping any checked answer.
    let mut last = raw;
    for attempt in 0..2 {
        if attempt == 0 && refined {
            continue;
        }
        problem.retune(true, if attempt == 0 { 200 } else { 1000 })?;
        let again = problem.solve(None)?;
        if farkas(&again) {
            return Ok((Emptiness::Empty, None));
        }
        if let Some(v) = decide(&check, &again) {
            return Ok(v);
        }
        if again.status == SolveStatus::Solved || last.status != SolveStatus::Solved {
            last = again;
        }
    }
    let t = last.t.unwrap_or(f64::NAN);
    let margin = if t.is_finite() { t - 1.0 } else { f64::NAN };
    let xi = last.xi.iter().all(|v| v.is_finite()).then_some(last.xi);
    Ok((Emptiness::Undecided { margin }, xi))
}

/// A `NonEmpty` verdict from one solve, or `None`: whatever the solver's
/// status and `t`, the returned `ξ` must pass the primal check
/// ([`PrimalCheck::certify`]) with a certified margin of at least
/// [`EMPTINESS_TOL`].
fn decide(check: &PrimalCheck, raw: &RawSolution) -> Option<(Emptiness, Option<Vec<f64>>)> {
    let p = check.certify(&raw.xi)?;
    (p.margin >= EMPTINESS_TOL).then_some((Emptiness::NonEmpty { margin: p.margin }, Some(p.xi)))
}

fn with_rows(set: &Ccg, extra: &[(Vec<f64>, f64)]) -> Ccg {
    if extra.is_empty() {
        return set.clone();
    }
    let nc = set.n_constraints();
    let ng = set.n_generators();
    let a = faer::Mat::from_fn(nc + extra.len(), ng, |i, j| {
        if i < nc {
            set.a()[(i, j)]
        } else {
            extra[i - nc].0[j]
        }
    });
    let mut b = set.b().to_vec();
    b.extend(extra.iter().map(|(_, f)| *f));
    Ccg::from_parts_unchecked(
        set.g().to_owned(),
        set.c().to_vec(),
        a,
        b,
        set.blocks().to_vec(),
    )
}

/// The checked generator coefficients of a point deep inside the set (the
/// scaled test's, projected), or `None` unless the set is certified
/// non-empty.
pub(crate) fn interior_coefficients(set: &Ccg) -> Result<Option<Vec<f64>>> {
    Ok(match scaled_test(set, &[], &[])? {
        (Emptiness::NonEmpty { .. }, xi) => xi,
        _ => None,
    })
}

impl Ccg {
    /// Decides whether the set is empty, by the scaled test `t* ≤ 1`.
    ///
    /// # Soundness
    /// Both verdicts are proofs about the stored data, at every finite
    /// magnitude, with rounding accounted for as in the crate's error model
    /// (`γ_n Σ|a_i b_i| + nη₀` per dot product, relative to the magnitudes
    /// of `A`, `b` and the multipliers or the point).
    /// [`Emptiness::Empty`] is returned only with a checked Farkas
    /// certificate. [`Emptiness::NonEmpty`] means a returned `ξ` was
    /// *checked*: an exact correction `ξ − δ` with `Aδ = Aξ − b`, bounded
    /// through a verified right inverse of `A`, stays in the blocks with
    /// margin at least [`EMPTINESS_TOL`]; the solver's `t*` is never taken
    /// on its word. A failed or unverifiable solve is first repeated with
    /// iterative refinement and a longer iteration budget; only when no
    /// attempt is decided is the answer [`Emptiness::Undecided`], never a
    /// guess. Sets whose rows are dependent (other than exact power-of-two
    /// multiples) or number more than 400 cannot be certified non-empty:
    /// a rounded dependent system is empty in exact arithmetic more often
    /// than not.
    ///
    /// # Errors
    /// [`CcgError::SolveFailed`] if the problem cannot be set up.
    ///
    /// # Examples
    /// ```
    /// use ccg_core::{Ccg, Emptiness};
    /// let a = Ccg::ball_l2(&[0.0, 0.0], 1.0).unwrap();
    /// let b = Ccg::ball_l2(&[3.0, 0.0], 1.0).unwrap();
    /// assert_eq!(a.intersect(&b).unwrap().emptiness().unwrap(), Emptiness::Empty);
    /// let c = Ccg::ball_l2(&[1.5, 0.0], 1.0).unwrap();
    /// assert!(matches!(a.intersect(&c).unwrap().emptiness().unwrap(), Emptiness::NonEmpty { .. }));
    /// ```
    pub fn emptiness(&self) -> Result<Emptiness> {
        Ok(scaled_test(self, &[], &[])?.0)
    }

    /// Decides whether `p ∈ Z`: the scaled test on `{ξ : Gξ = p − c, Aξ = b}`.
    ///
    /// # Soundness
    /// As [`Ccg::emptiness`]: `Outside` and `Inside` are both certified
    /// (`Inside` with a scale margin of at least [`EMPTINESS_TOL`]); boundary
    /// points are `Undecided`. The offsets `p − c` are rounded once; their
    /// exact rounding errors (TwoSum) enter both certificates, so a point
    /// far from the origin is judged against the exact `p − c`, not against
    /// its rounded value.
    ///
    /// # Errors
    /// Dimension mismatch or non-finite `p`.
    pub fn contains_point(&self, p: &[f64]) -> Result<Containment> {
        ensure_dim("contains_point", self.dim(), p.len())?;
        ensure_finite("point", p)?;
        let g = self.g();
        let mut err = Vec::with_capacity(self.dim());
        let extra: Vec<(Vec<f64>, f64)> = (0..self.dim())
            .map(|i| {
                let row = (0..self.n_generators()).map(|j| g[(i, j)]).collect();
                let (f, e) = two_sum(p[i], -self.c()[i]);
                err.push(if e.is_finite() {
                    e.abs()
                } else {
                    f64::INFINITY
                });
                (row, f)
            })
            .collect();
        if extra.iter().any(|(_, f)| !f.is_finite()) {
            // `p − c` overflows: nothing can be certified.
            return Ok(Containment::Undecided { margin: f64::NAN });
        }
        Ok(match scaled_test(self, &extra, &err)?.0 {
            Emptiness::Empty => Containment::Outside,
            Emptiness::NonEmpty { margin } => Containment::Inside { margin },
            Emptiness::Undecided { margin } => Containment::Undecided { margin },
        })
    }

    /// A deterministic point of the set: `c + Gξ*` where `ξ*` solves the scaled
    /// test, i.e. the point whose generator coefficients are smallest in the
    /// block norms (the Chebyshev centre in generator space). For a set without
    /// constraints this is `c`.
    ///
    /// # Soundness
    /// Not a certificate: the point is `c + Gξ` rounded, for the solver's
    /// `ξ` (projected onto `Aξ = b` when the set was certified non-empty, in
    /// which case an exact member lies within the rounding of `c + Gξ` and
    /// `‖G‖` times the certified correction).
    /// It is deterministic: the same set gives the same point, bit for bit, on
    /// every machine running the same build.
    ///
    /// # Errors
    /// [`CcgError::EmptySet`] if the set is proved empty; [`CcgError::SolveFailed`]
    /// if no finite point came back.
    pub fn center(&self) -> Result<Vec<f64>> {
        let (verdict, xi) = scaled_test(self, &[], &[])?;
        if verdict.is_empty() {
            return Err(CcgError::EmptySet { op: "center" });
        }
        let xi = xi.ok_or_else(|| CcgError::SolveFailed {
            query: "center",
            reason: "no finite point".into(),
        })?;
        let mut p = mat_vec(self.g(), &xi);
        for (pi, ci) in p.iter_mut().zip(self.c()) {
            *pi += ci;
        }
        Ok(p)
    }
}
