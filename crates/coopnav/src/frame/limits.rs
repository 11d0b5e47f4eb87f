//! The content checks of step 5 (see the [module documentation](super)):
//! what a frame may describe under a configuration.

use ccg_reduce::planar::Polygon;

use super::grid::ControlGrid;
use super::{POSITION_LIMIT, RejectReason, SyncData};
use crate::config::{FleetConfig, SyncMode};

/// What a frame's content may hold under a configuration: the checks of
/// step 5 in the [module documentation](super).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContentLimits {
    /// Sides of the polygon: at least 3, at most `2 n_transmit − 2`
    /// (fewer when the sender fell back to its interval hull).
    pub max_sides: usize,
    /// The precision byte of the polygon message (8, 4, or 2 for compact).
    pub precision_bytes: usize,
    /// `|x| ≤ position_limit` for every coordinate of a position or a
    /// polygon vertex `[m]`.
    pub position_limit: f64,
    /// `‖u‖₂ ≤ max_speed` for every input (the limiter), widened by the
    /// rounding of the carried values (f32, or the compact input step).
    pub max_speed: f64,
    /// Largest change per axis between consecutive own applied inputs of the
    /// history (the rate limit), widened by the rounding.
    pub max_speed_change: f64,
    /// Largest history length `h` (the configuration's `input_history`).
    pub max_history: usize,
}

impl ContentLimits {
    /// The limits a configuration implies.
    pub fn of(config: &FleetConfig) -> ContentLimits {
        // f32 rounding of a value v moves it by at most 2⁻²⁴|v|; widen by
        // twice that and an absolute grain, so no honest frame is refused.
        let widen = |v: f64| v * (1.0 + 2.0f64.powi(-22)) + 1e-30;
        // On the compact grid a rounded input moves by half a step per axis,
        // at most a step in norm: add a whole step `g` (0 in f32).
        let g = ControlGrid::of(config).input_grain();
        ContentLimits {
            max_sides: config.broadcast_sides(),
            precision_bytes: config.precision.bytes(),
            position_limit: POSITION_LIMIT,
            max_speed: widen(config.max_speed) + g,
            // A difference of two rounded inputs: the rounding of both, relative
            // to the speed limit, on top of the rate limit.
            max_speed_change: (config.max_speed_change
                + 2.0f64.powi(-21) * config.max_speed
                + 1e-30
                + g)
                .min(widen(2.0 * config.max_speed) + 2.0 * g),
            max_history: match config.sync {
                SyncMode::Lossless => 0,
                SyncMode::LossTolerant { input_history } => input_history,
            },
        }
    }

    pub(super) fn check_polygon(&self, p: &Polygon) -> Result<(), RejectReason> {
        if p.sides() > self.max_sides {
            return Err(RejectReason::OutOfBounds(format!(
                "a polygon of {} sides, the configuration sends at most {}",
                p.sides(),
                self.max_sides
            )));
        }
        // Certified supports along ±e₁, ±e₂: the polygon's bounding box.
        let reach = [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]]
            .iter()
            .map(|d| p.support(*d))
            .fold(0.0f64, f64::max);
        if reach <= self.position_limit {
            Ok(())
        } else {
            Err(RejectReason::OutOfBounds(format!(
                "a polygon reaching {reach:e} m, beyond ±{:e} m",
                self.position_limit
            )))
        }
    }

    fn check_position(&self, what: &str, p: [f64; 2]) -> Result<(), RejectReason> {
        if p.iter().all(|v| v.abs() <= self.position_limit) {
            Ok(())
        } else {
            Err(RejectReason::OutOfBounds(format!(
                "{what} ({:e}, {:e}) beyond ±{:e} m",
                p[0], p[1], self.position_limit
            )))
        }
    }

    fn check_input(&self, what: &str, u: [f64; 2]) -> Result<(), RejectReason> {
        if u[0].hypot(u[1]) <= self.max_speed {
            Ok(())
        } else {
            Err(RejectReason::OutOfBounds(format!(
                "{what} ({:e}, {:e}) beyond the speed limit {:e} m/s",
                u[0], u[1], self.max_speed
            )))
        }
    }

    pub(super) fn check_sync(&self, sync: &SyncData) -> Result<(), RejectReason> {
        let SyncData::State {
            x_hat,
            inputs,
            history,
            ..
        } = sync
        else {
            return Ok(());
        };
        if history.len() > self.max_history {
            return Err(RejectReason::OutOfBounds(format!(
                "a history of {} inputs, the configuration carries at most {}",
                history.len(),
                self.max_history
            )));
        }
        for p in x_hat {
            self.check_position("x̂ entry", *p)?;
        }
        for u in inputs {
            self.check_input("input", *u)?;
        }
        for u in history {
            self.check_input("history input", *u)?;
        }
        for w in history.windows(2) {
            let step = (w[1][0] - w[0][0]).abs().max((w[1][1] - w[0][1]).abs());
            if step > self.max_speed_change {
                return Err(RejectReason::OutOfBounds(format!(
                    "consecutive history inputs {step:e} m/s apart, beyond the rate limit"
                )));
            }
        }
        Ok(())
    }
}
