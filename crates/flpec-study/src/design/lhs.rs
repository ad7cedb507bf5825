//! Latin hypercube sampling.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` points in `[0, 1]^dims`: each dimension is cut in `n` equal strata and each stratum
/// holds exactly one point, at a uniform position inside it; strata are paired across
/// dimensions by independent random permutations.
pub fn points(n: usize, dims: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut u = vec![vec![0.0; dims]; n];
    for k in 0..dims {
        let mut strata: Vec<usize> = (0..n).collect();
        strata.shuffle(&mut rng);
        for (row, s) in u.iter_mut().zip(strata) {
            row[k] = (s as f64 + rng.random::<f64>()) / n as f64;
        }
    }
    u
}

#[cfg(test)]
mod tests {
    #[test]
    fn one_point_per_stratum_in_every_dimension() {
        let n = 17;
        let p = super::points(n, 3, 5);
        for k in 0..3 {
            let mut seen = vec![false; n];
            for row in &p {
                let s = (row[k] * n as f64).floor() as usize;
                assert!(!seen[s]);
                seen[s] = true;
            }
        }
        assert_eq!(p, super::points(n, 3, 5));
    }
}
