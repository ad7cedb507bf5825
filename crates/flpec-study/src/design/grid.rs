//! Full factorial grid.

/// Every combination of `levels[k]` evenly spaced coordinates per dimension (0 and 1
/// included), the last dimension fastest.
pub fn points(levels: &[usize]) -> Vec<Vec<f64>> {
    let total: usize = levels.iter().product();
    (0..total)
        .map(|mut i| {
            let mut u = vec![0.0; levels.len()];
            for (k, &n) in levels.iter().enumerate().rev() {
                u[k] = (i % n) as f64 / (n - 1) as f64;
                i /= n;
            }
            u
        })
        .collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn last_dimension_fastest_ends_included() {
        let p = super::points(&[2, 3]);
        assert_eq!(p.len(), 6);
        assert_eq!(p[0], vec![0.0, 0.0]);
        assert_eq!(p[1], vec![0.0, 0.5]);
        assert_eq!(p[5], vec![1.0, 1.0]);
    }
}
