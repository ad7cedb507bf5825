//! The stepping solver: one adaptive step per call, dense output, event location, time events.
//!
//! One file per concern: this one holds the public [`Solver`] API and the step loop;
//! `dopri5.rs`, `rodas4.rs` and `rodas5.rs` one attempt of each method, `jacobian.rs` the
//! Rosenbrock methods' `df/dy` and `df/dt`, `blocks.rs` their block-triangular solve with
//! quadratures, `dense.rs` the continuous extensions, `events.rs` the location of state
//! events, `chatter.rs` the chattering guard, `control.rs` the step-size control, and
//! `stage.rs` what the methods share.

mod blocks;
mod chatter;
mod control;
mod dense;
mod dopri5;
mod events;
mod jacobian;
mod rodas4;
mod rodas5;
mod stage;

use blocks::Blocks;
use chatter::ChatterGuard;
use control::{min_step, StepControl};
use dense::DenseOutput;
use events::EventLocator;
use stage::{first_non_finite, rhs, Rejection};

use crate::{Direction, Method, NonFiniteQuantity, OdeError, Options, RejectionCause, System};

const EPS: f64 = f64::EPSILON;

/// Why [`Solver::step`] returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepOutcome {
    /// One step was taken; no event in it, the stop time not reached.
    Stepped,
    /// The step was truncated at a located state event: [`Solver::t`] and [`Solver::y`] are the
    /// event point, [`Solver::located_events`] lists the events there.
    Event,
    /// [`Solver::t`] is the stop time, bitwise; the stop time is now cleared.
    StopTime,
}

/// One event function that crossed zero at the located instant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LocatedEvent {
    /// Index of the event function.
    pub index: usize,
    /// The actual crossing: [`Direction::Rising`] or [`Direction::Falling`], never `Either`.
    pub direction: Direction,
}

/// Work counters since [`Solver::new`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps (a step truncated at an event counts once).
    pub steps: u64,
    /// Rejected attempts (error test, non-physical or non-finite trial state, singular matrix).
    pub rejected_steps: u64,
    /// Calls of [`System::derivatives`], including those of finite-difference Jacobians.
    pub rhs_evaluations: u64,
    /// Jacobians formed (analytic or by finite differences).
    pub jacobian_evaluations: u64,
    /// LU factorisations of the Rosenbrock iteration matrix.
    pub lu_factorisations: u64,
    /// Located events (each event function at each located instant counts once).
    pub events: u64,
    /// Finite-difference Jacobian columns whose first increment left a rounding error that
    /// would matter to the step, and that were differenced again with a wider one (one more
    /// right-hand side each; see [`System::jacobian`]).
    pub jacobian_columns_widened: u64,
    /// Finite-difference Jacobian columns whose rounding error would still matter to the step
    /// with the widest increment, `sqrt(eps) max(|y_j|, atol_j, absolute_tolerance_scale_j)`:
    /// those columns may be wrong. Non-zero is a warning: give an analytic [`System::jacobian`], or
    /// a larger [`System::absolute_tolerance_scale`] for the states concerned.
    pub jacobian_columns_round_off: u64,
}

/// An integrator for one [`System`], advanced one step per call of [`Solver::step`].
///
/// It owns every buffer it needs (sized in [`Solver::new`]): a step allocates nothing. It is
/// not generic over the system; the system is passed to each call that evaluates it, so the
/// caller may change the system's discrete state between calls (and then call
/// [`Solver::reset`]).
#[derive(Clone, Debug)]
pub struct Solver {
    opts: Options,
    n: usize,
    m: usize,
    t: f64,
    y: Vec<f64>,
    /// `f(t, y)`; valid unless `needs_restart`.
    f: Vec<f64>,
    t_prev: f64,
    h_next: f64,
    stop_time: Option<f64>,
    needs_restart: bool,
    /// Absolute tolerance per state.
    atol: Vec<f64>,
    /// `System::absolute_tolerance_scale` of each state: the floor of the finite-difference
    /// Jacobian's widest increment (the first increment follows `|y_j|` and `atol_j`).
    scales: Vec<f64>,
    y_new: Vec<f64>,
    f_new: Vec<f64>,
    y_stage: Vec<f64>,
    /// Stage vectors, `6 n` (`8 n` for Rodas5).
    k: Vec<f64>,
    dense: DenseOutput,
    /// `J = df/dy`, column-major `n x n` (`jac[j * n + i] = df_i/dy_j`); the quadrature
    /// columns are zero (never written).
    jac: Vec<f64>,
    /// The row-major Jacobian of [`System::jacobian`] (`n x n` for Rodas4 and Rodas5).
    jac_row_major: Vec<f64>,
    dfdt: Vec<f64>,
    /// `df/dt` is zero ([`System::is_autonomous`]): the stages skip it.
    dfdt_zero: bool,
    /// The dynamic/quadrature split of the Rosenbrock linear algebra.
    blocks: Blocks,
    jac_current: bool,
    control: StepControl,
    events: EventLocator,
    chatter: ChatterGuard,
    stats: Stats,
}

/// The largest next step after a discontinuity `before` \[s\] into a step of size `h`: ten
/// times `before`, at least a thousandth of `h`. The event functions' time scale is then known
/// to be at most `before`: a step much longer would resolve the next crossing only to the
/// round-off of a long interpolant (and could jump over a whole bounce of a Zeno cascade).
fn next_step_bound(before: f64, h: f64) -> f64 {
    (10.0 * before).max(1e-3 * h)
}

/// Check the initial time and state; the absolute tolerance of each state and its scale.
fn initial_tolerances<S: System + ?Sized>(
    sys: &S,
    options: &Options,
    t0: f64,
    y0: &[f64],
) -> Result<(Vec<f64>, Vec<f64>), OdeError> {
    let n = sys.dimension();
    if !t0.is_finite() {
        return Err(OdeError::InvalidOption {
            field: "t0",
            value: format!("{t0:?}"),
            allowed: "finite",
        });
    }
    if y0.len() != n {
        return Err(OdeError::DimensionMismatch {
            what: "y0",
            expected: n,
            got: y0.len(),
            t: t0,
        });
    }
    if let Some(i) = y0.iter().position(|v| !v.is_finite()) {
        return Err(OdeError::NonFinite {
            t: t0,
            h: 0.0,
            quantity: NonFiniteQuantity::State,
            index: i,
            name: sys.state_name(i).to_string(),
        });
    }
    let mut atol = vec![0.0; n];
    let mut scales = vec![0.0; n];
    for (i, a) in atol.iter_mut().enumerate() {
        let scale = sys.absolute_tolerance_scale(i);
        scales[i] = scale;
        if !(scale.is_finite() && scale > 0.0) {
            return Err(OdeError::InvalidOption {
                field: "absolute_tolerance_scale",
                value: format!("{scale:?} (state {i}, {})", sys.state_name(i)),
                allowed: "finite, > 0",
            });
        }
        *a = options.atol * scale;
    }
    Ok((atol, scales))
}

impl Solver {
    /// A solver for `sys` at `(t0, y0)`: validates `options`, evaluates `f(t0, y0)` and the
    /// event functions (those exactly zero at `t0` are disarmed until they leave zero), and
    /// chooses the first step (given, or estimated).
    pub fn new<S: System + ?Sized>(
        sys: &S,
        options: Options,
        t0: f64,
        y0: &[f64],
    ) -> Result<Solver, OdeError> {
        options.validate()?;
        let (atol, scales) = initial_tolerances(sys, &options, t0, y0)?;
        let n = sys.dimension();
        let m = sys.event_count();
        let rosenbrock = matches!(options.method, Method::Rodas4 | Method::Rodas5);
        let stages = if options.method == Method::Rodas5 {
            8
        } else {
            6
        };
        let blocks = Blocks::new(sys, n, rosenbrock);
        let square = |rosenbrock| {
            if rosenbrock {
                vec![0.0; n * n]
            } else {
                Vec::new()
            }
        };
        let mut s = Solver {
            n,
            m,
            t: t0,
            y: y0.to_vec(),
            f: vec![0.0; n],
            t_prev: t0,
            h_next: 0.0,
            stop_time: None,
            needs_restart: false,
            atol,
            scales,
            y_new: vec![0.0; n],
            f_new: vec![0.0; n],
            y_stage: vec![0.0; n],
            k: vec![0.0; stages * n],
            dense: DenseOutput::new(t0, y0),
            jac: square(rosenbrock),
            jac_row_major: square(rosenbrock),
            dfdt: vec![0.0; n],
            dfdt_zero: false,
            blocks,
            jac_current: false,
            control: StepControl::new(options.method, options.max_step_s),
            events: EventLocator::new(m, n),
            chatter: ChatterGuard::new(m, options.chatter_max_events, options.chatter_window_s),
            stats: Stats::default(),
            opts: options,
        };
        s.restart(sys, "start", false)?;
        let h0 = match (s.opts.fixed_step_s, s.opts.initial_step_s) {
            (Some(h), _) => h,
            (None, Some(h)) => h,
            (None, None) => s.initial_step(sys),
        };
        s.h_next = h0.min(s.opts.max_step_s);
        Ok(s)
    }

    /// Current time \[s\].
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Current state.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// Start of the last accepted (possibly truncated) step \[s\]; equal to [`Solver::t`] after
    /// [`Solver::new`] or [`Solver::reset`].
    pub fn last_step_start(&self) -> f64 {
        self.t_prev
    }

    /// The method.
    pub fn method(&self) -> Method {
        self.opts.method
    }

    /// The settings.
    pub fn options(&self) -> &Options {
        &self.opts
    }

    /// The step size the next step will try \[s\] (before truncation at a stop time).
    pub fn step_size(&self) -> f64 {
        self.opts
            .fixed_step_s
            .unwrap_or(self.h_next.min(self.opts.max_step_s))
    }

    /// Bound the next step as after a located event (to ten times `before_s`, at least a
    /// thousandth of `step_s`) for a discontinuity the caller found itself at `before_s`
    /// \[s\] into a step of `step_s` \[s\] (a stop found past after the step): the next step
    /// is then short enough to resolve what follows it. Ignored unless the bound is positive
    /// and finite.
    pub fn bound_next_step_after(&mut self, before_s: f64, step_s: f64) {
        let h_max = next_step_bound(before_s, step_s);
        if h_max > 0.0 && h_max.is_finite() {
            self.h_next = self.h_next.min(h_max);
        }
    }

    /// The pending stop time, if any.
    pub fn stop_time(&self) -> Option<f64> {
        self.stop_time
    }

    /// Work counters.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// After [`StepOutcome::Event`]: every event function that crossed zero at [`Solver::t`],
    /// in ascending index order. Empty after other outcomes; kept through a [`Solver::reset`]
    /// at the event point, cleared by the next [`Solver::step`].
    pub fn located_events(&self) -> &[LocatedEvent] {
        self.events.located()
    }

    /// Set a time event: no step passes `t_stop`, the step that reaches it lands on it bitwise
    /// (`t() == t_stop`) and returns [`StepOutcome::StopTime`], after which the stop time is
    /// cleared. `t_stop == t()` makes the next `step()` return `StopTime` without stepping.
    pub fn set_stop_time(&mut self, t_stop: f64) -> Result<(), OdeError> {
        if !t_stop.is_finite() {
            return Err(OdeError::InvalidOption {
                field: "t_stop",
                value: format!("{t_stop:?}"),
                allowed: "finite",
            });
        }
        if t_stop < self.t {
            return Err(OdeError::StopTimeInPast { t_stop, t: self.t });
        }
        self.stop_time = Some(t_stop);
        Ok(())
    }

    /// Remove the pending stop time.
    pub fn clear_stop_time(&mut self) {
        self.stop_time = None;
    }

    /// Dense output: the state at `t` in `[last_step_start(), t()]` into `out`, from the
    /// method's continuous extension (order 4 for Dormand-Prince and Rodas5, 3 for Rodas4).
    /// At `t()` it returns `y()` exactly.
    pub fn interpolate(&self, t: f64, out: &mut [f64]) -> Result<(), OdeError> {
        if out.len() != self.n {
            return Err(OdeError::DimensionMismatch {
                what: "interpolate output",
                expected: self.n,
                got: out.len(),
                t,
            });
        }
        self.interpolate_leading(t, out)
    }

    /// [`Solver::interpolate`] of the leading `out.len()` states only (`out.len() <= n`): the
    /// same values, for a caller that needs only some (the dynamic states before the
    /// quadratures, say), at that part of the cost.
    pub fn interpolate_leading(&self, t: f64, out: &mut [f64]) -> Result<(), OdeError> {
        if out.len() > self.n {
            return Err(OdeError::DimensionMismatch {
                what: "interpolate output",
                expected: self.n,
                got: out.len(),
                t,
            });
        }
        if !(t >= self.t_prev && t <= self.t) {
            return Err(OdeError::OutsideLastStep {
                t,
                from: self.t_prev,
                to: self.t,
            });
        }
        if t == self.t {
            out.copy_from_slice(&self.y[..out.len()]);
        } else {
            self.dense.eval(t, out);
        }
        Ok(())
    }

    /// Restart at `(t, y)`, for a jump of the state at an event or a roll-back to an instant
    /// inside the last step.
    ///
    /// `t` must be `>= last_step_start()` (typically `t()` itself, or a sample instant inside
    /// the last step) and not beyond a pending stop time. The derivative and the event
    /// functions are re-evaluated (the caller may have changed the system's mode); every event
    /// function that is exactly zero at `(t, y)`, and, at an event point (also after the
    /// `StopTime` that follows an event at the stop time), every function that was reported
    /// there, is disarmed until it has left zero (its sign just after `t`
    /// becomes its reference), so a reset on a switching surface does not re-fire. The step-size
    /// estimate is kept. Rolling back before events that were located later forgets them for
    /// the chattering guard. The dense output then covers the single point `t`.
    pub fn reset<S: System + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64],
    ) -> Result<(), OdeError> {
        if y.len() != self.n {
            return Err(OdeError::DimensionMismatch {
                what: "reset state",
                expected: self.n,
                got: y.len(),
                t,
            });
        }
        if !(t >= self.t_prev && t.is_finite()) {
            return Err(OdeError::OutsideLastStep {
                t,
                from: self.t_prev,
                to: self.t,
            });
        }
        if let Some(ts) = self.stop_time {
            if t > ts {
                return Err(OdeError::StopTimeInPast { t_stop: ts, t });
            }
        }
        if let Some(i) = y.iter().position(|v| !v.is_finite()) {
            return Err(OdeError::NonFinite {
                t,
                h: self.h_next,
                quantity: NonFiniteQuantity::State,
                index: i,
                name: sys.state_name(i).to_string(),
            });
        }
        let at_event = t == self.t && self.events.any_fired();
        if t != self.t {
            self.events.clear_located();
            self.events.clear_fired();
        }
        if t < self.t {
            self.chatter.rollback(t);
        }
        self.t = t;
        self.y.copy_from_slice(y);
        self.restart(sys, "reset", at_event)
    }

    /// Advance by one step. See the crate documentation for the event semantics.
    pub fn step<S: System + ?Sized>(&mut self, sys: &S) -> Result<StepOutcome, OdeError> {
        self.check_system(sys)?;
        if self.stop_time == Some(self.t) {
            self.stop_time = None;
            self.events.clear_located();
            return Ok(StepOutcome::StopTime);
        }
        if self.needs_restart {
            self.restart(sys, "restart after event", true)?;
        }
        self.events.clear_located();
        self.events.clear_fired();
        let (h, t_new) = self.attempt_until_accepted(sys)?;

        // Accepted: the continuous extension over [t, t_new].
        self.stats.steps += 1;
        let (y, y_new) = (&self.y[..], &self.y_new[..]);
        match self.opts.method {
            Method::DormandPrince5 => {
                self.dense
                    .set_dopri5(self.t, h, (y, y_new), &self.f, &self.k, &self.f_new)
            }
            Method::Rodas4 => self.dense.set_rodas4(self.t, h, (y, y_new), &self.k),
            Method::Rodas5 => self.dense.set_rodas5(self.t, h, (y, y_new), &self.k),
        }
        self.t_prev = self.t;
        self.jac_current = false;

        if self.m > 0 {
            self.events.check_end_values(sys, t_new, h)?;
            let span = (self.t, h, t_new);
            if let Some(te) = self.events.find(sys, &self.dense, span, self.stop_time)? {
                return self.truncate_at_event(sys, h, t_new, te);
            }
            self.events.advance();
        }
        core::mem::swap(&mut self.y, &mut self.y_new);
        core::mem::swap(&mut self.f, &mut self.f_new);
        self.t = t_new;
        if self.stop_time == Some(t_new) {
            self.stop_time = None;
            return Ok(StepOutcome::StopTime);
        }
        Ok(StepOutcome::Stepped)
    }

    /// The system still has the dimension and the event count the solver was made for.
    fn check_system<S: System + ?Sized>(&self, sys: &S) -> Result<(), OdeError> {
        if sys.dimension() != self.n {
            return Err(OdeError::DimensionMismatch {
                what: "system dimension",
                expected: self.n,
                got: sys.dimension(),
                t: self.t,
            });
        }
        if sys.event_count() != self.m {
            return Err(OdeError::DimensionMismatch {
                what: "system event count",
                expected: self.m,
                got: sys.event_count(),
                t: self.t,
            });
        }
        Ok(())
    }

    /// Attempt steps from `(t, y)` until one is accepted (shortened to land on the stop time);
    /// returns its size and end time, `y_new` and `f_new` holding its end point.
    fn attempt_until_accepted<S: System + ?Sized>(
        &mut self,
        sys: &S,
    ) -> Result<(f64, f64), OdeError> {
        let mut rejections = 0usize;
        loop {
            let h_proposed = match self.opts.fixed_step_s {
                Some(h) => h,
                None => self.h_next.min(self.opts.max_step_s),
            };
            let (h, t_new, truncated) = match self.stop_time {
                Some(ts) if self.t + 1.01 * h_proposed >= ts => (ts - self.t, ts, true),
                _ => (h_proposed, self.t + h_proposed, false),
            };
            if !(t_new > self.t && h > 0.0) {
                return Err(OdeError::StepSizeUnderflow {
                    t: self.t,
                    h,
                    min_step: min_step(self.opts.min_step_s, self.t),
                    cause: RejectionCause::ErrorTest {
                        error_norm: f64::NAN,
                    },
                });
            }
            let result = match self.opts.method {
                Method::DormandPrince5 => self.attempt_dopri5(sys, h, t_new),
                Method::Rodas4 => self.attempt_rodas4(sys, h)?,
                Method::Rodas5 => self.attempt_rodas5(sys, h)?,
            };
            // An attempt that passed the error test (or any, at a fixed step) is accepted
            // once its end point can be evaluated.
            let passed =
                matches!(result, Ok(err) if err <= 1.0 || self.opts.fixed_step_s.is_some());
            let result = match result {
                Ok(err) if passed => self.evaluate_end_point(sys, t_new).map(|()| err),
                other => other,
            };
            let rejection = match result {
                Ok(_) if self.opts.fixed_step_s.is_some() => return Ok((h, t_new)),
                Ok(err) if err <= 1.0 => {
                    self.h_next = self.control.accept(h, err, h_proposed, truncated);
                    return Ok((h, t_new));
                }
                Ok(err) => {
                    self.h_next = self.control.reject(h, err);
                    Rejection::ErrorTest(err)
                }
                Err(r) if self.opts.fixed_step_s.is_some() => {
                    return Err(OdeError::FixedStepFailed {
                        t: self.t,
                        h,
                        cause: r.to_cause(sys),
                    });
                }
                Err(r) => {
                    self.h_next = self.control.reject_unusable(h);
                    r
                }
            };
            self.stats.rejected_steps += 1;
            rejections += 1;
            if rejections > self.opts.max_rejections_in_a_row {
                return Err(OdeError::TooManyRejections {
                    t: self.t,
                    h,
                    count: rejections,
                    cause: rejection.to_cause(sys),
                });
            }
            let min_step = min_step(self.opts.min_step_s, self.t);
            if self.h_next < min_step {
                return Err(OdeError::StepSizeUnderflow {
                    t: self.t,
                    h: self.h_next,
                    min_step,
                    cause: rejection.to_cause(sys),
                });
            }
        }
    }

    /// The end `(t_new, y_new)` of an attempt that passed the error test: `f_new` (a
    /// Rosenbrock method; Dormand-Prince has it from its last stage) and the event functions,
    /// from one evaluation where the system shares them
    /// ([`System::derivatives_and_events`]). A state there outside the model's domain, or a
    /// derivative that is not finite, rejects the attempt.
    fn evaluate_end_point<S: System + ?Sized>(
        &mut self,
        sys: &S,
        t_new: f64,
    ) -> Result<(), Rejection> {
        let (y_new, f_new) = (&self.y_new[..], &mut self.f_new[..]);
        if self.opts.method == Method::DormandPrince5 {
            // `f_new` is its last stage, already in its error estimate.
            if self.m > 0 {
                sys.events(t_new, y_new, self.events.end_values_mut());
            }
            return Ok(());
        }
        if self.m > 0 {
            self.stats.rhs_evaluations += 1;
            sys.derivatives_and_events(t_new, y_new, f_new, self.events.end_values_mut())
                .map_err(Rejection::NonPhysical)?;
        } else {
            rhs(sys, &mut self.stats, t_new, y_new, f_new).map_err(Rejection::NonPhysical)?;
        }
        if self.f_new.iter().any(|v| !v.is_finite()) {
            return Err(Rejection::NonFinite(first_non_finite(
                &self.y_new,
                &self.f_new,
            )));
        }
        Ok(())
    }

    /// Truncate the accepted step `[t_prev, t_new]` of size `h` at the located event time
    /// `te`: the state there from the dense output, the next step bounded, the located
    /// functions marked as fired and recorded for the chattering guard.
    fn truncate_at_event<S: System + ?Sized>(
        &mut self,
        sys: &S,
        h: f64,
        t_new: f64,
        te: f64,
    ) -> Result<StepOutcome, OdeError> {
        if te == t_new {
            core::mem::swap(&mut self.y, &mut self.y_new);
        } else {
            self.dense.eval(te, &mut self.y);
        }
        self.h_next = self.h_next.min(next_step_bound(te - self.t_prev, h));
        self.t = te;
        self.needs_restart = true;
        self.stats.events += self.events.located().len() as u64;
        self.events.mark_fired();
        for j in 0..self.events.located().len() {
            let i = self.events.located()[j].index;
            if let Err(count) = self.chatter.record(i, te) {
                return Err(OdeError::Chattering {
                    index: i,
                    name: sys.event_name(i).to_string(),
                    t: te,
                    h: self.h_next,
                    count,
                    window_s: self.opts.chatter_window_s,
                });
            }
        }
        Ok(StepOutcome::Event)
    }

    /// Re-evaluate `f` and `g` at `(t, y)` and disarm event functions sitting at zero.
    fn restart<S: System + ?Sized>(
        &mut self,
        sys: &S,
        during: &'static str,
        disarm_fired: bool,
    ) -> Result<(), OdeError> {
        let t = self.t;
        if let Err(cause) = rhs(sys, &mut self.stats, t, &self.y, &mut self.f) {
            return Err(OdeError::NonPhysical {
                t,
                h: self.h_next,
                during,
                cause,
            });
        }
        if let Some(i) = self.f.iter().position(|v| !v.is_finite()) {
            return Err(OdeError::NonFinite {
                t,
                h: self.h_next,
                quantity: NonFiniteQuantity::Derivative,
                index: i,
                name: sys.state_name(i).to_string(),
            });
        }
        if self.m > 0 {
            self.events
                .restart(sys, t, &self.y, self.h_next, disarm_fired)?;
        }
        self.t_prev = t;
        self.dense.set_point(t, &self.y);
        self.jac_current = false;
        self.needs_restart = false;
        self.control.restart();
        Ok(())
    }
}
