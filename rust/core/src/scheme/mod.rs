//! Schemes: how the rates of the shallow-water equations are evaluated on the particles.
//!
//! A scheme assembles the terms of [`crate::equations`] it needs and says where the layers'
//! depth sink falls in its step; the leapfrog in [`crate::integrator`] is the same for all.
//! To add one: a type implementing [`Scheme`] (or, for an evolved depth, [`EvolvedDepth`],
//! which [`Evolved`] turns into a scheme) in a file of its own, a variant of [`AnyScheme`]
//! and of [`crate::config::Formulation`] that selects it.

pub mod continuity;
pub mod riemann;
pub mod summation;

pub use continuity::Continuity;
pub use riemann::Riemann;
pub use summation::Summation;

use crate::config::Formulation;
use crate::engine::Engine;
use crate::error::Result;
use crate::math::Real;

/// A way of evaluating the rates (dv/dt, and dA/dt where the depth evolves) and the next dt.
pub trait Scheme<R: Real, const D: usize> {
    /// Prepares t = 0 (e.g. calibrates the water volumes) and evaluates the rates there.
    fn start(&self, e: &mut Engine<R, D>) -> Result<()>;

    /// The share of a step `dt` of the layers' depth sink applied before the drift; the
    /// scheme applies the rest itself in [`Scheme::evaluate`].
    fn depth_sink_before_drift(&self, dt: R) -> R;

    /// After the drift of a step `dt`: the rates at the new positions and the next dt (and,
    /// for an evolved depth, the depth's own drift and the rest of the sink).
    fn evaluate(&self, e: &mut Engine<R, D>, dt: R) -> Result<()>;

    /// Builds the neighbour cloud at the current state without changing it (after a restore,
    /// so that interpolation has a cloud to read).
    fn rebuild(&self, e: &mut Engine<R, D>) -> Result<()>;
}

/// A scheme whose depth is a state variable drifted by its own rate (fixed h): it supplies
/// the rates at the new positions; the step around them is the same for all such schemes.
pub trait EvolvedDepth<R: Real, const D: usize> {
    /// Builds the cloud at the current positions, evaluates dA/dt with the half-step velocity
    /// (the state's after the drift), drifts the depth over `step` (none at t = 0) with the second half of the
    /// layers' depth sink, and evaluates the forces at the new depth and the next dt.
    fn evaluate_at(&self, e: &mut Engine<R, D>, step: Option<R>) -> Result<()>;

    /// Builds the neighbour cloud at the current state without changing it, with whatever
    /// of the last evaluation the next step reads (see [`Scheme::rebuild`]).
    fn rebuild(&self, e: &mut Engine<R, D>) -> Result<()> {
        e.build_cloud(R::one())
    }
}

/// An [`EvolvedDepth`] scheme as a [`Scheme`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evolved<S>(pub S);

impl<R: Real, const D: usize, S: EvolvedDepth<R, D>> Scheme<R, D> for Evolved<S> {
    fn start(&self, e: &mut Engine<R, D>) -> Result<()> {
        self.0.evaluate_at(e, None)
    }

    /// Half the sink acts on the depth before its drift, half after.
    fn depth_sink_before_drift(&self, dt: R) -> R {
        R::of(0.5) * dt
    }

    /// The continuity equation takes the half-step velocity, the state's after the drift
    /// (Stormer-Verlet for the depth-velocity pair; see `Continuity::evaluate_at`).
    fn evaluate(&self, e: &mut Engine<R, D>, dt: R) -> Result<()> {
        self.0.evaluate_at(e, Some(dt))
    }

    fn rebuild(&self, e: &mut Engine<R, D>) -> Result<()> {
        self.0.rebuild(e)
    }
}

/// The scheme a [`Formulation`] selects.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AnyScheme {
    /// Depth by kernel summation.
    Summation(Summation),
    /// Depth by the continuity equation.
    Continuity(Evolved<Continuity>),
    /// Depth by the continuity equation with Riemann-solver fluxes.
    Riemann(Evolved<Riemann>),
}

impl AnyScheme {
    /// The scheme of `formulation`.
    pub fn new(formulation: Formulation) -> Self {
        match formulation {
            Formulation::Summation(h) => Self::Summation(Summation { h }),
            Formulation::Continuity(form) => Self::Continuity(Evolved(Continuity { form })),
            Formulation::Riemann(form) => Self::Riemann(Evolved(Riemann { form })),
        }
    }
}

macro_rules! each {
    ($self:expr, $s:ident => $body:expr) => {
        match $self {
            AnyScheme::Summation($s) => $body,
            AnyScheme::Continuity($s) => $body,
            AnyScheme::Riemann($s) => $body,
        }
    };
}

impl<R: Real, const D: usize> Scheme<R, D> for AnyScheme {
    fn start(&self, e: &mut Engine<R, D>) -> Result<()> {
        each!(self, s => s.start(e))
    }
    fn depth_sink_before_drift(&self, dt: R) -> R {
        each!(self, s => Scheme::<R, D>::depth_sink_before_drift(s, dt))
    }
    fn evaluate(&self, e: &mut Engine<R, D>, dt: R) -> Result<()> {
        each!(self, s => s.evaluate(e, dt))
    }
    fn rebuild(&self, e: &mut Engine<R, D>) -> Result<()> {
        each!(self, s => s.rebuild(e))
    }
}
