//! The numbers a loss-tolerant frame carries for the controller state
//! ([`ControlGrid`]).

use crate::config::FleetConfig;
use ccg_reduce::message::Precision;

/// Step of a compact frame's positions `[m]`: `2⁻⁷`.
pub const POSITION_STEP: f64 = 1.0 / 128.0;
/// Largest position count of a compact frame (24-bit signed, symmetric).
pub const POSITION_COUNT_MAX: i32 = (1 << 23) - 1;
/// Largest input count of a compact frame (16-bit signed, symmetric).
pub const INPUT_COUNT_MAX: i32 = i16::MAX as i32;

/// The numbers a loss-tolerant frame carries for the controller state, and
/// the rounding every node applies to its controller values **before** it
/// uses them, so that a receiver that adopts a frame's state holds exactly
/// the sender's, bit for bit.
///
/// * Frames of f64 or f32 precision carry f32: every value is rounded to
///   the nearest f32.
/// * Compact frames carry fixed-point numbers. An input `u` becomes
///   `q·s_u` with `q` the nearest integer to `u/s_u` in `i16`, where the
///   step `s_u = 2^⌈log₂(v̄/32767)⌉` is the smallest power of two for which
///   the speed limit `v̄` fits (`6.1·10⁻⁵ m/s` for `v̄ = 1 m/s`). A position
///   `x` is carried relative to the sender's polygon centre `c̃` (which every
///   receiver holds from the same frame) as `c̃ + q·s_x`, `q` the nearest
///   integer to `(x − c̃)/s_x` in 24 bits, `s_x = 2⁻⁷ m` (7.8 mm): within
///   `±65.5 km` of `c̃`; a position farther away is clamped to that range
///   (it is the controller's point estimate, not a set, so nothing sound
///   depends on it). Steps are powers of two, so `q·s` is exact, and
///   `c̃ + q·s_x` is one correctly rounded addition that every IEEE-754
///   machine computes alike.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControlGrid {
    /// IEEE-754 binary32 (frames of f64 and f32 precision).
    F32,
    /// Fixed point (compact frames): inputs on a grid of `input_step`
    /// `[m/s]`, positions on [`POSITION_STEP`] relative to the sender's centre.
    Fixed {
        /// The input step `s_u`, a power of two.
        input_step: f64,
    },
}

/// `2^e` for `−1022 ≤ e ≤ 1023`, exactly.
fn pow2(e: i32) -> f64 {
    f64::from_bits(((e.clamp(-1022, 1023) + 1023) as u64) << 52)
}

/// The nearest integer to `v` within `±max` (`0` for NaN).
fn count(v: f64, max: i32) -> i32 {
    v.round().clamp(-f64::from(max), f64::from(max)) as i32
}

impl ControlGrid {
    /// The grid of a configuration's frames.
    pub fn of(config: &FleetConfig) -> ControlGrid {
        match config.precision {
            Precision::Compact => ControlGrid::Fixed {
                input_step: input_step(config.max_speed),
            },
            Precision::F64 | Precision::F32 => ControlGrid::F32,
        }
    }

    /// The largest change the rounding of an input makes on one axis, at
    /// most: `s_u` on the fixed grid (twice half a step, so that a
    /// difference of two rounded inputs is covered too), `0` in f32, whose
    /// rounding the callers cover relative to the speed limit.
    pub fn input_grain(self) -> f64 {
        match self {
            ControlGrid::F32 => 0.0,
            ControlGrid::Fixed { input_step } => input_step,
        }
    }

    /// `v` rounded to the nearest value a frame carries as an input.
    ///
    /// # Soundness
    /// A point value, not a bound: the vehicle applies the rounded input
    /// and every node is told it exactly, so nothing is approximated. The
    /// input intervals of the loss-tolerant mode, which bound inputs a node
    /// was not told, are widened by [`input_grain`](Self::input_grain).
    pub fn input(self, v: f64) -> f64 {
        match self {
            ControlGrid::F32 => super::round_f32(v),
            ControlGrid::Fixed { input_step } => {
                f64::from(count(v / input_step, INPUT_COUNT_MAX)) * input_step
            }
        }
    }

    /// The integer a compact frame writes for the input `v`.
    pub(super) fn input_count(self, v: f64) -> i32 {
        match self {
            ControlGrid::F32 => 0,
            ControlGrid::Fixed { input_step } => count(v / input_step, INPUT_COUNT_MAX),
        }
    }

    /// The input a compact frame's integer `q` stands for.
    pub(super) fn input_of_count(self, q: i32) -> f64 {
        match self {
            ControlGrid::F32 => 0.0,
            ControlGrid::Fixed { input_step } => f64::from(q) * input_step,
        }
    }

    /// Whether a frame carries the input `v` exactly.
    pub fn carries_input(self, v: f64) -> bool {
        self.input(v) == v
    }

    /// The carried input nearest to `x` on the side of `towards` (`x`
    /// itself when it is carried exactly): a rate-limit clamp rounded this
    /// way stays within the limit of a carried `towards`.
    pub fn input_towards(self, x: f64, towards: f64) -> f64 {
        let r = self.input(x);
        let overshoots = (r > x && towards < x) || (r < x && towards > x);
        if !overshoots {
            return r;
        }
        match self {
            ControlGrid::F32 => {
                let f = r as f32;
                f64::from(if towards < x {
                    f.next_down()
                } else {
                    f.next_up()
                })
            }
            ControlGrid::Fixed { input_step } => {
                let q = count(r / input_step, INPUT_COUNT_MAX) + if towards < x { -1 } else { 1 };
                f64::from(q.clamp(-INPUT_COUNT_MAX, INPUT_COUNT_MAX)) * input_step
            }
        }
    }

    /// The position `v` as a frame carries it, relative to `reference` (the
    /// sender's polygon centre) on the fixed grid; f32 ignores the reference.
    ///
    /// # Soundness
    /// A point value: `x̂` is the controller's estimate, which only has to
    /// be the same on every node; no set depends on it.
    pub fn position(self, v: f64, reference: f64) -> f64 {
        match self {
            ControlGrid::F32 => super::round_f32(v),
            ControlGrid::Fixed { .. } => position_of_count(position_count(v, reference), reference),
        }
    }

    /// Rounds every input to what a frame carries.
    pub fn round_inputs(self, inputs: &mut [[f64; 2]]) {
        for u in inputs {
            u[0] = self.input(u[0]);
            u[1] = self.input(u[1]);
        }
    }

    /// Rounds every position to what a frame sent by a node whose polygon
    /// is centred at `reference` carries. Without a reference (a node's
    /// start, or a join), the fixed grid leaves positions as they are: they
    /// are re-rounded against the centre before any frame carries them.
    pub fn round_positions(self, x_hat: &mut [[f64; 2]], reference: Option<[f64; 2]>) {
        match (self, reference) {
            (ControlGrid::Fixed { .. }, None) => {}
            (_, r) => {
                let r = r.unwrap_or([0.0; 2]);
                for p in x_hat {
                    p[0] = self.position(p[0], r[0]);
                    p[1] = self.position(p[1], r[1]);
                }
            }
        }
    }
}

/// The integer a compact frame writes for the position `v` relative to
/// `reference`.
pub(super) fn position_count(v: f64, reference: f64) -> i32 {
    count((v - reference) / POSITION_STEP, POSITION_COUNT_MAX)
}

/// The position a compact frame's integer `q` stands for (the reference
/// itself, sign of zero included, for `q = 0`).
pub(super) fn position_of_count(q: i32, reference: f64) -> f64 {
    if q == 0 {
        reference
    } else {
        reference + f64::from(q) * POSITION_STEP
    }
}

/// `s_u`: the smallest power of two with `32767·s_u ≥ max_speed`.
fn input_step(max_speed: f64) -> f64 {
    let need = max_speed / f64::from(INPUT_COUNT_MAX);
    let mut e = if need > 0.0 && need.is_finite() {
        need.log2().ceil() as i32
    } else {
        0
    };
    // The logarithm is a guess; the comparisons below are exact.
    while e < 1023 && f64::from(INPUT_COUNT_MAX) * pow2(e) < max_speed {
        e += 1;
    }
    while e > -1022 && f64::from(INPUT_COUNT_MAX) * pow2(e - 1) >= max_speed {
        e -= 1;
    }
    pow2(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn input_steps_are_the_smallest_powers_of_two() {
        assert_eq!(input_step(1.0), 2f64.powi(-14));
        assert_eq!(input_step(2.0), 2f64.powi(-13));
        assert_eq!(input_step(32767.0), 1.0);
        assert_eq!(input_step(32768.0), 2.0);
    }

    #[test]
    fn fixed_values_round_trip_and_stay_put() {
        let g = ControlGrid::Fixed {
            input_step: input_step(1.0),
        };
        for v in [0.0, 0.3, -0.999_999, 1.0, -1.0, 1e-9] {
            let r = g.input(v);
            assert!((r - v).abs() <= 0.5 * g.input_grain());
            assert!(g.carries_input(r));
            assert_eq!(g.input_of_count(g.input_count(r)), r);
        }
        let c = 4_321_987.125_f32 as f64;
        for v in [c, c + 10.0, c - 65_000.123, c + 1e6] {
            let r = g.position(v, c);
            assert_eq!(position_of_count(position_count(r, c), c), r);
            assert_eq!(g.position(r, c), r);
        }
        assert_eq!(
            g.position(c + 1e6, c),
            c + f64::from(POSITION_COUNT_MAX) / 128.0
        );
    }

    #[test]
    fn towards_never_overshoots() {
        for g in [
            ControlGrid::F32,
            ControlGrid::Fixed {
                input_step: input_step(1.0),
            },
        ] {
            let prev = g.input(0.25);
            for x in [0.2500001, 0.30001, 0.2, 0.1999999] {
                let r = g.input_towards(x, prev);
                assert!(g.carries_input(r));
                assert!((r - prev).abs() <= (x - prev).abs(), "{g:?} {x} → {r}");
            }
        }
    }
}
