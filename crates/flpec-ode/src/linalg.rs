//! A dense LU factorisation with partial pivoting, for the Rosenbrock iteration matrix.
//!
//! The plant has ~25 states, where a dense `O(n^3 / 3)` factorisation (about 5e3 flops) costs
//! less than one right-hand-side evaluation; a sparse or BLAS-backed crate would buy nothing and
//! add a dependency.

/// Evaluate `$body` with `$n` bound to a compile-time constant when it is one of the small
/// sizes listed (each arm is a copy of the `#[inline(always)]` kernel with the loop bounds
/// known, so the compiler unrolls and vectorises it as it would a fixed-size matrix type),
/// else with the run-time value. The arithmetic, and so the result, is the same in every arm:
/// only the loop bounds become constants. (A fixed-size LU measured -12 % instructions on the
/// closed loop; this gets it without a type per size.)
macro_rules! specialise {
    ($n:ident => $body:expr) => {
        specialise!(@arms $n => $body; 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)
    };
    (@arms $n:ident => $body:expr; $($k:literal)*) => {
        match $n {
            $($k => {
                let $n: usize = $k;
                $body
            })*
            _ => $body,
        }
    };
}
pub(crate) use specialise;

/// An `n x n` matrix stored column-major (`a[j * n + i]` is row `i`, column `j`), factorised
/// in place as `P A = L U` by right-looking Gaussian elimination with partial pivoting (Golub &
/// Van Loan, Alg. 3.4.1). Column-major storage makes the pivot search, the elimination and both
/// triangular solves run over contiguous columns (axpy form, no chains of dependent additions).
#[derive(Clone, Debug)]
pub(crate) struct Lu {
    n: usize,
    /// Column-major; after [`Lu::factor`], `U` on and above the diagonal, the multipliers of
    /// `L` (unit diagonal) below it.
    pub(crate) a: Vec<f64>,
    /// Row `k` was exchanged with row `piv[k]` at elimination step `k`.
    piv: Vec<usize>,
    /// The exchanges composed: row `i` of `P b` is `b[perm[i]]` (so the permutation is a
    /// gather of independent loads, not a chain of swaps in memory).
    perm: Vec<usize>,
    /// `1 / U_kk`, so that the back substitution multiplies instead of dividing.
    inv_diag: Vec<f64>,
    /// The multipliers of `L` as full columns, zero on and above the diagonal, and `U`
    /// without its diagonal as full columns, zero on and below it (both column-major,
    /// written by [`Lu::factor`]): the substitutions then update whole columns of fixed
    /// length, which the compiler vectorises, instead of the shrinking tails of `a`. The
    /// padding subtracts `x * 0` from entries the tail form would not touch, which leaves
    /// them unchanged, so the solution is the tail form's, operation for operation.
    lower: Vec<f64>,
    upper: Vec<f64>,
}

/// The matrix is singular to working precision (a zero or non-finite pivot).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Singular;

impl Lu {
    pub(crate) fn new(n: usize) -> Lu {
        Lu {
            n,
            a: vec![0.0; n * n],
            piv: (0..n).collect(),
            perm: (0..n).collect(),
            inv_diag: vec![0.0; n],
            lower: vec![0.0; n * n],
            upper: vec![0.0; n * n],
        }
    }

    /// Set `self.a` to `c I - J` for a row-major `J` (the Rosenbrock iteration matrix).
    #[cfg(test)]
    pub(crate) fn set_shifted_negative(&mut self, c: f64, jac_row_major: &[f64]) {
        let n = self.n;
        let col_major: Vec<f64> = (0..n * n)
            .map(|k| jac_row_major[(k % n) * n + k / n])
            .collect();
        let idx: Vec<usize> = (0..n).collect();
        self.set_shifted_negative_gathered(c, &col_major, n, &idx);
    }

    /// Set `self.a` to `c I - J[idx, idx]`: the rows and columns `idx` (of length `self.n`)
    /// of a column-major `n_full x n_full` matrix `J` (`jac[j * n_full + i] = J_ij`).
    pub(crate) fn set_shifted_negative_gathered(
        &mut self,
        c: f64,
        jac_col_major: &[f64],
        n_full: usize,
        idx: &[usize],
    ) {
        let n = self.n;
        debug_assert_eq!(idx.len(), n);
        for (j, (&gj, a_col)) in idx
            .iter()
            .zip(self.a.chunks_exact_mut(n.max(1)))
            .enumerate()
        {
            let col = &jac_col_major[gj * n_full..(gj + 1) * n_full];
            for (a, &gi) in a_col.iter_mut().zip(idx) {
                *a = -col[gi];
            }
            a_col[j] += c;
        }
    }

    /// Set `self.a` to `c I - J[..n, ..n]`, the leading `n x n` block (`n = self.n`) of a
    /// column-major `n_full x n_full` matrix `J`: [`Lu::set_shifted_negative_gathered`] with
    /// `idx = 0..n`, as contiguous copies.
    pub(crate) fn set_shifted_negative_leading(
        &mut self,
        c: f64,
        jac_col_major: &[f64],
        n_full: usize,
    ) {
        let n = self.n;
        if n == 0 {
            return;
        }
        let a = &mut self.a[..];
        specialise!(n => {
            for (j, (col, a_col)) in jac_col_major
                .chunks_exact(n_full)
                .zip(a.chunks_exact_mut(n))
                .enumerate()
            {
                for (x, &v) in a_col.iter_mut().zip(&col[..n]) {
                    *x = -v;
                }
                a_col[j] += c;
            }
        })
    }

    /// Add `scale * v` to column `j` of the matrix held in `self.a` (before [`Lu::factor`]).
    pub(crate) fn add_to_column(&mut self, j: usize, scale: f64, v: &[f64]) {
        let n = self.n;
        for (a, &x) in self.a[j * n..(j + 1) * n].iter_mut().zip(v) {
            *a += scale * x;
        }
    }

    /// Factorise the matrix held in `self.a` in place.
    pub(crate) fn factor(&mut self) -> Result<(), Singular> {
        let (a, p, d) = (&mut self.a[..], &mut self.piv[..], &mut self.inv_diag[..]);
        let (l, u) = (&mut self.lower[..], &mut self.upper[..]);
        // One function per size, for the reason given in [`Lu::solve`].
        macro_rules! sizes {
            ($($k:literal)*) => {
                match self.n {
                    $($k => factor_sized::<$k>(a, p, d, l, u),)*
                    n => factor_and_split(n, a, p, d, l, u),
                }
            };
        }
        sizes!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)?;
        for (i, p) in self.perm.iter_mut().enumerate() {
            *p = i;
        }
        for (k, &p) in self.piv.iter().enumerate() {
            self.perm.swap(k, p);
        }
        Ok(())
    }

    /// Solve `A x = b` in place (`b` becomes `x`).
    pub(crate) fn solve(&self, b: &mut [f64]) {
        let (l, u, p, d) = (
            &self.lower[..],
            &self.upper[..],
            &self.piv[..],
            &self.inv_diag[..],
        );
        // Each size its own function: the factors then arrive as arguments, which the
        // compiler knows cannot overlap `b` (read through `self`, they might as far as it can
        // tell), and it vectorises the column updates instead of unrolling them one by one.
        macro_rules! sizes {
            ($($k:literal)*) => {
                match self.n {
                    $($k => solve_sized::<$k>(l, u, &self.perm, d, b),)*
                    n => solve_in(n, l, u, p, d, b),
                }
            };
        }
        sizes!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)
    }
}

/// Right-looking elimination with partial pivoting of the column-major `n x n` matrix `a`;
/// `padded` (`n` entries) is work space.
#[inline(always)]
fn factor_in(
    n: usize,
    a: &mut [f64],
    piv: &mut [usize],
    inv_diag: &mut [f64],
    padded: &mut [f64],
) -> Result<(), Singular> {
    let a = &mut a[..n * n];
    let (piv, inv_diag, padded) = (&mut piv[..n], &mut inv_diag[..n], &mut padded[..n]);
    for k in 0..n {
        // Pivot: the largest |a[i][k]| for i >= k.
        let col = &a[k * n..(k + 1) * n];
        let mut p = k;
        let mut max = col[k].abs();
        for (i, v) in col.iter().enumerate().skip(k + 1) {
            if v.abs() > max {
                max = v.abs();
                p = i;
            }
        }
        if !(max > 0.0 && max.is_finite()) {
            return Err(Singular);
        }
        piv[k] = p;
        if p != k {
            for j in 0..n {
                a.swap(j * n + k, j * n + p);
            }
        }
        // Multipliers below the pivot.
        let inv = 1.0 / a[k * n + k];
        inv_diag[k] = inv;
        for v in &mut a[k * n + k + 1..(k + 1) * n] {
            *v *= inv;
        }
        // Update the trailing columns: a[k+1.., j] -= a[k, j] * l[k+1..], as whole columns
        // against the multipliers padded with zeros on and above row `k` (those rows are
        // left as they are, `x - u * 0 = x`): a fixed-length update that the compiler
        // vectorises, the same operations on the rows that change.
        let (left, right) = a.split_at_mut((k + 1) * n);
        let col_k = &left[k * n..(k + 1) * n];
        // Entry by entry: at these sizes a `fill` and a `copy_from_slice` of a varying
        // length are calls to `memset` and `memcpy`, which cost more than the update.
        for i in 0..n {
            padded[i] = if i > k { col_k[i] } else { 0.0 };
        }
        for colj in right.chunks_exact_mut(n) {
            let u = colj[k];
            if u != 0.0 {
                for (x, &m) in colj.iter_mut().zip(&*padded) {
                    *x -= u * m;
                }
            }
        }
    }
    Ok(())
}

/// The padded factors of [`Lu::lower`] and [`Lu::upper`] from the factorised `a`.
#[inline(always)]
fn split_factors(n: usize, a: &[f64], lower: &mut [f64], upper: &mut [f64]) {
    let (a, lower, upper) = (&a[..n * n], &mut lower[..n * n], &mut upper[..n * n]);
    for (k, ((col, l), u)) in a
        .chunks_exact(n)
        .zip(lower.chunks_exact_mut(n))
        .zip(upper.chunks_exact_mut(n))
        .enumerate()
    {
        // Entry by entry, for the reason given in [`factor_in`].
        for i in 0..n {
            l[i] = if i > k { col[i] } else { 0.0 };
            u[i] = if i < k { col[i] } else { 0.0 };
        }
    }
}

/// [`factor_in`], then [`split_factors`].
#[inline(always)]
fn factor_and_split(
    n: usize,
    a: &mut [f64],
    piv: &mut [usize],
    inv_diag: &mut [f64],
    lower: &mut [f64],
    upper: &mut [f64],
) -> Result<(), Singular> {
    // `upper` is written last: until then it serves as the work space.
    factor_in(n, a, piv, inv_diag, upper)?;
    split_factors(n, a, lower, upper);
    Ok(())
}

/// [`factor_and_split`] for `n = N`, kept out of line so that its slices are arguments.
#[inline(never)]
fn factor_sized<const N: usize>(
    a: &mut [f64],
    piv: &mut [usize],
    inv_diag: &mut [f64],
    lower: &mut [f64],
    upper: &mut [f64],
) -> Result<(), Singular> {
    // The work space on the stack, of a size known here (not `upper`, which the compiler
    // cannot tell apart from `a`).
    let mut padded = [0.0; N];
    factor_in(N, a, piv, inv_diag, &mut padded)?;
    split_factors(N, a, lower, upper);
    Ok(())
}

/// [`solve_in`] for `n = N`, kept out of line so that its slices are arguments.
#[inline(never)]
fn solve_sized<const N: usize>(
    lower: &[f64],
    upper: &[f64],
    perm: &[usize],
    inv_diag: &[f64],
    b: &mut [f64],
) {
    let (lower, upper) = (&lower[..N * N], &upper[..N * N]);
    let (perm, inv_diag, b) = (&perm[..N], &inv_diag[..N], &mut b[..N]);
    // The operations of [`solve_in`], in its order, on a copy of `b` that stays in registers:
    // each column's step is written out (`k` a literal, a step past `N` compiled away), so
    // no entry is read back from memory it was just stored to. The substitutions are chains
    // (each step needs the one before), and with `b` in memory every link waited on a store
    // being forwarded to a load. The row exchanges are one gather (`perm`), in registers too.
    let mut v = [0.0; MAX_UNROLLED];
    for i in 0..N {
        v[i] = b[perm[i]];
    }
    macro_rules! forward {
        ($($k:literal)*) => {$(
            if $k < N {
                let x = v[$k];
                subtract_column(&mut v[..N], x, &lower[$k * N..($k + 1) * N]);
            }
        )*};
    }
    macro_rules! back {
        ($($k:literal)*) => {$(
            if $k < N {
                let x = v[$k] * inv_diag[$k];
                v[$k] = x;
                subtract_column(&mut v[..N], x, &upper[$k * N..($k + 1) * N]);
            }
        )*};
    }
    forward!(0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15);
    back!(15 14 13 12 11 10 9 8 7 6 5 4 3 2 1 0);
    b.copy_from_slice(&v[..N]);
}

/// The largest size [`solve_sized`] is written out for (the sizes [`Lu::solve`] dispatches).
const MAX_UNROLLED: usize = 16;

/// Forward and back substitution with the padded factors of [`split_factors`]; `b` becomes
/// `x`.
#[inline(always)]
fn solve_in(
    n: usize,
    lower: &[f64],
    upper: &[f64],
    piv: &[usize],
    inv_diag: &[f64],
    b: &mut [f64],
) {
    let (lower, upper) = (&lower[..n * n], &upper[..n * n]);
    let (piv, inv_diag, b) = (&piv[..n], &inv_diag[..n], &mut b[..n]);
    for (k, &p) in piv.iter().enumerate() {
        b.swap(k, p);
    }
    // Forward substitution with the unit lower triangle, column by column.
    for (k, col) in lower.chunks_exact(n).enumerate() {
        let x = b[k];
        subtract_column(b, x, col);
    }
    // Back substitution with the upper triangle, column by column.
    for (k, col) in upper.chunks_exact(n).enumerate().rev() {
        let x = b[k] * inv_diag[k];
        b[k] = x;
        subtract_column(b, x, col);
    }
}

/// One column step of a substitution: `v -= x col`, entry by entry.
#[inline(always)]
fn subtract_column(v: &mut [f64], x: f64, col: &[f64]) {
    for (vi, &c) in v.iter_mut().zip(col) {
        *vi -= x * c;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_system_that_needs_pivoting() {
        // A = [[0, 2, 1], [1, 1, 0], [3, 0, 1]]: a zero in the first pivot position. Given as
        // c I - J with c = 0 and J = -A (row-major).
        let mut lu = Lu::new(3);
        let minus_a = [0.0, -2.0, -1.0, -1.0, -1.0, 0.0, -3.0, 0.0, -1.0];
        lu.set_shifted_negative(0.0, &minus_a);
        lu.factor().expect("nonsingular");
        let x_true = [1.0, -2.0, 3.0];
        let mut b = [2.0 * -2.0 + 3.0, 1.0 - 2.0, 3.0 + 3.0];
        lu.solve(&mut b);
        for (x, e) in b.iter().zip(&x_true) {
            assert!((x - e).abs() < 1e-14, "{x} vs {e}");
        }
    }

    #[test]
    fn reports_a_singular_matrix() {
        let mut lu = Lu::new(2);
        lu.set_shifted_negative(0.0, &[-1.0, -2.0, -2.0, -4.0]);
        assert_eq!(lu.factor(), Err(Singular));
    }
}

#[cfg(test)]
mod random_tests {
    use super::*;

    /// Deterministic numbers uniform in `[-0.5, 0.5)` (Knuth's MMIX linear congruential
    /// generator), from `seed`.
    fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        }
    }

    #[test]
    fn solves_a_25_by_25_system_to_round_off() {
        // A deterministic, diagonally weak matrix (pivoting needed) and a known solution.
        let n = 25;
        let mut rand = uniform(12345);
        let a: Vec<f64> = (0..n * n).map(|_| rand()).collect(); // row-major
        let x_true: Vec<f64> = (0..n).map(|i| i as f64 - 12.0).collect();
        let mut b: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| a[i * n + j] * x_true[j]).sum())
            .collect();
        let minus_a: Vec<f64> = a.iter().map(|v| -v).collect();
        let mut lu = Lu::new(n);
        lu.set_shifted_negative(0.0, &minus_a);
        lu.factor().expect("nonsingular");
        lu.solve(&mut b);
        for (x, e) in b.iter().zip(&x_true) {
            assert!((x - e).abs() < 1e-10, "{x} vs {e}");
        }
    }

    #[test]
    fn every_written_out_size_solves_bitwise_as_the_loop_form() {
        // `solve_sized` (each column step written out, `b` in registers) against the loop
        // form `solve_in` on the same factors, for every size it is written for, with a zero
        // first pivot so that every size from 2 exchanges rows (the gather is exercised).
        let mut rand = uniform(987);
        for n in 1..=MAX_UNROLLED {
            let mut minus_a: Vec<f64> = (0..n * n).map(|_| rand()).collect();
            if n > 1 {
                minus_a[0] = 0.0;
            }
            let mut lu = Lu::new(n);
            lu.set_shifted_negative(0.0, &minus_a);
            lu.factor().expect("nonsingular");
            assert!(n == 1 || lu.piv[0] != 0, "n = {n}: no row exchange");
            let b: Vec<f64> = (0..n).map(|_| rand() * 1e3).collect();
            let mut fast = b.clone();
            lu.solve(&mut fast);
            let mut slow = b.clone();
            solve_in(n, &lu.lower, &lu.upper, &lu.piv, &lu.inv_diag, &mut slow);
            for (i, (f, s)) in fast.iter().zip(&slow).enumerate() {
                assert_eq!(f.to_bits(), s.to_bits(), "n = {n}, entry {i}: {f} vs {s}");
            }
        }
    }
}
