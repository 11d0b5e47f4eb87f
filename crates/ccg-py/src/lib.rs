//! # ccg-py: the Python module `ccg_coopnav`
//!
//! Python bindings (pyo3, stable ABI for CPython 3.9+, numpy arrays in and
//! out) of the set library and the observer:
//!
//! * `ccg-core`: [`Ccg`](ccg_core::Ccg) with its blocks, the exact
//!   operations, the certified queries (support with its certificate and
//!   maximizer, emptiness and point containment with their doubt, interval
//!   hull, centre, planar polygons, area bounds and n-D volume bounds), and
//!   the measurement sets of `ccg_core::measure`;
//! * `ccg-reduce`: the planar enclosing polygon, `reduce_outer`,
//!   `simplify_exact` and the message codec;
//! * `coopnav`: [`FleetConfig`](coopnav::FleetConfig), the frame
//!   credentials of `coopnav::auth`, the sans-IO [`Node`](coopnav::Node) and
//!   its measurements; frames are `bytes`.
//!
//! Rust errors become the exceptions of `ccg_coopnav/_errors.py` (one
//! hierarchy under `CcgCoopnavError`) with the Rust message. Every call that
//! runs the conic solver releases the GIL.
//!
//! The crate is its own workspace, built with maturin (`pyproject.toml`) and
//! tested through the installed wheel with pytest (`ci.sh`): an extension
//! module does not link under a plain `cargo test`.

mod auth;
mod block;
mod ccg;
mod config;
mod convert;
mod errors;
mod measure;
mod message;
mod node;
mod queries;
mod reduce;

use pyo3::prelude::*;

/// The compiled part of the `ccg_coopnav` package (re-exported by its
/// `__init__.py`).
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<block::PyBlock>()?;
    m.add_class::<ccg::PyCcg>()?;
    m.add_class::<queries::PySupportBound>()?;
    m.add_class::<queries::PyEmptiness>()?;
    m.add_class::<queries::PyContainment>()?;
    m.add_class::<queries::PyIntervalHull>()?;
    m.add_class::<queries::PyAreaBounds>()?;
    m.add_class::<queries::PyVolumeBounds>()?;
    m.add_class::<measure::PyRangeBearing>()?;
    m.add_class::<measure::PyRangeBearingNoise>()?;
    m.add_function(wrap_pyfunction!(measure::range_bearing_set, m)?)?;
    m.add_function(wrap_pyfunction!(measure::position_set, m)?)?;
    m.add_function(wrap_pyfunction!(measure::sector_bounds, m)?)?;
    m.add_function(wrap_pyfunction!(measure::annular_sector_polygon, m)?)?;
    m.add_function(wrap_pyfunction!(measure::sector_hull_area, m)?)?;
    m.add_function(wrap_pyfunction!(measure::trapezoid_area, m)?)?;
    m.add_function(wrap_pyfunction!(measure::tangent_polygon_area, m)?)?;
    m.add_class::<reduce::PyPolygon>()?;
    m.add_function(wrap_pyfunction!(reduce::enclosing_polygon, m)?)?;
    m.add_function(wrap_pyfunction!(reduce::reduce_planar, m)?)?;
    m.add_function(wrap_pyfunction!(reduce::reduce_outer, m)?)?;
    m.add_function(wrap_pyfunction!(reduce::simplify_exact, m)?)?;
    m.add_function(wrap_pyfunction!(message::encode_message, m)?)?;
    m.add_function(wrap_pyfunction!(message::decode_message, m)?)?;
    m.add_function(wrap_pyfunction!(message::numbers_per_message, m)?)?;
    m.add_function(wrap_pyfunction!(message::message_bytes, m)?)?;
    m.add_function(wrap_pyfunction!(message::message_bits, m)?)?;
    m.add_class::<auth::PyFleetKey>()?;
    m.add_class::<auth::PyMissionId>()?;
    m.add_class::<auth::PyCredentials>()?;
    m.add_class::<config::PyFleetConfig>()?;
    m.add_class::<node::PyMeasurement>()?;
    m.add_class::<node::PyNode>()?;
    Ok(())
}
