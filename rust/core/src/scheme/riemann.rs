//! The Riemann scheme: an evolved depth, as in [`super::Continuity`], with the pair terms of
//! [`crate::equations::riemann`]: kernel-corrected gradients, fourth-order pair differences in
//! smooth flow, a MUSCL-reconstructed depth flux and the acoustic Riemann pressure, both
//! weighted by a shock sensor. No artificial viscosity: the Riemann solver's dissipation is
//! the shock capturing.
//!
//! Four neighbour passes per step, as Stormer-Verlet asks (the continuity equation at the
//! half-step velocity drifts the depth, then the forces see the new depth):
//! 1. the corrections B_i and the corrected depth and velocity gradients at the new positions;
//! 2. the depth rate, and the drift;
//! 3. the depth gradient at the new depth (the force's fourth-order term reads it: with the
//!    gradient of the old depth instead, the step is not symmetric and a 2D lake grew its
//!    wave energy 1e12-fold in 60 s);
//! 4. the forces.

use rayon::prelude::*;

use super::continuity::refresh_after_depth_drift;
use super::EvolvedDepth;
use crate::boundary::{mirrored, mirrored_gradient};
use crate::engine::Engine;
use crate::equations::pressure::PressureForm;
use crate::equations::riemann::{self, Matrix};
use crate::error::Result;
use crate::math::{Real, Vector};
use crate::neighbours::Sums;

/// Depth by the continuity equation with Riemann-solver fluxes; `form` is the pressure
/// gradient: `Symmetric` conserves momentum to round-off (with a background pressure, the
/// default scheme), `Difference` is first-order consistent but not conservative.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Riemann {
    /// The pressure-gradient form.
    pub form: PressureForm,
}

impl<R: Real, const D: usize> EvolvedDepth<R, D> for Riemann {
    fn evaluate_at(&self, e: &mut Engine<R, D>, step: Option<R>) -> Result<()> {
        e.build_cloud(R::one())?;
        corrected_gradients(e);
        // Pass 2: the depth rate -A div v + flux; the depth drifts with it (and, for split
        // layers, each axis' part with its own -A d(v_a)/d(x_a) and a share of the flux).
        let sums = Sums::of(&e.nb, &e.kernel);
        let g = e.config.gravity;
        let (advance, dt) = (step.is_some(), step.unwrap_or(R::zero()));
        let share = R::one() / R::of(D as f64);
        let st = &mut e.state;
        let rates = st
            .div_v
            .par_iter_mut()
            .zip(st.ddepth.par_iter_mut())
            .zip(st.depth.par_iter_mut())
            .zip(e.nb.slot.par_iter());
        let rate = |k: u32, depth: R| {
            let (grad_v, flux) = riemann::continuity(k as usize, sums, g);
            (grad_v.trace(), -grad_v.diagonal() * depth, flux)
        };
        if st.depth_parts.is_empty() {
            rates.for_each(|(((div_v, ddepth), depth), &k)| {
                let (div, _, flux) = rate(k, *depth);
                (*div_v, *ddepth) = (div, flux - *depth * div);
                if advance {
                    *depth += dt * *ddepth;
                }
            });
        } else {
            rates.zip(st.depth_parts.par_iter_mut()).for_each(
                |((((div_v, ddepth), depth), &k), parts)| {
                    let (div, axes, flux) = rate(k, *depth);
                    (*div_v, *ddepth) = (div, flux - *depth * div);
                    if advance {
                        *parts += (axes + Vector::from_element(flux * share)) * dt;
                        *depth += dt * *ddepth;
                    }
                },
            );
        }
        refresh_after_depth_drift(e, step);
        // Pass 3: the depth gradient at the new depth.
        let sums = Sums::of(&e.nb, &e.kernel);
        e.grad_depth
            .par_iter_mut()
            .zip(e.nb.slot.par_iter())
            .for_each(|(grad, &k)| *grad = riemann::depth_gradient(k as usize, sums));
        mirror_depth_gradients(e);
        // Pass 4: the forces.
        e.set_sound_speeds();
        let sums = Sums::of(&e.nb, &e.kernel);
        let (g, form) = (e.config.gravity, self.form);
        let p0 = e.config.background_pressure();
        e.state
            .accel
            .par_iter_mut()
            .zip(e.nb.slot.par_iter())
            .for_each(|(a, &k)| *a = riemann::force(k as usize, sums, g, form, p0));
        e.set_next_dt();
        Ok(())
    }
}

/// Pass 1: every particle's kernel correction and corrected depth and velocity gradients,
/// and the cloud's copies (mirrored for wall images).
fn corrected_gradients<R: Real, const D: usize>(e: &mut Engine<R, D>) {
    let n = e.state.len();
    e.correction.resize(n, Matrix::identity());
    e.grad_depth.resize(n, Vector::zeros());
    e.grad_v.resize(n, Matrix::zeros());
    let sums = Sums::of(&e.nb, &e.kernel);
    e.correction
        .par_iter_mut()
        .zip(e.grad_depth.par_iter_mut())
        .zip(e.grad_v.par_iter_mut().zip(e.nb.slot.par_iter()))
        .for_each(|((b, grad), (grad_v, &k))| {
            let r = riemann::gradients(k as usize, sums);
            (*b, *grad, *grad_v) = (r.correction, r.grad_depth, r.grad_v);
        });
    let (b, gv, c) = (&e.correction, &e.grad_v, &mut e.nb.cloud);
    let m = c.x.len();
    c.correction.resize(m, Matrix::identity());
    c.grad_v.resize(m, Matrix::zeros());
    c.correction
        .par_iter_mut()
        .zip(c.grad_v.par_iter_mut())
        .zip(c.source.par_iter().zip(c.flip.par_iter()))
        .for_each(|((cb, cgv), (&i, &flip))| {
            *cb = mirrored_gradient(&b[i as usize], flip);
            *cgv = mirrored_gradient(&gv[i as usize], flip);
        });
    mirror_depth_gradients(e);
}

/// The cloud's copies of the particles' depth gradients, mirrored for wall images.
fn mirror_depth_gradients<R: Real, const D: usize>(e: &mut Engine<R, D>) {
    let (grad, c) = (&e.grad_depth, &mut e.nb.cloud);
    c.grad.resize(c.x.len(), Vector::zeros());
    c.grad
        .par_iter_mut()
        .zip(c.source.par_iter().zip(c.flip.par_iter()))
        .for_each(|(g, (&i, &flip))| *g = mirrored(&grad[i as usize], flip));
}
