//! A dense LU factorisation with partial pivoting, for the Rosenbrock iteration matrix.
//!
//! The plant has ~25 states, where a dense `O(n^3 / 3)` factorisation (about 5e3 flops) costs
//! less than one right-hand-side evaluation; a sparse or BLAS-backed crate would buy nothing and
//! add a dependency.

/// An `n x n` row-major matrix factorised in place as `P A = L U` (Golub & Van Loan, Alg. 3.4.1).
#[derive(Clone, Debug)]
pub(crate) struct Lu {
    n: usize,
    /// Row-major; after [`Lu::factor`], `U` on and above the diagonal, the multipliers of `L`
    /// (unit diagonal) below it.
    pub(crate) a: Vec<f64>,
    /// Row `i` of the factorised matrix is row `piv[i]` of the original.
    piv: Vec<usize>,
}

/// The matrix is singular to working precision (a zero or non-finite pivot).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Singular;

impl Lu {
    pub(crate) fn new(n: usize) -> Lu {
        Lu { n, a: vec![0.0; n * n], piv: (0..n).collect() }
    }

    /// Factorise the matrix held in `self.a` in place.
    pub(crate) fn factor(&mut self) -> Result<(), Singular> {
        let n = self.n;
        let a = &mut self.a;
        for (i, p) in self.piv.iter_mut().enumerate() {
            *p = i;
        }
        for k in 0..n {
            // Pivot: the largest |a[i][k]| for i >= k.
            let mut p = k;
            let mut max = a[k * n + k].abs();
            for i in k + 1..n {
                let v = a[i * n + k].abs();
                if v > max {
                    max = v;
                    p = i;
                }
            }
            if !(max > 0.0 && max.is_finite()) {
                return Err(Singular);
            }
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
                self.piv.swap(k, p);
            }
            let inv = 1.0 / a[k * n + k];
            let (top, bottom) = a.split_at_mut((k + 1) * n);
            let row_k = &top[k * n..(k + 1) * n];
            for row in bottom.chunks_exact_mut(n) {
                let l = row[k] * inv;
                row[k] = l;
                if l != 0.0 {
                    for (x, &u) in row[k + 1..].iter_mut().zip(&row_k[k + 1..]) {
                        *x -= l * u;
                    }
                }
            }
        }
        Ok(())
    }

    /// Solve `A x = b` in place (`b` becomes `x`), using `work` (length `n`) as scratch.
    pub(crate) fn solve(&self, b: &mut [f64], work: &mut [f64]) {
        let n = self.n;
        let a = &self.a;
        for (w, &p) in work.iter_mut().zip(&self.piv) {
            *w = b[p];
        }
        // Forward substitution with unit lower triangle.
        for i in 0..n {
            let row = &a[i * n..i * n + i];
            let s: f64 = row.iter().zip(&work[..i]).map(|(l, x)| l * x).sum();
            work[i] -= s;
        }
        // Back substitution.
        for i in (0..n).rev() {
            let row = &a[i * n..(i + 1) * n];
            let s: f64 = row[i + 1..].iter().zip(&work[i + 1..]).map(|(u, x)| u * x).sum();
            work[i] = (work[i] - s) / row[i];
        }
        b.copy_from_slice(work);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_system_that_needs_pivoting() {
        // A = [[0, 2, 1], [1, 1, 0], [3, 0, 1]]: a zero in the first pivot position.
        let mut lu = Lu::new(3);
        lu.a.copy_from_slice(&[0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0]);
        lu.factor().expect("nonsingular");
        let x_true = [1.0, -2.0, 3.0];
        let mut b = [2.0 * -2.0 + 3.0, 1.0 - 2.0, 3.0 + 3.0];
        let mut w = [0.0; 3];
        lu.solve(&mut b, &mut w);
        for (x, e) in b.iter().zip(&x_true) {
            assert!((x - e).abs() < 1e-14, "{x} vs {e}");
        }
    }

    #[test]
    fn reports_a_singular_matrix() {
        let mut lu = Lu::new(2);
        lu.a.copy_from_slice(&[1.0, 2.0, 2.0, 4.0]);
        assert_eq!(lu.factor(), Err(Singular));
    }
}
