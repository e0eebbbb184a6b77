//! The bed-slope term of the momentum equation, -g grad z_b, written so that it balances the
//! pressure term of [`crate::equations::riemann::force`] exactly on a lake at rest.
//!
//! The consistent pressure sum of a pair is 2 (P* - P_i) plus its fourth-order term,
//! where 2 (P* - P_i) = 2 w (P_j - P_i) = w g (A_i + A_j) (A_j - A_i) with w = Z_i / (Z_i + Z_j),
//! and the fourth-order term is g (A_j grad A_j - A_i grad A_i) . (x_i - x_j) / 3. The bed's
//! pair term is the same with the bed in place of the depth,
//!
//! ```text
//! w g (A_i + A_j) (z_j - z_i) + g (A_j grad z_j - A_i grad z_i) . (x_i - x_j) / 3,
//! ```
//!
//! summed with the same weights and the same kernel correction, so that the two together are
//! the pair sum of the free surface eta = A + z_b: zero to round-off wherever eta is level,
//! however the depth and the bed vary and on any particle arrangement (grad A and grad z_b come
//! from the same corrected operator, which is exact for a constant). Away from rest it is
//! -g grad z_b to the order of the pressure sum (second order, fourth in smooth flow). It is
//! added in full, outside the blend of [`crate::equations::pressure::PressureForm`]: a lake at
//! rest has no shock sensor, so the pressure it balances is the consistent sum.

use crate::math::{Real, Vector};
use crate::neighbours::Cloud;

/// The bed's pair term between cloud entries `k` and `j` (`r` = x_k - x_j), with the
/// pressure's impedance weight `w` = Z_k / (Z_k + Z_j) and the weight `high` of its
/// fourth-order term ((1 - s) / 3): to be summed as r V_j g_ij and corrected by B_k^T, as the
/// consistent pressure sum is.
#[inline(always)]
pub fn pair<R: Real, const D: usize>(
    cloud: &Cloud<R, D>,
    k: usize,
    j: usize,
    r: &Vector<R, D>,
    gravity: R,
    w: R,
    high: R,
) -> R {
    let (ai, aj) = (cloud.depth[k], cloud.depth[j]);
    let slope = cloud.grad_bed[j] * aj - cloud.grad_bed[k] * ai;
    gravity * (w * (ai + aj) * (cloud.bed[j] - cloud.bed[k]) + slope.dot(r) * high)
}

/// The consistent pressure and bed pair terms together in the surface form,
/// g A_i [(eta_j - eta_i) + (grad eta_j - grad eta_i) . (x_i - x_j) `high`], summed as
/// [`pair`] is: -g grad eta exactly for a linear surface however much the depth varies
/// across the pair. [`crate::equations::riemann::force`] takes it at a free edge, where the
/// depth falls to zero within a kernel: there the impedance weight of the pressure sum,
/// w = Z_i / (Z_i + Z_j) ~ (A_i / A_j)^(3/2), all but removes the force on the shallowest
/// particle, and the shoreline of Thacker's oscillation left its edge particles behind (52 dx
/// off after three periods). In the interior the impedance-weighted form is kept: the surface
/// form grew a lake at rest around an island from round-off to 4e-3 m/s in 2D.
#[inline(always)]
pub fn surface_pair<R: Real, const D: usize>(
    cloud: &Cloud<R, D>,
    k: usize,
    j: usize,
    r: &Vector<R, D>,
    gravity: R,
    high: R,
) -> R {
    let (ai, aj) = (cloud.depth[k], cloud.depth[j]);
    let eta = aj + cloud.bed[j] - ai - cloud.bed[k];
    let slope = cloud.grad[j] + cloud.grad_bed[j] - cloud.grad[k] - cloud.grad_bed[k];
    gravity * ai * (eta + slope.dot(r) * high)
}
