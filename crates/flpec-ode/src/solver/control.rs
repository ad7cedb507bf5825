//! Step-size control: the error measure, the controllers after an accepted or a rejected step,
//! the starting step size and the smallest step allowed.

use super::stage::rhs;
use super::{Solver, EPS};
use crate::{Method, System};

/// The weighted RMS norm of `err` against `atol + rtol max(|y|, |y_new|)`.
#[inline]
pub(super) fn error_norm(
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

/// The smallest step a rejection may shrink to: [`crate::Options::min_step_s`] or the
/// round-off limit `16 eps |t|`, whichever is larger.
pub(super) fn min_step(min_step_s: f64, t: f64) -> f64 {
    min_step_s.max(16.0 * EPS * t.abs())
}

/// The exponent of a Rosenbrock method's controller, `1 / (q + 1)` for an embedded estimate of
/// order `q`: 1/4 for Rodas4 (order 3), 1/5 for Rodas5 (order 4; and for Dormand-Prince's
/// estimate, whose controller does not use it).
fn rosenbrock_exponent(method: Method) -> f64 {
    match method {
        Method::Rodas4 => 0.25,
        Method::Rodas5 | Method::DormandPrince5 => 0.2,
    }
}

/// The controller's memory: the previous error (Dormand-Prince's PI controller), the last
/// accepted step and error (Gustafsson's predictive controller for Rodas4 and Rodas5), and
/// whether the step before was rejected (then the next may not grow). It computes the next
/// step size; the solver applies it.
#[derive(Clone, Debug)]
pub(super) struct StepControl {
    method: Method,
    max_step_s: f64,
    facold: f64,
    h_acc: f64,
    err_acc: f64,
    have_acc: bool,
    last_rejected: bool,
}

impl StepControl {
    pub(super) fn new(method: Method, max_step_s: f64) -> StepControl {
        StepControl {
            method,
            max_step_s,
            facold: 1e-4,
            h_acc: 0.0,
            err_acc: 1.0,
            have_acc: false,
            last_rejected: false,
        }
    }

    /// The next step size after an accepted step of size `h` with error norm `err`: the PI
    /// controller of Hairer, Norsett & Wanner I, II.4 (eq. (4.13) with beta = 0.04,
    /// `dopri5.f`) for Dormand-Prince; for Rodas4 and Rodas5 the controller of `rodas.f` with
    /// Gustafsson's predictive correction (Hairer & Wanner II, IV.8, eq. (8.21)), with the
    /// exponent 1/4 (Rodas4's estimate is of order 3) or 1/5 (Rodas5's, order 4).
    /// `truncated`: the step was shortened from `h_proposed` to hit a stop time.
    pub(super) fn accept(&mut self, h: f64, err: f64, h_proposed: f64, truncated: bool) -> f64 {
        let mut hnew = match self.method {
            Method::DormandPrince5 => {
                const BETA: f64 = 0.04;
                let expo1 = 0.2 - BETA * 0.75;
                let fac11 = err.powf(expo1);
                let fac = (fac11 / self.facold.powf(BETA) / 0.9).clamp(0.1, 5.0);
                self.facold = err.max(1e-4);
                h / fac
            }
            Method::Rodas4 | Method::Rodas5 => {
                let expo = rosenbrock_exponent(self.method);
                let mut fac = (err.powf(expo) / 0.9).clamp(1.0 / 6.0, 5.0);
                if self.have_acc {
                    let facgus = ((self.h_acc / h) * (err * err / self.err_acc).powf(expo) / 0.9)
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
        self.last_rejected = false;
        hnew.min(self.max_step_s)
    }

    /// The next step size after an error-test rejection of a step of size `h`.
    pub(super) fn reject(&mut self, h: f64, err: f64) -> f64 {
        let fac = match self.method {
            Method::DormandPrince5 => (err.powf(0.2 - 0.04 * 0.75) / 0.9).min(5.0),
            Method::Rodas4 | Method::Rodas5 => {
                (err.powf(rosenbrock_exponent(self.method)) / 0.9).clamp(1.0 / 6.0, 5.0)
            }
        };
        self.last_rejected = true;
        h / fac
    }

    /// The next step size after a step of size `h` that gave no error estimate (a
    /// non-physical or non-finite trial state, a singular matrix): a quarter of it.
    pub(super) fn reject_unusable(&mut self, h: f64) -> f64 {
        self.last_rejected = true;
        0.25 * h
    }

    /// Forget the last rejection (a restart).
    pub(super) fn restart(&mut self) {
        self.last_rejected = false;
    }
}

impl Solver {
    /// The starting step size of Hairer, Norsett & Wanner I, II.4 (`hinit` of `dopri5.f`).
    pub(super) fn initial_step<S: System + ?Sized>(&mut self, sys: &S) -> f64 {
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
        let t1 = self.t + h;
        if rhs(sys, &mut self.stats, t1, &self.y_stage, &mut self.f_new).is_err() {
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
}
