//! The stiff half of the conformance suite: HIRES, VDPOL, ROBER and POLLU of the Test Set for
//! IVP Solvers (`common/stiff.rs`), each with its analytic Jacobian and with the
//! finite-difference one, against the test set's reference solutions. The crate's
//! `test_set` documentation holds the table these tests bound (`cargo run --release -p
//! flpec-ode --example stiff_table`).

use crate::common::integrate;
use crate::common::stiff::*;
use flpec_ode::{Method, NonPhysical, Options, Solver, Stats, System};

/// The test set's tolerances for a problem: `rtol`, `atol = atol_per_rtol * rtol`.
fn options(p: &StiffProblem, method: Method, rtol: f64) -> Options {
    Options {
        method,
        rtol,
        atol: p.atol_per_rtol * rtol,
        ..Options::default()
    }
}

/// Rodas4 on `p` at `rtol`: the digits reached and the statistics.
fn rodas4(p: &StiffProblem, rtol: f64) -> (f64, Stats) {
    solve(p, Method::Rodas4, rtol)
}

/// `method` on `p` at `rtol`: the digits reached and the statistics.
fn solve(p: &StiffProblem, method: Method, rtol: f64) -> (f64, Stats) {
    let s = integrate(&*p.system, options(p, method, rtol), 0.0, &p.y0, p.t_end)
        .unwrap_or_else(|e| panic!("{} {method} at rtol {rtol:e}: {e}", p.name));
    (p.digits(s.y()), s.stats())
}

fn kind(analytic: bool) -> &'static str {
    if analytic {
        "analytic J"
    } else {
        "finite-difference J"
    }
}

#[test]
fn rodas4_reaches_the_tolerance_on_the_test_set_with_either_jacobian() {
    // The bar: at least -log10(rtol) - 1 digits (scd; ROBER's mixed measure). Measured with
    // both Jacobians: 4.64 to 5.79 digits at 1e-4, 6.64 to 6.99 at 1e-6, 8.48 to 9.97 at 1e-8
    // (the table in `flpec_ode::test_set`).
    let mut failures = Vec::new();
    for analytic in [true, false] {
        for p in stiff_problems(analytic) {
            for rtol in [1e-4, 1e-6, 1e-8] {
                let (digits, st) = rodas4(&p, rtol);
                let bar = -rtol.log10() - 1.0;
                if digits < bar {
                    failures.push(format!(
                        "{} {} rtol {rtol:e}: {digits:.2} digits < {bar}",
                        p.name,
                        kind(analytic)
                    ));
                }
                // Few rejections (measured 0 to 17 per run), and no column left to rounding.
                if st.rejected_steps * 10 > st.steps || st.jacobian_columns_round_off > 0 {
                    failures.push(format!(
                        "{} {} rtol {rtol:e}: {st:?}",
                        p.name,
                        kind(analytic)
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn rodas5_reaches_the_tolerance_on_the_test_set_with_either_jacobian() {
    // Rodas4's accuracy bar: at least -log10(rtol) - 1 digits (measured 3.96 to 5.80 digits
    // at 1e-4, 6.56 to 7.29 at 1e-6, 7.84 to 8.96 at 1e-8: the Rodas5 rows of the table in
    // `flpec_ode::test_set`), and no column left to rounding. Rejections: at most one
    // attempt in ten (VDPOL rejects about as many attempts at its fast transitions as with
    // Rodas4, 15 to 36 per run, in 2 to 3 times fewer steps: measured 19 of 200 attempts
    // with finite differences at 1e-4, the most).
    let mut failures = Vec::new();
    for analytic in [true, false] {
        for p in stiff_problems(analytic) {
            for rtol in [1e-4, 1e-6, 1e-8] {
                let (digits, st) = solve(&p, Method::Rodas5, rtol);
                let bar = -rtol.log10() - 1.0;
                if digits < bar {
                    failures.push(format!(
                        "{} {} rtol {rtol:e}: {digits:.2} digits < {bar}",
                        p.name,
                        kind(analytic)
                    ));
                }
                let attempts = st.steps + st.rejected_steps;
                if st.rejected_steps * 10 > attempts || st.jacobian_columns_round_off > 0 {
                    failures.push(format!(
                        "{} {} rtol {rtol:e}: {st:?}",
                        p.name,
                        kind(analytic)
                    ));
                }
                // Autonomous: per attempt (one LU each) seven stage evaluations, per
                // accepted step one at its end (none here fails there), plus `f(t0)` and
                // the starting-step estimate; per finite-difference Jacobian one per column
                // and the widened ones.
                if analytic {
                    assert_eq!(
                        st.rhs_evaluations,
                        2 + 7 * st.lu_factorisations + st.steps,
                        "{st:?}"
                    );
                } else {
                    let n = p.y0.len() as u64;
                    assert_eq!(
                        st.rhs_evaluations,
                        2 + 7 * st.lu_factorisations
                            + st.steps
                            + n * st.jacobian_evaluations
                            + st.jacobian_columns_widened,
                        "{} {st:?}",
                        p.name
                    );
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn rodas5_takes_fewer_steps_than_rodas4_at_tight_tolerances() {
    // Order 5 against 4: at rtol 1e-8 (analytic Jacobian) fewer steps and fewer right-hand
    // sides on every problem. Measured: 791, 1621, 404, 139 steps against 2100, 5003, 995,
    // 294; 6354, 13234, 3266, 1114 right-hand sides against 12602, 30074, 5984, 1814. (Both
    // reach the accuracy bar; Rodas4 overshoots the tolerance further, 8.5 to 10 digits
    // against Rodas5's 7.8 to 9.)
    for p in stiff_problems(true) {
        let (d4, s4) = rodas4(&p, 1e-8);
        let (d5, s5) = solve(&p, Method::Rodas5, 1e-8);
        assert!(
            s5.steps < s4.steps && s5.rhs_evaluations < s4.rhs_evaluations,
            "{}: Rodas5 {d5:.2} digits in {s5:?}, Rodas4 {d4:.2} in {s4:?}",
            p.name,
        );
    }
}

#[test]
fn rober_with_finite_differences_is_within_one_and_a_half_digits_of_the_analytic_jacobian() {
    // The increment of the former rule, sqrt(eps) max(|y_j|, 1), dwarfed y2 ~ 1e-13 and gave
    // 1.5, 2.3 and 3.4 digits (against 5.8, 7.0, 9.4) with 9, 55 and 260 times the steps.
    // Measured now: 5.70, 6.92, 9.41 digits in 112, 323, 996 steps.
    let analytic = stiff_problems(true).remove(2);
    let fd = stiff_problems(false).remove(2);
    assert_eq!((analytic.name, fd.name), ("ROBER", "ROBER"));
    for rtol in [1e-4, 1e-6, 1e-8] {
        let (d_an, s_an) = rodas4(&analytic, rtol);
        let (d_fd, s_fd) = rodas4(&fd, rtol);
        assert!(
            (d_fd - d_an).abs() <= 1.5,
            "rtol {rtol:e}: {d_fd:.2} digits with finite differences, {d_an:.2} analytic"
        );
        assert!(
            s_fd.steps * 2 <= s_an.steps * 3,
            "rtol {rtol:e}: {} steps with finite differences, {} analytic",
            s_fd.steps,
            s_an.steps
        );
        // Per attempt (one LU each) five stage evaluations, per accepted step one at its
        // end, plus `f(t0)` and the starting-step estimate; per finite-difference Jacobian
        // one per column (3) and the widened ones.
        assert_eq!(
            s_an.rhs_evaluations,
            2 + 5 * s_an.lu_factorisations + s_an.steps
        );
        assert_eq!(
            s_fd.rhs_evaluations,
            2 + 5 * s_fd.lu_factorisations
                + s_fd.steps
                + 3 * s_fd.jacobian_evaluations
                + s_fd.jacobian_columns_widened,
            "rtol {rtol:e}: {s_fd:?}"
        );
    }
}

#[test]
fn dormand_prince_is_stability_bound_on_hires() {
    // Explicit: |h lambda| <~ 3.3 with lambda ~ -1e3 bounds the step, so the count hardly
    // depends on the tolerance (measured 10427, 10596, 11865 at 1e-4, 1e-6, 1e-8); the answer
    // is right where it finishes. Rodas4 takes 90 to 2100 steps.
    let p = stiff_problems(true).remove(0);
    assert_eq!(p.name, "HIRES");
    let mut steps = Vec::new();
    for rtol in [1e-4, 1e-8] {
        let o = options(&p, Method::DormandPrince5, rtol);
        let s = integrate(&*p.system, o, 0.0, &p.y0, p.t_end).unwrap();
        let digits = p.digits(s.y());
        assert!(digits >= -rtol.log10() - 1.0, "rtol {rtol:e}: {digits:.2}");
        steps.push(s.stats().steps);
        let (_, ro) = rodas4(&p, rtol);
        assert!(ro.steps * 4 < s.stats().steps, "{ro:?} vs {:?}", s.stats());
    }
    assert!(
        steps.iter().all(|&s| (9_000..14_000).contains(&s)) && steps[1] * 4 < steps[0] * 5,
        "{steps:?}"
    );
}

/// The analytic Jacobian of `sys` against central differences at `y`: the largest error
/// relative to its entry (or to 1e-6 of the largest entry of its row, for entries near zero). The test set's right-hand sides are at most
/// quadratic in each state, so central differences are exact but for rounding, and the
/// increment can be large.
fn jacobian_error(sys: &dyn System, y: &[f64], jac: &[f64]) -> f64 {
    let n = y.len();
    let mut worst = 0.0_f64;
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    let mut fd = vec![0.0; n * n];
    for j in 0..n {
        let h = 1e-2 * y[j].abs().max(1e-2);
        let (mut yp, mut ym) = (y.to_vec(), y.to_vec());
        yp[j] += h;
        ym[j] -= h;
        sys.derivatives(0.0, &yp, &mut fp).unwrap();
        sys.derivatives(0.0, &ym, &mut fm).unwrap();
        for i in 0..n {
            fd[i * n + j] = (fp[i] - fm[i]) / (yp[j] - ym[j]);
        }
    }
    for i in 0..n {
        let row = &jac[i * n..(i + 1) * n];
        let scale = row.iter().fold(1e-300_f64, |m, v| m.max(v.abs()));
        for j in 0..n {
            let size = row[j].abs().max(1e-6 * scale);
            worst = worst.max((row[j] - fd[i * n + j]).abs() / size);
        }
    }
    worst
}

#[test]
fn the_test_sets_analytic_jacobians_match_their_right_hand_sides() {
    // At the initial state, at the reference state and at a state with every component away
    // from zero (where every entry is exercised), then the same check on a Jacobian with one
    // entry wrong by 1 %, which it must reject.
    for p in stiff_problems(true) {
        let n = p.y0.len();
        let away: Vec<f64> = (0..n).map(|i| 1e-3 * (1.0 + i as f64)).collect();
        for y in [p.y0.clone(), p.reference.to_vec(), away] {
            let mut jac = vec![0.0; n * n];
            p.system.jacobian(0.0, &y, &mut jac).unwrap().unwrap();
            let error = jacobian_error(&*p.system, &y, &jac);
            assert!(error < 1e-6, "{}: {error:e} at {y:?}", p.name);
            let k = jac.iter().position(|v| *v != 0.0).unwrap();
            jac[k] *= 1.01;
            let error = jacobian_error(&*p.system, &y, &jac);
            assert!(error > 1e-3, "{}: a wrong entry passed ({error:e})", p.name);
        }
    }
}

/// `x' = v`, `v' = 1 - x` from rest at `x = 0`, with `atol` far below the state's size: at the
/// start `x` is below its absolute tolerance, and the increment `sqrt(eps) atol` changes
/// `v' ~ 1` by less than its rounding. A third state `z' = 0` that nothing depends on, held
/// at 0: its column is zero at any increment.
struct Released;

impl System for Released {
    fn dimension(&self) -> usize {
        3
    }
    fn state_name(&self, i: usize) -> &str {
        ["x", "v", "z"][i]
    }
    fn derivatives(&self, _t: f64, y: &[f64], f: &mut [f64]) -> Result<(), NonPhysical> {
        f[0] = y[1];
        f[1] = 1.0 - y[0];
        f[2] = 0.0;
        Ok(())
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

#[test]
fn a_column_below_the_rounding_is_widened_and_a_zero_column_is_not_a_warning() {
    let o = Options {
        method: Method::Rodas4,
        rtol: 1e-8,
        atol: 1e-14,
        ..Options::default()
    };
    let mut s = Solver::new(&Released, o.clone(), 0.0, &[0.0, 0.0, 0.0]).unwrap();
    s.set_stop_time(1.0).unwrap();
    // The first step's Jacobian: x, v and z all below their absolute tolerance.
    s.step(&Released).unwrap();
    let first = s.stats();
    assert_eq!(first.jacobian_evaluations, 1);
    // Widened: x's column (at sqrt(eps) atol = 1.5e-22, v' = 1 - x does not change) and z's
    // (zero at any increment, not a warning). Not v's: its increment follows the step's
    // change h |v'|, and x' = v changes by exactly that.
    assert_eq!(first.jacobian_columns_widened, 2, "{first:?}");
    assert_eq!(first.jacobian_columns_round_off, 0, "{first:?}");
    while s.step(&Released).unwrap() != flpec_ode::StepOutcome::StopTime {}
    let exact = |t: f64| [1.0 - t.cos(), t.sin(), 0.0];
    for (y, e) in s.y().iter().zip(exact(1.0)) {
        assert!((y - e).abs() < 1e-7, "{:?} vs {:?}", s.y(), exact(1.0));
    }
    assert_eq!(s.stats().jacobian_columns_round_off, 0, "{:?}", s.stats());
    // One fixed step of 0.5 from rest: its Jacobian is the one formed at x = 0. Measured
    // error 2.1e-5; with x's column left at zero (`dv'/dx = 0` instead of -1, the widening
    // switched off) 3.4e-4.
    let fixed = Options {
        fixed_step_s: Some(0.5),
        ..o
    };
    let s = crate::common::integrate(&Released, fixed, 0.0, &[0.0, 0.0, 0.0], 0.5).unwrap();
    let error = crate::common::max_abs_diff(s.y(), &exact(0.5));
    assert!(error < 1e-4, "{:?} vs {:?}: {error:e}", s.y(), exact(0.5));
}
