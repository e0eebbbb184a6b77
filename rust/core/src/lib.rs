//! # shallowsph-core
//!
//! Shallow-water Smoothed Particle Hydrodynamics in one and two dimensions: the water depth is
//! the SPH density, particles carry water volumes, and the Lagrangian shallow-water equations
//!
//! ```text
//! dA/dt = -A div v,    dv/dt = -g grad A,    dx/dt = v
//! ```
//!
//! are solved with leapfrog time stepping on a cell-linked neighbour list, in parallel with
//! rayon. This crate is pure Rust; the Python package `shallowsph` wraps it.
//!
//! The code is one source for both dimensions (`const D: usize`) and both precisions
//! (`R: Real`); the choice is made once by the caller.
//!
//! ```
//! use shallowsph_core::{Config, Domain, InitialState, Side, Simulation, Vector};
//!
//! // A 1D channel [0, 10] m with a Gaussian hump on 1 m of still water, walls at both ends.
//! let dx = 0.1;
//! let position: Vec<Vector<f64, 1>> =
//!     (0..100).map(|i| Vector::<f64, 1>::new((i as f64 + 0.5) * dx)).collect();
//! let depth = position.iter().map(|x| 1.0 + 0.01 * (-(x[0] - 5.0).powi(2)).exp()).collect();
//! let initial = InitialState {
//!     velocity: vec![Vector::zeros(); 100],
//!     area: vec![dx; 100],
//!     position,
//!     depth,
//! };
//! let domain = Domain {
//!     lo: Vector::<f64, 1>::new(0.0),
//!     hi: Vector::<f64, 1>::new(10.0),
//!     sides: [[Side::Wall, Side::Wall]],
//! };
//! let mut sim = Simulation::new(domain, initial, Config::default()).unwrap();
//! let before = sim.diagnostics().volume;
//! sim.advance(1.0, None).unwrap();
//! assert_eq!(sim.time(), 1.0);
//! assert_eq!(sim.diagnostics().volume, before); // water volume is conserved exactly
//! ```

pub mod boundary;
pub mod config;
pub mod engine;
pub mod equations;
pub mod error;
pub mod integrator;
pub mod kernels;
pub mod math;
pub mod neighbours;
pub mod particles;
pub mod refinement;
pub mod scheme;
pub mod simulation;
pub mod terrain;

pub use boundary::absorbing::{CornerRule, Layer, Layers, Profile};
pub use boundary::incident::{Field, Incident, WaveField, WaveState};
pub use boundary::{Domain, Side};
pub use config::{Config, Formulation, Options, SmoothingLength, Value, ViscosityKind};
pub use engine::Checkpoint;
pub use equations::pressure::PressureForm;
pub use equations::viscosity::MorrisMonaghan;
pub use error::{Error, Result};
pub use kernels::KernelKind;
pub use math::{Real, Vector};
pub use particles::{ColumnData, ColumnKind, ColumnRef, InitialState, State};
pub use simulation::{Diagnostics, Simulation};
pub use terrain::{Raster, Terrain};
