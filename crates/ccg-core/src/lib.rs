//! # ccg-core: constrained convex generators
//!
//! A *constrained convex generator* (CCG) [RS, Def. 1] is
//!
//! ```math
//! \mathcal Z = \{ G\xi + c : A\xi = b,\ \xi \in C_1 \times \dots \times C_p \} \subset \mathbb R^n,
//! ```
//!
//! where each `C_j` is a unit ℓ∞, ℓ2 or ℓ1 ball, a second-order cone or an
//! orthant ([`Block`]). CCGs contain zonotopes, constrained zonotopes,
//! ellipsoids and their intersections, and are closed under the operations of
//! set-based estimation:
//!
//! * exact: [`Ccg::linear_map`], [`Ccg::affine_map`], [`Ccg::minkowski_sum`],
//!   [`Ccg::cartesian_product`], [`Ccg::intersect_mapped`] (`Z ∩_R Y`, with the
//!   coupling rows the paper's Def. 2 omits), [`Ccg::intersect_halfspace`],
//!   [`Ccg::project`];
//! * certified queries (Clarabel): [`Ccg::support`] / [`SupportSolver`],
//!   [`Ccg::emptiness`], [`Ccg::contains_point`], [`Ccg::interval_hull`],
//!   [`Ccg::center`], for planar sets [`Ccg::outer_polygon`],
//!   [`Ccg::inner_polygon`], [`Ccg::area_bounds`], and in up to six or so
//!   dimensions [`Ccg::volume_bounds`] (certified inner and outer volumes);
//! * further operations ([`ops`]), exact where the representation allows,
//!   outer bounds otherwise: [`Ccg::convex_hull`],
//!   [`Ccg::pontryagin_difference`] with a zonotope or box,
//!   [`Ccg::contains_set`] (certified yes, no with a witness, or undecided),
//!   [`Ccg::outer_hpolytope`] and [`Ccg::outer_vertex_set`] in low
//!   dimension, [`Ccg::interval_map_outer`] (an interval matrix),
//!   [`Ccg::lift`] and [`Ccg::lift_unbounded`].
//!
//! ## Soundness
//! No number taken from the solver is trusted as is. A support value is the
//! weak-duality bound `dᵀc + bᵀλ + Σ_j σ_{C_j}(G_jᵀd − A_jᵀλ)` evaluated with
//! outward rounding at the solver's multipliers — an upper bound for *any*
//! `λ` — so every outer approximation built from it (boxes, polygons, areas)
//! is an outer bound even when a solve is inexact or fails. Emptiness is
//! claimed only with a checked Farkas certificate, non-emptiness and
//! containment only with a checked point (an exact correction of the
//! solver's point, bounded through a verified right inverse, stays inside the
//! blocks); answers near a boundary are reported as undecided, with their
//! margin. Areas and polygons are certified from these, with every vertex's
//! rounding bounded.
//!
//! ### Rounding error model
//! Every certificate is checked on the stored data, in the original
//! coordinates, under the standard model of binary64 arithmetic with round to
//! nearest: for finite `x`, `y` and `∘ ∈ {+, −, ×, ÷, √}` whose result does
//! not overflow, `fl(x ∘ y) = (x ∘ y)(1 + δ) + η` with `|δ| ≤ u = 2⁻⁵³`,
//! `|η| ≤ η₀ = 2⁻¹⁰⁷⁴` and `δη = 0` (`η = 0` for `+` and `−`). Hence every
//! dot product or residual of `n` terms, in any summation order, satisfies
//!
//! ```math
//! \Big|\mathrm{fl}\Big(\sum_{i=1}^n a_i b_i\Big) - \sum_{i=1}^n a_i b_i\Big|
//! \;\le\; \gamma_n \sum_{i=1}^n |a_i b_i| + n\,\eta_0, \qquad \gamma_n = \frac{n u}{1 - n u},
//! ```
//!
//! relative to the **magnitudes** of the terms (the centre, `G`, `A`, `b`,
//! the multipliers and the query point), not to the result: far from the
//! origin a residual that cancels to zero is only known to within
//! `γ_n·|c|`. The bounds are evaluated with outward rounding; an overflow
//! makes a bound `+∞` or a check fail, never a wrong answer. Where the
//! magnitudes leave no room (a set narrower than the spacing of the floats
//! around it, data near `f64::MAX`), the answer is `Undecided`, an infinite
//! bound, or [`CcgError::Overflow`] for an operation whose result does not
//! fit in `f64`.
//!
//! ## Example
//! ```
//! use ccg_core::{Ccg, Emptiness};
//! // A disc intersected with a box: area between the two.
//! let disc = Ccg::ball_l2(&[0.0, 0.0], 1.0).unwrap();
//! let square = Ccg::interval(&[-0.5, -2.0], &[2.0, 2.0]).unwrap();
//! let cap = disc.intersect(&square).unwrap();
//! let area = cap.area_bounds(1e-3, 512).unwrap();
//! assert!(area.outer < std::f64::consts::PI && area.inner > 0.5);
//! assert!(matches!(cap.emptiness().unwrap(), Emptiness::NonEmpty { .. }));
//! ```
//!
//! References are keyed as in `docs/references.md`: \[RS\] is the cooperative
//! navigation paper (Rego & Silvestre), \[Scott16\] is Scott et al. (2016).
//!
//! Layering: this crate knows nothing of vehicles, fleets or messages.

// `!(x > 0.0)` is deliberate throughout the certificates: a NaN fails the
// test and takes the sound branch, which `x <= 0.0` would not.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod block;
mod ccg;
mod construct;
mod error;
#[cfg(feature = "serde")]
mod json;
pub mod measure;
pub mod ops;
pub mod query;
mod rounding;
mod solve;
#[cfg(feature = "testkit")]
pub mod testkit;

pub use block::Block;
pub use ccg::Ccg;
pub use error::{CcgError, Result};
pub use ops::{HPolytope, MAX_EXACT_GENERATORS, PontryaginMethod, SetContainment};
pub use query::emptiness::{Containment, EMPTINESS_TOL, Emptiness};
pub use query::hull::IntervalHull;
pub use query::polygon::{AreaBounds, PlanarSampler, SupportSample, outer_vertices, polygon_area};
pub use query::support::{Certificate, SupportBound, SupportSolver};
pub use query::volume::{MAX_VOLUME_DIM, VolumeBounds, VolumeOptions};

/// Re-export of the matrix crate used in the public API.
pub use faer;
