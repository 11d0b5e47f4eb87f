//! The measurement sets of `ccg_core::measure`: range–bearing (eqs. 7–10,
//! Figs. 1–3 of the paper) and position (eqs. 19–20).

use ccg_core::measure::{self, RangeBearing, RangeBearingNoise, SectorBounds, SetFamily};
use numpy::PyArray2;
use pyo3::prelude::*;

use crate::ccg::PyCcg;
use crate::convert::{pair, pyf, to_points, vector};
use crate::errors::{PyResultExt, invalid};

/// A set family by name: `"ccg"` or `"cz"` (also `"constrained_zonotope"`).
pub(crate) fn family(name: &str) -> PyResult<SetFamily> {
    match name {
        "ccg" => Ok(SetFamily::Ccg),
        "cz" | "constrained_zonotope" => Ok(SetFamily::ConstrainedZonotope),
        other => Err(invalid(format!(
            "unknown set family {other:?} (expected \"ccg\" or \"cz\")"
        ))),
    }
}

/// A range-and-bearing measurement ``(range, bearing)`` (eq. 7 of the
/// paper): the measured range ``y^r = ‖p‖ + v^r`` in metres (``≥ 0``) and
/// bearing ``y^b = ang(p) + v^b`` in radians (any branch).
#[pyclass(module = "ccg_coopnav", name = "RangeBearing", frozen, eq)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PyRangeBearing {
    pub(crate) inner: RangeBearing,
}

#[pymethods]
impl PyRangeBearing {
    #[new]
    fn new(range: f64, bearing: f64) -> Self {
        PyRangeBearing {
            inner: RangeBearing { range, bearing },
        }
    }
    /// The noise-free measurement ``(‖p‖, atan2(p_y, p_x))`` of a position.
    #[staticmethod]
    fn of_position(p: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(PyRangeBearing {
            inner: RangeBearing::of_position(pair(p, "p")?),
        })
    }
    /// Measured range ``y^r`` in metres.
    #[getter]
    fn range(&self) -> f64 {
        self.inner.range
    }
    /// Measured bearing ``y^b`` in radians.
    #[getter]
    fn bearing(&self) -> f64 {
        self.inner.bearing
    }
    fn __repr__(&self) -> String {
        format!(
            "RangeBearing(range={}, bearing={})",
            pyf(self.inner.range),
            pyf(self.inner.bearing)
        )
    }
    fn __getnewargs__(&self) -> (f64, f64) {
        (self.inner.range, self.inner.bearing)
    }
}

/// Signed noise bounds of a range-and-bearing sensor (eq. 17):
/// ``v^r ∈ [range[0], range[1]]`` (metres), ``v^b ∈ [bearing[0], bearing[1]]``
/// (radians). :meth:`symmetric` gives ``|v^r| ≤ r``, ``|v^b| ≤ b``.
#[pyclass(module = "ccg_coopnav", name = "RangeBearingNoise", frozen, eq)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PyRangeBearingNoise {
    pub(crate) inner: RangeBearingNoise,
}

#[pymethods]
impl PyRangeBearingNoise {
    #[new]
    fn new(range: (f64, f64), bearing: (f64, f64)) -> PyResult<Self> {
        let inner = RangeBearingNoise { range, bearing };
        inner.validate().py()?;
        Ok(PyRangeBearingNoise { inner })
    }
    /// Symmetric bounds ``|v^r| ≤ range``, ``|v^b| ≤ bearing`` (the paper:
    /// ``symmetric(0.01, radians(10))`` for the AUVs, ``radians(30)`` for
    /// the drones).
    #[staticmethod]
    fn symmetric(range: f64, bearing: f64) -> PyResult<Self> {
        let inner = RangeBearingNoise::symmetric(range, bearing);
        inner.validate().py()?;
        Ok(PyRangeBearingNoise { inner })
    }
    /// ``(lower, upper)`` bound of the range noise.
    #[getter]
    fn range(&self) -> (f64, f64) {
        self.inner.range
    }
    /// ``(lower, upper)`` bound of the bearing noise.
    #[getter]
    fn bearing(&self) -> (f64, f64) {
        self.inner.bearing
    }
    fn __repr__(&self) -> String {
        format!(
            "RangeBearingNoise(range=({}, {}), bearing=({}, {}))",
            pyf(self.inner.range.0),
            pyf(self.inner.range.1),
            pyf(self.inner.bearing.0),
            pyf(self.inner.bearing.1)
        )
    }
    fn __getnewargs__(&self) -> ((f64, f64), (f64, f64)) {
        (self.inner.range, self.inner.bearing)
    }
}

/// The set of positions consistent with a range–bearing measurement, as an
/// outer bound (padded outward by ``1e-12·ρ + 1e-15``):
///
/// * ``family="ccg"``: the convex hull of the annular sector, eq. (10) and
///   Fig. 3 of the paper (ℓ∞ and ℓ2 blocks);
/// * ``family="cz"``: the tangent trapezoid of Fig. 2 (a constrained
///   zonotope; several tangent segments for wide bearing intervals).
///
/// Raises :class:`EmptySetError` when no position is consistent (the range
/// lies below its noise bound), :class:`NonFiniteError` or
/// :class:`InvalidArgumentError` for bad data.
#[pyfunction]
#[pyo3(signature = (y, noise, family = "ccg"))]
pub(crate) fn range_bearing_set(
    y: &PyRangeBearing,
    noise: &PyRangeBearingNoise,
    family: &str,
) -> PyResult<PyCcg> {
    let fam = self::family(family)?;
    Ok(measure::range_bearing_set(&y.inner, &noise.inner, fam)
        .py()?
        .into())
}

/// The set ``{y − v : ‖v‖₂ ≤ radius}`` of a GPS fix or a relative position
/// (eqs. 19–20): the ℓ2 ball for ``family="ccg"``, its bounding box for
/// ``family="cz"``; the radius is padded outward by a relative ``1e-12``.
#[pyfunction]
#[pyo3(signature = (y, radius, family = "ccg"))]
pub(crate) fn position_set(y: &Bound<'_, PyAny>, radius: f64, family: &str) -> PyResult<PyCcg> {
    let fam = self::family(family)?;
    Ok(measure::position_set(&vector(y, "y")?, radius, fam)
        .py()?
        .into())
}

/// The polar box of a measurement: ``(rho_min, rho_max, alpha_min,
/// alpha_max)`` with ``rho_min`` clamped at 0 and the bearing reduced to
/// ``[−π, π]`` (Fig. 1).
#[pyfunction]
pub(crate) fn sector_bounds(
    y: &PyRangeBearing,
    noise: &PyRangeBearingNoise,
) -> PyResult<(f64, f64, f64, f64)> {
    let s = SectorBounds::new(&y.inner, &noise.inner).py()?;
    Ok((s.rho_min(), s.rho_max(), s.alpha_min(), s.alpha_max()))
}

/// The annular sector itself (the exact set of consistent positions, not
/// convex), as a polygon with ``arc_points`` points per arc, shape
/// ``(2·arc_points, 2)`` (or ``arc_points + 1`` when ``rho_min = 0``). For
/// drawing; not an outer bound.
#[pyfunction]
#[pyo3(signature = (y, noise, arc_points = 100))]
pub(crate) fn annular_sector_polygon<'py>(
    py: Python<'py>,
    y: &PyRangeBearing,
    noise: &PyRangeBearingNoise,
    arc_points: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let poly = measure::annular_sector_polygon(&y.inner, &noise.inner, arc_points).py()?;
    Ok(to_points(py, &poly))
}

/// Closed-form area of the convex hull of the annular sector
/// ``[rho_min, rho_max] × [α, α + width]`` (the area of the ``"ccg"`` set
/// before padding). A reference value, not a certified bound.
#[pyfunction]
pub(crate) fn sector_hull_area(rho_min: f64, rho_max: f64, width: f64) -> f64 {
    measure::sector_hull_area(rho_min, rho_max, width)
}

/// Closed-form area of the tangent trapezoid of Fig. 2 (``inf`` for
/// ``width ≥ π``). A reference value.
#[pyfunction]
pub(crate) fn trapezoid_area(rho_min: f64, rho_max: f64, width: f64) -> f64 {
    measure::trapezoid_area(rho_min, rho_max, width)
}

/// Closed-form area of the ``"cz"`` set for any width (the trapezoid, or
/// the polygon of several tangent segments). A reference value.
#[pyfunction]
pub(crate) fn tangent_polygon_area(rho_min: f64, rho_max: f64, width: f64) -> f64 {
    measure::tangent_polygon_area(rho_min, rho_max, width)
}
