//! Overlap relaxation: the depth of a particle whose neighbours' areas overlap at it rises
//! toward what its water, packed into the space it has, is deep.
//!
//! The evolved depth (A_i by the continuity equation) and the positions can drift apart: the
//! particles' areas V_j = m_j / A_j then no longer tile the space. Their concentration
//!
//! ```text
//! C_i = sum_j V_j W_ij    (the particle itself included)
//! ```
//!
//! is 1 where they tile it (1 + 3e-3 on a lattice at h = 1.3-1.5 dx), less at a free edge,
//! where the kernel's support is cut, and more where the areas overlap. Over a bed the swash
//! packs the particles at its front: in a 1D flume with regular breaking waves on a 1:10 beach
//! (docs/coast.md) the front's particles stood 0.15 dx apart with the areas of 0.6-1 dx and
//! C = 4-6 after 60 s; that water did not show in the depth, the front was a cliff that did
//! not spread, and the beach above the still shoreline dried while the reference
//! finite-volume run kept 0.03 m^2 of water on it. The continuity equation's corrected
//! divergence is the kernel-smoothed one: a packing within the support, and the one-sided
//! divergence at a free edge, leave the depth where it was. Shifting the particles apart
//! (`shifting`, [`crate::equations::shifting`]) is no cure there: at an edge the shift is
//! weighted out, and the particles behind it are pushed into the edge.
//!
//! So where C_i exceeds 1 + [`TOLERANCE`] the depth relaxes toward A_i C_i / (1 + TOLERANCE)
//! at the rate kappa c_i / h_i (c the wave speed):
//!
//! ```text
//! A_i <- A_i [1 + min(1, kappa c_i dt / h_i) (C_i - 1 - TOLERANCE) / (1 + TOLERANCE)],
//! ```
//!
//! The water m_i stays (volume is exact); the particle's area m_i / A_i shrinks to what its
//! neighbours leave it, and the raised depth's pressure spreads the packed water as the
//! continuum would. An edge only lowers C, so the relaxation never acts on an edge's
//! incompleteness, and it never lowers a depth: a stretched arrangement (C < 1) is the
//! continuity equation's to follow. The tolerance leaves the disorder SPH runs on alone: a
//! 0.3 dx jitter of a lattice gives C = 0.84-1.17 (0.1 dx: 0.94-1.06), and a lake at rest on
//! it stays at rest to round-off.

use crate::math::Real;

/// The overlap C_i - 1 beyond which the depth relaxes: above the 1.17 of a lattice jittered
/// by 0.3 dx.
pub const TOLERANCE: f64 = 0.25;

/// The factor by which the depth of a particle with concentration `concentration`, depth
/// `depth`, smoothing length `h` changes over a step `dt` with the coefficient `kappa`
/// (1 unless the concentration exceeds 1 + [`TOLERANCE`]).
#[inline]
pub fn depth_factor<R: Real>(concentration: R, depth: R, h: R, gravity: R, kappa: R, dt: R) -> R {
    let limit = R::one() + R::of(TOLERANCE);
    if concentration <= limit || depth <= R::zero() {
        return R::one();
    }
    let share = (kappa * (gravity * depth).sqrt() * dt / h).min(R::one());
    R::one() + share * (concentration - limit) / limit
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_an_overlap_beyond_the_tolerance_raises_the_depth() {
        let (g, h, kappa) = (9.81, 0.026, 0.1);
        // A lattice, a jitter, an edge: nothing.
        for c in [1.003, 1.17, 1.25, 0.5, 0.0] {
            assert_eq!(depth_factor(c, 0.1, h, g, kappa, 1e-3), 1.0);
        }
        // Packed: toward C / 1.25 at the rate kappa c / h.
        let (depth, dt) = (0.1f64, 1e-3);
        let share = kappa * (g * depth).sqrt() * dt / h;
        let f = depth_factor(4.0, depth, h, g, kappa, dt);
        assert!((f - (1.0 + share * (4.0 - 1.25) / 1.25)).abs() < 1e-15);
        // A long step goes all the way and no further: the packing's C falls to 1.25.
        assert!((depth_factor(4.0, depth, h, g, kappa, 10.0) - 4.0 / 1.25).abs() < 1e-15);
    }
}
