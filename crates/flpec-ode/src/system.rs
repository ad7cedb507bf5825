//! The trait a dynamical system implements so that the integrators can advance it.

/// Direction of a zero crossing that an event function must make to be reported.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Direction {
    /// `g` goes from negative to non-negative.
    Rising,
    /// `g` goes from positive to non-positive.
    Falling,
    /// Either of the above.
    Either,
}

/// A recoverable failure of the right-hand side: the trial state is outside the domain where
/// the equations hold (a negative mass, a non-finite intermediate). The integrator rejects the
/// step and retries with a smaller one, as CVODE does with a recoverable RHS error.
#[derive(Clone, Debug, PartialEq)]
pub struct NonPhysical {
    /// What was wrong, e.g. `"combustion chamber mass <= 0"`.
    pub what: &'static str,
    /// The offending value.
    pub value: f64,
}

impl core::fmt::Display for NonPhysical {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{} (value {:e})", self.what, self.value)
    }
}

/// A system of ordinary differential equations `dy/dt = f(t, y)` with event functions
/// `g_i(t, y)`.
///
/// The integrator only consumes this trait; it never mutates the system. Discrete state (modes,
/// actuator inputs) lives in the implementing type and is changed by the caller between
/// integration segments, after which the caller calls [`crate::Solver::reset`].
pub trait System {
    /// Number of continuous states.
    fn dimension(&self) -> usize;

    /// A readable name of state `i` (with its unit, e.g. `"pc_pa"`).
    fn state_name(&self, i: usize) -> &str;

    /// Write `dy/dt` at `(t, y)` into `dydt` (length [`System::dimension`]).
    ///
    /// Return [`NonPhysical`] for a trial state outside the model's domain: the step is
    /// rejected and shrunk.
    fn derivatives(&self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical>;

    /// Number of event functions (constant for the life of a solver).
    fn event_count(&self) -> usize {
        0
    }

    /// A readable name of event function `i`.
    fn event_name(&self, _i: usize) -> &str {
        "event"
    }

    /// The crossing direction that event function `i` reports.
    fn event_direction(&self, _i: usize) -> Direction {
        Direction::Either
    }

    /// Write `g_i(t, y)` for every event function into `g` (length [`System::event_count`]).
    fn events(&self, _t: f64, _y: &[f64], _g: &mut [f64]) {}

    /// Optional analytic Jacobian `df/dy`, row-major (`jac[i * n + j] = df_i/dy_j`).
    /// Return `None` (the default) to let the stiff method use finite differences.
    fn jacobian(&self, _t: f64, _y: &[f64], _jac: &mut [f64]) -> Option<Result<(), NonPhysical>> {
        None
    }

    /// Scale of the absolute tolerance of state `i`: the error test uses
    /// `atol_i = Options::atol * absolute_tolerance_scale(i)` [unit of state `i`].
    ///
    /// States of very different magnitude (a pressure of 1e5 Pa next to a position of 1e-2 m)
    /// should return a typical magnitude here, so that one `atol` means "this fraction of a
    /// typical value" for every state. The default is `1.0` for every state.
    fn absolute_tolerance_scale(&self, _i: usize) -> f64 {
        1.0
    }

    /// Whether `f` does not depend on `t` explicitly. When `true`, the Rosenbrock method skips
    /// the finite-difference `df/dt` (one right-hand-side evaluation per step). The default,
    /// `false`, is always correct.
    fn is_autonomous(&self) -> bool {
        false
    }

    /// Whether state `i` is a *quadrature*: no derivative depends on it (a bookkeeping
    /// integral such as the mass or energy through a boundary), so column `i` of the Jacobian
    /// `df/dy` is zero. Queried once per state in [`crate::Solver::new`], not validated.
    ///
    /// The Rosenbrock method then neither differentiates along these states (one
    /// right-hand-side evaluation fewer per quadrature and Jacobian) nor factorises their part
    /// of the iteration matrix: with the other (dynamic) states `D` and the quadratures `Q`,
    /// `W = I/(h gamma) - J` is block lower-triangular, `[[W_DD, 0], [-J_QD, I/(h gamma)]]`,
    /// so only `W_DD` is factorised and `x_Q = h gamma (b_Q + J_QD x_D)`. The rows `J_QD` are
    /// kept, so the result is that of the full linear solve (to round-off); the error test
    /// still covers every state. An analytic [`System::jacobian`]'s entries in quadrature
    /// columns are ignored. The default, `false`, is always correct.
    ///
    /// Linear invariants: a Rosenbrock method conserves `c . y` (with `c . f = 0`, e.g. the
    /// mass in the chambers plus the mass through the boundaries) only if the Jacobian
    /// respects it, `c^T J = 0`. Exactly zero quadrature columns satisfy it exactly on `Q`,
    /// and the kept rows `J_QD` carry it on `D` as well as the full matrix does; integrating
    /// the quadratures separately (dropping `J_QD`) would not.
    fn is_quadrature(&self, _i: usize) -> bool {
        false
    }
}
