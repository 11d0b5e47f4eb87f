//! The crate's error type.

/// Everything that can go wrong in this crate.
///
/// Every variant carries the evidence needed to find the offending input.
/// Library code never panics on bad input: it returns one of these instead.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VehicleError {
    /// A parameter is outside its admissible range (or is NaN).
    #[error("invalid parameter `{name}` = {value}: expected {expected}")]
    InvalidParameter {
        /// Name of the parameter (the struct field or argument name).
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// The admissible range, in words (e.g. `"finite and > 0"`).
        expected: &'static str,
    },
    /// An input or a computed quantity is NaN or infinite.
    #[error("non-finite {what}")]
    NonFinite {
        /// What was not finite (e.g. `"velocity reference"`, `"state after integration"`).
        what: &'static str,
    },
    /// Two sequences that must have related lengths do not.
    #[error(
        "length mismatch: {positions} positions for {inputs} inputs (expected inputs + 1 positions)"
    )]
    LengthMismatch {
        /// Number of positions given.
        positions: usize,
        /// Number of inputs given.
        inputs: usize,
    },
    /// A requested speed limit cannot be sustained by the vehicle's thrust limit.
    #[error(
        "speed limit {limit} m/s exceeds the sustainable speed {sustainable} m/s at the surge force limit"
    )]
    SpeedLimitUnreachable {
        /// The requested speed limit (m/s).
        limit: f64,
        /// The largest steady speed the saturated thrust can hold (m/s).
        sustainable: f64,
    },
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, VehicleError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(VehicleError::InvalidParameter {
            name,
            value,
            expected: "finite and > 0",
        })
    }
}

/// Checks that `value` is finite and non-negative.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64, VehicleError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(VehicleError::InvalidParameter {
            name,
            value,
            expected: "finite and >= 0",
        })
    }
}

/// Checks that `value` is strictly positive; `+inf` is allowed (meaning "no limit").
pub(crate) fn positive_or_inf(name: &'static str, value: f64) -> Result<f64, VehicleError> {
    if value > 0.0 {
        // NaN fails the comparison above.
        Ok(value)
    } else {
        Err(VehicleError::InvalidParameter {
            name,
            value,
            expected: "> 0 (or +inf for no limit)",
        })
    }
}

/// Checks that both components of a vector are finite.
pub(crate) fn finite2(what: &'static str, v: [f64; 2]) -> Result<[f64; 2], VehicleError> {
    if v[0].is_finite() && v[1].is_finite() {
        Ok(v)
    } else {
        Err(VehicleError::NonFinite { what })
    }
}
