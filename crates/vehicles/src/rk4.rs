//! Fixed-step classical Runge–Kutta (RK4) integration.
//!
//! The Medusa model (eqs. 23–26) is integrated with the classical fourth-order
//! Runge–Kutta scheme at a fixed step inside each control period. The global
//! error of RK4 is `O(h⁴)`: halving the step divides the error by about 16 on
//! smooth right-hand sides (checked in this module's tests and in the Medusa
//! tests).

use crate::error::{VehicleError, positive};

/// Largest number of sub-steps [`integrate`] accepts for one call.
///
/// Guards against a huge `duration / max_step` ratio that would hang the caller.
pub const MAX_SUBSTEPS: usize = 10_000_000;

/// One classical RK4 step of size `h` for `ẋ = f(t, x)` from `(t, x)`.
///
/// ```
/// // ẋ = x, x(0) = 1: one step of size 0.1 approximates e^0.1 to ~1e-7.
/// let x = vehicles::rk4::rk4_step(&mut |_t, x: &[f64; 1]| [x[0]], 0.0, &[1.0], 0.1);
/// assert!((x[0] - 0.1f64.exp()).abs() < 1e-6);
/// ```
pub fn rk4_step<const N: usize, F>(f: &mut F, t: f64, x: &[f64; N], h: f64) -> [f64; N]
where
    F: FnMut(f64, &[f64; N]) -> [f64; N],
{
    let k1 = f(t, x);
    let x2 = axpy(x, 0.5 * h, &k1);
    let k2 = f(t + 0.5 * h, &x2);
    let x3 = axpy(x, 0.5 * h, &k2);
    let k3 = f(t + 0.5 * h, &x3);
    let x4 = axpy(x, h, &k3);
    let k4 = f(t + h, &x4);
    let mut out = *x;
    for i in 0..N {
        out[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

/// Number of equal sub-steps used to cover `duration` with steps no longer than `max_step`.
///
/// A relative slack of `1e-9` absorbs rounding, so `0.5 / 0.01` gives 50 sub-steps, not 51.
///
/// # Errors
/// [`VehicleError::InvalidParameter`] if either argument is not finite and positive, or if
/// more than [`MAX_SUBSTEPS`] sub-steps would be needed.
pub fn substeps(duration: f64, max_step: f64) -> Result<usize, VehicleError> {
    positive("duration", duration)?;
    positive("max_step", max_step)?;
    let ratio = duration / max_step;
    let n = (ratio * (1.0 - 1e-9)).ceil().max(1.0);
    if n > MAX_SUBSTEPS as f64 {
        return Err(VehicleError::InvalidParameter {
            name: "max_step",
            value: max_step,
            expected: "large enough that duration / max_step <= MAX_SUBSTEPS",
        });
    }
    // `n` is a positive integer-valued float no larger than MAX_SUBSTEPS.
    Ok(n as usize)
}

/// Integrates `ẋ = f(t, x)` from `t0` over `duration` with equal RK4 sub-steps of length
/// at most `max_step`, returning the final state.
///
/// ```
/// use vehicles::rk4::integrate;
/// // Harmonic oscillator: after a full period 2π the state returns to its start.
/// let x = integrate(&mut |_t, x: &[f64; 2]| [x[1], -x[0]], 0.0, [1.0, 0.0],
///                   2.0 * std::f64::consts::PI, 0.01)?;
/// assert!((x[0] - 1.0).abs() < 1e-9 && x[1].abs() < 1e-9);
/// # Ok::<(), vehicles::VehicleError>(())
/// ```
///
/// # Errors
/// See [`substeps`]. The result is returned even if it is not finite; callers check.
pub fn integrate<const N: usize, F>(
    f: &mut F,
    t0: f64,
    x0: [f64; N],
    duration: f64,
    max_step: f64,
) -> Result<[f64; N], VehicleError>
where
    F: FnMut(f64, &[f64; N]) -> [f64; N],
{
    let n = substeps(duration, max_step)?;
    let h = duration / n as f64;
    let mut x = x0;
    for i in 0..n {
        x = rk4_step(f, t0 + i as f64 * h, &x, h);
    }
    Ok(x)
}

fn axpy<const N: usize>(x: &[f64; N], a: f64, y: &[f64; N]) -> [f64; N] {
    let mut out = *x;
    for i in 0..N {
        out[i] += a * y[i];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ẋ = −t x², x(0) = 1 has the solution x(t) = 2 / (2 + t²).
    fn error_at(h: f64) -> f64 {
        let x = integrate(
            &mut |t, x: &[f64; 1]| [-t * x[0] * x[0]],
            0.0,
            [1.0],
            2.0,
            h,
        )
        .unwrap();
        (x[0] - 2.0 / (2.0 + 4.0)).abs()
    }

    #[test]
    fn fourth_order_on_known_solution() {
        let e1 = error_at(0.1);
        let e2 = error_at(0.05);
        let e3 = error_at(0.025);
        let r1 = e1 / e2;
        let r2 = e2 / e3;
        assert!(e1 > 1e-12, "error too small to measure the order: {e1}");
        assert!((12.0..20.0).contains(&r1), "ratio {r1}");
        assert!((12.0..20.0).contains(&r2), "ratio {r2}");
    }

    #[test]
    fn substep_count_absorbs_rounding() {
        assert_eq!(substeps(0.5, 0.01).unwrap(), 50);
        assert_eq!(substeps(0.5, 0.3).unwrap(), 2);
        assert_eq!(substeps(0.5, 1.0).unwrap(), 1);
        assert_eq!(substeps(0.1 * 3.0, 0.1).unwrap(), 3);
    }

    #[test]
    fn bad_steps_are_errors() {
        assert!(substeps(0.5, 0.0).is_err());
        assert!(substeps(0.5, f64::NAN).is_err());
        assert!(substeps(-0.5, 0.01).is_err());
        assert!(substeps(f64::INFINITY, 0.01).is_err());
        assert!(substeps(1.0, 1e-12).is_err());
    }
}
