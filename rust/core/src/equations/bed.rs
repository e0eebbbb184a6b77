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
