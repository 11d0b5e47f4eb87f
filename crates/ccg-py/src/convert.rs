//! numpy arrays in and out.
//!
//! Inputs are any array-like (numpy arrays of any numeric dtype, lists,
//! tuples), converted to `float64`; a wrong number of dimensions is a
//! `DimensionError` naming the argument. Outputs are fresh `float64` numpy
//! arrays (copies: a `Ccg` is immutable).

use ccg_core::faer::{Mat, MatRef};
use numpy::ndarray::{Array1, Array2, Ix2};
use numpy::{
    AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLikeDyn, PyUntypedArrayMethods,
};
use pyo3::prelude::*;

use crate::errors::dimension;

/// An array-like argument as `float64` with any number of dimensions.
type AnyArray<'py> = PyArrayLikeDyn<'py, f64, AllowTypeChange>;

fn as_array<'py>(obj: &Bound<'py, PyAny>) -> PyResult<AnyArray<'py>> {
    obj.extract::<AnyArray<'py>>()
}

/// A 1-D array-like `what` as a vector.
pub(crate) fn vector(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    let a = as_array(obj)?;
    if a.ndim() != 1 {
        return Err(dimension(format!(
            "{what}: expected a 1-D array, got {} dimensions (shape {:?})",
            a.ndim(),
            a.shape()
        )));
    }
    Ok(a.as_array().iter().copied().collect())
}

/// A 1-D array-like of length 2 (a point or direction in the plane).
pub(crate) fn pair(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; 2]> {
    let v = vector(obj, what)?;
    <[f64; 2]>::try_from(v.as_slice())
        .map_err(|_| dimension(format!("{what}: expected 2 entries, got {}", v.len())))
}

/// A 2-D array-like `what` as a dense matrix.
pub(crate) fn matrix(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Mat<f64>> {
    let a = as_array(obj)?;
    if a.ndim() != 2 {
        return Err(dimension(format!(
            "{what}: expected a 2-D array, got {} dimensions (shape {:?})",
            a.ndim(),
            a.shape()
        )));
    }
    let view = a
        .as_array()
        .into_dimensionality::<Ix2>()
        .map_err(|e| dimension(format!("{what}: {e}")))?;
    let (r, c) = view.dim();
    let mut m = Mat::zeros(r, c);
    tiled(r, c, |i, j| m[(i, j)] = view[[i, j]]);
    Ok(m)
}

/// Visits every `(i, j)` of an `r × c` matrix tile by tile (32 × 32), so
/// that a copy between a row-major and a column-major layout touches each
/// cache line and page a few times, not once per entry (large constraint
/// matrices: a plain loop is an order of magnitude slower).
fn tiled(r: usize, c: usize, mut visit: impl FnMut(usize, usize)) {
    const T: usize = 32;
    for i0 in (0..r).step_by(T) {
        for j0 in (0..c).step_by(T) {
            for j in j0..(j0 + T).min(c) {
                for i in i0..(i0 + T).min(r) {
                    visit(i, j);
                }
            }
        }
    }
}

/// A 2-D array-like with `cols` columns as a list of rows (points or
/// directions, one per row). A 1-D array of length `cols` is one row.
pub(crate) fn rows(obj: &Bound<'_, PyAny>, cols: usize, what: &str) -> PyResult<Vec<Vec<f64>>> {
    let a = as_array(obj)?;
    let view = a.as_array();
    match a.ndim() {
        1 if a.shape()[0] == cols => Ok(vec![view.iter().copied().collect()]),
        2 if a.shape()[1] == cols => Ok(view
            .outer_iter()
            .map(|row| row.iter().copied().collect())
            .collect()),
        _ => Err(dimension(format!(
            "{what}: expected an array of shape (k, {cols}), got shape {:?}",
            a.shape()
        ))),
    }
}

/// A vector as a 1-D numpy array.
pub(crate) fn to_vector<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A matrix as a 2-D numpy array.
pub(crate) fn to_matrix<'py>(py: Python<'py>, m: MatRef<'_, f64>) -> Bound<'py, PyArray2<f64>> {
    let mut out = Array2::zeros((m.nrows(), m.ncols()));
    tiled(m.nrows(), m.ncols(), |i, j| out[[i, j]] = m[(i, j)]);
    out.into_pyarray(py)
}

/// Points of the plane as a `(k, 2)` numpy array.
pub(crate) fn to_points<'py>(py: Python<'py>, pts: &[[f64; 2]]) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((pts.len(), 2), |(i, j)| pts[i][j]).into_pyarray(py)
}

/// A vector as a 1-D numpy array, taking ownership.
pub(crate) fn into_vector(py: Python<'_>, v: Vec<f64>) -> Bound<'_, PyArray1<f64>> {
    Array1::from(v).into_pyarray(py)
}

/// A float as Python's `repr` writes it (`nan`, `inf`, shortest round trip).
pub(crate) fn pyf(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{v:?}")
    }
}

/// A list of floats as Python writes it.
pub(crate) fn pyfs(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|&x| pyf(x)).collect();
    format!("[{}]", items.join(", "))
}
