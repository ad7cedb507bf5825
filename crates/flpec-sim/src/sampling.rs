//! Seeded space-filling samples of the unit cube, shared by the studies' designs
//! (`flpec-study`, `design = "lhs"`) and the fits' multistarts (`flpec-fit`), which both
//! depend on this crate.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` points in `[0, 1)^dims`, a Latin hypercube: each axis is cut in `n` equal strata and
/// each stratum holds exactly one point, at a uniform position inside it; the strata are
/// paired across axes by independent random permutations. Seeded (ChaCha8 from `seed`), so a
/// study or a fit is reproducible: the same arguments give the same points, bit for bit. The
/// random numbers are drawn axis by axis, the permutation first, then one position per point.
///
/// ```
/// let p = flpec_sim::sampling::latin_hypercube(4, 2, 7);
/// assert_eq!(p.len(), 4);
/// for axis in 0..2 {
///     let mut strata: Vec<usize> = p.iter().map(|x| (x[axis] * 4.0) as usize).collect();
///     strata.sort();
///     assert_eq!(strata, vec![0, 1, 2, 3]);
/// }
/// ```
pub fn latin_hypercube(n: usize, dims: usize, seed: u64) -> Vec<Vec<f64>> {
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
        let p = super::latin_hypercube(n, 3, 5);
        for k in 0..3 {
            let mut seen = vec![false; n];
            for row in &p {
                let s = (row[k] * n as f64).floor() as usize;
                assert!(!seen[s]);
                seen[s] = true;
            }
        }
        assert_eq!(p, super::latin_hypercube(n, 3, 5));
        assert_ne!(p, super::latin_hypercube(n, 3, 6));
    }
}
