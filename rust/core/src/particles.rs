//! The particle state, its columns declared once.
//!
//! [`State`] is a struct of arrays in the order the particles were given. Its columns are
//! listed once, in the `columns!` invocation below (name, element type, kind and whether
//! every particle must have one); cloning, copying, memory accounting,
//! length checks and the generic column access that checkpoints use all follow from that
//! list, so a new per-particle field is one line here.

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::math::{heap_bytes, par_copy, retain, Real, Vector};

/// What one column holds per particle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColumnKind {
    /// A number per particle.
    Scalar,
    /// A `D`-vector per particle.
    Vector,
}

/// A borrowed column, for writing it out.
#[derive(Clone, Copy, Debug)]
pub enum ColumnRef<'a, R: Real, const D: usize> {
    /// A number per particle.
    Scalar(&'a [R]),
    /// A vector per particle.
    Vector(&'a [Vector<R, D>]),
}

/// An owned column, for reading it back.
#[derive(Clone, Debug)]
pub enum ColumnData<R: Real, const D: usize> {
    /// A number per particle.
    Scalar(Vec<R>),
    /// A vector per particle.
    Vector(Vec<Vector<R, D>>),
}

macro_rules! columns {
    ($( $(#[$doc:meta])* $field:ident : $ty:ty, $kind:ident, $required:literal; )*) => {
        /// Per-particle state in the order the particles were given (struct of arrays).
        #[derive(Debug, Default)]
        pub struct State<R: Real, const D: usize> {
            $( $(#[$doc])* pub $field: Vec<$ty>, )*
        }

        impl<R: Real, const D: usize> State<R, D> {
            /// Every column's name and kind, in declaration order.
            pub const COLUMNS: &'static [(&'static str, ColumnKind)] =
                &[$( (stringify!($field), ColumnKind::$kind), )*];

            /// Heap bytes held.
            pub fn memory_bytes(&self) -> usize {
                0 $( + heap_bytes(&self.$field) )*
            }

            /// Every column, borrowed, with its name.
            pub fn columns(&self) -> Vec<(&'static str, ColumnRef<'_, R, D>)> {
                vec![$( (stringify!($field), ColumnRef::$kind(&self.$field)), )*]
            }

            /// A state from its columns; `column(name, kind)` supplies each one.
            pub fn from_columns(
                mut column: impl FnMut(&'static str, ColumnKind) -> Result<ColumnData<R, D>>,
            ) -> Result<Self> {
                let state = Self {
                    $( $field: match column(stringify!($field), ColumnKind::$kind)? {
                        ColumnData::$kind(c) => c,
                        _ => return Err(Error::invalid(
                            stringify!($field),
                            concat!("must be a ", stringify!($kind), " column"),
                        )),
                    }, )*
                };
                state.check_lengths()?;
                Ok(state)
            }

            /// Appends a copy of particle `i` to every column that has entries (an optional
            /// column left empty stays empty).
            pub fn push_copy(&mut self, i: usize) {
                $( if !self.$field.is_empty() {
                    let value = self.$field[i];
                    self.$field.push(value);
                } )*
            }

            /// Keeps the particles whose entry of `keep` is true, in their order (every column
            /// that has entries).
            pub fn retain(&mut self, keep: &[bool]) {
                $( retain(&mut self.$field, keep); )*
            }

            /// Refuses columns whose lengths disagree with the positions' (a column marked
            /// optional may also be empty).
            pub fn check_lengths(&self) -> Result<()> {
                let n = self.x.len();
                $(
                    let len = self.$field.len();
                    if len != n && !(len == 0 && !$required) {
                        return Err(Error::invalid(
                            "checkpoint",
                            format!("column {} has {len} entries for {n} particles",
                                    stringify!($field)),
                        ));
                    }
                )*
                Ok(())
            }
        }

        /// Written out so that `clone_from` reuses every column's allocation and copies in
        /// parallel: the derived one would build a whole new state and drop the old, a
        /// transient copy every step.
        impl<R: Real, const D: usize> Clone for State<R, D> {
            fn clone(&self) -> Self {
                Self { $( $field: self.$field.clone(), )* }
            }

            fn clone_from(&mut self, source: &Self) {
                $( par_copy(&mut self.$field, &source.$field); )*
            }
        }
    };
}

columns! {
    /// Position [m].
    x: Vector<R, D>, Vector, true;
    /// Velocity [m/s].
    v: Vector<R, D>, Vector, true;
    /// Water depth A [m].
    depth: R, Scalar, true;
    /// Water volume m [m^(D+1)].
    mass: R, Scalar, true;
    /// Smoothing length h [m].
    h: R, Scalar, true;
    /// Artificial viscosity coefficient (empty where the scheme has no artificial viscosity,
    /// see [`crate::config::Config::artificial_viscosity`]).
    alpha: R, Scalar, false;
    /// dv/dt [m/s^2] at the current time.
    accel: Vector<R, D>, Vector, true;
    /// div v [1/s] at the current time, which the viscosity switch and the summation's
    /// smoothing-length predictor read (empty for the Riemann scheme, which reads it nowhere).
    div_v: R, Scalar, false;
    /// Depth parts of the split-field layers (empty otherwise): sum_a parts[a] = depth.
    depth_parts: Vector<R, D>, Vector, false;
    /// The layers' low-passed along-layer velocity deviation [m/s] that their drift sink
    /// damps ([`crate::boundary::Layers::drift`]; empty without one).
    drift: Vector<R, D>, Vector, false;
    /// Bed elevation z_b [m] under each particle, sampled at every evaluation (empty over a
    /// flat bed).
    bed: R, Scalar, false;
}

impl<R: Real, const D: usize> State<R, D> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The largest smoothing length.
    pub fn h_max(&self) -> R {
        self.h.par_iter().cloned().reduce(R::zero, |a, b| a.max(b))
    }

    /// The smallest smoothing length [m] (infinite without particles).
    pub fn h_min(&self) -> R {
        self.h
            .par_iter()
            .cloned()
            .reduce(|| R::of(f64::INFINITY), |a, b| a.min(b))
    }

    /// The first particle with a non-finite value or a non-positive depth: (index, quantity,
    /// value).
    pub fn first_bad(&self) -> Option<(usize, &'static str, f64)> {
        let good_depth = |i: usize| self.depth[i] > R::zero() && self.depth[i].is_finite();
        let finite = |v: &Vector<R, D>| v.iter().all(|c| c.is_finite());
        let bad = (0..self.len())
            .into_par_iter()
            .find_first(|&i| !(good_depth(i) && finite(&self.x[i]) && finite(&self.v[i])))?;
        Some(if !good_depth(bad) {
            (bad, "depth", self.depth[bad].to_f64())
        } else if !finite(&self.x[bad]) {
            (bad, "position", f64::NAN)
        } else {
            (bad, "velocity", f64::NAN)
        })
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
                         (a dry bed holds no particle)",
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
