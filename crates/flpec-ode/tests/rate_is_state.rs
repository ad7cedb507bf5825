//! `System::rate_is_state`: the Rosenbrock methods take the states whose rate is another
//! state (`x' = c v`) out of the factorised iteration matrix. The solution must be that of the
//! whole matrix to round-off; a Jacobian without the declared structure must be solved whole.

mod common;

use common::integrate;
use flpec_ode::{Method, NonPhysical, Options, System};

/// Two masses on nonlinear springs, coupled, and a fast state driven by both
/// (`[x1, v1, x2, v2, e]`, `e` relaxing at 1e3 1/s: stiff). `x1' = v1`,
/// `x2' = hold * v2` (`hold = 0` holds mass 2 still, as a part at a stop), or with `leak`
/// `x2' = v2 + leak * x1` (not the declared structure).
struct Masses {
    declare: bool,
    hold: f64,
    leak: f64,
}

impl Masses {
    fn rates(&self, y: &[f64], f: &mut [f64]) {
        let (x1, v1, x2, v2, e) = (y[0], y[1], y[2], y[3], y[4]);
        let spring = |x: f64| 40.0 * x + 300.0 * x * x * x;
        let coupling = 25.0 * (x2 - x1) + 80.0 * (x2 - x1).powi(3);
        f[0] = v1;
        f[1] = -spring(x1) - 0.3 * v1 + coupling - 0.5 * e;
        f[2] = self.hold * v2 + self.leak * x1;
        f[3] = -spring(x2) - 0.2 * v2 - coupling;
        f[4] = -1e3 * (e - v1 * v1 - x2 * v2);
    }
}

impl System for Masses {
    fn dimension(&self) -> usize {
        5
    }
    fn state_name(&self, i: usize) -> &str {
        ["x1", "v1", "x2", "v2", "e"][i]
    }
    fn derivatives(&self, _t: f64, y: &[f64], f: &mut [f64]) -> Result<(), NonPhysical> {
        self.rates(y, f);
        Ok(())
    }
    fn jacobian(&self, _t: f64, y: &[f64], jac: &mut [f64]) -> Option<Result<(), NonPhysical>> {
        let (x1, v1, x2, v2, _) = (y[0], y[1], y[2], y[3], y[4]);
        let ds = |x: f64| 40.0 + 900.0 * x * x;
        let dc = 25.0 + 240.0 * (x2 - x1).powi(2);
        let rows: [[f64; 5]; 5] = [
            [0.0, 1.0, 0.0, 0.0, 0.0],
            [-ds(x1) - dc, -0.3, dc, 0.0, -0.5],
            [self.leak, 0.0, 0.0, self.hold, 0.0],
            [dc, 0.0, -ds(x2) - dc, -0.2, 0.0],
            [0.0, 2e3 * v1, 1e3 * v2, 1e3 * x2, -1e3],
        ];
        for (i, row) in rows.iter().enumerate() {
            jac[i * 5..(i + 1) * 5].copy_from_slice(row);
        }
        Some(Ok(()))
    }
    fn is_autonomous(&self) -> bool {
        true
    }
    fn rate_is_state(&self, i: usize) -> Option<usize> {
        match i {
            0 if self.declare => Some(1),
            2 if self.declare => Some(3),
            _ => None,
        }
    }
}

const FIXED_STEP_S: f64 = 1e-3;
const T_END_S: f64 = 2.0;

/// With the step-size control on (`fixed: None`) or at fixed steps (so that round-off cannot
/// change the step sequence); `rtol` 1e-8 unless given.
fn run_with(
    sys: &Masses,
    method: Method,
    fixed: Option<f64>,
    rtol: f64,
) -> (Vec<f64>, flpec_ode::Stats) {
    let o = Options {
        rtol,
        atol: rtol * 1e-2,
        fixed_step_s: fixed,
        ..Options::with_method(method)
    };
    let s = integrate(sys, o, 0.0, &[0.3, 0.0, -0.2, 0.5, 0.0], T_END_S).unwrap();
    (s.y().to_vec(), s.stats())
}

fn run(sys: &Masses, method: Method, fixed: Option<f64>) -> (Vec<f64>, flpec_ode::Stats) {
    run_with(sys, method, fixed, 1e-8)
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn the_reduced_solve_gives_the_whole_solve_to_round_off() {
    for method in [Method::Rodas4, Method::Rodas5] {
        for hold in [1.0, 0.0] {
            let sys = |declare| Masses {
                declare,
                hold,
                leak: 0.0,
            };
            // At the same 2000 steps the two differ by their round-off only: a solve rounds
            // each entry by a few ulps (at most 10 here) a step, accumulated over the steps
            // (measured: 5e-14 to 2.2e-13 against this bound of 4.4e-12).
            let (whole, _) = run(&sys(false), method, Some(FIXED_STEP_S));
            let (reduced, _) = run(&sys(true), method, Some(FIXED_STEP_S));
            let steps = T_END_S / FIXED_STEP_S;
            for (i, (a, b)) in whole.iter().zip(&reduced).enumerate() {
                assert!(
                    (a - b).abs() <= steps * 10.0 * f64::EPSILON * a.abs().max(1.0),
                    "{method} hold {hold}: state {i}: {a:e} whole, {b:e} reduced"
                );
            }
            // ... and not bitwise: the reduced matrix was the one used.
            assert_ne!(
                whole, reduced,
                "{method} hold {hold}: the reduction was not used"
            );
            // With the step-size control, round-off may move a step, and the two errors
            // against a tight run differ by a fraction of themselves: the reduced run is as
            // accurate as the whole one (measured: 1.00 to 1.41 times its error).
            let (whole, _) = run(&sys(false), method, None);
            let (reduced, _) = run(&sys(true), method, None);
            let (reference, _) = run_with(&sys(false), method, None, 1e-12);
            let (e_whole, e_reduced) = (
                max_abs_diff(&whole, &reference),
                max_abs_diff(&reduced, &reference),
            );
            assert!(
                e_reduced <= 2.0 * e_whole,
                "{method} hold {hold}, adaptive: error {e_reduced:e} reduced, {e_whole:e} whole"
            );
        }
    }
}

#[test]
fn a_jacobian_without_the_declared_structure_is_solved_whole() {
    // `x2' = v2 + 0.5 x1` while `x2` is declared `x2' = c v2`: every Jacobian fails the
    // check, so every solve uses the whole matrix: bitwise the undeclared run.
    for method in [Method::Rodas4, Method::Rodas5] {
        let sys = |declare| Masses {
            declare,
            hold: 1.0,
            leak: 0.5,
        };
        let (whole, _) = run(&sys(false), method, None);
        let (checked, _) = run(&sys(true), method, None);
        assert_eq!(whole, checked, "{method}");
    }
}
