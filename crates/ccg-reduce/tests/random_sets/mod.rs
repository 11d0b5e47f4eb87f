//! Seeded random sets for the n-D tests: a tiny deterministic generator and
//! a random hexagon around a point. No fleet, vehicle or schedule here: the
//! fleet sets live in `coopnav-sim` (`tests/reduce_fleet_sets.rs`).
#![allow(dead_code)]

use ccg_core::faer::Mat;
use ccg_core::{Ccg, CcgError, IntervalHull};

/// SplitMix64: a tiny deterministic generator (the sets of these tests do
/// not depend on the version of a random-number crate).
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

/// A random hexagon CZ (Scott16 Thm. 1: 8 generators, 6 rows) containing `p`:
/// normals at `θ₀ + lπ/3`, offsets `nᵀp + margin_l`, margins drawn in
/// `[margin.0, margin.1)`.
pub fn hexagon(p: [f64; 2], margin: (f64, f64), rng: &mut SplitMix) -> Result<Ccg, CcgError> {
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
    Ccg::from_halfspaces(h.as_ref(), &k, Some(&bx))
}
