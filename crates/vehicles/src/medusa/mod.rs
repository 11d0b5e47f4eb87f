//! The Medusa AUV: 3-DOF horizontal-plane model (eqs. 23–26) driven by its velocity tracker
//! (eqs. 27–28), integrated with fixed-step RK4.

mod model;
mod params;
mod tracker;

pub use model::{MedusaState, state_derivative};
pub use params::MedusaParams;
pub use tracker::{VelocityTracker, wrap_angle};

use rand::Rng;

use crate::disturbance::OceanCurrent;
use crate::error::{VehicleError, finite2, positive};
use crate::rk4;
use crate::vehicle::Vehicle;

/// A simulated Medusa AUV that tracks velocity references.
///
/// Each call to [`step`](Vehicle::step)`(u_k, Δt, rng)`:
/// 1. sets the heading reference to `ang(u_k)` (or holds the previous one when
///    `‖u_k‖ ≤ speed_epsilon`) and the feed-forward thrust `τ_u` of eq. (27), saturated;
/// 2. draws the ocean current for the period, if one is configured (the only use of `rng`);
/// 3. integrates eqs. (23)–(26) over `Δt` with RK4 sub-steps of at most
///    [`rk4_step`](Self::rk4_step) seconds (default 0.01 s), with the yaw moment (28)
///    evaluated continuously from the current heading;
/// 4. wraps the heading to (−π, π]. On any error the vehicle is left unchanged.
///
/// ```
/// use rand::SeedableRng;
/// use vehicles::{Medusa, MedusaState, Vehicle};
///
/// let mut rng = rand::rngs::StdRng::seed_from_u64(0);
/// // Start trimmed for the first reference (heading aligned, surge at speed).
/// let u0 = [0.3, 0.4];
/// let mut auv = Medusa::with_defaults(MedusaState::aligned([0.0, 0.0], u0))?;
/// auv.step(u0, 0.5, &mut rng)?;
/// let p = auv.position();
/// assert!((p[0] - 0.15).abs() < 1e-9 && (p[1] - 0.2).abs() < 1e-9);
/// # Ok::<(), vehicles::VehicleError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Medusa {
    params: MedusaParams,
    tracker: VelocityTracker,
    state: MedusaState,
    rk4_step: f64,
    current: Option<OceanCurrent>,
    heading_ref: Option<f64>,
    time: f64,
    last_surge_force: f64,
}

impl Medusa {
    /// Default RK4 sub-step, s (50 sub-steps per 0.5 s control period).
    pub const DEFAULT_RK4_STEP: f64 = 0.01;

    /// A Medusa with the given parameters, tracker and initial state, no ocean current and
    /// the default RK4 step.
    ///
    /// # Errors
    /// [`VehicleError`] if the parameters or tracker fail validation or the state is not
    /// finite.
    pub fn new(
        params: MedusaParams,
        tracker: VelocityTracker,
        state: MedusaState,
    ) -> Result<Self, VehicleError> {
        params.validate()?;
        tracker.validate()?;
        check_state(&state)?;
        Ok(Self {
            params,
            tracker,
            state: MedusaState {
                heading: wrap_angle(state.heading),
                ..state
            },
            rk4_step: Self::DEFAULT_RK4_STEP,
            current: None,
            heading_ref: None,
            time: 0.0,
            last_surge_force: 0.0,
        })
    }

    /// A Medusa with the default (DSOR) parameters and the default tracker.
    ///
    /// # Errors
    /// [`VehicleError::NonFinite`] if the state is not finite.
    pub fn with_defaults(state: MedusaState) -> Result<Self, VehicleError> {
        Self::new(MedusaParams::default(), VelocityTracker::default(), state)
    }

    /// Sets the maximum RK4 sub-step, s.
    ///
    /// # Errors
    /// [`VehicleError::InvalidParameter`] unless `h` is finite and positive.
    pub fn with_rk4_step(mut self, h: f64) -> Result<Self, VehicleError> {
        self.rk4_step = positive("rk4_step", h)?;
        Ok(self)
    }

    /// Adds an ocean current (see [`OceanCurrent`]).
    ///
    /// # Errors
    /// As [`OceanCurrent::validate`].
    pub fn with_current(mut self, current: OceanCurrent) -> Result<Self, VehicleError> {
        current.validate()?;
        self.current = Some(current);
        Ok(self)
    }

    /// The model parameters.
    pub fn params(&self) -> &MedusaParams {
        &self.params
    }

    /// The velocity tracker configuration.
    pub fn tracker(&self) -> &VelocityTracker {
        &self.tracker
    }

    /// The current state.
    pub fn state(&self) -> &MedusaState {
        &self.state
    }

    /// Replaces the state (e.g. to restart a run).
    ///
    /// # Errors
    /// [`VehicleError::NonFinite`] if the state is not finite; the vehicle is unchanged.
    pub fn set_state(&mut self, state: MedusaState) -> Result<(), VehicleError> {
        check_state(&state)?;
        self.state = MedusaState {
            heading: wrap_angle(state.heading),
            ..state
        };
        Ok(())
    }

    /// The maximum RK4 sub-step, s.
    pub fn rk4_step(&self) -> f64 {
        self.rk4_step
    }

    /// The ocean current, if any.
    pub fn current(&self) -> Option<&OceanCurrent> {
        self.current.as_ref()
    }

    /// The heading reference in force (rad), `None` before the first non-zero command.
    pub fn heading_reference(&self) -> Option<f64> {
        self.heading_ref
    }

    /// The surge force applied during the last step, N.
    pub fn last_surge_force(&self) -> f64 {
        self.last_surge_force
    }

    /// Simulated time, s (sum of the periods stepped so far).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Integrates the model for `duration` seconds under constant, **unsaturated** forces
    /// `surge_force` (N) and `yaw_torque` (N·m), bypassing the tracker. The mean ocean
    /// current (if any) applies; no gust is drawn. Useful for tests and identification,
    /// e.g. `step_open_loop(0.0, 0.0, t)` lets drag stop the vehicle.
    ///
    /// # Errors
    /// [`VehicleError`] if an argument is not finite (or `duration` not positive) or the
    /// integration diverges; the vehicle is then unchanged.
    pub fn step_open_loop(
        &mut self,
        surge_force: f64,
        yaw_torque: f64,
        duration: f64,
    ) -> Result<(), VehicleError> {
        finite2("open-loop forces", [surge_force, yaw_torque])?;
        positive("duration", duration)?;
        let current = self.current.map_or([0.0, 0.0], |c| c.mean);
        let params = self.params;
        let mut f =
            |_t: f64, s: &[f64; 6]| state_derivative(&params, s, surge_force, yaw_torque, current);
        let end = rk4::integrate(&mut f, 0.0, self.state.to_array(), duration, self.rk4_step)?;
        self.commit(end, duration)?;
        self.last_surge_force = surge_force;
        Ok(())
    }

    fn commit(&mut self, end: [f64; 6], duration: f64) -> Result<(), VehicleError> {
        let mut next = MedusaState::from_array(end);
        if !next.is_finite() {
            return Err(VehicleError::NonFinite {
                what: "Medusa state after integration",
            });
        }
        next.heading = wrap_angle(next.heading);
        self.state = next;
        self.time += duration;
        Ok(())
    }
}

impl Vehicle for Medusa {
    fn position(&self) -> [f64; 2] {
        self.state.position()
    }

    fn step(
        &mut self,
        velocity_ref: [f64; 2],
        period: f64,
        rng: &mut dyn Rng,
    ) -> Result<(), VehicleError> {
        finite2("velocity reference", velocity_ref)?;
        positive("period", period)?;
        let held = self.heading_ref.unwrap_or(self.state.heading);
        let heading_ref = self.tracker.heading_reference(velocity_ref, held);
        let speed = velocity_ref[0].hypot(velocity_ref[1]);
        let tau_u = self.tracker.surge_force(&self.params, speed);
        let current = match &self.current {
            Some(c) => c.sample(rng)?,
            None => [0.0, 0.0],
        };
        let params = self.params;
        let tracker = self.tracker;
        let mut f = |_t: f64, s: &[f64; 6]| {
            let tau_r = tracker.yaw_moment(heading_ref, s[2]);
            state_derivative(&params, s, tau_u, tau_r, current)
        };
        let end = rk4::integrate(&mut f, 0.0, self.state.to_array(), period, self.rk4_step)?;
        self.commit(end, period)?;
        self.heading_ref = Some(heading_ref);
        self.last_surge_force = tau_u;
        Ok(())
    }
}

fn check_state(state: &MedusaState) -> Result<(), VehicleError> {
    if state.is_finite() {
        Ok(())
    } else {
        Err(VehicleError::NonFinite {
            what: "Medusa state",
        })
    }
}

#[cfg(test)]
mod tests;
