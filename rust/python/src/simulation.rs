//! `CoreSimulation`: one Python class over the four `Simulation<R, D>` instantiations.

use std::time::{Duration, Instant};

use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use shallowsph_core::{
    Checkpoint, Config, CornerRule, Domain, Formulation, InitialState, KernelKind, Layer, Layers,
    MorrisMonaghan, PressureForm, Profile, Real, Side, Simulation, SmoothingLength, State, Vector,
    ViscosityKind,
};

use crate::convert::{scalar_array, scalars, vector_array, vectors};
use crate::errors::to_py;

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
}

fn side(name: &str, value: &str) -> PyResult<Side> {
    match value {
        "wall" => Ok(Side::Wall),
        "periodic" => Ok(Side::Periodic),
        other => Err(PyValueError::new_err(format!(
            "`boundaries['{name}']` must be 'wall' or 'periodic', got {other:?}"
        ))),
    }
}

/// Numerical options as passed from Python.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct Options {
    kernel: String,
    smoothing: f64,
    cfl: f64,
    gravity: f64,
    formulation: String,
    smoothing_length: String,
    pressure: String,
    viscosity: String,
    alpha: f64,
    switch: Option<String>,
    alpha_min: f64,
    alpha_max: f64,
    switch_decay: f64,
    threads: Option<usize>,
    rollback: bool,
}

/// One absorbing layer as passed from Python (`shallowsph.layers` prepares it).
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct LayerSpec {
    axis: usize,
    high: bool,
    inner: f64,
    width: f64,
    profile: String,
    order: f64,
    sigma_max: f64,
    c: f64,
    depth_out: f64,
    velocity_out: Vec<f64>,
    damp: String,
}

fn layer<R: Real, const D: usize>(spec: &LayerSpec) -> PyResult<Layer<R, D>> {
    let name = shallowsph_core::boundary::SIDE_NAMES[spec.axis][spec.high as usize];
    let profile = match spec.profile.as_str() {
        "constant" => Profile::Constant {
            sigma_max: R::of(spec.sigma_max),
        },
        "polynomial" => Profile::Polynomial {
            order: R::of(spec.order),
            sigma_max: R::of(spec.sigma_max),
        },
        "hyperbolic" => Profile::Hyperbolic { c: R::of(spec.c) },
        "shifted_hyperbolic" => Profile::ShiftedHyperbolic { c: R::of(spec.c) },
        other => {
            return Err(PyValueError::new_err(format!(
                "`boundaries['{name}'].profile` must be 'constant', 'polynomial', 'hyperbolic' \
                 or 'shifted_hyperbolic', got {other:?}"
            )))
        }
    };
    let (damp_depth, damp_velocity) = match spec.damp.as_str() {
        "both" => (true, true),
        "depth" => (true, false),
        "velocity" => (false, true),
        other => {
            return Err(PyValueError::new_err(format!(
                "`boundaries['{name}'].damp` must be 'both', 'depth' or 'velocity', got {other:?}"
            )))
        }
    };
    if spec.velocity_out.len() != D {
        return Err(PyValueError::new_err(format!(
            "`boundaries['{name}'].velocity_out` must have {D} components"
        )));
    }
    Ok(Layer {
        axis: spec.axis,
        high: spec.high,
        inner: R::of(spec.inner),
        width: R::of(spec.width),
        profile,
        depth_out: R::of(spec.depth_out),
        velocity_out: Vector::<R, D>::from_fn(|a, _| R::of(spec.velocity_out[a])),
        damp_depth,
        damp_velocity,
    })
}

fn config<R: Real>(o: &Options) -> PyResult<Config<R>> {
    let kernel = KernelKind::from_name(&o.kernel).ok_or_else(|| {
        PyValueError::new_err(format!(
            "`kernel` must be 'cubic_spline', 'wendland_c2' or 'wendland_c4', got {:?}",
            o.kernel
        ))
    })?;
    let pressure = match o.pressure.as_str() {
        "symmetric" => PressureForm::Symmetric,
        "difference" => PressureForm::Difference,
        other => {
            return Err(PyValueError::new_err(format!(
                "`pressure` must be 'symmetric' or 'difference', got {other:?}"
            )))
        }
    };
    let formulation = match o.formulation.as_str() {
        "summation" => Formulation::Summation(match o.smoothing_length.as_str() {
            "variable" => SmoothingLength::Variable,
            "fixed" => SmoothingLength::Fixed(pressure),
            other => {
                return Err(PyValueError::new_err(format!(
                    "`smoothing_length` must be 'variable' or 'fixed', got {other:?}"
                )))
            }
        }),
        "continuity" => Formulation::Continuity(pressure),
        other => {
            return Err(PyValueError::new_err(format!(
                "`formulation` must be 'summation' or 'continuity', got {other:?}"
            )))
        }
    };
    let viscosity = match o.viscosity.as_str() {
        "none" => ViscosityKind::None,
        "monaghan" => ViscosityKind::Monaghan,
        "lax_friedrichs" => ViscosityKind::LaxFriedrichs,
        other => {
            return Err(PyValueError::new_err(format!(
                "`viscosity` must be 'monaghan', 'lax_friedrichs' or 'none', got {other:?}"
            )))
        }
    };
    let switch = match o.switch.as_deref() {
        None => None,
        Some("morris_monaghan") => Some(MorrisMonaghan {
            alpha_min: R::of(o.alpha_min),
            alpha_max: R::of(o.alpha_max),
            decay: R::of(o.switch_decay),
        }),
        Some(other) => {
            return Err(PyValueError::new_err(format!(
                "`switch` must be 'morris_monaghan' or None, got {other:?}"
            )))
        }
    };
    Ok(Config {
        kernel,
        smoothing: R::of(o.smoothing),
        cfl: R::of(o.cfl),
        gravity: R::of(o.gravity),
        formulation,
        viscosity,
        alpha: R::of(o.alpha),
        switch,
        threads: o.threads,
        rollback: o.rollback,
    })
}

#[allow(clippy::too_many_arguments)]
fn build<R: Real, const D: usize>(
    lo: &[f64],
    hi: &[f64],
    sides: &[(String, String)],
    position: &PyReadonlyArray2<'_, f64>,
    velocity: &PyReadonlyArray2<'_, f64>,
    depth: &PyReadonlyArray1<'_, f64>,
    area: &PyReadonlyArray1<'_, f64>,
    options: &Options,
    absorbing: &Absorbing,
) -> PyResult<Simulation<R, D>> {
    let (domain, layers) = domain_and_layers::<R, D>(lo, hi, sides, absorbing)?;
    let position = vectors::<R, D>("position", position)?;
    let n = position.len();
    let initial = InitialState {
        velocity: vectors::<R, D>("velocity", velocity)?,
        depth: scalars("depth", depth, n)?,
        area: scalars("area", area, n)?,
        position,
    };
    Simulation::with_layers(domain, initial, config(options)?, layers).map_err(to_py)
}

type DomainAndLayers<R, const D: usize> = (Domain<R, D>, Option<Layers<R, D>>);

fn domain_and_layers<R: Real, const D: usize>(
    lo: &[f64],
    hi: &[f64],
    sides: &[(String, String)],
    absorbing: &Absorbing,
) -> PyResult<DomainAndLayers<R, D>> {
    let names = shallowsph_core::boundary::SIDE_NAMES;
    let mut kinds = [[Side::Wall; 2]; D];
    for (a, kind) in kinds.iter_mut().enumerate() {
        for s in 0..2 {
            kind[s] = side(names[a][s], &sides[2 * a + s].1)?;
        }
    }
    let domain = Domain {
        lo: Vector::<R, D>::from_fn(|a, _| R::of(lo[a])),
        hi: Vector::<R, D>::from_fn(|a, _| R::of(hi[a])),
        sides: kinds,
    };
    let layers = match absorbing {
        None => None,
        Some((specs, corners, lo, hi, split, tangential)) => Some(Layers {
            split: *split,
            tangential: R::of(*tangential),
            layers: specs.iter().map(layer::<R, D>).collect::<PyResult<_>>()?,
            corners: match corners.as_str() {
                "sum" => CornerRule::Sum,
                "max" => CornerRule::Max,
                other => {
                    return Err(PyValueError::new_err(format!(
                        "`corners` must be 'sum' or 'max', got {other:?}"
                    )))
                }
            },
            lo: Vector::<R, D>::from_fn(|a, _| R::of(lo[a])),
            hi: Vector::<R, D>::from_fn(|a, _| R::of(hi[a])),
        }),
    };
    Ok((domain, layers))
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

fn array_vectors<'py, R: Real + numpy::Element, const D: usize>(
    data: &Bound<'py, PyDict>,
    key: &str,
) -> PyResult<Vec<Vector<R, D>>> {
    let a: PyReadonlyArray2<'py, R> = get(data, key)?;
    let view = a.as_array();
    if view.ncols() != D && view.nrows() > 0 {
        return Err(PyValueError::new_err(format!(
            "checkpoint field {key:?} has {} columns, expected {D}",
            view.ncols()
        )));
    }
    Ok(view
        .rows()
        .into_iter()
        .map(|row| Vector::<R, D>::from_fn(|a, _| row[a]))
        .collect())
}

fn array_scalars<'py, R: Real + numpy::Element>(
    data: &Bound<'py, PyDict>,
    key: &str,
) -> PyResult<Vec<R>> {
    let a: PyReadonlyArray1<'py, R> = get(data, key)?;
    Ok(a.as_array().to_vec())
}

fn restore<'py, R: Real + numpy::Element, const D: usize>(
    lo: &[f64],
    hi: &[f64],
    sides: &[(String, String)],
    options: &Options,
    absorbing: &Absorbing,
    data: &Bound<'py, PyDict>,
) -> PyResult<Simulation<R, D>> {
    let (domain, layers) = domain_and_layers::<R, D>(lo, hi, sides, absorbing)?;
    let state = State {
        x: array_vectors(data, "x")?,
        v: array_vectors(data, "v")?,
        depth: array_scalars(data, "depth")?,
        mass: array_scalars(data, "mass")?,
        h: array_scalars(data, "h")?,
        alpha: array_scalars(data, "alpha")?,
        accel: array_vectors(data, "accel")?,
        ddepth: array_scalars(data, "ddepth")?,
        div_v: array_scalars(data, "div_v")?,
        depth_parts: array_vectors(data, "depth_parts")?,
    };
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
    };
    Simulation::restore(domain, config(options)?, layers, checkpoint).map_err(to_py)
}

fn checkpoint_dict<'py, R: Real + numpy::Element, const D: usize>(
    py: Python<'py>,
    sim: &Simulation<R, D>,
) -> PyResult<Bound<'py, PyDict>> {
    let c = sim.checkpoint();
    let out = PyDict::new(py);
    let st = &c.state;
    let vectors2 = |v: &[Vector<R, D>]| -> PyResult<Bound<'py, PyAny>> {
        if v.is_empty() {
            Ok(numpy::PyArray2::<R>::zeros(py, [0, D], false).into_any())
        } else {
            vector_array(py, v)
        }
    };
    out.set_item("x", vectors2(&st.x)?)?;
    out.set_item("v", vectors2(&st.v)?)?;
    out.set_item("accel", vectors2(&st.accel)?)?;
    out.set_item("depth_parts", vectors2(&st.depth_parts)?)?;
    for (key, v) in [
        ("depth", &st.depth),
        ("mass", &st.mass),
        ("h", &st.h),
        ("alpha", &st.alpha),
        ("ddepth", &st.ddepth),
        ("div_v", &st.div_v),
    ] {
        out.set_item(key, scalar_array(py, v))?;
    }
    out.set_item("inside", numpy::PyArray1::from_vec(py, c.inside.clone()))?;
    out.set_item("time", c.time)?;
    out.set_item("steps", c.steps)?;
    out.set_item("dt_next", c.dt_next.to_f64())?;
    out.set_item("volume_sink", c.volume_sink)?;
    out.set_item("volume_exchanged", c.volume_exchanged)?;
    Ok(out)
}

/// Layers, corner rule and the physical domain's corners, or `None` without layers.
type Absorbing = Option<(Vec<LayerSpec>, String, Vec<f64>, Vec<f64>, bool, f64)>;

#[pymethods]
impl CoreSimulation {
    /// Builds a simulation. `sides` lists (name, kind) for x-, x+, y-, y+ in that order.
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (lo, hi, sides, position, velocity, depth, area, precision, options, absorbing=None))]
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
        options: Options,
        absorbing: Absorbing,
    ) -> PyResult<Self> {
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
        let args = (&lo[..], &hi[..], &sides[..]);
        let inner = match (precision, dim) {
            ("float64", 1) => Inner::F64D1(build(
                args.0, args.1, args.2, p, v, d, s, &options, &absorbing,
            )?),
            ("float64", 2) => Inner::F64D2(build(
                args.0, args.1, args.2, p, v, d, s, &options, &absorbing,
            )?),
            ("float32", 1) => Inner::F32D1(build(
                args.0, args.1, args.2, p, v, d, s, &options, &absorbing,
            )?),
            ("float32", 2) => Inner::F32D2(build(
                args.0, args.1, args.2, p, v, d, s, &options, &absorbing,
            )?),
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
        Ok(Self { inner })
    }

    /// Resumes a run from a `checkpoint()` dict.
    #[staticmethod]
    #[pyo3(signature = (lo, hi, sides, precision, options, absorbing, data))]
    fn restore(
        lo: Vec<f64>,
        hi: Vec<f64>,
        sides: Vec<(String, String)>,
        precision: &str,
        options: Options,
        absorbing: Absorbing,
        data: &Bound<'_, PyDict>,
    ) -> PyResult<Self> {
        let args = (&lo[..], &hi[..], &sides[..]);
        let inner = match (precision, lo.len()) {
            ("float64", 1) => Inner::F64D1(restore(args.0, args.1, args.2, &options, &absorbing, data)?),
            ("float64", 2) => Inner::F64D2(restore(args.0, args.1, args.2, &options, &absorbing, data)?),
            ("float32", 1) => Inner::F32D1(restore(args.0, args.1, args.2, &options, &absorbing, data)?),
            ("float32", 2) => Inner::F32D2(restore(args.0, args.1, args.2, &options, &absorbing, data)?),
            (p, d) => {
                return Err(PyValueError::new_err(format!(
                    "checkpoint has precision {p:?} and dimension {d}; expected float64/float32 and 1/2"
                )))
            }
        };
        Ok(Self { inner })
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
        let limit = seconds.map(|s| Instant::now() + Duration::from_secs_f64(s.max(0.0)));
        let start_steps = dispatch!(&self.inner, sim, sim.steps());
        loop {
            let chunk_end = Instant::now() + CHUNK;
            let deadline = limit.map_or(chunk_end, |l| l.min(chunk_end));
            let left = steps.map(|n| {
                (start_steps + n).saturating_sub(dispatch!(&self.inner, sim, sim.steps()))
            });
            let done = dispatch!(&mut self.inner, sim, {
                py.detach(|| {
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        sim.advance_limited(until, Some(deadline), left)
                    }))
                })
            })
            .map_err(|panic| {
                let what = panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                crate::errors::ShallowSphError::new_err(format!(
                    "internal error in the solver (please report it): {what}; the simulation's \
                     state may be inconsistent, restart from a checkpoint"
                ))
            })?
            .map_err(to_py)?;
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
            out.set_item("alpha", scalar_array(py, &st.alpha))?;
            let in_layer: Vec<bool> = sim.in_domain().iter().map(|inside| !inside).collect();
            out.set_item("in_layer", numpy::PyArray1::from_vec(py, in_layer))?;
        });
        Ok(out)
    }

    /// Depth (M,) [m] and velocity (M, dim) [m/s] interpolated at `points` (M, dim) [m].
    fn interpolate<'py>(
        &self,
        py: Python<'py>,
        points: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        dispatch!(&self.inner, sim, {
            let p = vectors("points", &points)?;
            let values = py.detach(|| sim.interpolate(&p));
            let depth: Vec<_> = values.iter().map(|v| v.0).collect();
            let velocity: Vec<_> = values.iter().map(|v| v.1).collect();
            Ok((scalar_array(py, &depth), vector_array(py, &velocity)?))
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
