//! Statistics at the optimum: the covariance of the estimates from the Jacobian, standard
//! errors, 95 % confidence intervals, correlations, and the data's own noise level.
//!
//! With `m` residuals `r`, `n` parameters and the Jacobian `J = dr/dx` at the optimum, the
//! linearised covariance is `C = s^2 (J^T J)^-1` with `s^2 = sum r^2 / (m - n)` (the residual
//! variance: right when the residuals are independent with one variance, as for white
//! sensor noise; weights should then be in proportion to `1 / sigma_s^2`). The 95 % interval
//! is `x +- t_(0.975, m - n) sqrt(C_ii)`. `(J^T J)^-1` is taken through a singular-value
//! decomposition in parameters scaled by their bounds, so that a parameter the data do not
//! move at all (a zero singular value) gets an infinite standard error instead of a
//! meaningless number.
//!
//! ```
//! use flpec_fit::stats::{noise_std, t_quantile_975};
//! assert!((t_quantile_975(1e9) - 1.959964).abs() < 1e-5);
//! assert!((t_quantile_975(10.0) - 2.228).abs() < 2e-3);
//! // a straight line with alternating +-1 noise: the estimate sees only the noise
//! let t: Vec<f64> = (0..200).map(|i| i as f64).collect();
//! let y: Vec<f64> = t.iter().map(|t| 3.0 * t + if *t as i32 % 2 == 0 { 1.0 } else { -1.0 }).collect();
//! assert!((noise_std(&t, &y) - 2.0 / 1.5f64.sqrt() / 0.993888f64.sqrt()).abs() < 1e-6);
//! ```

use nalgebra::DMatrix;

/// Standard deviation of the noise on a signal sampled at `t` (any spacing), from the
/// deviations of each sample from the straight line through its two neighbours:
/// `e_i = y_i - (b y_(i-1) + a y_(i+1))` with `a = (t_i - t_(i-1)) / (t_(i+1) - t_(i-1))`,
/// `b = 1 - a`. A linear signal gives `e = 0` whatever the spacing; white noise of standard
/// deviation `sigma` gives `e_i` of standard deviation `sigma sqrt(1 + a^2 + b^2)`, which
/// each `e_i` is divided by. The scale is first estimated robustly (1.4826 times the median
/// absolute deviation), then refined as the RMS of the deviations within 3.5 of those
/// scales (corrected for the truncation: efficient for Gaussian noise, and blind to the few
/// samples where the signal has a kink). Biased up where the signal curves strongly
/// between samples. 0 for fewer than 3 samples.
pub fn noise_std(t: &[f64], y: &[f64]) -> f64 {
    let n = t.len().min(y.len());
    if n < 3 {
        return 0.0;
    }
    let mut e: Vec<f64> = (1..n - 1)
        .map(|i| {
            let a = (t[i] - t[i - 1]) / (t[i + 1] - t[i - 1]);
            let b = 1.0 - a;
            (y[i] - (b * y[i - 1] + a * y[i + 1])) / (1.0 + a * a + b * b).sqrt()
        })
        .collect();
    let med = median(&mut e.clone());
    for v in e.iter_mut() {
        *v = (*v - med).abs();
    }
    let s0 = 1.4826 * median(&mut e.clone());
    if s0 == 0.0 {
        return 0.0;
    }
    let kept: Vec<f64> = e.into_iter().filter(|v| *v <= TRUNCATION * s0).collect();
    let mean_square = kept.iter().map(|v| v * v).sum::<f64>() / kept.len() as f64;
    (mean_square / TRUNCATED_VARIANCE).sqrt()
}

/// Deviations beyond this many robust scales are left out of [`noise_std`]'s RMS.
const TRUNCATION: f64 = 3.5;
/// Variance of a unit normal truncated at +-[`TRUNCATION`]: `1 - 2 a phi(a) / (2 Phi(a) - 1)`.
const TRUNCATED_VARIANCE: f64 = 0.993_888;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The 97.5 % quantile of Student's t with `nu` degrees of freedom (the factor of a
/// two-sided 95 % interval), by the Cornish-Fisher expansion around the normal quantile
/// (Abramowitz & Stegun 26.7.5): within 1e-3 from `nu = 5` on, exact as `nu -> inf`.
/// Infinite for `nu < 1`.
pub fn t_quantile_975(nu: f64) -> f64 {
    if nu.is_nan() || nu < 1.0 {
        return f64::INFINITY;
    }
    let z: f64 = 1.959_963_984_540_054;
    let z3 = z.powi(3);
    let z5 = z.powi(5);
    let z7 = z.powi(7);
    let g1 = (z3 + z) / 4.0;
    let g2 = (5.0 * z5 + 16.0 * z3 + 3.0 * z) / 96.0;
    let g3 = (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / 384.0;
    let g4 = (79.0 * z.powi(9) + 776.0 * z7 + 1482.0 * z5 - 1920.0 * z3 - 945.0 * z) / 92160.0;
    z + g1 / nu + g2 / nu.powi(2) + g3 / nu.powi(3) + g4 / nu.powi(4)
}

/// The linearised uncertainty of the estimates.
#[derive(Clone, Debug)]
pub struct Uncertainty {
    /// `s^2 (J^T J)^-1`, in the parameters' units.
    pub covariance: DMatrix<f64>,
    /// `sqrt(C_ii)`; infinite for a parameter the data do not determine.
    pub std_error: Vec<f64>,
    /// Half-width of the 95 % interval.
    pub ci95_half_width: Vec<f64>,
    /// `C_ij / sqrt(C_ii C_jj)` (NaN where a standard error is infinite).
    pub correlation: DMatrix<f64>,
    /// The residual standard deviation `s`.
    pub residual_std: f64,
    /// `m - n`.
    pub degrees_of_freedom: f64,
    /// Reciprocal condition number of `J` in bound-scaled parameters (0: singular).
    pub rcond: f64,
}

/// Singular values below this fraction of the largest count as zero.
pub const SINGULAR_RATIO: f64 = 1e-9;

/// The uncertainty from the Jacobian `jacobian` (m x n, d residual / d parameter in the
/// parameters' units), the residuals at the optimum, and each parameter's bound range
/// (used only to scale the problem before the decomposition).
pub fn uncertainty(jacobian: &DMatrix<f64>, residuals: &[f64], ranges: &[f64]) -> Uncertainty {
    let (m, n) = jacobian.shape();
    let dof = m as f64 - n as f64;
    let ssr: f64 = residuals.iter().map(|r| r * r).sum();
    let s2 = if dof > 0.0 { ssr / dof } else { f64::INFINITY };
    let mut js = jacobian.clone();
    for (j, range) in ranges.iter().enumerate() {
        js.column_mut(j).scale_mut(*range);
    }
    let svd = js.svd(false, true);
    let smax = svd.singular_values.max();
    let smin = svd.singular_values.min();
    let rcond = if smax > 0.0 { smin / smax } else { 0.0 };
    let vt = svd.v_t.unwrap_or_else(|| DMatrix::identity(n, n));
    // (Js^T Js)^-1 = V diag(1/s^2) V^T; a zero singular value makes its direction unknown.
    let mut inv = DMatrix::zeros(n, n);
    let mut undetermined = vec![false; n];
    for (k, &s) in svd.singular_values.iter().enumerate() {
        let v = vt.row(k).transpose();
        if s <= SINGULAR_RATIO * smax || s == 0.0 {
            for (j, undetermined) in undetermined.iter_mut().enumerate() {
                if v[j].abs() > 1e-6 {
                    *undetermined = true;
                }
            }
            continue;
        }
        inv += &v * v.transpose() / (s * s);
    }
    let mut covariance = inv * s2;
    for i in 0..n {
        for j in 0..n {
            covariance[(i, j)] *= ranges[i] * ranges[j];
        }
    }
    let t = t_quantile_975(dof);
    let std_error: Vec<f64> = (0..n)
        .map(|i| {
            if undetermined[i] {
                f64::INFINITY
            } else {
                covariance[(i, i)].max(0.0).sqrt()
            }
        })
        .collect();
    let correlation = DMatrix::from_fn(n, n, |i, j| {
        if i == j {
            1.0
        } else if std_error[i].is_finite() && std_error[j].is_finite() {
            covariance[(i, j)] / (std_error[i] * std_error[j])
        } else {
            f64::NAN
        }
    });
    Uncertainty {
        ci95_half_width: std_error.iter().map(|s| t * s).collect(),
        std_error,
        correlation,
        covariance,
        residual_std: s2.sqrt(),
        degrees_of_freedom: dof,
        rcond,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight-line fit y = a + b t with known noise: the covariance must match the
    /// closed form of linear regression, and the intercept-slope correlation its formula.
    #[test]
    fn matches_linear_regression() {
        let t: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
        let j = DMatrix::from_fn(50, 2, |i, k| if k == 0 { 1.0 } else { t[i] });
        let r: Vec<f64> = (0..50)
            .map(|i| if i % 2 == 0 { 0.3 } else { -0.3 })
            .collect();
        let u = uncertainty(&j, &r, &[10.0, 0.01]);
        let s2 = 50.0 * 0.09 / 48.0;
        let n = 50.0;
        let st: f64 = t.iter().sum();
        let stt: f64 = t.iter().map(|x| x * x).sum();
        let det = n * stt - st * st;
        assert!((u.covariance[(1, 1)] - s2 * n / det).abs() < 1e-12);
        assert!((u.covariance[(0, 0)] - s2 * stt / det).abs() < 1e-12);
        let rho = -st / (n * stt).sqrt();
        assert!((u.correlation[(0, 1)] - rho).abs() < 1e-12);
        assert!((u.ci95_half_width[1] / u.std_error[1] - t_quantile_975(48.0)).abs() < 1e-12);
    }

    #[test]
    fn a_parameter_without_effect_is_undetermined() {
        let j = DMatrix::from_fn(20, 2, |i, k| if k == 0 { i as f64 } else { 0.0 });
        let u = uncertainty(&j, &[0.1; 20], &[1.0, 1.0]);
        assert!(u.std_error[0].is_finite());
        assert!(u.std_error[1].is_infinite());
        assert_eq!(u.rcond, 0.0);
    }

    /// Gaussian noise on a curved, irregularly sampled signal: within 10 % of the truth.
    #[test]
    fn noise_on_irregular_samples() {
        use rand::{Rng, SeedableRng};
        use rand_distr::{Distribution, Normal};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let noise = Normal::new(0.0, 2000.0).unwrap();
        let mut t = 0.0;
        let (mut ts, mut ys) = (Vec::new(), Vec::new());
        for _ in 0..2000 {
            t += 2e-4 * rng.random_range(0.2..1.8);
            ts.push(t);
            ys.push(1e5 + 1.2e7 * t - 5e7 * t * t + noise.sample(&mut rng));
        }
        let s = noise_std(&ts, &ys);
        assert!((s / 2000.0 - 1.0).abs() < 0.1, "{s}");
    }

    #[test]
    fn t_quantiles() {
        // tables: t_0.975 for nu = 5, 20, 100
        for (nu, t) in [(5.0, 2.5706), (20.0, 2.0860), (100.0, 1.9840)] {
            assert!((t_quantile_975(nu) - t).abs() < 1.5e-3, "{nu}");
        }
        assert!(t_quantile_975(0.0).is_infinite());
    }
}
