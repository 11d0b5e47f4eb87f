//! The drone: a single integrator with a bounded disturbance (eq. 11), at fixed altitude.

use rand::Rng;

use crate::disturbance::DisturbancePattern;
use crate::error::{VehicleError, finite2, non_negative, positive};
use crate::vehicle::Vehicle;

/// A drone flying at a fixed, known altitude, modelled as `ṗ = u + w` (eq. 11).
///
/// The paper assumes the aerial vehicles track their velocity reference, so the drone is the
/// discretised single integrator of eqs. (12)–(13) itself: over a control period `Δt` with
/// reference `u_k`,
///
/// `p_{k+1} = p_k + Δt u_k + w_k`, with `w_k` uniform in `{‖w‖∞ ≤ w_max}`.
///
/// **`w_max` is a per-step displacement bound in metres**, not a velocity: it is exactly the
/// observer's `‖w_k‖∞ ≤ w_max`, so the observer's model holds by construction (the
/// [`tracking_error`](fn@crate::tracking_error) of a drone never exceeds `w_max`). One draw
/// is made per call to [`step`](Vehicle::step), whatever the period. With `w_max = 0` the
/// drone is exact and draws nothing from the generator.
///
/// ```
/// use rand::SeedableRng;
/// use vehicles::{Drone, Vehicle};
///
/// let mut rng = rand::rngs::StdRng::seed_from_u64(42);
/// let mut drone = Drone::new([10.0, 0.0], 0.1)?;
/// drone.step([2.0, 0.0], 0.5, &mut rng)?;
/// let p = drone.position();
/// assert!((p[0] - 11.0).abs() <= 0.1 && p[1].abs() <= 0.1);
/// # Ok::<(), vehicles::VehicleError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Drone {
    position: [f64; 2],
    altitude: f64,
    w_max: f64,
    pattern: DisturbancePattern,
    last_disturbance: [f64; 2],
}

impl Drone {
    /// A drone at `position` (m) with per-step disturbance bound `w_max` (m), altitude 0.
    ///
    /// # Errors
    /// [`VehicleError`] if `position` is not finite or `w_max` is negative or not finite.
    pub fn new(position: [f64; 2], w_max: f64) -> Result<Self, VehicleError> {
        finite2("drone position", position)?;
        non_negative("w_max", w_max)?;
        Ok(Self {
            position,
            altitude: 0.0,
            w_max,
            pattern: DisturbancePattern::Uniform,
            last_disturbance: [0.0, 0.0],
        })
    }

    /// A drone with no disturbance (`w_max = 0`): an exact single integrator.
    ///
    /// # Errors
    /// [`VehicleError::NonFinite`] if `position` is not finite.
    pub fn undisturbed(position: [f64; 2]) -> Result<Self, VehicleError> {
        Self::new(position, 0.0)
    }

    /// Sets the fixed altitude (m). It plays no part in the planar dynamics; it is kept for
    /// scenarios that need it (e.g. a camera's footprint).
    ///
    /// # Errors
    /// [`VehicleError::NonFinite`] if `altitude` is not finite.
    pub fn with_altitude(mut self, altitude: f64) -> Result<Self, VehicleError> {
        if !altitude.is_finite() {
            return Err(VehicleError::NonFinite { what: "altitude" });
        }
        self.altitude = altitude;
        Ok(self)
    }

    /// Draws the disturbance as `pattern` says (uniform by default): the
    /// corners of the box, or a fixed corner that pushes the drone one way.
    pub fn with_disturbance_pattern(mut self, pattern: DisturbancePattern) -> Self {
        self.pattern = pattern;
        self
    }

    /// Changes the per-step disturbance bound `w_max` (m) from the next step
    /// on (data that breaks, or keeps again, the observer's bound).
    ///
    /// # Errors
    /// [`VehicleError`] if `w_max` is negative or not finite (the drone is
    /// unchanged).
    pub fn set_w_max(&mut self, w_max: f64) -> Result<(), VehicleError> {
        non_negative("w_max", w_max)?;
        self.w_max = w_max;
        Ok(())
    }

    /// The fixed altitude (m).
    pub fn altitude(&self) -> f64 {
        self.altitude
    }

    /// The per-step disturbance bound `w_max` (m).
    pub fn w_max(&self) -> f64 {
        self.w_max
    }

    /// The disturbance `w_k` realised in the last step (m); `[0, 0]` before the first step.
    pub fn last_disturbance(&self) -> [f64; 2] {
        self.last_disturbance
    }
}

impl Vehicle for Drone {
    fn position(&self) -> [f64; 2] {
        self.position
    }

    fn step(
        &mut self,
        velocity_ref: [f64; 2],
        period: f64,
        rng: &mut dyn Rng,
    ) -> Result<(), VehicleError> {
        finite2("velocity reference", velocity_ref)?;
        positive("period", period)?;
        let w = self.pattern.draw(rng, self.w_max)?;
        let next = [
            self.position[0] + period * velocity_ref[0] + w[0],
            self.position[1] + period * velocity_ref[1] + w[1],
        ];
        finite2("drone position after step", next)?;
        self.position = next;
        self.last_disturbance = w;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{simulate, tracking_error};
    use rand::SeedableRng;
    use rand::rngs::StdRng;

    #[test]
    fn undisturbed_drone_is_exact_integrator() {
        let mut rng = StdRng::seed_from_u64(0);
        let mut d = Drone::undisturbed([1.0, 2.0]).unwrap();
        assert!(Drone::undisturbed([f64::NAN, 0.0]).is_err());
        d.step([0.4, -0.2], 0.5, &mut rng).unwrap();
        assert_eq!(d.position(), [1.2, 1.9]);
    }

    #[test]
    fn disturbed_drone_keeps_bound_and_uses_it() {
        let mut rng = StdRng::seed_from_u64(5);
        let mut d = Drone::new([0.0, 0.0], 0.1).unwrap();
        let inputs: Vec<[f64; 2]> = (0..200)
            .map(|k| [(k as f64 * 0.1).cos(), (k as f64 * 0.07).sin()])
            .collect();
        let pos = simulate(&mut d, &inputs, 0.5, &mut rng).unwrap();
        let stats = tracking_error(&pos, &inputs, 0.5).unwrap();
        assert!(stats.keeps_bound(0.1 + 1e-12), "max {}", stats.max);
        // The disturbance really is there (uniform draws fill the box).
        assert!(stats.max > 0.09, "max {}", stats.max);
    }

    #[test]
    fn bad_inputs_leave_drone_unchanged() {
        let mut rng = StdRng::seed_from_u64(0);
        let mut d = Drone::new([0.0, 0.0], 0.1).unwrap();
        assert!(d.step([f64::NAN, 0.0], 0.5, &mut rng).is_err());
        assert!(d.step([1.0, 0.0], 0.0, &mut rng).is_err());
        assert!(d.step([1.0, 0.0], f64::NAN, &mut rng).is_err());
        assert_eq!(d.position(), [0.0, 0.0]);
        assert!(Drone::new([0.0, 0.0], -0.1).is_err());
        assert!(Drone::new([f64::INFINITY, 0.0], 0.1).is_err());
        assert!(d.clone().with_altitude(f64::NAN).is_err());
        assert_eq!(d.with_altitude(30.0).unwrap().altitude(), 30.0);
    }
}
