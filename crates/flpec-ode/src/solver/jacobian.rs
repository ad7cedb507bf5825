//! The Jacobian `df/dy` and `df/dt` of the Rosenbrock method: analytic when the system gives
//! it, else by forward differences.

use super::stage::rhs;
use super::{Solver, EPS};
use crate::{NonFiniteQuantity, NonPhysical, OdeError, System};

/// The largest effect of a finite-difference column's rounding error on a step that is
/// accepted without widening the increment, in units of the error test's weights (see
/// [`System::jacobian`]).
const ROUND_OFF_EFFECT_BOUND: f64 = 1.0;

impl Solver {
    /// Form `J = df/dy` and `df/dt` at `(t, y)` (analytic when the system gives it) for a
    /// step of size `h` (which sets the finite differences' round-off check).
    pub(super) fn compute_jacobian<S: System + ?Sized>(
        &mut self,
        sys: &S,
        h: f64,
    ) -> Result<(), OdeError> {
        let n = self.n;
        let t = self.t;
        self.stats.jacobian_evaluations += 1;
        let column_major = sys.jacobian_column_major(t, &self.y, &mut self.jac);
        let given = match column_major {
            Some(result) => Some(result.map(|()| true)),
            None => sys
                .jacobian(t, &self.y, &mut self.jac_row_major)
                .map(|r| r.map(|()| false)),
        };
        match given {
            Some(Ok(true)) => {}
            Some(Ok(false)) => {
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
            None => self.finite_difference_jacobian(sys, h)?,
        }
        self.check_jacobian_finite(sys)?;
        self.blocks.gather(&self.jac, n);
        self.dfdt_zero = sys.is_autonomous();
        if !self.dfdt_zero {
            self.time_derivative(sys)?;
        }
        Ok(())
    }

    /// The error of a finite difference whose forward and backward points are both
    /// non-physical.
    fn fd_error(&self, cause: NonPhysical) -> OdeError {
        OdeError::NonPhysical {
            t: self.t,
            h: self.h_next,
            during: "finite-difference Jacobian",
            cause,
        }
    }

    /// Forward differences, column by column, backward if the forward point is non-physical;
    /// only the dynamic columns (a quadrature's column is zero). The increment and the
    /// round-off check are derived in [`System::jacobian`]: `delta_j = sqrt(eps) max(|y_j|,
    /// min(h |f_j|, s_j), atol_j)`, widened (one more evaluation) when the column's rounding
    /// would matter to a step of size `h`.
    fn finite_difference_jacobian<S: System + ?Sized>(
        &mut self,
        sys: &S,
        h: f64,
    ) -> Result<(), OdeError> {
        self.y_stage.copy_from_slice(&self.y);
        for k in 0..self.blocks.dynamic.len() {
            let j = self.blocks.dynamic[k];
            let yj = self.y[j];
            let moves = (h.abs() * self.f[j].abs()).min(self.scales[j]);
            let own = yj.abs().max(moves).max(self.atol[j]);
            // The widest increment: Dennis & Schnabel's rule with the state's typical
            // magnitude (its tolerance scale) as the floor.
            let widest = EPS.sqrt() * own.max(self.scales[j]);
            let delta = if own > 0.0 { EPS.sqrt() * own } else { widest };
            let d = self.difference_column(sys, j, delta)?;
            let effect = self.round_off_effect(j, d, h);
            if effect > ROUND_OFF_EFFECT_BOUND {
                let wider = (delta * effect / ROUND_OFF_EFFECT_BOUND).min(widest);
                let effect = if wider > delta {
                    self.stats.jacobian_columns_widened += 1;
                    let d = self.difference_column(sys, j, wider)?;
                    self.round_off_effect(j, d, h)
                } else {
                    effect
                };
                // (Infinite: unchanged even at the widest increment, so nothing depends on
                // `y_j` here.)
                if effect > ROUND_OFF_EFFECT_BOUND && effect.is_finite() {
                    self.stats.jacobian_columns_round_off += 1;
                }
            }
        }
        Ok(())
    }

    /// Column `j` of `J` by a forward difference with increment `delta` (backward if the
    /// forward point is non-physical), `f` at the perturbed point left in `f_new`. Returns
    /// the increment actually applied, `(y_j + delta) - y_j` (exact in floating point).
    fn difference_column<S: System + ?Sized>(
        &mut self,
        sys: &S,
        j: usize,
        delta: f64,
    ) -> Result<f64, OdeError> {
        let n = self.n;
        let t = self.t;
        let yj = self.y[j];
        self.y_stage[j] = yj + delta;
        let mut d = self.y_stage[j] - yj;
        if let Err(first) = rhs(sys, &mut self.stats, t, &self.y_stage, &mut self.f_new) {
            self.y_stage[j] = yj - delta;
            d = self.y_stage[j] - yj;
            if rhs(sys, &mut self.stats, t, &self.y_stage, &mut self.f_new).is_err() {
                self.y_stage[j] = yj;
                return Err(self.fd_error(first));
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
        Ok(d)
    }

    /// How much the rounding error of column `j` (differenced with increment `d`, `f` at the
    /// perturbed point in `f_new`) can move a step of size `h` that changes `y_j` by one
    /// tolerance, in units of the error test's weights `w = atol + rtol |y|`:
    /// `max_i h (eps (|f_i| + |f~_i|) / |d|) w_j / w_i` over the rows `i` that changed. A row
    /// that did not change carries no rounding error (its entry is zero); a column in which no
    /// row changed is infinitely suspect when the increment was set by `atol_j`.
    fn round_off_effect(&self, j: usize, d: f64, h: f64) -> f64 {
        let rtol = self.opts.rtol;
        let weight = |i: usize| (self.atol[i] + rtol * self.y[i].abs()).max(f64::MIN_POSITIVE);
        let mut worst = 0.0_f64;
        let mut changed = false;
        for i in 0..self.n {
            let (f, f_new) = (self.f[i], self.f_new[i]);
            if f_new != f {
                changed = true;
                worst = worst.max(EPS * (f.abs() + f_new.abs()) / weight(i));
            }
        }
        if !changed {
            // Suspect only if the increment was set by `atol_j` (else the influence missed is
            // below `sqrt(eps)` of the step's change; see `System::jacobian`).
            let moves = (h.abs() * self.f[j].abs()).min(self.scales[j]);
            let by_atol = self.y[j].abs().max(moves) < self.atol[j];
            return if by_atol { f64::INFINITY } else { 0.0 };
        }
        h.abs() * worst * weight(j) / d.abs()
    }

    /// An error naming the first non-finite entry of `J`, if any.
    fn check_jacobian_finite<S: System + ?Sized>(&self, sys: &S) -> Result<(), OdeError> {
        let n = self.n;
        // The quadrature columns are never written (zero): with contiguous dynamic states
        // only the leading `nd` columns can hold a non-finite entry.
        let written = if self.blocks.contiguous {
            &self.jac[..self.blocks.dynamic.len() * n]
        } else {
            &self.jac[..]
        };
        let bad = written.iter().fold(false, |bad, v| bad | !v.is_finite());
        if !bad {
            return Ok(());
        }
        let (i, j) = (0..n * n)
            .map(|idx| (idx / n, idx % n))
            .find(|&(i, j)| !self.jac[j * n + i].is_finite())
            .unwrap_or((0, 0));
        Err(OdeError::NonFinite {
            t: self.t,
            h: self.h_next,
            quantity: NonFiniteQuantity::JacobianEntry,
            index: i * n + j,
            name: format!("d({})/d({})", sys.state_name(i), sys.state_name(j)),
        })
    }

    /// `df/dt` by a forward difference in `t` (backward if the forward point is non-physical),
    /// increment `sqrt(eps max(|t|, 1e-5))`.
    fn time_derivative<S: System + ?Sized>(&mut self, sys: &S) -> Result<(), OdeError> {
        let t = self.t;
        let delta = (EPS * t.abs().max(1e-5)).sqrt();
        let mut d = (t + delta) - t;
        if let Err(first) = rhs(sys, &mut self.stats, t + d, &self.y, &mut self.f_new) {
            d = (t - delta) - t;
            if rhs(sys, &mut self.stats, t + d, &self.y, &mut self.f_new).is_err() {
                return Err(self.fd_error(first));
            }
        }
        for i in 0..self.n {
            self.dfdt[i] = (self.f_new[i] - self.f[i]) / d;
        }
        if let Some(i) = self.dfdt.iter().position(|v| !v.is_finite()) {
            return Err(OdeError::NonFinite {
                t,
                h: self.h_next,
                quantity: NonFiniteQuantity::TimeDerivative,
                index: i,
                name: sys.state_name(i).to_string(),
            });
        }
        Ok(())
    }
}
