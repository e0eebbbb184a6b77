//! What a step works on: the state, the clock, the neighbour structures and the layers, with
//! the few operations every scheme shares. The schemes ([`crate::scheme`]) evaluate rates on
//! it; the integrator ([`crate::integrator`]) moves it through time.

use rayon::prelude::*;

use crate::boundary::sink::Absorber;
use crate::boundary::{mirrored_gradient, Domain};
use crate::config::Config;
use crate::equations::invariant::{self, Bound};
use crate::equations::riemann::{self, Matrix};
use crate::equations::{overlap, shifting};
use crate::error::{Error, Result};
use crate::integrator;
use crate::kernels::{Kernel, SUPPORT};
use crate::math::{heap_bytes, Real, Vector};
use crate::neighbours::{Columns, Neighbours, Sums};
use crate::particles::State;
use crate::terrain::Terrain;

/// The data of a simulation between and during steps.
pub struct Engine<R: Real, const D: usize> {
    /// The computational box.
    pub domain: Domain<R, D>,
    /// The numerical options.
    pub config: Config<R>,
    /// The smoothing kernel.
    pub kernel: Kernel<R, D>,
    /// The particle state.
    pub state: State<R, D>,
    /// Simulated time [s].
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// The step the next step will take [s].
    pub dt_next: R,
    /// The predicted velocity the summation scheme evaluates its rates with; empty for the
    /// evolved-depth schemes, which take the state's and put the force pass's predicted one
    /// straight into the cloud.
    pub v_eval: Vec<Vector<R, D>>,
    /// Each particle's grad-h factor (summation) or first moment M1 (continuity), in particle
    /// order, on its way to the cloud (empty for the Riemann scheme, which has neither).
    pub omega: Vec<R>,
    /// Each particle's concentration gradient sum_j V_j grad W_ij at the last evaluation, in
    /// particle order, for the next step's shift ([`shift`]; empty without one).
    pub concentration: Vec<Vector<R, D>>,
    /// Each particle's concentration C_i = sum_j V_j W_ij at the last evaluation, in particle
    /// order, for the next step's overlap relaxation ([`relax_overlap`]; empty without one).
    pub fill: Vec<R>,
    /// Grid, wall images and the sorted cloud.
    pub nb: Neighbours<R, D>,
    /// Absorbing layers and their water budget (absent: no cost).
    pub absorber: Option<Absorber<R, D>>,
    /// The bed and its roughness (each absent: no cost).
    pub terrain: Terrain<R, D>,
    /// Each particle's id and ancestor where splitting and merging change the count
    /// ([`crate::refinement`]; absent, no cost, without them).
    pub lineage: Option<crate::refinement::Lineage>,
}

impl<R: Real, const D: usize> Engine<R, D> {
    /// The step number and time an error during the next step reports, and whether the run
    /// has started (a time step is set: before it, what fails is the scene's or the
    /// options' doing, and is refused as invalid rather than reported as a divergence).
    pub fn at(&self) -> (u64, f64, bool) {
        (self.steps + 1, self.time, self.dt_next != R::zero())
    }

    /// Heap bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.state.memory_bytes()
            + heap_bytes(&self.v_eval)
            + heap_bytes(&self.omega)
            + heap_bytes(&self.concentration)
            + heap_bytes(&self.fill)
            + self.nb.memory_bytes()
            + self.absorber.as_ref().map_or(0, |a| heap_bytes(&a.inside))
            + self
                .lineage
                .as_ref()
                .map_or(0, |l| heap_bytes(&l.id) + heap_bytes(&l.origin))
    }

    /// Builds the neighbour cloud at the current positions with `v_eval` (the state's
    /// velocity where it is empty), for supports up to `headroom` times the largest one.
    pub fn build_cloud(&mut self, headroom: R) -> Result<()> {
        self.sample_bed();
        let radius = R::of(SUPPORT) * self.state.h_max() * headroom;
        let at = self.at();
        let v = if self.v_eval.is_empty() {
            &self.state.v
        } else {
            &self.v_eval
        };
        self.nb.build(
            &self.domain,
            &self.state,
            v,
            self.cloud_columns(),
            self.terrain.bed.as_ref(),
            radius,
            at,
        )
    }

    /// The optional cloud columns this scheme reads: those the engine holds.
    pub fn cloud_columns(&self) -> Columns {
        Columns {
            alpha: !self.state.alpha.is_empty(),
            omega: !self.omega.is_empty(),
        }
    }

    /// The bed elevation under every particle at its current position, into the state
    /// (nothing over a flat bed).
    pub fn sample_bed(&mut self) {
        if let Some(bed) = &self.terrain.bed {
            let st = &mut self.state;
            st.bed.resize(st.x.len(), R::zero());
            st.bed
                .par_iter_mut()
                .zip(st.x.par_iter())
                .for_each(|(b, x)| *b = bed.at(x));
        }
    }

    /// Manning's bed friction over `dt`, dv/dt = -g n^2 |v| v / A^(4/3), integrated exactly
    /// for the particle's depth and roughness (nothing without a roughness); see
    /// [`crate::equations::friction`].
    pub fn apply_friction(&mut self, dt: R) {
        if let Some(n) = &self.terrain.manning {
            let (g, st) = (self.config.gravity, &mut self.state);
            st.v.par_iter_mut()
                .zip(st.x.par_iter().zip(st.depth.par_iter()))
                .for_each(|(v, (x, &a))| {
                    *v = crate::equations::friction::manning(*v, a, n.at(x), g, dt)
                });
        }
    }

    /// The predicted v^{n+1} = v^{n+1/2} + dt/2 a^n the forces' viscosity sees, into `v_eval`.
    pub fn predict_velocity(&mut self, half: R) {
        let st = &self.state;
        self.v_eval
            .par_iter_mut()
            .zip(st.v.par_iter().zip(st.accel.par_iter()))
            .for_each(|(ve, (v, a))| *ve = *v + *a * half);
    }

    /// The wave speed sqrt(g A) of every cloud entry, for the viscosity.
    pub fn set_sound_speeds(&mut self) {
        let g = self.config.gravity;
        let c = &mut self.nb.cloud;
        c.sound
            .par_iter_mut()
            .zip(c.depth.par_iter())
            .for_each(|(s, a)| *s = (g * *a).sqrt());
    }

    /// The next step from the CFL and acceleration limits, the smallest over the particles,
    /// with the velocity the forces saw (`v_eval`, or the cloud's where it is empty).
    pub fn set_next_dt(&mut self) {
        let (g, cfl, st) = (self.config.gravity, self.config.cfl, &self.state);
        let (v_eval, cloud, slot) = (&self.v_eval, &self.nb.cloud.v, &self.nb.slot);
        self.dt_next = (0..st.x.len())
            .into_par_iter()
            .map(|i| {
                let c = (g * st.depth[i]).sqrt();
                let v = v_eval.get(i).unwrap_or_else(|| &cloud[slot[i] as usize]);
                integrator::stable_dt(cfl, st.h[i], c, v, &st.accel[i])
            })
            .reduce(|| R::of(f64::INFINITY), |a, b| a.min(b));
    }

    /// Every particle's kernel-corrected velocity gradient, into the cloud (mirrored for wall
    /// images), for the reconstructed viscosity.
    pub fn set_velocity_gradients(&mut self) {
        let c = &mut self.nb.cloud;
        let mut grad_v = std::mem::take(&mut c.grad_v);
        grad_v.resize(c.len(), Matrix::zeros());
        let sums = Sums::of(&self.nb, &self.kernel);
        let flip = &sums.cloud.flip;
        grad_v
            .par_iter_mut()
            .enumerate()
            .filter(|(k, _)| flip[*k] == 0)
            .for_each(|(k, g)| *g = riemann::gradients(k, sums).grad_v);
        self.nb.mirror_into_images(&mut grad_v, mirrored_gradient);
        self.nb.cloud.grad_v = grad_v;
    }

    /// The error for `particle` whose `quantity` went wrong: while the simulation is built (no
    /// step size yet) the options cannot work for this scene, so `invalid` (the option and
    /// why) is refused up front; later the run broke down there, a divergence.
    pub fn refused_or_diverged(
        &self,
        particle: usize,
        quantity: &'static str,
        value: f64,
        invalid: impl FnOnce() -> Error,
    ) -> Error {
        if self.dt_next == R::zero() {
            invalid()
        } else {
            Error::Diverged {
                step: self.steps + 1,
                time: self.time,
                particle,
                quantity,
                value,
                advice: self.divergence_advice(),
            }
        }
    }

    /// The options that help this scheme when it diverges.
    pub fn divergence_advice(&self) -> String {
        let advice = Error::advice_for(matches!(
            self.config.formulation,
            crate::config::Formulation::Riemann(_)
        ));
        if self.terrain.bed.is_none() {
            return advice;
        }
        // Measured on a 2D runup flume and a 1D beach basin (docs/coast.md, "Left"): the
        // swash's divergences came at the same time with a third of the cfl.
        format!(
            "{advice}; over a bed this is most often the swash (a thin film or particles \
             pressed together at a moving shoreline; docs/coast.md, section Left), where a \
             smaller `cfl` has not helped: a finer `dx`, a gentler wave or `friction` may"
        )
    }

    /// Refuses a state with a non-finite value or a non-positive depth.
    pub fn check_state(&self) -> Result<()> {
        match self.state.first_bad() {
            None => Ok(()),
            Some((particle, quantity, value)) => Err(Error::Diverged {
                step: self.steps + 1,
                time: self.time,
                particle,
                quantity,
                value,
                advice: self.divergence_advice(),
            }),
        }
    }
}

/// Everything a run needs to continue bitwise identically: the particle state, the clock and
/// the water budget. [`crate::Simulation::checkpoint`] takes one,
/// [`crate::Simulation::restore`] resumes it.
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
    /// The particles' ids and the next one to give, where splitting and merging change the
    /// count (empty and 0 otherwise; a restore without them numbers the particles afresh).
    pub ids: Vec<u64>,
    /// The id the next daughter gets.
    pub next_id: u64,
}

impl<R: Real, const D: usize> Checkpoint<R, D> {
    /// Heap bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.state.memory_bytes() + heap_bytes(&self.inside) + heap_bytes(&self.ids)
    }
}

impl<R: Real, const D: usize> Engine<R, D> {
    /// The state to resume from.
    pub fn checkpoint(&self) -> Checkpoint<R, D> {
        let (inside, sink, exchanged) = match &self.absorber {
            Some(a) => (a.inside.clone(), a.volume_sink, a.volume_exchanged),
            None => (Vec::new(), 0.0, 0.0),
        };
        Checkpoint {
            state: self.state.clone(),
            time: self.time,
            steps: self.steps,
            dt_next: self.dt_next,
            inside,
            volume_sink: sink,
            volume_exchanged: exchanged,
            ids: self.lineage.as_ref().map_or(Vec::new(), |l| l.id.clone()),
            next_id: self.lineage.as_ref().map_or(0, |l| l.next_id),
        }
    }

    /// Overwrites `saved` with the current state, reusing its allocations (the rollback
    /// copy: without the ids, which a step does not change).
    pub fn save_into(&self, saved: &mut Checkpoint<R, D>) {
        saved.state.clone_from(&self.state);
        saved.time = self.time;
        saved.steps = self.steps;
        saved.dt_next = self.dt_next;
        if let Some(a) = &self.absorber {
            crate::math::par_copy(&mut saved.inside, &a.inside);
            saved.volume_sink = a.volume_sink;
            saved.volume_exchanged = a.volume_exchanged;
        }
    }

    /// Puts the state, clock and budget of `checkpoint` in place (the cloud is the scheme's
    /// to rebuild). The lineage is left alone: a step, which a rollback resumes from, never
    /// changes the count ([`crate::Simulation::restore`] sets it from a checkpoint).
    pub fn resume(&mut self, checkpoint: Checkpoint<R, D>) {
        // The cloud's velocity gradients belong to the state being replaced: until the next
        // evaluation a split takes none.
        self.nb.cloud.grad_v.clear();
        self.state = checkpoint.state;
        self.time = checkpoint.time;
        self.steps = checkpoint.steps;
        self.dt_next = checkpoint.dt_next;
        if let Some(a) = &mut self.absorber {
            a.inside = checkpoint.inside;
            a.volume_sink = checkpoint.volume_sink;
            a.volume_exchanged = checkpoint.volume_exchanged;
        }
    }
}

impl<R: Real, const D: usize> Engine<R, D> {
    /// The invariant bounds of the state as it stands ([`invariant_bounds`]).
    pub fn invariant_bounds(&self, dt: R) -> Vec<Bound<R>> {
        let inside = self.absorber.as_ref().map(|a| a.inside.as_slice());
        invariant_bounds(
            &self.state,
            &self.nb,
            &self.kernel,
            &self.config,
            inside,
            dt,
        )
    }

    /// Lowers the depth of each particle of `bounds` (and its depth parts in a split layer)
    /// until no invariant exceeds its bound.
    pub fn clip_invariants(&mut self, bounds: &[Bound<R>]) {
        let (g, st) = (self.config.gravity, &mut self.state);
        let dirs = invariant::directions::<R, D>();
        for bound in bounds {
            let i = bound.particle as usize;
            let before = st.depth[i];
            if invariant::clip(&mut st.depth[i], &st.v[i], &bound.b, &dirs, g) {
                if let Some(parts) = st.depth_parts.get_mut(i) {
                    *parts *= st.depth[i] / before;
                }
            }
        }
    }
}

/// The free edge's invariant bound of every particle in the domain (`inside`, where there
/// are layers) near a free edge (its support cut by a dry side, or a neighbour's), from the
/// state `st` as it stands and the last evaluation's cloud in `nb` (its neighbours, edges and
/// bed slopes), with the bed's pull over `dt` ([`crate::equations::invariant`]). Empty unless
/// the domain's particles are split (`split_spacing`) over a bed, whose free edges the
/// Riemann scheme's cloud marks.
pub fn invariant_bounds<R: Real, const D: usize>(
    st: &State<R, D>,
    nb: &Neighbours<R, D>,
    kernel: &Kernel<R, D>,
    config: &Config<R>,
    inside: Option<&[bool]>,
    dt: R,
) -> Vec<Bound<R>> {
    let c = &nb.cloud;
    let on = config.split.is_some_and(|s| !s.layers_only) && !c.edge.is_empty();
    if !on || nb.slot.len() != st.len() {
        return Vec::new();
    }
    let (g, sums) = (config.gravity, Sums::of(nb, kernel));
    // The particles within the support of an edge entry (the pair support is symmetric):
    // a free edge is a few particles deep, so this visits few.
    let mut near = vec![false; st.len()];
    for k in (0..c.len()).filter(|&k| c.edge[k] > R::zero()) {
        in_support(sums, k, |j| {
            if c.flip[j] == 0 {
                near[c.source[j] as usize] = true;
            }
        });
    }
    let dirs = invariant::directions::<R, D>();
    (0..st.len())
        .into_par_iter()
        .filter(|&i| near[i] && inside.is_none_or(|inside| inside[i]))
        .map(|i| {
            let k = nb.slot[i] as usize;
            let mut b = [R::of(f64::NEG_INFINITY); invariant::DIRECTIONS];
            in_support(sums, k, |j| {
                // Each entry's particle as it now stands; an image with its velocity mirrored
                // and the depth under its mirrored surface.
                let p = c.source[j] as usize;
                let v = crate::boundary::mirrored(&st.v[p], c.flip[j]);
                let lift = nb.ghosts.lift_of(nb.order[j], st.len());
                let depth = crate::neighbours::cloud::standing(lift, st.depth[p], st.mass[p]).0;
                for (b, n) in b.iter_mut().zip(&dirs.0).take(dirs.1) {
                    *b = b.max(invariant::invariant(&v, depth, n, g));
                }
            });
            for (b, n) in b.iter_mut().zip(&dirs.0).take(dirs.1) {
                *b += (-c.grad_bed[k].dot(n)).max(R::zero()) * g * dt;
            }
            Bound {
                particle: i as u32,
                b,
            }
        })
        .collect()
}

/// Calls `f(j)` for entry `k` itself and every entry j within its pair support.
fn in_support<R: Real, const D: usize>(sums: Sums<'_, R, D>, k: usize, mut f: impl FnMut(usize)) {
    sums.each_pair(k, |j, _, _, g| {
        if g != R::zero() || j == k {
            f(j)
        }
    });
}

/// Particle shifting before the drift of a step `dt` ([`crate::equations::shifting`]; nothing
/// without it): each particle of `st` moves by -kappa h c dt grad C, with the concentration
/// gradients `concentration` and the kernel corrections and depth gradients of the last
/// evaluation's cloud in `nb` (which still stands at the state's positions), weighted out
/// where its support is cut, and its depth follows along the depth gradient. The drift that
/// follows keeps it inside the box and counts a crossing of a layer's edge with the water it
/// has then, as for its own motion (shifted before the layers' first half-sinks, a particle
/// they met on its new side crossed with their water: the budget was off by 1.6e-9 m^2).
pub fn shift<R: Real, const D: usize>(
    st: &mut State<R, D>,
    nb: &Neighbours<R, D>,
    concentration: &[Vector<R, D>],
    config: &Config<R>,
    dt: R,
) {
    let kappa = config.shifting;
    if kappa == R::zero() || concentration.len() != st.len() {
        return;
    }
    let (g, cloud) = (config.gravity, &nb.cloud);
    let share = R::one() / R::of(D as f64);
    let parts = crate::math::optional_column(&mut st.depth_parts, st.x.len());
    st.x.par_iter_mut()
        .zip(st.depth.par_iter_mut().zip(parts))
        .zip(concentration.par_iter().zip(nb.slot.par_iter()))
        .for_each(|((x, (depth, parts)), (gradient, &k))| {
            let k = k as usize;
            let (h, c) = (cloud.h[k], (g * *depth).sqrt());
            let dr = shifting::displacement(gradient, h, c, dt, kappa)
                * riemann::full_support(&cloud.correction[k]);
            let change = cloud.grad[k].dot(&dr);
            *depth += change;
            if let Some(parts) = parts {
                *parts += Vector::from_element(change * share);
            }
            *x += dr;
        });
}

/// Overlap relaxation at the start of a step (over a bed with `overlap` > 0; nothing
/// without it): each particle whose concentration C_i at the last evaluation (`fill`)
/// exceeds 1 + [`overlap::TOLERANCE`] has its depth, and its depth parts in a split layer,
/// raised by [`overlap::depth_factor`] (docs/coast.md, "Water the swash packs").
pub fn relax_overlap<R: Real, const D: usize>(
    st: &mut State<R, D>,
    nb: &Neighbours<R, D>,
    fill: &[R],
    config: &Config<R>,
    dt: R,
) {
    let kappa = config.overlap;
    if kappa == R::zero() || fill.len() != st.len() {
        return;
    }
    let (g, cloud) = (config.gravity, &nb.cloud);
    let parts = crate::math::optional_column(&mut st.depth_parts, st.x.len());
    st.depth
        .par_iter_mut()
        .zip(parts)
        .zip(fill.par_iter().zip(nb.slot.par_iter()))
        .for_each(|((depth, parts), (&c, &k))| {
            let h = cloud.h[k as usize];
            let factor = overlap::depth_factor(c, *depth, h, g, kappa, dt);
            if factor != R::one() {
                *depth *= factor;
                if let Some(parts) = parts {
                    *parts *= factor;
                }
            }
        });
}
