//! Rodas4: one linearly implicit attempt (Hairer & Wanner II, VI.4, the coefficients of
//! `rodas.f`).

use super::control::error_norm;
use super::stage::{add_combination, add_scaled_combination, rhs, split6, Rejection};
use super::Solver;
use crate::tableau::rodas4::*;
use crate::{OdeError, System};

impl Solver {
    /// One Rodas4 attempt of size `h`: the Jacobian if it is not current, the LU of the
    /// iteration matrix `I/(h gamma) - J`, then the stages. Leaves `y_new` and
    /// `k1..k6` in `self.k`; returns the error norm, or why the attempt is rejected.
    pub(super) fn attempt_rodas4<S: System + ?Sized>(
        &mut self,
        sys: &S,
        h: f64,
    ) -> Result<Result<f64, Rejection>, OdeError> {
        if let Err(r) = self.factor_iteration_matrix(sys, h, GAMMA)? {
            return Ok(Err(r));
        }
        Ok(self.rodas4_stages(sys, h))
    }

    /// The Jacobian if it is not current, then the LU of the iteration matrix
    /// `I/(h gamma) - J` (its dynamic block); shared by Rodas4 and Rodas5.
    pub(super) fn factor_iteration_matrix<S: System + ?Sized>(
        &mut self,
        sys: &S,
        h: f64,
        gamma: f64,
    ) -> Result<Result<(), Rejection>, OdeError> {
        let n = self.n;
        if !self.jac_current {
            self.compute_jacobian(sys, h)?;
            self.jac_current = true;
        }
        self.stats.lu_factorisations += 1;
        if self.blocks.factor(&self.jac, n, h * gamma).is_err() {
            return Ok(Err(Rejection::Singular));
        }
        Ok(Ok(()))
    }

    /// The six stages with the factorised iteration matrix, the solution and the error norm.
    ///
    /// About 80 lines, deliberately: one block per stage, in the order of `rodas.f`, so that
    /// each line can be checked against the tableau.
    fn rodas4_stages<S: System + ?Sized>(&mut self, sys: &S, h: f64) -> Result<f64, Rejection> {
        let n = self.n;
        let t = self.t;
        let hg = h * GAMMA;
        let [k1, k2, k3, k4, k5, k6] = split6(&mut self.k, n);
        let (y, f0, ys, dy, st, blk) = (
            &self.y[..],
            &self.f,
            &mut self.y_stage,
            &mut self.y_new,
            &mut self.stats,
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
        blk.solve(hg, k1);
        // Stage 2.
        add_combination(ys, y, &[(A21, k1)]);
        rhs(sys, st, t + C2 * h, ys, dy).map_err(np)?;
        add_scaled_combination(k2, dy, hi, &[(C21, k1)]);
        add_dfdt(k2, hd2);
        blk.solve(hg, k2);
        // Stage 3.
        add_combination(ys, y, &[(A31, k1), (A32, k2)]);
        rhs(sys, st, t + C3 * h, ys, dy).map_err(np)?;
        add_scaled_combination(k3, dy, hi, &[(C31, k1), (C32, k2)]);
        add_dfdt(k3, hd3);
        blk.solve(hg, k3);
        // Stage 4.
        add_combination(ys, y, &[(A41, k1), (A42, k2), (A43, k3)]);
        rhs(sys, st, t + C4 * h, ys, dy).map_err(np)?;
        add_scaled_combination(k4, dy, hi, &[(C41, k1), (C42, k2), (C43, k3)]);
        add_dfdt(k4, hd4);
        blk.solve(hg, k4);
        // Stage 5 (no df/dt: c5 = 1 and d5 = 0).
        add_combination(ys, y, &[(A51, k1), (A52, k2), (A53, k3), (A54, k4)]);
        rhs(sys, st, t + h, ys, dy).map_err(np)?;
        add_scaled_combination(k5, dy, hi, &[(C51, k1), (C52, k2), (C53, k3), (C54, k4)]);
        blk.solve(hg, k5);
        // Stage 6: the embedded solution, then the solution.
        for (s, k) in ys.iter_mut().zip(&*k5) {
            *s += k;
        }
        rhs(sys, st, t + h, ys, dy).map_err(np)?;
        let stage6: [(f64, &[f64]); 5] = [(C61, k1), (C62, k2), (C63, k3), (C64, k4), (C65, k5)];
        add_scaled_combination(k6, dy, hi, &stage6);
        blk.solve(hg, k6);
        let y_new = dy;
        for ((yn, s), k) in y_new.iter_mut().zip(&*ys).zip(&*k6) {
            *yn = s + k;
        }
        // `f(t_new, y_new)` only once the error test has passed
        // ([`Solver::evaluate_end_point`]): a rejected attempt does not need it.
        let k6 = &*k6;
        let err = error_norm(&self.atol, self.opts.rtol, &self.y, &self.y_new, |i| k6[i]);
        if !err.is_finite() || self.y_new.iter().any(|v| !v.is_finite()) {
            let first = self.y_new.iter().position(|v| !v.is_finite());
            return Err(Rejection::NonFinite(first.unwrap_or(0)));
        }
        Ok(err)
    }
}
