//! The Rosenbrock linear algebra: the iteration matrix `W = I/(h gamma) - J` factorised and
//! solved block by block, using the structure the system declares.
//!
//! Two structures are used. **Quadratures** ([`System::is_quadrature`]): with the dynamic
//! states `D` and the quadratures `Q`, `W` is `[[W_DD, 0], [-J_QD, I/(h gamma)]]`, so `W x = b`
//! is `W_DD x_D = b_D`, then `x_Q = h gamma (b_Q + J_QD x_D)`. **States whose rate is another
//! state** ([`System::rate_is_state`], `x' = c v`): their rows of `W_DD` read
//! `x_i / (h gamma) - c_i x_j = b_i`, so with the other dynamic states `K`
//! `x_i = h gamma (b_i + c_i x_j)`, and substituting it into the rows `K` leaves
//! `W' x_K = b_K + h gamma sum_i J_Ki b_i`, where `W'` is `W_KK` with `-h gamma c_i J_Ki`
//! added to column `j` of each pair: a smaller matrix to factorise and to solve (the
//! device's 10 x 10 instead of 14 x 14). Each Jacobian is checked for that structure (row
//! `i` has no other non-zero entry); one without it is solved with the whole `W_DD`.

use crate::linalg::{specialise, Lu, Singular};
use crate::System;

/// The split of the states into dynamic ones `D` and quadratures `Q`, the reduction of `D`
/// by the states whose rate is another state, and the factorisations.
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
    /// LU of the whole `W_DD`, when there is no reduction or the Jacobian lacks its
    /// structure.
    lu: Lu,
    /// The reduction by the states whose rate is another state, if the system has any.
    reduced: Option<Reduced>,
}

/// `W_DD` without the states whose rate is another state (see the module docs).
#[derive(Clone, Debug)]
struct Reduced {
    /// `(i, j)`: the rate of state `i` is `c_i y_j` (indices of the whole state).
    pairs: Vec<(usize, usize)>,
    /// Where each pair's `j` is in `kept`.
    j_in_kept: Vec<usize>,
    /// The other dynamic states, ascending (indices of the whole state).
    kept: Vec<usize>,
    /// `c_i = J_ij` of the current Jacobian, per pair.
    c: Vec<f64>,
    /// `J_Ki` of the current Jacobian, per pair, column after column (`kept.len()` each).
    jac_ki: Vec<f64>,
    /// The current Jacobian has the structure: the reduced matrix is the one factorised.
    applies: bool,
    /// LU of `W'`.
    lu: Lu,
    /// `b_K`, then `x_K`.
    x_k: Vec<f64>,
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
        let reduced = if rosenbrock {
            Reduced::new(sys, &dynamic)
        } else {
            None
        };
        Blocks {
            contiguous,
            jac_qd: vec![0.0; nq * nd],
            x_d: vec![0.0; general * nd],
            s_q: vec![0.0; general * nq],
            lu: Lu::new(nd),
            reduced,
            dynamic,
            quadrature,
        }
    }

    /// Take what the solves need from the column-major `n x n` Jacobian: `J_QD`, and for the
    /// reduction whether the Jacobian has its structure, `c_i` and `J_Ki`.
    pub(super) fn gather(&mut self, jac: &[f64], n: usize) {
        if let Some(r) = &mut self.reduced {
            r.gather(jac, n, &self.dynamic);
        }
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

    /// Form and factorise the iteration matrix for `hg = h gamma` from the column-major
    /// `n x n` Jacobian `jac` (after [`Blocks::gather`] of the same Jacobian).
    pub(super) fn factor(&mut self, jac: &[f64], n: usize, hg: f64) -> Result<(), Singular> {
        let c = 1.0 / hg;
        match &mut self.reduced {
            Some(r) if r.applies => {
                r.lu.set_shifted_negative_gathered(c, jac, n, &r.kept);
                let nk = r.kept.len();
                for (p, &col) in r.j_in_kept.iter().enumerate() {
                    r.lu.add_to_column(col, -hg * r.c[p], &r.jac_ki[p * nk..(p + 1) * nk]);
                }
                r.lu.factor()
            }
            _ => {
                if self.contiguous {
                    self.lu.set_shifted_negative_leading(c, jac, n);
                } else {
                    self.lu
                        .set_shifted_negative_gathered(c, jac, n, &self.dynamic);
                }
                self.lu.factor()
            }
        }
    }

    /// Solve `W x = b` in place with the factorisation of [`Blocks::factor`], `hg = h gamma`.
    pub(super) fn solve(&mut self, hg: f64, b: &mut [f64]) {
        let nd = self.dynamic.len();
        // `x_D`, into `b`'s dynamic states.
        match &mut self.reduced {
            Some(r) if r.applies => r.solve(hg, b),
            _ if self.contiguous => self.lu.solve(&mut b[..nd]),
            _ => {
                for (x, &i) in self.x_d.iter_mut().zip(&self.dynamic) {
                    *x = b[i];
                }
                self.lu.solve(&mut self.x_d);
                for (x, &i) in self.x_d.iter().zip(&self.dynamic) {
                    b[i] = *x;
                }
            }
        }
        if self.quadrature.is_empty() {
            return;
        }
        if self.contiguous {
            // `D = 0..nd`, hence `Q = nd..n`, in order.
            let (b_d, b_q) = b.split_at_mut(nd);
            quadrature_update(&self.jac_qd, hg, b_d, b_q);
        } else {
            for (x, &i) in self.x_d.iter_mut().zip(&self.dynamic) {
                *x = b[i];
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

impl Reduced {
    /// The pairs `sys` declares among `dynamic` ([`System::rate_is_state`]); a declaration
    /// that breaks the rules (`j` not dynamic, `j == i`, `j` itself declared) is not used.
    /// `None` without any.
    fn new<S: System + ?Sized>(sys: &S, dynamic: &[usize]) -> Option<Reduced> {
        let declared: Vec<(usize, usize)> = dynamic
            .iter()
            .filter_map(|&i| sys.rate_is_state(i).map(|j| (i, j)))
            .collect();
        let pairs: Vec<(usize, usize)> = declared
            .iter()
            .copied()
            .filter(|&(i, j)| {
                j != i && dynamic.contains(&j) && !declared.iter().any(|&(e, _)| e == j)
            })
            .collect();
        if pairs.is_empty() {
            return None;
        }
        let kept: Vec<usize> = dynamic
            .iter()
            .copied()
            .filter(|k| !pairs.iter().any(|&(i, _)| i == *k))
            .collect();
        let j_in_kept = pairs
            .iter()
            .map(|&(_, j)| kept.iter().position(|&k| k == j).expect("j is kept"))
            .collect();
        let (np, nk) = (pairs.len(), kept.len());
        Some(Reduced {
            j_in_kept,
            c: vec![0.0; np],
            jac_ki: vec![0.0; np * nk],
            applies: false,
            lu: Lu::new(nk),
            x_k: vec![0.0; nk],
            kept,
            pairs,
        })
    }

    /// Whether `jac` has the structure (each pair's row `i` zero but for column `j`, over
    /// the dynamic columns), and if so `c_i` and `J_Ki`.
    fn gather(&mut self, jac: &[f64], n: usize, dynamic: &[usize]) {
        self.applies = self
            .pairs
            .iter()
            .all(|&(i, j)| dynamic.iter().all(|&m| m == j || jac[m * n + i] == 0.0));
        if !self.applies {
            return;
        }
        let nk = self.kept.len();
        for (p, &(i, j)) in self.pairs.iter().enumerate() {
            self.c[p] = jac[j * n + i];
            let col = &jac[i * n..(i + 1) * n];
            for (x, &k) in self.jac_ki[p * nk..(p + 1) * nk].iter_mut().zip(&self.kept) {
                *x = col[k];
            }
        }
    }

    /// `x_D` into `b`'s dynamic states: `x_K` from the reduced system, then each `x_i`.
    fn solve(&mut self, hg: f64, b: &mut [f64]) {
        let nk = self.kept.len();
        // The gather and the updates with the size a constant (see [`specialise`]).
        specialise!(nk => {
            let (x_k, kept) = (&mut self.x_k[..nk], &self.kept[..nk]);
            for (x, &k) in x_k.iter_mut().zip(kept) {
                *x = b[k];
            }
            for (&(i, _), col) in self.pairs.iter().zip(self.jac_ki.chunks_exact(nk)) {
                let s = hg * b[i];
                for (x, &a) in x_k.iter_mut().zip(&col[..nk]) {
                    *x += s * a;
                }
            }
        });
        self.lu.solve(&mut self.x_k);
        for (x, &k) in self.x_k.iter().zip(&self.kept) {
            b[k] = *x;
        }
        for (&(i, j), &c) in self.pairs.iter().zip(&self.c) {
            b[i] = hg * (b[i] + c * b[j]);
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
