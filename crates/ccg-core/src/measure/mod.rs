//! Measurement sets of [RS, Sec. 2.1.3] and [RS, eqs. (19)–(20)].
//!
//! Each function turns one measurement and its noise bounds into a set that is
//! guaranteed to contain every position consistent with them — an **outer
//! bound**, as a set-valued observer needs — in one of two families
//! ([`SetFamily`]):
//!
//! | measurement | [`SetFamily::Ccg`] | [`SetFamily::ConstrainedZonotope`] |
//! |---|---|---|
//! | range and bearing, eqs. (7)–(9) ([`range_bearing_set`]) | `conv(sector)`, eq. (10), Fig. 3 | tangent trapezoid, Fig. 2 |
//! | GPS, eq. (19), and relative position, eq. (20) ([`position_set`]) | ℓ2 disc | its bounding box |
//!
//! The paper compares the two families (Figs. 5–12): the CCG observer uses the
//! first column, the constrained-zonotope observer the second. Every set of
//! the second column contains the corresponding set of the first.
//!
//! # Soundness
//! All sets lean outward by a tiny margin (offsets and radii grow by
//! [`outward_pad`]`(scale) = 1e-12·scale + 1e-15`), so a position that lies on
//! the boundary of the exact set in real arithmetic — e.g. a true position
//! whose noise is exactly at a bound — stays inside the floating-point set.
//!
//! # Example
//! ```
//! use ccg_core::measure::{RangeBearing, RangeBearingNoise, SetFamily, range_bearing_set};
//! let y = RangeBearing { range: 7.07, bearing: 0.3 };
//! let noise = RangeBearingNoise::symmetric(0.01, 10f64.to_radians());
//! let ccg = range_bearing_set(&y, &noise, SetFamily::Ccg).unwrap();
//! let cz = range_bearing_set(&y, &noise, SetFamily::ConstrainedZonotope).unwrap();
//! assert_eq!((ccg.n_generators(), ccg.n_constraints()), (8, 6));
//! assert_eq!((cz.n_generators(), cz.n_constraints()), (6, 4));
//! assert!(cz.is_constrained_zonotope() && !ccg.is_constrained_zonotope());
//! ```

mod position;
mod range_bearing;

pub use position::position_set;
pub use range_bearing::{
    RangeBearing, RangeBearingNoise, SectorBounds, TANGENT_SEGMENT_WIDTH, TRAPEZOID_MAX_WIDTH,
    annular_sector_polygon, range_bearing_set, sector_hull_area, tangent_polygon_area,
    trapezoid_area,
};

/// Which family of sets a measurement is turned into.
///
/// The paper's experiments run the same observer twice: once with CCGs
/// (ℓ∞ and ℓ2 generator blocks) and once with constrained zonotopes (ℓ∞ blocks
/// only, [Scott16, Sec. 3]), Figs. 5–12.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum SetFamily {
    /// Constrained convex generators: ℓ2 discs allowed (eq. 10, Fig. 3).
    Ccg,
    /// Constrained zonotopes only: every set is a polytope with `B_∞`
    /// generators (Fig. 2). [`crate::Ccg::is_constrained_zonotope`] holds.
    ConstrainedZonotope,
}

/// The outward margin used by the measurement sets for a set of size `scale`
/// (a radius, or the largest coordinate involved): `1e-12·|scale| + 1e-15`.
///
/// It covers the rounding of the caller's own arithmetic (a measurement
/// `y = fl(p + v)`, angles `fl(y^b − v^b)`) and of the set's construction
/// (trig, Scott's Thm. 1), both a few ulps of `scale`.
///
/// # Soundness
/// Only enlarges sets: `1e-12` relative is four orders of magnitude above
/// the rounding it covers, and far below any physical noise bound.
///
/// # Examples
/// ```
/// use ccg_core::measure::outward_pad;
/// assert!(outward_pad(7.0) > 7e-12 && outward_pad(7.0) < 1e-11);
/// assert!(outward_pad(0.0) > 0.0);
/// ```
pub fn outward_pad(scale: f64) -> f64 {
    1e-12 * scale.abs() + 1e-15
}
