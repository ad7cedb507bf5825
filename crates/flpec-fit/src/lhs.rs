//! Latin hypercube starts for multistart fits.

/// `points` points in the unit cube of `dims` dimensions, one in each of `points` equal
/// strata of every axis: [`flpec_sim::sampling::latin_hypercube`] (the studies' design too),
/// seeded, so a fit is reproducible. Coordinates are then kept `1e-6` away from 0 and 1 (a
/// start on a bound has no free-variable image).
///
/// ```
/// let p = flpec_fit::lhs::latin_hypercube(4, 2, 7);
/// assert_eq!(p.len(), 4);
/// for axis in 0..2 {
///     let mut strata: Vec<usize> = p.iter().map(|x| (x[axis] * 4.0) as usize).collect();
///     strata.sort();
///     assert_eq!(strata, vec![0, 1, 2, 3]);
/// }
/// ```
pub fn latin_hypercube(points: usize, dims: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut u = flpec_sim::sampling::latin_hypercube(points, dims, seed);
    for x in u.iter_mut().flatten() {
        *x = x.clamp(1e-6, 1.0 - 1e-6);
    }
    u
}
