//! Dormand-Prince 5(4): one explicit attempt (Hairer, Norsett & Wanner I, II.5, Table 5.2).

use super::control::error_norm;
use super::stage::{add_scaled_combination, first_non_finite, rhs, split6, Rejection};
use super::Solver;
use crate::tableau::dp5::*;
use crate::System;

impl Solver {
    /// One Dormand-Prince attempt of size `h` from `(t, y)` with `f(t, y)` in `self.f` (FSAL).
    /// Leaves `y_new`, `f_new = f(t_new, y_new)` and the stages `k2..k6` in `self.k[0..5n]`;
    /// returns the error norm.
    pub(super) fn attempt_dopri5<S: System + ?Sized>(
        &mut self,
        sys: &S,
        h: f64,
        t_new: f64,
    ) -> Result<f64, Rejection> {
        let n = self.n;
        let t = self.t;
        let [k2, k3, k4, k5, k6, _] = split6(&mut self.k, n);
        let (y, k1, ys, st) = (&self.y[..], &self.f[..], &mut self.y_stage, &mut self.stats);
        let np = Rejection::NonPhysical;
        add_scaled_combination(ys, y, h, &[(A21, k1)]);
        rhs(sys, st, t + C2 * h, ys, k2).map_err(np)?;
        add_scaled_combination(ys, y, h, &[(A31, k1), (A32, k2)]);
        rhs(sys, st, t + C3 * h, ys, k3).map_err(np)?;
        add_scaled_combination(ys, y, h, &[(A41, k1), (A42, k2), (A43, k3)]);
        rhs(sys, st, t + C4 * h, ys, k4).map_err(np)?;
        add_scaled_combination(ys, y, h, &[(A51, k1), (A52, k2), (A53, k3), (A54, k4)]);
        rhs(sys, st, t + C5 * h, ys, k5).map_err(np)?;
        let stage6: [(f64, &[f64]); 5] = [(A61, k1), (A62, k2), (A63, k3), (A64, k4), (A65, k5)];
        add_scaled_combination(ys, y, h, &stage6);
        rhs(sys, st, t + h, ys, k6).map_err(np)?;
        let y_new = &mut self.y_new;
        let stage7: [(f64, &[f64]); 5] = [(A71, k1), (A73, k3), (A74, k4), (A75, k5), (A76, k6)];
        add_scaled_combination(y_new, y, h, &stage7);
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
}
