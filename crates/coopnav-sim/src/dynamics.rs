//! The truth's motion: the [`Dynamics`] a vehicle follows over one slot,
//! and the observer's own model as truth ([`SingleIntegrator`]) with its
//! [`DisturbancePattern`].

use rand::{Rng, RngExt};

use super::uniform;

/// A vehicle's true motion over one slot.
pub trait Dynamics: Send {
    /// What can go wrong in a step.
    type Error: std::error::Error + Send + Sync + 'static;
    /// Current position.
    fn position(&self) -> [f64; 2];
    /// Applies the velocity reference `u` over `dt` seconds.
    ///
    /// # Errors
    /// A failed model step.
    fn step(&mut self, u: [f64; 2], dt: f64, rng: &mut dyn Rng) -> Result<(), Self::Error>;
}

/// The observer's own model as truth: `p ← p + Δt u + w`, `‖w‖_∞ ≤
/// disturbance`, drawn as `pattern` says.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingleIntegrator {
    /// Position.
    pub position: [f64; 2],
    /// True disturbance bound per axis and slot.
    pub disturbance: f64,
    /// How `w` is drawn inside its box.
    pub pattern: DisturbancePattern,
}

impl SingleIntegrator {
    /// A vehicle at `position` with uniform disturbances in `±disturbance`.
    pub fn new(position: [f64; 2], disturbance: f64) -> SingleIntegrator {
        SingleIntegrator {
            position,
            disturbance,
            pattern: DisturbancePattern::Uniform,
        }
    }
}

/// How a disturbance is drawn inside its box `‖w‖_∞ ≤ w_max`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DisturbancePattern {
    /// Uniform in the box.
    #[default]
    Uniform,
    /// A random corner each slot (each axis at `±w_max`, signs uniform).
    Corners,
    /// Always the corner with these signs (`> 0`: `+w_max`): the vehicle is
    /// pushed one way, slot after slot.
    Fixed([i8; 2]),
}

impl DisturbancePattern {
    /// Draws `w` for a bound `w_max` (corners just inside the box, so that
    /// rounding in the caller cannot put the truth outside it).
    pub fn draw(self, w_max: f64, rng: &mut dyn Rng) -> [f64; 2] {
        let corner = w_max * (1.0 - 1e-9);
        let sign = |s: i8| if s > 0 { corner } else { -corner };
        match self {
            DisturbancePattern::Uniform => {
                [uniform(rng, -w_max, w_max), uniform(rng, -w_max, w_max)]
            }
            DisturbancePattern::Corners => [
                if rng.random_bool(0.5) {
                    corner
                } else {
                    -corner
                },
                if rng.random_bool(0.5) {
                    corner
                } else {
                    -corner
                },
            ],
            DisturbancePattern::Fixed([sx, sy]) => [sign(sx), sign(sy)],
        }
    }
}

impl Dynamics for SingleIntegrator {
    type Error = std::convert::Infallible;
    fn position(&self) -> [f64; 2] {
        self.position
    }
    fn step(&mut self, u: [f64; 2], dt: f64, rng: &mut dyn Rng) -> Result<(), Self::Error> {
        let w = self.pattern.draw(self.disturbance, rng);
        for a in 0..2 {
            self.position[a] += dt * u[a] + w[a];
        }
        Ok(())
    }
}
