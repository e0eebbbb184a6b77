//! A generating layer's wave from a Python callable: the core's [`WaveField`] over
//! `shallowsph.waves` adapter, which checks what the user's function returns.

use std::sync::{Arc, Mutex};

use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use shallowsph_core::{Error, Field, Layers, Real, Vector, WaveField};

use crate::convert::{scalars, vector_array, vectors};

/// A callable `(points (M, dim) [m], t [s]) -> (eta (M,) [m], velocity (M, dim) [m/s])`,
/// as `shallowsph.waves` wraps the user's function (shapes and finiteness checked there).
pub struct PyField {
    callable: Py<PyAny>,
    /// What it is, for messages: "the incident wave of boundaries['x-']".
    what: String,
    /// The Python exception of the last failed call, to chain to the error of the run.
    error: Mutex<Option<PyErr>>,
}

impl PyField {
    /// The exception of the last failed call, if any (taken).
    pub fn take_error(&self) -> Option<PyErr> {
        self.error.lock().ok()?.take()
    }
}

impl<R: Real, const D: usize> WaveField<R, D> for PyField {
    fn sample(
        &self,
        points: &[Vector<R, D>],
        time: f64,
    ) -> shallowsph_core::Result<(Vec<R>, Vec<Vector<R, D>>)> {
        let sampled = Python::attach(|py| -> PyResult<(Vec<R>, Vec<Vector<R, D>>)> {
            let p: Vec<Vector<f64, D>> = points.iter().map(|x| x.map(|c| c.to_f64())).collect();
            let out = self.callable.call1(py, (vector_array(py, &p)?, time))?;
            let (eta, velocity): (PyReadonlyArray1<'_, f64>, PyReadonlyArray2<'_, f64>) =
                out.extract(py)?;
            Ok((
                scalars("eta", &eta, points.len())?,
                vectors("velocity", &velocity)?,
            ))
        });
        sampled.map_err(|e| {
            let message = e.to_string();
            if let Ok(mut slot) = self.error.lock() {
                *slot = Some(e);
            }
            Error::Callback {
                what: self.what.clone(),
                time,
                message,
            }
        })
    }
}

/// Attaches `fields` ({layer index: callable}) to `layers`; returns them, to fetch their
/// exceptions after a failed run.
pub fn attach<R: Real, const D: usize>(
    layers: Option<&mut Layers<R, D>>,
    fields: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<Arc<PyField>>> {
    let (Some(layers), Some(fields)) = (layers, fields) else {
        return Ok(Vec::new());
    };
    let mut out = Vec::new();
    layers.fields.resize(layers.layers.len(), None);
    for (index, callable) in fields.iter() {
        let k: usize = index.extract()?;
        let Some(layer) = layers.layers.get(k) else {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "wave field for layer {k}, but the scene has {} layers",
                layers.layers.len()
            )));
        };
        let side = shallowsph_core::boundary::SIDE_NAMES[layer.axis][layer.high as usize];
        let field = Arc::new(PyField {
            callable: callable.unbind(),
            what: format!("the incident wave of boundaries['{side}']"),
            error: Mutex::new(None),
        });
        layers.fields[k] = Some(Field(field.clone()));
        out.push(field);
    }
    layers.validate().map_err(crate::errors::to_py)?;
    Ok(out)
}
