//! The physical terms, one per file (the pair sums; the schemes in [`crate::scheme`] assemble
//! them), each evaluated as a gather over neighbours so that every
//! particle's sums are taken in a fixed order (bitwise identical results for any thread count).
//!
//! - [`depth`]: water depth by kernel summation with variable smoothing length (Newton-Raphson
//!   on h, grad-h factor Omega); Rodriguez-Paz & Bonet (2005), Vacondio et al. (2012).
//! - [`bed`]: the bed-slope term, balanced with the pressure term for a lake at rest.
//! - [`continuity`]: the evolved depth's rate dA/dt = -A div v.
//! - [`overlap`]: the depth of particles whose areas overlap (the swash packs them) relaxed up
//!   to what their water fills.
//! - [`pressure`]: the pressure gradient in the forms the [`crate::config::Formulation`]s
//!   need, with the artificial viscosity.
//! - [`friction`]: Manning's bed friction, integrated exactly over a step.
//! - [`invariant`]: the free edge's bound on u . n + 2 c where a front is refined.
//! - [`riemann`]: the Riemann-solver pair terms (depth flux, pressure) and corrected gradients.
//! - [`shifting`]: particle shifting down the concentration gradient (the arrangement's
//!   disorder).
//! - [`shoreline`]: the dry side's pressure at the free edge of the water.
//! - [`viscosity`]: artificial viscosity, Monaghan (1992) or Lax-Friedrichs (Ata & Soulaimani
//!   2005), with the Morris & Monaghan (1997) switch.

pub mod bed;
pub mod continuity;
pub mod depth;
pub mod friction;
pub mod invariant;
pub mod overlap;
pub mod pressure;
pub mod riemann;
pub mod shifting;
pub mod shoreline;
pub mod viscosity;
