//! `CoreSimulation`: one Python class over the four `Simulation<R, D>` instantiations.

use std::sync::Arc;
use std::time::{Duration, Instant};

use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use shallowsph_core::{
    Checkpoint, ColumnData, ColumnKind, ColumnRef, Config, Domain, Incident, InitialState, Layers,
    Options, Real, Side, Simulation, State, Terrain, Vector,
};

use crate::convert::{scalar_array, scalars, table, terrain, vector_array, vectors};
use crate::errors::to_py;
use crate::field::{attach, PyField};

enum Inner {
    F64D1(Simulation<f64, 1>),
    F64D2(Simulation<f64, 2>),
    F32D1(Simulation<f32, 1>),
    F32D2(Simulation<f32, 2>),
}

/// Runs `$body` with `$sim` bound to the concrete simulation, `$r` to its precision and `$d`
/// to its dimension.
macro_rules! dispatch {
    ($inner:expr, $sim:ident, $body:expr) => {
        match $inner {
            Inner::F64D1($sim) => $body,
            Inner::F64D2($sim) => $body,
            Inner::F32D1($sim) => $body,
            Inner::F32D2($sim) => $body,
        }
    };
}

/// How long `advance` computes with the GIL released before checking for Ctrl-C.
const CHUNK: Duration = Duration::from_millis(100);

/// The compiled simulation; `shallowsph.Simulation` wraps it.
#[pyclass(module = "shallowsph._core")]
pub struct CoreSimulation {
    inner: Inner,
    /// The generating layers' Python wave fields, whose exceptions a failed run chains.
    fields: Vec<Arc<PyField>>,
}

/// The box and what closes each side; `sides` lists (name, kind) for x-, x+, y-, y+ in order.
fn domain<R: Real, const D: usize>(
    lo: &[f64],
    hi: &[f64],
    sides: &[(String, String)],
) -> PyResult<Domain<R, D>> {
    let mut kinds = [[Side::Wall; 2]; D];
    for (a, kind) in kinds.iter_mut().enumerate() {
        for (s, side) in kind.iter_mut().enumerate() {
            let (name, value) = &sides[2 * a + s];
            *side = value.parse().map_err(|message: String| {
                PyValueError::new_err(format!("`boundaries['{name}']` {message}"))
            })?;
        }
    }
    Ok(Domain {
        lo: Vector::<R, D>::from_fn(|a, _| R::of(lo[a])),
        hi: Vector::<R, D>::from_fn(|a, _| R::of(hi[a])),
        sides: kinds,
    })
}

/// The box, the options, the layers (with their wave fields) and the terrain.
type Setup<R, const D: usize> = (Domain<R, D>, Config<R>, Option<Layers<R, D>>, Terrain<R, D>);

/// A simulation and the Python wave fields it calls.
type Built<R, const D: usize> = (Simulation<R, D>, Vec<Arc<PyField>>);

/// What describes a scene besides its particles, as Python passed it: the box and its
/// sides, the options, the layers and the terrain.
struct Described<'a, 'py> {
    lo: &'a [f64],
    hi: &'a [f64],
    sides: &'a [(String, String)],
    options: &'a Options,
    absorbing: Option<&'a Options>,
    terrain: Option<&'a Bound<'py, PyDict>>,
    /// Generating layers' callables, by layer index.
    fields: Option<&'a Bound<'py, PyDict>>,
}

/// The core's view of what Python passed.
fn setup<R: Real, const D: usize>(
    d: &Described<'_, '_>,
) -> PyResult<(Setup<R, D>, Vec<Arc<PyField>>)> {
    let mut layers = d
        .absorbing
        .map(Layers::from_options)
        .transpose()
        .map_err(to_py)?;
    let fields = attach(layers.as_mut(), d.fields)?;
    let config = Config::from_options(d.options).map_err(to_py)?;
    Ok((
        (
            domain(d.lo, d.hi, d.sides)?,
            config,
            layers,
            terrain(d.terrain)?,
        ),
        fields,
    ))
}

fn build<R: Real, const D: usize>(
    described: &Described<'_, '_>,
    position: &PyReadonlyArray2<'_, f64>,
    velocity: &PyReadonlyArray2<'_, f64>,
    depth: &PyReadonlyArray1<'_, f64>,
    area: &PyReadonlyArray1<'_, f64>,
) -> PyResult<Built<R, D>> {
    let ((domain, config, layers, terrain), fields) = setup::<R, D>(described)?;
    let position = vectors::<R, D>("position", position)?;
    let n = position.len();
    let initial = InitialState {
        velocity: vectors::<R, D>("velocity", velocity)?,
        depth: scalars("depth", depth, n)?,
        area: scalars("area", area, n)?,
        position,
    };
    let sim = Simulation::build(domain, initial, config, layers, terrain).map_err(to_py)?;
    Ok((sim, fields))
}

fn get<'py, T: FromPyObjectOwned<'py>>(data: &Bound<'py, PyDict>, key: &str) -> PyResult<T> {
    data.get_item(key)?
        .ok_or_else(|| PyValueError::new_err(format!("checkpoint has no {key:?}")))?
        .extract::<T>()
        .map_err(|e| {
            let e: PyErr = e.into();
            PyValueError::new_err(format!("checkpoint field {key:?}: {e}"))
        })
}

/// One state column of a checkpoint dict, checked against its declared kind.
fn column<'py, R: Real + numpy::Element, const D: usize>(
    data: &Bound<'py, PyDict>,
    key: &str,
    kind: ColumnKind,
) -> PyResult<ColumnData<R, D>> {
    Ok(match kind {
        ColumnKind::Scalar => {
            let a: PyReadonlyArray1<'py, R> = get(data, key)?;
            ColumnData::Scalar(a.as_array().to_vec())
        }
        ColumnKind::Vector => {
            let a: PyReadonlyArray2<'py, R> = get(data, key)?;
            let view = a.as_array();
            if view.ncols() != D && view.nrows() > 0 {
                return Err(PyValueError::new_err(format!(
                    "checkpoint field {key:?} has {} columns, expected {D}",
                    view.ncols()
                )));
            }
            ColumnData::Vector(
                view.rows()
                    .into_iter()
                    .map(|row| Vector::<R, D>::from_fn(|a, _| row[a]))
                    .collect(),
            )
        }
    })
}

fn restore<'py, R: Real + numpy::Element, const D: usize>(
    described: &Described<'_, '_>,
    data: &Bound<'py, PyDict>,
) -> PyResult<Built<R, D>> {
    let ((domain, config, layers, terrain), fields) = setup::<R, D>(described)?;
    let mut columns = State::<R, D>::COLUMNS
        .iter()
        .map(|&(name, kind)| Ok((name, column::<R, D>(data, name, kind)?)))
        .collect::<PyResult<std::collections::HashMap<_, _>>>()?;
    let state = State::from_columns(|name, _| {
        columns
            .remove(name)
            .ok_or_else(|| shallowsph_core::Error::invalid("checkpoint", name))
    })
    .map_err(to_py)?;
    let inside: PyReadonlyArray1<'py, bool> = get(data, "inside")?;
    let dt_next: f64 = get(data, "dt_next")?;
    let checkpoint = Checkpoint {
        state,
        time: get(data, "time")?,
        steps: get(data, "steps")?,
        dt_next: R::of(dt_next),
        inside: inside.as_array().to_vec(),
        volume_sink: get(data, "volume_sink")?,
        volume_exchanged: get(data, "volume_exchanged")?,
        ids: match data.get_item("particle_id")? {
            Some(ids) => ids
                .extract::<PyReadonlyArray1<'py, i64>>()?
                .as_array()
                .iter()
                .map(|&i| i as u64)
                .collect(),
            None => Vec::new(),
        },
        next_id: match data.get_item("next_id")? {
            Some(n) => n.extract()?,
            None => 0,
        },
    };
    let sim = Simulation::restore(domain, config, layers, terrain, checkpoint).map_err(to_py)?;
    Ok((sim, fields))
}

/// Each particle's artificial viscosity coefficient: 0 under the Riemann scheme, which has
/// none (and holds no column for it).
fn alpha_array<'py, R: Real + numpy::Element, const D: usize>(
    py: Python<'py>,
    st: &State<R, D>,
) -> Bound<'py, PyAny> {
    if st.alpha.is_empty() {
        scalar_array(py, &vec![R::zero(); st.len()])
    } else {
        scalar_array(py, &st.alpha)
    }
}

/// Each particle's id (int64 array; numpy has no unsigned default, and ids stay far below
/// 2^63).
fn id_array<'py, R: Real, const D: usize>(
    py: Python<'py>,
    sim: &Simulation<R, D>,
) -> Bound<'py, PyArray1<i64>> {
    PyArray1::from_vec(py, sim.ids().into_iter().map(|i| i as i64).collect())
}

fn checkpoint_dict<'py, R: Real + numpy::Element, const D: usize>(
    py: Python<'py>,
    sim: &Simulation<R, D>,
) -> PyResult<Bound<'py, PyDict>> {
    let c = sim.checkpoint();
    let out = PyDict::new(py);
    for (name, column) in c.state.columns() {
        let array = match column {
            ColumnRef::Scalar(v) => scalar_array(py, v),
            ColumnRef::Vector([]) => numpy::PyArray2::<R>::zeros(py, [0, D], false).into_any(),
            ColumnRef::Vector(v) => vector_array(py, v)?,
        };
        out.set_item(name, array)?;
    }
    out.set_item("inside", numpy::PyArray1::from_vec(py, c.inside.clone()))?;
    out.set_item("time", c.time)?;
    out.set_item("steps", c.steps)?;
    out.set_item("dt_next", c.dt_next.to_f64())?;
    out.set_item("volume_sink", c.volume_sink)?;
    out.set_item("volume_exchanged", c.volume_exchanged)?;
    if !c.ids.is_empty() {
        let ids: Vec<i64> = c.ids.iter().map(|&i| i as i64).collect();
        out.set_item("particle_id", numpy::PyArray1::from_vec(py, ids))?;
        out.set_item("next_id", c.next_id)?;
    }
    Ok(out)
}

/// A panic in the core, as the documented base exception: a bug in the solver, never the
/// user's input, and never PyO3's `PanicException` (a BaseException that `except Exception`
/// misses).
fn panic_error(panic: Box<dyn std::any::Any + Send>) -> PyErr {
    let what = panic
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_default();
    crate::errors::ShallowSphError::new_err(format!(
        "internal error in the solver (please report it): {what}; the simulation's state may \
         be inconsistent, restart from a checkpoint"
    ))
}

/// Runs `body`, a panic in it mapped by [`panic_error`].
fn caught<T>(body: impl FnOnce() -> T) -> PyResult<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(body)).map_err(panic_error)
}

/// A built simulation in its variant, with its wave fields.
fn wrap<R: Real, const D: usize>(
    (sim, fields): Built<R, D>,
    variant: fn(Simulation<R, D>) -> Inner,
) -> (Inner, Vec<Arc<PyField>>) {
    (variant(sim), fields)
}

impl CoreSimulation {
    /// The Python exception for an error of a run: a failed wave field's exception is the
    /// cause of the error that names the layer and the time.
    fn run_error(&self, py: Python<'_>, error: shallowsph_core::Error) -> PyErr {
        let callback = matches!(error, shallowsph_core::Error::Callback { .. });
        let out = to_py(error);
        if callback {
            if let Some(cause) = self.fields.iter().find_map(|f| f.take_error()) {
                out.set_cause(py, Some(cause));
            }
        }
        out
    }
}

#[pymethods]
impl CoreSimulation {
    /// Builds a simulation. `sides` lists (name, kind) for x-, x+, y-, y+ in that order.
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (lo, hi, sides, position, velocity, depth, area, precision, options, absorbing=None, terrain=None, fields=None))]
    fn new(
        py: Python<'_>,
        lo: Vec<f64>,
        hi: Vec<f64>,
        sides: Vec<(String, String)>,
        position: PyReadonlyArray2<'_, f64>,
        velocity: PyReadonlyArray2<'_, f64>,
        depth: PyReadonlyArray1<'_, f64>,
        area: PyReadonlyArray1<'_, f64>,
        precision: &str,
        options: &Bound<'_, PyDict>,
        absorbing: Option<&Bound<'_, PyDict>>,
        terrain: Option<&Bound<'_, PyDict>>,
        fields: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        // A panic while building (neighbour search, first evaluation) is the solver's bug.
        caught(|| -> PyResult<Self> {
            let options = table(options)?;
            let absorbing = absorbing.map(table).transpose()?;
            let absorbing = absorbing.as_ref();
            let dim = lo.len();
            if hi.len() != dim || sides.len() != 2 * dim {
                return Err(PyValueError::new_err(format!(
                    "`lo`, `hi` and `sides` disagree on the dimension: {} {} {}",
                    lo.len(),
                    hi.len(),
                    sides.len()
                )));
            }
            let (p, v, d, s) = (&position, &velocity, &depth, &area);
            let described = Described {
                lo: &lo,
                hi: &hi,
                sides: &sides,
                options: &options,
                absorbing,
                terrain,
                fields,
            };
            let c = &described;
            let (inner, fields) = match (precision, dim) {
                ("float64", 1) => wrap(build(c, p, v, d, s)?, Inner::F64D1),
                ("float64", 2) => wrap(build(c, p, v, d, s)?, Inner::F64D2),
                ("float32", 1) => wrap(build(c, p, v, d, s)?, Inner::F32D1),
                ("float32", 2) => wrap(build(c, p, v, d, s)?, Inner::F32D2),
                ("float64" | "float32", _) => {
                    return Err(PyValueError::new_err(format!(
                        "the dimension must be 1 or 2, got {dim}"
                    )))
                }
                (other, _) => {
                    return Err(PyValueError::new_err(format!(
                        "`precision` must be 'float64' or 'float32', got {other:?}"
                    )))
                }
            };
            let _ = py;
            Ok(Self { inner, fields })
        })?
    }

    /// Resumes a run from a `checkpoint()` dict.
    #[staticmethod]
    #[pyo3(signature = (lo, hi, sides, precision, options, absorbing, data, terrain=None, fields=None))]
    #[allow(clippy::too_many_arguments)]
    fn restore(
        lo: Vec<f64>,
        hi: Vec<f64>,
        sides: Vec<(String, String)>,
        precision: &str,
        options: &Bound<'_, PyDict>,
        absorbing: Option<&Bound<'_, PyDict>>,
        data: &Bound<'_, PyDict>,
        terrain: Option<&Bound<'_, PyDict>>,
        fields: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        caught(|| -> PyResult<Self> {
            let options = table(options)?;
            let absorbing = absorbing.map(table).transpose()?;
            let described = Described {
                lo: &lo,
                hi: &hi,
                sides: &sides,
                options: &options,
                absorbing: absorbing.as_ref(),
                terrain,
                fields,
            };
            let c = &described;
            let (inner, fields) = match (precision, lo.len()) {
                ("float64", 1) => wrap(restore(c, data)?, Inner::F64D1),
                ("float64", 2) => wrap(restore(c, data)?, Inner::F64D2),
                ("float32", 1) => wrap(restore(c, data)?, Inner::F32D1),
                ("float32", 2) => wrap(restore(c, data)?, Inner::F32D2),
                (p, d) => {
                    return Err(PyValueError::new_err(format!(
                        "checkpoint has precision {p:?} and dimension {d}; expected float64/float32 and 1/2"
                    )))
                }
            };
            Ok(Self { inner, fields })
        })?
    }

    /// The full state to resume from (arrays in the simulation's precision).
    fn checkpoint<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        dispatch!(&self.inner, sim, checkpoint_dict(py, sim))
    }

    /// Advances to exactly `until` [s]: computes in chunks with the GIL released and checks
    /// for Ctrl-C (KeyboardInterrupt) between them. The state stays consistent after one.
    /// With `seconds` or `steps`, returns early (at a step boundary, the steps unchanged) once
    /// that much wall time has passed or that many steps were taken; returns whether `until`
    /// was reached.
    #[pyo3(signature = (until, seconds=None, steps=None))]
    fn advance(
        &mut self,
        py: Python<'_>,
        until: f64,
        seconds: Option<f64>,
        steps: Option<u64>,
    ) -> PyResult<bool> {
        let limit = match seconds {
            Some(s) if s.is_nan() => {
                return Err(PyValueError::new_err("`seconds` must be a number, got nan"))
            }
            // A limit beyond what a clock can hold (inf) is no limit.
            Some(s) => Duration::try_from_secs_f64(s.max(0.0))
                .ok()
                .and_then(|d| Instant::now().checked_add(d)),
            None => None,
        };
        let start_steps = dispatch!(&self.inner, sim, sim.steps());
        loop {
            let chunk_end = Instant::now() + CHUNK;
            let deadline = limit.map_or(chunk_end, |l| l.min(chunk_end));
            let left = steps.map(|n| {
                (start_steps + n).saturating_sub(dispatch!(&self.inner, sim, sim.steps()))
            });
            let done = dispatch!(&mut self.inner, sim, {
                py.detach(|| caught(|| sim.advance_limited(until, Some(deadline), left)))
            })?
            .map_err(|e| self.run_error(py, e))?;
            py.check_signals()?;
            let steps_done =
                steps.is_some_and(|n| dispatch!(&self.inner, sim, sim.steps()) >= start_steps + n);
            if done || steps_done || limit.is_some_and(|l| Instant::now() >= l) {
                return Ok(done);
            }
        }
    }

    /// Simulated time [s].
    #[getter]
    fn time(&self) -> f64 {
        dispatch!(&self.inner, sim, sim.time())
    }

    /// Steps taken.
    #[getter]
    fn steps(&self) -> u64 {
        dispatch!(&self.inner, sim, sim.steps())
    }

    /// The next time step [s].
    #[getter]
    fn next_dt(&self) -> f64 {
        dispatch!(&self.inner, sim, sim.next_dt())
    }

    /// Heap bytes the engine holds between steps.
    #[getter]
    fn memory_bytes(&self) -> usize {
        dispatch!(&self.inner, sim, sim.memory_bytes())
    }

    /// Spatial dimension.
    #[getter]
    fn dim(&self) -> usize {
        match self.inner {
            Inner::F64D1(_) | Inner::F32D1(_) => 1,
            Inner::F64D2(_) | Inner::F32D2(_) => 2,
        }
    }

    /// Each particle's id, unique over the run (int64 array; see the core's `ids`).
    fn ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        dispatch!(&self.inner, sim, id_array(py, sim))
    }

    /// Each particle's ancestor among the particles of the start or the last restore, its
    /// index there (int64 array).
    fn origins<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let origins: Vec<i64> = dispatch!(&self.inner, sim, {
            sim.origins().into_iter().map(i64::from).collect()
        });
        PyArray1::from_vec(py, origins)
    }

    /// Number of particles.
    fn __len__(&self) -> usize {
        dispatch!(&self.inner, sim, sim.len())
    }

    /// Particle arrays (new arrays, in the order the particles were given).
    fn particles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        dispatch!(&self.inner, sim, {
            let st = sim.state();
            out.set_item("position", vector_array(py, &st.x)?)?;
            out.set_item("velocity", vector_array(py, &st.v)?)?;
            out.set_item("depth", scalar_array(py, &st.depth))?;
            out.set_item("volume", scalar_array(py, &st.mass))?;
            out.set_item("smoothing_length", scalar_array(py, &st.h))?;
            out.set_item("alpha", alpha_array(py, st))?;
            if !st.bed.is_empty() {
                out.set_item("bed", scalar_array(py, &st.bed))?;
            }
            let in_layer: Vec<bool> = sim.in_domain().iter().map(|inside| !inside).collect();
            out.set_item("in_layer", numpy::PyArray1::from_vec(py, in_layer))?;
            out.set_item("id", id_array(py, sim))?;
        });
        Ok(out)
    }

    /// Depth (M,) [m], velocity (M, dim) [m/s] and surface elevation (M,) [m] (NaN where
    /// dry) interpolated at `points` (M, dim) [m].
    fn interpolate<'py>(
        &self,
        py: Python<'py>,
        points: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        dispatch!(&self.inner, sim, {
            let p = vectors("points", &points)?;
            let values = py.detach(|| caught(|| sim.interpolate_with_surface(&p)))?;
            let depth: Vec<_> = values.iter().map(|v| v.0).collect();
            let velocity: Vec<_> = values.iter().map(|v| v.1).collect();
            let surface: Vec<_> = values.iter().map(|v| v.2).collect();
            Ok((
                scalar_array(py, &depth),
                vector_array(py, &velocity)?,
                scalar_array(py, &surface),
            ))
        })
    }

    /// The bed elevation (M,) [m] at `points` (M, dim) [m] (0 over a flat bed).
    fn bed_at<'py>(
        &self,
        py: Python<'py>,
        points: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        dispatch!(&self.inner, sim, {
            let p = vectors("points", &points)?;
            Ok(scalar_array(py, &sim.bed_at(&p)))
        })
    }

    /// Totals: volume, momentum (dim,), kinetic and potential energy.
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        dispatch!(&self.inner, sim, {
            let d = sim.diagnostics();
            out.set_item("volume", d.volume)?;
            out.set_item("momentum", numpy::PyArray1::from_slice(py, &d.momentum))?;
            out.set_item("kinetic", d.kinetic)?;
            out.set_item("potential", d.potential)?;
            out.set_item("volume_sink", d.volume_sink)?;
            out.set_item("volume_exchanged", d.volume_exchanged)?;
        });
        Ok(out)
    }
}

/// The raster `(origin, spacing, shape, values)` sampled at `points` (M, dim) [m], as the
/// core samples the bed under its particles (float64).
#[pyfunction]
pub fn sample_raster<'py>(
    py: Python<'py>,
    raster: Bound<'py, PyAny>,
    points: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let dim = points.as_array().ncols();
    let dict = PyDict::new(py);
    dict.set_item("bed", raster)?;
    fn sample<const D: usize>(
        py: Python<'_>,
        dict: &Bound<'_, PyDict>,
        points: &PyReadonlyArray2<'_, f64>,
    ) -> PyResult<Vec<f64>> {
        let t = crate::convert::terrain::<f64, D>(Some(dict))?;
        let bed = t.bed.expect("set above");
        bed.validate("bed").map_err(to_py)?;
        let p = vectors::<f64, D>("points", points)?;
        Ok(py.detach(|| p.iter().map(|x| bed.at(x)).collect()))
    }
    let values = match dim {
        1 => sample::<1>(py, &dict, &points)?,
        2 => sample::<2>(py, &dict, &points)?,
        _ => {
            return Err(PyValueError::new_err(format!(
                "`points` must have 1 or 2 columns, got {dim}"
            )))
        }
    };
    Ok(numpy::PyArray1::from_vec(py, values).into_any())
}

/// A generating layer's wave (its spec, as `shallowsph.waves` writes it) at `points`
/// (M, dim) [m], time `t` [s] and still depths `still` (M,) [m], as the core prescribes it
/// in the layer: the surface eta (M,) and velocity (M, dim).
#[pyfunction]
pub fn incident_wave<'py>(
    py: Python<'py>,
    spec: Bound<'py, PyDict>,
    points: PyReadonlyArray2<'py, f64>,
    t: f64,
    still: PyReadonlyArray1<'py, f64>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    fn evaluate<'py, const D: usize>(
        py: Python<'py>,
        spec: &Bound<'py, PyDict>,
        points: &PyReadonlyArray2<'py, f64>,
        t: f64,
        still: &PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let wave =
            Incident::<f64, D>::from_options(&table(spec)?.within("incident")).map_err(to_py)?;
        let p = vectors::<f64, D>("points", points)?;
        let h = scalars::<f64>("still", still, p.len())?;
        let states: Vec<_> =
            py.detach(|| p.iter().zip(&h).map(|(x, &d)| wave.at(x, t, d)).collect());
        let eta: Vec<f64> = states.iter().map(|s| s.eta).collect();
        let v: Vec<Vector<f64, D>> = states.iter().map(|s| s.velocity).collect();
        Ok((scalar_array(py, &eta), vector_array(py, &v)?))
    }
    match points.as_array().ncols() {
        1 => evaluate::<1>(py, &spec, &points, t, &still),
        2 => evaluate::<2>(py, &spec, &points, t, &still),
        n => Err(PyValueError::new_err(format!(
            "`points` must have 1 or 2 columns, got {n}"
        ))),
    }
}
