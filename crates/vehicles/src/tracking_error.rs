//! How well a vehicle follows the observer's model `p_{k+1} = p_k + Δt u_k + w_k` (eq. 12),
//! and helpers to choose initial states and speed limits that keep `‖w_k‖∞ ≤ w_max`.

use rand::Rng;

use crate::error::{VehicleError, finite2, non_negative, positive};
use crate::medusa::{MedusaParams, VelocityTracker};
use crate::vehicle::{Vehicle, simulate};

/// The realised disturbance of a run against the single-integrator model (12)–(13).
///
/// For positions `p_0 … p_K` and inputs `u_0 … u_{K−1}`, the residual of step `k` is
/// `w_k = p_{k+1} − p_k − Δt u_k` (m). The observer is sound only if
/// `‖w_k‖∞ ≤ w_max` for every `k`; [`keeps_bound`](Self::keeps_bound) checks that.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TrackingErrorStats {
    /// Residual vectors `w_k`, m.
    pub residuals: Vec<[f64; 2]>,
    /// Per-step `‖w_k‖∞`, m.
    pub per_step: Vec<f64>,
    /// `max_k ‖w_k‖∞`, m (0 for an empty run).
    pub max: f64,
    /// Index `k` attaining [`max`](Self::max) (the first one on ties); `None` for an empty run.
    pub argmax: Option<usize>,
    /// Mean of `‖w_k‖∞`, m (0 for an empty run).
    pub mean: f64,
}

impl TrackingErrorStats {
    /// True if every step satisfies `‖w_k‖∞ ≤ w_max`.
    pub fn keeps_bound(&self, w_max: f64) -> bool {
        self.max <= w_max
    }

    /// Indices `k` of the steps with `‖w_k‖∞ > w_max`.
    pub fn violations(&self, w_max: f64) -> Vec<usize> {
        self.per_step
            .iter()
            .enumerate()
            .filter(|&(_, &e)| e > w_max)
            .map(|(k, _)| k)
            .collect()
    }

    /// The first step with `‖w_k‖∞ > w_max`, if any.
    pub fn first_violation(&self, w_max: f64) -> Option<usize> {
        self.per_step.iter().position(|&e| e > w_max)
    }

    /// Number of steps.
    pub fn len(&self) -> usize {
        self.per_step.len()
    }

    /// True for a run with no steps.
    pub fn is_empty(&self) -> bool {
        self.per_step.is_empty()
    }
}

/// Measures the tracking error of a recorded run against `p_{k+1} = p_k + Δt u_k + w_k`.
///
/// `positions` must hold `inputs.len() + 1` positions `p_0 … p_K` (as returned by
/// [`simulate`]); `dt` is the control period `Δt`, s.
///
/// ```
/// use vehicles::tracking_error;
/// let positions = [[0.0, 0.0], [0.5, 0.0], [1.05, -0.02]];
/// let inputs = [[1.0, 0.0], [1.0, 0.0]];
/// let stats = tracking_error(&positions, &inputs, 0.5)?;
/// assert!((stats.max - 0.05).abs() < 1e-12);
/// assert_eq!(stats.argmax, Some(1));
/// assert!(stats.keeps_bound(0.1));
/// # Ok::<(), vehicles::VehicleError>(())
/// ```
///
/// # Errors
/// [`VehicleError::LengthMismatch`] if the lengths do not match,
/// [`VehicleError::InvalidParameter`] if `dt` is not finite and positive,
/// [`VehicleError::NonFinite`] if a position or input is not finite.
pub fn tracking_error(
    positions: &[[f64; 2]],
    inputs: &[[f64; 2]],
    dt: f64,
) -> Result<TrackingErrorStats, VehicleError> {
    positive("dt", dt)?;
    if positions.len() != inputs.len() + 1 {
        return Err(VehicleError::LengthMismatch {
            positions: positions.len(),
            inputs: inputs.len(),
        });
    }
    let mut stats = TrackingErrorStats {
        residuals: Vec::with_capacity(inputs.len()),
        per_step: Vec::with_capacity(inputs.len()),
        ..TrackingErrorStats::default()
    };
    let mut sum = 0.0;
    for (k, u) in inputs.iter().enumerate() {
        let p0 = finite2("position", positions[k])?;
        let p1 = finite2("position", positions[k + 1])?;
        let u = finite2("input", *u)?;
        let w = [p1[0] - p0[0] - dt * u[0], p1[1] - p0[1] - dt * u[1]];
        let e = w[0].abs().max(w[1].abs());
        if stats.argmax.is_none() || e > stats.max {
            stats.max = e;
            stats.argmax = Some(k);
        }
        sum += e;
        stats.residuals.push(w);
        stats.per_step.push(e);
    }
    if !inputs.is_empty() {
        stats.mean = sum / inputs.len() as f64;
    }
    Ok(stats)
}

/// Drives `vehicle` through `inputs` (see [`simulate`]) and measures its tracking error.
///
/// To probe a configuration without disturbing it, pass a clone.
///
/// # Errors
/// The errors of [`simulate`] and [`tracking_error`].
pub fn measure_tracking_error<V: Vehicle + ?Sized>(
    vehicle: &mut V,
    inputs: &[[f64; 2]],
    period: f64,
    rng: &mut dyn Rng,
) -> Result<TrackingErrorStats, VehicleError> {
    let positions = simulate(vehicle, inputs, period, rng)?;
    tracking_error(&positions, inputs, period)
}

/// A speed limit (m/s) whose steady thrust is `thrust_fraction` of the surge force limit.
///
/// With the default parameters and `thrust_fraction = 1` this is `√(30/27.5) ≈ 1.044 m/s`,
/// the fastest the feed-forward tracker can hold; `0.9` gives ≈ 0.99 m/s. Apply the same
/// limit to the references seen by the vehicle and by the observer (see [`saturate_speed`]).
///
/// ```
/// use vehicles::{MedusaParams, VelocityTracker, recommended_speed_limit};
/// let s = recommended_speed_limit(&MedusaParams::default(), &VelocityTracker::default(), 0.9)?;
/// assert!((s - (27.0f64 / 27.5).sqrt()).abs() < 1e-12);
/// # Ok::<(), vehicles::VehicleError>(())
/// ```
///
/// # Errors
/// [`VehicleError::InvalidParameter`] unless `0 < thrust_fraction <= 1`, or if the
/// parameters or tracker are invalid.
pub fn recommended_speed_limit(
    params: &MedusaParams,
    tracker: &VelocityTracker,
    thrust_fraction: f64,
) -> Result<f64, VehicleError> {
    params.validate()?;
    tracker.validate()?;
    if !(thrust_fraction > 0.0 && thrust_fraction <= 1.0) {
        return Err(VehicleError::InvalidParameter {
            name: "thrust_fraction",
            value: thrust_fraction,
            expected: "in (0, 1]",
        });
    }
    Ok(params.sustainable_speed(thrust_fraction * tracker.max_surge_force))
}

/// Checks that the AUV can hold `speed_limit` (m/s) with its saturated thrust.
///
/// ```
/// use vehicles::{MedusaParams, VelocityTracker, check_speed_limit};
/// let (p, t) = (MedusaParams::default(), VelocityTracker::default());
/// assert!(check_speed_limit(&p, &t, 1.0).is_ok());
/// assert!(check_speed_limit(&p, &t, 1.1).is_err());
/// ```
///
/// # Errors
/// [`VehicleError::SpeedLimitUnreachable`] if it cannot,
/// [`VehicleError::InvalidParameter`] for a negative or NaN limit or invalid parameters.
pub fn check_speed_limit(
    params: &MedusaParams,
    tracker: &VelocityTracker,
    speed_limit: f64,
) -> Result<(), VehicleError> {
    params.validate()?;
    tracker.validate()?;
    non_negative("speed_limit", speed_limit)?;
    let sustainable = tracker.max_sustainable_speed(params);
    if speed_limit > sustainable {
        return Err(VehicleError::SpeedLimitUnreachable {
            limit: speed_limit,
            sustainable,
        });
    }
    Ok(())
}

/// Scales `velocity` down to norm `max_speed` if it is faster; otherwise returns it unchanged.
///
/// A non-finite or negative `max_speed` is treated as "no limit" only if it is `+inf`;
/// otherwise (NaN, negative) the zero vector is returned, the safe choice for a vehicle.
///
/// ```
/// let u = vehicles::saturate_speed([3.0, 4.0], 1.0);
/// assert!((u[0] - 0.6).abs() < 1e-15 && (u[1] - 0.8).abs() < 1e-15);
/// assert_eq!(vehicles::saturate_speed([0.3, 0.4], 1.0), [0.3, 0.4]);
/// ```
pub fn saturate_speed(velocity: [f64; 2], max_speed: f64) -> [f64; 2] {
    if max_speed.is_nan() || max_speed < 0.0 {
        return [0.0, 0.0];
    }
    let speed = velocity[0].hypot(velocity[1]);
    if speed > max_speed {
        let s = max_speed / speed;
        [velocity[0] * s, velocity[1] * s]
    } else {
        velocity
    }
}

/// The largest step change of course (rad) at constant `speed` for which the velocity
/// mismatch alone stays inside the bound: `Δt ‖u_k − u_{k−1}‖₂ ≤ w_max`, i.e.
/// `2 Δt s sin(Δψ/2) ≤ w_max`.
///
/// The AUV cannot turn within one period, so during the first period after a course change
/// it still moves roughly along the old reference; this is a first-order guide for rate
/// limiting the references (0.40 rad ≈ 23° at 0.5 m/s, `Δt = 0.5 s`, `w_max = 0.1 m`; the
/// default Medusa then measures 0.097 m), not a guarantee, and it says nothing about
/// repeated changes. Verify a run with [`tracking_error`]. Returns π when any course change is
/// fine (`w_max ≥ 2 Δt s`), and 0 for invalid (NaN or negative) arguments.
///
/// ```
/// let a = vehicles::max_course_change(0.5, 0.5, 0.1);
/// assert!((a - 2.0 * 0.2f64.asin()).abs() < 1e-15);
/// ```
pub fn max_course_change(speed: f64, dt: f64, w_max: f64) -> f64 {
    if !(speed >= 0.0 && dt >= 0.0 && w_max >= 0.0) {
        return 0.0;
    }
    let ratio = w_max / (2.0 * dt * speed);
    if ratio.is_nan() || ratio >= 1.0 {
        std::f64::consts::PI
    } else {
        2.0 * ratio.asin()
    }
}

/// Moves `previous` towards `next` by at most `max_delta` (m/s, Euclidean): a reference rate
/// limiter. Apply the limited reference to both the vehicle and the observer.
///
/// `max_delta = w_max / Δt` only bounds the first period after a *single* change (see
/// [`max_course_change`]); sustained changes accumulate lag, because the surge and yaw loops
/// relax in seconds. Choose `max_delta` from a measured run: for the default Medusa at
/// 0.5 m/s, stopping with a step leaves 0.23 m in one period (there is no braking), while a
/// ramp of 0.02 m/s per 0.5 s period keeps every period within 0.1 m (largest 0.091 m);
/// turning 90° in 10° steps per period still reaches 0.13 m.
///
/// A NaN or negative `max_delta` returns `previous`; `+inf` returns `next`.
///
/// ```
/// let u = vehicles::limit_reference_change([0.5, 0.0], [0.0, 0.5], 0.2);
/// let d = ((u[0] - 0.5f64).powi(2) + u[1].powi(2)).sqrt();
/// assert!((d - 0.2).abs() < 1e-12);
/// ```
pub fn limit_reference_change(previous: [f64; 2], next: [f64; 2], max_delta: f64) -> [f64; 2] {
    let d = [next[0] - previous[0], next[1] - previous[1]];
    let step = saturate_speed(d, max_delta);
    [previous[0] + step[0], previous[1] + step[1]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn length_mismatch_and_bad_values_are_errors() {
        let p = [[0.0, 0.0], [1.0, 0.0]];
        assert_eq!(
            tracking_error(&p, &[[1.0, 0.0], [1.0, 0.0]], 0.5),
            Err(VehicleError::LengthMismatch {
                positions: 2,
                inputs: 2
            })
        );
        assert!(tracking_error(&p, &[[1.0, 0.0]], 0.0).is_err());
        assert!(tracking_error(&p, &[[f64::NAN, 0.0]], 0.5).is_err());
        assert!(tracking_error(&[[0.0, 0.0], [f64::INFINITY, 0.0]], &[[1.0, 0.0]], 0.5).is_err());
    }

    #[test]
    fn empty_run_has_zero_error() {
        let s = tracking_error(&[[1.0, 2.0]], &[], 0.5).unwrap();
        assert!(s.is_empty());
        assert_eq!((s.max, s.mean, s.argmax), (0.0, 0.0, None));
        assert!(s.keeps_bound(0.0));
    }

    #[test]
    fn violations_are_listed() {
        let positions = [[0.0, 0.0], [0.5, 0.0], [1.0, 0.3], [1.5, 0.3]];
        let inputs = [[1.0, 0.0]; 3];
        let s = tracking_error(&positions, &inputs, 0.5).unwrap();
        assert_eq!(s.violations(0.1), vec![1]);
        assert_eq!(s.first_violation(0.1), Some(1));
        assert!(!s.keeps_bound(0.1));
        assert!((s.residuals[1][1] - 0.3).abs() < 1e-15);
        assert!((s.mean - 0.1).abs() < 1e-12);
    }

    #[test]
    fn speed_limit_helpers() {
        let (p, t) = (MedusaParams::default(), VelocityTracker::default());
        let s = recommended_speed_limit(&p, &t, 1.0).unwrap();
        assert!(check_speed_limit(&p, &t, s).is_ok());
        assert!(matches!(
            check_speed_limit(&p, &t, s + 1e-6),
            Err(VehicleError::SpeedLimitUnreachable { .. })
        ));
        assert!(check_speed_limit(&p, &t, f64::NAN).is_err());
        assert!(recommended_speed_limit(&p, &t, 0.0).is_err());
        assert!(recommended_speed_limit(&p, &t, 1.5).is_err());
        assert!(recommended_speed_limit(&p, &t, f64::NAN).is_err());
        assert_eq!(saturate_speed([1.0, 1.0], f64::NAN), [0.0, 0.0]);
        assert_eq!(saturate_speed([1.0, 1.0], f64::INFINITY), [1.0, 1.0]);
    }

    #[test]
    fn course_change_and_rate_limit_helpers() {
        assert_eq!(max_course_change(0.0, 0.5, 0.1), std::f64::consts::PI);
        assert_eq!(max_course_change(0.05, 0.5, 0.1), std::f64::consts::PI);
        assert_eq!(max_course_change(f64::NAN, 0.5, 0.1), 0.0);
        assert_eq!(max_course_change(0.5, 0.5, -0.1), 0.0);
        // The predicted change makes the reference jump by exactly w_max / Δt.
        let a = max_course_change(0.8, 0.5, 0.1);
        let jump = [0.8 * a.cos() - 0.8, 0.8 * a.sin()];
        assert!((0.5 * jump[0].hypot(jump[1]) - 0.1).abs() < 1e-12);
        assert_eq!(
            limit_reference_change([0.1, 0.0], [0.2, 0.0], 1.0),
            [0.2, 0.0]
        );
        assert_eq!(
            limit_reference_change([0.1, 0.0], [0.2, 0.0], f64::NAN),
            [0.1, 0.0]
        );
    }
}
