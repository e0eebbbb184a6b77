//! The Riemann scheme: an evolved depth, as in [`super::Continuity`], with the pair terms of
//! [`crate::equations::riemann`]: kernel-corrected gradients, a MUSCL-reconstructed depth
//! flux, and the acoustic Riemann pressure with a compression limiter. No artificial
//! viscosity: the Riemann solver's dissipation is the shock capturing.
//!
//! Three neighbour passes per step: the corrected gradients at the new positions, the depth
//! rate and drift (Stormer-Verlet, as the continuity scheme), then the forces at the new depth.

use rayon::prelude::*;

use super::continuity::refresh_after_depth_drift;
use super::EvolvedDepth;
use crate::boundary::mirrored;
use crate::engine::Engine;
use crate::equations::pressure::PressureForm;
use crate::equations::riemann;
use crate::error::Result;
use crate::math::{Real, Vector};
use crate::neighbours::Sums;

/// Depth by the continuity equation with Riemann-solver fluxes; `form` is the pressure
/// gradient: `Symmetric` conserves momentum to round-off, `Difference` is first-order
/// consistent (with the kernel correction) but not conservative.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Riemann {
    /// The pressure-gradient form.
    pub form: PressureForm,
}

impl<R: Real, const D: usize> EvolvedDepth<R, D> for Riemann {
    fn evaluate_at(&self, e: &mut Engine<R, D>, step: Option<R>) -> Result<()> {
        e.build_cloud(R::one())?;
        let n = e.state.len();
        e.correction.resize(n, riemann::Matrix::identity());
        e.grad_depth.resize(n, Vector::zeros());
        // Pass 1: corrected gradients, and the depth rate's central part -A div v.
        let sums = Sums::of(&e.nb, &e.kernel);
        let st = &mut e.state;
        st.div_v
            .par_iter_mut()
            .zip(st.ddepth.par_iter_mut())
            .zip(e.correction.par_iter_mut().zip(e.grad_depth.par_iter_mut()))
            .zip(e.nb.slot.par_iter().zip(st.depth.par_iter()))
            .for_each(|(((div_v, ddepth), (b, grad)), (&k, &depth))| {
                let r = riemann::gradients(k as usize, sums);
                *div_v = r.div_v_axis.sum();
                *ddepth = -depth * *div_v;
                (*b, *grad) = (r.correction, r.grad_depth);
            });
        // Each entry's gradient, mirrored for wall images.
        let (grad, c) = (&e.grad_depth, &mut e.nb.cloud);
        c.grad.resize(c.x.len(), Vector::zeros());
        c.grad
            .par_iter_mut()
            .zip(c.source.par_iter().zip(c.flip.par_iter()))
            .for_each(|(g, (&i, &flip))| *g = mirrored(&grad[i as usize], flip));
        // Pass 2: the reconstructed depth flux; the depth drifts with the whole rate.
        let sums = Sums::of(&e.nb, &e.kernel);
        let (g, grad) = (e.config.gravity, &e.nb.cloud.grad);
        let (advance, dt) = (step.is_some(), step.unwrap_or(R::zero()));
        let st = &mut e.state;
        let split = !st.depth_parts.is_empty();
        let share = R::one() / R::of(D as f64);
        let flux = |k: u32| riemann::depth_flux(k as usize, sums, grad, g);
        if split {
            st.ddepth
                .par_iter_mut()
                .zip(st.depth.par_iter_mut())
                .zip(st.depth_parts.par_iter_mut())
                .zip(e.nb.slot.par_iter())
                .for_each(|(((ddepth, depth), parts), &k)| {
                    *ddepth += flux(k);
                    if advance {
                        // Every axis' part takes an equal share of the whole rate (the
                        // continuity scheme splits it by axis; this candidate does not yet).
                        *parts += Vector::from_element(*ddepth * share) * dt;
                        *depth += dt * *ddepth;
                    }
                });
        } else {
            st.ddepth
                .par_iter_mut()
                .zip(st.depth.par_iter_mut())
                .zip(e.nb.slot.par_iter())
                .for_each(|((ddepth, depth), &k)| {
                    *ddepth += flux(k);
                    if advance {
                        *depth += dt * *ddepth;
                    }
                });
        }
        refresh_after_depth_drift(e, step);
        // Pass 3: forces at the new depths.
        e.set_sound_speeds();
        let sums = Sums::of(&e.nb, &e.kernel);
        let (g, form, b) = (e.config.gravity, self.form, &e.correction);
        let p0 = e.config.background_pressure();
        e.state
            .accel
            .par_iter_mut()
            .zip(e.nb.slot.par_iter().zip(b.par_iter()))
            .for_each(|(a, (&k, b))| *a = riemann::force(k as usize, sums, b, g, form, p0));
        e.set_next_dt();
        Ok(())
    }
}
