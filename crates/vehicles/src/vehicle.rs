//! The common interface of the vehicle models.

use rand::Rng;

use crate::error::VehicleError;

/// A vehicle that takes a velocity reference for one control period and reports its position.
///
/// This is the contract between the vehicle models and the simulation loop. Each control
/// slot `k` (`period = Δt = 0.5 s` in the paper) the loop calls
/// `step(u_k, Δt, rng)` once and then reads [`position`](Vehicle::position), which is
/// `p_{k+1}` in eq. (12). How the model realises the velocity reference is its own
/// business: the [`Drone`](crate::Drone) adds a bounded displacement (eq. 11) and the
/// [`Medusa`](crate::Medusa) runs its velocity tracker and 3-DOF dynamics (eqs. 23–28).
///
/// # Object safety and randomness
/// The trait is object safe: a scenario can keep a `Vec<Box<dyn Vehicle>>`. Randomness is
/// injected as `&mut dyn rand::Rng`, so a caller passes `&mut rng` for any seeded generator
/// (e.g. `rand::rngs::StdRng::seed_from_u64(seed)`) and runs are reproducible. A model that
/// needs no randomness simply ignores the generator and draws nothing from it.
///
/// # Errors
/// `step` returns an error, and leaves the vehicle unchanged, if the reference is not
/// finite, the period is not finite and positive, or the integration diverges.
///
/// ```
/// use rand::SeedableRng;
/// use vehicles::{Drone, Vehicle};
///
/// let mut fleet: Vec<Box<dyn Vehicle>> = vec![Box::new(Drone::undisturbed([0.0, 0.0])?)];
/// let mut rng = rand::rngs::StdRng::seed_from_u64(7);
/// for v in &mut fleet {
///     v.step([1.0, -2.0], 0.5, &mut rng)?;
/// }
/// assert_eq!(fleet[0].position(), [0.5, -1.0]);
/// # Ok::<(), vehicles::VehicleError>(())
/// ```
pub trait Vehicle {
    /// Current position `[x, y]` in metres, in the inertial (North-East or map) frame.
    fn position(&self) -> [f64; 2];

    /// Advances the vehicle by `period` seconds while it tracks the inertial velocity
    /// reference `velocity_ref` (m/s), held constant over the period (zero-order hold).
    fn step(
        &mut self,
        velocity_ref: [f64; 2],
        period: f64,
        rng: &mut dyn Rng,
    ) -> Result<(), VehicleError>;
}

impl<V: Vehicle + ?Sized> Vehicle for Box<V> {
    fn position(&self) -> [f64; 2] {
        (**self).position()
    }

    fn step(
        &mut self,
        velocity_ref: [f64; 2],
        period: f64,
        rng: &mut dyn Rng,
    ) -> Result<(), VehicleError> {
        (**self).step(velocity_ref, period, rng)
    }
}

impl<V: Vehicle + ?Sized> Vehicle for &mut V {
    fn position(&self) -> [f64; 2] {
        (**self).position()
    }

    fn step(
        &mut self,
        velocity_ref: [f64; 2],
        period: f64,
        rng: &mut dyn Rng,
    ) -> Result<(), VehicleError> {
        (**self).step(velocity_ref, period, rng)
    }
}

/// Drives `vehicle` through `inputs`, one control period each, and returns the positions
/// `p_0, p_1, …, p_K` (so `inputs.len() + 1` of them, starting with the current one).
///
/// The result pairs directly with [`tracking_error`](fn@crate::tracking_error).
///
/// # Errors
/// The first error returned by [`Vehicle::step`]; the vehicle is left after the last
/// successful step.
pub fn simulate<V: Vehicle + ?Sized>(
    vehicle: &mut V,
    inputs: &[[f64; 2]],
    period: f64,
    rng: &mut dyn Rng,
) -> Result<Vec<[f64; 2]>, VehicleError> {
    let mut positions = Vec::with_capacity(inputs.len() + 1);
    positions.push(vehicle.position());
    for &u in inputs {
        vehicle.step(u, period, rng)?;
        positions.push(vehicle.position());
    }
    Ok(positions)
}
