//! Monte Carlo: independent uniform draws.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` independent uniform points in `[0, 1]^dims`, drawn in row order from one ChaCha8
/// stream seeded with `seed` (so the plan, made before any run, is the same on any number of
/// threads).
pub fn points(n: usize, dims: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| (0..dims).map(|_| rng.random::<f64>()).collect())
        .collect()
}
