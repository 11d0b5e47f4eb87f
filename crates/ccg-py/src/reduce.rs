//! Sound order reduction (`ccg_reduce`): the planar enclosing polygon, the
//! n-D `reduce_outer`, `simplify_exact`, and the `Polygon` they share with
//! the message codec.

use ccg_reduce::nd::{
    EliminationOrder, NdMethod, NdReduceOptions, NdReduceReport, reduce_outer_report,
};
use ccg_reduce::planar::{
    Polygon, PolygonOptions, Selection, enclosing_polygon_report, reduce_planar_with,
};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::ccg::PyCcg;
use crate::convert::{pair, pyfs, rows, to_points, to_vector, vector};
use crate::errors::{PyResultExt, invalid};

/// A convex polygon ``{x : n_kᵀ(x − c) ≤ o_k}`` with unit normals ``n_k``
/// (sorted counter-clockwise), offsets ``o_k`` and centre ``c``: the
/// enclosing polygon of a planar set, and the content of a broadcast message.
///
/// ``Polygon(center, normals, offsets)`` checks the data: at least 3 sides,
/// finite values, non-zero normals (rescaled to unit length), bounded and
/// non-empty (else :class:`InvalidArgumentError`, :class:`UnboundedError` or
/// :class:`EmptySetError`).
#[pyclass(module = "ccg_coopnav", name = "Polygon", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PyPolygon {
    pub(crate) inner: Polygon,
}

#[pymethods]
impl PyPolygon {
    #[new]
    fn new(
        center: &Bound<'_, PyAny>,
        normals: &Bound<'_, PyAny>,
        offsets: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let c = pair(center, "center")?;
        let normals: Vec<[f64; 2]> = rows(normals, 2, "normals")?
            .into_iter()
            .map(|r| [r[0], r[1]])
            .collect();
        let offsets = vector(offsets, "offsets")?;
        Ok(PyPolygon {
            inner: Polygon::new(c, normals, offsets).py()?,
        })
    }
    /// The centre ``c`` (the synchronized point estimate of the paper's Alg. 1).
    #[getter]
    fn center<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_vector(py, &self.inner.center())
    }
    /// The unit normals, shape ``(m, 2)``, counter-clockwise.
    #[getter]
    fn normals<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_points(py, self.inner.normals())
    }
    /// The offsets relative to the centre, length ``m``.
    #[getter]
    fn offsets<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_vector(py, self.inner.offsets())
    }
    /// Number of sides ``m``.
    #[getter]
    fn sides(&self) -> usize {
        self.inner.sides()
    }
    /// The vertices, counter-clockwise, shape ``(m, 2)`` (floating point;
    /// not certified).
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_points(py, &self.inner.vertices())
    }
    /// The area (shoelace formula; a measure, not a bound).
    fn area(&self) -> f64 {
        self.inner.area()
    }
    /// The area centroid.
    fn centroid<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_vector(py, &self.inner.centroid())
    }
    /// Whether ``p`` satisfies every half-plane (floating point: points
    /// within rounding of the boundary may go either way).
    fn contains(&self, p: &Bound<'_, PyAny>) -> PyResult<bool> {
        Ok(self.inner.contains(pair(p, "p")?))
    }
    /// Certified upper bound of the support function ``max_{x∈P} dᵀx``.
    fn support(&self, d: &Bound<'_, PyAny>) -> PyResult<f64> {
        Ok(self.inner.support(pair(d, "d")?))
    }
    /// The polygon as a constrained zonotope (Scott et al. 2016, Thm. 1),
    /// containing it.
    fn to_ccg(&self) -> PyResult<PyCcg> {
        Ok(self.inner.to_ccg().py()?.into())
    }
    fn __repr__(&self) -> String {
        let c = self.inner.center();
        format!("Polygon(sides={}, center={})", self.inner.sides(), pyfs(&c))
    }
}

fn polygon_options(
    initial_directions: usize,
    max_directions: usize,
    refine_tolerance: f64,
    polish_rounds: usize,
    selection: &str,
) -> PyResult<PolygonOptions> {
    let mut o = PolygonOptions::default();
    o.initial_directions = initial_directions;
    o.max_directions = max_directions;
    o.refine_tolerance = refine_tolerance;
    o.polish_rounds = polish_rounds;
    o.selection = match selection {
        "optimal" => Selection::Optimal,
        "greedy" => Selection::Greedy,
        "uniform" => Selection::Uniform,
        other => {
            return Err(invalid(format!(
                "unknown selection {other:?} (expected \"optimal\", \"greedy\" or \"uniform\")"
            )));
        }
    };
    Ok(o)
}

/// The outer enclosing polygon of a planar set with exactly ``sides ≥ 3``
/// sides (the polygon of the paper's ``ord_red``), every side on a certified
/// support line, so it contains the set whatever the solver's accuracy.
///
/// Returns ``(polygon, report)`` when ``report=True``, with ``report`` a
/// dict of ``directions`` (support queries), ``outer_area`` (an upper bound
/// of the set's area) and ``inner_area`` (a lower bound up to solver
/// tolerance). ``selection`` is ``"optimal"`` (minimum area, the default),
/// ``"greedy"`` or ``"uniform"``.
#[pyfunction]
#[pyo3(signature = (set, sides, *, initial_directions = 12, max_directions = 32,
                    refine_tolerance = 0.01, polish_rounds = 0, selection = "optimal",
                    report = false))]
pub(crate) fn enclosing_polygon<'py>(
    py: Python<'py>,
    set: &PyCcg,
    sides: usize,
    initial_directions: usize,
    max_directions: usize,
    refine_tolerance: f64,
    polish_rounds: usize,
    selection: &str,
    report: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let opts = polygon_options(
        initial_directions,
        max_directions,
        refine_tolerance,
        polish_rounds,
        selection,
    )?;
    let s = &set.inner;
    let (poly, rep) = py
        .detach(|| enclosing_polygon_report(s, sides, &opts))
        .py()?;
    let poly = Bound::new(py, PyPolygon { inner: poly })?.into_any();
    if !report {
        return Ok(poly);
    }
    let d = PyDict::new(py);
    d.set_item("directions", rep.directions)?;
    d.set_item("outer_area", rep.outer_area)?;
    d.set_item("inner_area", rep.inner_area)?;
    Ok((poly, d).into_pyobject(py)?.into_any())
}

/// The paper's planar ``ord_red``: the enclosing polygon with
/// ``2·n_max − 2`` sides as a constrained zonotope of order ``n_max``
/// (``n_max ≥ 3``). An outer bound of ``set``.
#[pyfunction]
#[pyo3(signature = (set, n_max, *, initial_directions = 12, max_directions = 32,
                    refine_tolerance = 0.01, polish_rounds = 0, selection = "optimal"))]
pub(crate) fn reduce_planar(
    py: Python<'_>,
    set: &PyCcg,
    n_max: usize,
    initial_directions: usize,
    max_directions: usize,
    refine_tolerance: f64,
    polish_rounds: usize,
    selection: &str,
) -> PyResult<PyCcg> {
    let opts = polygon_options(
        initial_directions,
        max_directions,
        refine_tolerance,
        polish_rounds,
        selection,
    )?;
    let s = &set.inner;
    Ok(py
        .detach(|| reduce_planar_with(s, n_max, &opts))
        .py()?
        .into())
}

fn report_dict<'py>(py: Python<'py>, r: &NdReduceReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("exact_eliminations", r.exact_eliminations)?;
    d.set_item("heuristic_eliminations", r.heuristic_eliminations)?;
    d.set_item("boxed_blocks", r.boxed_blocks)?;
    d.set_item("absorbed_generators", r.absorbed_generators)?;
    d.set_item("template_facets", r.template_facets)?;
    d.set_item("support_queries", r.support_queries)?;
    d.set_item("fallback_box", r.fallback_box)?;
    d.set_item("template_only", r.template_only)?;
    d.set_item("planar_facets", r.planar_facets)?;
    d.set_item("degraded_fallback", r.degraded_fallback)?;
    Ok(d)
}

/// An outer bound of ``set`` with order ``≤ target_order`` (the n-D
/// ``ord_red``); sets already within the target come back unchanged.
///
/// ``method``: ``"combined"`` (default: Scott–Girard intersected with
/// certified template half-spaces), ``"scott_girard"``,
/// ``"scott_combastel"`` (no conic solve) or ``"template_polytope"``.
/// ``template_directions`` (shape ``(k, n)``) are extra directions for the
/// template methods, each used with both signs. ``elimination_order`` is
/// ``"oldest_first"`` (default) or ``"scott_proxy"``. With ``report=True``
/// returns ``(set, report)``, ``report`` a dict of what was done.
#[pyfunction]
#[pyo3(signature = (set, target_order, *, method = "combined", template_directions = None,
                    constraint_fraction = 0.8, elimination_order = "oldest_first",
                    normalize_lifted_rows = true, combined_template_fraction = 0.25,
                    threads = 1, report = false))]
pub(crate) fn reduce_outer<'py>(
    py: Python<'py>,
    set: &PyCcg,
    target_order: usize,
    method: &str,
    template_directions: Option<&Bound<'py, PyAny>>,
    constraint_fraction: f64,
    elimination_order: &str,
    normalize_lifted_rows: bool,
    combined_template_fraction: f64,
    threads: usize,
    report: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let n = set.inner.dim();
    let method = match method {
        "combined" => NdMethod::Combined,
        "scott_girard" => NdMethod::ScottGirard,
        "scott_combastel" => NdMethod::ScottCombastel,
        "template_polytope" => NdMethod::TemplatePolytope,
        other => {
            return Err(invalid(format!(
                "unknown method {other:?} (expected \"combined\", \"scott_girard\", \
                 \"scott_combastel\" or \"template_polytope\")"
            )));
        }
    };
    let elimination_order = match elimination_order {
        "oldest_first" => EliminationOrder::OldestFirst,
        "scott_proxy" => EliminationOrder::ScottProxy,
        other => {
            return Err(invalid(format!(
                "unknown elimination order {other:?} (expected \"oldest_first\" or \"scott_proxy\")"
            )));
        }
    };
    let template_directions = match template_directions {
        Some(d) => rows(d, n, "template_directions")?,
        None => Vec::new(),
    };
    if threads == 0 {
        return Err(invalid("reduce_outer: threads must be at least 1"));
    }
    let opts = NdReduceOptions {
        template_directions,
        method,
        constraint_fraction,
        elimination_order,
        normalize_lifted_rows,
        combined_template_fraction,
        threads,
    };
    let s = &set.inner;
    let (out, rep) = py
        .detach(|| reduce_outer_report(s, target_order, &opts))
        .py()?;
    let out = Bound::new(py, PyCcg::from(out))?.into_any();
    if report {
        Ok((out, report_dict(py, &rep)?).into_pyobject(py)?.into_any())
    } else {
        Ok(out)
    }
}

/// Exact simplifications only (never enlarges the set beyond the rounding
/// pads): drops zero and redundant generators, free variables and
/// constraints proved redundant or inactive by interval propagation.
/// Raises :class:`EmptySetError` if interval propagation proves the set
/// empty.
#[pyfunction]
pub(crate) fn simplify_exact(py: Python<'_>, set: &PyCcg) -> PyResult<PyCcg> {
    let s = &set.inner;
    Ok(py.detach(|| ccg_reduce::nd::simplify_exact(s)).py()?.into())
}
