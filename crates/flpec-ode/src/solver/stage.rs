//! What the methods share: the counted right-hand side, the stage buffers, linear
//! combinations summed in the order a tableau is written, and the causes of a rejection.

use super::Stats;
use crate::{NonPhysical, RejectionCause, System};

/// A rejection, without the allocation of a state name (made only when it becomes an error).
#[derive(Clone, Debug)]
pub(super) enum Rejection {
    ErrorTest(f64),
    NonPhysical(NonPhysical),
    NonFinite(usize),
    Singular,
}

impl Rejection {
    pub(super) fn to_cause<S: System + ?Sized>(&self, sys: &S) -> RejectionCause {
        match self {
            Rejection::ErrorTest(e) => RejectionCause::ErrorTest { error_norm: *e },
            Rejection::NonPhysical(np) => RejectionCause::NonPhysical(np.clone()),
            Rejection::NonFinite(i) => RejectionCause::NonFinite {
                index: *i,
                name: sys.state_name(*i).to_string(),
            },
            Rejection::Singular => RejectionCause::SingularMatrix,
        }
    }
}

/// Evaluate the right-hand side, counting the call.
#[inline]
pub(super) fn rhs<S: System + ?Sized>(
    sys: &S,
    stats: &mut Stats,
    t: f64,
    y: &[f64],
    out: &mut [f64],
) -> Result<(), NonPhysical> {
    stats.rhs_evaluations += 1;
    sys.derivatives(t, y, out)
}

/// Split a buffer of `count * n` values into `count` disjoint slices of length `n`.
pub(super) fn split6(k: &mut [f64], n: usize) -> [&mut [f64]; 6] {
    let (a, r) = k.split_at_mut(n);
    let (b, r) = r.split_at_mut(n);
    let (c, r) = r.split_at_mut(n);
    let (d, r) = r.split_at_mut(n);
    let (e, r) = r.split_at_mut(n);
    let f = &mut r[..n];
    [a, b, c, d, e, f]
}

/// Split a buffer of `count * n` values, `count >= 8`, into its first eight slices of length
/// `n` (Rodas5's stages).
pub(super) fn split8(k: &mut [f64], n: usize) -> [&mut [f64]; 8] {
    let (a, r) = k.split_at_mut(n);
    let (b, r) = r.split_at_mut(n);
    let (c, r) = r.split_at_mut(n);
    let (d, r) = r.split_at_mut(n);
    let (e, r) = r.split_at_mut(n);
    let (f, r) = r.split_at_mut(n);
    let (g, r) = r.split_at_mut(n);
    let h = &mut r[..n];
    [a, b, c, d, e, f, g, h]
}

/// `out = base + c_1 k_1 + c_2 k_2 + ...`, summed left to right,
/// `((base + c_1 k_1) + c_2 k_2) + ...`: exactly the order of `y + a_41 k_1 + a_42 k_2 + ...`
/// written as one expression, so the result is bitwise that of the written-out formula.
#[inline]
pub(super) fn add_combination(out: &mut [f64], base: &[f64], terms: &[(f64, &[f64])]) {
    // The first term with the copy of `base` (a separate copy is a `memcpy` call).
    let Some((&(c, k), rest)) = terms.split_first() else {
        out.copy_from_slice(base);
        return;
    };
    for ((o, &b), &x) in out.iter_mut().zip(base).zip(k) {
        *o = b + c * x;
    }
    for &(c, k) in rest {
        for (o, &x) in out.iter_mut().zip(k) {
            *o += c * x;
        }
    }
}

/// `out = base + scale (c_1 k_1 + c_2 k_2 + ...)`, the inner sum left to right starting from
/// `c_1 k_1`: bitwise the written-out `base + scale * (c_1 * k_1 + c_2 * k_2 + ...)`. `terms`
/// must not be empty (then `out = base + scale * 0`).
#[inline]
pub(super) fn add_scaled_combination(
    out: &mut [f64],
    base: &[f64],
    scale: f64,
    terms: &[(f64, &[f64])],
) {
    match terms.split_first() {
        Some((&(c, k), rest)) => {
            for (o, &x) in out.iter_mut().zip(k) {
                *o = c * x;
            }
            for &(c, k) in rest {
                for (o, &x) in out.iter_mut().zip(k) {
                    *o += c * x;
                }
            }
        }
        None => out.fill(0.0),
    }
    for (o, &b) in out.iter_mut().zip(base) {
        *o = b + scale * *o;
    }
}

/// The index of the first state whose new value or derivative is not finite (0 if none).
pub(super) fn first_non_finite(a: &[f64], b: &[f64]) -> usize {
    a.iter()
        .zip(b)
        .position(|(x, y)| !x.is_finite() || !y.is_finite())
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combinations_are_bitwise_the_written_out_formulas() {
        let (y, k1, k2, k3) = (
            [1.0, -0.0, 3.7e-9, -2.5],
            [0.1, 0.0, 1e20, 1.0 / 3.0],
            [-7.0, -0.0, -1e20, 2.0 / 3.0],
            [0.3, 1e-300, 1.0, -1e-17],
        );
        let (a1, a2, a3, h) = (44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.013);
        let mut out = [0.0; 4];
        add_combination(&mut out, &y, &[(a1, &k1), (a2, &k2), (a3, &k3)]);
        for i in 0..4 {
            let e: f64 = y[i] + a1 * k1[i] + a2 * k2[i] + a3 * k3[i];
            assert_eq!(out[i].to_bits(), e.to_bits(), "{i}");
        }
        add_scaled_combination(&mut out, &y, h, &[(a1, &k1), (a2, &k2), (a3, &k3)]);
        for i in 0..4 {
            let e: f64 = y[i] + h * (a1 * k1[i] + a2 * k2[i] + a3 * k3[i]);
            assert_eq!(out[i].to_bits(), e.to_bits(), "{i}");
        }
        add_scaled_combination(&mut out, &y, h, &[(a1, &k1)]);
        for i in 0..4 {
            let e: f64 = y[i] + h * (a1 * k1[i]);
            assert_eq!(out[i].to_bits(), e.to_bits(), "{i}");
        }
    }
}
