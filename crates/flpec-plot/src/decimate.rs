//! Peak-preserving reduction of a long trace to what a plot can show.

/// The first, minimum, maximum and last point of a bucket, each with its sample index.
type Picks = [(usize, (f64, f64)); 4];

/// Reduces the polyline `(x[i], y[i])` to at most four points per bucket: the first, smallest,
/// largest and last point of each of `buckets` equal slices of `x_range`, in their original
/// order, so a line drawn through the result has the same envelope as one drawn through every
/// sample (no spike is lost) while its length is bounded by `4 * buckets`.
///
/// `x` must be non-decreasing (time). Points whose `x` or `y` is not finite are dropped. When the
/// input is already short (at most `4 * buckets` points) every finite point is kept. Points
/// outside `x_range` are clamped into the first or last bucket.
///
/// ```
/// use flpec_plot::min_max_decimate;
/// let x: Vec<f64> = (0..10_000).map(|i| i as f64).collect();
/// let mut y = vec![0.0; 10_000];
/// y[5_001] = 7.0; // a one-sample spike
/// let reduced = min_max_decimate(&x, &y, (0.0, 9_999.0), 100);
/// assert!(reduced.len() <= 400);
/// assert!(reduced.contains(&(5_001.0, 7.0)));
/// ```
pub fn min_max_decimate(
    x: &[f64],
    y: &[f64],
    x_range: (f64, f64),
    buckets: usize,
) -> Vec<(f64, f64)> {
    let finite = x
        .iter()
        .zip(y)
        .map(|(&a, &b)| (a, b))
        .filter(|(a, b)| a.is_finite() && b.is_finite());
    let n = x.len().min(y.len());
    let buckets = buckets.max(1);
    let (x0, x1) = x_range;
    let span = x1 - x0;
    if n <= 4 * buckets || !(span.is_finite() && span > 0.0) {
        return finite.collect();
    }
    let bucket_of = |a: f64| -> usize {
        let f = ((a - x0) / span * buckets as f64).floor();
        // Clamp: the last sample (a == x1) and any outside the range join the end buckets.
        f.clamp(0.0, (buckets - 1) as f64) as usize
    };
    let mut out = Vec::with_capacity(4 * buckets);
    // The bucket being gathered: its first, minimum, maximum and last points.
    let mut current: Option<(usize, Picks)> = None;
    let flush = |out: &mut Vec<(f64, f64)>, picks: &mut Picks| {
        picks.sort_by_key(|p| p.0);
        let mut last_index = usize::MAX;
        for &(i, p) in picks.iter() {
            if i != last_index {
                out.push(p);
                last_index = i;
            }
        }
    };
    for (i, p) in finite.enumerate() {
        let b = bucket_of(p.0);
        match &mut current {
            Some((cb, picks)) if *cb == b => {
                if p.1 < picks[1].1 .1 {
                    picks[1] = (i, p);
                }
                if p.1 > picks[2].1 .1 {
                    picks[2] = (i, p);
                }
                picks[3] = (i, p);
            }
            _ => {
                if let Some((_, picks)) = &mut current {
                    flush(&mut out, picks);
                }
                current = Some((b, [(i, p); 4]));
            }
        }
    }
    if let Some((_, picks)) = &mut current {
        flush(&mut out, picks);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_input_is_kept_whole_minus_non_finite() {
        let x = [0.0, 1.0, 2.0, 3.0];
        let y = [1.0, f64::NAN, 3.0, 4.0];
        assert_eq!(
            min_max_decimate(&x, &y, (0.0, 3.0), 10),
            vec![(0.0, 1.0), (2.0, 3.0), (3.0, 4.0)]
        );
    }

    #[test]
    fn envelope_and_order_survive() {
        let n = 100_000;
        let x: Vec<f64> = (0..n).map(|i| i as f64 * 1e-5).collect();
        let mut y: Vec<f64> = x.iter().map(|t| (t * 50.0).sin()).collect();
        y[12_345] = 10.0;
        y[67_890] = -10.0;
        let out = min_max_decimate(&x, &y, (0.0, x[n - 1]), 500);
        assert!(out.len() <= 2000);
        assert!(out.contains(&(x[12_345], 10.0)));
        assert!(out.contains(&(x[67_890], -10.0)));
        assert!(out.windows(2).all(|w| w[0].0 <= w[1].0));
        assert_eq!(out.first(), Some(&(x[0], y[0])));
        assert_eq!(out.last(), Some(&(x[n - 1], y[n - 1])));
    }
}
