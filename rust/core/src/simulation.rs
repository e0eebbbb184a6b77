//! A simulation: particles, the terms its scene needs, and leapfrog time stepping.

use std::time::Instant;

use rayon::prelude::*;

use crate::absorbing::Layers;
use crate::boundary::{mirrored, Domain, Ghosts, Side};
use crate::equations::forces::{self, Rates};
use crate::equations::viscosity::{LaxFriedrichs, Monaghan, NoViscosity, Viscosity};
use crate::equations::{depth, Cloud};
use crate::error::{Error, Result};
use crate::integrator;
use crate::kernel::{Kernel, SUPPORT};
use crate::math::{root_dim, Real, Vector};
use crate::neighbors::CellGrid;
use crate::scene::{Config, Formulation, InitialState, ViscosityKind};

/// Per-particle state in the order the particles were given (struct of arrays).
#[derive(Clone, Debug)]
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
    /// Their rates, -A d(v_a)/d(x_a) [m/s].
    pub ddepth_parts: Vec<Vector<R, D>>,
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
    depth_eval: Vec<R>,
    ddepth_previous: Vec<R>,
    ddepth_parts_previous: Vec<Vector<R, D>>,
    ghosts: Ghosts<R, D>,
    points: Vec<Vector<R, D>>,
    order: Vec<u32>,
    slot: Vec<u32>,
    cloud: Cloud<R, D>,
    grid: CellGrid<R, D>,
    rates: Vec<Rates<R, D>>,
    // Absorbing layers and their water budget (absent: no cost).
    layers: Option<Layers<R, D>>,
    inside: Vec<bool>,
    volume_sink: f64,
    volume_exchanged: f64,
}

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
            ddepth_parts: Vec::new(),
        };
        let grid = CellGrid::new(domain.lo, domain.hi, R::one(), domain.periodic());
        let mut sim = Self {
            kernel: Kernel::new(config.kernel),
            v_eval: state.v.clone(),
            depth_eval: state.depth.clone(),
            ddepth_previous: vec![R::zero(); n],
            ddepth_parts_previous: Vec::new(),
            domain,
            config,
            state,
            time: 0.0,
            steps: 0,
            dt_next: R::zero(),
            pool,
            ghosts: Ghosts::default(),
            points: Vec::new(),
            order: Vec::new(),
            slot: vec![0; n],
            cloud: Cloud::default(),
            grid,
            rates: Vec::new(),
            inside: Vec::new(),
            layers,
            volume_sink: 0.0,
            volume_exchanged: 0.0,
        };
        if let Some(l) = &sim.layers {
            sim.inside = sim.state.x.iter().map(|x| l.in_domain(x)).collect();
            if l.split {
                if sim.config.formulation == Formulation::Summation {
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
                sim.state.ddepth_parts = vec![Vector::zeros(); n];
                sim.ddepth_parts_previous = vec![Vector::zeros(); n];
            }
        }
        let pool = sim.pool.clone();
        pool.install(|| -> Result<()> {
            if sim.config.formulation == Formulation::Summation {
                sim.calibrate_masses()?;
            }
            sim.evaluate()?;
            sim.check_state()
        })?;
        Ok(sim)
    }

    /// Scales the particles' water volumes until the summation depth equals the requested
    /// initial depth at every particle. A kernel sum over a lattice is not exactly 1/dx^D
    /// (for Wendland C2 at h = 1.3 dx it is 0.25 % high), so without this still water of
    /// depth H would read slightly deeper than H.
    fn calibrate_masses(&mut self) -> Result<()> {
        let target = self.state.depth.clone();
        let support = R::of(SUPPORT);
        let tolerance = R::of(1e3) * R::newton_tolerance();
        for _ in 0..20 {
            let hmax = self
                .state
                .h
                .iter()
                .cloned()
                .fold(R::zero(), |a, b| a.max(b));
            let mut headroom = R::of(GRID_HEADROOM);
            loop {
                self.build_cloud(support * hmax * headroom)?;
                if self.solve_depths() {
                    break;
                }
                headroom *= R::of(1.5);
            }
            let mut worst = R::zero();
            for i in 0..target.len() {
                let ratio = target[i] / self.state.depth[i];
                worst = worst.max((ratio - R::one()).abs());
                self.state.mass[i] *= ratio;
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

    /// The time step the next step will take (before clamping to an end time) [s].
    pub fn next_dt(&self) -> f64 {
        self.dt_next.to_f64()
    }

    /// Advances to exactly `until` [s], or returns `Ok(false)` early once `deadline` passes, so
    /// a caller can check for interrupts between chunks.
    pub fn advance(&mut self, until: f64, deadline: Option<Instant>) -> Result<bool> {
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
                if deadline.is_some_and(|d| Instant::now() >= d) {
                    return Ok(self.time >= until);
                }
            }
            Ok(true)
        })
    }

    /// One leapfrog kick-drift-kick step of length `dt`.
    fn step(&mut self, dt: R) -> Result<()> {
        let half = R::of(0.5) * dt;
        let evolve_depth = matches!(self.config.formulation, Formulation::Continuity(_));
        let domain = &self.domain;
        let st = &mut self.state;
        st.x.par_iter_mut()
            .zip(st.v.par_iter_mut())
            .zip(st.accel.par_iter())
            .zip(self.v_eval.par_iter_mut())
            .for_each(|(((x, v), a), v_eval)| {
                integrator::kick_drift(x, v, a, dt);
                domain.enforce(x, &mut [v]);
                *v_eval = *v + *a * half;
            });
        if evolve_depth {
            std::mem::swap(&mut st.ddepth, &mut self.ddepth_previous);
            std::mem::swap(&mut st.ddepth_parts, &mut self.ddepth_parts_previous);
            integrator::predict_depth(&st.depth, &self.ddepth_previous, dt, &mut self.depth_eval);
        }
        self.evaluate()?;
        let st = &mut self.state;
        st.v.par_iter_mut()
            .zip(st.accel.par_iter())
            .for_each(|(v, a)| *v += *a * half);
        if evolve_depth {
            integrator::correct_depth(&mut st.depth, &self.ddepth_previous, &st.ddepth, dt);
            st.depth_parts
                .par_iter_mut()
                .zip(
                    self.ddepth_parts_previous
                        .par_iter()
                        .zip(st.ddepth_parts.par_iter()),
                )
                .for_each(|(q, (d0, d1))| *q += (*d0 + *d1) * half);
        }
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
            self.absorb(dt);
        }
        self.check_state()
    }

    /// The layers' sink over `dt`, and the water budget: volume the sink adds or removes, and
    /// volume carried across the physical domain's edges by particles. Sums are taken in
    /// particle order so they do not depend on threads.
    fn absorb(&mut self, dt: R) {
        let Some(layers) = &self.layers else { return };
        let st = &mut self.state;
        // Per particle: (volume the sink added, volume carried into the domain).
        let budget = |x: &Vector<R, D>, old: R, new: R, inside: &mut bool| {
            let now_inside = layers.in_domain(x);
            let crossed = match (*inside, now_inside) {
                (false, true) => new.to_f64(),
                (true, false) => -new.to_f64(),
                _ => 0.0,
            };
            *inside = now_inside;
            (new.to_f64() - old.to_f64(), crossed)
        };
        let fields =
            st.x.par_iter()
                .zip(st.v.par_iter_mut())
                .zip(st.depth.par_iter_mut())
                .zip(st.mass.par_iter_mut())
                .zip(self.inside.par_iter_mut());
        let changes: Vec<(f64, f64)> = if layers.split {
            fields
                .zip(st.depth_parts.par_iter_mut())
                .map(|(((((x, v), depth), mass), inside), parts)| {
                    let old = *mass;
                    *mass = layers.apply_split(x, v, parts, depth, old, dt);
                    budget(x, old, *mass, inside)
                })
                .collect()
        } else {
            fields
                .map(|((((x, v), depth), mass), inside)| {
                    let old = *mass;
                    *mass = layers.apply(x, v, depth, old, dt);
                    budget(x, old, *mass, inside)
                })
                .collect()
        };
        for (sink, crossed) in changes {
            self.volume_sink += sink;
            self.volume_exchanged += crossed;
        }
        if self.config.formulation != Formulation::Summation {
            self.depth_eval.copy_from_slice(&self.state.depth);
        }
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
        let bad = (0..st.x.len()).into_par_iter().find_first(|&i| {
            !(st.depth[i] > R::zero() && st.depth[i].is_finite())
                || !st.x[i].iter().all(|c| c.is_finite())
                || !st.v[i].iter().all(|c| c.is_finite())
        });
        if let Some(i) = bad {
            let (quantity, value) = if !(st.depth[i] > R::zero() && st.depth[i].is_finite()) {
                ("depth", st.depth[i].to_f64())
            } else if !st.x[i].iter().all(|c| c.is_finite()) {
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

    /// Rebuilds ghosts and the sorted cloud at the current positions and computes every
    /// particle's rates (and, for the summation formulation, its depth and smoothing length).
    fn evaluate(&mut self) -> Result<()> {
        let summation = self.config.formulation == Formulation::Summation;
        let support = R::of(SUPPORT);
        let hmax = self
            .state
            .h
            .par_iter()
            .cloned()
            .reduce(R::zero, |a, b| a.max(b));
        let mut headroom = R::of(if summation { GRID_HEADROOM } else { 1.0 });
        loop {
            self.build_cloud(support * hmax * headroom)?;
            if !summation {
                break;
            }
            if self.solve_depths() {
                break;
            }
            // Some h outgrew the cells (a strong expansion): rebuild with larger ones.
            headroom *= R::of(1.5);
        }
        let g = self.config.gravity;
        self.cloud
            .sound
            .par_iter_mut()
            .zip(self.cloud.depth.par_iter())
            .for_each(|(c, a)| *c = (g * *a).sqrt());
        self.compute_rates();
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
        self.grid = CellGrid::new(lo, hi, radius, self.domain.periodic());
        self.ghosts.build(&self.domain, &st.x, radius);
        self.points.clear();
        self.points.extend_from_slice(&st.x);
        self.points.extend_from_slice(&self.ghosts.x);
        self.grid.sort(&self.points, &mut self.order);
        let c = &mut self.cloud;
        c.clear();
        for &p in &self.order {
            let p = p as usize;
            let (i, flip) = if p < n {
                (p, 0)
            } else {
                (self.ghosts.source[p - n] as usize, self.ghosts.flip[p - n])
            };
            c.x.push(self.points[p]);
            c.v.push(mirrored(&self.v_eval[i], flip));
            c.depth.push(self.depth_eval[i]);
            c.mass.push(st.mass[i]);
            c.h.push(st.h[i]);
            c.omega.push(R::one());
            c.alpha.push(st.alpha[i]);
            c.source.push(i as u32);
            c.flip.push(flip);
        }
        c.sound.resize(c.x.len(), R::zero());
        for (k, &p) in self.order.iter().enumerate() {
            if (p as usize) < n {
                self.slot[p as usize] = k as u32;
            }
        }
        Ok(())
    }

    /// Solves every particle's depth and h by summation; false if the grid was too small.
    fn solve_depths(&mut self) -> bool {
        let (cloud, grid, kernel) = (&self.cloud, &self.grid, &self.kernel);
        let h_max = grid.radius() / R::of(SUPPORT);
        let eta = self.config.smoothing;
        let tolerance = R::newton_tolerance();
        let solutions: Vec<_> = self
            .slot
            .par_iter()
            .map(|&k| {
                depth::solve(
                    k as usize,
                    cloud,
                    grid,
                    kernel,
                    eta,
                    cloud.h[k as usize],
                    h_max,
                    tolerance,
                )
            })
            .collect();
        if solutions.iter().any(|s| !s.within_grid) {
            return false;
        }
        let st = &mut self.state;
        for (i, s) in solutions.iter().enumerate() {
            st.depth[i] = s.depth;
            st.h[i] = s.h;
            self.depth_eval[i] = s.depth;
        }
        let c = &mut self.cloud;
        c.depth
            .par_iter_mut()
            .zip(c.h.par_iter_mut())
            .zip(c.omega.par_iter_mut())
            .zip(c.source.par_iter())
            .for_each(|(((depth, h), omega), &i)| {
                let s = &solutions[i as usize];
                *depth = s.depth;
                *h = s.h;
                *omega = s.omega;
            });
        true
    }

    fn compute_rates(&mut self) {
        match self.config.viscosity {
            ViscosityKind::None => self.compute_rates_with(NoViscosity),
            ViscosityKind::Monaghan => self.compute_rates_with(Monaghan),
            ViscosityKind::LaxFriedrichs => self.compute_rates_with(LaxFriedrichs),
        }
    }

    /// Rates of every particle, then the next time step from the CFL condition.
    fn compute_rates_with<V: Viscosity<R>>(&mut self, viscosity: V) {
        let (cloud, grid, kernel) = (&self.cloud, &self.grid, &self.kernel);
        let g = self.config.gravity;
        let formulation = self.config.formulation;
        self.slot
            .par_iter()
            .map(|&k| {
                let k = k as usize;
                match formulation {
                    Formulation::Summation => {
                        forces::summation(k, cloud, grid, kernel, g, viscosity)
                    }
                    Formulation::Continuity(form) => {
                        forces::continuity(k, cloud, grid, kernel, g, viscosity, form)
                    }
                }
            })
            .collect_into_vec(&mut self.rates);
        let st = &mut self.state;
        st.accel
            .par_iter_mut()
            .zip(st.ddepth.par_iter_mut())
            .zip(st.div_v.par_iter_mut())
            .zip(self.rates.par_iter())
            .for_each(|(((a, dd), dv), r)| {
                *a = r.accel;
                *dd = r.ddepth;
                *dv = r.div_v;
            });
        if !st.ddepth_parts.is_empty() {
            st.ddepth_parts
                .par_iter_mut()
                .zip(self.rates.par_iter())
                .for_each(|(q, r)| *q = r.ddepth_axis);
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
