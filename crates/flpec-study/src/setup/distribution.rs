//! How a varied value follows from its design coordinate: the distributions, and the normal
//! quantile they need. Imports nothing of the crate.

use serde::Serialize;

/// How a varied value is drawn from its design coordinate `u` in \[0, 1\].
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "distribution", rename_all = "lowercase")]
pub enum Distribution {
    /// Uniform on `[lo, hi]`: `lo + u (hi - lo)`.
    Uniform {
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// Log-uniform on `[lo, hi]` (both > 0): `lo (hi / lo)^u`; `--vary KEY=LO:HI:log`.
    LogUniform {
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// Normal: `mean + std Phi^-1(u)`.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        std: f64,
    },
    /// Log-normal: `median exp(sigma_log Phi^-1(u))`.
    LogNormal {
        /// Median (> 0).
        median: f64,
        /// Standard deviation of the logarithm (> 0).
        sigma_log: f64,
    },
    /// One value for every run (takes no dimension of the design).
    Fixed {
        /// The value.
        value: f64,
    },
}

impl Distribution {
    /// The value at design coordinate `u` in \[0, 1\] (the inverse CDF).
    pub fn value_at(&self, u: f64) -> f64 {
        // Keep the inverse normal CDF finite at the ends of the unit interval.
        let open = u.clamp(1e-12, 1.0 - 1e-12);
        match *self {
            Distribution::Uniform { lo, hi } => lo + u * (hi - lo),
            Distribution::LogUniform { lo, hi } => lo * (hi / lo).powf(u),
            Distribution::Normal { mean, std } => mean + std * inverse_normal_cdf(open),
            Distribution::LogNormal { median, sigma_log } => {
                median * (sigma_log * inverse_normal_cdf(open)).exp()
            }
            Distribution::Fixed { value } => value,
        }
    }
    /// The design coordinate of `value` for bounded distributions (inverse of
    /// [`value_at`](Self::value_at)), `None` for the unbounded ones.
    pub fn coordinate_of(&self, value: f64) -> Option<f64> {
        match *self {
            Distribution::Uniform { lo, hi } => Some((value - lo) / (hi - lo)),
            Distribution::LogUniform { lo, hi } => Some((value / lo).ln() / (hi / lo).ln()),
            _ => None,
        }
    }
    /// Bounds `(lo, hi)` of a bounded distribution.
    pub fn bounds(&self) -> Option<(f64, f64)> {
        match *self {
            Distribution::Uniform { lo, hi } | Distribution::LogUniform { lo, hi } => {
                Some((lo, hi))
            }
            Distribution::Fixed { value } => Some((value, value)),
            _ => None,
        }
    }
    /// Whether the plots should use a logarithmic axis.
    pub fn is_log(&self) -> bool {
        matches!(
            self,
            Distribution::LogUniform { .. } | Distribution::LogNormal { .. }
        )
    }
    /// Values worth checking against the scenario's validation at setup: the bounds, or the
    /// centre of an unbounded distribution.
    pub fn probe_values(&self) -> Vec<f64> {
        match *self {
            Distribution::Uniform { lo, hi } | Distribution::LogUniform { lo, hi } => {
                vec![lo, hi]
            }
            Distribution::Normal { mean, .. } => vec![mean],
            Distribution::LogNormal { median, .. } => vec![median],
            Distribution::Fixed { value } => vec![value],
        }
    }
}

/// `Phi^-1(p)`, the standard normal quantile, by Acklam's rational approximation (relative
/// error below 1.2e-9 on (0, 1)), for `p` in (0, 1).
pub fn inverse_normal_cdf(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e+01,
        2.209460984245205e+02,
        -2.759285104469687e+02,
        1.383_577_518_672_69e2,
        -3.066479806614716e+01,
        2.506628277459239e+00,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e+01,
        1.615858368580409e+02,
        -1.556989798598866e+02,
        6.680131188771972e+01,
        -1.328068155288572e+01,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-03,
        -3.223964580411365e-01,
        -2.400758277161838e+00,
        -2.549732539343734e+00,
        4.374664141464968e+00,
        2.938163982698783e+00,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-03,
        3.224671290700398e-01,
        2.445134137142996e+00,
        3.754408661907416e+00,
    ];
    const P_LOW: f64 = 0.02425;
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < P_LOW {
        tail((-2.0 * p.ln()).sqrt())
    } else if p <= 1.0 - P_LOW {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_normal_cdf_matches_known_quantiles() {
        assert!(inverse_normal_cdf(0.5).abs() < 1e-12);
        assert!((inverse_normal_cdf(0.975) - 1.959963984540054).abs() < 1e-8);
        assert!((inverse_normal_cdf(0.001) + 3.090232306167813).abs() < 1e-8);
    }
}
