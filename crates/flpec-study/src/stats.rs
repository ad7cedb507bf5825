//! Summary statistics of a study's metrics over its `ok` rows, and feasibility.

use crate::result::{MetricStats, Row, Status};
use crate::setup::Study;

/// Quantile `q` in \[0, 1\] of sorted values, interpolating linearly.
pub fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let pos = q * (sorted.len() - 1) as f64;
    let (i, f) = (pos.floor() as usize, pos - pos.floor());
    let next = sorted.get(i + 1).copied().unwrap_or(sorted[i]);
    Some(sorted[i] + f * (next - sorted[i]))
}

/// Statistics of every metric.
pub fn summarise(_study: &Study, names: &[String], rows: &[Row]) -> Vec<MetricStats> {
    names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let mut v: Vec<f64> = rows
                .iter()
                .filter(|r| r.status == Status::Ok)
                .filter_map(|r| r.metrics.get(k).copied().flatten())
                .collect();
            v.sort_by(f64::total_cmp);
            let n = v.len();
            let mean = (n > 0).then(|| v.iter().sum::<f64>() / n as f64);
            let std = mean.filter(|_| n > 1).map(|m| {
                (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1) as f64).sqrt()
            });
            MetricStats {
                metric: name.clone(),
                count: n,
                mean,
                std,
                min: v.first().copied(),
                p05: quantile(&v, 0.05),
                median: quantile(&v, 0.5),
                p95: quantile(&v, 0.95),
                max: v.last().copied(),
            }
        })
        .collect()
}

/// Whether a row ran to the end and meets every constraint of the study.
pub fn feasible(study: &Study, names: &[String], row: &Row) -> bool {
    row.status == Status::Ok
        && study.constraints.iter().all(|c| {
            let v = names
                .iter()
                .position(|n| *n == c.metric)
                .and_then(|k| row.metrics.get(k).copied().flatten());
            c.violation(v) == 0.0
        })
}

#[cfg(test)]
mod tests {
    #[test]
    fn quantiles_interpolate() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(super::quantile(&v, 0.5), Some(3.0));
        assert_eq!(super::quantile(&v, 0.25), Some(2.0));
        assert_eq!(super::quantile(&v, 0.1), Some(1.4));
        assert_eq!(super::quantile(&[], 0.5), None);
    }
}
