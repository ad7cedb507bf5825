//! The conformance suite: every method runs every reference problem. Each assertion compares
//! against an exact solution, a published reference, or a property of the event semantics
//! documented in the crate root. The standard stiff problems of the Test Set for IVP Solvers
//! (HIRES, VDPOL, ROBER, POLLU), with analytic and finite-difference Jacobians, are in
//! `conformance/test_set.rs`.

mod common;
#[path = "conformance/test_set.rs"]
mod test_set;

use common::*;
use flpec_ode::{
    Direction, LocatedEvent, Method, NonPhysical, OdeError, Options, Solver, Stats, StepOutcome,
    System,
};

fn options(method: Method, tol: f64) -> Options {
    Options {
        method,
        rtol: tol,
        atol: tol,
        ..Options::default()
    }
}

/// Run to `t_end`, collecting every located event as (time, events), resetting with the state
/// unchanged (or continuing without reset when `reset` is false).
fn collect_events<S: System>(
    sys: &S,
    solver: &mut Solver,
    t_end: f64,
    reset: bool,
) -> Vec<(f64, Vec<LocatedEvent>)> {
    solver.set_stop_time(t_end).unwrap();
    let mut events = Vec::new();
    loop {
        match solver.step(sys).unwrap() {
            StepOutcome::Stepped => {}
            StepOutcome::Event => {
                events.push((solver.t(), solver.located_events().to_vec()));
                if reset {
                    let (t, y) = (solver.t(), solver.y().to_vec());
                    solver.reset(sys, t, &y).unwrap();
                }
            }
            StepOutcome::StopTime => return events,
        }
    }
}

#[test]
fn global_error_falls_with_the_tolerance() {
    let decay = ExponentialDecay::standard();
    let osc = HarmonicOscillator {
        omega_rad_per_s: 1.0,
    };
    for method in Method::ALL {
        let mut last = (f64::INFINITY, f64::INFINITY);
        for tol in [1e-3, 1e-5, 1e-7, 1e-9] {
            let s = integrate(&decay, options(method, tol), 0.0, &[1.0; 3], 5.0).unwrap();
            let e_decay = max_abs_diff(s.y(), &decay.exact(5.0, &[1.0; 3]));
            let s = integrate(&osc, options(method, tol), 0.0, &[1.0, 0.0], 10.0).unwrap();
            let e_osc = max_abs_diff(s.y(), &osc.exact(10.0));
            // Tolerance proportionality: the global error stays within a small multiple of the
            // tolerance, and a 100x tighter tolerance buys at least a 10x smaller error.
            assert!(
                e_decay < 10.0 * tol && e_osc < 10.0 * tol,
                "{method} tol {tol:e}: errors {e_decay:e}, {e_osc:e}"
            );
            assert!(
                e_decay < last.0 / 10.0,
                "{method} tol {tol:e}: decay error {e_decay:e} after {:e}",
                last.0
            );
            assert!(
                e_osc < last.1 / 10.0,
                "{method} tol {tol:e}: oscillator error {e_osc:e} after {:e}",
                last.1
            );
            last = (e_decay, e_osc);
        }
    }
}

#[test]
fn fixed_step_order_of_convergence() {
    let osc = HarmonicOscillator {
        omega_rad_per_s: 1.0,
    };
    for method in Method::ALL {
        let p = f64::from(method.order());
        let errors = |n: usize| {
            let h = 2.0 / n as f64;
            let o = Options {
                method,
                fixed_step_s: Some(h),
                ..Options::default()
            };
            let forced = integrate(&ForcedDecay, o.clone(), 0.0, &[1.0], 2.0).unwrap();
            let s = integrate(&osc, o, 0.0, &[1.0, 0.0], 2.0).unwrap();
            assert_eq!(s.stats().steps, n as u64);
            assert_eq!(s.stats().rejected_steps, 0);
            (
                (forced.y()[0] - ForcedDecay::exact(2.0, 1.0)).abs(),
                max_abs_diff(s.y(), &osc.exact(2.0)),
            )
        };
        // Rodas5 is measured with longer steps, where its truncation error dominates. On the
        // forced decay its error reaches the floor that the finite-difference df/dt sets
        // (error ~1e-8, entering each step as ~0.05 h^2 df/dt), ~5e-12, from 40 steps on
        // (with the exact df/dt its order stays 5.00 to 320 steps): h = 0.5 to 0.125,
        // measured 5.05 and 5.07. On the oscillator the round-off, 3e-14 at 160 steps:
        // h = 0.2 to 0.025, measured 4.95, 4.98, 4.99.
        let (forced_counts, osc_counts): (&[usize], &[usize]) = match method {
            Method::Rodas5 => (&[4, 8, 16], &[10, 20, 40, 80]),
            _ => (&[20, 40, 80, 160], &[20, 40, 80, 160]),
        };
        let forced: Vec<f64> = forced_counts.iter().map(|&n| errors(n).0).collect();
        for w in forced.windows(2) {
            let order_forced = (w[0] / w[1]).log2();
            assert!(
                (order_forced - p).abs() < 0.35,
                "{method}: observed order {order_forced} on the forced decay, expected {p}"
            );
        }
        let osc: Vec<f64> = osc_counts.iter().map(|&n| errors(n).1).collect();
        for w in osc.windows(2) {
            let order_osc = (w[0] / w[1]).log2();
            assert!(
                (order_osc - p).abs() < 0.1,
                "{method}: observed order {order_osc} on the oscillator, expected {p}"
            );
        }
    }
}

#[test]
fn dense_output_is_as_accurate_as_the_steps() {
    let osc = HarmonicOscillator {
        omega_rad_per_s: 1.0,
    };
    for method in Method::ALL {
        let mut s = Solver::new(&osc, options(method, 1e-9), 0.0, &[1.0, 0.0]).unwrap();
        s.set_stop_time(10.0).unwrap();
        let (mut err_inside, mut err_ends) = (0.0_f64, 0.0_f64);
        let mut out = [0.0; 2];
        loop {
            let outcome = s.step(&osc).unwrap();
            err_ends = err_ends.max(max_abs_diff(s.y(), &osc.exact(s.t())));
            let (a, b) = (s.last_step_start(), s.t());
            for j in 1..8 {
                let t = a + (b - a) * j as f64 / 8.0;
                s.interpolate(t, &mut out).unwrap();
                err_inside = err_inside.max(max_abs_diff(&out, &osc.exact(t)));
            }
            s.interpolate(b, &mut out).unwrap();
            assert_eq!(out, s.y(), "interpolation at t() is y() exactly");
            if outcome == StepOutcome::StopTime {
                break;
            }
        }
        assert!(
            err_inside < 2.0 * err_ends && err_ends < 1e-8,
            "{method}: dense output error {err_inside:e}, step ends {err_ends:e}"
        );
        let (a, b) = (s.last_step_start(), s.t());
        assert!(matches!(
            s.interpolate(b + 1e-9, &mut out),
            Err(OdeError::OutsideLastStep { .. })
        ));
        assert!(matches!(
            s.interpolate(a - 1e-9, &mut out),
            Err(OdeError::OutsideLastStep { .. })
        ));
    }
}

#[test]
fn dense_output_has_the_order_of_the_method() {
    // One fixed step of size h from the exact state: the interpolant's error inside the step
    // is O(h^(q + 1)) for a continuous extension of order q (the step's end is O(h^(p + 1)),
    // smaller), so halving h divides it by 2^(q + 1). Measured (h = 0.2, 0.1, 0.05): Rodas5
    // 4.90, 4.96 (oscillator) and 4.85, 4.93 (forced decay); Rodas4 3.88, 3.96 and 3.89,
    // 3.94; Dormand-Prince 5.05, 5.03 and 5.15, 5.08.
    let osc = HarmonicOscillator {
        omega_rad_per_s: 1.0,
    };
    let t0 = 0.3;
    for method in Method::ALL {
        let q = f64::from(method.dense_output_order());
        let inside = |h: f64| {
            let o = Options {
                method,
                fixed_step_s: Some(h),
                ..Options::default()
            };
            let mut errors = [0.0_f64; 2];
            let mut s = Solver::new(&osc, o.clone(), t0, &osc.exact(t0)).unwrap();
            s.set_stop_time(t0 + h).unwrap();
            assert_eq!(s.step(&osc).unwrap(), StepOutcome::StopTime);
            let mut f = Solver::new(&ForcedDecay, o, t0, &[ForcedDecay::exact(t0, 1.0)]).unwrap();
            f.set_stop_time(t0 + h).unwrap();
            assert_eq!(f.step(&ForcedDecay).unwrap(), StepOutcome::StopTime);
            let (mut out, mut out_f) = ([0.0; 2], [0.0; 1]);
            for j in 1..4 {
                let t = t0 + h * j as f64 / 4.0;
                s.interpolate(t, &mut out).unwrap();
                errors[0] = errors[0].max(max_abs_diff(&out, &osc.exact(t)));
                f.interpolate(t, &mut out_f).unwrap();
                errors[1] = errors[1].max((out_f[0] - ForcedDecay::exact(t, 1.0)).abs());
            }
            errors
        };
        let e: Vec<[f64; 2]> = [0.2, 0.1, 0.05].into_iter().map(inside).collect();
        for w in e.windows(2) {
            for (k, name) in ["oscillator", "forced decay"].into_iter().enumerate() {
                let observed = (w[0][k] / w[1][k]).log2();
                assert!(
                    (observed - (q + 1.0)).abs() < 0.25,
                    "{method} {name}: interpolation error falls as h^{observed}, expected h^{}",
                    q + 1.0
                );
            }
        }
    }
}

#[test]
fn stop_times_are_hit_bitwise_and_never_passed() {
    let osc = HarmonicOscillator {
        omega_rad_per_s: 1.0,
    };
    for method in Method::ALL {
        let mut s = Solver::new(&osc, Options::with_method(method), 0.0, &[1.0, 0.0]).unwrap();
        for k in 1..=30 {
            let t_stop = 0.1 * f64::from(k) + 1e-4 * f64::from(k * k);
            s.set_stop_time(t_stop).unwrap();
            loop {
                let outcome = s.step(&osc).unwrap();
                assert!(
                    s.t() <= t_stop,
                    "{method}: stepped to {} past the stop time {t_stop}",
                    s.t()
                );
                if outcome == StepOutcome::StopTime {
                    break;
                }
            }
            assert_eq!(s.t().to_bits(), t_stop.to_bits(), "{method}");
            assert_eq!(s.stop_time(), None);
        }
        assert!(matches!(
            s.set_stop_time(1.0),
            Err(OdeError::StopTimeInPast { .. })
        ));
        // A stop time at the current time: StopTime at once, without stepping.
        let steps = s.stats().steps;
        s.set_stop_time(s.t()).unwrap();
        assert_eq!(s.step(&osc).unwrap(), StepOutcome::StopTime);
        assert_eq!(s.stats().steps, steps);
    }
}

#[test]
fn bouncing_ball_impacts_match_the_closed_form() {
    for method in Method::ALL {
        let ball = Ball {
            direction: Direction::Falling,
        };
        let mut solver =
            Solver::new(&ball, Options::with_method(method), 0.0, &[1.0, 0.0]).unwrap();
        let impacts = bounce(&mut solver, &ball, 0.9, 10).unwrap();
        let exact = ball_impact_times(1.0, 0.9, 10);
        for (k, (t, e)) in impacts.iter().zip(&exact).enumerate() {
            let rel = ((t - e) / e).abs();
            assert!(
                rel < 1e-9,
                "{method}: impact {k} at {t}, exact {e}, relative error {rel:e}"
            );
        }
        assert_eq!(solver.stats().events, 10);
    }
}

#[test]
fn event_at_a_reset_does_not_fire_again() {
    for method in Method::ALL {
        // Direction Either: after the restitution reset the height sits at (or a rounding
        // below) zero and rises; a solver that re-armed it would report a rising crossing at
        // the reset instant. Every reported impact must be a genuine one, falling.
        let ball = Ball {
            direction: Direction::Either,
        };
        let mut solver =
            Solver::new(&ball, Options::with_method(method), 0.0, &[1.0, 0.0]).unwrap();
        let exact = ball_impact_times(1.0, 0.8, 8);
        let mut impacts = Vec::new();
        while impacts.len() < 8 {
            if solver.step(&ball).unwrap() == StepOutcome::Event {
                assert_eq!(
                    solver.located_events(),
                    &[LocatedEvent {
                        index: 0,
                        direction: Direction::Falling
                    }]
                );
                impacts.push(solver.t());
                let (t, y) = (solver.t(), solver.y().to_vec());
                assert!(
                    y[0] <= 0.0,
                    "{method}: the event point is on the changed side, height {}",
                    y[0]
                );
                solver.reset(&ball, t, &[y[0], -0.8 * y[1]]).unwrap();
            }
        }
        for (t, e) in impacts.iter().zip(&exact) {
            assert!(
                ((t - e) / e).abs() < 1e-9,
                "{method}: impact at {t}, exact {e}"
            );
        }
        // Starting exactly on the floor, moving up: no event at t = 0, the first at 2 v / g.
        let mut solver =
            Solver::new(&ball, Options::with_method(method), 0.0, &[0.0, 3.0]).unwrap();
        let events = collect_events(&ball, &mut solver, 1.0, true);
        assert_eq!(events.len(), 1, "{method}: {events:?}");
        assert!(
            (events[0].0 - 6.0 / G).abs() < 1e-12,
            "{method}: {events:?}"
        );
    }
}

#[test]
fn continuing_after_an_event_without_reset_does_not_refire() {
    for method in Method::ALL {
        let ramp = Ramp { level: 0.25 };
        let mut s = Solver::new(&ramp, Options::with_method(method), 0.0, &[0.0]).unwrap();
        let events = collect_events(&ramp, &mut s, 2.0, false);
        assert_eq!(events.len(), 1, "{method}: {events:?}");
        assert!((events[0].0 - 0.25).abs() < 1e-15, "{method}: {events:?}");
        assert_eq!(
            events[0].1,
            vec![LocatedEvent {
                index: 0,
                direction: Direction::Rising
            }]
        );
        assert_eq!(s.t(), 2.0);
        assert!((s.y()[0] - 2.0).abs() < 1e-14);
    }
}

#[test]
fn direction_filtering() {
    use std::f64::consts::PI;
    // Not Rodas5: on `y' = cos t` (a right-hand side of `t` alone) its embedded estimate is
    // zero to round-off, so its steps grow without bound and pass over the crossings (see
    // `rodas5_error_estimate_is_blind_to_a_right_hand_side_of_t_alone`).
    for method in [Method::DormandPrince5, Method::Rodas4] {
        for (direction, expected) in [
            (Direction::Rising, vec![2.0 * PI]),
            (Direction::Falling, vec![PI, 3.0 * PI]),
            (Direction::Either, vec![PI, 2.0 * PI, 3.0 * PI]),
        ] {
            let sine = Sine { direction };
            let mut s = Solver::new(&sine, options(method, 1e-10), 0.0, &[0.0]).unwrap();
            let events = collect_events(&sine, &mut s, 10.0, false);
            let times: Vec<f64> = events.iter().map(|e| e.0).collect();
            assert_eq!(
                times.len(),
                expected.len(),
                "{method} {direction:?}: {times:?}"
            );
            for ((t, located), e) in events.iter().zip(&expected) {
                assert!(
                    (t - e).abs() < 1e-8,
                    "{method} {direction:?}: event at {t}, expected {e}"
                );
                let actual = if (e / PI).round() as i64 % 2 == 0 {
                    Direction::Rising
                } else {
                    Direction::Falling
                };
                assert_eq!(
                    located,
                    &vec![LocatedEvent {
                        index: 0,
                        direction: actual
                    }]
                );
            }
        }
    }
}

/// `y' = cos t`: a right-hand side of `t` alone (`J = 0`), no events.
struct Cosine;

impl System for Cosine {
    fn dimension(&self) -> usize {
        1
    }
    fn state_name(&self, _i: usize) -> &str {
        "y"
    }
    fn derivatives(&self, t: f64, _y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
        dydt[0] = t.cos();
        Ok(())
    }
}

#[test]
fn rodas5_error_estimate_is_blind_to_a_right_hand_side_of_t_alone() {
    // A property of Di Marzo's coefficients, documented at `Method::Rodas5`: for `y' = g(t)`
    // the embedded solution weights `g(t + c_i h)` and `g'(t)` exactly as the solution does,
    // so the estimate `k8` is zero to round-off and the controller grows the step by its
    // largest factor every step. Measured at rtol 1e-10: 8 steps to t = 10 and an error of 0.34;
    // Rodas4 takes 958 steps, error 1.6e-11.
    let tol = 1e-10;
    let ro5 = integrate(&Cosine, options(Method::Rodas5, tol), 0.0, &[0.0], 10.0).unwrap();
    let ro4 = integrate(&Cosine, options(Method::Rodas4, tol), 0.0, &[0.0], 10.0).unwrap();
    let (e5, e4) = (
        (ro5.y()[0] - 10f64.sin()).abs(),
        (ro4.y()[0] - 10f64.sin()).abs(),
    );
    assert!(
        ro5.stats().steps < 20 && e5 > 1e-3,
        "Rodas5: {e5:e} in {:?}",
        ro5.stats()
    );
    assert!(e4 < 10.0 * tol, "Rodas4: {e4:e} in {:?}", ro4.stats());
}

#[test]
fn simultaneous_events_are_reported_together_in_index_order() {
    for method in Method::ALL {
        for reset in [true, false] {
            let mut s =
                Solver::new(&Coincident, Options::with_method(method), 0.0, &[1.0]).unwrap();
            let events = collect_events(&Coincident, &mut s, 1.5, reset);
            assert_eq!(events.len(), 2, "{method}: {events:?}");
            let (t, located) = &events[0];
            assert!((t - 2f64.ln()).abs() < 1e-6, "{method}: {t}");
            assert_eq!(
                located,
                &vec![
                    LocatedEvent {
                        index: 0,
                        direction: Direction::Rising
                    },
                    LocatedEvent {
                        index: 1,
                        direction: Direction::Falling
                    },
                    LocatedEvent {
                        index: 2,
                        direction: Direction::Rising
                    },
                ],
                "{method}"
            );
            let (t, located) = &events[1];
            assert!((t - 3f64.ln()).abs() < 1e-6, "{method}: {t}");
            assert_eq!(
                located,
                &vec![LocatedEvent {
                    index: 3,
                    direction: Direction::Rising
                }]
            );
        }
    }
}

#[test]
fn state_event_coinciding_with_the_stop_time_comes_first() {
    for method in Method::ALL {
        for level in [0.5, 0.3, 0.1, 1.0 / 3.0, 0.7, 2.9] {
            let ramp = Ramp { level };
            let mut s = Solver::new(&ramp, Options::with_method(method), 0.0, &[0.0]).unwrap();
            s.set_stop_time(level).unwrap();
            let mut outcome = s.step(&ramp).unwrap();
            while outcome == StepOutcome::Stepped {
                outcome = s.step(&ramp).unwrap();
            }
            assert_eq!(outcome, StepOutcome::Event, "{method} level {level}");
            assert_eq!(
                s.t().to_bits(),
                level.to_bits(),
                "{method} level {level}: event at {}",
                s.t()
            );
            let before = s.stats();
            assert_eq!(
                s.step(&ramp).unwrap(),
                StepOutcome::StopTime,
                "{method} level {level}"
            );
            assert_eq!(s.t().to_bits(), level.to_bits());
            assert_eq!(
                s.stats(),
                before,
                "{method}: StopTime must come without stepping"
            );
            // And the event does not fire again afterwards.
            s.set_stop_time(level + 1.0).unwrap();
            let mut outcome = s.step(&ramp).unwrap();
            while outcome == StepOutcome::Stepped {
                outcome = s.step(&ramp).unwrap();
            }
            assert_eq!(
                outcome,
                StepOutcome::StopTime,
                "{method} level {level}: fired again at {}",
                s.t()
            );
        }
    }
}

#[test]
fn zeno_ball_trips_the_chattering_guard() {
    for method in Method::ALL {
        let ball = Ball {
            direction: Direction::Falling,
        };
        let mut solver =
            Solver::new(&ball, Options::with_method(method), 0.0, &[1.0, 0.0]).unwrap();
        match bounce(&mut solver, &ball, 0.5, 10_000) {
            Err(err @ OdeError::Chattering { .. }) => {
                let message = err.to_string();
                assert!(
                    message.contains("floor contact") && !message.contains('\n'),
                    "{message}"
                );
                let OdeError::Chattering {
                    index, t, count, ..
                } = err
                else {
                    unreachable!()
                };
                assert_eq!(index, 0);
                assert_eq!(count, Options::default().chatter_max_events + 1);
                let zeno = 3.0 * (2.0 / G).sqrt();
                assert!(
                    t < zeno && zeno - t < 1e-3,
                    "{method}: guard at {t}, Zeno time {zeno}"
                );
            }
            other => panic!("{method}: expected chattering, got {other:?}"),
        }
    }
}

#[test]
fn stiff_robertson_rodas_agrees_with_the_reference_in_far_fewer_steps() {
    let mut steps = [0u64; Method::ALL.len()];
    for (k, method) in Method::ALL.into_iter().enumerate() {
        let o = Options {
            method,
            rtol: 1e-6,
            atol: 1e-10,
            ..Options::default()
        };
        let s = integrate(&Robertson, o, 0.0, &[1.0, 0.0, 0.0], 40.0).unwrap();
        for (i, (y, r)) in s.y().iter().zip(&ROBERTSON_T40).enumerate() {
            assert!(
                ((y - r) / r).abs() < 1e-5,
                "{method}: y{} = {y:e}, reference {r:e}",
                i + 1
            );
        }
        steps[k] = s.stats().steps;
    }
    // Measured: 34583 / 78 = 443 (Rodas4), 34583 / 43 = 804 (Rodas5). Dormand-Prince is
    // stability-bound (|h lambda| <~ 3.3 with lambda ~ -1e4), the Rosenbrock methods only
    // accuracy-bound.
    for (k, method) in Method::ALL.into_iter().enumerate().skip(1) {
        let ratio = steps[0] as f64 / steps[k] as f64;
        assert!(
            ratio > 100.0,
            "Dormand-Prince took {} steps, {method} {}: ratio {ratio}",
            steps[0],
            steps[k]
        );
    }
}

#[test]
fn statistics_snapshot() {
    // Pinned so that a change in cost shows in review. The oscillator's right-hand side is
    // linear (no libm), so the counts are deterministic. Update deliberately.
    let osc = HarmonicOscillator {
        omega_rad_per_s: 1.0,
    };
    let expect = [
        Stats {
            steps: 56,
            rejected_steps: 6,
            rhs_evaluations: 374,
            jacobian_evaluations: 0,
            lu_factorisations: 0,
            events: 0,
            jacobian_columns_widened: 0,
            jacobian_columns_round_off: 0,
        },
        Stats {
            steps: 95,
            rejected_steps: 3,
            // 2 at the start, 5 per attempt, 1 at the end of each accepted step.
            rhs_evaluations: 587,
            jacobian_evaluations: 95,
            lu_factorisations: 98,
            events: 0,
            jacobian_columns_widened: 0,
            jacobian_columns_round_off: 0,
        },
        Stats {
            steps: 49,
            rejected_steps: 0,
            rhs_evaluations: 394,
            jacobian_evaluations: 49,
            lu_factorisations: 49,
            events: 0,
            jacobian_columns_widened: 0,
            jacobian_columns_round_off: 0,
        },
    ];
    for (method, expected) in Method::ALL.into_iter().zip(expect) {
        let s = integrate(&osc, Options::with_method(method), 0.0, &[1.0, 0.0], 10.0).unwrap();
        assert_eq!(s.stats(), expected, "{method}");
    }
}

/// `y' = -y` that refuses negative trial states.
struct PositiveDecay;

impl System for PositiveDecay {
    fn dimension(&self) -> usize {
        1
    }
    fn state_name(&self, _i: usize) -> &str {
        "mass_kg"
    }
    fn derivatives(&self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
        if y[0] < 0.0 {
            return Err(NonPhysical {
                what: "mass < 0",
                state: Some(0),
                value: y[0],
            });
        }
        dydt[0] = -y[0];
        Ok(())
    }
}

#[test]
fn non_physical_trial_states_are_rejected_and_retried() {
    for method in Method::ALL {
        let o = Options {
            method,
            initial_step_s: Some(50.0),
            ..Options::default()
        };
        let s = integrate(&PositiveDecay, o, 0.0, &[1.0], 5.0).unwrap();
        assert!(
            s.stats().rejected_steps > 0,
            "{method}: the 50 s first step must be rejected"
        );
        assert!(
            (s.y()[0] - (-5f64).exp()).abs() < 1e-6,
            "{method}: {}",
            s.y()[0]
        );
        // At an accepted point it cannot be retried: an error naming the check.
        match Solver::new(&PositiveDecay, Options::with_method(method), 0.0, &[-1.0]) {
            Err(OdeError::NonPhysical { cause, during, .. }) => {
                assert_eq!(cause.what, "mass < 0");
                assert_eq!(during, "start");
            }
            other => panic!("{other:?}"),
        }
        // In fixed-step mode a rejection is an error.
        let o = Options {
            method,
            fixed_step_s: Some(50.0),
            ..Options::default()
        };
        assert!(matches!(
            integrate(&PositiveDecay, o, 0.0, &[1.0], 100.0),
            Err(OdeError::FixedStepFailed { .. })
        ));
    }
}

#[test]
fn reset_rolls_back_to_an_instant_inside_the_last_step() {
    let osc = HarmonicOscillator {
        omega_rad_per_s: 1.0,
    };
    for method in Method::ALL {
        let mut s = Solver::new(&osc, options(method, 1e-9), 0.0, &[1.0, 0.0]).unwrap();
        let mut y = [0.0; 2];
        for _ in 0..20 {
            s.step(&osc).unwrap();
            // Roll back to the middle of every step, as the run loop does at a sample instant.
            let t_mid = 0.5 * (s.last_step_start() + s.t());
            s.interpolate(t_mid, &mut y).unwrap();
            s.reset(&osc, t_mid, &y).unwrap();
            assert_eq!(s.t(), t_mid);
            assert_eq!(s.last_step_start(), t_mid);
        }
        assert!(max_abs_diff(s.y(), &osc.exact(s.t())) < 1e-8, "{method}");
        let t = s.t();
        assert!(matches!(
            s.reset(&osc, t - 1e-3, &y),
            Err(OdeError::OutsideLastStep { .. })
        ));
        s.set_stop_time(t + 1.0).unwrap();
        assert!(matches!(
            s.reset(&osc, t + 2.0, &y),
            Err(OdeError::StopTimeInPast { .. })
        ));
    }
}

/// The oscillator without its analytic Jacobian.
struct OscillatorFd(HarmonicOscillator);

impl System for OscillatorFd {
    fn dimension(&self) -> usize {
        2
    }
    fn state_name(&self, i: usize) -> &str {
        self.0.state_name(i)
    }
    fn derivatives(&self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
        self.0.derivatives(t, y, dydt)
    }
}

#[test]
fn finite_difference_and_analytic_jacobians_agree() {
    let analytic = HarmonicOscillator {
        omega_rad_per_s: 2.0,
    };
    let fd = OscillatorFd(HarmonicOscillator {
        omega_rad_per_s: 2.0,
    });
    let o = options(Method::Rodas4, 1e-8);
    let a = integrate(&analytic, o.clone(), 0.0, &[1.0, 0.0], 5.0).unwrap();
    let f = integrate(&fd, o, 0.0, &[1.0, 0.0], 5.0).unwrap();
    assert!(max_abs_diff(a.y(), f.y()) < 1e-9);
    assert!(max_abs_diff(a.y(), &analytic.exact(5.0)) < 1e-7);
    // The finite-difference Jacobian costs n + 1 (non-autonomous: df/dt) extra evaluations.
    let (sa, sf) = (a.stats(), f.stats());
    assert_eq!(
        sf.rhs_evaluations - sa.rhs_evaluations,
        3 * sf.jacobian_evaluations,
        "{sa:?} {sf:?}"
    );
}

#[test]
fn options_are_validated_with_the_field_and_range() {
    let cases: Vec<(Options, &str)> = vec![
        (
            Options {
                rtol: -1e-6,
                ..Options::default()
            },
            "rtol",
        ),
        (
            Options {
                rtol: 0.0,
                atol: 0.0,
                ..Options::default()
            },
            "atol",
        ),
        (
            Options {
                atol: f64::NAN,
                ..Options::default()
            },
            "atol",
        ),
        (
            Options {
                max_step_s: 0.0,
                ..Options::default()
            },
            "max_step_s",
        ),
        (
            Options {
                min_step_s: -1.0,
                ..Options::default()
            },
            "min_step_s",
        ),
        (
            Options {
                initial_step_s: Some(0.0),
                ..Options::default()
            },
            "initial_step_s",
        ),
        (
            Options {
                max_rejections_in_a_row: 0,
                ..Options::default()
            },
            "max_rejections_in_a_row",
        ),
        (
            Options {
                chatter_max_events: 0,
                ..Options::default()
            },
            "chatter_max_events",
        ),
        (
            Options {
                chatter_window_s: f64::INFINITY,
                ..Options::default()
            },
            "chatter_window_s",
        ),
        (
            Options {
                fixed_step_s: Some(-1.0),
                ..Options::default()
            },
            "fixed_step_s",
        ),
    ];
    for (o, field) in cases {
        match o.validate() {
            Err(e @ OdeError::InvalidOption { .. }) => {
                let OdeError::InvalidOption { field: f, .. } = &e else {
                    unreachable!()
                };
                assert_eq!(*f, field);
                assert!(e.to_string().contains("allowed"), "{e}");
            }
            other => panic!("{field}: {other:?}"),
        }
    }
    assert!(Options::default().validate().is_ok());
    for m in Method::ALL {
        assert_eq!(Method::from_name(m.name()), Some(m));
        assert_eq!(m.name().parse::<Method>().unwrap(), m);
    }
    assert!("rk4".parse::<Method>().is_err());
}

/// A right-hand side that produces NaN.
struct Broken;

impl System for Broken {
    fn dimension(&self) -> usize {
        2
    }
    fn state_name(&self, i: usize) -> &str {
        ["ok_state", "pc_pa"][i]
    }
    fn derivatives(&self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), NonPhysical> {
        dydt[0] = 1.0;
        dydt[1] = (y[0] - 1.0).sqrt(); // NaN below 1
        Ok(())
    }
}

#[test]
fn non_finite_derivatives_are_named() {
    for method in Method::ALL {
        match Solver::new(&Broken, Options::with_method(method), 0.0, &[0.0, 0.0]) {
            Err(e @ OdeError::NonFinite { .. }) => {
                let s = e.to_string();
                assert!(
                    s.contains("pc_pa") && s.contains("derivative") && !s.contains('\n'),
                    "{s}"
                );
            }
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn stiff_hybrid_chain_methods_and_jacobians_agree() {
    // The engine-shaped benchmark problem: 25 states, eigenvalues up to ~1e5 1/s, events every
    // few ms, end-stop bounces applied through resets, 10 kHz stop times.
    let fd = DeadVolumeChain::standard();
    let analytic = DeadVolumeChain {
        analytic_jacobian: true,
        ..DeadVolumeChain::standard()
    };
    let (dp5, events_dp5) = run_chain(&fd, Method::DormandPrince5, 0.05, Some(1e-4)).unwrap();
    let (ro_fd, events_fd) = run_chain(&fd, Method::Rodas4, 0.05, Some(1e-4)).unwrap();
    let (ro_an, events_an) = run_chain(&analytic, Method::Rodas4, 0.05, Some(1e-4)).unwrap();
    assert!(events_dp5 >= 10, "{events_dp5} events");
    assert_eq!(events_dp5, events_fd);
    assert_eq!(events_fd, events_an);
    assert!(
        max_abs_diff(dp5.y(), ro_fd.y()) < 1e-4,
        "{:?} vs {:?}",
        dp5.y(),
        ro_fd.y()
    );
    assert!(
        max_abs_diff(ro_an.y(), ro_fd.y()) < 1e-5,
        "{:?} vs {:?}",
        ro_an.y(),
        ro_fd.y()
    );
    // The analytic Jacobian saves the n = 25 evaluations per Jacobian.
    let (a, f) = (ro_an.stats(), ro_fd.stats());
    assert!(a.rhs_evaluations * 3 < f.rhs_evaluations, "{a:?} vs {f:?}");
}
