//! The Jacobian `df/dy` and `df/dt` of the Rosenbrock method: analytic when the system gives
//! it, else by forward differences.

use super::stage::rhs;
use super::{Solver, EPS};
use crate::{NonPhysical, OdeError, System};

impl Solver {
    /// Form `J = df/dy` and `df/dt` at `(t, y)` (analytic when the system gives it).
    pub(super) fn compute_jacobian<S: System + ?Sized>(&mut self, sys: &S) -> Result<(), OdeError> {
        let n = self.n;
        let t = self.t;
        self.stats.jacobian_evaluations += 1;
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
            None => self.finite_difference_jacobian(sys)?,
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

    /// Forward differences, column by column, backward if the forward point is non-physical.
    /// The increment is `sqrt(eps) max(|y_j|, scale_j)` (Dennis & Schnabel), with the state's
    /// tolerance scale as its typical magnitude. Only the dynamic columns: a quadrature's
    /// column is zero.
    fn finite_difference_jacobian<S: System + ?Sized>(&mut self, sys: &S) -> Result<(), OdeError> {
        let n = self.n;
        let t = self.t;
        self.y_stage.copy_from_slice(&self.y);
        for &j in &self.blocks.dynamic {
            let yj = self.y[j];
            let delta = EPS.sqrt() * yj.abs().max(self.scales[j]);
            self.y_stage[j] = yj + delta;
            let mut d = self.y_stage[j] - yj;
            if let Err(first) = rhs(sys, &mut self.stats, t, &self.y_stage, &mut self.f_new) {
                self.y_stage[j] = yj - delta;
                d = self.y_stage[j] - yj;
                if rhs(sys, &mut self.stats, t, &self.y_stage, &mut self.f_new).is_err() {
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
        }
        Ok(())
    }

    /// An error naming the first non-finite entry of `J`, if any.
    fn check_jacobian_finite<S: System + ?Sized>(&self, sys: &S) -> Result<(), OdeError> {
        let n = self.n;
        let bad = self.jac.iter().fold(false, |bad, v| bad | !v.is_finite());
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
            quantity: "Jacobian entry",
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
                quantity: "df/dt",
                index: i,
                name: sys.state_name(i).to_string(),
            });
        }
        Ok(())
    }
}
