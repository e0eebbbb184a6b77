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
