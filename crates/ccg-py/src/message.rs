//! The broadcast message codec of `ccg_reduce::message`: a polygon of
//! `m = 2 n_transmit − 2` sides as `6 n_transmit − 4` numbers, with a
//! 6-byte header and a CRC-32.

use ccg_reduce::message::{self, Precision};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::errors::{PyResultExt, invalid};
use crate::reduce::PyPolygon;

/// A precision by name: `"f64"`, `"f32"` or `"compact"`.
pub(crate) fn precision(name: &str) -> PyResult<Precision> {
    match name {
        "f64" => Ok(Precision::F64),
        "f32" => Ok(Precision::F32),
        "compact" => Ok(Precision::Compact),
        other => Err(invalid(format!(
            "unknown precision {other:?} (expected \"f64\", \"f32\" or \"compact\")"
        ))),
    }
}

/// Encodes a polygon as a message (``bytes``). ``"f64"`` is lossless;
/// ``"f32"`` rounds outward, so the decoded polygon contains the sent one
/// (falling back to f64 when f32 cannot hold it, as the header says);
/// ``"compact"`` (f32 centre, normals as pairs of small integers, offsets
/// on a power-of-two grid, all rounded outward, no checksum) is for
/// authenticated frames only.
#[pyfunction]
#[pyo3(signature = (polygon, precision = "f64"))]
pub(crate) fn encode_message<'py>(
    py: Python<'py>,
    polygon: &PyPolygon,
    precision: &str,
) -> PyResult<Bound<'py, PyBytes>> {
    let p = self::precision(precision)?;
    Ok(PyBytes::new(py, &message::encode(&polygon.inner, p)))
}

/// Decodes and checks a message. Truncated, padded, corrupted (checksum)
/// or ill-formed bytes raise :class:`MessageError`; decoding never crashes.
#[pyfunction]
pub(crate) fn decode_message(data: &[u8]) -> PyResult<PyPolygon> {
    Ok(PyPolygon {
        inner: message::decode(data).py()?,
    })
}

/// Numbers in the payload of a message for ``n_transmit``: ``6·n_transmit − 4``.
#[pyfunction]
pub(crate) fn numbers_per_message(n_transmit: usize) -> usize {
    message::numbers_per_message(n_transmit)
}

/// Bytes of a whole message for ``n_transmit``, header and checksum included.
#[pyfunction]
#[pyo3(signature = (n_transmit, precision = "f64"))]
pub(crate) fn message_bytes(n_transmit: usize, precision: &str) -> PyResult<usize> {
    Ok(message::message_bytes(
        n_transmit,
        self::precision(precision)?,
    ))
}

/// Bits of a whole message for ``n_transmit``: ``8·(10 + (6n − 4)·w)``.
#[pyfunction]
#[pyo3(signature = (n_transmit, precision = "f64"))]
pub(crate) fn message_bits(n_transmit: usize, precision: &str) -> PyResult<usize> {
    Ok(message::message_bits(
        n_transmit,
        self::precision(precision)?,
    ))
}
