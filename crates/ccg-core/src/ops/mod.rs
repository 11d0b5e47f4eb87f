//! Set operations beyond the exact algebra of [`Ccg`](crate::Ccg): each one exact where
//! the representation allows it, an outer bound otherwise, and compared with
//! its definition in CORA (the MATLAB toolbox, `conZonotope` class) and
//! ZonoOpt (C++/Python) in its documentation.
//!
//! | operation | here | exact? |
//! |---|---|---|
//! | convex hull of two sets | [`Ccg::convex_hull`](crate::Ccg::convex_hull) | yes (closed hull with cone blocks) |
//! | Pontryagin difference with a zonotope or box | [`Ccg::pontryagin_difference`](crate::Ccg::pontryagin_difference) | [`PontryaginMethod::Exact`], or an outer template polytope |
//! | set-in-set containment | [`Ccg::contains_set`](crate::Ccg::contains_set) | certified yes / no with a witness / undecided |
//! | H- and V-representation (low dimension) | [`Ccg::outer_hpolytope`](crate::Ccg::outer_hpolytope), [`Ccg::outer_vertex_set`](crate::Ccg::outer_vertex_set) | outer; exact for polytopes once converged |
//! | image under an interval matrix | [`Ccg::interval_map_outer`](crate::Ccg::interval_map_outer) | outer |
//! | lift (new coordinates 0 or free) and projection | [`Ccg::lift`](crate::Ccg::lift), [`Ccg::lift_unbounded`](crate::Ccg::lift_unbounded), [`Ccg::project`](crate::Ccg::project) | yes |

mod containment;
mod convex_hull;
mod hrep;
mod interval_map;
mod lift;
mod pontryagin;

pub use containment::SetContainment;
pub use hrep::HPolytope;
pub use pontryagin::{MAX_EXACT_GENERATORS, PontryaginMethod};
