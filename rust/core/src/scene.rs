//! What a simulation is asked to model: the initial particles and the numerical options.

use crate::equations::forces::PressureForm;
use crate::equations::viscosity::MorrisMonaghan;
use crate::error::{Error, Result};
use crate::kernel::KernelKind;
use crate::math::{Real, Vector};

/// How the summation formulation chooses each particle's smoothing length.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SmoothingLength {
    /// h_i = eta (m_i / A_i)^(1/D), solved with the depth by Newton-Raphson each step, with
    /// grad-h terms: the kernel follows the water as it spreads or piles up (bores, dam breaks).
    Variable,
    /// h_i fixed at its initial value: one kernel sum per particle and one kernel gradient per
    /// pair (at the pair's mean h), with the pressure gradient in the given form (see
    /// [`crate::equations::forces::summation_fixed`]). Cheaper; the resolution does not adapt.
    Fixed(PressureForm),
}

/// How the water depth is obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formulation {
    /// Depth by kernel summation. Conserves water volume exactly and momentum to round-off;
    /// the standard for scenes without layers (with a variable smoothing length).
    Summation(SmoothingLength),
    /// Depth evolved by the continuity equation with a fixed smoothing length; the depth is a
    /// state variable an absorbing layer's sink can act on. Volume is conserved exactly, and
    /// momentum too with [`PressureForm::Symmetric`].
    Continuity(PressureForm),
}

/// Artificial viscosity form.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViscosityKind {
    /// None at all (smooth linear waves only).
    None,
    /// Monaghan (1992), coefficient alpha.
    Monaghan,
    /// Lax-Friedrichs, PySPH's default for shallow water (alpha scales it; 1 is the plain form).
    LaxFriedrichs,
}

/// Numerical options; every field has a documented default in [`Config::default`].
#[derive(Clone, Debug, PartialEq)]
pub struct Config<R: Real> {
    /// Smoothing kernel.
    pub kernel: KernelKind,
    /// Smoothing length over initial particle spacing, h = smoothing * dx.
    pub smoothing: R,
    /// Courant number of dt = cfl * min_i h_i / (c_i + |v_i|).
    pub cfl: R,
    /// Gravitational acceleration g [m/s^2].
    pub gravity: R,
    /// Depth formulation.
    pub formulation: Formulation,
    /// Artificial viscosity form.
    pub viscosity: ViscosityKind,
    /// Viscosity coefficient alpha (the initial value when a switch is on).
    pub alpha: R,
    /// Morris-Monaghan switch for alpha, or `None` for a constant alpha.
    pub switch: Option<MorrisMonaghan<R>>,
    /// Worker threads; `None` uses every core.
    pub threads: Option<usize>,
    /// Keep a copy of the state before each step, put back if the step diverges (one more
    /// state's worth of memory, 96 B per particle in 2D at f64). Without it a diverged run
    /// is left in its diverged state.
    pub rollback: bool,
}

impl<R: Real> Default for Config<R> {
    fn default() -> Self {
        Self {
            kernel: KernelKind::WendlandC2,
            smoothing: R::of(1.3),
            cfl: R::of(0.3),
            gravity: R::of(9.81),
            formulation: Formulation::Summation(SmoothingLength::Variable),
            viscosity: ViscosityKind::Monaghan,
            alpha: R::one(),
            switch: Some(MorrisMonaghan {
                alpha_min: R::zero(),
                alpha_max: R::one(),
                decay: R::of(0.2),
            }),
            threads: None,
            rollback: true,
        }
    }
}

impl<R: Real> Config<R> {
    /// Checks every option is in range.
    pub fn validate(&self) -> Result<()> {
        let positive = |name: &str, x: R| {
            if x.is_finite() && x > R::zero() {
                Ok(())
            } else {
                Err(Error::invalid(
                    name,
                    format!("must be a finite number > 0, got {x}"),
                ))
            }
        };
        positive("smoothing", self.smoothing)?;
        positive("cfl", self.cfl)?;
        positive("gravity", self.gravity)?;
        if self.smoothing < R::of(0.8) || self.smoothing > R::of(4.0) {
            return Err(Error::invalid(
                "smoothing",
                format!(
                    "h/dx = {} is outside [0.8, 4]: below, a kernel sees too few neighbours to \
                     be consistent; above, it costs (h/dx)^D times more for nothing",
                    self.smoothing
                ),
            ));
        }
        if self.cfl > R::one() {
            return Err(Error::invalid(
                "cfl",
                format!("leapfrog is unstable for cfl > 1, got {}", self.cfl),
            ));
        }
        if !(self.alpha.is_finite() && self.alpha >= R::zero()) {
            return Err(Error::invalid(
                "alpha",
                format!("must be >= 0, got {}", self.alpha),
            ));
        }
        if let Some(s) = self.switch {
            if !(s.alpha_min >= R::zero() && s.alpha_min <= s.alpha_max && s.alpha_max.is_finite())
            {
                return Err(Error::invalid(
                    "alpha_min, alpha_max",
                    format!(
                        "need 0 <= alpha_min <= alpha_max, got {} and {}",
                        s.alpha_min, s.alpha_max
                    ),
                ));
            }
            positive("switch decay", s.decay)?;
        }
        if self.threads == Some(0) {
            return Err(Error::invalid(
                "threads",
                "must be at least 1 (or None for all cores)",
            ));
        }
        Ok(())
    }
}

/// The initial particles: positions, velocities, depths and the area each one stands for.
#[derive(Clone, Debug, PartialEq)]
pub struct InitialState<R: Real, const D: usize> {
    /// Position [m], inside the domain.
    pub position: Vec<Vector<R, D>>,
    /// Depth-averaged velocity [m/s].
    pub velocity: Vec<Vector<R, D>>,
    /// Water depth A [m], > 0.
    pub depth: Vec<R>,
    /// Bed area the particle stands for, dx^D on a lattice [m^D]; water volume = depth * area.
    pub area: Vec<R>,
}

impl<R: Real, const D: usize> InitialState<R, D> {
    /// Checks shapes and values.
    pub fn validate(&self) -> Result<()> {
        let n = self.position.len();
        if n == 0 {
            return Err(Error::invalid(
                "position",
                "a scene needs at least one particle",
            ));
        }
        for (name, len) in [
            ("velocity", self.velocity.len()),
            ("depth", self.depth.len()),
            ("area", self.area.len()),
        ] {
            if len != n {
                return Err(Error::invalid(
                    name,
                    format!("has {len} entries for {n} particles"),
                ));
            }
        }
        for i in 0..n {
            if !self.position[i].iter().all(|x| x.is_finite()) {
                return Err(Error::invalid(
                    "position",
                    format!("particle {i} is not finite"),
                ));
            }
            if !self.velocity[i].iter().all(|x| x.is_finite()) {
                return Err(Error::invalid(
                    "velocity",
                    format!("particle {i} has a non-finite velocity"),
                ));
            }
            if !(self.depth[i].is_finite() && self.depth[i] > R::zero()) {
                return Err(Error::invalid(
                    "depth",
                    format!(
                        "particle {i} has depth {}; water depth must be finite and > 0 \
                         (dry beds are not modelled)",
                        self.depth[i]
                    ),
                ));
            }
            if !(self.area[i].is_finite() && self.area[i] > R::zero()) {
                return Err(Error::invalid(
                    "area",
                    format!("particle {i} has area {}", self.area[i]),
                ));
            }
        }
        Ok(())
    }
}
