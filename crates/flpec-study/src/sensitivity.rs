//! Sobol sensitivity indices from the Saltelli scheme ([`crate::design`]).
//!
//! With `f_A`, `f_B` the model at the base points `A`, `B` and `f_ABi` at `A` with column `i`
//! from `B`, over `N` base points and `V` the variance of all `f_A` and `f_B`:
//!
//! - first order (Saltelli et al. 2010, eq. (b) of table 2):
//!   `S_i = (1/N) sum (f_B - mean) (f_ABi - f_A) / V` (f_B centred, which leaves the
//!   expectation unchanged and cuts the estimator's variance), the share of the variance explained by key `i`
//!   alone;
//! - total order (Jansen 1999): `ST_i = (1/2N) sum (f_A - f_ABi)^2 / V`, the share in which
//!   key `i` takes part, its interactions included.
//!
//! 95 % confidence half-widths come from a bootstrap over the base points (200 resamples,
//! seeded, so they are reproducible). Base points where any of the `d + 2` runs lacks the
//! metric are left out of that metric's indices.

use crate::result::{Indices, MetricIndices, Row};
use crate::setup::Study;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Point estimates over the base points `sel`.
fn estimate(
    fa: &[f64],
    fb: &[f64],
    fab: &[Vec<f64>],
    sel: &[usize],
) -> Option<(Vec<f64>, Vec<f64>)> {
    let n = sel.len() as f64;
    let mean = sel.iter().map(|&j| fa[j] + fb[j]).sum::<f64>() / (2.0 * n);
    let var = sel
        .iter()
        .map(|&j| (fa[j] - mean).powi(2) + (fb[j] - mean).powi(2))
        .sum::<f64>()
        / (2.0 * n - 1.0);
    if var.is_nan() || var <= 0.0 {
        return None;
    }
    // f_B centred on the mean: the same expectation, a much smaller estimator variance when
    // the output's mean is large against its spread.
    let first = fab
        .iter()
        .map(|f| {
            sel.iter()
                .map(|&j| (fb[j] - mean) * (f[j] - fa[j]))
                .sum::<f64>()
                / n
                / var
        })
        .collect();
    let total = fab
        .iter()
        .map(|f| sel.iter().map(|&j| (fa[j] - f[j]).powi(2)).sum::<f64>() / (2.0 * n) / var)
        .collect();
    Some((first, total))
}

/// Indices from the outputs at `A`, `B` and each `AB_i` (all of length `N`); `None` without
/// variance or with fewer than 2 base points.
pub fn sobol_indices(fa: &[f64], fb: &[f64], fab: &[Vec<f64>], seed: u64) -> Option<Indices> {
    let n = fa.len();
    if n < 2 || fb.len() != n || fab.iter().any(|f| f.len() != n) {
        return None;
    }
    let all: Vec<usize> = (0..n).collect();
    let (first, total) = estimate(fa, fb, fab, &all)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let d = fab.len();
    let (mut bf, mut bt) = (vec![Vec::new(); d], vec![Vec::new(); d]);
    for _ in 0..200 {
        let sel: Vec<usize> = (0..n).map(|_| rng.random_range(0..n)).collect();
        if let Some((f, t)) = estimate(fa, fb, fab, &sel) {
            for i in 0..d {
                bf[i].push(f[i]);
                bt[i].push(t[i]);
            }
        }
    }
    let half_width = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        match (
            crate::stats::quantile(&v, 0.025),
            crate::stats::quantile(&v, 0.975),
        ) {
            (Some(lo), Some(hi)) => 0.5 * (hi - lo),
            _ => f64::NAN,
        }
    };
    Some(Indices {
        first,
        total,
        first_ci95: bf.into_iter().map(half_width).collect(),
        total_ci95: bt.into_iter().map(half_width).collect(),
    })
}

/// The indices of every metric of a finished Saltelli study.
pub fn from_rows(study: &Study, names: &[String], rows: &[Row]) -> Vec<MetricIndices> {
    let keys: Vec<String> = study
        .variables
        .iter()
        .filter(|v| v.dimensions() == 1)
        .map(|v| v.column())
        .collect();
    let d = keys.len();
    let block = d + 2;
    let base = rows.len() / block;
    names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let (mut fa, mut fb) = (Vec::new(), Vec::new());
            let mut fab = vec![Vec::new(); d];
            for j in 0..base {
                let chunk = &rows[j * block..(j + 1) * block];
                let vals: Option<Vec<f64>> = chunk
                    .iter()
                    .map(|r| r.metrics.get(k).copied().flatten())
                    .collect();
                if let Some(v) = vals {
                    fa.push(v[0]);
                    fb.push(v[1]);
                    for i in 0..d {
                        fab[i].push(v[2 + i]);
                    }
                }
            }
            MetricIndices {
                metric: name.clone(),
                keys: keys.clone(),
                base_points: fa.len(),
                indices: sobol_indices(&fa, &fb, &fab, study.seed),
            }
        })
        .collect()
}
