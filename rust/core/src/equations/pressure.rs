//! The momentum equation: pressure gradient plus artificial viscosity of one particle, in the
//! forms each formulation uses (and the summation's implied depth rate).
//!
//! With the shallow-water "pressure" P = g A^2 / 2 (per unit water density) and the depth A as
//! the SPH density, P/A^2 = g/2 is constant, which makes every form below short.

use super::viscosity::{Jump, Viscosity};
use crate::kernels::SUPPORT;
use crate::math::{Real, Vector};
use crate::neighbours::Sums;

/// Time derivatives of one particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates<R: Real, const D: usize> {
    /// dv/dt [m/s^2].
    pub accel: Vector<R, D>,
    /// dA/dt [m/s] implied by the summation, (1/Omega_i) sum_j m_j v_ij . grad W(h_i).
    pub ddepth: R,
    /// SPH estimate of div v [1/s], for the viscosity switch.
    pub div_v: R,
}

/// Summation formulation with grad-h terms (Rodriguez-Paz & Bonet 2005, eq. for the internal
/// force; transcribed in PySPH `swe/basic.py`):
/// a_i = -sum_j m_j [ (g/2)/Omega_i grad W(h_i) + (g/2)/Omega_j grad W(h_j) + Pi_ij grad W_bar ].
/// Pairwise antisymmetric: momentum is conserved to round-off; energy in continuous time.
pub fn summation<R: Real, const D: usize, V: Viscosity<R>, J: Jump<R, D>>(
    k: usize,
    sums: Sums<'_, R, D>,
    gravity: R,
    viscosity: V,
    jump: J,
) -> Rates<R, D> {
    let Sums {
        cloud,
        grid,
        kernel,
    } = sums;
    let half = R::of(0.5);
    let half_g = half * gravity;
    let (xi, vi, hi) = (cloud.x[k], cloud.v[k], cloud.h[k]);
    let ai = cloud.depth[k];
    let inv_omega_i = R::one() / cloud.omega[k];
    let support2 = R::of(SUPPORT * SUPPORT);
    let mut accel = Vector::<R, D>::zeros();
    let mut vdotgrad = R::zero();
    grid.for_each_neighbor(&xi, grid.radius(), &cloud.x, |j, r, r2| {
        let hj = cloud.h[j];
        let hmax = hi.max(hj);
        if r2 >= support2 * hmax * hmax || r2 == R::zero() {
            return;
        }
        let dist = r2.sqrt();
        let gi = kernel.dw_dr_over_r(dist, hi);
        let gj = kernel.dw_dr_over_r(dist, hj);
        let mj = cloud.mass[j];
        let vij = vi - cloud.v[j];
        let vr = vij.dot(&r);
        let jr = jump.jump(k, j, &vi, &cloud.v[j], &r).dot(&r);
        let pi = cloud.viscosity(viscosity, k, j, jr, r2, half * (hi + hj));
        let coefficient = half_g * (gi * inv_omega_i + gj / cloud.omega[j]) + pi * half * (gi + gj);
        accel -= r * (mj * coefficient);
        vdotgrad += mj * vr * gi;
    });
    // dA_i/dt = (1/Omega_i) sum_j m_j v_ij . grad W(h_i); div v = -(dA/dt)/A.
    let ddepth = vdotgrad * inv_omega_i;
    Rates {
        accel,
        ddepth,
        div_v: -ddepth / ai,
    }
}

/// Summation formulation at fixed smoothing lengths, one kernel gradient per pair at the mean
/// h_bar = (h_i + h_j)/2. The pressure gradient in the `form` asked for:
/// - [`PressureForm::Symmetric`]: a_i = -sum_j m_j g grad W(h_bar) (P_i/A_i^2 + P_j/A_j^2 = g),
///   pairwise antisymmetric, so momentum is conserved to round-off; but its wave speed rests
///   on lattice sums of W'' and is 5-20 % off at h/dx = 1.3-1.5 (tests/test_analytic.py).
/// - [`PressureForm::Difference`]: a_i = -(g/M1_i) sum_j V_j (A_j - A_i) grad W(h_bar), with the
///   first moment M1_i accumulated in the same loop: right wave speed, momentum not conserved.
///
/// The artificial viscosity is the symmetric -sum_j m_j Pi_ij grad W in both.
#[allow(clippy::too_many_arguments)]
pub fn summation_fixed<R: Real, const D: usize, V: Viscosity<R>>(
    k: usize,
    sums: Sums<'_, R, D>,
    gravity: R,
    viscosity: V,
    form: PressureForm,
) -> Rates<R, D> {
    let cloud = sums.cloud;
    let half = R::of(0.5);
    let (vi, hi) = (cloud.v[k], cloud.h[k]);
    let ai = cloud.depth[k];
    let mut accel = Vector::<R, D>::zeros();
    let mut depth_difference = Vector::<R, D>::zeros();
    let mut moment = R::zero();
    let mut vdotgrad = R::zero();
    sums.each_pair(k, |j, r, r2, g| {
        let hj = cloud.h[j];
        let hbar = half * (hi + hj);
        // g is zero beyond the pair's support; the particle itself has r = 0 and adds nothing.
        let (mj, aj) = (cloud.mass[j], cloud.depth[j]);
        let vr = (vi - cloud.v[j]).dot(&r);
        let pi = cloud.viscosity(viscosity, k, j, vr, r2, hbar);
        let pressure = match form {
            // `Blended` is the Riemann scheme's; `Config::from_options` refuses it here.
            PressureForm::Symmetric | PressureForm::Blended => gravity,
            PressureForm::Difference => {
                let area_g = mj / aj * g;
                depth_difference += r * ((aj - ai) * area_g);
                moment -= area_g * r2;
                R::zero()
            }
        };
        accel -= r * (mj * (pressure + pi) * g);
        vdotgrad += mj * vr * g;
    });
    if form == PressureForm::Difference {
        accel -= depth_difference * (gravity * R::of(D as f64) / moment);
    }
    Rates {
        accel,
        ddepth: vdotgrad,
        div_v: -vdotgrad / ai,
    }
}

/// How the evolved-depth formulation writes the pressure gradient.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PressureForm {
    /// a_i = -sum_j m_j (P_i + P_j)/(A_i A_j) grad W_ij: antisymmetric, conserves momentum.
    Symmetric,
    /// a_i = -(g/M1_i) sum_j V_j (A_j - A_i) grad W_ij: exactly zero for a uniform depth on any
    /// particle arrangement, which an absorbing layer needs (its sink flattens A under
    /// particles that are not on a lattice). Does not conserve momentum or energy.
    Difference,
    /// The Riemann scheme only: the symmetric form at a bore, the difference form in smooth
    /// flow, weighted per particle by its shock sensor (see [`crate::equations::riemann::force`]).
    /// Momentum is conserved where a bore is, and its drift elsewhere falls with dx.
    Blended,
}

/// Acceleration of the cloud entry `k` in the evolved-depth formulation; `cloud.omega` holds
/// each particle's first moment M1 from [`continuity_rate`]. `background` is a constant
/// pressure P0 = g H0^2 / 2 taken out of the symmetric form's pair sum (see
/// [`crate::config::Config::background_depth`]); with it, each pair's term is also divided
/// by the pair's mean first moment (M1_i + M1_j) / 2, which keeps the pair antisymmetric and
/// makes the linear force that of the difference form, -(g / M1) sum_j V_j (A_j - A_i) grad W.
/// 0 leaves the symmetric form as it was.
#[allow(clippy::too_many_arguments)]
pub fn continuity_force<R: Real, const D: usize, V: Viscosity<R>>(
    k: usize,
    sums: Sums<'_, R, D>,
    gravity: R,
    viscosity: V,
    form: PressureForm,
    background: R,
) -> Vector<R, D> {
    let cloud = sums.cloud;
    let half = R::of(0.5);
    let (vi, hi) = (cloud.v[k], cloud.h[k]);
    let ai = cloud.depth[k];
    let mut accel = Vector::<R, D>::zeros();
    let mut depth_difference = Vector::<R, D>::zeros();
    sums.each_pair(k, |j, r, r2, g| {
        // The particle itself has r = 0 and adds nothing (its viscosity term is 0 too).
        let hj = cloud.h[j];
        let hbar = half * (hi + hj);
        let (mj, aj) = (cloud.mass[j], cloud.depth[j]);
        let pi = cloud.viscosity(viscosity, k, j, (vi - cloud.v[j]).dot(&r), r2, hbar);
        let pressure = match form {
            PressureForm::Symmetric if background > R::zero() => {
                (half * gravity * (ai / aj + aj / ai) - R::of(2.0) * background / (ai * aj))
                    * R::of(2.0)
                    / (cloud.omega[k] + cloud.omega[j])
            }
            // `Blended` is the Riemann scheme's; `Config::from_options` refuses it here.
            PressureForm::Symmetric | PressureForm::Blended => half * gravity * (ai / aj + aj / ai),
            PressureForm::Difference => {
                depth_difference += r * (mj / aj * (aj - ai) * g);
                R::zero()
            }
        };
        accel -= r * (mj * (pressure + pi) * g);
    });
    if form == PressureForm::Difference {
        accel -= depth_difference * (gravity / cloud.omega[k]);
    }
    accel
}
