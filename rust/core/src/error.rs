//! The crate's error type: one variant per thing that can go wrong, each with a message that
//! says what was expected and how to fix it.

/// The error returned by every fallible function of the crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An argument is outside what the solver accepts; `argument` names it as the user wrote it.
    #[error("invalid `{argument}`: {message}")]
    InvalidArgument {
        /// The argument's name, e.g. `"dx"` or `"boundaries['x-']"`.
        argument: String,
        /// What was wrong and what is allowed.
        message: String,
    },
    /// The state became non-finite, or a depth non-positive, during a run.
    #[error(
        "simulation diverged at step {step} (last good time t = {time} s): particle {particle} \
         has {quantity} = {value}; {advice}"
    )]
    Diverged {
        /// Step number at which the bad value appeared.
        step: u64,
        /// Simulated time of the last good state [s].
        time: f64,
        /// Index of the offending particle, in the order the particles were given.
        particle: usize,
        /// Which quantity went bad, e.g. `"depth"`.
        quantity: &'static str,
        /// The bad value.
        value: f64,
        /// What to change, for the scheme that diverged (see [`Error::advice_for`]).
        advice: String,
    },
    /// An absorbing layer ran out of particles: a mean current carried its water into the
    /// domain, and the sink refilled the particles left behind until each stands for several
    /// lattice particles' water (see [`crate::boundary::sink::Absorber::check_supply`]).
    /// Boxed, so that every `Result` of the crate stays as small as before it.
    #[error("{0}")]
    LayerEmptied(Box<Emptied>),
    /// A function the caller gave failed (a generating layer's wave field); the step it was
    /// called in is undone.
    #[error("{what} failed at t = {time} s: {message}")]
    Callback {
        /// What the function is, e.g. "the incident wave of boundaries['x-']".
        what: String,
        /// The time it was called for [s].
        time: f64,
        /// What went wrong.
        message: String,
    },
}

/// What [`Error::LayerEmptied`] reports.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "the absorbing layer {side} emptied of particles at step {step} (t = {time} s): its \
     particle {particle} carries the water of {spacing:.1} lattice particles of still water \
     (the limit is {limit}): the layer's sink refilled particles that the flow drew apart, \
     and they no longer stand for the water around them; from here the domain beside the \
     layer is wrong. A mean current out of the layer does this (its outer edge is a wall, \
     and its particles leave with the water, so a layer cannot feed a lasting current; a \
     steep wave's Stokes drift out of a wave maker is one), and so does a wave's rundown \
     where a layer crosses a shoreline (end such a layer before the beach); {advice}"
)]
pub struct Emptied {
    /// The layer's side, e.g. `"x-"`.
    pub side: String,
    /// The step that emptied it.
    pub step: u64,
    /// The time after that step [s] (the state is there, consistent).
    pub time: f64,
    /// The particle, in the order the particles were given.
    pub particle: usize,
    /// Its water over a lattice particle's at the still depth, m / (H dx^D): the stretch
    /// of its spacing along one axis.
    pub spacing: f64,
    /// The stretch beyond which a layer counts as emptied.
    pub limit: f64,
    /// What to change.
    pub advice: String,
}

impl Error {
    /// Shorthand for [`Error::InvalidArgument`].
    pub fn invalid(argument: impl Into<String>, message: impl Into<String>) -> Self {
        Self::InvalidArgument {
            argument: argument.into(),
            message: message.into(),
        }
    }
}

impl Error {
    /// The advice of a divergence for a scheme: the options that help it. The Riemann
    /// scheme has no artificial viscosity to raise; its dissipation is the Riemann solver's.
    pub fn advice_for(riemann: bool) -> String {
        if riemann {
            "reduce `cfl` or refine `dx`".into()
        } else {
            "reduce `cfl`, refine `dx`, or raise the artificial viscosity (`alpha`)".into()
        }
    }
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, Error>;
