//! The continuity equation of the evolved-depth formulation: dA/dt = -A div v.

use crate::math::{Real, Vector};
use crate::neighbours::Sums;

/// The continuity equation of the evolved-depth formulation (the Lagrangian continuity equation dA/dt = -A div v written
/// as an SPH gradient sum), with a
/// fixed smoothing length per particle and the pair-averaged h:
/// dA_i/dt = (A_i / M1_i) sum_j V_j v_ij . grad W_ij, with V_j = m_j / A_j the particle's area
/// and M1_i = -(1/D) sum_j V_j r_ij . grad W_ij the kernel's discrete first moment (1 on a
/// complete support), which removes the gradient's truncation error at first order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthRate<R: Real, const D: usize> {
    /// dA/dt [m/s].
    pub ddepth: R,
    /// The part of dA/dt from each velocity component, -A d(v_a)/d(x_a) [m/s]; they sum to
    /// `ddepth`. A split-field absorbing layer damps each part with its own axis' sigma.
    pub ddepth_axis: Vector<R, D>,
    /// div v [1/s].
    pub div_v: R,
    /// The first moment M1_i.
    pub moment: R,
}

/// [`DepthRate`] of the cloud entry `k`.
pub fn continuity_rate<R: Real, const D: usize>(k: usize, sums: Sums<'_, R, D>) -> DepthRate<R, D> {
    let cloud = sums.cloud;
    let (vi, ai) = (cloud.v[k], cloud.depth[k]);
    let mut vdotgrad = Vector::<R, D>::zeros();
    let mut moment = R::zero();
    sums.each_pair(k, |j, r, r2, g| {
        // The particle itself has r = 0 and adds nothing.
        let area_g = cloud.mass[j] / cloud.depth[j] * g;
        vdotgrad += (vi - cloud.v[j]).component_mul(&r) * area_g;
        moment -= area_g * r2;
    });
    let moment = moment / R::of(D as f64);
    let ddepth_axis = vdotgrad * (ai / moment);
    DepthRate {
        ddepth: ddepth_axis.sum(),
        ddepth_axis,
        div_v: -vdotgrad.sum() / moment,
        moment,
    }
}
