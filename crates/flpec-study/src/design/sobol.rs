//! Owen-scrambled Sobol points (`sobol_burley`: Burley's hash-based Owen scrambling of the
//! Joe-Kuo direction numbers, up to 256 dimensions, 24-bit precision) and the Saltelli scheme
//! for Sobol sensitivity indices.
//!
//! Saltelli (2010): two independent point sets `A` and `B` (dimensions `0..d` and `d..2d` of
//! one `2d`-dimensional sequence), and for each key `i` the set `AB_i`, `A` with its column `i`
//! taken from `B`. Base point `j` gives the rows `j (d + 2) + 0` (`A`), `+ 1` (`B`) and
//! `+ 2 + i` (`AB_{i+1}`).

use super::Planned;

/// Fewest base points the Saltelli scheme accepts (below it the indices are noise).
pub const MIN_SALTELLI_BASE: usize = 16;

/// Largest number of dimensions of the sequence.
const MAX_DIMENSIONS: usize = 256;

fn scramble_seed(seed: u64) -> u32 {
    (seed ^ (seed >> 32)) as u32
}

fn coordinate(index: usize, dimension: usize, seed: u32) -> f64 {
    f64::from(sobol_burley::sample(index as u32, dimension as u32, seed))
}

/// Whether `samples` runs suffice for `dims` keys.
pub fn check(samples: usize, dims: usize, sensitivity: bool) -> Result<(), String> {
    if samples > u32::MAX as usize {
        return Err("too many samples for the Sobol sequence".into());
    }
    if sensitivity {
        if 2 * dims > MAX_DIMENSIONS {
            return Err(format!(
                "the Saltelli scheme takes at most {} varied keys, given {dims}",
                MAX_DIMENSIONS / 2
            ));
        }
        let needed = MIN_SALTELLI_BASE * (dims + 2);
        if samples < needed {
            return Err(format!(
                "sensitivity indices need at least {MIN_SALTELLI_BASE} x (d + 2) = {needed} samples for d = {dims} varied keys; given {samples}"
            ));
        }
    } else if dims > MAX_DIMENSIONS {
        return Err(format!(
            "the Sobol sequence takes at most {MAX_DIMENSIONS} varied keys, given {dims}"
        ));
    }
    Ok(())
}

/// The first `n` points of the scrambled sequence in `dims` dimensions.
pub fn points(n: usize, dims: usize, seed: u64) -> Vec<Vec<f64>> {
    let s = scramble_seed(seed);
    (0..n)
        .map(|j| (0..dims).map(|k| coordinate(j, k, s)).collect())
        .collect()
}

/// The Saltelli scheme within `samples` runs: `samples / (dims + 2)` base points.
pub fn saltelli(samples: usize, dims: usize, seed: u64) -> Vec<Planned> {
    let base = samples / (dims + 2);
    let s = scramble_seed(seed);
    let mut plan = Vec::with_capacity(base * (dims + 2));
    for j in 0..base {
        let a: Vec<f64> = (0..dims).map(|k| coordinate(j, k, s)).collect();
        let b: Vec<f64> = (0..dims).map(|k| coordinate(j, dims + k, s)).collect();
        plan.push(Planned {
            u: a.clone(),
            block: "A".into(),
        });
        plan.push(Planned {
            u: b.clone(),
            block: "B".into(),
        });
        for i in 0..dims {
            let mut ab = a.clone();
            ab[i] = b[i];
            plan.push(Planned {
                u: ab,
                block: format!("AB{}", i + 1),
            });
        }
    }
    plan
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_fill_strata_like_a_low_discrepancy_sequence() {
        // 64 points of a (t, s)-sequence in base 2: one per stratum of width 1/64 in each
        // coordinate.
        let p = points(64, 3, 7);
        for k in 0..3 {
            let mut seen = [false; 64];
            for row in &p {
                seen[(row[k] * 64.0) as usize] = true;
            }
            assert!(seen.iter().all(|s| *s));
        }
    }

    #[test]
    fn saltelli_blocks_share_columns() {
        let plan = saltelli(5 * 20, 3, 1);
        assert_eq!(plan.len(), 100);
        let (a, b, ab2) = (&plan[0].u, &plan[1].u, &plan[3].u);
        assert_eq!(plan[3].block, "AB2");
        assert_eq!((ab2[0], ab2[1], ab2[2]), (a[0], b[1], a[2]));
    }
}
