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
//! rises above the surface. That is right for a level surface, a shoreline at rest, but not
//! for a film on a slope, whose surface rises with the bed: at its back, up the slope, the
//! reconstruction left A_i - 2 h s of its depth to push with, at its front all of it, and a
//! film released on a 1:10 plane ran ahead of free fall by a constant 2.5 % of the slope's
//! pull at dx 0.01 (the reconstruction's known limitation where the depth is comparable to
//! the bed's rise over its reach; Delestre et al. 2012). So the surface is continued to the
//! outside point with its own slope, limited to between level and parallel to the bed,
//!
//! ```text
//! A* = min(A_i, max(0, eta_i + clamp(grad eta_i . d, 0, grad z_i . d) - z_out)),  d = x_out - x_i
//! ```
//!
//! (clamp between the two bounds in either order), and never less than the reconstruction's
//! A*: the reconstruction's depth for a level surface, the whole depth for a surface
//! parallel to the bed, and on a flat or falling bed the whole depth as before. The
//! particle is therefore pushed by the conservative sum's free-surface part,
//! 2 P sum_j V_j B-bar_ij grad W_ij, with the pressure of that depth, P(A*) = g A*^2 / 2,
//! by its edge weight e_i (zero for a full support). [`dry_side`] returns e_i A* / A_i. A
//! front spreads as SPH's free surface makes it, while a shoreline at rest keeps the
//! consistent sum that the bed term balances exactly, and stays at rest.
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
/// = sum_j V_j grad W_ij (pointing into the water), edge weight `edge`, and corrected
/// surface and bed gradients `grad_surface` and `grad_bed`.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn dry_side<R: Real, const D: usize>(
    bed: &Raster<R, D>,
    x: &Vector<R, D>,
    depth: R,
    bed_here: R,
    h: R,
    completeness: &Vector<R, D>,
    edge: R,
    grad_surface: &Vector<R, D>,
    grad_bed: &Vector<R, D>,
) -> R {
    let norm = completeness.norm();
    if edge == R::zero() || norm == R::zero() || depth <= R::zero() {
        return R::zero();
    }
    let reach = -completeness * (R::of(SUPPORT) * h / norm);
    let outside = x + reach;
    // The surface continued to the outside point with its own slope, limited to between
    // level (0) and parallel to the bed: a shoreline at rest (a level surface) keeps the
    // hydrostatic reconstruction's depth, and a film on a slope (its surface parallel to
    // the bed) pushes with its whole depth at its back as at its front.
    let (rise, along) = (grad_surface.dot(&reach), grad_bed.dot(&reach));
    let rise = if along > R::zero() {
        rise.max(R::zero()).min(along)
    } else {
        rise.min(R::zero()).max(along)
    };
    // Never less than the reconstruction's own depth (ground falling away beyond the edge:
    // all of it; a step or a curved bed must not take more away than a plane would).
    let ground = bed.at(&outside);
    let reconstructed = depth + bed_here - bed_here.max(ground);
    let pushing = (depth + bed_here + rise - ground)
        .max(reconstructed)
        .max(R::zero());
    edge * (pushing / depth).min(R::one())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plane rising 0.1 along x, an edge particle at x = 1 with h = 0.05 (its support
    /// reaches 0.1 m beyond the edge: 0.01 m of rise), 5 mm deep, edge weight 1.
    fn weight(facing: f64, surface_slope: f64) -> f64 {
        let bed = Raster {
            origin: Vector::<f64, 1>::new(0.0),
            spacing: Vector::<f64, 1>::new(2.0),
            shape: [2],
            values: vec![0.0, 0.2],
        };
        let x = Vector::<f64, 1>::new(1.0);
        // The incompleteness points into the water, away from the side the edge faces.
        let completeness = Vector::<f64, 1>::new(-facing);
        let slope = Vector::<f64, 1>::new(0.1);
        let surface = Vector::<f64, 1>::new(surface_slope);
        dry_side(
            &bed,
            &x,
            0.005,
            0.1,
            0.05,
            &completeness,
            1.0,
            &surface,
            &slope,
        )
    }

    #[test]
    fn a_level_surface_keeps_the_reconstructions_depth_and_a_film_its_own() {
        // A shoreline at rest facing up the slope: the ground 0.1 m out stands 0.01 m
        // above the bed, above the surface: nothing to push with.
        assert_eq!(weight(1.0, 0.0), 0.0);
        // A film (its surface parallel to the bed) pushes with its whole depth up the slope
        // and down it; a surface between the two pushes with what the continued surface
        // leaves above the ground.
        assert!((weight(1.0, 0.1) - 1.0).abs() < 1e-12);
        assert!((weight(-1.0, 0.1) - 1.0).abs() < 1e-12);
        assert!(
            (weight(1.0, 0.07) - 0.4).abs() < 1e-12,
            "{}",
            weight(1.0, 0.07)
        );
        // Facing down the slope, a level surface has all its depth (the ground falls away).
        assert!((weight(-1.0, 0.0) - 1.0).abs() < 1e-12);
    }
}
