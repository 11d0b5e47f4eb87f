//! Fleet-wide parameters shared by every node (they must be identical on all
//! nodes for the observers to stay synchronized).

use ccg_core::measure::{RangeBearingNoise, SetFamily};
use ccg_reduce::message::{self, Precision};

use crate::error::{NodeError, Result};

/// Which set-based observer a node runs (the comparisons of [RS, Sec. 3]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Variant {
    /// The proposed observer: CCG measurement sets (eq. 10) and ℓ2 GPS discs.
    #[cfg_attr(feature = "serde", serde(rename = "ccg"))]
    Ccg,
    /// The same observer restricted to constrained zonotopes: the trapezoid of
    /// Fig. 2 for range–bearing data and boxes for position balls.
    #[cfg_attr(feature = "serde", serde(rename = "cz"))]
    ConstrainedZonotope,
    /// No communication: each node uses only its own absolute sensors (CCG sets).
    #[cfg_attr(feature = "serde", serde(rename = "noncoop"))]
    NonCooperative,
}

impl Variant {
    /// The set family measurement sets are built in.
    pub fn family(&self) -> SetFamily {
        match self {
            Variant::Ccg | Variant::NonCooperative => SetFamily::Ccg,
            Variant::ConstrainedZonotope => SetFamily::ConstrainedZonotope,
        }
    }
    /// Whether nodes exchange messages and use relative measurements.
    pub fn cooperative(&self) -> bool {
        !matches!(self, Variant::NonCooperative)
    }
    /// A short label (`ccg`, `cz`, `noncoop`) for files and tables: the
    /// name [`Display`](std::fmt::Display) writes, serde uses and
    /// [`FromStr`](std::str::FromStr) reads.
    pub fn label(&self) -> &'static str {
        match self {
            Variant::Ccg => "ccg",
            Variant::ConstrainedZonotope => "cz",
            Variant::NonCooperative => "noncoop",
        }
    }

    /// Every variant, in the paper's order.
    pub const ALL: [Variant; 3] = [
        Variant::Ccg,
        Variant::ConstrainedZonotope,
        Variant::NonCooperative,
    ];
}

impl std::fmt::Display for Variant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

/// A name that is no observer variant (see [`Variant`]'s `FromStr`).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown observer variant `{0}` (expected ccg, cz or noncoop)")]
pub struct UnknownVariant(pub String);

impl std::str::FromStr for Variant {
    type Err = UnknownVariant;

    /// `ccg`, `cz` or `noncoop` (the [`Variant::label`]s), or the long
    /// names `constrained_zonotope` and `non_cooperative` (with `-` or
    /// nothing for `_`), in any case, around spaces.
    fn from_str(text: &str) -> std::result::Result<Variant, UnknownVariant> {
        let name = text.trim().to_ascii_lowercase().replace(['-', '_'], "");
        match name.as_str() {
            "ccg" => Ok(Variant::Ccg),
            "cz" | "constrainedzonotope" => Ok(Variant::ConstrainedZonotope),
            "noncoop" | "noncooperative" => Ok(Variant::NonCooperative),
            _ => Err(UnknownVariant(text.trim().to_string())),
        }
    }
}

/// The feed-forward reference velocity added to the formation law (the
/// leader's pre-defined trajectory, which \[RS\] leaves unspecified).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)
)]
pub enum ReferenceVelocity {
    /// Hold position (formation only).
    Zero,
    /// A constant velocity `[m/s]`.
    Constant {
        /// Velocity in the plane.
        velocity: [f64; 2],
    },
    /// Constant speed along a course turning at a constant rate: a circular arc.
    Turning {
        /// Speed `[m/s]`.
        speed: f64,
        /// Initial course `[rad]`.
        course: f64,
        /// Turn rate `[rad/s]`.
        turn_rate: f64,
    },
}

impl ReferenceVelocity {
    /// The reference velocity for slot `k` (time `kΔt`).
    pub fn at(&self, k: u64, dt: f64) -> [f64; 2] {
        match *self {
            ReferenceVelocity::Zero => [0.0, 0.0],
            ReferenceVelocity::Constant { velocity } => velocity,
            ReferenceVelocity::Turning {
                speed,
                course,
                turn_rate,
            } => {
                let th = course + turn_rate * dt * k as f64;
                [speed * th.cos(), speed * th.sin()]
            }
        }
    }
}

/// How the nodes of a fleet keep their controllers synchronized.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum SyncMode {
    /// The paper's mode [RS, Sec. 2.3]: links are assumed lossless, so every
    /// node computes every vehicle's input exactly. The assumption is
    /// *checked*: frames carry a digest of the sender's controller state, and
    /// a node that misses a frame or sees a different digest reports
    /// [`crate::NodeEvent::Desynchronized`]. Its sets are then no longer
    /// guaranteed.
    #[default]
    Lossless,
    /// Sound under any loss pattern: a node predicts every other vehicle with
    /// an interval of inputs bounded by the limiter (speed limit and
    /// `max_speed_change`, which must be finite) until that vehicle's own
    /// frame confirms the inputs it applied, then replays the slots since its
    /// checkpoint with the exact inputs. Receivers adopt the controller state
    /// a frame carries, so all receivers of a frame are synchronized with its
    /// sender. See `docs/loss-tolerance.md`.
    LossTolerant {
        /// How many of its own past applied inputs a frame carries (`h ≥ N − 1`
        /// confirms every slot between two broadcasts of a vehicle; `2N − 1`
        /// also survives one lost frame of that vehicle).
        input_history: usize,
    },
}

/// The rate limit `[m/s per slot]` that [`FleetConfig::loss_tolerant`] sets
/// when a configuration has none (`max_speed_change = ∞`, the drones of
/// [RS, Sec. 3.2]): the bound on how fast another vehicle's unconfirmed input
/// can drift, which the input intervals of the loss-tolerant mode grow by.
/// Chosen from the trade-off measured in `docs/results.md`.
pub const DEFAULT_RATE_LIMIT: f64 = 0.05;

/// What a node does after repeated faults on a vehicle: the data broke its
/// assumed bounds, so the set may have lost the truth. The node re-acquires
/// the vehicle: it forgets everything it knew about that vehicle's position
/// (`X ← P_j X ⊕ B_j`, with `P_j` zeroing the vehicle's coordinates and `B_j`
/// the operating area on them) and lets the following measurements shrink it
/// again. From then on the set is sound with respect to the stated bounds
/// (and the operating area). Reported as [`crate::NodeEvent::Reacquired`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Recovery {
    /// Consecutive slots with a fault involving the vehicle before it is
    /// re-acquired (`≥ 1`).
    pub after_faults: usize,
    /// The operating area: every vehicle is in `centre ± half_width` per axis.
    pub area: ([f64; 2], f64),
    /// Re-acquire every vehicle, not only the one the faults concern: the
    /// other vehicles' coordinates may have lost the truth without a fault
    /// of their own (they are learnt through the faulty vehicle's data).
    pub whole_fleet: bool,
}

/// How a node keeps its fleet set small: `ord_red` of [RS, Alg. 1].
///
/// The paper reduces the fleet set to order `n_max` whenever its order
/// reaches `2 n_max`. `n_max` is an upper bound on the order, not a demand to
/// carry that many generators: a node may work at a smaller order, which
/// makes every support query of a slot cheaper (they are conic programs over
/// all `n·order` generators). `docs/performance.md` ("Real time") measures
/// the trade-off of cost against own-set area; for the paper's AUVs
/// (`N = 4`, `n = 8`) a working order of 25 costs ≈ 1 % of mean own-set area
/// against the paper's 100 and cuts the step times by ≈ 10–20×.
///
/// Every reduction is an outer bound ([`ccg_reduce::nd::reduce_outer`]), so
/// the policy trades accuracy and time, never soundness.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Reduction {
    /// The order the node reduces to, at most `n_max`; the reduction
    /// triggers at twice it. `None`: `n_max` (the paper).
    pub working_order: Option<usize>,
    /// Share of the reduced set's generator budget given to certified
    /// template half-spaces (`±e_i` and the per-vehicle and pairwise
    /// directions): [`ccg_reduce::nd::NdReduceOptions::combined_template_fraction`].
    /// Each half-space costs one certified support query in the slot of the
    /// reduction. Default `0.25`.
    pub template_fraction: f64,
    /// Threads for the reduction's certified support queries (a node's own
    /// computer may have cores to spare). The result is the same bit for bit
    /// whatever the number, so it is not part of the fleet fingerprint.
    /// Default 1.
    pub threads: usize,
    /// The coupling window `K`: at a reduction, the node keeps coupled only
    /// its own vehicle and the vehicles that broadcast in the last `K` slots,
    /// and replaces every other vehicle's coordinates by their certified
    /// interval hull (`X ⊆ P X × box(π_m X)`, a sound decoupling); the
    /// reduction then works in the coupled coordinates only, at the working
    /// order, so a node's work per slot does not grow with the fleet (the
    /// argument is in the `window` module's source docs; the measurements in
    /// `docs/performance.md`, "Fleets of 16 to 64"). `None`, or a window of `N − 1` or more: the whole fleet
    /// stays coupled, as in the paper. Default `None`.
    pub window: Option<usize>,
}

impl Default for Reduction {
    fn default() -> Self {
        Reduction {
            working_order: None,
            template_fraction: 0.25,
            threads: 1,
            window: None,
        }
    }
}

/// How the broadcaster samples the certified support lines of its own set
/// for the broadcast polygon ([`ccg_reduce::planar::PolygonOptions`]).
///
/// Each line is one certified support query on the whole fleet set, so these
/// numbers set most of a broadcaster's step. Defaults: 12 initial uniform
/// directions, refined at chord normals up to 32 until the outer and inner
/// polygons agree to 1 %.
///
/// Every side of the polygon is a certified support line whatever these
/// numbers are: they trade the polygon's tightness against time.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct PolygonBudget {
    /// Uniform initial directions (at least 8 and `sides + 2`).
    pub initial_directions: usize,
    /// Largest number of directions after refinement.
    pub max_directions: usize,
    /// Refinement stops once the outer and inner polygons' areas agree to
    /// this share.
    pub refine_tolerance: f64,
}

impl Default for PolygonBudget {
    fn default() -> Self {
        PolygonBudget {
            initial_directions: 12,
            max_directions: 32,
            refine_tolerance: 0.01,
        }
    }
}

/// Noise and disturbance bounds the observer assumes.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Bounds {
    /// `‖w_k^i‖_∞ ≤ disturbance` per vehicle and step `[m]` (eq. 12).
    pub disturbance: f64,
    /// Range–bearing noise (eq. 17, eq. 22).
    pub range_bearing: RangeBearingNoise,
    /// GPS noise radius `p_u` (eq. 19): `‖v^p‖₂ ≤ gps_radius` `[m]`.
    pub gps_radius: f64,
    /// Relative-position noise radius (eq. 20) `[m]`.
    pub relative_radius: f64,
}

/// Parameters shared by every node of a fleet.
///
/// [`Default`] is the paper's AUV fleet with the CCG observer
/// ([`FleetConfig::auv_paper`]).
///
/// With the `serde` feature it (de)serializes with its field names as keys,
/// the variant as `"ccg"`, `"cz"` or `"noncoop"` (as [`Variant::label`]),
/// the precision as `"f64"`, `"f32"` or `"compact"`, angles in radians, and
/// [`ReferenceVelocity`] tagged by `kind` (`"zero"`, `"constant"`,
/// `"turning"`); a missing field takes its value from [`Default`], an
/// unknown one is an error. Deserializing does not validate: call
/// [`FleetConfig::validate`]. `max_speed_change` is `∞` by default, which
/// TOML writes as `inf` but JSON cannot represent.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct FleetConfig {
    /// Number of vehicles `N ≥ 2`.
    pub n_vehicles: usize,
    /// Slot length `Δt` `[s]` (one broadcast per slot, TDMA).
    pub dt: f64,
    /// Target order `n_max` of `ord_red`; reduction triggers at `order ≥ 2 n_max`.
    pub n_max: usize,
    /// Order `n_transmit` of the broadcast set: a polygon with `2 n_transmit − 2` sides.
    pub n_transmit: usize,
    /// Formation gain `K_p` (eq. 29).
    pub gain: f64,
    /// Gain pulling the fleet centroid to the origin (`0` disables it). For the
    /// fire problem the origin is the fire, so this puts the fire at the
    /// centre of the formation.
    pub centroid_gain: f64,
    /// Desired offsets `d_{1j} = p^1 − p^j` for `j = 1..N` (`d_{11} = 0`).
    pub offsets: Vec<[f64; 2]>,
    /// Speed limit `‖u^j‖₂ ≤ max_speed` `[m/s]`, applied identically by every node.
    pub max_speed: f64,
    /// Largest change of a velocity reference between slots `[m/s]` (`∞` disables).
    pub max_speed_change: f64,
    /// Feed-forward reference velocity (the leader's trajectory).
    pub reference: ReferenceVelocity,
    /// Observer bounds.
    pub bounds: Bounds,
    /// Observer variant.
    pub variant: Variant,
    /// Precision of the broadcast message.
    #[cfg_attr(feature = "serde", serde(with = "precision_name"))]
    pub precision: Precision,
    /// Initial guess `x̂_0` of every position (identical on all nodes).
    pub initial_guess: Vec<[f64; 2]>,
    /// Half-width of the initial box `X_0` around each guess `[m]`.
    pub initial_radius: Vec<f64>,
    /// How the controllers stay synchronized (paper mode by default).
    pub sync: SyncMode,
    /// Identifies the fleet on a shared network; part of the frame fingerprint.
    pub fleet_id: u64,
    /// Re-acquisition after repeated faults (`None`: keep skipping the
    /// faulty updates, as in the paper).
    pub recovery: Option<Recovery>,
    /// How the node keeps its set small (the paper's `ord_red` at `n_max`
    /// by default).
    pub reduction: Reduction,
    /// How the broadcast polygon is sampled.
    pub polygon: PolygonBudget,
}

impl Default for FleetConfig {
    /// The paper's AUV fleet with the CCG observer, [`FleetConfig::auv_paper`].
    fn default() -> Self {
        FleetConfig::auv_paper(Variant::Ccg)
    }
}

/// [`Precision`] as `"f64"`, `"f32"` or `"compact"` (serde's `with` module):
/// how [`FleetConfig`] writes it, for files that embed the same field.
#[cfg(feature = "serde")]
pub mod precision_name {
    use ccg_reduce::message::Precision;
    use serde::de::Error as _;
    use serde::{Deserialize, Deserializer, Serializer};

    const NAMES: [Precision; 3] = [Precision::F64, Precision::F32, Precision::Compact];

    /// Writes the name.
    ///
    /// # Errors
    /// The serializer's.
    pub fn serialize<S: Serializer>(p: &Precision, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(p.name())
    }

    /// Reads a name.
    ///
    /// # Errors
    /// An unknown name, or the deserializer's.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Precision, D::Error> {
        let name = String::deserialize(d)?;
        NAMES
            .into_iter()
            .find(|p| p.name() == name)
            .ok_or_else(|| D::Error::unknown_variant(&name, &["f64", "f32", "compact"]))
    }
}

fn bad(field: &'static str, reason: impl Into<String>) -> NodeError {
    NodeError::Config {
        field,
        reason: reason.into(),
    }
}

fn positive(field: &'static str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad(field, format!("must be positive and finite, got {v}")))
    }
}

fn non_negative(field: &'static str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(bad(
            field,
            format!("must be non-negative and finite, got {v}"),
        ))
    }
}

impl FleetConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`NodeError::Config`] naming the first invalid field by its path: its
    /// serde keys joined by `.` (`n_max`, `reduction.working_order`,
    /// `bounds.gps_radius`), so a file that embeds this configuration under
    /// a key names the offending entry by prefixing that key.
    pub fn validate(&self) -> Result<()> {
        let n = self.n_vehicles;
        if n < 2 {
            return Err(bad(
                "n_vehicles",
                format!("need at least 2 vehicles, got {n}"),
            ));
        }
        positive("dt", self.dt)?;
        if self.n_max < 2 {
            return Err(bad(
                "n_max",
                format!("must be at least 2, got {}", self.n_max),
            ));
        }
        if let Some(o) = self.reduction.working_order
            && !(2..=self.n_max).contains(&o)
        {
            return Err(bad(
                "reduction.working_order",
                format!("must be in 2..=n_max = {}, got {o}", self.n_max),
            ));
        }
        if self.reduction.threads == 0 {
            return Err(bad("reduction.threads", "must be at least 1"));
        }
        if self.reduction.window == Some(0) {
            return Err(bad("reduction.window", "must be at least 1"));
        }
        let f = self.reduction.template_fraction;
        if !(0.0..=0.5).contains(&f) {
            return Err(bad(
                "reduction.template_fraction",
                format!("must be in [0, 0.5], got {f}"),
            ));
        }
        let p = self.polygon;
        if p.max_directions < p.initial_directions || p.initial_directions == 0 {
            return Err(bad(
                "polygon",
                format!(
                    "need 0 < initial_directions ≤ max_directions, got {} and {}",
                    p.initial_directions, p.max_directions
                ),
            ));
        }
        non_negative("polygon.refine_tolerance", p.refine_tolerance)?;
        if self.n_transmit < 3 {
            return Err(bad(
                "n_transmit",
                format!(
                    "must be at least 3 (a 4-gon or more), got {}",
                    self.n_transmit
                ),
            ));
        }
        let (sides, max) = (self.broadcast_sides(), message::COMPACT_MAX_SIDES);
        if self.precision == Precision::Compact && sides > max {
            return Err(bad(
                "precision",
                format!("a compact message holds at most {max} sides, n_transmit sends {sides}"),
            ));
        }
        non_negative("gain", self.gain)?;
        non_negative("centroid_gain", self.centroid_gain)?;
        if (self.gain * n as f64 + self.centroid_gain) * self.dt >= 2.0 {
            return Err(bad(
                "gain",
                "the discrete formation loop is unstable: (K_p N + K_c) Δt must be < 2",
            ));
        }
        positive("max_speed", self.max_speed)?;
        if self.max_speed_change.is_nan() || self.max_speed_change <= 0.0 {
            return Err(bad("max_speed_change", "must be positive (or infinite)"));
        }
        for (field, len) in [
            ("offsets", self.offsets.len()),
            ("initial_guess", self.initial_guess.len()),
            ("initial_radius", self.initial_radius.len()),
        ] {
            if len != n {
                return Err(bad(
                    field,
                    format!("needs {n} entries (n_vehicles), got {len}"),
                ));
            }
        }
        for (field, points) in [
            ("offsets", &self.offsets),
            ("initial_guess", &self.initial_guess),
        ] {
            if points.iter().flatten().any(|v| !v.is_finite()) {
                return Err(bad(field, "contains NaN or an infinity"));
            }
        }
        for &r in &self.initial_radius {
            positive("initial_radius", r)?;
        }
        non_negative("bounds.disturbance", self.bounds.disturbance)?;
        non_negative("bounds.gps_radius", self.bounds.gps_radius)?;
        non_negative("bounds.relative_radius", self.bounds.relative_radius)?;
        self.bounds
            .range_bearing
            .validate()
            .map_err(|e| bad("bounds.range_bearing", e.to_string()))?;
        let reference_finite = match self.reference {
            ReferenceVelocity::Zero => true,
            ReferenceVelocity::Constant { velocity } => velocity.iter().all(|v| v.is_finite()),
            ReferenceVelocity::Turning {
                speed,
                course,
                turn_rate,
            } => [speed, course, turn_rate].iter().all(|v| v.is_finite()),
        };
        if !reference_finite {
            return Err(bad("reference", "contains NaN or an infinity"));
        }
        if let SyncMode::LossTolerant { input_history } = self.sync {
            if !self.max_speed_change.is_finite() {
                return Err(bad(
                    "max_speed_change",
                    "the loss-tolerant mode needs a finite rate limit (see FleetConfig::loss_tolerant)",
                ));
            }
            if input_history + 1 < n || input_history > 255 {
                return Err(bad(
                    "sync.input_history",
                    format!(
                        "must be between N − 1 = {} and 255, got {input_history}",
                        n - 1
                    ),
                ));
            }
        }
        if n > 255 {
            return Err(bad("n_vehicles", "frames address at most 255 vehicles"));
        }
        if let Some(r) = self.recovery {
            let (c, h) = r.area;
            if r.after_faults == 0 || !c.iter().all(|v| v.is_finite()) || !h.is_finite() || h <= 0.0
            {
                return Err(bad(
                    "recovery",
                    "needs after_faults ≥ 1 and a finite area with a positive half-width",
                ));
            }
        }
        Ok(())
    }

    /// This configuration in the loss-tolerant mode, with an input history of
    /// `2N − 1` slots and, where there was no rate limit, [`DEFAULT_RATE_LIMIT`].
    pub fn loss_tolerant(mut self) -> FleetConfig {
        self.sync = SyncMode::LossTolerant {
            input_history: 2 * self.n_vehicles - 1,
        };
        if !self.max_speed_change.is_finite() {
            self.max_speed_change = DEFAULT_RATE_LIMIT;
        }
        self
    }

    /// Dimension `2N` of the fleet state.
    pub fn state_dim(&self) -> usize {
        2 * self.n_vehicles
    }

    /// The order a reduction brings the fleet set to: the working order of
    /// [`Reduction`], capped at `n_max`.
    pub fn reduction_order(&self) -> usize {
        self.reduction
            .working_order
            .map_or(self.n_max, |o| o.min(self.n_max))
    }

    /// The coupling window in effect ([`Reduction::window`]): `None` when
    /// every vehicle stays coupled (no window, or one of `N − 1` or more).
    pub fn coupling_window(&self) -> Option<usize> {
        self.reduction.window.filter(|&k| k + 1 < self.n_vehicles)
    }

    /// The measured real-time settings for the paper's fleets
    /// (`docs/performance.md`, "Real time"): working order `min(n_max, 15)`,
    /// template share 0.5, and a broadcast polygon from 8 initial
    /// directions refined until its outer and inner polygons agree to 3 %.
    /// On the paper's AUVs (N = 4) the mean own-set area stays within
    /// ≈ 1–2 % of the paper's `n_max = 100`, and the broadcaster's median
    /// step falls from 44–1 000 ms (growing over a mission) to ≈ 10 ms.
    /// A coupling window of 4 ([`Reduction::window`]; `docs/performance.md`,
    /// "Fleets of 16 to 64") bounds a node's slot as the fleet grows (within
    /// 250 ms at N = 16) and changes nothing for five vehicles or fewer. The
    /// reduction's supports run on two threads (results bit-identical).
    pub fn real_time(mut self) -> FleetConfig {
        self.reduction.working_order = Some(self.n_max.min(15));
        self.reduction.template_fraction = 0.5;
        self.reduction.window = Some(4);
        self.reduction.threads = 2;
        self.polygon = PolygonBudget {
            initial_directions: 8,
            max_directions: 32,
            refine_tolerance: 0.03,
        };
        self
    }

    /// This configuration working at order `order` (see [`Reduction`]).
    pub fn with_working_order(mut self, order: usize) -> FleetConfig {
        self.reduction.working_order = Some(order);
        self
    }

    /// This configuration with the coupling window `window`
    /// ([`Reduction::window`]; `None`: the whole fleet stays coupled).
    pub fn with_coupling_window(mut self, window: Option<usize>) -> FleetConfig {
        self.reduction.window = window;
        self
    }

    /// Number of sides `2 n_transmit − 2` of the broadcast polygon.
    pub fn broadcast_sides(&self) -> usize {
        2 * self.n_transmit - 2
    }
}

impl FleetConfig {
    /// The AUV configuration of [RS, Sec. 3.1]: N = 4, offsets (31),
    /// `n_max = 100`, `n_transmit = 4`, `K_p = 0.1`, `r = ±0.01`, `b = ±10°`,
    /// `‖w‖_∞ ≤ 0.1`, `p_u = 0.1`; the initial guess 0.5 m off the nominal
    /// formation, `X_0` boxes of half-width 2 m; a 0.3 m/s reference to the East.
    pub fn auv_paper(variant: Variant) -> FleetConfig {
        let offsets = vec![[0.0, 0.0], [5.0, 0.0], [-5.0, -5.0], [-5.0, 5.0]];
        let guess: Vec<[f64; 2]> = offsets.iter().map(|d| [-d[0] + 0.5, -d[1] - 0.5]).collect();
        FleetConfig {
            n_vehicles: 4,
            dt: 0.5,
            n_max: 100,
            n_transmit: 4,
            gain: 0.1,
            centroid_gain: 0.0,
            offsets,
            max_speed: 1.0,
            max_speed_change: f64::INFINITY,
            reference: ReferenceVelocity::Constant {
                velocity: [0.3, 0.0],
            },
            bounds: Bounds {
                disturbance: 0.1,
                range_bearing: RangeBearingNoise::symmetric(0.01, 10f64.to_radians()),
                gps_radius: 0.1,
                relative_radius: 0.1,
            },
            variant,
            precision: message::Precision::F64,
            initial_guess: guess,
            initial_radius: vec![2.0; 4],
            sync: SyncMode::Lossless,
            fleet_id: 0,
            recovery: None,
            reduction: Reduction::default(),
            polygon: PolygonBudget::default(),
        }
    }

    /// The drone configuration of [RS, Sec. 3.2] relative to the fire at the
    /// origin: N = 3, offsets (32), `n_max = 20`, `b = ±30°`, relative-position
    /// radius 0.1, a centroid gain 0.1 that keeps the fire at the formation's
    /// centre; guesses 1 m off, `X_0` boxes of half-width 10 m.
    pub fn drone_paper(variant: Variant) -> FleetConfig {
        let offsets = vec![[0.0, 0.0], [10.0, 5.0], [10.0, -5.0]];
        let p1 = [20.0 / 3.0, 0.0];
        let guess: Vec<[f64; 2]> = offsets
            .iter()
            .map(|d| [p1[0] - d[0] + 1.0, p1[1] - d[1] + 1.0])
            .collect();
        FleetConfig {
            n_vehicles: 3,
            dt: 0.5,
            n_max: 20,
            n_transmit: 4,
            gain: 0.1,
            centroid_gain: 0.1,
            offsets,
            max_speed: 2.0,
            max_speed_change: f64::INFINITY,
            reference: ReferenceVelocity::Zero,
            bounds: Bounds {
                disturbance: 0.1,
                range_bearing: RangeBearingNoise::symmetric(0.01, 30f64.to_radians()),
                gps_radius: 0.1,
                relative_radius: 0.1,
            },
            variant,
            precision: message::Precision::F64,
            initial_guess: guess,
            initial_radius: vec![10.0; 3],
            sync: SyncMode::Lossless,
            fleet_id: 0,
            recovery: None,
            reduction: Reduction::default(),
            polygon: PolygonBudget::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_the_papers_auv_fleet() {
        let d = FleetConfig::default();
        assert_eq!(d, FleetConfig::auv_paper(Variant::Ccg));
        assert!(d.validate().is_ok());
    }

    #[test]
    fn compact_messages_bound_the_side_count() {
        let mut c = FleetConfig {
            precision: Precision::Compact,
            ..FleetConfig::default()
        };
        for (n, ok) in [(4, true), (128, true), (129, false)] {
            c.n_transmit = n;
            assert_eq!(c.validate().is_ok(), ok, "n_transmit = {n}");
        }
    }

    #[cfg(feature = "serde")]
    #[test]
    fn serde_round_trips_through_toml() {
        let mut tolerant = FleetConfig::drone_paper(Variant::ConstrainedZonotope)
            .loss_tolerant()
            .real_time();
        tolerant.precision = Precision::Compact;
        let mut recovering = FleetConfig::auv_paper(Variant::NonCooperative);
        recovering.precision = Precision::F32;
        recovering.recovery = Some(Recovery {
            after_faults: 3,
            area: ([1.0, -2.0], 50.0),
            whole_fleet: true,
        });
        recovering.reference = ReferenceVelocity::Turning {
            speed: 0.5,
            course: 0.1,
            turn_rate: -0.02,
        };
        for cfg in [FleetConfig::default(), tolerant, recovering] {
            let text = toml::to_string(&cfg).expect("serialize");
            let back: FleetConfig = toml::from_str(&text).expect("deserialize");
            assert_eq!(back, cfg, "{text}");
        }
    }

    #[cfg(feature = "serde")]
    #[test]
    fn serde_fills_missing_fields_from_default_and_rejects_unknown_ones() {
        let cfg: FleetConfig = toml::from_str(
            "n_max = 20\nvariant = \"cz\"\nprecision = \"f32\"\n\
             reference = { kind = \"zero\" }\n",
        )
        .expect("deserialize");
        let want = FleetConfig {
            n_max: 20,
            variant: Variant::ConstrainedZonotope,
            precision: Precision::F32,
            reference: ReferenceVelocity::Zero,
            ..FleetConfig::default()
        };
        assert_eq!(cfg, want);
        let e = toml::from_str::<FleetConfig>("n_maxx = 20").unwrap_err();
        assert!(e.to_string().contains("n_maxx"), "{e}");
        let e = toml::from_str::<FleetConfig>("precision = \"f16\"").unwrap_err();
        assert!(e.to_string().contains("f16"), "{e}");
    }
}
