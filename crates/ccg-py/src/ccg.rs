//! `Ccg`: constructors, data, the exact operations, the certified queries
//! and serialization. The queries' answers are the classes of `queries.rs`.

use ccg_core::faer::Mat;
use ccg_core::{Block, Ccg, IntervalHull, SupportBound, SupportSolver, VolumeOptions};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::block::{PyBlock, extract_block};
use crate::convert::{into_vector, matrix, rows, to_matrix, to_points, to_vector, vector};
use crate::errors::{PyResultExt, invalid};
use crate::queries::{
    PyAreaBounds, PyContainment, PyEmptiness, PyIntervalHull, PySupportBound, PyVolumeBounds,
};

/// A constrained convex generator (CCG):
///
///     Z = { G ξ + c : A ξ = b, ξ ∈ C_1 × … × C_p } ⊂ ℝⁿ
///
/// with ``G`` of shape ``(n, n_g)``, ``c`` of length ``n``, ``A`` of shape
/// ``(n_c, n_g)``, ``b`` of length ``n_c`` and blocks ``C_j`` (:class:`Block`)
/// whose sizes sum to ``n_g`` (Def. 1 of Rego & Silvestre, "Cooperative
/// navigation using constrained convex generators").
///
/// ``Ccg(G, c, A=None, b=None, blocks=None)`` builds one from its parts:
/// ``A``/``b`` default to no constraints and ``blocks`` to one ``"linf"``
/// block (a constrained zonotope). Blocks are :class:`Block` objects or
/// ``(kind, size)`` tuples; adjacent ``linf`` (and ``non_negative``) blocks
/// are merged. Sizes that disagree raise :class:`DimensionError`, NaN or
/// infinite entries :class:`NonFiniteError`.
///
/// A ``Ccg`` is immutable: every operation returns a new set. Operators:
/// ``Z + W`` (Minkowski sum), ``Z & W`` (intersection), ``R @ Z`` (linear
/// map), ``Z + t`` / ``t + Z`` for a vector ``t`` (translation). Two sets are
/// ``==`` when their data are identical (not when they are the same set).
/// Sets pickle, and convert to and from the JSON layout of the Rust crate
/// (:meth:`to_json`, :meth:`from_json`, :meth:`to_dict`, :meth:`from_dict`).
#[pyclass(module = "ccg_coopnav", name = "Ccg", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PyCcg {
    pub(crate) inner: Ccg,
}

impl From<Ccg> for PyCcg {
    fn from(inner: Ccg) -> Self {
        PyCcg { inner }
    }
}

fn blocks_arg(obj: Option<&Bound<'_, PyAny>>, n_g: usize) -> PyResult<Vec<Block>> {
    match obj {
        None => Ok(vec![Block::Linf(n_g)]),
        Some(list) => list.try_iter()?.map(|b| extract_block(&b?)).collect(),
    }
}

/// `A` and `b`, or no constraints when both are `None`.
fn constraints(
    a: Option<&Bound<'_, PyAny>>,
    b: Option<&Bound<'_, PyAny>>,
    n_g: usize,
) -> PyResult<(Mat<f64>, Vec<f64>)> {
    match (a, b) {
        (None, None) => Ok((Mat::zeros(0, n_g), Vec::new())),
        (Some(a), Some(b)) => Ok((matrix(a, "A")?, vector(b, "b")?)),
        _ => Err(invalid("Ccg: give both A and b, or neither")),
    }
}

#[pymethods]
impl PyCcg {
    #[new]
    #[pyo3(signature = (G, c, A = None, b = None, blocks = None))]
    #[allow(non_snake_case)]
    fn new(
        G: &Bound<'_, PyAny>,
        c: &Bound<'_, PyAny>,
        A: Option<&Bound<'_, PyAny>>,
        b: Option<&Bound<'_, PyAny>>,
        blocks: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let g = matrix(G, "G")?;
        let c = vector(c, "c")?;
        let (a, b) = constraints(A, b, g.ncols())?;
        let blocks = blocks_arg(blocks, g.ncols())?;
        Ok(Ccg::new(g.as_ref(), &c, a.as_ref(), &b, &blocks)
            .py()?
            .into())
    }

    /// The single point ``{c}`` (no generators).
    #[staticmethod]
    fn point(c: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Ccg::point(&vector(c, "c")?).py()?.into())
    }

    /// The box ``[lo, hi]`` (one ``linf`` generator per coordinate of
    /// positive width). Raises :class:`InvalidArgumentError` if ``lo > hi``.
    #[staticmethod]
    fn interval(lo: &Bound<'_, PyAny>, hi: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Ccg::interval(&vector(lo, "lo")?, &vector(hi, "hi")?)
            .py()?
            .into())
    }

    /// The zonotope ``{G ξ + c : ‖ξ‖_∞ ≤ 1}``.
    #[staticmethod]
    #[allow(non_snake_case)]
    fn zonotope(G: &Bound<'_, PyAny>, c: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Ccg::zonotope(matrix(G, "G")?.as_ref(), &vector(c, "c")?)
            .py()?
            .into())
    }

    /// The constrained zonotope ``{G ξ + c : A ξ = b, ‖ξ‖_∞ ≤ 1}`` (Scott et al. 2016).
    #[staticmethod]
    #[allow(non_snake_case)]
    fn constrained_zonotope(
        G: &Bound<'_, PyAny>,
        c: &Bound<'_, PyAny>,
        A: &Bound<'_, PyAny>,
        b: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let (g, a) = (matrix(G, "G")?, matrix(A, "A")?);
        Ok(
            Ccg::constrained_zonotope(g.as_ref(), &vector(c, "c")?, a.as_ref(), &vector(b, "b")?)
                .py()?
                .into(),
        )
    }

    /// The ellipsoid ``{G ξ + c : ‖ξ‖₂ ≤ 1}``.
    #[staticmethod]
    #[allow(non_snake_case)]
    fn ellipsoid(G: &Bound<'_, PyAny>, c: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Ccg::ellipsoid(matrix(G, "G")?.as_ref(), &vector(c, "c")?)
            .py()?
            .into())
    }

    /// The Euclidean ball of radius ``r ≥ 0`` around ``c`` (a point if ``r = 0``).
    #[staticmethod]
    fn ball_l2(c: &Bound<'_, PyAny>, r: f64) -> PyResult<Self> {
        Ok(Ccg::ball_l2(&vector(c, "c")?, r).py()?.into())
    }

    /// The ℓ1 ball (cross-polytope) of radius ``r ≥ 0`` around ``c``.
    #[staticmethod]
    fn ball_l1(c: &Bound<'_, PyAny>, r: f64) -> PyResult<Self> {
        Ok(Ccg::ball_l1(&vector(c, "c")?, r).py()?.into())
    }

    /// The ℓ∞ ball (box) of radius ``r ≥ 0`` around ``c``.
    #[staticmethod]
    fn ball_linf(c: &Bound<'_, PyAny>, r: f64) -> PyResult<Self> {
        Ok(Ccg::ball_linf(&vector(c, "c")?, r).py()?.into())
    }

    /// The H-polytope ``{x : H x ≤ k}`` as a constrained zonotope
    /// (Scott et al. 2016, Thm. 1), intersected with the box ``(lo, hi)`` if
    /// one is given; without a box the polytope's interval hull is computed
    /// (by linear programs, padded outward) and the polytope must be bounded.
    #[staticmethod]
    #[pyo3(signature = (H, k, bounding_box = None))]
    #[allow(non_snake_case)]
    fn from_halfspaces(
        py: Python<'_>,
        H: &Bound<'_, PyAny>,
        k: &Bound<'_, PyAny>,
        bounding_box: Option<(Bound<'_, PyAny>, Bound<'_, PyAny>)>,
    ) -> PyResult<Self> {
        let h = matrix(H, "H")?;
        let k = vector(k, "k")?;
        let bbox = match bounding_box {
            Some((lo, hi)) => Some(IntervalHull {
                lo: vector(&lo, "bounding_box lo")?,
                hi: vector(&hi, "bounding_box hi")?,
            }),
            None => None,
        };
        let set = py.detach(|| Ccg::from_halfspaces(h.as_ref(), &k, bbox.as_ref()));
        Ok(set.py()?.into())
    }

    // ------------------------------------------------------------------
    // Data
    // ------------------------------------------------------------------

    /// Dimension ``n`` of the ambient space.
    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    /// Number of generators ``n_g`` (columns of ``G``).
    #[getter]
    fn n_generators(&self) -> usize {
        self.inner.n_generators()
    }
    /// Number of equality constraints ``n_c`` (rows of ``A``).
    #[getter]
    fn n_constraints(&self) -> usize {
        self.inner.n_constraints()
    }
    /// Order ``⌈n_g / n⌉`` (0 for a 0-dimensional set).
    #[getter]
    fn order(&self) -> usize {
        self.inner.order()
    }
    /// Generator matrix ``G``, shape ``(n, n_g)`` (a copy).
    #[getter(G)]
    fn g<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_matrix(py, self.inner.g())
    }
    /// Centre ``c``, length ``n`` (a copy).
    #[getter]
    fn c<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_vector(py, self.inner.c())
    }
    /// Constraint matrix ``A``, shape ``(n_c, n_g)`` (a copy).
    #[getter(A)]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        to_matrix(py, self.inner.a())
    }
    /// Constraint offsets ``b``, length ``n_c`` (a copy).
    #[getter]
    fn b<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_vector(py, self.inner.b())
    }
    /// The generator blocks, in column order.
    #[getter]
    fn blocks(&self) -> Vec<PyBlock> {
        self.inner
            .blocks()
            .iter()
            .map(|&inner| PyBlock { inner })
            .collect()
    }
    /// Each block with its column range ``(block, start, stop)``.
    fn block_ranges(&self) -> Vec<(PyBlock, usize, usize)> {
        self.inner
            .block_ranges()
            .map(|(inner, r)| (PyBlock { inner }, r.start, r.end))
            .collect()
    }
    /// Whether every block is a unit ball (so the set is bounded).
    #[getter]
    fn has_bounded_generators(&self) -> bool {
        self.inner.has_bounded_generators()
    }
    /// Whether the set is a constrained zonotope (only ``linf`` blocks).
    #[getter]
    fn is_constrained_zonotope(&self) -> bool {
        self.inner.is_constrained_zonotope()
    }

    // ------------------------------------------------------------------
    // Exact operations
    // ------------------------------------------------------------------

    /// Linear map ``R Z = (R G, R c, A, b, C)``. Exact. ``R`` has ``n`` columns.
    #[allow(non_snake_case)]
    fn linear_map(&self, R: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(self.inner.linear_map(matrix(R, "R")?.as_ref()).py()?.into())
    }

    /// Affine map ``R Z + t``. Exact.
    #[allow(non_snake_case)]
    fn affine_map(&self, R: &Bound<'_, PyAny>, t: &Bound<'_, PyAny>) -> PyResult<Self> {
        let r = matrix(R, "R")?;
        Ok(self
            .inner
            .affine_map(r.as_ref(), &vector(t, "t")?)
            .py()?
            .into())
    }

    /// Translation ``Z + t``. Exact.
    fn translate(&self, t: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(self.inner.translate(&vector(t, "t")?).py()?.into())
    }

    /// Projection onto the coordinates ``coords``, in that order. Exact.
    fn project(&self, coords: Vec<usize>) -> PyResult<Self> {
        Ok(self.inner.project(&coords).py()?.into())
    }

    /// Minkowski sum ``Z ⊕ W``. Exact.
    fn minkowski_sum(&self, other: &PyCcg) -> PyResult<Self> {
        Ok(self.inner.minkowski_sum(&other.inner).py()?.into())
    }

    /// Cartesian product ``Z × W`` (dimension ``n_Z + n_W``). Exact.
    fn cartesian_product(&self, other: &PyCcg) -> Self {
        self.inner.cartesian_product(&other.inner).into()
    }

    /// Intersection ``Z ∩ Y`` (same dimension). Exact.
    fn intersect(&self, other: &PyCcg) -> PyResult<Self> {
        Ok(self.inner.intersect(&other.inner).py()?.into())
    }

    /// Generalized intersection ``Z ∩_R Y = {z ∈ Z : R z ∈ Y}``, with ``R``
    /// of shape ``(dim Y, dim Z)``. Exact (with the coupling rows of Scott et
    /// al. 2016, Prop. 1).
    #[allow(non_snake_case)]
    fn intersect_mapped(&self, R: &Bound<'_, PyAny>, Y: &PyCcg) -> PyResult<Self> {
        let r = matrix(R, "R")?;
        Ok(self
            .inner
            .intersect_mapped(r.as_ref(), &Y.inner)
            .py()?
            .into())
    }

    /// Intersection with the half-space ``{x : hᵀx ≤ k}``. Exact.
    fn intersect_halfspace(&self, h: &Bound<'_, PyAny>, k: f64) -> PyResult<Self> {
        Ok(self
            .inner
            .intersect_halfspace(&vector(h, "h")?, k)
            .py()?
            .into())
    }

    /// Drops generator columns that are zero in both ``G`` and ``A`` and
    /// constraint rows ``0 = 0``. Exact.
    fn drop_trivial(&self) -> Self {
        self.inner.drop_trivial().into()
    }

    fn __add__(&self, other: &Bound<'_, PyAny>) -> PyResult<Self> {
        match other.cast::<PyCcg>() {
            Ok(w) => self.minkowski_sum(w.get()),
            Err(_) => self.translate(other),
        }
    }

    fn __radd__(&self, other: &Bound<'_, PyAny>) -> PyResult<Self> {
        self.__add__(other)
    }

    fn __and__(&self, other: &PyCcg) -> PyResult<Self> {
        self.intersect(other)
    }

    fn __rmatmul__(&self, r: &Bound<'_, PyAny>) -> PyResult<Self> {
        self.linear_map(r)
    }

    /// ``None``: numpy defers ``R @ Z`` and ``t + Z`` to the set's own operators.
    #[classattr]
    fn __array_ufunc__() -> Option<()> {
        None
    }

    // ------------------------------------------------------------------
    // Certified queries (the conic solver runs without the GIL)
    // ------------------------------------------------------------------

    /// Certified support value and maximizer in direction ``d``
    /// (:class:`SupportBound`). ``upper`` is always an upper bound of
    /// ``max_{x ∈ Z} dᵀx``, even when the solve fails.
    ///
    /// Raises :class:`DimensionError`/:class:`NonFiniteError` for a bad
    /// ``d``, and :class:`EmptySetError` only when emptiness is certified.
    fn support(&self, py: Python<'_>, d: &Bound<'_, PyAny>) -> PyResult<PySupportBound> {
        let d = vector(d, "d")?;
        let set = &self.inner;
        Ok(py.detach(|| set.support(&d)).py()?.into())
    }

    /// Certified supports in the directions of the rows of ``directions``
    /// (shape ``(k, n)``), on one assembled solver: faster than ``k`` calls
    /// of :meth:`support`.
    fn supports(
        &self,
        py: Python<'_>,
        directions: &Bound<'_, PyAny>,
    ) -> PyResult<Vec<PySupportBound>> {
        let dirs = rows(directions, self.inner.dim(), "directions")?;
        let set = &self.inner;
        let out = py.detach(|| -> ccg_core::Result<Vec<SupportBound>> {
            let mut solver = SupportSolver::new(set)?;
            dirs.iter().map(|d| solver.support(d)).collect()
        });
        Ok(out.py()?.into_iter().map(Into::into).collect())
    }

    /// The certified upper bounds alone of :meth:`supports`, as an array of
    /// length ``k``.
    fn support_values<'py>(
        &self,
        py: Python<'py>,
        directions: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let dirs = rows(directions, self.inner.dim(), "directions")?;
        let set = &self.inner;
        let out = py.detach(|| -> ccg_core::Result<Vec<f64>> {
            let mut solver = SupportSolver::new(set)?;
            dirs.iter().map(|d| Ok(solver.support(d)?.upper)).collect()
        });
        Ok(into_vector(py, out.py()?))
    }

    /// Decides emptiness by Scott's scaled test (:class:`Emptiness`):
    /// ``"empty"`` only with a checked certificate, ``"non_empty"`` with a
    /// margin, ``"undecided"`` near the boundary — never a guess.
    fn emptiness(&self, py: Python<'_>) -> PyResult<PyEmptiness> {
        let set = &self.inner;
        Ok(py.detach(|| set.emptiness()).py()?.into())
    }

    /// Decides whether ``p ∈ Z`` (:class:`Containment`): ``"outside"`` is
    /// certified, ``"inside"`` has a scale margin of at least ``1e-6``,
    /// boundary points are ``"undecided"``.
    fn contains_point(&self, py: Python<'_>, p: &Bound<'_, PyAny>) -> PyResult<PyContainment> {
        let p = vector(p, "p")?;
        let set = &self.inner;
        Ok(py.detach(|| set.contains_point(&p)).py()?.into())
    }

    /// A deterministic point of the set (the Chebyshev centre in generator
    /// space), in the set up to the solver's feasibility tolerance. Raises
    /// :class:`EmptySetError` if the set is proved empty.
    fn center<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let set = &self.inner;
        let p = py.detach(|| set.center()).py()?;
        Ok(into_vector(py, p))
    }

    /// The certified interval hull (:class:`IntervalHull`): ``2n`` certified
    /// support queries. An outer bound (faces may be ``±inf`` if unbounded).
    fn interval_hull(&self, py: Python<'_>) -> PyResult<PyIntervalHull> {
        let set = &self.inner;
        let inner = py.detach(|| set.interval_hull()).py()?;
        Ok(PyIntervalHull { inner })
    }

    /// Outer polygon of a planar set from ``k ≥ 3`` uniformly spaced
    /// certified support lines: vertices, counter-clockwise, shape ``(m, 2)``.
    /// Contains the set.
    #[pyo3(signature = (k = 64))]
    fn outer_polygon<'py>(&self, py: Python<'py>, k: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let set = &self.inner;
        let v = py.detach(|| set.outer_polygon(k)).py()?;
        Ok(to_points(py, &v))
    }

    /// Inner polygon of a planar set: the support points of ``k`` uniformly
    /// spaced directions, counter-clockwise. In the set up to the solver's
    /// tolerance (an inner approximation, not a bound).
    #[pyo3(signature = (k = 64))]
    fn inner_polygon<'py>(&self, py: Python<'py>, k: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let set = &self.inner;
        let v = py.detach(|| set.inner_polygon(k)).py()?;
        Ok(to_points(py, &v))
    }

    /// Certified area bounds of a planar set (:class:`AreaBounds`), refined
    /// adaptively until ``outer − inner ≤ rel_gap · outer`` or
    /// ``max_directions`` support queries.
    #[pyo3(signature = (rel_gap = 1e-3, max_directions = 512))]
    fn area_bounds(
        &self,
        py: Python<'_>,
        rel_gap: f64,
        max_directions: usize,
    ) -> PyResult<PyAreaBounds> {
        let set = &self.inner;
        Ok(py
            .detach(|| set.area_bounds(rel_gap, max_directions))
            .py()?
            .into())
    }

    /// Certified volume bounds (:class:`VolumeBounds`) of a set in ``ℝⁿ``,
    /// ``1 ≤ n ≤ 8``: refined along the outward normals of the inner hull's
    /// facets until ``outer − inner ≤ rel_gap · outer`` or the budget of
    /// support directions is spent (``max_directions=None``: ``64n`` up to
    /// 4-D, 160 in 5-D, 120 in 6-D, 96 beyond); ``max_facets`` caps every
    /// hull. A set proved empty has bounds ``0 ≤ vol ≤ 0``; an unbounded
    /// one raises :class:`UnboundedError`.
    #[pyo3(signature = (rel_gap = 1e-2, max_directions = None, max_facets = 200_000))]
    fn volume_bounds(
        &self,
        py: Python<'_>,
        rel_gap: f64,
        max_directions: Option<usize>,
        max_facets: usize,
    ) -> PyResult<PyVolumeBounds> {
        let opts = VolumeOptions {
            rel_gap,
            max_directions,
            max_facets,
        };
        let set = &self.inner;
        Ok(py.detach(|| set.volume_bounds(&opts)).py()?.into())
    }

    // ------------------------------------------------------------------
    // Serialization
    // ------------------------------------------------------------------

    /// The set in the JSON layout of the Rust crate (``docs/ccg-json.md``):
    /// ``dim``, ``generators``, ``center``, ``constraints``, ``offsets``,
    /// ``blocks``. Exact: a round trip gives the same set bit for bit.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner).map_err(|e| invalid(e.to_string()))
    }

    /// A set from the JSON layout of :meth:`to_json`. Malformed input raises
    /// :class:`InvalidArgumentError` naming the offending field.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        serde_json::from_str::<Ccg>(text)
            .map(Into::into)
            .map_err(|e| invalid(e.to_string()))
    }

    /// The set as a dict of the JSON layout (lists of floats).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, &self.inner).map_err(|e| invalid(e.to_string()))
    }

    /// A set from a dict of the JSON layout.
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyDict>) -> PyResult<Self> {
        pythonize::depythonize::<Ccg>(d.as_any())
            .map(Into::into)
            .map_err(|e| invalid(e.to_string()))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_json = slf.get_type().getattr("from_json")?;
        Ok((from_json, (slf.get().to_json()?,)))
    }

    fn __repr__(&self) -> String {
        let blocks: Vec<String> = self
            .inner
            .blocks()
            .iter()
            .map(|b| format!("{}({})", crate::block::kind_name(b), b.size()))
            .collect();
        format!(
            "Ccg(dim={}, n_generators={}, n_constraints={}, blocks=[{}])",
            self.inner.dim(),
            self.inner.n_generators(),
            self.inner.n_constraints(),
            blocks.join(", ")
        )
    }
}
