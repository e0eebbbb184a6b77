//! A simulation: particles, the terms its scene needs, and leapfrog time stepping.

use std::time::Instant;

use rayon::prelude::*;

use crate::absorbing::Layers;
use crate::boundary::{mirrored, Domain, Ghosts, Side};
use crate::equations::forces;
use crate::equations::viscosity::{LaxFriedrichs, Monaghan, NoViscosity, Viscosity};
use crate::equations::{depth, Cloud};
use crate::error::{Error, Result};
use crate::integrator;
use crate::kernel::{Kernel, SUPPORT};
use crate::math::{heap_bytes, par_copy, root_dim, Real, Vector};
use crate::neighbors::CellGrid;
use crate::scene::{Config, Formulation, InitialState, SmoothingLength, ViscosityKind};

/// Per-particle state in the order the particles were given (struct of arrays).
#[derive(Debug)]
pub struct State<R: Real, const D: usize> {
    /// Position [m].
    pub x: Vec<Vector<R, D>>,
    /// Velocity [m/s].
    pub v: Vec<Vector<R, D>>,
    /// Water depth A [m].
    pub depth: Vec<R>,
    /// Water volume m [m^(D+1)].
    pub mass: Vec<R>,
    /// Smoothing length h [m].
    pub h: Vec<R>,
    /// Artificial viscosity coefficient.
    pub alpha: Vec<R>,
    /// dv/dt [m/s^2] at the current time.
    pub accel: Vec<Vector<R, D>>,
    /// dA/dt [m/s] at the current time (evolved-depth formulation).
    pub ddepth: Vec<R>,
    /// div v [1/s] at the current time.
    pub div_v: Vec<R>,
    /// Depth parts of the split-field layers (empty otherwise): sum_a parts[a] = depth.
    pub depth_parts: Vec<Vector<R, D>>,
}

impl<R: Real, const D: usize> State<R, D> {
    /// Heap bytes held.
    pub fn memory_bytes(&self) -> usize {
        heap_bytes(&self.x)
            + heap_bytes(&self.v)
            + heap_bytes(&self.depth)
            + heap_bytes(&self.mass)
            + heap_bytes(&self.h)
            + heap_bytes(&self.alpha)
            + heap_bytes(&self.accel)
            + heap_bytes(&self.ddepth)
            + heap_bytes(&self.div_v)
            + heap_bytes(&self.depth_parts)
    }
}

/// Written out so that `clone_from` reuses every column's allocation: the derived one would
/// build a whole new state and drop the old, a transient copy every step (96 B/particle in 2D).
impl<R: Real, const D: usize> Clone for State<R, D> {
    fn clone(&self) -> Self {
        Self {
            x: self.x.clone(),
            v: self.v.clone(),
            depth: self.depth.clone(),
            mass: self.mass.clone(),
            h: self.h.clone(),
            alpha: self.alpha.clone(),
            accel: self.accel.clone(),
            ddepth: self.ddepth.clone(),
            div_v: self.div_v.clone(),
            depth_parts: self.depth_parts.clone(),
        }
    }

    fn clone_from(&mut self, source: &Self) {
        par_copy(&mut self.x, &source.x);
        par_copy(&mut self.v, &source.v);
        par_copy(&mut self.depth, &source.depth);
        par_copy(&mut self.mass, &source.mass);
        par_copy(&mut self.h, &source.h);
        par_copy(&mut self.alpha, &source.alpha);
        par_copy(&mut self.accel, &source.accel);
        par_copy(&mut self.ddepth, &source.ddepth);
        par_copy(&mut self.div_v, &source.div_v);
        par_copy(&mut self.depth_parts, &source.depth_parts);
    }
}

/// Totals over the particles, accumulated in `f64` in particle order.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostics<const D: usize> {
    /// Total water volume sum_i m_i [m^(D+1)].
    pub volume: f64,
    /// Total momentum sum_i m_i v_i [m^(D+2)/s] (per unit water density).
    pub momentum: [f64; D],
    /// Kinetic energy sum_i m_i |v_i|^2 / 2 [m^(D+3)/s^2] (per unit water density).
    pub kinetic: f64,
    /// Potential energy sum_i m_i g A_i / 2 [m^(D+3)/s^2] (per unit water density).
    pub potential: f64,
    /// Net water volume the layers' sinks added since t = 0 [m^(D+1)].
    pub volume_sink: f64,
    /// Net water volume that entered the physical domain from the layers since t = 0.
    pub volume_exchanged: f64,
}

/// Everything a run needs to continue bitwise identically: the particle state, the clock and
/// the water budget. [`Simulation::checkpoint`] takes one, [`Simulation::restore`] resumes it.
#[derive(Clone, Debug)]
pub struct Checkpoint<R: Real, const D: usize> {
    /// Particle state, rates included.
    pub state: State<R, D>,
    /// Simulated time [s].
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// The step the next step will take [s].
    pub dt_next: R,
    /// Which particles are in the physical domain (empty without layers).
    pub inside: Vec<bool>,
    /// Volume the layers' sinks added [m^(D+1)].
    pub volume_sink: f64,
    /// Volume that entered the physical domain from the layers [m^(D+1)].
    pub volume_exchanged: f64,
}

/// A running simulation in `D` dimensions at precision `R`.
pub struct Simulation<R: Real, const D: usize> {
    domain: Domain<R, D>,
    config: Config<R>,
    kernel: Kernel<R, D>,
    state: State<R, D>,
    time: f64,
    steps: u64,
    dt_next: R,
    pool: std::sync::Arc<rayon::ThreadPool>,
    // Scratch reused every step.
    v_eval: Vec<Vector<R, D>>,
    ghosts: Ghosts<R, D>,
    order: Vec<u32>,
    slot: Vec<u32>,
    /// Each particle's grad-h factor (summation) or first moment M1 (continuity), in particle
    /// order, on its way to the cloud.
    omega: Vec<R>,
    cloud: Cloud<R, D>,
    grid: CellGrid<R, D>,
    // Absorbing layers and their water budget (absent: no cost).
    layers: Option<Layers<R, D>>,
    inside: Vec<bool>,
    volume_sink: f64,
    volume_exchanged: f64,
    /// The state before the current step, restored if the step diverges.
    last_good: Option<Checkpoint<R, D>>,
}

/// How far the mass calibration may scale a particle's water volume, either way.
const MASS_CALIBRATION_LIMIT: f64 = 1.1;

/// A summation depth further than this (relative) from its target has no smoothing length.
const UNSOLVED_RESIDUAL: f64 = 1e-3;

/// Headroom of the neighbour grid over the largest support when h can grow (summation).
const GRID_HEADROOM: f64 = 1.25;

impl<R: Real, const D: usize> Simulation<R, D> {
    /// Builds a simulation from initial particles; computes the initial depths and rates.
    pub fn new(
        domain: Domain<R, D>,
        initial: InitialState<R, D>,
        config: Config<R>,
    ) -> Result<Self> {
        Self::with_layers(domain, initial, config, None)
    }

    /// As [`Simulation::new`], with absorbing layers inside `domain` (the computational box,
    /// whose sides at the layers' outer edges are walls).
    pub fn with_layers(
        domain: Domain<R, D>,
        initial: InitialState<R, D>,
        config: Config<R>,
        layers: Option<Layers<R, D>>,
    ) -> Result<Self> {
        let mut sim = Self::with_layers_unevaluated(domain, initial, config, layers)?;
        let pool = sim.pool.clone();
        pool.install(|| -> Result<()> {
            match sim.config.formulation {
                Formulation::Summation(_) => {
                    sim.calibrate_masses()?;
                    sim.evaluate(None)?;
                }
                Formulation::Continuity(_) => sim.evaluate_continuity(None)?,
            }
            sim.check_state()
        })?;
        Ok(sim)
    }

    /// Validates and allocates, without computing depths or rates.
    fn with_layers_unevaluated(
        domain: Domain<R, D>,
        initial: InitialState<R, D>,
        config: Config<R>,
        layers: Option<Layers<R, D>>,
    ) -> Result<Self> {
        domain.validate()?;
        if let Some(l) = &layers {
            l.validate()?;
        }
        initial.validate()?;
        config.validate()?;
        for (i, x) in initial.position.iter().enumerate() {
            if (0..D).any(|a| x[a] < domain.lo[a] || x[a] > domain.hi[a]) {
                return Err(Error::invalid(
                    "position",
                    format!(
                        "particle {i} at {:?} lies outside the box [lo, hi]",
                        x.as_slice()
                    ),
                ));
            }
        }
        let threads = config
            .threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| {
                Error::invalid("threads", format!("cannot start {threads} threads: {e}"))
            })?;
        let pool = std::sync::Arc::new(pool);
        let n = initial.position.len();
        let mass: Vec<R> = initial
            .depth
            .iter()
            .zip(&initial.area)
            .map(|(a, s)| *a * *s)
            .collect();
        let h: Vec<R> = initial
            .area
            .iter()
            .map(|s| config.smoothing * root_dim::<R, D>(*s))
            .collect();
        let alpha0 = match config.switch {
            Some(s) => s.alpha_min,
            None => config.alpha,
        };
        let state = State {
            x: initial.position,
            v: initial.velocity,
            depth: initial.depth,
            mass,
            h,
            alpha: vec![alpha0; n],
            accel: vec![Vector::zeros(); n],
            ddepth: vec![R::zero(); n],
            div_v: vec![R::zero(); n],
            depth_parts: Vec::new(),
        };
        let grid = CellGrid::new(domain.lo, domain.hi, R::one(), domain.periodic());
        let mut sim = Self {
            kernel: Kernel::new(config.kernel),
            v_eval: state.v.clone(),
            domain,
            config,
            state,
            time: 0.0,
            steps: 0,
            dt_next: R::zero(),
            pool,
            ghosts: Ghosts::default(),
            order: Vec::new(),
            slot: vec![0; n],
            omega: vec![R::one(); n],
            cloud: Cloud::default(),
            grid,
            inside: Vec::new(),
            layers,
            volume_sink: 0.0,
            volume_exchanged: 0.0,
            last_good: None,
        };
        if let Some(l) = &sim.layers {
            sim.inside = sim.state.x.iter().map(|x| l.in_domain(x)).collect();
            if l.split {
                if matches!(sim.config.formulation, Formulation::Summation(_)) {
                    return Err(Error::invalid(
                        "formulation",
                        "a split-field absorbing layer damps parts of an evolved depth; use \
                         the 'continuity' formulation, or an unsplit layer (split=False)",
                    ));
                }
                let share = R::one() / R::of(D as f64);
                sim.state.depth_parts = sim
                    .state
                    .depth
                    .iter()
                    .map(|a| Vector::from_element(*a * share))
                    .collect();
            }
        }
        Ok(sim)
    }

    /// Scales the particles' water volumes until the summation depth equals the requested
    /// initial depth at every particle. A kernel sum over a lattice is not exactly 1/dx^D
    /// (for Wendland C2 at h = 1.3 dx it is 0.25 % high), so without this still water of
    /// depth H would read slightly deeper than H.
    ///
    /// The correction is bounded to a factor [`MASS_CALIBRATION_LIMIT`] either way: it is there
    /// for the lattice's bias, and a kernel sum cannot follow a step in the depth, where an
    /// unbounded correction deconvolves the step into masses from 0.16 to 6.9 times their
    /// volume (and h up to 3.5 dx, which sizes every cell of the neighbour grid).
    fn calibrate_masses(&mut self) -> Result<()> {
        let target = self.state.depth.clone();
        let volume = self.state.mass.clone();
        let limit = R::of(MASS_CALIBRATION_LIMIT);
        let tolerance = R::of(10.0) * R::calibration_tolerance();
        for _ in 0..30 {
            self.sum_depths(R::calibration_tolerance(), None)?;
            let mut worst = R::zero();
            let st = &mut self.state;
            let columns = st.mass.iter_mut().zip(&volume);
            for ((mass, volume), (depth, wanted)) in columns.zip(st.depth.iter().zip(&target)) {
                let ratio = *wanted / *depth;
                let bounded = (*mass * ratio).max(*volume / limit).min(*volume * limit);
                worst = worst.max((bounded / *mass - R::one()).abs());
                *mass = bounded;
            }
            if worst <= tolerance {
                break;
            }
        }
        self.state.depth.copy_from_slice(&target);
        Ok(())
    }

    /// Simulated time [s].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The particle state.
    pub fn state(&self) -> &State<R, D> {
        &self.state
    }

    /// The computational box.
    pub fn domain(&self) -> &Domain<R, D> {
        &self.domain
    }

    /// The numerical options.
    pub fn config(&self) -> &Config<R> {
        &self.config
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.state.x.len()
    }

    /// Whether there are no particles (never true for a constructed simulation).
    pub fn is_empty(&self) -> bool {
        self.state.x.is_empty()
    }

    /// Heap bytes the simulation holds between steps: the state, the rollback copy, the
    /// sorted cloud, the neighbour grid and the scratch arrays.
    pub fn memory_bytes(&self) -> usize {
        let rollback = self
            .last_good
            .as_ref()
            .map_or(0, |c| c.state.memory_bytes() + heap_bytes(&c.inside));
        self.state.memory_bytes()
            + rollback
            + heap_bytes(&self.v_eval)
            + self.ghosts.memory_bytes()
            + heap_bytes(&self.order)
            + heap_bytes(&self.slot)
            + heap_bytes(&self.omega)
            + self.cloud.memory_bytes()
            + self.grid.memory_bytes()
            + heap_bytes(&self.inside)
    }

    /// The time step the next step will take (before clamping to an end time) [s].
    pub fn next_dt(&self) -> f64 {
        self.dt_next.to_f64()
    }

    /// Advances to exactly `until` [s], or returns `Ok(false)` early once `deadline` passes, so
    /// a caller can check for interrupts between chunks.
    pub fn advance(&mut self, until: f64, deadline: Option<Instant>) -> Result<bool> {
        self.advance_limited(until, deadline, None)
    }

    /// As [`Simulation::advance`], also stopping (at a step boundary, without changing the
    /// steps) after `max_steps` steps.
    pub fn advance_limited(
        &mut self,
        until: f64,
        deadline: Option<Instant>,
        max_steps: Option<u64>,
    ) -> Result<bool> {
        let stop_at = max_steps.map(|n| self.steps + n);
        if !until.is_finite() || until < self.time {
            return Err(Error::invalid(
                "until",
                format!(
                    "must be a finite time >= the current time {} s, got {until}",
                    self.time
                ),
            ));
        }
        let pool = self.pool.clone();
        pool.install(|| -> Result<bool> {
            while self.time < until {
                let remaining = until - self.time;
                let dt = integrator::clamp_to_end(self.dt_next.to_f64(), remaining);
                self.step(R::of(dt))?;
                // Land exactly on `until`, whatever the rounding of the last increments.
                self.time = if dt >= remaining {
                    until
                } else {
                    self.time + R::of(dt).to_f64()
                };
                self.steps += 1;
                if deadline.is_some_and(|d| Instant::now() >= d)
                    || stop_at.is_some_and(|n| self.steps >= n)
                {
                    return Ok(self.time >= until);
                }
            }
            Ok(true)
        })
    }

    /// The state to resume from (see [`Checkpoint`]).
    pub fn checkpoint(&self) -> Checkpoint<R, D> {
        Checkpoint {
            state: self.state.clone(),
            time: self.time,
            steps: self.steps,
            dt_next: self.dt_next,
            inside: self.inside.clone(),
            volume_sink: self.volume_sink,
            volume_exchanged: self.volume_exchanged,
        }
    }

    /// Resumes a run from `checkpoint` with the domain, options and layers it was made with;
    /// the continuation is bitwise identical to a run that never stopped.
    pub fn restore(
        domain: Domain<R, D>,
        config: Config<R>,
        layers: Option<Layers<R, D>>,
        checkpoint: Checkpoint<R, D>,
    ) -> Result<Self> {
        let st = &checkpoint.state;
        let n = st.x.len();
        let lengths = [
            st.v.len(),
            st.depth.len(),
            st.mass.len(),
            st.h.len(),
            st.alpha.len(),
            st.accel.len(),
            st.ddepth.len(),
            st.div_v.len(),
        ];
        if lengths.iter().any(|&l| l != n) {
            return Err(Error::invalid(
                "checkpoint",
                "its particle arrays have different lengths",
            ));
        }
        let initial = InitialState {
            position: st.x.clone(),
            velocity: st.v.clone(),
            depth: st.depth.clone(),
            area: st
                .mass
                .iter()
                .zip(&st.depth)
                .map(|(m, a)| *m / *a)
                .collect(),
        };
        if layers.as_ref().is_some_and(|l| l.split) && st.depth_parts.len() != n {
            return Err(Error::invalid(
                "checkpoint",
                "the split layers' depth parts are missing",
            ));
        }
        if layers.is_some() && checkpoint.inside.len() != n {
            return Err(Error::invalid(
                "checkpoint",
                "the layers' domain flags are missing",
            ));
        }
        let mut sim = Self::with_layers_unevaluated(domain, initial, config, layers)?;
        sim.resume(checkpoint)?;
        Ok(sim)
    }

    /// Puts the state, clock and budget of `checkpoint` in place, and the cloud that
    /// interpolation reads.
    fn resume(&mut self, checkpoint: Checkpoint<R, D>) -> Result<()> {
        self.state = checkpoint.state;
        self.time = checkpoint.time;
        self.steps = checkpoint.steps;
        self.dt_next = checkpoint.dt_next;
        self.inside = checkpoint.inside;
        self.volume_sink = checkpoint.volume_sink;
        self.volume_exchanged = checkpoint.volume_exchanged;
        self.rebuild_cloud()
    }

    /// Rebuilds the sorted cloud at the current state (for interpolation), leaving the state
    /// as it is.
    fn rebuild_cloud(&mut self) -> Result<()> {
        self.v_eval.clone_from(&self.state.v);
        let hmax = self
            .state
            .h
            .iter()
            .cloned()
            .fold(R::zero(), |a, b| a.max(b));
        let headroom = self.grid_headroom();
        let pool = self.pool.clone();
        pool.install(|| self.build_cloud(R::of(SUPPORT) * hmax * R::of(headroom)))
    }

    /// One leapfrog step that leaves the state as it was if the step diverges.
    fn step(&mut self, dt: R) -> Result<()> {
        if !self.config.rollback {
            return self.leapfrog(dt);
        }
        match &mut self.last_good {
            // Reuse the allocations of the previous copy.
            Some(saved) => {
                saved.state.clone_from(&self.state);
                par_copy(&mut saved.inside, &self.inside);
                saved.time = self.time;
                saved.steps = self.steps;
                saved.dt_next = self.dt_next;
                saved.volume_sink = self.volume_sink;
                saved.volume_exchanged = self.volume_exchanged;
            }
            None => self.last_good = Some(self.checkpoint()),
        }
        let result = self.leapfrog(dt);
        if result.is_err() {
            let saved = self.last_good.take().expect("saved above");
            self.resume(saved)?;
        }
        result
    }

    /// One leapfrog kick-drift-kick step of length `dt`.
    ///
    /// With absorbing layers the sink is folded in as an integrating factor: for a constant
    /// sigma, (eta, v) e^{sigma t} obey the undamped equations, so the leapfrog of those is
    /// exact in its damping. In the original variables that places half a sink on the velocity
    /// after the first kick and half before the second, and half on the depth before its
    /// drift and half after, all before the forces are evaluated, so the forces see the layer
    /// as the sink leaves it (docs/absorbing-layers.md, "Time stepping").
    fn leapfrog(&mut self, dt: R) -> Result<()> {
        let half = R::of(0.5) * dt;
        let continuity = matches!(self.config.formulation, Formulation::Continuity(_));
        if self.layers.is_none() {
            let (domain, st) = (&self.domain, &mut self.state);
            st.x.par_iter_mut()
                .zip(st.v.par_iter_mut())
                .zip(st.accel.par_iter())
                .for_each(|((x, v), a)| {
                    integrator::kick_drift(x, v, a, dt);
                    domain.enforce(x, &mut [v]);
                });
        } else {
            let st = &mut self.state;
            st.v.par_iter_mut()
                .zip(st.accel.par_iter())
                .for_each(|(v, a)| *v += *a * half);
            self.absorb_velocity(half);
            // The summation's depth follows its volumes, re-summed after the drift: both
            // halves of its depth sink act here.
            self.absorb_depth(if continuity { half } else { dt });
            let (domain, st) = (&self.domain, &mut self.state);
            st.x.par_iter_mut()
                .zip(st.v.par_iter_mut())
                .for_each(|(x, v)| {
                    *x += *v * dt;
                    domain.enforce(x, &mut [v]);
                });
        }
        if continuity {
            // The continuity equation takes the half-step velocity (see `evaluate_continuity`).
            par_copy(&mut self.v_eval, &self.state.v);
            self.evaluate_continuity(Some(dt))?;
        } else {
            self.absorb_velocity(half);
            self.predict_velocity(half);
            self.evaluate(Some(dt))?;
        }
        let st = &mut self.state;
        st.v.par_iter_mut()
            .zip(st.accel.par_iter())
            .for_each(|(v, a)| *v += *a * half);
        if let Some(switch) = self.config.switch {
            let g = self.config.gravity;
            st.alpha
                .par_iter_mut()
                .zip(st.div_v.par_iter())
                .zip(st.h.par_iter().zip(st.depth.par_iter()))
                .for_each(|((alpha, div_v), (h, depth))| {
                    *alpha = switch.advance(*alpha, *div_v, *h, (g * *depth).sqrt(), dt);
                });
        }
        if self.layers.is_some() {
            self.track_crossings();
        }
        self.check_state()
    }

    /// The predicted v^{n+1} = v^{n+1/2} + dt/2 a^n the forces' viscosity sees, into `v_eval`.
    fn predict_velocity(&mut self, half: R) {
        let st = &self.state;
        self.v_eval
            .par_iter_mut()
            .zip(st.v.par_iter().zip(st.accel.par_iter()))
            .for_each(|(ve, (v, a))| *ve = *v + *a * half);
    }

    /// The layers' sink over `dt` on the depth, integrated exactly; a particle keeps its area,
    /// so its water volume follows its depth. Adds the volume the sink changed to the budget,
    /// summed in particle order.
    fn absorb_depth(&mut self, dt: R) {
        let Some(layers) = &self.layers else { return };
        let st = &mut self.state;
        let fields =
            st.x.par_iter()
                .zip(st.depth.par_iter_mut())
                .zip(st.mass.par_iter_mut());
        let sink: Vec<f64> = if layers.split {
            fields
                .zip(st.depth_parts.par_iter_mut())
                .map(|(((x, depth), mass), q)| {
                    let old = *mass;
                    *mass = layers.apply_depth(x, depth, Some(q), old, dt);
                    mass.to_f64() - old.to_f64()
                })
                .collect()
        } else {
            fields
                .map(|((x, depth), mass)| {
                    let old = *mass;
                    *mass = layers.apply_depth(x, depth, None, old, dt);
                    mass.to_f64() - old.to_f64()
                })
                .collect()
        };
        self.volume_sink += sink.iter().sum::<f64>();
    }

    /// The layers' sink over `dt` on the velocity, integrated exactly.
    fn absorb_velocity(&mut self, dt: R) {
        let Some(layers) = &self.layers else { return };
        let st = &mut self.state;
        st.x.par_iter()
            .zip(st.v.par_iter_mut())
            .for_each(|(x, v)| layers.apply_velocity(x, v, dt));
    }

    /// Water carried across the physical domain's edges by particles this step.
    fn track_crossings(&mut self) {
        let Some(layers) = &self.layers else { return };
        let st = &self.state;
        let crossed: Vec<f64> =
            st.x.par_iter()
                .zip(st.mass.par_iter())
                .zip(self.inside.par_iter_mut())
                .map(|((x, mass), inside)| {
                    let now_inside = layers.in_domain(x);
                    let volume = match (*inside, now_inside) {
                        (false, true) => mass.to_f64(),
                        (true, false) => -mass.to_f64(),
                        _ => 0.0,
                    };
                    *inside = now_inside;
                    volume
                })
                .collect();
        self.volume_exchanged += crossed.iter().sum::<f64>();
    }

    /// Which particles are in the physical domain (all, without layers).
    pub fn in_domain(&self) -> Vec<bool> {
        match &self.layers {
            Some(_) => self.inside.clone(),
            None => vec![true; self.len()],
        }
    }

    /// Refuses a state with a non-finite value or a non-positive depth.
    fn check_state(&self) -> Result<()> {
        let st = &self.state;
        let good_depth = |i: usize| st.depth[i] > R::zero() && st.depth[i].is_finite();
        let finite = |v: &Vector<R, D>| v.iter().all(|c| c.is_finite());
        let bad = (0..st.x.len())
            .into_par_iter()
            .find_first(|&i| !(good_depth(i) && finite(&st.x[i]) && finite(&st.v[i])));
        if let Some(i) = bad {
            let (quantity, value) = if !good_depth(i) {
                ("depth", st.depth[i].to_f64())
            } else if !finite(&st.x[i]) {
                ("position", f64::NAN)
            } else {
                ("velocity", f64::NAN)
            };
            return Err(Error::Diverged {
                step: self.steps + 1,
                time: self.time,
                particle: i,
                quantity,
                value,
            });
        }
        Ok(())
    }

    /// Summation formulation: rebuilds ghosts and the sorted cloud at the current positions,
    /// solves every particle's depth and smoothing length, and computes its rates.
    fn evaluate(&mut self, predict: Option<R>) -> Result<()> {
        self.sum_depths(R::newton_tolerance(), predict)?;
        self.compute_forces();
        Ok(())
    }

    /// Builds the cloud and solves every particle's summation depth and h, growing the grid's
    /// cells when some h outgrows them (a strong expansion).
    fn sum_depths(&mut self, tolerance: R, predict: Option<R>) -> Result<()> {
        let hmax = self
            .state
            .h
            .par_iter()
            .cloned()
            .reduce(R::zero, |a, b| a.max(b));
        let mut headroom = R::of(self.grid_headroom());
        let mut predict = predict;
        loop {
            self.build_cloud(R::of(SUPPORT) * hmax * headroom)?;
            if self.solve_depths(tolerance, predict)? {
                return Ok(());
            }
            headroom *= R::of(1.5);
            // The state's h is the last solve's now, the better start for the next.
            predict = None;
        }
    }

    /// How much wider than the largest support the neighbour grid is built: room for h to grow
    /// with a variable smoothing length, none otherwise.
    fn grid_headroom(&self) -> f64 {
        match self.config.formulation {
            Formulation::Summation(SmoothingLength::Variable) => GRID_HEADROOM,
            _ => 1.0,
        }
    }

    /// Evolved-depth formulation. The depth-velocity pair is integrated like Stormer-Verlet:
    /// the continuity equation is evaluated with the half-step velocity v^{n+1/2} and drifts
    /// the depth, A^{n+1} = A^n + dt dA/dt(x^{n+1}, v^{n+1/2}), before the forces are
    /// evaluated at A^{n+1}. This takes two neighbour passes, but it is neutral for waves;
    /// the one-pass alternative (forces and continuity both from predicted values, then a
    /// trapezoidal correction) amplifies a wave of frequency w by (w dt)^4 / 8 per step, which
    /// grew grid-scale noise 39-fold in 120 s of a 1D box under the difference pressure form.
    /// With `step = Some(dt)` the depth is advanced (and the layers' depth sink applied);
    /// with `None` (t = 0, restarts) only the rates are computed.
    fn evaluate_continuity(&mut self, step: Option<R>) -> Result<()> {
        let hmax = self
            .state
            .h
            .par_iter()
            .cloned()
            .reduce(R::zero, |a, b| a.max(b));
        self.build_cloud(R::of(SUPPORT) * hmax)?;
        let (cloud, grid, kernel) = (&self.cloud, &self.grid, &self.kernel);
        // The rates read only the cloud, so each particle's state takes its own as it comes.
        let (advance, dt) = (step.is_some(), step.unwrap_or(R::zero()));
        let st = &mut self.state;
        let rates = st
            .div_v
            .par_iter_mut()
            .zip(st.ddepth.par_iter_mut())
            .zip(st.depth.par_iter_mut())
            .zip(self.omega.par_iter_mut().zip(self.slot.par_iter()));
        let rate = |k: u32| forces::continuity_rate(k as usize, cloud, grid, kernel);
        if st.depth_parts.is_empty() {
            rates.for_each(|(((div_v, ddepth), depth), (omega, &k))| {
                let r = rate(k);
                (*div_v, *ddepth, *omega) = (r.div_v, r.ddepth, r.moment);
                if advance {
                    *depth += dt * r.ddepth;
                }
            });
        } else {
            rates.zip(st.depth_parts.par_iter_mut()).for_each(
                |((((div_v, ddepth), depth), (omega, &k)), parts)| {
                    let r = rate(k);
                    (*div_v, *ddepth, *omega) = (r.div_v, r.ddepth, r.moment);
                    if advance {
                        *depth += dt * r.ddepth;
                        *parts += r.ddepth_axis * dt;
                    }
                },
            );
        }
        if step.is_some() {
            let half = R::of(0.5) * dt;
            self.absorb_depth(half);
            self.absorb_velocity(half);
            self.predict_velocity(half);
        }
        // Pass 2 sees the new depths, masses and velocities, and each particle's moment M1.
        let (st, v_eval, moment) = (&self.state, &self.v_eval, &self.omega);
        let c = &mut self.cloud;
        c.depth
            .par_iter_mut()
            .zip(c.mass.par_iter_mut())
            .zip(c.omega.par_iter_mut())
            .zip(c.v.par_iter_mut())
            .zip(c.source.par_iter().zip(c.flip.par_iter()))
            .for_each(|((((depth, mass), omega), v), (&i, &flip))| {
                let i = i as usize;
                *depth = st.depth[i];
                *mass = st.mass[i];
                *omega = moment[i];
                *v = mirrored(&v_eval[i], flip);
            });
        self.compute_forces();
        Ok(())
    }

    /// Makes the wall images and stores particles and images in grid order.
    fn build_cloud(&mut self, radius: R) -> Result<()> {
        let st = &self.state;
        let n = st.x.len();
        let extent = self.domain.extent();
        let mut lo = self.domain.lo;
        let mut hi = self.domain.hi;
        for a in 0..D {
            if self.domain.sides[a][0] == Side::Periodic {
                if extent[a] < R::of(2.0) * radius {
                    return Err(Error::invalid(
                        "lo, hi",
                        format!(
                            "periodic axis {a} is {} m long, shorter than two kernel supports \
                             ({} m); lengthen it or reduce dx",
                            extent[a],
                            R::of(2.0) * radius
                        ),
                    ));
                }
            } else {
                lo[a] -= radius;
                hi[a] += radius;
            }
        }
        // A collapsed smoothing length would ask for more cells than memory holds (an abort,
        // not an error); a sane grid has a few particles per cell.
        let cells: f64 = (0..D)
            .map(|a| ((hi[a] - lo[a]) / radius).to_f64().max(1.0))
            .product();
        if cells.is_nan() || cells > 64.0 * n as f64 + 1024.0 {
            // The radius follows the smallest support that still covers every particle's; the
            // particle to name is the one whose h set it.
            let particle = (0..n)
                .max_by(|&a, &b| {
                    st.h[a]
                        .partial_cmp(&st.h[b])
                        .unwrap_or(std::cmp::Ordering::Equal)
                })
                .unwrap_or(0);
            return Err(Error::Diverged {
                step: self.steps + 1,
                time: self.time,
                particle,
                quantity: "smoothing length",
                value: st.h[particle].to_f64(),
            });
        }
        self.grid.reshape(lo, hi, radius, self.domain.periodic());
        self.ghosts.build(&self.domain, &st.x, radius);
        self.grid
            .sort_chained(&st.x, &self.ghosts.x, &mut self.order);
        // Gather every column in grid order, in parallel: entry k is point order[k], a real
        // particle or the ghost of one.
        let (order, ghosts) = (&self.order, &self.ghosts);
        let source_of = |p: u32| -> (usize, u8) {
            let p = p as usize;
            if p < n {
                (p, 0)
            } else {
                (ghosts.source[p - n] as usize, ghosts.flip[p - n])
            }
        };
        let c = &mut self.cloud;
        let len = order.len();
        c.x.resize(len, Vector::zeros());
        c.v.resize(len, Vector::zeros());
        for column in [&mut c.depth, &mut c.mass, &mut c.h, &mut c.alpha] {
            column.resize(len, R::zero());
        }
        c.source.resize(len, 0);
        c.flip.resize(len, 0);
        // One pass writes every column of an entry (separate passes re-read the order and
        // the ghost tables once per column).
        let v_eval = &self.v_eval;
        c.x.par_iter_mut()
            .zip(c.v.par_iter_mut())
            .zip(c.depth.par_iter_mut().zip(c.mass.par_iter_mut()))
            .zip(c.h.par_iter_mut().zip(c.alpha.par_iter_mut()))
            .zip(c.source.par_iter_mut().zip(c.flip.par_iter_mut()))
            .zip(order.par_iter())
            .for_each(
                |(((((x, v), (depth, mass)), (h, alpha)), (source, flip)), &p)| {
                    let (i, f) = source_of(p);
                    *x = if (p as usize) < n {
                        st.x[i]
                    } else {
                        ghosts.x[p as usize - n]
                    };
                    *v = mirrored(&v_eval[i], f);
                    (*depth, *mass) = (st.depth[i], st.mass[i]);
                    (*h, *alpha) = (st.h[i], st.alpha[i]);
                    (*source, *flip) = (i as u32, f);
                },
            );
        c.omega.clear();
        c.omega.resize(order.len(), R::one());
        c.sound.resize(order.len(), R::zero());
        for (k, &p) in order.iter().enumerate() {
            if (p as usize) < n {
                self.slot[p as usize] = k as u32;
            }
        }
        Ok(())
    }

    /// Solves every particle's depth and h by summation to `tolerance`; false if the grid was
    /// too small. With `predict = Some(dt)` Newton starts from h advected by the last div v,
    /// h (1 + dt div v / D), which usually meets the tolerance at the first evaluation.
    fn solve_depths(&mut self, tolerance: R, predict: Option<R>) -> Result<bool> {
        if let Formulation::Summation(SmoothingLength::Fixed(_)) = self.config.formulation {
            self.sum_fixed_depths();
            return Ok(true);
        }
        let (cloud, grid, kernel) = (&self.cloud, &self.grid, &self.kernel);
        let h_max = grid.radius() / R::of(SUPPORT);
        let eta = self.config.smoothing;
        // Newton reads only the cloud, so the state can take the solutions as they come.
        let st = &mut self.state;
        // (every h within the grid, the first particle whose depth has no h) over all.
        let (within_grid, unsolved) = st
            .depth
            .par_iter_mut()
            .zip(st.h.par_iter_mut())
            .zip(self.omega.par_iter_mut())
            .zip(self.slot.par_iter().zip(st.div_v.par_iter()))
            .enumerate()
            .map(|(i, (((depth, h), omega), (&k, &div_v)))| {
                let k = k as usize;
                let guess = match predict {
                    Some(dt) => cloud.h[k] * (R::one() + dt * div_v / R::of(D as f64)),
                    None => cloud.h[k],
                };
                let s = depth::solve(k, cloud, grid, kernel, eta, guess, h_max, tolerance);
                (*depth, *h, *omega) = (s.depth, s.h, s.omega);
                // Far from any root, not merely short of the tolerance (nor of the grid).
                let unsolved = s.within_grid && s.residual > R::of(UNSOLVED_RESIDUAL);
                (s.within_grid, unsolved.then_some(i))
            })
            .reduce(
                || (true, None),
                |(wa, ua), (wb, ub)| {
                    let first = match (ua, ub) {
                        (Some(a), Some(b)) => Some(a.min(b)),
                        (a, b) => a.or(b),
                    };
                    (wa && wb, first)
                },
            );
        if !within_grid {
            return Ok(false);
        }
        if let Some(i) = unsolved {
            return Err(self.unsolved_depth(i));
        }
        let (c, omega) = (&mut self.cloud, &self.omega);
        c.depth
            .par_iter_mut()
            .zip(c.h.par_iter_mut())
            .zip(c.omega.par_iter_mut())
            .zip(c.source.par_iter())
            .for_each(|(((depth, h), om), &i)| {
                let i = i as usize;
                (*depth, *h, *om) = (st.depth[i], st.h[i], omega[i]);
            });
        Ok(true)
    }

    /// The error for a particle whose summation depth has no smoothing length: while the
    /// simulation is built (no step size yet) the options cannot work for this scene; later
    /// the run broke down there.
    fn unsolved_depth(&self, particle: usize) -> Error {
        let h = self.state.h[particle].to_f64();
        if self.dt_next == R::zero() {
            Error::invalid(
                "smoothing",
                format!(
                    "the variable smoothing length finds no h for particle {particle} with the \
                     {} kernel at smoothing = {} (h went to {h:.3e} m): the kernel is too \
                     narrow for the particle lattice; raise `smoothing` (1.3 is the default) or \
                     use smoothing_length='fixed'",
                    self.config.kernel.name(),
                    self.config.smoothing
                ),
            )
        } else {
            Error::Diverged {
                step: self.steps + 1,
                time: self.time,
                particle,
                quantity: "smoothing length",
                value: h,
            }
        }
    }

    /// The summation depth of every particle at its fixed h, into the state and the cloud.
    fn sum_fixed_depths(&mut self) {
        let (cloud, grid, kernel) = (&self.cloud, &self.grid, &self.kernel);
        let st = &mut self.state;
        st.depth
            .par_iter_mut()
            .zip(self.slot.par_iter())
            .for_each(|(depth, &k)| *depth = depth::sum_fixed(k as usize, cloud, grid, kernel));
        let c = &mut self.cloud;
        c.depth
            .par_iter_mut()
            .zip(c.source.par_iter())
            .for_each(|(depth, &i)| *depth = st.depth[i as usize]);
    }

    fn compute_forces(&mut self) {
        let g = self.config.gravity;
        self.cloud
            .sound
            .par_iter_mut()
            .zip(self.cloud.depth.par_iter())
            .for_each(|(c, a)| *c = (g * *a).sqrt());
        match self.config.viscosity {
            ViscosityKind::None => self.compute_forces_with(NoViscosity),
            ViscosityKind::Monaghan => self.compute_forces_with(Monaghan),
            ViscosityKind::LaxFriedrichs => self.compute_forces_with(LaxFriedrichs),
        }
    }

    /// Accelerations of every particle (and the summation's depth rates), then the next time
    /// step from the CFL condition.
    fn compute_forces_with<V: Viscosity<R>>(&mut self, viscosity: V) {
        let (cloud, grid, kernel) = (&self.cloud, &self.grid, &self.kernel);
        let g = self.config.gravity;
        let st = &mut self.state;
        match self.config.formulation {
            Formulation::Summation(h) => st
                .accel
                .par_iter_mut()
                .zip(st.ddepth.par_iter_mut())
                .zip(st.div_v.par_iter_mut())
                .zip(self.slot.par_iter())
                .for_each(|(((a, dd), dv), &k)| {
                    let k = k as usize;
                    let r = match h {
                        SmoothingLength::Variable => {
                            forces::summation(k, cloud, grid, kernel, g, viscosity)
                        }
                        SmoothingLength::Fixed(form) => {
                            forces::summation_fixed(k, cloud, grid, kernel, g, viscosity, form)
                        }
                    };
                    *a = r.accel;
                    *dd = r.ddepth;
                    *dv = r.div_v;
                }),
            Formulation::Continuity(form) => st
                .accel
                .par_iter_mut()
                .zip(self.slot.par_iter())
                .for_each(|(a, &k)| {
                    *a = forces::continuity_force(
                        k as usize, cloud, grid, kernel, g, viscosity, form,
                    );
                }),
        }
        let cfl = self.config.cfl;
        self.dt_next = (0..st.x.len())
            .into_par_iter()
            .map(|i| {
                let c = (g * st.depth[i]).sqrt();
                integrator::stable_dt(cfl, st.h[i], c, &self.v_eval[i], &st.accel[i])
            })
            .reduce(|| R::of(f64::INFINITY), |a, b| a.min(b));
    }

    /// Totals over all particles (see [`Diagnostics`]).
    pub fn diagnostics(&self) -> Diagnostics<D> {
        let st = &self.state;
        let g = self.config.gravity.to_f64();
        let mut d = Diagnostics {
            volume: 0.0,
            momentum: [0.0; D],
            kinetic: 0.0,
            potential: 0.0,
            volume_sink: self.volume_sink,
            volume_exchanged: self.volume_exchanged,
        };
        for i in 0..st.x.len() {
            let m = st.mass[i].to_f64();
            d.volume += m;
            let mut v2 = 0.0;
            for a in 0..D {
                let va = st.v[i][a].to_f64();
                d.momentum[a] += m * va;
                v2 += va * va;
            }
            d.kinetic += 0.5 * m * v2;
            d.potential += 0.5 * m * g * st.depth[i].to_f64();
        }
        d
    }

    /// Shepard-normalised SPH interpolation of depth and velocity at `points` [m]:
    /// f(x) = sum_j V_j f_j W_j / sum_j V_j W_j with V_j = m_j / A_j, exact for uniform
    /// fields; NaN where no particle is within reach. Wall images are included, so values next
    /// to a wall are not biased.
    pub fn interpolate(&self, points: &[Vector<R, D>]) -> Vec<(R, Vector<R, D>)> {
        let (cloud, grid, kernel, st) = (&self.cloud, &self.grid, &self.kernel, &self.state);
        let support = R::of(SUPPORT);
        self.pool.install(|| {
            points
                .par_iter()
                .map(|x| {
                    let (mut depth, mut velocity, mut weight) =
                        (R::zero(), Vector::<R, D>::zeros(), R::zero());
                    grid.for_each_neighbor(x, grid.radius(), &cloud.x, |k, _, r2| {
                        let i = cloud.source[k] as usize;
                        let h = st.h[i];
                        if r2 < support * support * h * h {
                            let w = st.mass[i] / st.depth[i] * kernel.w(r2.sqrt(), h);
                            depth += st.depth[i] * w;
                            velocity += mirrored(&st.v[i], cloud.flip[k]) * w;
                            weight += w;
                        }
                    });
                    if weight > R::zero() {
                        (depth / weight, velocity / weight)
                    } else {
                        (R::of(f64::NAN), Vector::from_element(R::of(f64::NAN)))
                    }
                })
                .collect()
        })
    }
}
