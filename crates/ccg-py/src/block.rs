//! `Block`: one factor `C_j` of a CCG's generator set.

use ccg_core::Block as RustBlock;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::errors::invalid;

/// The block kinds, with their names in Python (the names of the JSON layout).
const KINDS: [&str; 5] = ["linf", "l2", "l1", "second_order_cone", "non_negative"];

/// One factor ``C_j`` of the generator set ``C_1 × … × C_p`` of a CCG.
///
/// ``kind`` is one of
///
/// * ``"linf"``: the unit ℓ∞ ball (constrained-zonotope generators);
/// * ``"l2"``: the unit ℓ2 ball (ellipsoids, discs);
/// * ``"l1"``: the unit ℓ1 ball (cross-polytopes);
/// * ``"second_order_cone"``: ``{(t, x) : ‖x‖₂ ≤ t}``, ``t`` first;
/// * ``"non_negative"``: the orthant ``ξ ≥ 0``;
///
/// and ``size`` is its number of generator columns (at least 1). Wherever a
/// block is expected, a ``(kind, size)`` tuple is accepted too.
#[pyclass(module = "ccg_coopnav", name = "Block", frozen, eq, hash)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) struct PyBlock {
    pub(crate) inner: RustBlock,
}

fn make(kind: &str, size: usize) -> PyResult<RustBlock> {
    if size == 0 {
        return Err(invalid("Block: size must be at least 1"));
    }
    Ok(match kind {
        "linf" => RustBlock::Linf(size),
        "l2" => RustBlock::L2(size),
        "l1" => RustBlock::L1(size),
        "second_order_cone" => RustBlock::SecondOrderCone(size),
        "non_negative" => RustBlock::NonNegative(size),
        other => {
            return Err(invalid(format!(
                "Block: unknown kind {other:?} (expected one of {KINDS:?})"
            )));
        }
    })
}

/// The Python name of a block's kind.
pub(crate) fn kind_name(b: &RustBlock) -> &'static str {
    match b {
        RustBlock::Linf(_) => KINDS[0],
        RustBlock::L2(_) => KINDS[1],
        RustBlock::L1(_) => KINDS[2],
        RustBlock::SecondOrderCone(_) => KINDS[3],
        RustBlock::NonNegative(_) => KINDS[4],
    }
}

/// A block argument: a `Block` or a `(kind, size)` tuple.
pub(crate) fn extract_block(obj: &Bound<'_, PyAny>) -> PyResult<RustBlock> {
    if let Ok(b) = obj.cast::<PyBlock>() {
        return Ok(b.get().inner);
    }
    if let Ok(t) = obj.cast::<PyTuple>()
        && let Ok((kind, size)) = t.extract::<(String, usize)>()
    {
        return make(&kind, size);
    }
    Err(invalid(format!(
        "expected a Block or a (kind, size) tuple, got {}",
        obj.repr()?
    )))
}

#[pymethods]
impl PyBlock {
    #[new]
    fn new(kind: &str, size: usize) -> PyResult<Self> {
        Ok(PyBlock {
            inner: make(kind, size)?,
        })
    }

    /// ``Block("linf", size)``: unit ℓ∞ ball.
    #[staticmethod]
    fn linf(size: usize) -> PyResult<Self> {
        Self::new("linf", size)
    }
    /// ``Block("l2", size)``: unit ℓ2 ball.
    #[staticmethod]
    fn l2(size: usize) -> PyResult<Self> {
        Self::new("l2", size)
    }
    /// ``Block("l1", size)``: unit ℓ1 ball.
    #[staticmethod]
    fn l1(size: usize) -> PyResult<Self> {
        Self::new("l1", size)
    }
    /// ``Block("second_order_cone", size)``: ``{(t, x) : ‖x‖₂ ≤ t}``.
    #[staticmethod]
    fn second_order_cone(size: usize) -> PyResult<Self> {
        Self::new("second_order_cone", size)
    }
    /// ``Block("non_negative", size)``: the orthant ``ξ ≥ 0``.
    #[staticmethod]
    fn non_negative(size: usize) -> PyResult<Self> {
        Self::new("non_negative", size)
    }

    /// The kind: ``"linf"``, ``"l2"``, ``"l1"``, ``"second_order_cone"`` or ``"non_negative"``.
    #[getter]
    fn kind(&self) -> &'static str {
        kind_name(&self.inner)
    }
    /// Number of generator columns.
    #[getter]
    fn size(&self) -> usize {
        self.inner.size()
    }
    /// Whether the block is a unit norm ball (bounded); cones are not.
    #[getter]
    fn is_ball(&self) -> bool {
        self.inner.is_ball()
    }

    /// Support function ``σ_C(y) = sup_{ξ ∈ C} yᵀξ`` of the block, rounded
    /// upward (``inf`` for a cone direction outside the polar cone).
    fn support(&self, y: &Bound<'_, PyAny>) -> PyResult<f64> {
        let y = crate::convert::vector(y, "y")?;
        if y.len() != self.inner.size() {
            return Err(crate::errors::dimension(format!(
                "Block.support: y has {} entries, the block has size {}",
                y.len(),
                self.inner.size()
            )));
        }
        Ok(self.inner.support(&y))
    }

    fn __repr__(&self) -> String {
        format!("Block('{}', {})", self.kind(), self.size())
    }

    fn __getnewargs__(&self) -> (&'static str, usize) {
        (self.kind(), self.size())
    }
}
