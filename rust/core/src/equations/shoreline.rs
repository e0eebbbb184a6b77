//! The free edge of the water: where a particle's dry side pushes it, at a front running onto
//! dry ground, and where it does not, at a shoreline at rest.
//!
//! A particle at the edge of the water has neighbours on one side only. The consistent
//! pressure sum of [`crate::equations::riemann::force`] takes one-sided differences, so it
//! sees no drop of the surface beyond the edge: a dam break onto a dry bed would not move.
//! The conservative sum, with no background pressure, does see it: its kernel sum is
//! incomplete at the edge, and the missing neighbours act as water of zero pressure, which
//! is the free-surface condition of SPH. Which of the two the edge needs depends on the
//! ground beyond it. By the hydrostatic reconstruction of Audusse et al. (2004), water of
//! depth A_i standing against ground at max(z_i, z_out) (z_out sampled at the far end of the
//! kernel's support beyond the edge, 2h away: for a particle whose support reaches over a
//! shoreline at rest that is dry ground above the surface) has the depth
//!
//! ```text
//! A* = max(0, eta_i - max(z_i, z_out))
//! ```
//!
//! left to push with: all of A_i on a flat or falling bed, nothing where the ground outside
//! rises above the surface. The particle is therefore pushed by the conservative sum's
//! free-surface part, 2 P sum_j V_j B-bar_ij grad W_ij, with the pressure of that depth,
//! P(A*) = g A*^2 / 2, by its edge weight e_i (zero for a full support). [`dry_side`] returns
//! e_i A* / A_i. A front spreads as SPH's free surface makes it,
//! while a shoreline at rest keeps the consistent sum that the bed term balances exactly, and
//! stays at rest.
//!
//! That is the only weight the push has (in the default pressure form,
//! [`crate::equations::riemann::force`]). It used to act by the larger of this weight and
//! the shock sensor, which the swash sets on and off as it compresses and expands, and a
//! force of the whole pressure that a switch turns on in one phase of the motion and off in
//! the other does work over a cycle: waves in a closed basin with a beach gained energy at
//! every runup (a 1 cm hump's wave energy 182x its start after 120 s at dx 0.02, faster as dx
//! fell). With the push as above, and the blend's conservative side about each particle's own
//! pressure, the basin loses energy at every resolution measured down to dx 0.01
//! (docs/coast.md, "Energy at a moving shoreline"). With g A_i A* for P(A*), a stronger push,
//! it grew again at dx 0.01.

use crate::kernels::SUPPORT;
use crate::math::{Real, Vector};
use crate::terrain::Raster;

/// The weight in [0, 1] of the conservative pressure sum at a particle at `x` with depth
/// `depth` on the bed `bed_here`, smoothing length `h`, kernel incompleteness `completeness`
/// = sum_j V_j grad W_ij (pointing into the water) and edge weight `edge`.
#[inline]
pub fn dry_side<R: Real, const D: usize>(
    bed: &Raster<R, D>,
    x: &Vector<R, D>,
    depth: R,
    bed_here: R,
    h: R,
    completeness: &Vector<R, D>,
    edge: R,
) -> R {
    let norm = completeness.norm();
    if edge == R::zero() || norm == R::zero() || depth <= R::zero() {
        return R::zero();
    }
    let outside = x - completeness * (R::of(SUPPORT) * h / norm);
    let ground = bed_here.max(bed.at(&outside));
    let pushing = (depth + bed_here - ground).max(R::zero());
    edge * (pushing / depth).min(R::one())
}
