//! State and equations of motion of the Medusa 3-DOF model, eqs. (23)–(26).

use super::params::MedusaParams;

/// State of the Medusa in the horizontal plane.
///
/// Position and heading are in the inertial frame (x, y in metres; heading `θ` in radians,
/// measured from the x axis towards the y axis, the same convention as `atan2(u_y, u_x)`).
/// Velocities are in the body frame: surge `u` along the bow, sway `v` to the side (m/s),
/// yaw rate `r` (rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MedusaState {
    /// Inertial x position, m.
    pub x: f64,
    /// Inertial y position, m.
    pub y: f64,
    /// Heading `θ`, rad. Kept wrapped to (−π, π] by [`Medusa`](crate::Medusa) after each period.
    pub heading: f64,
    /// Surge velocity `u`, m/s.
    pub u: f64,
    /// Sway velocity `v`, m/s.
    pub v: f64,
    /// Yaw rate `r`, rad/s.
    pub r: f64,
}

impl MedusaState {
    /// At rest at `position` with the given heading (rad).
    pub fn at_rest(position: [f64; 2], heading: f64) -> Self {
        Self {
            x: position[0],
            y: position[1],
            heading,
            ..Self::default()
        }
    }

    /// The trimmed state for a first velocity reference `velocity` (m/s): heading aligned with
    /// it (`ang(u_0)`) and surge equal to its norm, no sway or yaw rate.
    ///
    /// This is the steady state the velocity tracker (27)–(28) converges to under a constant
    /// reference, so starting there keeps the first periods' tracking error at zero. Start
    /// the AUVs here rather than at rest: accelerating from rest to 0.5 m/s leaves a tracking
    /// error of about 0.2 m in the first 0.5 s period, twice the paper's `w_max = 0.1`.
    /// A zero reference gives a vehicle at rest with heading 0.
    ///
    /// ```
    /// let s = vehicles::MedusaState::aligned([0.0, 0.0], [0.0, 0.5]);
    /// assert!((s.heading - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    /// assert_eq!(s.u, 0.5);
    /// ```
    pub fn aligned(position: [f64; 2], velocity: [f64; 2]) -> Self {
        let speed = velocity[0].hypot(velocity[1]);
        let heading = if speed > 0.0 {
            velocity[1].atan2(velocity[0])
        } else {
            0.0
        };
        Self {
            x: position[0],
            y: position[1],
            heading,
            u: speed,
            v: 0.0,
            r: 0.0,
        }
    }

    /// Position `[x, y]`, m.
    pub fn position(&self) -> [f64; 2] {
        [self.x, self.y]
    }

    /// Inertial velocity of the hull, eqs. (23)–(24), m/s (without any ocean current).
    pub fn inertial_velocity(&self) -> [f64; 2] {
        let (s, c) = self.heading.sin_cos();
        [self.u * c - self.v * s, self.u * s + self.v * c]
    }

    /// Kinetic energy `½ (m_u u² + m_v v² + m_r r²)`, J. Without forces it can only decrease:
    /// the Coriolis-like coupling terms of (26) exchange energy between the axes and the
    /// drag terms dissipate it.
    pub fn kinetic_energy(&self, params: &MedusaParams) -> f64 {
        0.5 * (params.m_u * self.u * self.u
            + params.m_v * self.v * self.v
            + params.m_r * self.r * self.r)
    }

    /// True if every field is finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|x| x.is_finite())
    }

    /// The state as `[x, y, θ, u, v, r]`.
    pub fn to_array(&self) -> [f64; 6] {
        [self.x, self.y, self.heading, self.u, self.v, self.r]
    }

    /// The state from `[x, y, θ, u, v, r]`.
    pub fn from_array(a: [f64; 6]) -> Self {
        Self {
            x: a[0],
            y: a[1],
            heading: a[2],
            u: a[3],
            v: a[4],
            r: a[5],
        }
    }
}

/// Right-hand side of the Medusa model for the state `s = [x, y, θ, u, v, r]`, surge force
/// `tau_u` (N), yaw torque `tau_r` (N·m) and an inertial water current `current` (m/s):
///
/// ```text
/// ẋ = u cos θ − v sin θ + c_x                               (23)
/// ẏ = u sin θ + v cos θ + c_y                               (24)
/// θ̇ = r                                                     (25)
/// m_u u̇ = τ_u + m_v v r − d_u u − d_uu |u| u                (26a)
/// m_v v̇ =     − m_u u r − d_v v − d_vv |v| v                (26b)
/// m_r ṙ = τ_r + (m_u − m_v) u v − d_r r − d_rr |r| r        (26c)
/// ```
///
/// The paper writes the quadratic drag as `d_|u| |u| |u|`; it is implemented as `|u| u`, so
/// that drag opposes motion in both directions.
///
/// ```
/// use vehicles::{MedusaParams, medusa::state_derivative};
/// let p = MedusaParams::default();
/// // Moving straight at 1 m/s with no thrust: decelerates at d_uu / m_u = 0.55 m/s².
/// let d = state_derivative(&p, &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0], 0.0, 0.0, [0.0, 0.0]);
/// assert_eq!(d[0], 1.0);
/// assert!((d[3] + 0.55).abs() < 1e-15);
/// ```
pub fn state_derivative(
    params: &MedusaParams,
    s: &[f64; 6],
    tau_u: f64,
    tau_r: f64,
    current: [f64; 2],
) -> [f64; 6] {
    let [_, _, th, u, v, r] = *s;
    let p = params;
    let (sin, cos) = th.sin_cos();
    [
        u * cos - v * sin + current[0],
        u * sin + v * cos + current[1],
        r,
        (tau_u + p.m_v * v * r - p.d_u * u - p.d_uu * u.abs() * u) / p.m_u,
        (-p.m_u * u * r - p.d_v * v - p.d_vv * v.abs() * v) / p.m_v,
        (tau_r + (p.m_u - p.m_v) * u * v - p.d_r * r - p.d_rr * r.abs() * r) / p.m_r,
    ]
}
