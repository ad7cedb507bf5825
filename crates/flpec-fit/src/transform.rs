//! The map between a bounded parameter and the free variable the optimiser moves.
//!
//! A parameter `x` in `(lo, hi)` is scaled to `s = (x - lo) / (hi - lo)` in `(0, 1)` and
//! then unbounded by the logit, `u = ln(s / (1 - s))`. The optimiser works on `u` (order
//! one, free), every simulation on `x = lo + (hi - lo) / (1 + exp(-u))`, which is inside
//! the bounds for every finite `u`: the bounds hold without projection, and the
//! Levenberg-Marquardt trust region needs no change. The price is that `dx/du = (hi - lo)
//! s (1 - s)` flattens near a bound, so an optimum on a bound is approached slowly and is
//! reported as such (see [`Bounded::near_bound`]).
//!
//! ```
//! use flpec_fit::transform::Bounded;
//! let b = Bounded { lo: 1.0, hi: 3.0 };
//! assert_eq!(b.to_free(2.0), 0.0);
//! assert!((b.to_param(b.to_free(2.5)) - 2.5).abs() < 1e-15);
//! assert!(b.to_param(1e3) <= 3.0 && b.to_param(-1e3) >= 1.0);
//! ```

/// The bounds of one parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounded {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound (> `lo`).
    pub hi: f64,
}

/// Fraction of the bound range within which an estimate counts as on its bound.
pub const NEAR_BOUND: f64 = 1e-3;

impl Bounded {
    /// `x -> u`, for `lo < x < hi` (infinite on a bound).
    pub fn to_free(&self, x: f64) -> f64 {
        let s = (x - self.lo) / (self.hi - self.lo);
        (s / (1.0 - s)).ln()
    }

    /// `u -> x`, within `[lo, hi]` for every `u`.
    pub fn to_param(&self, u: f64) -> f64 {
        let s = if u >= 0.0 {
            1.0 / (1.0 + (-u).exp())
        } else {
            let e = u.exp();
            e / (1.0 + e)
        };
        (self.lo + (self.hi - self.lo) * s).clamp(self.lo, self.hi)
    }

    /// Whether `x` is within [`NEAR_BOUND`] of the range from a bound.
    pub fn near_bound(&self, x: f64) -> bool {
        let s = (x - self.lo) / (self.hi - self.lo);
        !(NEAR_BOUND..=1.0 - NEAR_BOUND).contains(&s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_bounds() {
        let b = Bounded {
            lo: 2e-7,
            hi: 1.3e-6,
        };
        for x in [2.1e-7, 6.5e-7, 1.29e-6] {
            let back = b.to_param(b.to_free(x));
            assert!((back - x).abs() < 1e-12 * x, "{x} {back}");
        }
        assert_eq!(b.to_param(f64::INFINITY), b.hi);
        assert_eq!(b.to_param(f64::NEG_INFINITY), b.lo);
        assert!(b.near_bound(b.to_param(20.0)));
        assert!(!b.near_bound(6.5e-7));
    }
}
