//! NumPy arrays <-> particle vectors, and option names <-> core enums.

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use shallowsph_core::{Real, Vector};

/// An `(N, D)` float64 array as `N` vectors at precision `R`.
pub fn vectors<R: Real, const D: usize>(
    name: &str,
    array: &PyReadonlyArray2<'_, f64>,
) -> PyResult<Vec<Vector<R, D>>> {
    let shape = array.as_array().shape().to_vec();
    if shape[1] != D {
        return Err(PyValueError::new_err(format!(
            "`{name}` must have shape (N, {D}), got {shape:?}"
        )));
    }
    let view = array.as_array();
    Ok(view
        .rows()
        .into_iter()
        .map(|row| Vector::<R, D>::from_fn(|a, _| R::of(row[a])))
        .collect())
}

/// A float64 array of length `n` at precision `R`.
pub fn scalars<R: Real>(
    name: &str,
    array: &PyReadonlyArray1<'_, f64>,
    n: usize,
) -> PyResult<Vec<R>> {
    let view = array.as_array();
    if view.len() != n {
        return Err(PyValueError::new_err(format!(
            "`{name}` must have shape ({n},), got ({},)",
            view.len()
        )));
    }
    Ok(view.iter().map(|&x| R::of(x)).collect())
}

/// `N` vectors as a new `(N, D)` array in the simulation's precision (one copy, no more).
pub fn vector_array<'py, R: Real + numpy::Element, const D: usize>(
    py: Python<'py>,
    v: &[Vector<R, D>],
) -> PyResult<Bound<'py, PyAny>> {
    let flat: &[R] = bytemuck::cast_slice(v);
    Ok(PyArray1::from_slice(py, flat)
        .reshape([v.len(), D])?
        .into_any())
}

/// A new 1-D array in the simulation's precision.
pub fn scalar_array<'py, R: Real + numpy::Element>(py: Python<'py>, v: &[R]) -> Bound<'py, PyAny> {
    PyArray1::from_slice(py, v).into_any()
}
