//! The layers' lattice filter: in a layer, each particle's velocity and surface (each depth
//! part, with split layers) relax towards their kernel mean over its neighbours,
//!
//!   f_i <- <f>_i + (f_i - <f>_i) exp(-beta sigma_i dt),   <f>_i = sum_j V_j f_j W_ij / sum_j V_j W_ij,
//!
//! sigma_i being the sum of the layers' own sigmas there (no tangential share) and beta
//! [`Layers::filter`]. A wave of wavenumber k loses f - <f> ~ (k h)^2 of itself to it, the
//! lattice's shortest waves (a checkerboard, k h ~ pi h / dx) nearly all. Those are what grew
//! in the pure split layer (Berenger's, without a tangential share) over long 2D runs: on a
//! lattice they travel backwards, against their phase, which a perfectly matched layer
//! amplifies. The split layer needs no tangential share with it, and a share damped oblique
//! waves like a sponge (docs/absorbing-layers.md, "2D: split layers").
//!
//! The surface is filtered rather than the depth, so that a lake at rest over a curved bed
//! stays at rest (the kernel mean of a flat surface is flat); a depth part's surface is
//! q_a + z_b / D. A particle keeps its area, so its volume follows its depth: the volume the
//! filter moves is returned for the layers' budget.

use rayon::prelude::*;

use super::absorbing::Layers;
use super::mirrored;
use crate::kernels::{Kernel, SUPPORT};
use crate::math::{Real, Vector};
use crate::neighbours::Neighbours;
use crate::particles::State;

/// What the filter relaxes one particle towards: its decay factor, the kernel means of the
/// velocity and of the surface (per depth part with split layers, in component 0 otherwise).
type Mean<R, const D: usize> = (R, Vector<R, D>, Vector<R, D>);

/// Applies the filter over `dt` to the particles of `st` in `layers`, with the neighbour
/// grid and cloud `nb` of the state's positions; returns the volume it added [m^(D+1)].
pub fn apply<R: Real, const D: usize>(
    layers: &Layers<R, D>,
    st: &mut State<R, D>,
    nb: &Neighbours<R, D>,
    kernel: &Kernel<R, D>,
    dt: R,
) -> f64 {
    let share = R::one() / R::of(D as f64);
    let means = means(layers, st, nb, kernel, dt);
    st.v.par_iter_mut()
        .zip(means.par_iter())
        .for_each(|(v, mean)| {
            if let Some((decay, v_mean, _)) = *mean {
                *v = v_mean + (*v - v_mean) * decay;
            }
        });
    let bed = &st.bed;
    let z = |i: usize| bed.get(i).copied().unwrap_or(R::zero());
    let depths = st.depth.par_iter_mut().zip(st.mass.par_iter_mut());
    let moved: Vec<f64> = if layers.split {
        st.depth_parts
            .par_iter_mut()
            .zip(depths)
            .zip(means.par_iter())
            .enumerate()
            .map(|(i, ((q, (depth, mass)), mean))| {
                let Some((decay, _, s_mean)) = *mean else {
                    return 0.0;
                };
                let zs = Vector::<R, D>::from_element(z(i) * share);
                let new = s_mean - zs + (*q + zs - s_mean) * decay;
                if new.sum() <= R::zero() {
                    return 0.0;
                }
                *q = new;
                relax_volume(depth, mass, new.sum())
            })
            .collect()
    } else {
        depths
            .zip(means.par_iter())
            .enumerate()
            .map(|(i, ((depth, mass), mean))| {
                let Some((decay, _, s_mean)) = *mean else {
                    return 0.0;
                };
                let s = s_mean[0];
                relax_volume(depth, mass, s - z(i) + (*depth + z(i) - s) * decay)
            })
            .collect()
    };
    moved.iter().sum()
}

/// Sets the depth to `new_depth` (if positive) and the volume with it, at the particle's
/// area; returns the volume added.
fn relax_volume<R: Real>(depth: &mut R, mass: &mut R, new_depth: R) -> f64 {
    if new_depth <= R::zero() {
        return 0.0;
    }
    let old = *mass;
    *mass = old * (new_depth / *depth);
    *depth = new_depth;
    mass.to_f64() - old.to_f64()
}

/// Each particle's decay factor and kernel means ([`Mean`]), `None` outside every layer.
/// Sums over the cloud's entries (wall images included, their velocity mirrored) in the
/// grid's fixed order, so the result does not depend on threads.
fn means<R: Real, const D: usize>(
    layers: &Layers<R, D>,
    st: &State<R, D>,
    nb: &Neighbours<R, D>,
    kernel: &Kernel<R, D>,
    dt: R,
) -> Vec<Option<Mean<R, D>>> {
    let cloud = &nb.cloud;
    let split = layers.split;
    let share = R::one() / R::of(D as f64);
    let support = R::of(SUPPORT);
    (0..st.x.len())
        .into_par_iter()
        .map(|i| {
            let z = |p: usize| st.bed.get(p).copied().unwrap_or(R::zero());
            let rate = layers.filter_rate(&st.x[i], st.bed.get(i).copied());
            if rate == R::zero() {
                return None;
            }
            let k = nb.slot[i] as usize;
            let inv_h = R::one() / st.h[i];
            let mut weight = R::zero();
            let mut v_sum = Vector::<R, D>::zeros();
            let mut s_sum = Vector::<R, D>::zeros();
            nb.grid
                .for_each_neighbor(&cloud.x[k], support * st.h[i], &cloud.x, |j, _, r2| {
                    let p = cloud.source[j] as usize;
                    let w = kernel.w_inv(r2.sqrt(), inv_h) * st.mass[p] / st.depth[p];
                    let v = mirrored(&st.v[p], cloud.flip[j]);
                    let surface = if split {
                        st.depth_parts[p] + Vector::from_element(z(p) * share)
                    } else {
                        let mut s = Vector::zeros();
                        s[0] = st.depth[p] + z(p);
                        s
                    };
                    weight += w;
                    v_sum += v * w;
                    s_sum += surface * w;
                });
            Some(((-rate * dt).exp(), v_sum / weight, s_sum / weight))
        })
        .collect()
}
