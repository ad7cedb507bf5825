//! The number type the physics is written over: [`Scalar`], implemented by `f64` (the
//! right-hand side) and by [`Dual`] (its derivatives, by forward-mode differentiation of the
//! same code).
//!
//! Every physical law is written once, generic over `S: Scalar`; evaluated on `f64` it is the
//! plain law, evaluated on `Dual<N>` it carries, beside each value, its gradient over `N`
//! seeded directions (the engine seeds one per dynamic state, so the right-hand side's
//! gradients are the rows of the Jacobian, [`crate::engine::Engine`]).
//!
//! **Branches** are taken on the value ([`Scalar::value`]), exactly as the `f64` code takes
//! them: a derivative is that of the branch the state is on (one-sided at a switch). `min` and
//! `max` compare values too, and on a tie return `other` (so `x.max(S::constant(0.0))` at
//! `x = 0` has slope 0, and `r.min(S::constant(1.0))` at `r = 1` has slope 0). Parameters
//! stay `f64`: the operators with an `f64` on the right (`x * 2.0`, `x + c`) cost a dual
//! number only a scaling or nothing; a constant on the left is written `S::constant(c) - x`.
//!
//! For `f64` every method is the standard library's own function, so a law evaluated on `f64`
//! gives the bits it gave before it was made generic.
//!
//! ```
//! use flpec_model::scalar::{Dual, Scalar};
//!
//! /// An isentropic pressure `p0 (V0 / V)^gamma`, written once.
//! fn pressure<S: Scalar>(v: S) -> S {
//!     (S::constant(1e-4) / v).powf(1.4) * 1e5
//! }
//! let v = 0.5e-4;
//! let d = pressure(Dual::<1>::variable(v, 0));
//! assert_eq!(d.value, pressure(v));
//! // dp/dV = -gamma p / V [Pa/m^3].
//! assert!((d.gradient[0] / (-1.4 * pressure(v) / v) - 1.0).abs() < 1e-12);
//! ```

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// A real number the physics can be evaluated on: `f64`, or a [`Dual`] carrying derivatives.
///
/// The arithmetic operators between two scalars and with an `f64` on the right, and the
/// elementary functions the laws use. Comparisons go through [`Scalar::value`].
pub trait Scalar:
    Copy
    + Default
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
    + SubAssign
{
    /// A constant: `value`, with no derivative.
    fn constant(value: f64) -> Self;
    /// The value (the real part), on which every branch is taken.
    fn value(self) -> f64;
    /// `sqrt(x)`.
    fn sqrt(self) -> Self;
    /// `x^e` for a constant exponent `e` (the derivative needs `x != 0`, or `e >= 1`).
    fn powf(self, e: f64) -> Self;
    /// `x^n`.
    fn powi(self, n: i32) -> Self;
    /// `exp(x)`.
    fn exp(self) -> Self;
    /// `ln(x)`.
    fn ln(self) -> Self;
    /// The smaller by value; `other` on a tie.
    fn min(self, other: Self) -> Self;
    /// The larger by value; `other` on a tie.
    fn max(self, other: Self) -> Self;
}

impl Scalar for f64 {
    #[inline]
    fn constant(value: f64) -> Self {
        value
    }
    #[inline]
    fn value(self) -> f64 {
        self
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline]
    fn powf(self, e: f64) -> Self {
        f64::powf(self, e)
    }
    #[inline]
    fn powi(self, n: i32) -> Self {
        f64::powi(self, n)
    }
    #[inline]
    fn exp(self) -> Self {
        f64::exp(self)
    }
    #[inline]
    fn ln(self) -> Self {
        f64::ln(self)
    }
    #[inline]
    fn min(self, other: Self) -> Self {
        f64::min(self, other)
    }
    #[inline]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
}

/// A dual number: a value and its gradient over `N` directions,
/// `x = value + sum_k gradient[k] eps_k` with `eps_j eps_k = 0`.
///
/// Arithmetic on it is the chain rule: `f(x)` is `f(value) + f'(value) gradient`. The
/// gradient is a fixed-size array, so a whole Jacobian row comes out of one evaluation with no
/// allocation. Seed the inputs with [`Dual::variable`] (direction `k` is input `k`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const N: usize> {
    /// The value.
    pub value: f64,
    /// `d value / d input_k`, for each direction `k`.
    pub gradient: [f64; N],
}

impl<const N: usize> Default for Dual<N> {
    fn default() -> Self {
        Self::constant(0.0)
    }
}

impl<const N: usize> Dual<N> {
    /// Input `k` of the differentiation, at `value` (gradient the unit vector `e_k`).
    #[inline]
    pub fn variable(value: f64, k: usize) -> Self {
        let mut gradient = [0.0; N];
        gradient[k] = 1.0;
        Dual { value, gradient }
    }

    /// `f(x)` given `f(value)` and `f'(value)`.
    #[inline]
    fn chain(self, value: f64, slope: f64) -> Self {
        Dual {
            value,
            gradient: self.gradient.map(|g| g * slope),
        }
    }
}

impl<const N: usize> Scalar for Dual<N> {
    #[inline]
    fn constant(value: f64) -> Self {
        Dual {
            value,
            gradient: [0.0; N],
        }
    }
    #[inline]
    fn value(self) -> f64 {
        self.value
    }
    #[inline]
    fn sqrt(self) -> Self {
        let s = self.value.sqrt();
        self.chain(s, 0.5 / s)
    }
    #[inline]
    fn powf(self, e: f64) -> Self {
        let v = self.value.powf(e);
        // e x^(e-1) as e x^e / x: one power fewer.
        let slope = if self.value != 0.0 {
            e * v / self.value
        } else {
            e * self.value.powf(e - 1.0)
        };
        self.chain(v, slope)
    }
    #[inline]
    fn powi(self, n: i32) -> Self {
        let slope = f64::from(n) * self.value.powi(n - 1);
        self.chain(self.value.powi(n), slope)
    }
    #[inline]
    fn exp(self) -> Self {
        let v = self.value.exp();
        self.chain(v, v)
    }
    #[inline]
    fn ln(self) -> Self {
        self.chain(self.value.ln(), 1.0 / self.value)
    }
    #[inline]
    fn min(self, other: Self) -> Self {
        if self.value < other.value {
            self
        } else {
            other
        }
    }
    #[inline]
    fn max(self, other: Self) -> Self {
        if self.value > other.value {
            self
        } else {
            other
        }
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    #[inline]
    fn add(mut self, rhs: Self) -> Self {
        self.value += rhs.value;
        for (a, b) in self.gradient.iter_mut().zip(rhs.gradient) {
            *a += b;
        }
        self
    }
}

impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    #[inline]
    fn sub(mut self, rhs: Self) -> Self {
        self.value -= rhs.value;
        for (a, b) in self.gradient.iter_mut().zip(rhs.gradient) {
            *a -= b;
        }
        self
    }
}

impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        let mut gradient = [0.0; N];
        for ((g, a), b) in gradient.iter_mut().zip(self.gradient).zip(rhs.gradient) {
            *g = a * rhs.value + b * self.value;
        }
        Dual {
            value: self.value * rhs.value,
            gradient,
        }
    }
}

impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    #[inline]
    fn div(self, rhs: Self) -> Self {
        let value = self.value / rhs.value;
        let inv = 1.0 / rhs.value;
        let mut gradient = [0.0; N];
        for ((g, a), b) in gradient.iter_mut().zip(self.gradient).zip(rhs.gradient) {
            *g = (a - value * b) * inv;
        }
        Dual { value, gradient }
    }
}

impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Dual {
            value: -self.value,
            gradient: self.gradient.map(|g| -g),
        }
    }
}

impl<const N: usize> Add<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn add(mut self, rhs: f64) -> Self {
        self.value += rhs;
        self
    }
}

impl<const N: usize> Sub<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn sub(mut self, rhs: f64) -> Self {
        self.value -= rhs;
        self
    }
}

impl<const N: usize> Mul<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn mul(self, rhs: f64) -> Self {
        self.chain(self.value * rhs, rhs)
    }
}

impl<const N: usize> Div<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn div(self, rhs: f64) -> Self {
        self.chain(self.value / rhs, 1.0 / rhs)
    }
}

impl<const N: usize> AddAssign for Dual<N> {
    #[inline]
    fn add_assign(&mut self, rhs: Self) {
        *self = *self + rhs;
    }
}

impl<const N: usize> SubAssign for Dual<N> {
    #[inline]
    fn sub_assign(&mut self, rhs: Self) {
        *self = *self - rhs;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central difference of `f` at `x`.
    fn central(f: impl Fn(f64) -> f64, x: f64) -> f64 {
        let h = 1e-6 * x.abs().max(1e-3);
        (f(x + h) - f(x - h)) / (2.0 * h)
    }

    /// Every operation against its central difference, through one expression each.
    #[test]
    fn operations_follow_the_chain_rule() {
        fn cases<S: Scalar>(x: S) -> [S; 14] {
            let c = S::constant(1.7);
            [
                x + c * x,
                x - x * x,
                x * x * x,
                c / x,
                x / (x + 2.0),
                -x,
                x + 3.0,
                x - 3.0,
                x * 3.0,
                x / 3.0,
                x.sqrt(),
                x.powf(1.3) + x.powf(-0.25),
                x.powi(3),
                x.exp().ln() + (S::constant(-2.0) / x).exp(),
            ]
        }
        for x in [0.3, 1.1, 4.0] {
            let d = cases(Dual::<2>::variable(x, 1));
            for (k, dk) in d.iter().enumerate() {
                let f = |x: f64| cases(x)[k];
                assert_eq!(
                    dk.value,
                    f(x),
                    "case {k}: the value is the f64 law's, bitwise"
                );
                assert_eq!(
                    dk.gradient[0], 0.0,
                    "case {k}: an unseeded direction stays zero"
                );
                let fd = central(f, x);
                assert!(
                    (dk.gradient[1] - fd).abs() <= 1e-7 * fd.abs().max(1.0),
                    "case {k} at {x}: {} vs {fd}",
                    dk.gradient[1]
                );
            }
        }
    }

    #[test]
    fn assignment_operators_and_branches_on_the_value() {
        let x = Dual::<2>::variable(2.0, 0);
        let y = Dual::<2>::variable(5.0, 1);
        let mut s = x;
        s += y;
        s -= x * 2.0;
        assert_eq!((s.value, s.gradient), (3.0, [-1.0, 1.0]));
        // min/max pick the operand by value, `other` on a tie (slope of the constant).
        assert_eq!(x.min(y), x);
        assert_eq!(x.max(y), y);
        let zero = Dual::<2>::constant(0.0);
        assert_eq!(Dual::<2>::variable(0.0, 0).max(zero), zero);
        assert_eq!(
            Dual::<2>::variable(1.0, 0)
                .min(Dual::constant(1.0))
                .gradient,
            [0.0; 2]
        );
        // powf at zero with an exponent above one: the slope is finite.
        assert_eq!(Dual::<1>::variable(0.0, 0).powf(2.0).gradient, [0.0]);
        assert_eq!(Dual::<3>::default(), Dual::constant(0.0));
    }
}
