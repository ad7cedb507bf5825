//! State events: detection of sign changes over an accepted step, location of each crossing on
//! the dense output by Anderson-Björck regula falsi, and the grouping of coincident crossings
//! (the semantics are in the crate documentation).

use super::dense::DenseOutput;
use super::{LocatedEvent, EPS};
use crate::{Direction, NonFiniteQuantity, OdeError, System};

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
fn check_finite<S: System + ?Sized>(sys: &S, g: &[f64], t: f64, h: f64) -> Result<(), OdeError> {
    match g.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(OdeError::NonFinite {
            t,
            h,
            quantity: NonFiniteQuantity::EventFunction,
            index: i,
            name: sys.event_name(i).to_string(),
        }),
    }
}

/// The event functions' values and arming at the step start and end, the work buffers of the
/// location, and the events located at the current point.
#[derive(Clone, Debug)]
pub(super) struct EventLocator {
    /// `g` at the step start.
    g_prev: Vec<f64>,
    /// `g` at the step end.
    g_new: Vec<f64>,
    /// `g` at a point inside the step (location, probe).
    g_tmp: Vec<f64>,
    /// Whether `g_prev[i]` is the reference sign of function `i` (else it is taken just after
    /// the step start).
    armed: Vec<bool>,
    /// Whether function `i` has a reference sign in the current step.
    has_ref: Vec<bool>,
    /// Functions reported at the current event point, disarmed by the restart there (kept
    /// through a `StopTime` and repeated resets at that point, cleared by the next step).
    fired: Vec<bool>,
    any_fired: bool,
    /// Reference time and value of each function in the current step.
    ta: Vec<f64>,
    ga: Vec<f64>,
    /// The located crossing of each candidate.
    root: Vec<f64>,
    candidate: Vec<Option<Direction>>,
    /// The dense output at a point inside the step.
    y_tmp: Vec<f64>,
    located: Vec<LocatedEvent>,
}

impl EventLocator {
    /// Buffers for `m` event functions of a system of `n` states.
    pub(super) fn new(m: usize, n: usize) -> EventLocator {
        EventLocator {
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
        }
    }

    /// The events located at the current point, in ascending index order.
    pub(super) fn located(&self) -> &[LocatedEvent] {
        &self.located
    }

    pub(super) fn clear_located(&mut self) {
        self.located.clear();
    }

    /// Whether the current point is an event point (some function was reported there).
    pub(super) fn any_fired(&self) -> bool {
        self.any_fired
    }

    /// Forget which functions were reported at the current point.
    pub(super) fn clear_fired(&mut self) {
        if self.any_fired {
            self.fired.fill(false);
            self.any_fired = false;
        }
    }

    /// Mark the located functions as reported at the current point.
    pub(super) fn mark_fired(&mut self) {
        for e in &self.located {
            self.fired[e.index] = true;
        }
        self.any_fired = true;
    }

    /// Evaluate `g` at a (re)start point `(t, y)` and arm every function that is not exactly
    /// zero there; with `disarm_fired`, the functions reported at this point stay disarmed.
    pub(super) fn restart<S: System + ?Sized>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64],
        h: f64,
        disarm_fired: bool,
    ) -> Result<(), OdeError> {
        sys.events(t, y, &mut self.g_prev);
        check_finite(sys, &self.g_prev, t, h)?;
        for (a, g) in self.armed.iter_mut().zip(&self.g_prev) {
            *a = *g != 0.0;
        }
        if disarm_fired {
            for (a, f) in self.armed.iter_mut().zip(&self.fired) {
                *a &= !f;
            }
        }
        Ok(())
    }

    /// Where the solver writes `g` at the end `(t_new, y_new)` of an attempt that passed the
    /// error test ([`super::Solver::evaluate_end_point`]).
    pub(super) fn end_values_mut(&mut self) -> &mut [f64] {
        &mut self.g_new
    }

    /// The end values of an accepted step are finite.
    pub(super) fn check_end_values<S: System + ?Sized>(
        &self,
        sys: &S,
        t_new: f64,
        h: f64,
    ) -> Result<(), OdeError> {
        check_finite(sys, &self.g_new, t_new, h)
    }

    /// The step end becomes the next step's start (no event in the step).
    pub(super) fn advance(&mut self) {
        core::mem::swap(&mut self.g_prev, &mut self.g_new);
        for (a, g) in self.armed.iter_mut().zip(&self.g_prev) {
            *a = *g != 0.0;
        }
    }

    /// `g_i` at `t` on the continuous extension of the current step (every function is
    /// evaluated, into `g_tmp`).
    fn g_at<S: System + ?Sized>(
        &mut self,
        sys: &S,
        dense: &DenseOutput,
        i: usize,
        t: f64,
        h: f64,
    ) -> Result<f64, OdeError> {
        dense.eval(t, &mut self.y_tmp);
        sys.events(t, &self.y_tmp, &mut self.g_tmp);
        check_finite(sys, &self.g_tmp, t, h)?;
        Ok(self.g_tmp[i])
    }

    /// Detect sign changes over the accepted step `[t0, t_new]` of size `h` (the end values
    /// from [`EventLocator::evaluate_end`]), locate them, and fill `located` with the earliest
    /// ones. Returns the event time, if any.
    pub(super) fn find<S: System + ?Sized>(
        &mut self,
        sys: &S,
        dense: &DenseOutput,
        (t0, h, t_new): (f64, f64, f64),
        stop_time: Option<f64>,
    ) -> Result<Option<f64>, OdeError> {
        let tol = 4.0 * EPS * t_new.abs().max(h);
        let same = 2.0 * tol;
        if !self.candidates(sys, dense, t0, h)? {
            if stop_time == Some(t_new) {
                return self.coincident_with_stop_time(sys, dense, t_new, same, h);
            }
            return Ok(None);
        }
        let mut best = f64::INFINITY;
        for i in 0..self.g_prev.len() {
            if self.candidate[i].is_some() {
                let bracket = (self.ta[i], self.ga[i], t_new, self.g_new[i]);
                let r = self.locate(sys, dense, i, bracket, tol, h)?;
                self.root[i] = r;
                best = best.min(r);
            }
        }
        // Every candidate located within `same` of the earliest is reported with it.
        for i in 0..self.g_prev.len() {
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

    /// Give every function its reference sign in the step starting at `t0` and mark those
    /// that cross zero by the step end (passing the direction filter) as candidates. Returns
    /// whether there is any.
    fn candidates<S: System + ?Sized>(
        &mut self,
        sys: &S,
        dense: &DenseOutput,
        t0: f64,
        h: f64,
    ) -> Result<bool, OdeError> {
        // Disarmed functions (at zero at the step start) take their reference sign just after it.
        let mut probe = None;
        if self.armed.iter().any(|a| !a) {
            let delta = 100.0 * EPS * (t0.abs() + h);
            if delta < 0.5 * h {
                let tp = t0 + delta;
                self.g_at(sys, dense, 0, tp, h)?;
                probe = Some(tp);
            }
        }
        let mut any = false;
        for i in 0..self.g_prev.len() {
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
        Ok(any)
    }

    /// No crossing inside a step that ends on the stop time: a crossing within round-off
    /// after it coincides with it. Look just past the step end (`same` after it) on the
    /// extrapolated continuous extension.
    fn coincident_with_stop_time<S: System + ?Sized>(
        &mut self,
        sys: &S,
        dense: &DenseOutput,
        t_new: f64,
        same: f64,
        h: f64,
    ) -> Result<Option<f64>, OdeError> {
        self.g_at(sys, dense, 0, t_new + same, h)?;
        for i in 0..self.g_prev.len() {
            if self.has_ref[i] {
                if let Some(direction) = crossing(sys, i, self.ga[i], self.g_tmp[i]) {
                    self.located.push(LocatedEvent {
                        index: i,
                        direction,
                    });
                }
            }
        }
        Ok((!self.located.is_empty()).then_some(t_new))
    }

    /// Anderson-Björck regula falsi on `g_i` over `[a, b]`, `bracket = (a, g_i(a), b, g_i(b))`
    /// with `g_i(a)` of one sign and `g_i(b)` zero or of the other; keeps the bracket and
    /// returns its end on the changed side once it is narrower than `tol` (or a point where
    /// `g_i` is exactly zero).
    fn locate<S: System + ?Sized>(
        &mut self,
        sys: &S,
        dense: &DenseOutput,
        i: usize,
        (mut a, ga, mut b, gb): (f64, f64, f64, f64),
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
            let vx = s * self.g_at(sys, dense, i, x, h)?;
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
}
