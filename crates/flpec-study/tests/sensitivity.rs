//! The Sobol estimators against functions with known indices.

mod common;

use std::f64::consts::PI;

use flpec_study::sensitivity::sobol_indices;
use flpec_study::{sweep, Overrides, RunOptions, Study};

/// Ishigami: `sin x1 + 7 sin^2 x2 + 0.1 x3^4 sin x1` on `[-pi, pi]^3` (a = 7, b = 0.1).
fn ishigami(x: &[f64]) -> Option<f64> {
    Some(x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin())
}

/// Known indices of Ishigami with a = 7, b = 0.1 (Saltelli et al., Global Sensitivity
/// Analysis: The Primer, 2008): V = a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2.
fn ishigami_exact() -> ([f64; 3], [f64; 3]) {
    let (a, b) = (7.0, 0.1);
    let v1 = 0.5 * (1.0 + b * PI.powi(4) / 5.0).powi(2);
    let v2 = a * a / 8.0;
    let v13 = b * b * PI.powi(8) * (1.0 / 18.0 - 1.0 / 50.0);
    let v = v1 + v2 + v13;
    ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v])
}

/// Tolerance on every index with 4096 base points (20480 evaluations): the estimators'
/// standard error there is about 0.01.
const TOLERANCE: f64 = 0.03;

#[test]
fn ishigami_indices_within_tolerance_through_a_sweep() {
    let o = Overrides {
        scenario: Some("none".into()),
        varies: ["x1", "x2", "x3"]
            .iter()
            .map(|k| format!("{k}={}:{}", -PI, PI))
            .collect(),
        design: Some(format!("sobol:{}", 4096 * 5)),
        sensitivity: true,
        seed: Some(3),
        ..Overrides::default()
    };
    let study = Study::resolve(None, &o).unwrap();
    let r = sweep(&study, &common::model(ishigami), &RunOptions::default()).unwrap();
    assert_eq!(r.rows.len(), 4096 * 5);
    let ix = r.sensitivity[0].indices.as_ref().unwrap();
    let (first, total) = ishigami_exact();
    for i in 0..3 {
        assert!(
            (ix.first[i] - first[i]).abs() < TOLERANCE,
            "S{} = {} (exact {})",
            i + 1,
            ix.first[i],
            first[i]
        );
        assert!(
            (ix.total[i] - total[i]).abs() < TOLERANCE,
            "ST{} = {} (exact {})",
            i + 1,
            ix.total[i],
            total[i]
        );
        // The bootstrap interval is of the size of the error.
        assert!(ix.first_ci95[i] > 0.0 && ix.first_ci95[i] < 0.05);
    }
}

#[test]
fn linear_model_indices_are_its_variance_shares() {
    // y = 3 u1 + u2 with u uniform on [0, 1]: S = ST = (9, 1) / 10, no interaction.
    let n = 2048;
    let pts = |off: u32| -> Vec<[f64; 2]> {
        (0..n)
            .map(|j| {
                [
                    f64::from(sobol_burley::sample(j, off, 11)),
                    f64::from(sobol_burley::sample(j, off + 1, 11)),
                ]
            })
            .collect()
    };
    let (a, b) = (pts(0), pts(2));
    let f = |x: &[f64; 2]| 3.0 * x[0] + x[1];
    let fa: Vec<f64> = a.iter().map(f).collect();
    let fb: Vec<f64> = b.iter().map(f).collect();
    let fab: Vec<Vec<f64>> = (0..2)
        .map(|i| {
            a.iter()
                .zip(&b)
                .map(|(x, y)| {
                    let mut z = *x;
                    z[i] = y[i];
                    f(&z)
                })
                .collect()
        })
        .collect();
    let ix = sobol_indices(&fa, &fb, &fab, 1).unwrap();
    for (i, want) in [0.9, 0.1].into_iter().enumerate() {
        assert!((ix.first[i] - want).abs() < 0.02, "S{i} = {}", ix.first[i]);
        assert!((ix.total[i] - want).abs() < 0.02, "ST{i} = {}", ix.total[i]);
    }
    // A constant has no variance and so no indices.
    assert!(sobol_indices(&[1.0; 4], &[1.0; 4], &[vec![1.0; 4]], 1).is_none());
}
