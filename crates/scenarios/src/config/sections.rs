//! The sections of a scenario file, as they are written: the fleet and
//! observer parameters of the paper, the bounds, the initial sets, the
//! sensors, the vehicle model, and how areas and figures are computed.

use ccg_reduce::message::Precision;
use coopnav::{PolygonBudget, Reduction, ReferenceVelocity};
use serde::{Deserialize, Serialize};

/// Which experiment a file describes (labels, figure numbers, the fire marker).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// AUVs in formation around a leader with GPS (Sec. 3.1, Figs. 5–8).
    Auv,
    /// Drones locating a fire at the origin (Sec. 3.2, Figs. 9–12).
    Drone,
}

impl Kind {
    /// `auv` or `drone`: the tag of progress lines and output file names.
    pub fn tag(self) -> &'static str {
        match self {
            Kind::Auv => "auv",
            Kind::Drone => "drone",
        }
    }
}

/// The fleet and observer parameters of the paper (Sec. 3), shared by all
/// nodes: [`coopnav::FleetConfig`]'s fields under their own names and types
/// (`fleet.precision`, `[fleet.reduction]` and `[fleet.polygon]` are
/// coopnav's own types), plus `real_time`. The rest of the fleet
/// configuration the file writes in other sections; `ScenarioConfig::fleet_config`
/// is the conversion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FleetSection {
    /// Number of vehicles `N`.
    pub n_vehicles: usize,
    /// Slot length `Δt` `[s]`.
    pub dt: f64,
    /// Target order `n_max` of the fleet-set reduction (triggers at `2 n_max`).
    pub n_max: usize,
    /// Order of the broadcast set (a polygon with `2 n_transmit − 2` sides).
    pub n_transmit: usize,
    /// Formation gain `K_p` (eq. 29).
    pub gain: f64,
    /// Gain pulling the fleet centroid to the origin (the fire); 0 disables it.
    #[serde(default)]
    pub centroid_gain: f64,
    /// Desired offsets `d_{1j} = p^1 − p^j` `[m]`, one per vehicle (`d_{11} = 0`).
    pub offsets: Vec<[f64; 2]>,
    /// Speed limit of every velocity reference `[m/s]`.
    pub max_speed: f64,
    /// Largest change of a velocity reference per slot `[m/s]` (`inf` disables).
    #[serde(default = "infinity")]
    pub max_speed_change: f64,
    /// Number format of the broadcast message: `"f64"`, `"f32"` or
    /// `"compact"` (the acoustic-modem frames of `docs/frame.md`).
    #[serde(default = "lossless", with = "coopnav::precision_name")]
    pub precision: Precision,
    /// How the nodes keep their sets small (`[fleet.reduction]`, optional:
    /// the paper's `ord_red` at `n_max` by default), [`coopnav::Reduction`].
    #[serde(default, skip_serializing_if = "is_default")]
    pub reduction: Reduction,
    /// How the broadcast polygon is sampled (`[fleet.polygon]`, optional),
    /// [`coopnav::PolygonBudget`].
    #[serde(default, skip_serializing_if = "is_default")]
    pub polygon: PolygonBudget,
    /// The measured real-time settings of [`coopnav::FleetConfig::real_time`]
    /// (working order `min(n_max, 15)`, template share 0.5, a cheaper
    /// broadcast polygon) instead of the paper's `ord_red` at `n_max`; it
    /// sets `reduction` and `polygon`, so a file gives one or the other.
    #[serde(default, skip_serializing_if = "is_false")]
    pub real_time: bool,
}

fn is_false(b: &bool) -> bool {
    !*b
}

pub(super) fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

fn infinity() -> f64 {
    f64::INFINITY
}

fn lossless() -> Precision {
    Precision::F64
}

/// The feed-forward reference velocity of the whole fleet: the leader's
/// pre-defined trajectory, which the paper leaves open.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ReferenceSection {
    /// Hold position (formation keeping only).
    Zero,
    /// A constant velocity `[m/s]`.
    Constant {
        /// Velocity in the plane `[m/s]`.
        velocity: [f64; 2],
    },
    /// A circular arc: constant speed, course turning at a constant rate.
    Turning {
        /// Speed `[m/s]`.
        speed: f64,
        /// Initial course `[deg]` (0 = +x, counter-clockwise).
        course_deg: f64,
        /// Turn rate `[deg/s]` (positive = counter-clockwise).
        turn_rate_deg_s: f64,
    },
}

impl ReferenceSection {
    /// The library's [`ReferenceVelocity`]: the one conversion of this
    /// section, which differs from it on purpose — the file gives the
    /// course and turn rate in degrees (`course_deg`, `turn_rate_deg_s`),
    /// coopnav takes radians.
    pub(super) fn velocity(&self) -> ReferenceVelocity {
        match *self {
            ReferenceSection::Zero => ReferenceVelocity::Zero,
            ReferenceSection::Constant { velocity } => ReferenceVelocity::Constant { velocity },
            ReferenceSection::Turning {
                speed,
                course_deg,
                turn_rate_deg_s,
            } => ReferenceVelocity::Turning {
                speed,
                course: course_deg.to_radians(),
                turn_rate: turn_rate_deg_s.to_radians(),
            },
        }
    }
}

/// Noise and disturbance bounds the observer assumes (and the simulation
/// draws within).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundsSection {
    /// `‖w_k^i‖_∞ ≤ disturbance` per vehicle and slot `[m]` (eq. 12).
    pub disturbance: f64,
    /// Range noise `|v^r| ≤ range_noise` `[m]` (eq. 17).
    pub range_noise: f64,
    /// Bearing noise `|v^b| ≤ bearing_noise_deg` `[deg]` (eq. 17).
    pub bearing_noise_deg: f64,
    /// GPS noise radius `p_u`, `‖v^p‖₂ ≤ gps_radius` `[m]` (eq. 19).
    pub gps_radius: f64,
    /// Relative-position noise radius (eq. 20, the drones' GPS) `[m]`.
    pub relative_radius: f64,
}

/// Initial truth and initial sets (not fixed by the paper).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSection {
    /// True initial positions `p_0^i` `[m]`.
    pub positions: Vec<[f64; 2]>,
    /// Initial estimates `x̂_0` (centres of the initial boxes) `[m]`.
    pub guess: Vec<[f64; 2]>,
    /// Half-widths of the initial boxes `X_0` `[m]`, one per vehicle.
    pub radius: Vec<f64>,
    /// The inputs `u_0` applied in the first slot (see [`Launch`]).
    #[serde(default)]
    pub launch: Launch,
}

/// What the vehicles do in the first slot, `k = 0 → 1`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Launch {
    /// Every vehicle applies its own node's `u_0` (the formation law, rate
    /// limited from rest by `fleet.max_speed_change`).
    #[default]
    Controller,
    /// The fleet is already cruising at `t = 0`: every vehicle applies the
    /// reference velocity `v_ref(0)` (what the formation law gives at the
    /// initial guess without the rate limit). Every node is told so through
    /// `SlotInput::applied_inputs`, so the prediction stays exact and the
    /// nodes stay synchronized; the rate limit then starts from cruise. This
    /// keeps the Medusa's tracking error small: its feed-forward surge has
    /// no speed feedback, so a ramp from rest leaves it lagging by more than
    /// `w_max`.
    Reference,
}

/// Which sensors the vehicles carry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSection {
    /// Vehicles (1-based) with GPS (eq. 19).
    #[serde(default)]
    pub gps: Vec<usize>,
    /// Receivers measure range and bearing to the broadcaster (USBL, eq. 16).
    #[serde(default)]
    pub usbl: bool,
    /// Every vehicle measures range and bearing of its own position relative
    /// to the origin each slot (the drones' camera, eq. 21).
    #[serde(default)]
    pub camera: bool,
    /// Receivers measure the broadcaster's relative position (eq. 20).
    #[serde(default)]
    pub relative_position: bool,
}

/// The vehicle model that moves the true positions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum VehicleSection {
    /// The Medusa AUV (3-DOF dynamics, velocity tracker, eqs. 23–28).
    Medusa {
        /// Yaw gain `k_r` of the tracker (eq. 28) `[N·m/rad]`.
        #[serde(default = "default_yaw_gain")]
        yaw_gain: f64,
        /// RK4 sub-step `[s]`.
        #[serde(default = "default_rk4_step")]
        rk4_step: f64,
    },
    /// The drone: a single integrator with a uniform disturbance (eq. 11).
    Drone {
        /// The true per-slot disturbance bound `[m]` (≤ `bounds.disturbance`
        /// for a sound observer).
        disturbance: f64,
    },
}

fn default_yaw_gain() -> f64 {
    vehicles::VelocityTracker::DEFAULT_K_R
}

fn default_rk4_step() -> f64 {
    vehicles::Medusa::DEFAULT_RK4_STEP
}

/// How the area of each agent's own-position set is computed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AreaSection {
    /// Target relative gap `(outer − inner)/outer` of the certified bounds.
    pub rel_gap: f64,
    /// Most support directions per area.
    pub max_directions: usize,
    /// Compute areas every `stride` slots (1 = every slot); containment is
    /// checked every slot regardless.
    #[serde(default = "one")]
    pub stride: u64,
}

fn one() -> u64 {
    1
}

/// The set figure (Fig. 5 / Fig. 9).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FigureSection {
    /// Slot `k` whose sets are drawn (clamped to the run length).
    pub set_step: u64,
    /// Most support directions of each drawn set's outer polygon (refined
    /// adaptively to a 1 % area gap).
    #[serde(default = "default_polygon_directions")]
    pub polygon_directions: usize,
}

fn default_polygon_directions() -> usize {
    64
}
