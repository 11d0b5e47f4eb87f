//! Synthetic "observer-like" fleet sets for tests and benchmarks of the n-D
//! reductions (no dependency on the observer crate, no random-number crate).
//!
//! Starting from a box around the true fleet state `x ∈ ℝ^{2N}`, each step
//! of `Δt = 0.5 s` does what one receiver of [RS, Alg. 1] does:
//! * prediction `X ← (X + Δt u) ⊕ W`, `W = [−w, w]^{2N}` (`2N` box generators);
//! * if the broadcaster `j = k mod N` is not the receiver `i`: `X ← X ∩_{C^j} H`
//!   with a random hexagon CZ `H` (8 generators, 6 rows) containing the true
//!   `p^j`, then `X ← X ∩_{C^{i,j}} Y` with a range–bearing CCG `Y`
//!   (trapezoid ∩ disc: 8 generators incl. an ℓ2 block of 2, 6 rows) built from
//!   noisy range and bearing of the true `p^i − p^j`;
//! * if the receiver is vehicle 0 and GPS is on: `X ← X ∩_{C^0}` a disc of
//!   radius `gps_radius` containing the true `p^0`.
//!
//! The true state stays inside `X` by construction: it is returned as a
//! witness point.

use ccg_core::faer::Mat;
use ccg_core::{Ccg, IntervalHull};

use crate::error::Result;

/// Parameters of [`observer_like`].
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverLikeConfig {
    /// Number of vehicles `N` (dimension `2N`).
    pub n_vehicles: usize,
    /// Number of steps.
    pub steps: usize,
    /// Index of the receiving vehicle.
    pub receiver: usize,
    /// GPS disc on vehicle 0 every step (when the receiver is vehicle 0).
    pub gps: bool,
    /// Disturbance bound `‖w‖_∞` per step.
    pub w: f64,
    /// Range noise bound (m).
    pub range_noise: f64,
    /// Bearing noise bound (rad).
    pub bearing_noise: f64,
    /// Hexagon offsets beyond the true point, drawn in `[lo, hi]` (m).
    pub hexagon_margin: (f64, f64),
    /// GPS disc radius (m).
    pub gps_radius: f64,
    /// Half-width of the initial box (m).
    pub initial_halfwidth: f64,
    /// Seed of the deterministic generator.
    pub seed: u64,
}

impl Default for ObserverLikeConfig {
    /// The AUV case of [RS, §3]: `N = 4`, `‖w‖_∞ ≤ 0.1`, range ±0.01 m,
    /// bearing ±10°, receiver 0 with GPS (radius 0.1), 20 steps.
    fn default() -> Self {
        ObserverLikeConfig {
            n_vehicles: 4,
            steps: 20,
            receiver: 0,
            gps: true,
            w: 0.1,
            range_noise: 0.01,
            bearing_noise: 10f64.to_radians(),
            hexagon_margin: (0.3, 1.5),
            gps_radius: 0.1,
            initial_halfwidth: 2.0,
            seed: 1,
        }
    }
}

/// A synthetic fleet set and the true state it contains.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverLike {
    /// The set `X_k`.
    pub set: Ccg,
    /// The true state at the last step (a point of `set`).
    pub truth: Vec<f64>,
}

/// SplitMix64: a tiny deterministic generator (no `rand` in library code).
#[derive(Debug, Clone)]
pub struct SplitMix(u64);

impl SplitMix {
    /// Seeded generator.
    pub fn new(seed: u64) -> Self {
        SplitMix(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    /// A direction drawn uniformly on the unit sphere of `ℝⁿ` (Box–Muller).
    pub fn direction(&mut self, n: usize) -> Vec<f64> {
        loop {
            let v: Vec<f64> = (0..n)
                .map(|_| {
                    let (u1, u2) = (self.unit().max(1e-300), self.unit());
                    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
                })
                .collect();
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm > 1e-9 {
                return v.iter().map(|x| x / norm).collect();
            }
        }
    }
}

/// `C^j = e_jᵀ ⊗ I₂` (2 × 2N).
pub fn selector(n_vehicles: usize, j: usize) -> Mat<f64> {
    Mat::from_fn(
        2,
        2 * n_vehicles,
        |r, c| if c == 2 * j + r { 1.0 } else { 0.0 },
    )
}

/// `C^{i,j} = (e_i − e_j)ᵀ ⊗ I₂` (2 × 2N).
pub fn relative_selector(n_vehicles: usize, i: usize, j: usize) -> Mat<f64> {
    Mat::from_fn(2, 2 * n_vehicles, |r, c| {
        if c == 2 * i + r {
            1.0
        } else if c == 2 * j + r {
            -1.0
        } else {
            0.0
        }
    })
}

/// A random hexagon CZ (Scott16 Thm. 1: 8 generators, 6 rows) containing `p`:
/// normals at `θ₀ + lπ/3`, offsets `nᵀp + margin_l`.
pub fn hexagon(p: [f64; 2], margin: (f64, f64), rng: &mut SplitMix) -> Result<Ccg> {
    let t0 = rng.uniform(0.0, std::f64::consts::PI);
    let mut h = Mat::zeros(6, 2);
    let mut k = vec![0.0; 6];
    let mut max_margin: f64 = 0.0;
    for l in 0..6 {
        let t = t0 + l as f64 * std::f64::consts::PI / 3.0;
        let (c, s) = (t.cos(), t.sin());
        h[(l, 0)] = c;
        h[(l, 1)] = s;
        let m = rng.uniform(margin.0, margin.1);
        max_margin = max_margin.max(m);
        k[l] = c * p[0] + s * p[1] + m;
    }
    // Every point of the hexagon is within max_margin / cos(π/6) of p.
    let r = max_margin / (std::f64::consts::PI / 6.0).cos() * 1.001;
    let bx = IntervalHull {
        lo: vec![p[0] - r, p[1] - r],
        hi: vec![p[0] + r, p[1] + r],
    };
    Ok(Ccg::from_halfspaces(h.as_ref(), &k, Some(&bx))?)
}

/// The range–bearing CCG of [RS, eq. (10)] for range `ρ ∈ [ρ_min, ρ_max]` and
/// bearing `α ∈ [α_min, α_max]` (`0 < Δ < π`): the trapezoid CZ (Thm. 1,
/// 6 generators, 4 rows) intersected with the disc of radius `ρ_max`
/// (8 generators incl. an ℓ2 block of 2, 6 rows) = conv(annular sector).
pub fn range_bearing(rho: (f64, f64), alpha: (f64, f64)) -> Result<Ccg> {
    let (rmin, rmax) = (rho.0.max(0.0), rho.1);
    let (amin, amax) = alpha;
    let delta = amax - amin;
    let am = 0.5 * (amin + amax);
    let (cm, sm) = (am.cos(), am.sin());
    let h = ccg_core::faer::mat![
        [cm, sm],
        [-cm, -sm],
        [amin.sin(), -amin.cos()],
        [-amax.sin(), amax.cos()],
    ];
    let k = [rmax, -rmin * (0.5 * delta).cos(), 0.0, 0.0];
    let far = rmax / (0.5 * delta).cos();
    let verts = [
        [rmin * amin.cos(), rmin * amin.sin()],
        [rmin * amax.cos(), rmin * amax.sin()],
        [far * amin.cos(), far * amin.sin()],
        [far * amax.cos(), far * amax.sin()],
    ];
    let pad = 1e-9 * (1.0 + far);
    let bx = IntervalHull {
        lo: (0..2)
            .map(|i| verts.iter().map(|v| v[i]).fold(f64::INFINITY, f64::min) - pad)
            .collect(),
        hi: (0..2)
            .map(|i| verts.iter().map(|v| v[i]).fold(f64::NEG_INFINITY, f64::max) + pad)
            .collect(),
    };
    let trap = Ccg::from_halfspaces(h.as_ref(), &k, Some(&bx))?;
    let disc = Ccg::ball_l2(&[0.0, 0.0], rmax)?;
    Ok(trap.intersect(&disc)?)
}

/// A running synthetic observer: the true state, the random stream and the
/// step counter, so that the *same* updates can be applied to several sets
/// (e.g. to a set and to its reduction, to see whether later measurements
/// absorb the overestimation of a reduction).
#[derive(Debug, Clone)]
pub struct ObserverLikeSim {
    cfg: ObserverLikeConfig,
    rng: SplitMix,
    truth: Vec<f64>,
    k: usize,
    w_box: Ccg,
}

impl ObserverLikeSim {
    /// The simulation at step 0 and the initial box `X_0` around the truth.
    ///
    /// # Errors
    /// Only from `ccg-core` constructors (non-finite configuration values).
    pub fn new(cfg: &ObserverLikeConfig) -> Result<(ObserverLikeSim, Ccg)> {
        let nv = cfg.n_vehicles;
        let n = 2 * nv;
        let mut rng = SplitMix::new(cfg.seed);
        // Formation-like true positions, 5 m apart.
        let mut truth: Vec<f64> = (0..nv)
            .flat_map(|i| {
                let a = 2.0 * std::f64::consts::PI * i as f64 / nv.max(1) as f64;
                [5.0 * a.cos(), 5.0 * a.sin()]
            })
            .collect();
        for v in truth.iter_mut() {
            *v += rng.uniform(-0.5, 0.5);
        }
        let lo: Vec<f64> = truth.iter().map(|v| v - cfg.initial_halfwidth).collect();
        let hi: Vec<f64> = truth.iter().map(|v| v + cfg.initial_halfwidth).collect();
        let x = Ccg::interval(&lo, &hi)?;
        let w_box = Ccg::ball_linf(&vec![0.0; n], cfg.w)?;
        Ok((
            ObserverLikeSim {
                cfg: cfg.clone(),
                rng,
                truth,
                k: 0,
                w_box,
            },
            x,
        ))
    }

    /// The true state now (a point of every set the updates were applied to).
    pub fn truth(&self) -> &[f64] {
        &self.truth
    }

    /// One step (prediction, hexagon and range–bearing from the broadcaster,
    /// GPS), applied identically to every set in `sets`.
    ///
    /// # Errors
    /// Dimension errors from `ccg-core` if a set is not in `ℝ^{2N}`.
    pub fn step(&mut self, sets: &mut [Ccg]) -> Result<()> {
        let cfg = &self.cfg;
        let rng = &mut self.rng;
        let truth = &mut self.truth;
        let nv = cfg.n_vehicles;
        let n = 2 * nv;
        let dt = 0.5;
        self.k += 1;
        let k = self.k;
        // Prediction.
        let u: Vec<f64> = (0..n).map(|_| dt * rng.uniform(-0.5, 0.5)).collect();
        for (t, ui) in truth.iter_mut().zip(&u) {
            *t += ui + rng.uniform(-cfg.w, cfg.w);
        }
        for x in sets.iter_mut() {
            *x = x.translate(&u)?.minkowski_sum(&self.w_box)?;
        }
        let j = k % nv;
        let i = cfg.receiver;
        if j != i {
            let pj = [truth[2 * j], truth[2 * j + 1]];
            let hex = hexagon(pj, cfg.hexagon_margin, rng)?;
            let rel = [truth[2 * i] - pj[0], truth[2 * i + 1] - pj[1]];
            let range = (rel[0] * rel[0] + rel[1] * rel[1]).sqrt()
                + rng.uniform(-cfg.range_noise, cfg.range_noise);
            let bearing = rel[1].atan2(rel[0]) + rng.uniform(-cfg.bearing_noise, cfg.bearing_noise);
            let y = range_bearing(
                (range - cfg.range_noise, range + cfg.range_noise),
                (bearing - cfg.bearing_noise, bearing + cfg.bearing_noise),
            )?;
            let (cj, cij) = (selector(nv, j), relative_selector(nv, i, j));
            for x in sets.iter_mut() {
                *x = x
                    .intersect_mapped(cj.as_ref(), &hex)?
                    .intersect_mapped(cij.as_ref(), &y)?;
            }
        }
        if cfg.gps && i == 0 {
            let a = rng.uniform(0.0, 2.0 * std::f64::consts::PI);
            let r = rng.uniform(0.0, 0.7 * cfg.gps_radius);
            let centre = [truth[0] + r * a.cos(), truth[1] + r * a.sin()];
            let disc = Ccg::ball_l2(&centre, cfg.gps_radius)?;
            let c0 = selector(nv, 0);
            for x in sets.iter_mut() {
                *x = x.intersect_mapped(c0.as_ref(), &disc)?;
            }
        }
        Ok(())
    }
}

/// Builds an observer-like set (see the module docs): [`ObserverLikeSim`]
/// run for `cfg.steps` steps.
///
/// # Errors
/// Only from the exact operations of `ccg-core` (dimension errors cannot
/// occur for a valid config; `receiver` must be `< n_vehicles`).
///
/// # Examples
/// ```
/// use ccg_reduce::nd::synthetic::{ObserverLikeConfig, observer_like};
/// let cfg = ObserverLikeConfig { n_vehicles: 2, steps: 3, ..Default::default() };
/// let s = observer_like(&cfg).unwrap();
/// assert_eq!(s.set.dim(), 4);
/// assert_eq!(s.truth.len(), 4);
/// ```
pub fn observer_like(cfg: &ObserverLikeConfig) -> Result<ObserverLike> {
    let (mut sim, x) = ObserverLikeSim::new(cfg)?;
    let mut sets = [x];
    for _ in 0..cfg.steps {
        sim.step(&mut sets)?;
    }
    let [set] = sets;
    Ok(ObserverLike {
        set,
        truth: sim.truth.clone(),
    })
}
