//! The velocity tracker of the Medusa: feed-forward surge thrust (27) and proportional yaw
//! moment (28), with actuator saturation.

use std::f64::consts::PI;

use super::params::MedusaParams;
use crate::error::{VehicleError, non_negative, positive, positive_or_inf};

/// Wraps an angle to the interval (−π, π].
///
/// ```
/// use std::f64::consts::PI;
/// use vehicles::wrap_angle;
/// assert_eq!(wrap_angle(PI), PI);
/// assert_eq!(wrap_angle(-PI), PI);
/// assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
/// ```
pub fn wrap_angle(angle: f64) -> f64 {
    let a = angle.rem_euclid(2.0 * PI);
    if a > PI { a - 2.0 * PI } else { a }
}

/// Configuration of the velocity tracker of §2.3.1.
///
/// * Surge, eq. (27), feed-forward (no speed sensor): `τ_u = d_u ‖u_k‖ + d_uu ‖u_k‖²`. The
///   paper prints a minus sign before the quadratic term, which assumes Fossen's negative
///   hydrodynamic derivative; with the positive drags of (26a) this is the force that holds
///   `‖u_k‖` in steady state. The thrust is clamped to `±max_surge_force`; the vehicle never
///   reverses (it turns instead).
/// * Yaw, eq. (28): `τ_r = k_r · wrap(ang(u_k) − θ)`, the error wrapped to (−π, π] so the
///   vehicle turns the short way, clamped to `±max_yaw_torque`. It is evaluated continuously
///   inside the integration (the heading is measured in real time by the AHRS). When
///   `‖u_k‖ <= speed_epsilon` the direction of `u_k` is meaningless, so the previous heading
///   reference is held (or the current heading, if there is none yet).
///
/// # The default gain `k_r = 5 N·m/rad`
/// Linearised, the yaw loop is `m_r θ̈ + d_r θ̇ + k_r θ = k_r θ_ref`, so its envelope decays
/// at `d_r / (2 m_r) ≈ 0.45 s⁻¹` whatever `k_r` (a pure P controller cannot speed up
/// settling); the gain trades rise time (`ω_n = √(k_r/m_r)`) against overshoot
/// (`ζ = d_r / (2√(k_r m_r))`). `k_r = 5` gives `ω_n ≈ 1.04 rad/s`, `ζ ≈ 0.43` (about 22 %
/// overshoot in the linear regime) and stays out of the 6 N·m saturation for heading errors
/// below 1.2 rad (69°).
///
/// What the observer cares about is the tracking error against the single integrator.
/// Surveyed at 0.5 m/s with gains 0.5–20: on curved references the heading lags by about
/// `ω d_r / k_r`, so the error falls as `k_r` grows (circle at 0.05 rad/s: largest per-step
/// error 0.068 m at `k_r = 0.5`, 0.034 m at 2, 0.022 m at 5, 0.013 m at 20), with
/// diminishing returns above ≈ 5 as the torque limit takes over, while the overshoot
/// grows (`ζ = 0.21` at 20). After a *step* change of course the first period's error is set
/// by the yaw inertia and is almost independent of `k_r` (20°: ≈ 0.085 m for every gain).
/// 5 is the middle of the 2–20 range suggested by the linear analysis: well damped enough,
/// unsaturated for moderate turns, and within ≈ 25 % of the stiffest gain's error.
///
/// ```
/// use vehicles::{MedusaParams, VelocityTracker};
/// let t = VelocityTracker::default();
/// let p = MedusaParams::default();
/// assert_eq!(t.surge_force(&p, 0.5), 27.5 * 0.25);
/// assert_eq!(t.surge_force(&p, 2.0), 30.0); // saturated
/// assert_eq!(t.yaw_moment(1.0, 0.0), 5.0);
/// assert_eq!(t.yaw_moment(2.0, 0.0), 6.0); // saturated
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityTracker {
    /// Proportional yaw gain `k_r`, N·m/rad. Default 5.
    pub k_r: f64,
    /// Surge force limit, N (symmetric). Default 30 (DSOR Medusa simulator). `+inf` = none.
    pub max_surge_force: f64,
    /// Yaw torque limit, N·m (symmetric). Default 6 (DSOR Medusa simulator). `+inf` = none.
    pub max_yaw_torque: f64,
    /// Speed (m/s) at or below which the heading reference is held. Default 1e-3.
    pub speed_epsilon: f64,
}

impl Default for VelocityTracker {
    fn default() -> Self {
        Self {
            k_r: Self::DEFAULT_K_R,
            max_surge_force: 30.0,
            max_yaw_torque: 6.0,
            speed_epsilon: 1e-3,
        }
    }
}

impl VelocityTracker {
    /// The default yaw gain, N·m/rad (see the type docs for the reasoning).
    pub const DEFAULT_K_R: f64 = 5.0;

    /// Checks `k_r > 0` finite, limits `> 0` (`+inf` allowed), `speed_epsilon >= 0` finite.
    ///
    /// # Errors
    /// [`VehicleError::InvalidParameter`] naming the first offending field.
    pub fn validate(&self) -> Result<(), VehicleError> {
        positive("k_r", self.k_r)?;
        positive_or_inf("max_surge_force", self.max_surge_force)?;
        positive_or_inf("max_yaw_torque", self.max_yaw_torque)?;
        non_negative("speed_epsilon", self.speed_epsilon)?;
        Ok(())
    }

    /// Saturated feed-forward surge force for a commanded speed `speed` (m/s), eq. (27).
    pub fn surge_force(&self, params: &MedusaParams, speed: f64) -> f64 {
        params
            .steady_surge_force(speed)
            .clamp(-self.max_surge_force, self.max_surge_force)
    }

    /// Saturated yaw moment for a heading reference and the current heading (rad), eq. (28).
    pub fn yaw_moment(&self, heading_ref: f64, heading: f64) -> f64 {
        (self.k_r * wrap_angle(heading_ref - heading))
            .clamp(-self.max_yaw_torque, self.max_yaw_torque)
    }

    /// The largest steady speed (m/s) the surge force limit can hold with `params`.
    pub fn max_sustainable_speed(&self, params: &MedusaParams) -> f64 {
        params.sustainable_speed(self.max_surge_force)
    }

    /// The heading reference for the command `velocity_ref`: `ang(u_k)` if
    /// `‖u_k‖ > speed_epsilon`, otherwise `held` (the previous reference).
    pub fn heading_reference(&self, velocity_ref: [f64; 2], held: f64) -> f64 {
        if velocity_ref[0].hypot(velocity_ref[1]) > self.speed_epsilon {
            velocity_ref[1].atan2(velocity_ref[0])
        } else {
            held
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn wrap_is_in_range_and_congruent(a in -100.0f64..100.0) {
            let w = wrap_angle(a);
            prop_assert!(w > -PI && w <= PI, "{w}");
            let turns = (a - w) / (2.0 * PI);
            prop_assert!((turns - turns.round()).abs() < 1e-9, "{turns}");
        }
    }

    #[test]
    fn yaw_moment_turns_the_short_way_and_saturates() {
        let t = VelocityTracker::default();
        // From θ = 3.0 to θ_ref = −3.0 the short way is +0.283 rad (through π).
        let m = t.yaw_moment(-3.0, 3.0);
        assert!((m - 5.0 * (2.0 * PI - 6.0)).abs() < 1e-12, "{m}");
        let stiff = VelocityTracker { k_r: 20.0, ..t };
        assert_eq!(stiff.yaw_moment(1.0, 0.0), 6.0);
        assert_eq!(stiff.yaw_moment(-1.0, 0.0), -6.0);
    }

    #[test]
    fn heading_reference_is_held_at_zero_speed() {
        let t = VelocityTracker::default();
        assert_eq!(t.heading_reference([0.0, 0.0], 1.25), 1.25);
        assert_eq!(t.heading_reference([1e-4, -1e-4], 1.25), 1.25);
        assert!((t.heading_reference([0.0, -1.0], 1.25) + PI / 2.0).abs() < 1e-15);
    }

    #[test]
    fn invalid_tracker_is_error() {
        let t = VelocityTracker::default();
        assert!(t.validate().is_ok());
        for bad in [
            VelocityTracker { k_r: 0.0, ..t },
            VelocityTracker { k_r: f64::NAN, ..t },
            VelocityTracker {
                max_surge_force: -1.0,
                ..t
            },
            VelocityTracker {
                max_yaw_torque: f64::NAN,
                ..t
            },
            VelocityTracker {
                speed_epsilon: -1e-3,
                ..t
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
        let unlimited = VelocityTracker {
            max_surge_force: f64::INFINITY,
            max_yaw_torque: f64::INFINITY,
            ..t
        };
        assert!(unlimited.validate().is_ok());
    }
}
