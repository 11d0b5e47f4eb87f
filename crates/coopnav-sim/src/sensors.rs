//! What the simulated vehicles measure: their [`Sensors`], how noise is
//! drawn inside its bounds ([`NoiseMode`]), injected faults, and the
//! [`MeasurementModel`] that [`draw_measurements`] draws a slot from
//! ([RS, eqs. (16)–(21)]).

use ccg_core::measure::{RangeBearing, RangeBearingNoise};
use rand::RngExt;
use rand::rngs::StdRng;

use coopnav::Measurement;
use vehicles::DisturbancePattern;

use crate::{SimSetup, uniform};

/// Which sensors the simulated vehicles carry.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensors {
    /// Vehicles with GPS (absolute position, eq. 19).
    pub gps: Vec<usize>,
    /// Receivers measure range and bearing to the broadcaster (USBL, eq. 16).
    pub usbl: bool,
    /// Every vehicle measures range and bearing of its own position relative to
    /// the origin each slot (the drone camera, eq. 21).
    pub camera: bool,
    /// Receivers measure the relative position of the broadcaster (eq. 20).
    pub relative_position: bool,
}

/// How the noise inside its bounds is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NoiseMode {
    /// Uniform inside the bounds.
    #[default]
    Uniform,
    /// At the extremes: every range and bearing error at one end of its
    /// interval, every position error on the circle, and (for the drones)
    /// every disturbance at a corner of its box: the corners that stress
    /// the sets most.
    Extremes,
    /// A sign pattern that pushes `vehicle` (0-based) one way: its
    /// disturbance always at the corner `signs` ([`DisturbancePattern::Fixed`],
    /// drones), and every measurement involving it (its own GPS
    /// and camera, range–bearing and relative positions to or from it) with
    /// the range error at the end `signs[0]`, the bearing error at the end
    /// `signs[1]` and position errors on the circle in the direction `signs`.
    /// The other vehicles' noise is uniform.
    Push {
        /// The pushed vehicle (0-based).
        vehicle: usize,
        /// Signs (`> 0`: the upper end).
        signs: [i8; 2],
    },
}

impl NoiseMode {
    /// How a draw that involves the vehicles `involved` is made under this
    /// mode: a vehicle's disturbance (`involved = [i]`), its own GPS or
    /// camera measurement (`[i]`), or a measurement between it and the
    /// broadcaster (`[i, s]`). [`DisturbancePattern::Corners`] is the
    /// extremes (every error at one end of its interval or on its circle,
    /// every disturbance at a corner of its box); a push applies its fixed
    /// corner to every draw that involves the pushed vehicle.
    pub fn pattern_for(self, involved: &[usize]) -> DisturbancePattern {
        match self {
            NoiseMode::Uniform => DisturbancePattern::Uniform,
            NoiseMode::Extremes => DisturbancePattern::Corners,
            NoiseMode::Push { vehicle, signs } if involved.contains(&vehicle) => {
                DisturbancePattern::Fixed(signs)
            }
            NoiseMode::Push { .. } => DisturbancePattern::Uniform,
        }
    }

    /// The disturbance pattern of vehicle `i` under this mode.
    pub fn disturbance_pattern(self, i: usize) -> DisturbancePattern {
        self.pattern_for(&[i])
    }
}

/// Faults to inject.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FaultInjection {
    /// In these slots, every range–bearing measurement is shifted by 50·(range
    /// noise bound) + 1 m, breaking its bound.
    pub bad_range_at: Vec<u64>,
    /// In these slots, the broadcast bytes are corrupted (truncated) in transit.
    pub corrupt_message_at: Vec<u64>,
}

/// A range–bearing measurement of `p` with noise drawn within `noise`.
pub fn measure_range_bearing(
    p: [f64; 2],
    noise: &RangeBearingNoise,
    rng: &mut StdRng,
) -> RangeBearing {
    let vr = uniform(rng, noise.range.0, noise.range.1);
    let vb = uniform(rng, noise.bearing.0, noise.bearing.1);
    RangeBearing {
        range: p[0].hypot(p[1]) + vr,
        bearing: p[1].atan2(p[0]) + vb,
    }
}

/// A position measurement `p + v` with `‖v‖₂ ≤ radius`, drawn uniformly in the disc.
pub fn measure_position(p: [f64; 2], radius: f64, rng: &mut StdRng) -> [f64; 2] {
    if radius <= 0.0 {
        return p;
    }
    let r = radius * uniform(rng, 0.0, 1.0).sqrt();
    let t = uniform(rng, 0.0, std::f64::consts::TAU);
    [p[0] + r * t.cos(), p[1] + r * t.sin()]
}

fn extreme(rng: &mut StdRng, lo: f64, hi: f64) -> f64 {
    if rng.random_bool(0.5) { lo } else { hi }
}

/// What the sensors of a simulated fleet measure and how their noise is
/// drawn: the part of a [`SimSetup`] that [`draw_measurements`] needs.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasurementModel {
    /// Which sensors the vehicles carry.
    pub sensors: Sensors,
    /// True range–bearing noise bounds.
    pub noise: RangeBearingNoise,
    /// GPS noise radius `[m]`.
    pub gps_radius: f64,
    /// Relative-position noise radius `[m]`.
    pub relative_radius: f64,
    /// How the noise is drawn inside its bounds.
    pub mode: NoiseMode,
    /// The range shift of an injected fault `[m]`: `50·r + 1` with `r` the
    /// observer's upper range-noise bound, far outside any bound.
    pub fault_shift: f64,
}

impl MeasurementModel {
    /// The model of `setup` (its sensors, true noise, the radii of its
    /// observer bounds and its noise mode).
    pub fn of(setup: &SimSetup) -> MeasurementModel {
        MeasurementModel {
            sensors: setup.sensors.clone(),
            noise: setup.noise,
            gps_radius: setup.config.bounds.gps_radius,
            relative_radius: setup.config.bounds.relative_radius,
            mode: setup.noise_mode,
            fault_shift: 50.0 * setup.config.bounds.range_bearing.range.1.abs() + 1.0,
        }
    }
}

/// The measurements of every vehicle in one slot with broadcaster `s`, the
/// true positions being `now`, drawn from `rng` in the harness's fixed order
/// (per vehicle: range–bearing to the broadcaster, relative position, own
/// range–bearing, GPS). `bad_range` shifts every range by the model's
/// `fault_shift`, breaking its bound (fault injection). Any process that simulates the
/// world (the Zenoh world process, say) calls this to draw exactly what
/// [`World`](crate::World) draws for the same seed.
pub fn draw_measurements(
    now: &[[f64; 2]],
    s: usize,
    model: &MeasurementModel,
    bad_range: bool,
    rng: &mut StdRng,
) -> Vec<Vec<Measurement>> {
    let sensors = &model.sensors;
    let noise = &model.noise;
    let shift = model.fault_shift;
    (0..now.len())
        .map(|i| {
            let mut measurements = Vec::new();
            let rel = [now[i][0] - now[s][0], now[i][1] - now[s][1]];
            let pair = model.mode.pattern_for(&[i, s]);
            let own = model.mode.pattern_for(&[i]);
            if i != s && sensors.usbl {
                let mut y = draw_range_bearing(rel, noise, pair, rng);
                if bad_range {
                    y.range += shift;
                }
                measurements.push(Measurement::RangeBearingTo { other: s, y });
            }
            if i != s && sensors.relative_position {
                let y = draw_position(rel, model.relative_radius, pair, rng);
                measurements.push(Measurement::RelativePosition { other: s, y });
            }
            if sensors.camera {
                let mut y = draw_range_bearing(now[i], noise, own, rng);
                if bad_range {
                    y.range += shift;
                }
                measurements.push(Measurement::RangeBearingOwn { y });
            }
            if sensors.gps.contains(&i) {
                let y = draw_position(now[i], model.gps_radius, own, rng);
                measurements.push(Measurement::Position { y });
            }
            measurements
        })
        .collect()
}

fn draw_range_bearing(
    p: [f64; 2],
    noise: &RangeBearingNoise,
    draw: DisturbancePattern,
    rng: &mut StdRng,
) -> RangeBearing {
    let end = |s: i8, (lo, hi): (f64, f64)| if s > 0 { hi } else { lo };
    let (vr, vb) = match draw {
        DisturbancePattern::Uniform => return measure_range_bearing(p, noise, rng),
        DisturbancePattern::Corners => (
            extreme(rng, noise.range.0, noise.range.1),
            extreme(rng, noise.bearing.0, noise.bearing.1),
        ),
        DisturbancePattern::Fixed([sr, sb]) => (end(sr, noise.range), end(sb, noise.bearing)),
    };
    RangeBearing {
        range: (p[0].hypot(p[1]) + vr).max(0.0),
        bearing: p[1].atan2(p[0]) + vb,
    }
}

fn draw_position(p: [f64; 2], radius: f64, draw: DisturbancePattern, rng: &mut StdRng) -> [f64; 2] {
    // Just inside the circle, so that rounding cannot push it out.
    let r = radius * (1.0 - 1e-9);
    let t = match draw {
        DisturbancePattern::Uniform => return measure_position(p, radius, rng),
        DisturbancePattern::Corners => uniform(rng, 0.0, std::f64::consts::TAU),
        DisturbancePattern::Fixed([sx, sy]) => f64::from(sy.signum()).atan2(f64::from(sx.signum())),
    };
    [p[0] + r * t.cos(), p[1] + r * t.sin()]
}
