//! The conformance suite: every method runs every reference problem.

mod common;

use common::*;
use flpec_ode::{Direction, Method, OdeError, Options, Solver, StepOutcome};

#[test]
fn bouncing_ball_impacts_match_the_closed_form() {
    for method in Method::ALL {
        let ball = Ball { direction: Direction::Falling };
        let mut solver = Solver::new(&ball, Options::with_method(method), 0.0, &[1.0, 0.0]).unwrap();
        let impacts = bounce(&mut solver, &ball, 0.9, 10).unwrap();
        let exact = ball_impact_times(1.0, 0.9, 10);
        for (k, (t, e)) in impacts.iter().zip(&exact).enumerate() {
            let rel = ((t - e) / e).abs();
            assert!(rel < 1e-9, "{method}: impact {k} at {t}, exact {e}, relative error {rel:e}");
        }
    }
}

#[test]
fn zeno_ball_trips_the_chattering_guard() {
    for method in Method::ALL {
        let ball = Ball { direction: Direction::Falling };
        let mut solver = Solver::new(&ball, Options::with_method(method), 0.0, &[1.0, 0.0]).unwrap();
        match bounce(&mut solver, &ball, 0.5, 10_000) {
            Err(OdeError::Chattering { name, t, count, .. }) => {
                assert_eq!(name, "floor contact");
                assert_eq!(count, Options::default().chatter_max_events + 1);
                let zeno = 3.0 * (2.0 / G).sqrt();
                assert!(t < zeno && zeno - t < 1e-3, "{method}: guard at {t}, Zeno time {zeno}");
            }
            other => panic!("{method}: expected chattering, got {other:?}"),
        }
    }
}
