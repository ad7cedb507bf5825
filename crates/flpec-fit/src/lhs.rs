//! Latin hypercube starts for multistart fits.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `points` points in the unit cube of `dims` dimensions, one in each of `points` equal
/// strata of every axis (a Latin hypercube), placed at random within its stratum; seeded,
/// so a fit is reproducible. Coordinates stay `1e-6` away from 0 and 1 (a start on a bound
/// has no free-variable image).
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
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let axes: Vec<Vec<f64>> = (0..dims)
        .map(|_| {
            let mut strata: Vec<usize> = (0..points).collect();
            strata.shuffle(&mut rng);
            strata
                .into_iter()
                .map(|s| ((s as f64 + rng.random::<f64>()) / points as f64).clamp(1e-6, 1.0 - 1e-6))
                .collect()
        })
        .collect();
    (0..points)
        .map(|p| axes.iter().map(|axis| axis[p]).collect())
        .collect()
}
