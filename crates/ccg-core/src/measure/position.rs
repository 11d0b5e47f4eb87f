//! Position measurements: GPS [RS, eq. (19)] and relative position [RS, eq. (20)].

use super::{SetFamily, outward_pad};
use crate::ccg::Ccg;
use crate::error::{CcgError, Result, ensure_finite};

/// The set of positions consistent with a position measurement with ℓ2-bounded
/// noise, `{y − v : ‖v‖₂ ≤ radius}`, as an outer bound in `family`.
///
/// Two measurements of the paper have this form:
///
/// * GPS of vehicle 1, eq. (19): `y^p_k = p^1_k + v^p_k`, `‖v^p_k‖ ≤ p_u`, so
///   `p^1_k ∈ {y^p_k − v : ‖v‖ ≤ p_u}`;
/// * relative position in the drone problem, eq. (20):
///   `y^{i,j}_k = p^i_k − p^j_k + v^{i,j}_k`, `‖v^{i,j}_k‖ ≤ p_u`, so
///   `p^i_k − p^j_k ∈ {y^{i,j}_k − v : ‖v‖ ≤ p_u}`; the observer applies it to the
///   fleet state through `C^{i,j} = (e^i − e^j)ᵀ ⊗ I₂` with
///   [`Ccg::intersect_mapped`].
///
/// The result is
///
/// * [`SetFamily::Ccg`]: the ℓ2 ball `(r I, y, ·, ·, {B₂})` — `n` generators,
///   no constraints;
/// * [`SetFamily::ConstrainedZonotope`]: its bounding box
///   `(r I, y, ·, ·, {B_∞})`, the smallest constrained zonotope of that form
///   containing the ball (area `4r²` against `πr²` in the plane);
///
/// with `r = radius + outward_pad(radius + ‖y‖_∞)`. `y` may have any dimension
/// `n ≥ 1`; a zero radius gives a tiny ball (of radius [`outward_pad`]), not a
/// point.
///
/// # Caution: the paper's GPS noise
/// Eq. (19) bounds `‖v^p‖` (read as ℓ2), but the experiments of Sec. 3.1 state
/// `‖v^p_k‖_∞ ≤ 0.1`. For ℓ∞-bounded noise the exact set is the box
/// ([`SetFamily::ConstrainedZonotope`] with the same `radius`, or
/// [`Ccg::ball_linf`]); an ℓ2 ball of radius `p_u` would **not** contain it —
/// pass `radius = √n · p_u` to get a sound disc.
///
/// # Soundness
/// Outer bound: `{y − v : ‖v‖₂ ≤ radius}` is exactly the ℓ2 ball, represented
/// exactly; the radius grows by `1e-12·(radius + ‖y‖_∞) + 1e-15`, which covers
/// the rounding of `y = fl(p + v)`. The box contains the ball.
///
/// # Errors
/// [`CcgError::NonFinite`] for NaN/∞ in `y` or `radius`;
/// [`CcgError::InvalidArgument`] for a negative radius or an empty `y`.
///
/// # Examples
/// ```
/// use ccg_core::{Ccg, Containment};
/// use ccg_core::measure::{SetFamily, position_set};
/// let gps = position_set(&[10.0, -2.0], 0.1, SetFamily::Ccg).unwrap();
/// assert_eq!((gps.n_generators(), gps.n_constraints()), (2, 0));
/// // A true position 0.1 m away (noise at its bound) is inside.
/// let p = [10.0 + 0.1 * 0.6, -2.0 - 0.1 * 0.8];
/// assert!(!matches!(gps.contains_point(&p).unwrap(), Containment::Outside));
/// // The constrained-zonotope variant is the box around the disc.
/// let bx = position_set(&[10.0, -2.0], 0.1, SetFamily::ConstrainedZonotope).unwrap();
/// assert!(bx.is_constrained_zonotope());
/// let h = bx.interval_hull().unwrap();
/// assert!(h.hi[0] >= 10.1 && h.hi[0] < 10.1 + 1e-9);
/// ```
pub fn position_set(y: &[f64], radius: f64, family: SetFamily) -> Result<Ccg> {
    ensure_finite("position measurement", y)?;
    if !radius.is_finite() {
        return Err(CcgError::NonFinite {
            what: "position noise radius",
        });
    }
    if radius < 0.0 {
        return Err(CcgError::InvalidArgument {
            op: "position_set",
            reason: format!("noise radius must be non-negative, got {radius}"),
        });
    }
    if y.is_empty() {
        return Err(CcgError::InvalidArgument {
            op: "position_set",
            reason: "the measurement has no coordinates".into(),
        });
    }
    let y_max = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let r = radius + outward_pad(radius + y_max);
    match family {
        SetFamily::Ccg => Ccg::ball_l2(y, r),
        SetFamily::ConstrainedZonotope => Ccg::ball_linf(y, r),
    }
}
