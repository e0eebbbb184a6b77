//! The absorbing layers at work: their sink applied to the state, and the water budget it
//! keeps (the volume the sinks added, and the volume particles carried across the physical
//! domain's edges), so that every cubic metre is accounted for.

use rayon::prelude::*;

use super::absorbing::{Layers, Target};
use super::incident::WaveState;
use crate::error::{Error, Result};
use crate::kernels::Kernel;
use crate::math::{Real, Vector};
use crate::neighbours::Neighbours;
use crate::particles::State;

/// How far, in lattice spacings, a layer particle's water at the still depth may stretch
/// before its layer counts as emptied ([`Absorber::check_supply`]): the stretch is
/// m / (H dx^D), the particle's water over a lattice particle's, read as one axis' stretch
/// (a current out of a layer stretches the particles along it, as in
/// [`crate::refinement`]). A layer's particles leave with a mean current towards the domain,
/// and the depth sink refills those left behind: each then stands for more still water, and
/// its smoothing length follows its spacing. At a stretch of three its kernel spans three
/// times the scene's, the layer no longer absorbs at the resolution its width was chosen
/// for, and the domain beside it is already off by about 1 % (a 1.0 | 0.5 m dam break's bore
/// through 2 m layers: 4 dx and 1.2 % at 6 s, 9 dx and 2.2 % at 8 s, 21 dx and 5.5 % at
/// 12 s; all its particles in the right layer by 40 s, the domain's velocity 73 % off;
/// docs/absorbing-layers.md).
pub const EMPTIED_SPACING: f64 = 3.0;

/// Layers with their budget; a scene without layers has none and pays nothing.
#[derive(Clone, Debug)]
pub struct Absorber<R: Real, const D: usize> {
    /// The layers.
    pub layers: Layers<R, D>,
    /// Which particles are in the physical domain.
    pub inside: Vec<bool>,
    /// Net volume the sinks added since t = 0 [m^(D+1)].
    pub volume_sink: f64,
    /// Net volume that entered the physical domain from the layers since t = 0 [m^(D+1)].
    pub volume_exchanged: f64,
    /// The layers' wave fields sampled at each particle (by layer; empty without fields) ...
    sampled: Vec<Vec<WaveState<R, D>>>,
    /// ... at this time [s], within the current step (a step's depth and velocity sinks at
    /// one time share one sample).
    sampled_at: Option<f64>,
}

impl<R: Real, const D: usize> Absorber<R, D> {
    /// The layers around `state`'s particles, budget at zero.
    pub fn new(layers: Layers<R, D>, state: &State<R, D>) -> Self {
        Self {
            inside: state.x.iter().map(|x| layers.in_domain(x)).collect(),
            layers,
            volume_sink: 0.0,
            volume_exchanged: 0.0,
            sampled: Vec::new(),
            sampled_at: None,
        }
    }

    /// Keeps the particles flagged in `keep` (after a merge, [`crate::refinement`]); their
    /// wave fields are sampled again.
    pub fn retain(&mut self, keep: &[bool]) {
        crate::math::retain(&mut self.inside, keep);
        self.sampled_at = None;
    }

    /// Samples the layers' wave fields at `time` [s] at the particles in their layers (zero
    /// elsewhere), once per time within a step; nothing without fields.
    fn sample(&mut self, x: &[Vector<R, D>], time: f64) -> Result<()> {
        let fields = &self.layers.fields;
        if fields.iter().all(Option::is_none) || self.sampled_at == Some(time) {
            return Ok(());
        }
        self.sampled.resize_with(fields.len(), Vec::new);
        let zero = WaveState {
            eta: R::zero(),
            parts: Vector::zeros(),
            velocity: Vector::zeros(),
        };
        for (k, field) in fields.iter().enumerate() {
            let Some(field) = field else { continue };
            let layer = &self.layers.layers[k];
            let inside: Vec<usize> = (0..x.len())
                .filter(|&i| layer.depth_into(&x[i]) > R::zero())
                .collect();
            let points: Vec<Vector<R, D>> = inside.iter().map(|&i| x[i]).collect();
            let states = if points.is_empty() {
                Vec::new()
            } else {
                field.states(&points, time)?
            };
            let buffer = &mut self.sampled[k];
            buffer.clear();
            buffer.resize(x.len(), zero);
            for (&i, state) in inside.iter().zip(states) {
                buffer[i] = state;
            }
        }
        self.sampled_at = Some(time);
        Ok(())
    }

    /// The sink over `dt` on the depth, integrated exactly; a particle keeps its area, so its
    /// water volume follows its depth. Adds the volume the sink changed to the budget,
    /// summed in particle order. A generating layer's target is its wave at `time` [s] (the
    /// middle of the interval the sink covers).
    pub fn absorb_depth(&mut self, st: &mut State<R, D>, dt: R, time: f64) -> Result<()> {
        self.sample(&st.x, time)?;
        let target = Target {
            time,
            sampled: &self.sampled,
        };
        let (layers, target) = (&self.layers, &target);
        let (bed, v) = (&st.bed, &st.v);
        let fields =
            st.x.par_iter()
                .zip(st.depth.par_iter_mut())
                .zip(st.mass.par_iter_mut())
                .enumerate();
        let sink: Vec<f64> = if layers.split {
            fields
                .zip(st.depth_parts.par_iter_mut())
                .map(|((i, ((x, depth), mass)), q)| {
                    let old = *mass;
                    *mass = layers.apply_depth(
                        x,
                        &v[i],
                        depth,
                        Some(q),
                        old,
                        dt,
                        bed.get(i).copied(),
                        target,
                        i,
                    );
                    mass.to_f64() - old.to_f64()
                })
                .collect()
        } else {
            fields
                .map(|(i, ((x, depth), mass))| {
                    let old = *mass;
                    *mass = layers.apply_depth(
                        x,
                        &v[i],
                        depth,
                        None,
                        old,
                        dt,
                        bed.get(i).copied(),
                        target,
                        i,
                    );
                    mass.to_f64() - old.to_f64()
                })
                .collect()
        };
        self.volume_sink += sink.iter().sum::<f64>();
        Ok(())
    }

    /// The sink over `dt` on the velocity, integrated exactly (a generating layer's target
    /// at `time` [s]).
    pub fn absorb_velocity(&mut self, st: &mut State<R, D>, dt: R, time: f64) -> Result<()> {
        self.sample(&st.x, time)?;
        let target = Target {
            time,
            sampled: &self.sampled,
        };
        let (layers, bed, target) = (&self.layers, &st.bed, &target);
        let fields = st.x.par_iter().zip(st.v.par_iter_mut()).enumerate();
        if st.drift.is_empty() {
            fields.for_each(|(i, (x, v))| {
                layers.apply_velocity(x, v, None, dt, bed.get(i).copied(), target, i)
            });
        } else {
            fields
                .zip(st.drift.par_iter_mut())
                .for_each(|((i, (x, v)), w)| {
                    layers.apply_velocity(x, v, Some(w), dt, bed.get(i).copied(), target, i)
                });
        }
        Ok(())
    }

    /// The layers' lattice filter over `dt` ([`super::filter`]), its volume added to the
    /// budget. Reads the neighbour grid and cloud of the last evaluation, whose positions are
    /// the state's until the drift; skipped for the one step after a split added particles
    /// the cloud does not hold yet.
    pub fn filter(
        &mut self,
        st: &mut State<R, D>,
        nb: &Neighbours<R, D>,
        kernel: &Kernel<R, D>,
        dt: R,
    ) {
        if self.layers.filter == R::zero() || nb.slot.len() != st.x.len() {
            return;
        }
        self.volume_sink += super::filter::apply(&self.layers, st, nb, kernel, dt);
    }

    /// Refuses to go on once a layer has emptied of particles: some particle of a layer
    /// carries the water of more than [`EMPTIED_SPACING`] lattice particles `dx^D` of its
    /// still depth H, m / (H dx^D) > 3, where H is at least half the layer's outer depth
    /// (over a bed; the shallower parts of a layer are not read). Waves never do that (a
    /// particle's water changes by the wave's share of the depth); a mean current out of a
    /// layer does, and from then on the run would be finite and wrong. `at` is the step just
    /// taken and the time after it; `advice` says what to change. Nothing is checked without
    /// a `dx` (0).
    pub fn check_supply(
        &self,
        st: &State<R, D>,
        dx: R,
        at: (u64, f64),
        advice: impl FnOnce() -> String,
    ) -> Result<()> {
        if dx <= R::zero() {
            return Ok(());
        }
        let (layers, cell) = (&self.layers, dx.powi(D as i32));
        // A bound on the still depth that skips the layers' lookup for nearly every particle:
        // the deepest outer depth over a flat bed, level - z_b over a bed.
        let deepest = layers
            .layers
            .iter()
            .fold(R::zero(), |d, l| d.max(l.depth_out));
        let limit = R::of(EMPTIED_SPACING) * cell;
        let spacing = |i: usize| -> Option<(f64, usize, usize)> {
            let bed = st.bed.get(i).copied();
            let bound = match (layers.level, bed) {
                (Some(level), Some(z)) => (level - z).max(R::zero()),
                _ => deepest,
            };
            if self.inside[i] || st.mass[i] <= limit * bound {
                return None;
            }
            // Over a bed, only where the still water is at least half the layer's outer
            // depth: nearer a shoreline the ratio to a still depth going to zero says
            // nothing (a particle a wave carries up a beach keeps the water of deeper
            // ground). Particles the sink inflated in a layer's swash are caught as the
            // rundown carries them offshore (docs/absorbing-layers.md).
            let (layer, still) = layers.still_depth(&st.x[i], bed)?;
            let shallow = R::of(0.5) * layers.layers[layer].depth_out;
            (still >= shallow).then(|| ((st.mass[i] / (still * cell)).to_f64(), i, layer))
        };
        // The widest spacing, the lowest index among equals: the same particle on any
        // number of threads.
        let widest = (0..st.len())
            .into_par_iter()
            .filter_map(spacing)
            .reduce_with(|a, b| {
                if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) {
                    b
                } else {
                    a
                }
            });
        let Some((spacing, particle, k)) = widest.filter(|w| w.0 > EMPTIED_SPACING) else {
            return Ok(());
        };
        let l = &layers.layers[k];
        Err(Error::LayerEmptied(Box::new(crate::error::Emptied {
            side: super::SIDE_NAMES[l.axis][l.high as usize].to_string(),
            step: at.0,
            time: at.1,
            particle,
            spacing,
            limit: EMPTIED_SPACING,
            advice: advice(),
        })))
    }

    /// Ends the step's samples of the wave fields.
    pub fn end_step(&mut self) {
        self.sampled_at = None;
    }

    /// Water carried across the physical domain's edges by particles since the last call
    /// (in a step's drift, or by a split that placed a daughter beyond the edge).
    pub fn track_crossings(&mut self, x: &[Vector<R, D>], mass: &[R]) {
        let layers = &self.layers;
        let crossed: Vec<f64> = x
            .par_iter()
            .zip(mass.par_iter())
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
}
