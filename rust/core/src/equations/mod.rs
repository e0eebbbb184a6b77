//! The physical terms, one per file, each evaluated as a gather over neighbours so that every
//! particle's sums are taken in a fixed order (bitwise identical results for any thread count).
//!
//! - [`depth`]: water depth by kernel summation with variable smoothing length (Newton-Raphson
//!   on h, grad-h factor Omega); Rodriguez-Paz & Bonet (2005), Vacondio et al. (2012).
//! - [`forces`]: pressure gradient (and, for the evolved-depth formulation, the continuity
//!   equation) in the forms the [`crate::scene::Formulation`]s need.
//! - [`viscosity`]: artificial viscosity, Monaghan (1992) or Lax-Friedrichs (Ata & Soulaimani
//!   2005), with the Morris & Monaghan (1997) switch.

pub mod depth;
pub mod forces;
pub mod viscosity;

use crate::math::{heap_bytes, Real, Vector};
use viscosity::Viscosity;

/// Particles and their wall images, stored in neighbour-grid order for the pair loops.
#[derive(Clone, Debug, Default)]
pub struct Cloud<R: Real, const D: usize> {
    /// Position [m].
    pub x: Vec<Vector<R, D>>,
    /// Velocity [m/s] at the time the derivatives are evaluated.
    pub v: Vec<Vector<R, D>>,
    /// Water depth A [m].
    pub depth: Vec<R>,
    /// Water volume carried by the particle, the SPH "mass" m [m^(D+1)].
    pub mass: Vec<R>,
    /// Smoothing length h [m].
    pub h: Vec<R>,
    /// Grad-h factor Omega (summation formulation; 1 otherwise).
    pub omega: Vec<R>,
    /// Artificial viscosity coefficient alpha.
    pub alpha: Vec<R>,
    /// Wave speed c = sqrt(g A) [m/s].
    pub sound: Vec<R>,
    /// Index of the real particle this entry is (or mirrors).
    pub source: Vec<u32>,
    /// Zero for a real particle; otherwise the ghost's mirror axes (see `boundary::Ghosts`).
    pub flip: Vec<u8>,
}

impl<R: Real, const D: usize> Cloud<R, D> {
    /// Number of entries (particles and ghosts).
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether the cloud is empty.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The artificial viscosity Pi_ij of entries `k` and `j` (`vr` = v_ij . x_ij, `r2` =
    /// |x_ij|^2) at smoothing length `h`, with the pair's mean wave speed, depth and alpha.
    #[inline(always)]
    pub fn viscosity<V: Viscosity<R>>(
        &self,
        viscosity: V,
        k: usize,
        j: usize,
        vr: R,
        r2: R,
        h: R,
    ) -> R {
        let half = R::of(0.5);
        viscosity.pi(
            vr,
            r2,
            h,
            half * (self.sound[k] + self.sound[j]),
            half * (self.depth[k] + self.depth[j]),
            half * (self.alpha[k] + self.alpha[j]),
        )
    }

    /// Heap bytes held.
    pub fn memory_bytes(&self) -> usize {
        heap_bytes(&self.x)
            + heap_bytes(&self.v)
            + heap_bytes(&self.depth)
            + heap_bytes(&self.mass)
            + heap_bytes(&self.h)
            + heap_bytes(&self.omega)
            + heap_bytes(&self.alpha)
            + heap_bytes(&self.sound)
            + heap_bytes(&self.source)
            + heap_bytes(&self.flip)
    }

    /// Empties every column, keeping the allocations.
    pub fn clear(&mut self) {
        self.x.clear();
        self.v.clear();
        self.depth.clear();
        self.mass.clear();
        self.h.clear();
        self.omega.clear();
        self.alpha.clear();
        self.sound.clear();
        self.source.clear();
        self.flip.clear();
    }
}
