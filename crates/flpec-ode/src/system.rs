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
    /// What was wrong, in words for the system's user, e.g. `"the combustion chamber's gas
    /// mass fell to zero or below"`.
    pub what: &'static str,
    /// The offending value.
    pub value: f64,
    /// The index of the state at fault, where one is (for the system to name it in a
    /// message; see [`System::state_name`]).
    pub state: Option<usize>,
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

    /// [`System::derivatives`] and [`System::events`] at one point, as the solver needs them
    /// at the end of each accepted Rosenbrock step. The default calls the two in turn; a
    /// system whose event functions read quantities its right-hand side computes overrides
    /// it to compute them once. It must write exactly what the two would.
    fn derivatives_and_events(
        &self,
        t: f64,
        y: &[f64],
        dydt: &mut [f64],
        g: &mut [f64],
    ) -> Result<(), NonPhysical> {
        self.derivatives(t, y, dydt)?;
        self.events(t, y, g);
        Ok(())
    }

    /// Optional analytic Jacobian `df/dy`, row-major (`jac[i * n + j] = df_i/dy_j`).
    /// Return `None` (the default) to let the stiff method use finite differences.
    ///
    /// A Rosenbrock method such as Rodas4 uses `J` inside its formula, so an error in `J` is
    /// an error in the result, not only in the convergence of an iteration (as it would be for
    /// a Newton-based method such as Radau): give the analytic Jacobian when you can.
    ///
    /// # The finite-difference Jacobian
    ///
    /// Without it, column `j` is the forward difference
    /// `D_j = (f(y + delta_j e_j) - f(y)) / delta_j` (backward if the forward point is
    /// non-physical; the quadratures' columns are zero and skipped), for a step of size `h`
    /// with the increment
    ///
    /// `delta_j = sqrt(eps) max(|y_j|, min(h |f_j|, s_j), atol_j)`,
    ///
    /// `s_j` = [`System::absolute_tolerance_scale`] and `atol_j = Options::atol * s_j`. It
    /// follows the state's own magnitude, or the step's change of it when that is larger (a
    /// state passing through zero, or growing from it, is linearised over the whole step),
    /// and, for a state below its absolute tolerance, that tolerance: the smallest change of
    /// `y_j` the error test resolves. The entries' error is
    ///
    /// `D_ij - J_ij = (delta_j / 2) d2f_i/dy_j2 + rho_i / delta_j`,
    ///
    /// truncation plus rounding, with `|rho_i| <~ eps F_i`, `F_i` the size of the terms that
    /// `f_i` sums (`|f_i|` itself when they do not cancel).
    ///
    /// - **Truncation.** If `f` is smooth on the scale of `y_j` (a rate law such as
    ///   Robertson's `3e7 y2^2` changes by its own size when `y2` does), the truncation error
    ///   is about `sqrt(eps)/2 ~ 7e-9` of the entry; if `y_j` moves by more than itself in the
    ///   step, the method linearises `f` over that range anyway, and the increment is
    ///   `sqrt(eps)` of it. A floor far above the state breaks this: the former rule,
    ///   `sqrt(eps) max(|y_j|, s_j)` with the default `s_j = 1`, perturbed Robertson's
    ///   `y2 ~ 1e-13` by 1.5e-8, put 0.45 into `df3/dy2` (true value ~5e-6), and solved ROBER
    ///   to t = 1e11 to 1.5 digits at rtol 1e-4 where the analytic Jacobian gives 5.8 (now 5.7;
    ///   see [`crate::test_set`]).
    /// - **Rounding.** An entry's rounding error is at most `sqrt(eps) F_i / max(|y_j|,
    ///   ...)`: relative to the entry, `sqrt(eps)` times `F_i / |J_ij y_j|`, small unless
    ///   `f_i` cancels large terms. For a state below its absolute tolerance it can reach
    ///   `sqrt(eps) F_i / atol_j`, large when `atol_j` is small against the state's typical
    ///   magnitude. So every column is **checked**: with `w = atol + rtol |y|` the error
    ///   test's weights, the rounding of `h D_j` applied to a change of `y_j` by one tolerance,
    ///   `max_i h (eps (|f_i(y)| + |f_i(y + delta_j e_j)|) / delta_j) w_j / w_i` over the rows
    ///   that changed, must not exceed one tolerance unit; and a column in which no row
    ///   changed, for a state below its absolute tolerance, is suspect (its influence may be
    ///   below the rounding). Such a column is differenced again with an increment wide enough
    ///   to pass, at most `sqrt(eps) max(|y_j|, atol_j, s_j)`
    ///   ([`crate::Stats::jacobian_columns_widened`], one more right-hand side each; on the
    ///   test set 0 to 4 % of the Jacobians); a column that still fails at the widest
    ///   increment is counted in [`crate::Stats::jacobian_columns_round_off`], a warning that
    ///   the Jacobian may be wrong there.
    ///
    /// What the check cannot see: rounding inside `f` (it sees only `eps |f_i|`; a right-hand
    /// side that cancels large terms, such as `k (p - p0)` written `k p - k p0`, loses more),
    /// and truncation error where `f` bends on a scale much smaller than `delta_j / sqrt(eps)`
    /// (a regularised kink narrower than the absolute tolerance).
    ///
    /// ```
    /// use flpec_ode::{Method, NonPhysical, Options, Solver, StepOutcome, System};
    ///
    /// /// Robertson's reaction, no analytic Jacobian.
    /// struct Robertson;
    /// impl System for Robertson {
    ///     fn dimension(&self) -> usize { 3 }
    ///     fn state_name(&self, i: usize) -> &str { ["y1", "y2", "y3"][i] }
    ///     fn derivatives(&self, _t: f64, y: &[f64], f: &mut [f64]) -> Result<(), NonPhysical> {
    ///         f[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
    ///         f[1] = 0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] * y[1];
    ///         f[2] = 3e7 * y[1] * y[1];
    ///         Ok(())
    ///     }
    ///     fn is_autonomous(&self) -> bool { true }
    /// }
    ///
    /// let options = Options { method: Method::Rodas4, rtol: 1e-4, atol: 1e-8, ..Options::default() };
    /// let mut solver = Solver::new(&Robertson, options, 0.0, &[1.0, 0.0, 0.0])?;
    /// solver.set_stop_time(1e11)?;
    /// while solver.step(&Robertson)? != StepOutcome::StopTime {}
    /// // The test set's reference y1(1e11) = 2.083340149701255e-8, to the test set's mixed
    /// // measure (error over atol/rtol + |y1|): 5 digits (the former increment gave 1.5).
    /// assert!((solver.y()[0] - 2.083340149701255e-8).abs() / (1e-4 + 2.08e-8) < 1e-5);
    /// assert!(solver.stats().steps < 200);
    /// assert_eq!(solver.stats().jacobian_columns_round_off, 0);
    /// # Ok::<(), flpec_ode::OdeError>(())
    /// ```
    fn jacobian(&self, _t: f64, _y: &[f64], _jac: &mut [f64]) -> Option<Result<(), NonPhysical>> {
        None
    }

    /// [`System::jacobian`] written column-major (`jac[j * n + i] = df_i/dy_j`), the layout the
    /// Rosenbrock linear algebra uses, so the solver need not transpose it; only the columns
    /// of the states that are not quadratures ([`System::is_quadrature`]) need be written (the
    /// others are zero and are not read). `None` (the default): the solver calls
    /// [`System::jacobian`] and transposes. A system that gives both must give the same
    /// matrix.
    fn jacobian_column_major(
        &self,
        _t: f64,
        _y: &[f64],
        _jac: &mut [f64],
    ) -> Option<Result<(), NonPhysical>> {
        None
    }

    /// Scale of the absolute tolerance of state `i`: the error test uses
    /// `atol_i = Options::atol * absolute_tolerance_scale(i)` [unit of state `i`].
    ///
    /// States of very different magnitude (a pressure of 1e5 Pa next to a position of 1e-2 m)
    /// should return a typical magnitude here, so that one `atol` means "this fraction of a
    /// typical value" for every state. The default is `1.0` for every state. It also bounds
    /// the finite-difference Jacobian's widest increment ([`System::jacobian`]).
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

    /// `Some(j)` if the rate of state `i` is state `j` times a constant and depends on nothing
    /// else (`x' = v` for a position `x` and its velocity `v`; the constant may be zero, as
    /// for a part held at a stop): row `i` of the Jacobian has at most the one entry
    /// `J_ij`. Queried once per state in [`crate::Solver::new`]; `i` and `j` must be
    /// dynamic states (not [`System::is_quadrature`]), `j != i`, and `j` not itself such a
    /// state.
    ///
    /// The Rosenbrock method then takes these states out of the factorised iteration matrix:
    /// row `i` of `W x = b` reads `x_i / (h gamma) - J_ij x_j = b_i`, so
    /// `x_i = h gamma (b_i + J_ij x_j)`, and substituting it into the other rows leaves a
    /// system smaller by one per such state (the device's four positions: 10 x 10 instead of
    /// 14 x 14), with the same solution to round-off. Each Jacobian is checked: one whose row
    /// `i` has another non-zero entry is solved whole. The default, `None`, is always correct.
    fn rate_is_state(&self, _i: usize) -> Option<usize> {
        None
    }
}
