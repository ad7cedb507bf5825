//! The errors of the integrator.

use crate::NonPhysical;

/// Why a trial step was rejected for a reason other than its error estimate, or, for the
/// error test, by how much it failed. Carried by the errors that end a run after rejections.
#[derive(Clone, Debug, PartialEq)]
pub enum RejectionCause {
    /// The embedded error estimate was too large (weighted RMS norm, accept at `<= 1`).
    ErrorTest {
        /// The weighted RMS norm of the error estimate.
        error_norm: f64,
    },
    /// The right-hand side reported a trial state outside the model's domain.
    NonPhysical(NonPhysical),
    /// A trial state or derivative was NaN or infinite.
    NonFinite {
        /// The index of the first non-finite state.
        index: usize,
        /// Its name ([`crate::System::state_name`]).
        name: String,
    },
    /// The Rosenbrock iteration matrix `I/(h gamma) - J` was singular.
    SingularMatrix,
}

impl core::fmt::Display for RejectionCause {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RejectionCause::ErrorTest { error_norm } => {
                write!(f, "error test failed (norm {error_norm:.3e})")
            }
            RejectionCause::NonPhysical(np) => write!(f, "non-physical trial state: {np}"),
            RejectionCause::NonFinite { index, name } => {
                write!(f, "non-finite trial value of state {index} ({name})")
            }
            RejectionCause::SingularMatrix => write!(f, "singular iteration matrix"),
        }
    }
}

/// What was NaN or infinite at an accepted point ([`OdeError::NonFinite`]), and so what its
/// `index` counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NonFiniteQuantity {
    /// A state (`index`: the state's).
    State,
    /// A state's derivative, `f(t, y)` (`index`: the state's).
    Derivative,
    /// An event function `g(t, y)` (`index`: the event function's).
    EventFunction,
    /// An entry of the Jacobian `df/dy` (`index`: row-major, `row * dimension + column`).
    JacobianEntry,
    /// An entry of the explicit time derivative `df/dt` of a non-autonomous system (`index`:
    /// the state's).
    TimeDerivative,
}

impl NonFiniteQuantity {
    /// In words, as the error message spells it: `"state"`, `"derivative"`,
    /// `"event function"`, `"Jacobian entry"`, `"df/dt"`.
    pub fn as_str(self) -> &'static str {
        match self {
            NonFiniteQuantity::State => "state",
            NonFiniteQuantity::Derivative => "derivative",
            NonFiniteQuantity::EventFunction => "event function",
            NonFiniteQuantity::JacobianEntry => "Jacobian entry",
            NonFiniteQuantity::TimeDerivative => "df/dt",
        }
    }
}

impl core::fmt::Display for NonFiniteQuantity {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The errors of the integrator. Every variant that arises while integrating carries the time
/// `t` \[s\] and the step size `h` \[s\] at which it arose; the messages are one line.
#[derive(thiserror::Error, Debug, Clone, PartialEq)]
pub enum OdeError {
    /// A rejected step would shrink below `min_step` (the larger of
    /// [`crate::Options::min_step_s`] and the round-off limit `16 eps |t|`).
    #[error("step size underflow at t = {t:.12e} s: h = {h:.3e} s < minimum {min_step:.3e} s; last rejection: {cause}")]
    StepSizeUnderflow {
        /// Time \[s\].
        t: f64,
        /// The step size that would have been tried next \[s\].
        h: f64,
        /// The smallest allowed step \[s\].
        min_step: f64,
        /// Why the last attempt was rejected.
        cause: RejectionCause,
    },
    /// More than [`crate::Options::max_rejections_in_a_row`] attempts were rejected in a row.
    #[error("too many rejected steps at t = {t:.12e} s: {count} in a row, last h = {h:.3e} s; last rejection: {cause}")]
    TooManyRejections {
        /// Time \[s\].
        t: f64,
        /// The last step size tried \[s\].
        h: f64,
        /// Rejections in a row.
        count: usize,
        /// Why the last attempt was rejected.
        cause: RejectionCause,
    },
    /// A value at an accepted point (the initial state, a reset state, its derivative, an
    /// event function, the Jacobian) was NaN or infinite.
    #[error("non-finite {quantity} {index} ({name}) at t = {t:.12e} s (h = {h:.3e} s)")]
    NonFinite {
        /// Time \[s\].
        t: f64,
        /// Current step size \[s\].
        h: f64,
        /// What was not finite.
        quantity: NonFiniteQuantity,
        /// Index of the state (or event function, or row-major Jacobian entry).
        index: usize,
        /// Its name.
        name: String,
    },
    /// The right-hand side (or the Jacobian) rejected an accepted point, where no smaller step
    /// can help: at the start, at a reset, or at an event point.
    #[error("non-physical state at t = {t:.12e} s (h = {h:.3e} s) during {during}: {cause}")]
    NonPhysical {
        /// Time \[s\].
        t: f64,
        /// Current step size \[s\].
        h: f64,
        /// What was being evaluated: `"start"`, `"reset"`, `"restart after event"`, `"Jacobian"`.
        during: &'static str,
        /// The model's report.
        cause: NonPhysical,
    },
    /// The chattering guard: more than `count - 1` events of one function within `window_s`.
    #[error("chattering: event {index} ({name}) fired {count} times within {window_s:e} s, the last at t = {t:.12e} s (h = {h:.3e} s)")]
    Chattering {
        /// Index of the event function.
        index: usize,
        /// Its name ([`crate::System::event_name`]).
        name: String,
        /// Time of the last event \[s\].
        t: f64,
        /// Current step size \[s\].
        h: f64,
        /// Events counted inside the window.
        count: usize,
        /// The window \[s\].
        window_s: f64,
    },
    /// A setting is outside its allowed range.
    #[error("invalid option {field} = {value}: allowed {allowed}")]
    InvalidOption {
        /// The field (or argument) name.
        field: &'static str,
        /// The value given, formatted.
        value: String,
        /// The allowed range.
        allowed: &'static str,
    },
    /// `interpolate` or `reset` was asked for a time outside the last step.
    #[error("t = {t:.15e} s is outside the last step [{from:.15e}, {to:.15e}] s")]
    OutsideLastStep {
        /// The time asked for \[s\].
        t: f64,
        /// Start of the last step \[s\].
        from: f64,
        /// Current time \[s\].
        to: f64,
    },
    /// A stop time before the current time, or a reset beyond the pending stop time.
    #[error("stop time {t_stop:.15e} s is before t = {t:.15e} s")]
    StopTimeInPast {
        /// The stop time \[s\].
        t_stop: f64,
        /// The current (or requested) time \[s\].
        t: f64,
    },
    /// A slice length does not match the system.
    #[error("{what} has length {got}, expected {expected} (at t = {t:.12e} s)")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Length given.
        got: usize,
        /// Time \[s\].
        t: f64,
    },
    /// In fixed-step mode a step could not be taken (there is no smaller step to retry with).
    #[error("fixed step of h = {h:.3e} s failed at t = {t:.12e} s: {cause}")]
    FixedStepFailed {
        /// Time \[s\].
        t: f64,
        /// The fixed step \[s\].
        h: f64,
        /// Why it failed.
        cause: RejectionCause,
    },
}
