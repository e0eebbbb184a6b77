//! PyO3 bindings of `shallowsph-core`: the compiled module `shallowsph._core`.
//!
//! This crate only converts: NumPy arrays to particle vectors and back, option strings to
//! enums, and core errors to Python exceptions. The dimension and precision are chosen here,
//! once, and every call dispatches to the matching monomorphised `Simulation<R, D>`.

mod convert;
mod errors;
mod field;
mod simulation;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<simulation::CoreSimulation>()?;
    m.add_function(wrap_pyfunction!(simulation::sample_raster, m)?)?;
    m.add_function(wrap_pyfunction!(simulation::incident_wave, m)?)?;
    errors::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
