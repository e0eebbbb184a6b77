//! Particle shifting: each particle moves a little down the gradient of the particles'
//! concentration, so that a disordered arrangement relaxes toward one whose areas fill the
//! space evenly (Lind et al. 2012; Skillen et al. 2013, in incompressible SPH).
//!
//! The Riemann scheme's smooth-flow pressure sum is consistent, and no consistent pair of
//! divergence and gradient is also exactly adjoint on a disordered arrangement: there the
//! two trade energy with the positions, and a lake at rest on a 1D jitter, or on a
//! structured 2D one, grew from round-off (docs/scheme.md, findings 12 and 13). The adjoint
//! coupling slows that; shifting takes away what it feeds on, the disorder itself.
//!
//! The concentration is C_i = sum_j V_j W_ij (V_j = m_j / A_j, the particles' areas), 1
//! wherever the areas fill the space evenly: its gradient is zero on a lattice and on any
//! smoothly compressed or stretched arrangement whose areas follow the spacing (behind a
//! bore, in a rarefaction), and of the disorder's size on a jitter. A particle moves by
//!
//! ```text
//! dr_i = -kappa h_i c_i dt grad C_i,    grad C_i = sum_j V_j grad W_ij,
//! ```
//!
//! a diffusion of the positions at kappa h c, independent of the step, and carries its
//! depth to where it now stands, A_i += grad A_i . dr_i (the corrected gradient of the
//! step's last evaluation). Its velocity it keeps: the shift changes no particle's water
//! or momentum, so volume stays exact and the conservative pressure form keeps momentum to
//! round-off. Where the support is cut (a free edge) the concentration's gradient is the
//! edge's, not disorder's: the shift is weighted out there by
//! [`crate::equations::riemann::full_support`].

use crate::math::{Real, Vector};

/// The displacement dr = -kappa h c dt grad C of a particle with smoothing length `h`, wave
/// speed `sound` and concentration gradient `gradient` over a step `dt`.
#[inline]
pub fn displacement<R: Real, const D: usize>(
    gradient: &Vector<R, D>,
    h: R,
    sound: R,
    dt: R,
    kappa: R,
) -> Vector<R, D> {
    gradient * (-kappa * h * sound * dt)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_particle_moves_down_the_concentration_gradient_by_kappa_h_c_dt() {
        let g = Vector::<f64, 2>::new(2.0, -1.0);
        let dr = displacement(&g, 0.1, 3.0, 0.01, 0.05);
        assert!((dr - Vector::<f64, 2>::new(-3e-4, 1.5e-4)).norm() < 1e-18);
    }
}
