//! The block-triangular Rosenbrock linear algebra of systems with quadrature states.

use crate::linalg::{specialise, Lu};
use crate::System;

/// The split of the states into dynamic ones `D` and quadratures `Q`
/// ([`System::is_quadrature`]) for the Rosenbrock linear algebra: `W = I/(h gamma) - J` is
/// `[[W_DD, 0], [-J_QD, I/(h gamma)]]`, so `W x = b` is `W_DD x_D = b_D` (the LU of `W_DD`),
/// then `x_Q = h gamma (b_Q + J_QD x_D)`.
#[derive(Clone, Debug)]
pub(super) struct Blocks {
    /// Indices of the dynamic states, ascending.
    pub(super) dynamic: Vec<usize>,
    /// Indices of the quadrature states, ascending.
    quadrature: Vec<usize>,
    /// `dynamic == 0..dynamic.len()`: `x_D` is solved in place, without gather and scatter.
    pub(super) contiguous: bool,
    /// `J_QD`, column-major (`quadrature.len()` rows, `dynamic.len()` columns), gathered after
    /// each Jacobian.
    jac_qd: Vec<f64>,
    /// The gathered `b_D`, then `x_D` (unless `contiguous`).
    x_d: Vec<f64>,
    /// `b_Q + J_QD x_D` (unless `contiguous`).
    s_q: Vec<f64>,
}

impl Blocks {
    /// The split of `sys`'s `n` states; the work buffers only for a Rosenbrock method.
    pub(super) fn new<S: System + ?Sized>(sys: &S, n: usize, rosenbrock: bool) -> Blocks {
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
    pub(super) fn gather(&mut self, jac: &[f64], n: usize) {
        let nq = self.quadrature.len();
        if nq == 0 {
            return;
        }
        for (&j, out) in self.dynamic.iter().zip(self.jac_qd.chunks_exact_mut(nq)) {
            let col = &jac[j * n..(j + 1) * n];
            if self.contiguous {
                // `Q = nd..n`: the rows are contiguous.
                out.copy_from_slice(&col[n - nq..]);
            } else {
                for (x, &q) in out.iter_mut().zip(&self.quadrature) {
                    *x = col[q];
                }
            }
        }
    }

    /// Solve `W x = b` in place, `lu` holding the factorised `W_DD`, `hg = h gamma`.
    pub(super) fn solve(&mut self, lu: &Lu, hg: f64, b: &mut [f64]) {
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

/// `b_q <- h gamma (b_q + J_QD x_d)`, `J_QD` column-major (column by column: axpy form),
/// with the number of quadratures a compile-time constant for the small counts (each column
/// update is then one unrolled vector operation; same arithmetic in every arm).
#[inline]
fn quadrature_update(jac_qd: &[f64], hg: f64, x_d: &[f64], b_q: &mut [f64]) {
    let nq = b_q.len();
    if nq == 0 {
        return;
    }
    specialise!(nq => quadrature_update_in(nq, jac_qd, hg, x_d, b_q))
}

#[inline(always)]
fn quadrature_update_in(nq: usize, jac_qd: &[f64], hg: f64, x_d: &[f64], b_q: &mut [f64]) {
    let b_q = &mut b_q[..nq];
    for (col, &x) in jac_qd.chunks_exact(nq).zip(x_d) {
        for (b, &a) in b_q.iter_mut().zip(&col[..nq]) {
            *b += a * x;
        }
    }
    for b in b_q {
        *b *= hg;
    }
}
