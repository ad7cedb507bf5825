//! The stepping solver: one adaptive step per call, dense output, event location, time events.

use crate::linalg::Lu;
use crate::tableau::{dp5, rodas4 as ro};
use crate::{Direction, Method, NonPhysical, OdeError, Options, RejectionCause, System};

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
}

/// What the dense-output buffer holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Dense {
    /// A single point (after a start or a reset): `dense[0..n]` is `y`.
    Constant,
    /// Dormand-Prince continuous extension, 5 coefficient vectors.
    Dopri,
    /// Rodas4 continuous extension, 4 coefficient vectors.
    Rodas,
}

/// A rejection, without the allocation of a state name (made only when it becomes an error).
#[derive(Clone, Debug)]
enum Rejection {
    ErrorTest(f64),
    NonPhysical(NonPhysical),
    NonFinite(usize),
    Singular,
}

impl Rejection {
    fn to_cause<S: System + ?Sized>(&self, sys: &S) -> RejectionCause {
        match self {
            Rejection::ErrorTest(e) => RejectionCause::ErrorTest { error_norm: *e },
            Rejection::NonPhysical(np) => RejectionCause::NonPhysical(np.clone()),
            Rejection::NonFinite(i) => RejectionCause::NonFinite {
                index: *i,
                name: sys.state_name(*i).to_string(),
            },
            Rejection::Singular => RejectionCause::SingularMatrix,
        }
    }
}

/// Evaluate the right-hand side, counting the call.
#[inline]
fn rhs<S: System + ?Sized>(
    sys: &S,
    stats: &mut Stats,
    t: f64,
    y: &[f64],
    out: &mut [f64],
) -> Result<(), NonPhysical> {
    stats.rhs_evaluations += 1;
    sys.derivatives(t, y, out)
}

/// Evaluate the continuous extension of the last step at `t`.
fn dense_eval(kind: Dense, dense: &[f64], t0: f64, h: f64, n: usize, t: f64, out: &mut [f64]) {
    match kind {
        Dense::Constant => out.copy_from_slice(&dense[..n]),
        Dense::Dopri => {
            // Hairer, Norsett & Wanner I, II.6: y(t0 + s h) = r1 + s (r2 + (1-s) (r3 + s (r4 + (1-s) r5))).
            let s = (t - t0) / h;
            let s1 = 1.0 - s;
            let (r1, rest) = dense.split_at(n);
            let (r2, rest) = rest.split_at(n);
            let (r3, rest) = rest.split_at(n);
            let (r4, r5) = rest.split_at(n);
            for i in 0..n {
                out[i] = r1[i] + s * (r2[i] + s1 * (r3[i] + s * (r4[i] + s1 * r5[i])));
            }
        }
        Dense::Rodas => {
            // rodas.f CONTRO: y(t0 + s h) = (1-s) y0 + s (y1 + (1-s) (q1 + s q2)).
            let s = (t - t0) / h;
            let s1 = 1.0 - s;
            let (y0, rest) = dense.split_at(n);
            let (y1, rest) = rest.split_at(n);
            let (q1, rest) = rest.split_at(n);
            let q2 = &rest[..n];
            for i in 0..n {
                out[i] = y0[i] * s1 + s * (y1[i] + s1 * (q1[i] + s * q2[i]));
            }
        }
    }
}

/// Split a buffer of `count * n` values into `count` disjoint slices of length `n`.
fn split6(k: &mut [f64], n: usize) -> [&mut [f64]; 6] {
    let (a, r) = k.split_at_mut(n);
    let (b, r) = r.split_at_mut(n);
    let (c, r) = r.split_at_mut(n);
    let (d, r) = r.split_at_mut(n);
    let (e, r) = r.split_at_mut(n);
    let f = &mut r[..n];
    [a, b, c, d, e, f]
}

/// The weighted RMS norm of `err` against `atol + rtol max(|y|, |y_new|)`.
#[inline]
fn error_norm(
    atol: &[f64],
    rtol: f64,
    y: &[f64],
    y_new: &[f64],
    err: impl Fn(usize) -> f64,
) -> f64 {
    let n = y.len();
    if n == 0 {
        return 0.0;
    }
    let mut s = 0.0;
    for i in 0..n {
        let sk = (atol[i] + rtol * y[i].abs().max(y_new[i].abs())).max(f64::MIN_POSITIVE);
        let e = err(i) / sk;
        s += e * e;
    }
    (s / n as f64).sqrt()
}

/// The crossing of event function `i` from `ga` (non-zero) to `gb`, if it passes the
/// function's direction filter.
#[inline]
fn crossing<S: System + ?Sized>(sys: &S, i: usize, ga: f64, gb: f64) -> Option<Direction> {
    let dir = if ga < 0.0 && gb >= 0.0 {
        Direction::Rising
    } else if ga > 0.0 && gb <= 0.0 {
        Direction::Falling
    } else {
        return None;
    };
    let filter = sys.event_direction(i);
    (filter == Direction::Either || filter == dir).then_some(dir)
}

/// Check event-function values for NaN or infinity.
fn check_events_finite<S: System + ?Sized>(
    sys: &S,
    g: &[f64],
    t: f64,
    h: f64,
) -> Result<(), OdeError> {
    match g.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(OdeError::NonFinite {
            t,
            h,
            quantity: "event function",
            index: i,
            name: sys.event_name(i).to_string(),
        }),
    }
}

fn first_non_finite(a: &[f64], b: &[f64]) -> usize {
    a.iter()
        .zip(b)
        .position(|(x, y)| !x.is_finite() || !y.is_finite())
        .unwrap_or(0)
}

/// The split of the states into dynamic ones `D` and quadratures `Q`
/// ([`System::is_quadrature`]) for the Rosenbrock linear algebra: `W = I/(h gamma) - J` is
/// `[[W_DD, 0], [-J_QD, I/(h gamma)]]`, so `W x = b` is `W_DD x_D = b_D` (the LU of `W_DD`),
/// then `x_Q = h gamma (b_Q + J_QD x_D)`.
#[derive(Clone, Debug)]
struct Blocks {
    /// Indices of the dynamic states, ascending.
    dynamic: Vec<usize>,
    /// Indices of the quadrature states, ascending.
    quadrature: Vec<usize>,
    /// `dynamic == 0..dynamic.len()`: `x_D` is solved in place, without gather and scatter.
    contiguous: bool,
    /// `J_QD`, column-major (`quadrature.len()` rows, `dynamic.len()` columns), gathered after
    /// each Jacobian.
    jac_qd: Vec<f64>,
    /// The gathered `b_D`, then `x_D` (unless `contiguous`).
    x_d: Vec<f64>,
    /// `b_Q + J_QD x_D` (unless `contiguous`).
    s_q: Vec<f64>,
}

impl Blocks {
    fn new<S: System + ?Sized>(sys: &S, n: usize, rosenbrock: bool) -> Blocks {
        let (quadrature, dynamic): (Vec<usize>, Vec<usize>) =
            (0..n).partition(|&i| sys.is_quadrature(i));
        let contiguous = dynamic.iter().enumerate().all(|(k, &i)| k == i);
        let (nd, nq) = if rosenbrock {
            (dynamic.len(), quadrature.len())
        } else {
            (0, 0)
        };
        let general = if contiguous { 0 } else { 1 };
        Blocks {
            contiguous,
            jac_qd: vec![0.0; nq * nd],
            x_d: vec![0.0; general * nd],
            s_q: vec![0.0; general * nq],
            dynamic,
            quadrature,
        }
    }

    /// Gather `J_QD` from the column-major `n x n` Jacobian.
    fn gather(&mut self, jac: &[f64], n: usize) {
        let nq = self.quadrature.len();
        if nq == 0 {
            return;
        }
        for (&j, out) in self.dynamic.iter().zip(self.jac_qd.chunks_exact_mut(nq)) {
            let col = &jac[j * n..(j + 1) * n];
            for (x, &q) in out.iter_mut().zip(&self.quadrature) {
                *x = col[q];
            }
        }
    }

    /// Solve `W x = b` in place, `lu` holding the factorised `W_DD`, `hg = h gamma`.
    fn solve(&mut self, lu: &Lu, hg: f64, b: &mut [f64]) {
        if self.contiguous {
            // `D = 0..nd`, hence `Q = nd..n`, in order.
            let (b_d, b_q) = b.split_at_mut(self.dynamic.len());
            lu.solve(b_d);
            quadrature_update(&self.jac_qd, hg, b_d, b_q);
        } else {
            for (x, &i) in self.x_d.iter_mut().zip(&self.dynamic) {
                *x = b[i];
            }
            lu.solve(&mut self.x_d);
            for (x, &i) in self.x_d.iter().zip(&self.dynamic) {
                b[i] = *x;
            }
            for (s, &q) in self.s_q.iter_mut().zip(&self.quadrature) {
                *s = b[q];
            }
            quadrature_update(&self.jac_qd, hg, &self.x_d, &mut self.s_q);
            for (s, &q) in self.s_q.iter().zip(&self.quadrature) {
                b[q] = *s;
            }
        }
    }
}

/// `b_q <- h gamma (b_q + J_QD x_d)`, `J_QD` column-major (column by column: axpy form).
#[inline]
fn quadrature_update(jac_qd: &[f64], hg: f64, x_d: &[f64], b_q: &mut [f64]) {
    let nq = b_q.len();
    if nq == 0 {
        return;
    }
    for (col, &x) in jac_qd.chunks_exact(nq).zip(x_d) {
        for (b, &a) in b_q.iter_mut().zip(col) {
            *b += a * x;
        }
    }
    for b in b_q {
        *b *= hg;
    }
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
    /// increment, so that states of small magnitude (masses of 1e-9 kg) are perturbed
    /// relative to their own scale, not to 1e-5.
    scales: Vec<f64>,
    y_new: Vec<f64>,
    f_new: Vec<f64>,
    y_stage: Vec<f64>,
    /// Stage vectors, `6 n`.
    k: Vec<f64>,
    dense_kind: Dense,
    dense_t0: f64,
    dense_h: f64,
    /// Coefficients of the continuous extension, `5 n`.
    dense: Vec<f64>,
    /// `J = df/dy`, column-major `n x n` (`jac[j * n + i] = df_i/dy_j`); the quadrature
    /// columns are zero (never written).
    jac: Vec<f64>,
    /// The row-major Jacobian of [`System::jacobian`] (`n x n` for Rodas4).
    jac_row_major: Vec<f64>,
    dfdt: Vec<f64>,
    /// `df/dt` is zero ([`System::is_autonomous`]): the stages skip it.
    dfdt_zero: bool,
    /// The dynamic/quadrature split of the Rosenbrock linear algebra.
    blocks: Blocks,
    /// LU of `W_DD`, the dynamic block of the iteration matrix.
    lu: Lu,
    jac_current: bool,
    // Step-size controller state.
    facold: f64,
    h_acc: f64,
    err_acc: f64,
    have_acc: bool,
    last_rejected: bool,
    // Events.
    g_prev: Vec<f64>,
    g_new: Vec<f64>,
    g_tmp: Vec<f64>,
    armed: Vec<bool>,
    has_ref: Vec<bool>,
    /// Functions reported at the current event point, disarmed by the restart there (kept
    /// through a `StopTime` and repeated resets at that point, cleared by the next step).
    fired: Vec<bool>,
    any_fired: bool,
    ta: Vec<f64>,
    ga: Vec<f64>,
    root: Vec<f64>,
    candidate: Vec<Option<Direction>>,
    y_tmp: Vec<f64>,
    located: Vec<LocatedEvent>,
    chatter_times: Vec<f64>,
    chatter_head: Vec<usize>,
    chatter_count: Vec<usize>,
    stats: Stats,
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
        let n = sys.dimension();
        let m = sys.event_count();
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
                quantity: "state",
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
        let k_chatter = options.chatter_max_events;
        let rosenbrock = options.method == Method::Rodas4;
        let blocks = Blocks::new(sys, n, rosenbrock);
        let nd = blocks.dynamic.len();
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
            k: vec![0.0; 6 * n],
            dense_kind: Dense::Constant,
            dense_t0: t0,
            dense_h: 0.0,
            dense: vec![0.0; 5 * n],
            jac: if rosenbrock {
                vec![0.0; n * n]
            } else {
                Vec::new()
            },
            jac_row_major: if rosenbrock {
                vec![0.0; n * n]
            } else {
                Vec::new()
            },
            dfdt: vec![0.0; n],
            dfdt_zero: false,
            lu: Lu::new(if rosenbrock { nd } else { 0 }),
            blocks,
            jac_current: false,
            facold: 1e-4,
            h_acc: 0.0,
            err_acc: 1.0,
            have_acc: false,
            last_rejected: false,
            g_prev: vec![0.0; m],
            g_new: vec![0.0; m],
            g_tmp: vec![0.0; m],
            armed: vec![false; m],
            has_ref: vec![false; m],
            fired: vec![false; m],
            any_fired: false,
            ta: vec![0.0; m],
            ga: vec![0.0; m],
            root: vec![0.0; m],
            candidate: vec![None; m],
            y_tmp: vec![0.0; n],
            located: Vec::with_capacity(m),
            chatter_times: vec![0.0; m * k_chatter],
            chatter_head: vec![0; m],
            chatter_count: vec![0; m],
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
        &self.located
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
    /// method's continuous extension (order 4 for Dormand-Prince, 3 for Rodas4). At `t()` it
    /// returns `y()` exactly.
    pub fn interpolate(&self, t: f64, out: &mut [f64]) -> Result<(), OdeError> {
        if out.len() != self.n {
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
            out.copy_from_slice(&self.y);
        } else {
            dense_eval(
                self.dense_kind,
                &self.dense,
                self.dense_t0,
                self.dense_h,
                self.n,
                t,
                out,
            );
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
                quantity: "state",
                index: i,
                name: sys.state_name(i).to_string(),
            });
        }
        let at_event = t == self.t && self.any_fired;
        if t != self.t {
            self.located.clear();
            self.fired.fill(false);
            self.any_fired = false;
        }
        if t < self.t {
            self.chatter_rollback(t);
        }
        self.t = t;
        self.y.copy_from_slice(y);
        self.restart(sys, "reset", at_event)
    }

    /// Advance by one step. See the crate documentation for the event semantics.
    pub fn step<S: System + ?Sized>(&mut self, sys: &S) -> Result<StepOutcome, OdeError> {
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
        if self.stop_time == Some(self.t) {
            self.stop_time = None;
            self.located.clear();
            return Ok(StepOutcome::StopTime);
        }
        if self.needs_restart {
            self.restart(sys, "restart after event", true)?;
        }
        self.located.clear();
        if self.any_fired {
            self.fired.fill(false);
            self.any_fired = false;
        }

        // Attempt steps until one is accepted.
        let mut rejections = 0usize;
        let (h, t_new) = loop {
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
                    min_step: self.min_step(),
                    cause: RejectionCause::ErrorTest {
                        error_norm: f64::NAN,
                    },
                });
            }
            let result = match self.opts.method {
                Method::DormandPrince5 => self.attempt_dopri5(sys, h, t_new),
                Method::Rodas4 => self.attempt_rodas4(sys, h, t_new)?,
            };
            let rejection = match result {
                Ok(err) => {
                    if self.opts.fixed_step_s.is_some() {
                        break (h, t_new);
                    }
                    if err <= 1.0 {
                        self.controller_accept(h, err, h_proposed, truncated);
                        break (h, t_new);
                    }
                    self.controller_reject(h, err);
                    Rejection::ErrorTest(err)
                }
                Err(r) => {
                    if self.opts.fixed_step_s.is_some() {
                        return Err(OdeError::FixedStepFailed {
                            t: self.t,
                            h,
                            cause: r.to_cause(sys),
                        });
                    }
                    self.h_next = 0.25 * h;
                    self.last_rejected = true;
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
            let min_step = self.min_step();
            if self.h_next < min_step {
                return Err(OdeError::StepSizeUnderflow {
                    t: self.t,
                    h: self.h_next,
                    min_step,
                    cause: rejection.to_cause(sys),
                });
            }
        };

        // Accepted: the continuous extension over [t, t_new].
        self.stats.steps += 1;
        self.build_dense(h);
        self.dense_t0 = self.t;
        self.dense_h = h;
        self.t_prev = self.t;
        self.jac_current = false;

        if self.m > 0 {
            sys.events(t_new, &self.y_new, &mut self.g_new);
            check_events_finite(sys, &self.g_new, t_new, h)?;
            if let Some(te) = self.find_events(sys, h, t_new)? {
                if te == t_new {
                    core::mem::swap(&mut self.y, &mut self.y_new);
                } else {
                    dense_eval(
                        self.dense_kind,
                        &self.dense,
                        self.dense_t0,
                        self.dense_h,
                        self.n,
                        te,
                        &mut self.y,
                    );
                }
                // The event functions' time scale is now known to be at most the part of the
                // step before the event: a step much longer than that would resolve the next
                // crossing only to the round-off of a long interpolant (and could jump over a
                // whole bounce of a Zeno cascade). Bound the next step to ten times it.
                let before = te - self.t_prev;
                self.h_next = self.h_next.min((10.0 * before).max(1e-3 * h));
                self.t = te;
                self.needs_restart = true;
                self.stats.events += self.located.len() as u64;
                for e in &self.located {
                    self.fired[e.index] = true;
                }
                self.any_fired = true;
                for j in 0..self.located.len() {
                    let i = self.located[j].index;
                    if let Err(count) = self.chatter_record(i, te) {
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
                return Ok(StepOutcome::Event);
            }
            core::mem::swap(&mut self.g_prev, &mut self.g_new);
            for (a, g) in self.armed.iter_mut().zip(&self.g_prev) {
                *a = *g != 0.0;
            }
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

    fn min_step(&self) -> f64 {
        self.opts.min_step_s.max(16.0 * EPS * self.t.abs())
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
                quantity: "derivative",
                index: i,
                name: sys.state_name(i).to_string(),
            });
        }
        if self.m > 0 {
            sys.events(t, &self.y, &mut self.g_prev);
            check_events_finite(sys, &self.g_prev, t, self.h_next)?;
            for (a, g) in self.armed.iter_mut().zip(&self.g_prev) {
                *a = *g != 0.0;
            }
            if disarm_fired {
                for (a, f) in self.armed.iter_mut().zip(&self.fired) {
                    *a &= !f;
                }
            }
        }
        self.t_prev = t;
        self.dense_kind = Dense::Constant;
        self.dense_t0 = t;
        self.dense_h = 0.0;
        self.dense[..self.n].copy_from_slice(&self.y);
        self.jac_current = false;
        self.needs_restart = false;
        self.last_rejected = false;
        Ok(())
    }

    /// The starting step size of Hairer, Norsett & Wanner I, II.4 (`hinit` of `dopri5.f`).
    fn initial_step<S: System + ?Sized>(&mut self, sys: &S) -> f64 {
        let n = self.n;
        let order = f64::from(self.opts.method.order());
        let hmax = self.opts.max_step_s;
        if n == 0 {
            return 1e-6_f64.min(hmax);
        }
        let mut dnf = 0.0;
        let mut dny = 0.0;
        for i in 0..n {
            let sk = (self.atol[i] + self.opts.rtol * self.y[i].abs()).max(f64::MIN_POSITIVE);
            dnf += (self.f[i] / sk).powi(2);
            dny += (self.y[i] / sk).powi(2);
        }
        dnf /= n as f64;
        dny /= n as f64;
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(hmax);
        for i in 0..n {
            self.y_stage[i] = self.y[i] + h * self.f[i];
        }
        if rhs(
            sys,
            &mut self.stats,
            self.t + h,
            &self.y_stage,
            &mut self.f_new,
        )
        .is_err()
        {
            return h * 0.1;
        }
        let mut der2 = 0.0;
        for i in 0..n {
            let sk = (self.atol[i] + self.opts.rtol * self.y[i].abs()).max(f64::MIN_POSITIVE);
            der2 += ((self.f_new[i] - self.f[i]) / sk).powi(2);
        }
        let der2 = (der2 / n as f64).sqrt() / h;
        if !der2.is_finite() {
            return h * 0.1;
        }
        let der12 = der2.max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(1.0 / order)
        };
        (100.0 * h).min(h1).min(hmax)
    }

    /// One Dormand-Prince attempt from `(t, y)` with `f(t, y)` in `self.f` (FSAL). Leaves
    /// `y_new`, `f_new = f(t_new, y_new)` and the stages `k2..k6` in `self.k[0..5n]`.
    fn attempt_dopri5<S: System + ?Sized>(
        &mut self,
        sys: &S,
        h: f64,
        t_new: f64,
    ) -> Result<f64, Rejection> {
        use dp5::*;
        let n = self.n;
        let t = self.t;
        let [k2, k3, k4, k5, k6, _] = split6(&mut self.k, n);
        let (y, k1, ys, st) = (&self.y, &self.f, &mut self.y_stage, &mut self.stats);
        let np = Rejection::NonPhysical;
        for i in 0..n {
            ys[i] = y[i] + h * (A21 * k1[i]);
        }
        rhs(sys, st, t + C2 * h, ys, k2).map_err(np)?;
        for i in 0..n {
            ys[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        rhs(sys, st, t + C3 * h, ys, k3).map_err(np)?;
        for i in 0..n {
            ys[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        rhs(sys, st, t + C4 * h, ys, k4).map_err(np)?;
        for i in 0..n {
            ys[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        rhs(sys, st, t + C5 * h, ys, k5).map_err(np)?;
        for i in 0..n {
            ys[i] =
                y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        rhs(sys, st, t + h, ys, k6).map_err(np)?;
        let y_new = &mut self.y_new;
        for i in 0..n {
            y_new[i] =
                y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        rhs(sys, st, t_new, y_new, &mut self.f_new).map_err(np)?;
        let k7 = &self.f_new;
        let (k3, k4, k5, k6) = (&*k3, &*k4, &*k5, &*k6);
        let err = error_norm(&self.atol, self.opts.rtol, &self.y, &self.y_new, |i| {
            h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i])
        });
        if !err.is_finite() {
            return Err(Rejection::NonFinite(first_non_finite(
                &self.y_new,
                &self.f_new,
            )));
        }
        Ok(err)
    }

    /// Form `J = df/dy` and `df/dt` at `(t, y)` (analytic when the system gives it).
    fn compute_jacobian<S: System + ?Sized>(&mut self, sys: &S) -> Result<(), OdeError> {
        let n = self.n;
        let t = self.t;
        self.stats.jacobian_evaluations += 1;
        let hn = self.h_next;
        let fd_err = |cause| OdeError::NonPhysical {
            t,
            h: hn,
            during: "finite-difference Jacobian",
            cause,
        };
        match sys.jacobian(t, &self.y, &mut self.jac_row_major) {
            Some(Ok(())) => {
                // Transposed, the dynamic columns only.
                for &j in &self.blocks.dynamic {
                    for (i, x) in self.jac[j * n..(j + 1) * n].iter_mut().enumerate() {
                        *x = self.jac_row_major[i * n + j];
                    }
                }
            }
            Some(Err(cause)) => {
                return Err(OdeError::NonPhysical {
                    t,
                    h: self.h_next,
                    during: "Jacobian",
                    cause,
                })
            }
            None => {
                // Forward differences, column by column, backward if the forward point is
                // non-physical. The increment is `sqrt(eps) max(|y_j|, scale_j)` (Dennis &
                // Schnabel), with the state's tolerance scale as its typical magnitude. Only
                // the dynamic columns: a quadrature's column is zero.
                self.y_stage.copy_from_slice(&self.y);
                for &j in &self.blocks.dynamic {
                    let yj = self.y[j];
                    let delta = EPS.sqrt() * yj.abs().max(self.scales[j]);
                    self.y_stage[j] = yj + delta;
                    let mut d = self.y_stage[j] - yj;
                    if let Err(first) = rhs(sys, &mut self.stats, t, &self.y_stage, &mut self.f_new)
                    {
                        self.y_stage[j] = yj - delta;
                        d = self.y_stage[j] - yj;
                        if rhs(sys, &mut self.stats, t, &self.y_stage, &mut self.f_new).is_err() {
                            return Err(fd_err(first));
                        }
                    }
                    for ((x, fd), f) in self.jac[j * n..(j + 1) * n]
                        .iter_mut()
                        .zip(&self.f_new)
                        .zip(&self.f)
                    {
                        *x = (fd - f) / d;
                    }
                    self.y_stage[j] = yj;
                }
            }
        }
        let bad = self.jac.iter().fold(false, |bad, v| bad | !v.is_finite());
        if bad {
            let (i, j) = (0..n * n)
                .map(|idx| (idx / n, idx % n))
                .find(|&(i, j)| !self.jac[j * n + i].is_finite())
                .unwrap_or((0, 0));
            return Err(OdeError::NonFinite {
                t,
                h: self.h_next,
                quantity: "Jacobian entry",
                index: i * n + j,
                name: format!("d({})/d({})", sys.state_name(i), sys.state_name(j)),
            });
        }
        self.blocks.gather(&self.jac, n);
        self.dfdt_zero = sys.is_autonomous();
        if !self.dfdt_zero {
            let delta = (EPS * t.abs().max(1e-5)).sqrt();
            let mut d = (t + delta) - t;
            if let Err(first) = rhs(sys, &mut self.stats, t + d, &self.y, &mut self.f_new) {
                d = (t - delta) - t;
                if rhs(sys, &mut self.stats, t + d, &self.y, &mut self.f_new).is_err() {
                    return Err(fd_err(first));
                }
            }
            for i in 0..n {
                self.dfdt[i] = (self.f_new[i] - self.f[i]) / d;
            }
            if let Some(i) = self.dfdt.iter().position(|v| !v.is_finite()) {
                return Err(OdeError::NonFinite {
                    t,
                    h: self.h_next,
                    quantity: "df/dt",
                    index: i,
                    name: sys.state_name(i).to_string(),
                });
            }
        }
        Ok(())
    }

    /// One Rodas4 attempt. Leaves `y_new`, `f_new` and `k1..k6` in `self.k`.
    fn attempt_rodas4<S: System + ?Sized>(
        &mut self,
        sys: &S,
        h: f64,
        t_new: f64,
    ) -> Result<Result<f64, Rejection>, OdeError> {
        use ro::*;
        let n = self.n;
        let t = self.t;
        if !self.jac_current {
            self.compute_jacobian(sys)?;
            self.jac_current = true;
        }
        let hg = h * GAMMA;
        self.lu
            .set_shifted_negative_gathered(1.0 / hg, &self.jac, n, &self.blocks.dynamic);
        self.stats.lu_factorisations += 1;
        if self.lu.factor().is_err() {
            return Ok(Err(Rejection::Singular));
        }
        let [k1, k2, k3, k4, k5, k6] = split6(&mut self.k, n);
        let (y, f0, ys, dy, st, lu, blk) = (
            &self.y,
            &self.f,
            &mut self.y_stage,
            &mut self.y_new,
            &mut self.stats,
            &self.lu,
            &mut self.blocks,
        );
        // `+ h d_i df/dt` comes last in each stage's right-hand side, so skipping it when
        // `df/dt = 0` changes nothing.
        let ft = (!self.dfdt_zero).then_some(&self.dfdt[..]);
        let add_dfdt = |k: &mut [f64], hd: f64| {
            if let Some(ft) = ft {
                for (ki, fi) in k.iter_mut().zip(ft) {
                    *ki += hd * fi;
                }
            }
        };
        let (hd1, hd2, hd3, hd4) = (h * D1, h * D2, h * D3, h * D4);
        let hi = 1.0 / h;
        let np = Rejection::NonPhysical;
        // Stage 1.
        k1.copy_from_slice(f0);
        add_dfdt(k1, hd1);
        blk.solve(lu, hg, k1);
        // Stage 2.
        for i in 0..n {
            ys[i] = y[i] + A21 * k1[i];
        }
        if let Err(e) = rhs(sys, st, t + C2 * h, ys, dy) {
            return Ok(Err(np(e)));
        }
        for i in 0..n {
            k2[i] = dy[i] + hi * (C21 * k1[i]);
        }
        add_dfdt(k2, hd2);
        blk.solve(lu, hg, k2);
        // Stage 3.
        for i in 0..n {
            ys[i] = y[i] + A31 * k1[i] + A32 * k2[i];
        }
        if let Err(e) = rhs(sys, st, t + C3 * h, ys, dy) {
            return Ok(Err(np(e)));
        }
        for i in 0..n {
            k3[i] = dy[i] + hi * (C31 * k1[i] + C32 * k2[i]);
        }
        add_dfdt(k3, hd3);
        blk.solve(lu, hg, k3);
        // Stage 4.
        for i in 0..n {
            ys[i] = y[i] + A41 * k1[i] + A42 * k2[i] + A43 * k3[i];
        }
        if let Err(e) = rhs(sys, st, t + C4 * h, ys, dy) {
            return Ok(Err(np(e)));
        }
        for i in 0..n {
            k4[i] = dy[i] + hi * (C41 * k1[i] + C42 * k2[i] + C43 * k3[i]);
        }
        add_dfdt(k4, hd4);
        blk.solve(lu, hg, k4);
        // Stage 5.
        for i in 0..n {
            ys[i] = y[i] + A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i];
        }
        if let Err(e) = rhs(sys, st, t + h, ys, dy) {
            return Ok(Err(np(e)));
        }
        for i in 0..n {
            k5[i] = dy[i] + hi * (C51 * k1[i] + C52 * k2[i] + C53 * k3[i] + C54 * k4[i]);
        }
        blk.solve(lu, hg, k5);
        // Stage 6: the embedded solution, then the solution.
        for i in 0..n {
            ys[i] += k5[i];
        }
        if let Err(e) = rhs(sys, st, t + h, ys, dy) {
            return Ok(Err(np(e)));
        }
        for i in 0..n {
            k6[i] =
                dy[i] + hi * (C61 * k1[i] + C62 * k2[i] + C63 * k3[i] + C64 * k4[i] + C65 * k5[i]);
        }
        blk.solve(lu, hg, k6);
        let y_new = dy;
        for i in 0..n {
            y_new[i] = ys[i] + k6[i];
        }
        if let Err(e) = rhs(sys, st, t_new, y_new, &mut self.f_new) {
            return Ok(Err(np(e)));
        }
        let k6 = &*k6;
        let err = error_norm(&self.atol, self.opts.rtol, &self.y, &self.y_new, |i| k6[i]);
        if !err.is_finite() || self.f_new.iter().any(|v| !v.is_finite()) {
            return Ok(Err(Rejection::NonFinite(first_non_finite(
                &self.y_new,
                &self.f_new,
            ))));
        }
        Ok(Ok(err))
    }

    /// Fill the continuous extension of the step of size `h` just accepted.
    fn build_dense(&mut self, h: f64) {
        let n = self.n;
        let (r1, rest) = self.dense.split_at_mut(n);
        let (r2, rest) = rest.split_at_mut(n);
        let (r3, rest) = rest.split_at_mut(n);
        let (r4, r5) = rest.split_at_mut(n);
        let (y, y_new) = (&self.y, &self.y_new);
        match self.opts.method {
            Method::DormandPrince5 => {
                use dp5::*;
                self.dense_kind = Dense::Dopri;
                let k = &self.k;
                let (k1, k7) = (&self.f, &self.f_new);
                let (k3, k4, k5, k6) = (
                    &k[n..2 * n],
                    &k[2 * n..3 * n],
                    &k[3 * n..4 * n],
                    &k[4 * n..5 * n],
                );
                for i in 0..n {
                    let ydiff = y_new[i] - y[i];
                    let bspl = h * k1[i] - ydiff;
                    r1[i] = y[i];
                    r2[i] = ydiff;
                    r3[i] = bspl;
                    r4[i] = ydiff - h * k7[i] - bspl;
                    r5[i] = h
                        * (D1 * k1[i]
                            + D3 * k3[i]
                            + D4 * k4[i]
                            + D5 * k5[i]
                            + D6 * k6[i]
                            + D7 * k7[i]);
                }
            }
            Method::Rodas4 => {
                use ro::*;
                self.dense_kind = Dense::Rodas;
                let k = &self.k;
                let (k1, k2, k3, k4, k5) = (
                    &k[..n],
                    &k[n..2 * n],
                    &k[2 * n..3 * n],
                    &k[3 * n..4 * n],
                    &k[4 * n..5 * n],
                );
                for i in 0..n {
                    r1[i] = y[i];
                    r2[i] = y_new[i];
                    r3[i] = D21 * k1[i] + D22 * k2[i] + D23 * k3[i] + D24 * k4[i] + D25 * k5[i];
                    r4[i] = D31 * k1[i] + D32 * k2[i] + D33 * k3[i] + D34 * k4[i] + D35 * k5[i];
                }
            }
        }
    }

    /// Step-size after an accepted step: the PI controller of Hairer, Norsett & Wanner I, II.4
    /// (eq. (4.13) with beta = 0.04, `dopri5.f`) for Dormand-Prince; for Rodas4 the controller of
    /// `rodas.f` with Gustafsson's predictive correction (Hairer & Wanner II, IV.8, eq. (8.21)).
    fn controller_accept(&mut self, h: f64, err: f64, h_proposed: f64, truncated: bool) {
        let mut hnew = match self.opts.method {
            Method::DormandPrince5 => {
                const BETA: f64 = 0.04;
                let expo1 = 0.2 - BETA * 0.75;
                let fac11 = err.powf(expo1);
                let fac = (fac11 / self.facold.powf(BETA) / 0.9).clamp(0.1, 5.0);
                self.facold = err.max(1e-4);
                h / fac
            }
            Method::Rodas4 => {
                let mut fac = (err.powf(0.25) / 0.9).clamp(1.0 / 6.0, 5.0);
                if self.have_acc {
                    let facgus = ((self.h_acc / h) * (err * err / self.err_acc).powf(0.25) / 0.9)
                        .clamp(1.0 / 6.0, 5.0);
                    fac = fac.max(facgus);
                }
                self.have_acc = true;
                self.h_acc = h;
                self.err_acc = err.max(1e-2);
                h / fac
            }
        };
        if self.last_rejected {
            hnew = hnew.min(h);
        }
        if truncated && hnew >= h {
            // A step shortened to hit a stop time says nothing against the step proposed.
            hnew = hnew.max(h_proposed);
        }
        self.h_next = hnew.min(self.opts.max_step_s);
        self.last_rejected = false;
    }

    /// Step-size after an error-test rejection.
    fn controller_reject(&mut self, h: f64, err: f64) {
        let fac = match self.opts.method {
            Method::DormandPrince5 => (err.powf(0.2 - 0.04 * 0.75) / 0.9).min(5.0),
            Method::Rodas4 => (err.powf(0.25) / 0.9).clamp(1.0 / 6.0, 5.0),
        };
        self.h_next = h / fac;
        self.last_rejected = true;
    }

    /// `g_i` at `t` on the continuous extension of the current step.
    fn g_at<S: System + ?Sized>(
        &mut self,
        sys: &S,
        i: usize,
        t: f64,
        h: f64,
    ) -> Result<f64, OdeError> {
        dense_eval(
            self.dense_kind,
            &self.dense,
            self.dense_t0,
            self.dense_h,
            self.n,
            t,
            &mut self.y_tmp,
        );
        sys.events(t, &self.y_tmp, &mut self.g_tmp);
        check_events_finite(sys, &self.g_tmp, t, h)?;
        Ok(self.g_tmp[i])
    }

    /// Detect sign changes over the accepted step `[t, t_new]`, locate them, and fill
    /// `self.located` with the earliest ones. Returns the event time, if any.
    fn find_events<S: System + ?Sized>(
        &mut self,
        sys: &S,
        h: f64,
        t_new: f64,
    ) -> Result<Option<f64>, OdeError> {
        let t0 = self.t;
        let tol = 4.0 * EPS * t_new.abs().max(h);
        let same = 2.0 * tol;
        // Disarmed functions (at zero at the step start) take their reference sign just after it.
        let mut probe = None;
        if self.armed.iter().any(|a| !a) {
            let delta = 100.0 * EPS * (t0.abs() + h);
            if delta < 0.5 * h {
                let tp = t0 + delta;
                self.g_at(sys, 0, tp, h)?;
                probe = Some(tp);
            }
        }
        let mut any = false;
        for i in 0..self.m {
            self.candidate[i] = None;
            self.has_ref[i] = false;
            let (ta, ga) = if self.armed[i] {
                (t0, self.g_prev[i])
            } else {
                match probe {
                    Some(tp) if self.g_tmp[i] != 0.0 => (tp, self.g_tmp[i]),
                    _ => continue,
                }
            };
            self.ta[i] = ta;
            self.ga[i] = ga;
            self.has_ref[i] = true;
            if let Some(dir) = crossing(sys, i, ga, self.g_new[i]) {
                self.candidate[i] = Some(dir);
                any = true;
            }
        }
        if !any {
            // A crossing within round-off after a stop time coincides with it: look just past
            // the step end on the (extrapolated) continuous extension.
            if self.stop_time == Some(t_new) {
                self.g_at(sys, 0, t_new + same, h)?;
                for i in 0..self.m {
                    if self.has_ref[i] {
                        if let Some(direction) = crossing(sys, i, self.ga[i], self.g_tmp[i]) {
                            self.located.push(LocatedEvent {
                                index: i,
                                direction,
                            });
                        }
                    }
                }
                if !self.located.is_empty() {
                    return Ok(Some(t_new));
                }
            }
            return Ok(None);
        }
        let mut best = f64::INFINITY;
        for i in 0..self.m {
            if self.candidate[i].is_some() {
                let r =
                    self.locate(sys, i, self.ta[i], self.ga[i], t_new, self.g_new[i], tol, h)?;
                self.root[i] = r;
                best = best.min(r);
            }
        }
        for i in 0..self.m {
            if let Some(direction) = self.candidate[i] {
                if self.root[i] <= best + same {
                    self.located.push(LocatedEvent {
                        index: i,
                        direction,
                    });
                }
            }
        }
        // An event within round-off of the step end is at the step end (exactly, so that a
        // state event coinciding with the stop time is reported at the stop time).
        Ok(Some(if t_new - best <= same { t_new } else { best }))
    }

    /// Anderson-Bjorck regula falsi on `g_i` over `[a, b]`, `g_i(a)` of one sign and `g_i(b)`
    /// zero or of the other; keeps the bracket and returns its end on the changed side once it
    /// is narrower than `tol` (or a point where `g_i` is exactly zero).
    #[allow(clippy::too_many_arguments)]
    fn locate<S: System + ?Sized>(
        &mut self,
        sys: &S,
        i: usize,
        mut a: f64,
        ga: f64,
        mut b: f64,
        gb: f64,
        tol: f64,
        h: f64,
    ) -> Result<f64, OdeError> {
        let s = if ga > 0.0 { 1.0 } else { -1.0 };
        // Normalised so that va > 0 (unchanged) and vb <= 0 (changed).
        let mut va = s * ga;
        let mut vb = s * gb;
        let mut side = 0i8;
        let mut width = b - a;
        let mut since_halving = 0;
        for _ in 0..200 {
            if b - a <= tol {
                break;
            }
            let mut x = if since_halving >= 3 {
                0.5 * (a + b)
            } else {
                b - vb * (b - a) / (vb - va)
            };
            if !(x > a && x < b) {
                x = 0.5 * (a + b);
            }
            let gap = 0.25 * tol;
            x = x.max(a + gap).min(b - gap);
            let vx = s * self.g_at(sys, i, x, h)?;
            if vx <= 0.0 {
                if vx == 0.0 {
                    return Ok(x);
                }
                if side == 1 {
                    let mf = 1.0 - vx / vb;
                    va *= if mf > 0.0 { mf } else { 0.5 };
                }
                b = x;
                vb = vx;
                side = 1;
            } else {
                if side == -1 {
                    let mf = 1.0 - vx / va;
                    vb *= if mf > 0.0 { mf } else { 0.5 };
                }
                a = x;
                va = vx;
                side = -1;
            }
            since_halving += 1;
            if b - a <= 0.5 * width {
                width = b - a;
                since_halving = 0;
            }
        }
        Ok(b)
    }

    /// Record an event of function `i` at `t` for the chattering guard; `Err(count)` when it
    /// makes more than `chatter_max_events` within the window.
    fn chatter_record(&mut self, i: usize, t: f64) -> Result<(), usize> {
        let k = self.opts.chatter_max_events;
        let base = i * k;
        let head = self.chatter_head[i];
        if self.chatter_count[i] == k {
            let oldest = self.chatter_times[base + head];
            if t - oldest <= self.opts.chatter_window_s {
                return Err(k + 1);
            }
        }
        self.chatter_times[base + head] = t;
        self.chatter_head[i] = (head + 1) % k;
        self.chatter_count[i] = (self.chatter_count[i] + 1).min(k);
        Ok(())
    }

    /// Forget recorded events after `t` (a roll-back).
    fn chatter_rollback(&mut self, t: f64) {
        let k = self.opts.chatter_max_events;
        for i in 0..self.m {
            while self.chatter_count[i] > 0 {
                let newest = (self.chatter_head[i] + k - 1) % k;
                if self.chatter_times[i * k + newest] > t {
                    self.chatter_head[i] = newest;
                    self.chatter_count[i] -= 1;
                } else {
                    break;
                }
            }
        }
    }
}
