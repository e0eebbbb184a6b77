//! Core errors mapped one to one onto Python exceptions.

use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use shallowsph_core::Error;

pyo3::create_exception!(
    shallowsph._core,
    ShallowSphError,
    PyException,
    "Base class of every exception shallowsph raises of its own."
);
pyo3::create_exception!(
    shallowsph._core,
    SimulationDiverged,
    ShallowSphError,
    "The state became non-finite or a depth non-positive during a run."
);

pyo3::create_exception!(
    shallowsph._core,
    LayerEmptied,
    ShallowSphError,
    "An absorbing layer ran out of particles: a mean current carried its water into the \
     domain, and the run would go on finite and wrong. The state is the one after the step \
     that emptied it."
);

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ShallowSphError", py.get_type::<ShallowSphError>())?;
    m.add("SimulationDiverged", py.get_type::<SimulationDiverged>())?;
    m.add("LayerEmptied", py.get_type::<LayerEmptied>())?;
    Ok(())
}

/// The Python exception for a core error.
pub fn to_py(error: Error) -> PyErr {
    match &error {
        Error::InvalidArgument { .. } => PyValueError::new_err(error.to_string()),
        Error::Diverged { .. } => SimulationDiverged::new_err(error.to_string()),
        Error::LayerEmptied(_) => LayerEmptied::new_err(error.to_string()),
        _ => ShallowSphError::new_err(error.to_string()),
    }
}
