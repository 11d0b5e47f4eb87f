//! Physical parameters of the Medusa AUV (the coefficients of eq. 26).

use crate::error::{VehicleError, non_negative, positive};

/// Mass–inertia and drag coefficients of the Medusa 3-DOF model, eq. (26a)–(26c).
///
/// The paper takes these from Ferreira (2015), which is not at hand. The defaults are the
/// public DSOR-ISR Medusa simulator configuration (the `farol2` stack, `mred`/`mblack`
/// `sim.yaml`, where the simulator forms each mass term as rigid-body mass plus added mass):
///
/// | field | default | unit | source entry |
/// |---|---|---|---|
/// | `m_u` | 50 | kg | mass 30 + added mass X 20 |
/// | `m_v` | 60 | kg | mass 30 + added mass Y 30 |
/// | `m_r` | 4.64 | kg·m² | I_zz 4.14 + added N 0.5 |
/// | `d_u` | 0 | kg/s | linear damping X |
/// | `d_uu` | 27.5 | kg/m | quadratic damping X |
/// | `d_v` | 55.1 | kg/s | linear damping Y |
/// | `d_vv` | 101.0 | kg/m | quadratic damping Y |
/// | `d_r` | 4.14 | kg·m²/s | linear damping N |
/// | `d_rr` | 6.23 | kg·m² | quadratic damping N |
///
/// The actuator limits of the same configuration (surge force ±30 N, yaw torque ±6 N·m)
/// live in [`VelocityTracker`](crate::VelocityTracker). DSOR papers on the Medusa quote a
/// close set (`m_u = 37`, `m_v = 47`, `d_u = 0.2`, `d_uu = 25`, `d_vv = 101.3`, the rest
/// equal); the observer never uses these numbers, only the tracking error they produce.
///
/// All drag coefficients are **positive** and enter (26) with a minus sign, i.e. drag opposes
/// motion: `m_u u̇ − m_v v r = τ_u − d_u u − d_uu |u| u`.
///
/// ```
/// let p = vehicles::MedusaParams::default();
/// assert!(p.validate().is_ok());
/// // Steady-state thrust for 1 m/s: d_u + d_uu = 27.5 N, close to the 30 N limit.
/// assert_eq!(p.steady_surge_force(1.0), 27.5);
/// let bad = vehicles::MedusaParams { m_u: -1.0, ..p };
/// assert!(bad.validate().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MedusaParams {
    /// Surge mass including added mass, kg (`m_u`).
    pub m_u: f64,
    /// Sway mass including added mass, kg (`m_v`).
    pub m_v: f64,
    /// Yaw inertia including added inertia, kg·m² (`m_r`).
    pub m_r: f64,
    /// Linear surge drag, kg/s (`d_u`).
    pub d_u: f64,
    /// Quadratic surge drag, kg/m (`d_{|u|u}`).
    pub d_uu: f64,
    /// Linear sway drag, kg/s (`d_v`).
    pub d_v: f64,
    /// Quadratic sway drag, kg/m (`d_{|v|v}`).
    pub d_vv: f64,
    /// Linear yaw drag, kg·m²/s (`d_r`).
    pub d_r: f64,
    /// Quadratic yaw drag, kg·m² (`d_{|r|r}`).
    pub d_rr: f64,
}

impl Default for MedusaParams {
    fn default() -> Self {
        Self {
            m_u: 50.0,
            m_v: 60.0,
            m_r: 4.64,
            d_u: 0.0,
            d_uu: 27.5,
            d_v: 55.1,
            d_vv: 101.0,
            d_r: 4.14,
            d_rr: 6.23,
        }
    }
}

impl MedusaParams {
    /// Checks that the masses are finite and positive and the drags finite and non-negative.
    ///
    /// # Errors
    /// [`VehicleError::InvalidParameter`] naming the first offending field.
    pub fn validate(&self) -> Result<(), VehicleError> {
        positive("m_u", self.m_u)?;
        positive("m_v", self.m_v)?;
        positive("m_r", self.m_r)?;
        non_negative("d_u", self.d_u)?;
        non_negative("d_uu", self.d_uu)?;
        non_negative("d_v", self.d_v)?;
        non_negative("d_vv", self.d_vv)?;
        non_negative("d_r", self.d_r)?;
        non_negative("d_rr", self.d_rr)?;
        Ok(())
    }

    /// The surge force that holds a steady surge speed `speed` ≥ 0 (m/s) on a straight line:
    /// `d_u s + d_uu s²` (N). This is eq. (27) with the sign corrected for positive drags.
    pub fn steady_surge_force(&self, speed: f64) -> f64 {
        let s = speed.abs();
        self.d_u * s + self.d_uu * s * s
    }

    /// The largest steady surge speed (m/s) that a surge force `force` (N) can hold: the
    /// non-negative root of `d_uu s² + d_u s = force`. Infinite if there is no drag, 0 if
    /// `force <= 0`.
    pub fn sustainable_speed(&self, force: f64) -> f64 {
        if force.is_nan() || force <= 0.0 {
            return 0.0;
        }
        if self.d_uu > 0.0 {
            // Stable form of (-d_u + sqrt(d_u² + 4 d_uu F)) / (2 d_uu).
            let disc = (self.d_u * self.d_u + 4.0 * self.d_uu * force).sqrt();
            2.0 * force / (self.d_u + disc)
        } else if self.d_u > 0.0 {
            force / self.d_u
        } else {
            f64::INFINITY
        }
    }

    /// Decay rate `d_r / (2 m_r)` (1/s) of the linearised yaw loop under a proportional
    /// heading controller, whatever its gain (about 0.45 s⁻¹ with the defaults).
    pub fn yaw_decay_rate(&self) -> f64 {
        self.d_r / (2.0 * self.m_r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_parameters_are_errors_naming_the_field() {
        let p = MedusaParams::default();
        let cases = [
            (MedusaParams { m_u: -50.0, ..p }, "m_u"),
            (MedusaParams { m_v: 0.0, ..p }, "m_v"),
            (MedusaParams { m_r: f64::NAN, ..p }, "m_r"),
            (MedusaParams { d_u: -0.1, ..p }, "d_u"),
            (
                MedusaParams {
                    d_uu: f64::NAN,
                    ..p
                },
                "d_uu",
            ),
            (
                MedusaParams {
                    d_v: f64::INFINITY,
                    ..p
                },
                "d_v",
            ),
            (MedusaParams { d_vv: -1.0, ..p }, "d_vv"),
            (MedusaParams { d_r: f64::NAN, ..p }, "d_r"),
            (MedusaParams { d_rr: -6.0, ..p }, "d_rr"),
        ];
        for (params, field) in cases {
            match params.validate() {
                Err(VehicleError::InvalidParameter { name, .. }) => assert_eq!(name, field),
                other => panic!("{field}: expected InvalidParameter, got {other:?}"),
            }
        }
    }

    #[test]
    fn sustainable_speed_inverts_steady_force() {
        let p = MedusaParams::default();
        let s = p.sustainable_speed(30.0);
        assert!((p.steady_surge_force(s) - 30.0).abs() < 1e-12);
        assert!((s - (30.0f64 / 27.5).sqrt()).abs() < 1e-12);
        let lin = MedusaParams { d_u: 2.0, ..p };
        let s = lin.sustainable_speed(10.0);
        assert!((lin.steady_surge_force(s) - 10.0).abs() < 1e-12);
        assert_eq!(p.sustainable_speed(-1.0), 0.0);
        let frictionless = MedusaParams {
            d_u: 0.0,
            d_uu: 0.0,
            ..p
        };
        assert_eq!(frictionless.sustainable_speed(1.0), f64::INFINITY);
    }

    #[test]
    fn yaw_decay_rate_matches_notes() {
        let r = MedusaParams::default().yaw_decay_rate();
        assert!((r - 4.14 / 9.28).abs() < 1e-15);
        assert!((0.44..0.45).contains(&r));
    }
}
