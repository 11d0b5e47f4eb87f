//! The answers of the certified queries of a `Ccg` (the queries themselves
//! are methods of `Ccg`, in `ccg.rs`): support bounds, emptiness and
//! containment with their doubt, interval hulls and area bounds.

use ccg_core::{
    AreaBounds, Certificate, Containment, Emptiness, IntervalHull, SupportBound, VolumeBounds,
};
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::convert::{pyf, pyfs, to_vector, vector};

/// A certified support value ``h_Z(d) = max_{x ∈ Z} dᵀx``.
///
/// * ``upper``: a guaranteed upper bound of ``h_Z(d)`` (the weak-duality
///   bound at the solver's multipliers, evaluated with outward rounding);
/// * ``estimate``: the solver's primal value ``dᵀx*`` (``nan`` when no primal
///   point exists); ``upper − estimate`` is the certified gap;
/// * ``point``: the maximizer ``x*`` found by the solver (feasible to the
///   solver's tolerance), or ``None``;
/// * ``certificate``: how ``upper`` was obtained: ``"closed_form"`` (no
///   constraints), ``"dual"`` (a successful solve), ``"fallback"`` (the solve
///   failed or was inexact; still an upper bound, possibly loose) or
///   ``"unbounded"`` (``upper = inf``).
#[pyclass(module = "ccg_coopnav", name = "SupportBound", frozen)]
#[derive(Debug, Clone)]
pub(crate) struct PySupportBound {
    /// Guaranteed upper bound of the support value.
    #[pyo3(get)]
    upper: f64,
    /// The solver's primal estimate (``nan`` if none).
    #[pyo3(get)]
    estimate: f64,
    point: Option<Vec<f64>>,
    /// ``"closed_form"``, ``"dual"``, ``"fallback"`` or ``"unbounded"``.
    #[pyo3(get)]
    certificate: &'static str,
}

fn certificate_name(c: Certificate) -> &'static str {
    match c {
        Certificate::ClosedForm => "closed_form",
        Certificate::Dual => "dual",
        Certificate::Fallback => "fallback",
        Certificate::Unbounded => "unbounded",
        _ => "other",
    }
}

impl From<SupportBound> for PySupportBound {
    fn from(s: SupportBound) -> Self {
        PySupportBound {
            upper: s.upper,
            estimate: s.estimate,
            point: s.point,
            certificate: certificate_name(s.certificate),
        }
    }
}

#[pymethods]
impl PySupportBound {
    /// The maximizer ``x*`` (a copy), or ``None``.
    #[getter]
    fn point<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.point.as_deref().map(|p| to_vector(py, p))
    }
    fn __repr__(&self) -> String {
        format!(
            "SupportBound(upper={}, estimate={}, certificate='{}')",
            pyf(self.upper),
            pyf(self.estimate),
            self.certificate
        )
    }
}

/// The answer of :meth:`Ccg.emptiness`, with its doubt.
///
/// ``status`` is ``"empty"`` (proved by a checked infeasibility certificate),
/// ``"non_empty"`` (a point was found with scale ``t* ≤ 1 − 1e-6``;
/// ``margin = 1 − t*``) or ``"undecided"`` (within tolerance of the
/// boundary; ``margin = t* − 1`` as estimated, ``nan`` if unknown).
#[pyclass(module = "ccg_coopnav", name = "Emptiness", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PyEmptiness {
    /// ``"empty"``, ``"non_empty"`` or ``"undecided"``.
    #[pyo3(get)]
    status: &'static str,
    /// ``1 − t*`` for ``"non_empty"``, ``t* − 1`` for ``"undecided"``, ``nan`` for ``"empty"``.
    #[pyo3(get)]
    margin: f64,
}

#[pymethods]
impl PyEmptiness {
    /// Whether the set was proved empty.
    #[getter]
    fn is_empty(&self) -> bool {
        self.status == "empty"
    }
    /// Whether the set was shown non-empty (with margin).
    #[getter]
    fn is_non_empty(&self) -> bool {
        self.status == "non_empty"
    }
    fn __repr__(&self) -> String {
        format!("Emptiness('{}', margin={})", self.status, pyf(self.margin))
    }
}

impl From<Emptiness> for PyEmptiness {
    fn from(e: Emptiness) -> Self {
        let (status, margin) = match e {
            Emptiness::Empty => ("empty", f64::NAN),
            Emptiness::NonEmpty { margin } => ("non_empty", margin),
            Emptiness::Undecided { margin } => ("undecided", margin),
            _ => ("undecided", f64::NAN),
        };
        PyEmptiness { status, margin }
    }
}

/// The answer of :meth:`Ccg.contains_point`, with its doubt.
///
/// ``status`` is ``"inside"`` (scale margin ``1 − t* ≥ 1e-6``), ``"outside"``
/// (proved by a checked certificate; ``margin = nan``) or ``"undecided"``
/// (within tolerance of the boundary; ``margin = t* − 1``).
#[pyclass(module = "ccg_coopnav", name = "Containment", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PyContainment {
    /// ``"inside"``, ``"outside"`` or ``"undecided"``.
    #[pyo3(get)]
    status: &'static str,
    /// ``1 − t*`` inside, ``t* − 1`` undecided, ``nan`` outside.
    #[pyo3(get)]
    margin: f64,
}

#[pymethods]
impl PyContainment {
    /// Whether the point was shown inside (with margin).
    #[getter]
    fn is_inside(&self) -> bool {
        self.status == "inside"
    }
    /// Whether the point was proved outside.
    #[getter]
    fn is_outside(&self) -> bool {
        self.status == "outside"
    }
    fn __repr__(&self) -> String {
        format!(
            "Containment('{}', margin={})",
            self.status,
            pyf(self.margin)
        )
    }
}

impl From<Containment> for PyContainment {
    fn from(c: Containment) -> Self {
        let (status, margin) = match c {
            Containment::Inside { margin } => ("inside", margin),
            Containment::Outside => ("outside", f64::NAN),
            Containment::Undecided { margin } => ("undecided", margin),
            _ => ("undecided", f64::NAN),
        };
        PyContainment { status, margin }
    }
}

/// An axis-aligned box ``[lo, hi]``: the certified interval hull of a set
/// (an outer bound: every face comes from a certified support value).
#[pyclass(module = "ccg_coopnav", name = "IntervalHull", frozen)]
#[derive(Debug, Clone)]
pub(crate) struct PyIntervalHull {
    pub(crate) inner: IntervalHull,
}

#[pymethods]
impl PyIntervalHull {
    /// Lower corner (a copy).
    #[getter]
    fn lo<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_vector(py, &self.inner.lo)
    }
    /// Upper corner (a copy).
    #[getter]
    fn hi<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_vector(py, &self.inner.hi)
    }
    /// Whether ``p`` lies in the closed box (exact comparisons). ``False``
    /// proves ``p`` outside the set; ``True`` proves nothing about the set.
    fn contains(&self, p: &Bound<'_, PyAny>) -> PyResult<bool> {
        Ok(self.inner.contains(&vector(p, "p")?))
    }
    fn __repr__(&self) -> String {
        format!(
            "IntervalHull(lo={}, hi={})",
            pyfs(&self.inner.lo),
            pyfs(&self.inner.hi)
        )
    }
}

/// Certified area bounds ``inner ≤ area ≤ outer`` of a planar set.
///
/// ``outer`` is a guaranteed upper bound (certified support lines);
/// ``inner`` is a lower bound up to the solver's feasibility tolerance
/// (the polygon of the support points); ``directions`` is the number of
/// support queries made.
#[pyclass(module = "ccg_coopnav", name = "AreaBounds", frozen)]
#[derive(Debug, Clone)]
pub(crate) struct PyAreaBounds {
    /// Lower bound (up to solver tolerance).
    #[pyo3(get)]
    inner: f64,
    /// Guaranteed upper bound.
    #[pyo3(get)]
    outer: f64,
    /// Support directions used.
    #[pyo3(get)]
    directions: usize,
}

impl From<AreaBounds> for PyAreaBounds {
    fn from(a: AreaBounds) -> Self {
        PyAreaBounds {
            inner: a.inner,
            outer: a.outer,
            directions: a.directions,
        }
    }
}

#[pymethods]
impl PyAreaBounds {
    /// ``(outer − inner) / outer`` (0 for a degenerate set).
    #[getter]
    fn relative_gap(&self) -> f64 {
        AreaBounds {
            inner: self.inner,
            outer: self.outer,
            directions: self.directions,
        }
        .relative_gap()
    }
    fn __repr__(&self) -> String {
        format!(
            "AreaBounds(inner={}, outer={}, directions={})",
            pyf(self.inner),
            pyf(self.outer),
            self.directions
        )
    }
}

/// Certified volume bounds ``inner ≤ vol ≤ outer`` of a set in ``ℝⁿ``
/// (``1 ≤ n ≤ 8``, meant for ``n ≤ 6``).
///
/// ``inner`` is the volume of cones whose vertices were all certified inside
/// the set; ``outer`` the same cones scaled out to certified support planes
/// (or the certified interval hull's volume). Neither depends on a solver
/// tolerance. ``directions`` support queries were made, ``inner_points``
/// points certified inside; ``converged`` says every facet of the inner
/// hull was confirmed as a face of the set (a polytope, found whole).
#[pyclass(module = "ccg_coopnav", name = "VolumeBounds", frozen)]
#[derive(Debug, Clone)]
pub(crate) struct PyVolumeBounds {
    inner: VolumeBounds,
}

impl From<VolumeBounds> for PyVolumeBounds {
    fn from(inner: VolumeBounds) -> Self {
        PyVolumeBounds { inner }
    }
}

#[pymethods]
impl PyVolumeBounds {
    /// Certified lower bound.
    #[getter(inner)]
    fn inner_bound(&self) -> f64 {
        self.inner.inner
    }
    /// Certified upper bound.
    #[getter]
    fn outer(&self) -> f64 {
        self.inner.outer
    }
    /// Support directions used.
    #[getter]
    fn directions(&self) -> usize {
        self.inner.directions
    }
    /// Points certified inside.
    #[getter]
    fn inner_points(&self) -> usize {
        self.inner.inner_points
    }
    /// Whether every facet of the inner hull was confirmed as a face of the set.
    #[getter]
    fn converged(&self) -> bool {
        self.inner.converged
    }
    /// ``(outer − inner) / outer`` (0 for a set of zero volume).
    #[getter]
    fn relative_gap(&self) -> f64 {
        self.inner.relative_gap()
    }
    fn __repr__(&self) -> String {
        format!(
            "VolumeBounds(inner={}, outer={}, directions={}, converged={})",
            pyf(self.inner.inner),
            pyf(self.inner.outer),
            self.inner.directions,
            if self.inner.converged {
                "True"
            } else {
                "False"
            }
        )
    }
}
