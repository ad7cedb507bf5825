//! Rodas5: one linearly implicit attempt (Di Marzo's RODAS5(4), the coefficients of
//! OrdinaryDiffEq.jl's `Rodas5Tableau`, in the transformed form of `rodas.f`).

use super::control::error_norm;
use super::stage::{add_combination, add_scaled_combination, rhs, split8, Rejection};
use super::Solver;
use crate::tableau::rodas5::*;
use crate::{OdeError, System};

impl Solver {
    /// One Rodas5 attempt of size `h`: the Jacobian if it is not current, the LU of the
    /// iteration matrix `I/(h gamma) - J`, then the stages. Leaves `y_new` and
    /// `k1..k8` in `self.k`; returns the error norm, or why the attempt is rejected.
    pub(super) fn attempt_rodas5<S: System + ?Sized>(
        &mut self,
        sys: &S,
        h: f64,
    ) -> Result<Result<f64, Rejection>, OdeError> {
        if let Err(r) = self.factor_iteration_matrix(sys, h, GAMMA)? {
            return Ok(Err(r));
        }
        Ok(self.rodas5_stages(sys, h))
    }

    /// The eight stages with the factorised iteration matrix, the solution and the error norm.
    ///
    /// Long, deliberately, as Rodas4's: one block per stage, in the order of the tableau, so
    /// that each line can be checked against it.
    fn rodas5_stages<S: System + ?Sized>(&mut self, sys: &S, h: f64) -> Result<f64, Rejection> {
        let n = self.n;
        let t = self.t;
        let hg = h * GAMMA;
        let [k1, k2, k3, k4, k5, k6, k7, k8] = split8(&mut self.k, n);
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
        let (hd1, hd2, hd3, hd4, hd5) = (h * D1, h * D2, h * D3, h * D4, h * D5);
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
        // Stage 5.
        add_combination(ys, y, &[(A51, k1), (A52, k2), (A53, k3), (A54, k4)]);
        rhs(sys, st, t + C5 * h, ys, dy).map_err(np)?;
        add_scaled_combination(k5, dy, hi, &[(C51, k1), (C52, k2), (C53, k3), (C54, k4)]);
        add_dfdt(k5, hd5);
        blk.solve(hg, k5);
        // Stage 6 (no df/dt: c6 = 1 and d6 = 0).
        let stage6: [(f64, &[f64]); 5] = [(A61, k1), (A62, k2), (A63, k3), (A64, k4), (A65, k5)];
        add_combination(ys, y, &stage6);
        rhs(sys, st, t + h, ys, dy).map_err(np)?;
        let stage6: [(f64, &[f64]); 5] = [(C61, k1), (C62, k2), (C63, k3), (C64, k4), (C65, k5)];
        add_scaled_combination(k6, dy, hi, &stage6);
        blk.solve(hg, k6);
        // Stage 7: a_7j = a_6j, a_76 = 1.
        for (s, k) in ys.iter_mut().zip(&*k6) {
            *s += k;
        }
        rhs(sys, st, t + h, ys, dy).map_err(np)?;
        let stage7: [(f64, &[f64]); 6] = [
            (C71, k1),
            (C72, k2),
            (C73, k3),
            (C74, k4),
            (C75, k5),
            (C76, k6),
        ];
        add_scaled_combination(k7, dy, hi, &stage7);
        blk.solve(hg, k7);
        // Stage 8: the embedded solution (a_8j = a_7j, a_87 = 1), then the solution.
        for (s, k) in ys.iter_mut().zip(&*k7) {
            *s += k;
        }
        rhs(sys, st, t + h, ys, dy).map_err(np)?;
        let stage8: [(f64, &[f64]); 7] = [
            (C81, k1),
            (C82, k2),
            (C83, k3),
            (C84, k4),
            (C85, k5),
            (C86, k6),
            (C87, k7),
        ];
        add_scaled_combination(k8, dy, hi, &stage8);
        blk.solve(hg, k8);
        let y_new = dy;
        for ((yn, s), k) in y_new.iter_mut().zip(&*ys).zip(&*k8) {
            *yn = s + k;
        }
        // `f(t_new, y_new)` only once the error test has passed
        // ([`Solver::evaluate_end_point`]): a rejected attempt does not need it.
        let k8 = &*k8;
        let err = error_norm(&self.atol, self.opts.rtol, &self.y, &self.y_new, |i| k8[i]);
        if !err.is_finite() || self.y_new.iter().any(|v| !v.is_finite()) {
            let first = self.y_new.iter().position(|v| !v.is_finite());
            return Err(Rejection::NonFinite(first.unwrap_or(0)));
        }
        Ok(err)
    }
}
