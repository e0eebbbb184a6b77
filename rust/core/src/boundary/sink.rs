//! The absorbing layers at work: their sink applied to the state, and the water budget it
//! keeps (the volume the sinks added, and the volume particles carried across the physical
//! domain's edges), so that every cubic metre is accounted for.

use rayon::prelude::*;

use super::absorbing::Layers;
use crate::math::{Real, Vector};
use crate::particles::State;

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
}

impl<R: Real, const D: usize> Absorber<R, D> {
    /// The layers around `state`'s particles, budget at zero.
    pub fn new(layers: Layers<R, D>, state: &State<R, D>) -> Self {
        Self {
            inside: state.x.iter().map(|x| layers.in_domain(x)).collect(),
            layers,
            volume_sink: 0.0,
            volume_exchanged: 0.0,
        }
    }

    /// The sink over `dt` on the depth, integrated exactly; a particle keeps its area, so its
    /// water volume follows its depth. Adds the volume the sink changed to the budget,
    /// summed in particle order. A generating layer's target is its wave at `time` [s] (the
    /// middle of the interval the sink covers).
    pub fn absorb_depth(&mut self, st: &mut State<R, D>, dt: R, time: f64) {
        let layers = &self.layers;
        let bed = &st.bed;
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
                    *mass =
                        layers.apply_depth(x, depth, Some(q), old, dt, bed.get(i).copied(), time);
                    mass.to_f64() - old.to_f64()
                })
                .collect()
        } else {
            fields
                .map(|(i, ((x, depth), mass))| {
                    let old = *mass;
                    *mass = layers.apply_depth(x, depth, None, old, dt, bed.get(i).copied(), time);
                    mass.to_f64() - old.to_f64()
                })
                .collect()
        };
        self.volume_sink += sink.iter().sum::<f64>();
    }

    /// The sink over `dt` on the velocity, integrated exactly (a generating layer's target
    /// at `time` [s]).
    pub fn absorb_velocity(&self, st: &mut State<R, D>, dt: R, time: f64) {
        let (layers, bed) = (&self.layers, &st.bed);
        st.x.par_iter()
            .zip(st.v.par_iter_mut())
            .enumerate()
            .for_each(|(i, (x, v))| layers.apply_velocity(x, v, dt, bed.get(i).copied(), time));
    }

    /// Water carried across the physical domain's edges by particles this step.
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
