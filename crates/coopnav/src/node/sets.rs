//! The selectors `C^i`, `C^{i,j}` of the updates, and the set helpers of
//! the node's sound fallbacks: the emptiness guard, the certified interval
//! hull (as a box or a broadcast 4-gon) and re-acquisition of a vehicle.

use ccg_core::faer::Mat;
use ccg_core::{Ccg, Emptiness};
use ccg_reduce::planar::Polygon;

use crate::error::Result;

/// `C^i = e^{iᵀ} ⊗ I₂`, a `2 × 2N` selector.
pub fn selector(i: usize, n: usize) -> Mat<f64> {
    Mat::from_fn(2, 2 * n, |r, c| if c == 2 * i + r { 1.0 } else { 0.0 })
}

/// `C^{i,j} = (e^i − e^j)ᵀ ⊗ I₂`.
pub fn relative_selector(i: usize, j: usize, n: usize) -> Mat<f64> {
    Mat::from_fn(2, 2 * n, |r, c| {
        if c == 2 * i + r {
            1.0
        } else if c == 2 * j + r {
            -1.0
        } else {
            0.0
        }
    })
}

/// Whether the set is certified non-empty (a failed solve is "not shown").
pub(super) fn shown_non_empty(set: &Ccg) -> bool {
    matches!(set.emptiness(), Ok(Emptiness::NonEmpty { .. }))
}

/// The certified interval hull of `set` as a box, if every face is finite.
pub(super) fn hull_box(set: &Ccg) -> Option<Ccg> {
    let hull = set.interval_hull().ok()?;
    if hull.lo.iter().chain(&hull.hi).any(|v| !v.is_finite()) {
        return None;
    }
    Ccg::interval(&hull.lo, &hull.hi).ok()
}

/// The broadcast polygon when the adaptive enclosing polygon fails: the
/// certified interval hull of the own set as a 4-gon (sound, looser).
pub(super) fn hull_polygon(own: &Ccg) -> Option<Polygon> {
    let hull = own.interval_hull().ok()?;
    let (lo, hi) = (&hull.lo, &hull.hi);
    if lo.len() != 2 || lo.iter().chain(hi).any(|v| !v.is_finite()) {
        return None;
    }
    let c = [0.5 * lo[0] + 0.5 * hi[0], 0.5 * lo[1] + 0.5 * hi[1]];
    // Offsets rounded up so that the box is covered exactly.
    let offsets = vec![
        (hi[0] - c[0]).next_up(),
        (hi[1] - c[1]).next_up(),
        (c[0] - lo[0]).next_up(),
        (c[1] - lo[1]).next_up(),
    ];
    let normals = vec![[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]];
    Polygon::new(
        c,
        normals,
        offsets
            .into_iter()
            .map(|o| o.max(f64::MIN_POSITIVE))
            .collect(),
    )
    .ok()
}

/// The vehicles whose coordinates a `2 × 2N` update selector touches.
pub(super) fn vehicles_of(r: &Mat<f64>) -> Vec<usize> {
    (0..r.ncols() / 2)
        .filter(|&j| (0..r.nrows()).any(|i| r[(i, 2 * j)] != 0.0 || r[(i, 2 * j + 1)] != 0.0))
        .collect()
}

/// `P_j X ⊕ B_j`: the set with vehicle `j`'s coordinates replaced by the
/// operating area. It contains every state whose other coordinates are in
/// the projection of `X` and whose vehicle `j` is in the area.
pub(super) fn reacquire(set: &Ccg, j: usize, area: ([f64; 2], f64)) -> Result<Ccg> {
    let dim = set.dim();
    let p = Mat::from_fn(
        dim,
        dim,
        |r, c| {
            if r == c && r / 2 != j { 1.0 } else { 0.0 }
        },
    );
    let mut lo = vec![0.0; dim];
    let mut hi = vec![0.0; dim];
    for a in 0..2 {
        lo[2 * j + a] = (area.0[a] - area.1).next_down();
        hi[2 * j + a] = (area.0[a] + area.1).next_up();
    }
    Ok(set
        .linear_map(p.as_ref())?
        .minkowski_sum(&Ccg::interval(&lo, &hi)?)?)
}
