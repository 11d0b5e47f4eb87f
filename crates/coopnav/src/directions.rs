//! Template directions for the fleet state, the input of the template steps
//! of `ccg_reduce::nd` ([`ccg_reduce::nd::NdReduceOptions::template_directions`]).
//!
//! `ccg-reduce` takes any list of directions and knows nothing of vehicles;
//! the fleet's layout `x = (p¹, …, p^N)` lives here, with the observer that
//! uses it.

/// Directions for the fleet state `x = (p¹, …, p^N) ∈ ℝ^{2N}`: for every
/// vehicle `i`, `C^{iᵀ} u(θ)`, and for every pair `i < j`,
/// `(C^i − C^j)ᵀ u(θ) / √2`, with `u(θ) = (cos θ, sin θ)` and `θ = kπ/a`,
/// `k = 0, …, a − 1` (`a` = `per_vehicle` resp. `per_pair`). Half a circle is
/// enough: the reductions use every direction with both signs.
/// `C^i = e_iᵀ ⊗ I₂` and `C^{i,j} = (e_i − e_j)ᵀ ⊗ I₂` as in [RS, §2.5].
///
/// The per-vehicle directions come first, so the reduction finds each
/// vehicle's position `(2i, 2i + 1)` among the coordinate pairs the
/// directions span and gives it adaptive planar facets (see
/// `ccg_reduce::nd`, "Adaptive planar facets"). The node uses
/// `fleet_directions(N, 4, 4)`, the measured recommendation of
/// `docs/performance.md`.
///
/// # Examples
/// ```
/// let d = coopnav::fleet_directions(3, 4, 2);
/// assert_eq!(d.len(), 3 * 4 + 3 * 2);
/// assert_eq!(d[0].len(), 6);
/// ```
pub fn fleet_directions(n_vehicles: usize, per_vehicle: usize, per_pair: usize) -> Vec<Vec<f64>> {
    let n = 2 * n_vehicles;
    let mut out = Vec::new();
    let angle = |k: usize, a: usize| std::f64::consts::PI * k as f64 / a as f64;
    for i in 0..n_vehicles {
        for k in 0..per_vehicle {
            let t = angle(k, per_vehicle);
            let mut d = vec![0.0; n];
            d[2 * i] = t.cos();
            d[2 * i + 1] = t.sin();
            out.push(d);
        }
    }
    let s = std::f64::consts::FRAC_1_SQRT_2;
    for i in 0..n_vehicles {
        for j in i + 1..n_vehicles {
            for k in 0..per_pair {
                let t = angle(k, per_pair);
                let mut d = vec![0.0; n];
                d[2 * i] = s * t.cos();
                d[2 * i + 1] = s * t.sin();
                d[2 * j] = -s * t.cos();
                d[2 * j + 1] = -s * t.sin();
                out.push(d);
            }
        }
    }
    out
}

/// The template directions of a coupling window's reduction over `m`
/// coupled vehicles ([`crate::Reduction::window`]): [`fleet_directions`]
/// with 4 directions per pair but only the two diagonals `θ = π/4, 3π/4` per
/// vehicle. The reduction always certifies the box faces `±e_i` first, and
/// the per-vehicle directions `θ = 0, π/2` of [`fleet_directions`] repeat
/// them (to rounding), so each would cost a support query for a half-space
/// it already has; the share of the budget goes to relative directions
/// instead.
///
/// # Examples
/// ```
/// let d = coopnav::window_directions(3);
/// assert_eq!(d.len(), 3 * 2 + 3 * 4);
/// ```
pub fn window_directions(m: usize) -> Vec<Vec<f64>> {
    let n = 2 * m;
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let mut out = Vec::new();
    for i in 0..m {
        for sign in [1.0, -1.0] {
            let mut d = vec![0.0; n];
            d[2 * i] = s;
            d[2 * i + 1] = sign * s;
            out.push(d);
        }
    }
    out.extend(fleet_directions(m, 0, 4));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fleet_directions_cover_vehicles_and_pairs() {
        let d = fleet_directions(4, 3, 2);
        assert_eq!(d.len(), 4 * 3 + 6 * 2);
        for v in &d {
            assert_eq!(v.len(), 8);
            let norm: f64 = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!((norm - 1.0).abs() < 1e-12);
        }
        // A pairwise direction weighs the two vehicles with opposite signs.
        let pair = &d[12];
        assert!(pair[0] > 0.0 && pair[2] < 0.0 && pair[4] == 0.0);
    }
}
