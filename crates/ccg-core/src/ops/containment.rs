//! Set-in-set containment `X ⊆ Y`: certified yes, certified no with a
//! witness, or undecided.

use crate::ccg::Ccg;
use crate::error::{Result, ensure_dim};
use crate::query::emptiness::{Containment, Emptiness};
use crate::query::support::SupportSolver;
use crate::query::volume::VolumeOptions;

use super::hrep::vertex_cover;

/// Answer of [`Ccg::contains_set`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SetContainment {
    /// `X ⊆ Y`, certified.
    Inside,
    /// `X ⊄ Y`, certified by a point of `X` outside `Y`.
    NotInside {
        /// A point certified inside `X` ([`Ccg::contains_point`], `Inside`)
        /// and proved outside `Y` (a certified support half-space of `Y` or a
        /// checked infeasibility certificate excludes it).
        witness: Vec<f64>,
    },
    /// Neither could be certified within the budget (the sets touch, or the
    /// outer cover of `X` is too loose).
    Undecided,
}

/// Most coordinates for the box-corner test (`2ⁿ` corners).
const MAX_CORNER_DIM: usize = 10;

impl Ccg {
    /// Whether `other ⊆ self` (`X = other`, `Y = self`).
    ///
    /// * **No.** Points certified inside `X` (its centre, and its support
    ///   points in `±e_i` and in `2n` fixed directions, pulled towards the
    ///   centre until [`Ccg::contains_point`] says `Inside`) are tested
    ///   against `Y`: a point beyond a certified support half-space of `Y` in
    ///   its own direction, or certified outside `Y`, is a witness.
    /// * **Yes.** If `Y` contains the `2ⁿ` corners of the certified interval
    ///   hull of `X` (`n ≤ 10`), it contains the hull (convexity). Otherwise,
    ///   for `2 ≤ n ≤ MAX_VOLUME_DIM`, the certified cover of `X` by scaled
    ///   cones ([`Ccg::outer_vertex_set`]) gives points `o` and `q_k` with
    ///   `X ⊆ conv({o} ∪ {q_k})`; `Y` must contain `o` and, around each
    ///   `q_k`, the `2n` points `q_k ± ε e_i` with `ε = 10⁻⁹(‖q_k‖_∞ + 1)`,
    ///   whose hull holds every point within the rounding of `q_k` of it.
    /// * Otherwise undecided.
    ///
    /// An empty `X` is inside any `Y`.
    ///
    /// # Comparison
    /// CORA's `conZonotope/contains_` decides containment exactly by vertex
    /// or halfspace enumeration (`exact`, exponential), or incompletely by the
    /// linear program of Sadraddini and Tedrake (`approx`: a yes when the LP
    /// is feasible), with a tolerance and the LP solution taken at its word;
    /// its sampling methods search for a counterexample, as the witness
    /// search here does. ZonoOpt offers point containment only. Here both
    /// answers are certificates (no tolerance), the doubt is reported as
    /// [`SetContainment::Undecided`], and the cost is set by the budget.
    ///
    /// # Soundness
    /// `Inside` rests on point containments certified by
    /// [`Ccg::contains_point`] and, for the cover, on the certificate of
    /// [`Ccg::volume_bounds`]'s outer bound (every point of `X` lies in a
    /// cone scaled to a certified support plane). `NotInside`'s witness is
    /// certified inside `X` and outside `Y`. The cost grows with the cover:
    /// `(2n + 1)` point tests per vertex of `X`'s inner hull.
    ///
    /// # Errors
    /// [`crate::CcgError::DimensionMismatch`] for different dimensions; solver
    /// setup errors; bad `options` as [`Ccg::volume_bounds`].
    ///
    /// # Examples
    /// ```
    /// use ccg_core::{Ccg, SetContainment, VolumeOptions};
    /// let big = Ccg::ball_l2(&[0.0, 0.0], 2.0).unwrap();
    /// let small = Ccg::interval(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
    /// let opts = VolumeOptions::default();
    /// assert_eq!(big.contains_set(&small, &opts).unwrap(), SetContainment::Inside);
    /// let far = small.translate(&[2.0, 0.0]).unwrap();
    /// assert!(matches!(big.contains_set(&far, &opts).unwrap(), SetContainment::NotInside { .. }));
    /// ```
    pub fn contains_set(&self, other: &Ccg, options: &VolumeOptions) -> Result<SetContainment> {
        ensure_dim("contains_set", self.dim(), other.dim())?;
        let n = self.dim();
        if other.emptiness()? == Emptiness::Empty {
            return Ok(SetContainment::Inside);
        }
        if let Some(witness) = witness_search(self, other)? {
            return Ok(SetContainment::NotInside { witness });
        }
        // Yes by the corners of X's certified box.
        if n <= MAX_CORNER_DIM {
            let hull = other.interval_hull()?;
            if hull.lo.iter().chain(&hull.hi).all(|v| v.is_finite()) {
                let mut all = true;
                for mask in 0..(1usize << n) {
                    let corner: Vec<f64> = (0..n)
                        .map(|k| {
                            if mask >> k & 1 == 1 {
                                hull.hi[k]
                            } else {
                                hull.lo[k]
                            }
                        })
                        .collect();
                    if !matches!(self.contains_point(&corner)?, Containment::Inside { .. }) {
                        all = false;
                        break;
                    }
                }
                if all {
                    return Ok(SetContainment::Inside);
                }
            }
        }
        if !(2..=crate::MAX_VOLUME_DIM).contains(&n) {
            return Ok(SetContainment::Undecided);
        }
        // Yes by the certified cover of X.
        let points = match vertex_cover(other, options, "contains_set") {
            Ok((points, _)) => points,
            Err(crate::CcgError::SolveFailed { .. } | crate::CcgError::Unbounded { .. }) => {
                return Ok(SetContainment::Undecided);
            }
            Err(e) => return Err(e),
        };
        for (k, q) in points.iter().enumerate() {
            let inside = |p: &[f64]| -> Result<bool> {
                Ok(matches!(
                    self.contains_point(p)?,
                    Containment::Inside { .. }
                ))
            };
            if !inside(q)? {
                return Ok(SetContainment::Undecided);
            }
            if k == 0 {
                // The apex is a point of X itself, not a rounded one.
                continue;
            }
            let eps = 1e-9 * (q.iter().fold(0.0_f64, |m, v| m.max(v.abs())) + 1.0);
            for i in 0..n {
                for s in [1.0, -1.0] {
                    let mut p = q.clone();
                    p[i] += s * eps;
                    if !inside(&p)? {
                        return Ok(SetContainment::Undecided);
                    }
                }
            }
        }
        Ok(SetContainment::Inside)
    }
}

/// A point certified in `x` and outside `y`, if the search finds one.
fn witness_search(y: &Ccg, x: &Ccg) -> Result<Option<Vec<f64>>> {
    let n = x.dim();
    let centre = match x.center() {
        Ok(c) if matches!(x.contains_point(&c)?, Containment::Inside { .. }) => Some(c),
        Ok(_) | Err(crate::CcgError::SolveFailed { .. }) => None,
        Err(e) => return Err(e),
    };
    if let Some(c) = &centre
        && y.contains_point(c)? == Containment::Outside
    {
        return Ok(Some(c.clone()));
    }
    let Some(c) = centre else {
        return Ok(None);
    };
    let mut dirs: Vec<Vec<f64>> = Vec::new();
    for k in 0..n {
        for s in [1.0, -1.0] {
            let mut d = vec![0.0; n];
            d[k] = s;
            dirs.push(d);
        }
    }
    let mut state: u64 = 0x0ddc_0ffe_e15e_ed00;
    for _ in 0..2 * n {
        let d: Vec<f64> = (0..n)
            .map(|_| {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect();
        dirs.push(d);
    }
    let mut sx = SupportSolver::new(x)?;
    let mut sy = SupportSolver::new(y)?;
    for d in &dirs {
        let Some(p) = sx.support(d)?.point else {
            continue;
        };
        let hy = sy.support(d)?.upper;
        for theta in [1e-6, 1e-4, 1e-2] {
            let q: Vec<f64> = p
                .iter()
                .zip(&c)
                .map(|(a, b)| b + (1.0 - theta) * (a - b))
                .collect();
            if !matches!(x.contains_point(&q)?, Containment::Inside { .. }) {
                continue;
            }
            // dᵀq > h̄_Y(d) beyond rounding proves q ∉ Y.
            let (mut v, mut a) = (0.0, 0.0);
            for (di, qi) in d.iter().zip(&q) {
                v += di * qi;
                a += (di * qi).abs();
            }
            if v - (n as f64 + 2.0) * f64::EPSILON * a > hy
                || y.contains_point(&q)? == Containment::Outside
            {
                return Ok(Some(q));
            }
            break;
        }
    }
    Ok(None)
}
