//! NumPy arrays <-> particle vectors, and Python dicts -> core option tables.

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyInt, PyList, PyTuple};
use shallowsph_core::{Options, Raster, Real, Terrain, Value, Vector};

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

/// A Python dict of option values as a core [`Options`] table: `None`, `bool`, `int`,
/// `float`, `str`, a list of numbers or a list of dicts (nested tables).
pub fn table(dict: &Bound<'_, PyDict>) -> PyResult<Options> {
    let mut entries = Vec::with_capacity(dict.len());
    for (key, value) in dict.iter() {
        let key: String = key.extract()?;
        let value = self::value(&key, &value)?;
        entries.push((key, value));
    }
    Ok(Options::new(entries))
}

fn value(key: &str, v: &Bound<'_, PyAny>) -> PyResult<Value> {
    if v.is_none() {
        return Ok(Value::Absent);
    }
    if v.is_instance_of::<PyBool>() {
        return Ok(Value::Flag(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        // A whole number too large for i64 is still a number; the option says what it needs.
        return Ok(match v.extract::<i64>() {
            Ok(i) => Value::Integer(i),
            Err(_) => Value::Number(v.extract()?),
        });
    }
    if let Ok(s) = v.extract::<String>() {
        return Ok(Value::Text(s));
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(Value::Number(x));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = v.try_iter()?.collect::<PyResult<_>>()?;
        if items.iter().all(|i| i.is_instance_of::<PyDict>()) && !items.is_empty() {
            let tables = items
                .iter()
                .map(|i| table(i.cast::<PyDict>()?))
                .collect::<PyResult<_>>()?;
            return Ok(Value::Tables(tables));
        }
        if let Ok(x) = v.extract::<Vec<f64>>() {
            return Ok(Value::Numbers(x));
        }
    }
    Err(PyValueError::new_err(format!(
        "option `{key}` has a value of type {} the solver cannot read",
        v.get_type().name()?
    )))
}

/// One raster of a terrain dict: `(origin, spacing, shape, values)` with the values a flat
/// float64 array, the first axis fastest.
fn raster<R: Real, const D: usize>(
    name: &str,
    item: Option<Bound<'_, PyAny>>,
) -> PyResult<Option<Raster<R, D>>> {
    let Some(item) = item.filter(|i| !i.is_none()) else {
        return Ok(None);
    };
    let (origin, spacing, shape, values): (
        Vec<f64>,
        Vec<f64>,
        Vec<usize>,
        PyReadonlyArray1<'_, f64>,
    ) = item.extract().map_err(|e: PyErr| {
        PyValueError::new_err(format!(
            "terrain `{name}`: (origin, spacing, shape, values): {e}"
        ))
    })?;
    if origin.len() != D || spacing.len() != D || shape.len() != D {
        return Err(PyValueError::new_err(format!(
            "terrain `{name}` must have {D} entries in origin, spacing and shape"
        )));
    }
    Ok(Some(Raster {
        origin: Vector::<R, D>::from_fn(|a, _| R::of(origin[a])),
        spacing: Vector::<R, D>::from_fn(|a, _| R::of(spacing[a])),
        shape: std::array::from_fn(|a| shape[a]),
        values: values.as_array().iter().map(|&v| R::of(v)).collect(),
    }))
}

/// A terrain dict (keys `bed` and `manning`, each a raster or absent) as the core's.
pub fn terrain<R: Real, const D: usize>(
    dict: Option<&Bound<'_, PyDict>>,
) -> PyResult<Terrain<R, D>> {
    let Some(dict) = dict else {
        return Ok(Terrain::default());
    };
    let max_smoothing = match dict.get_item("max_smoothing")? {
        Some(h) if !h.is_none() => Some(R::of(h.extract::<f64>()?)),
        _ => None,
    };
    Ok(Terrain {
        bed: raster("bed", dict.get_item("bed")?)?,
        manning: raster("manning", dict.get_item("manning")?)?,
        max_smoothing,
    })
}
