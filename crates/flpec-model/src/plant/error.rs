//! Why the plant could not start or could not advance, in words: a failure names the quantity
//! that went non-physical and the component it belongs to ([`crate::engine::words`]), with the
//! scenario sections that govern that component, and keeps the internal state name and the
//! integrator's own report in parentheses for experts.

use flpec_ode::{NonFiniteQuantity, NonPhysical, OdeError, RejectionCause};

use crate::{Engine, ModelError};

/// The errors of [`super::Plant`]; every one raised while running names the time.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum PlantError {
    /// The parameters were refused.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The integrator refused its settings or the initial state.
    #[error("cannot start the integrator: {0}")]
    Start(OdeError),
    /// The integrator could not proceed while advancing: e.g. "at t = 0.176134 s the solver
    /// could not proceed: the combustion chamber's gas mass (m_c) fell to zero or below (value
    /// -2.1e-13); the combustion chamber is governed by `[combustion_chamber]`, ... (state mc_kg;
    /// the step size shrank to 2.2e-16 s, below the minimum 6.3e-16 s)".
    #[error("at t = {t_s:.6} s the solver could not proceed: {what} ({detail})")]
    Solver {
        /// When \[s\].
        t_s: f64,
        /// What went wrong, in words: the quantity, its component, the sections governing it.
        what: String,
        /// For experts: the state's internal name and what the integrator tried.
        detail: String,
        /// The integrator's own report (boxed: it is large, and the error path is rare).
        error: Box<OdeError>,
    },
    /// A state the plant reached cannot be evaluated (a volume emptied, a temperature <= 0).
    #[error("at t = {t_s:.6} s the state became non-physical: {what}")]
    NonPhysical {
        /// When \[s\].
        t_s: f64,
        /// What, in words.
        what: String,
    },
    /// The run's budget ([`super::Budget`]) is spent.
    #[error("at t = {t_s:.9} s: stopped: {what}")]
    Budget {
        /// When \[s\].
        t_s: f64,
        /// Which limit, with its value.
        what: String,
    },
    /// [`super::Plant::advance_to`] was asked for a time before the plant's, or past its
    /// horizon, or not finite.
    #[error("cannot advance to t = {to_s:e} s: the plant is at t = {t_s:e} s with horizon {horizon_s:e} s")]
    BadTime {
        /// The time asked for \[s\].
        to_s: f64,
        /// The plant's time \[s\].
        t_s: f64,
        /// The horizon \[s\].
        horizon_s: f64,
    },
}

impl PlantError {
    /// A state of `engine` at `t_s` that the model could not evaluate.
    pub(crate) fn non_physical(engine: &Engine, t_s: f64, e: NonPhysical) -> PlantError {
        let (what, name) = non_physical_words(engine, &e);
        PlantError::NonPhysical {
            t_s,
            what: match name {
                Some(n) => format!("{what} (state {n})"),
                None => what,
            },
        }
    }

    /// The integrator's error `e` while advancing `engine`, in words (`t_s`: the time if the
    /// error carries none).
    pub(crate) fn solver(engine: &Engine, t_s: f64, e: OdeError) -> PlantError {
        let (t, what, detail) = explain(engine, &e);
        PlantError::Solver {
            t_s: t.unwrap_or(t_s),
            what,
            detail,
            error: Box::new(e),
        }
    }
}

/// The sections governing the component of state `i`, as a clause to append.
fn governed(engine: &Engine, i: Option<usize>) -> String {
    i.and_then(|i| engine.layout().quantities.get(i))
        .map(|q| {
            format!(
                "; {} is governed by {}",
                q.component.name, q.component.sections
            )
        })
        .unwrap_or_default()
}

/// The model's report in words with its value and the sections to look at, and the state's
/// internal name.
fn non_physical_words(engine: &Engine, e: &NonPhysical) -> (String, Option<&'static str>) {
    let name = e.state.and_then(|i| engine.layout().names.get(i).copied());
    (
        format!(
            "{} (value {}){}",
            e.what,
            compact(e.value),
            governed(engine, e.state)
        ),
        name,
    )
}

/// A number in few characters: `-2.1e-13`, `0.5`, `inf`.
fn compact(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-3..1e4).contains(&v.abs()) {
        format!("{}", (v * 1e4).round() / 1e4)
    } else {
        format!("{v:.1e}")
    }
}

/// `(time, what in words, detail for experts)` of an integrator error.
fn explain(engine: &Engine, e: &OdeError) -> (Option<f64>, String, String) {
    let l = engine.layout();
    let name = |i: usize| l.names.get(i).copied().unwrap_or("?");
    let state = |i: usize| {
        l.quantities
            .get(i)
            .map_or_else(|| format!("state {i}"), |q| q.to_string())
    };
    // The words of a rejection, the state at fault and its name.
    let rejection = |cause: &RejectionCause| -> (String, String) {
        match cause {
            RejectionCause::ErrorTest { error_norm } => (
                "the solution changed faster than the smallest allowed step size could follow \
                 within the tolerances (simulation.rtol, simulation.atol, simulation.min_step_s)"
                    .into(),
                format!("error test, norm {error_norm:.1e}"),
            ),
            RejectionCause::NonPhysical(np) => {
                let (what, n) = non_physical_words(engine, np);
                (
                    what,
                    n.map_or("trial state".into(), |n| format!("state {n}")),
                )
            }
            RejectionCause::NonFinite { index, name: n } => (
                format!(
                    "{} became non-finite{}",
                    state(*index),
                    governed(engine, Some(*index))
                ),
                format!("state {n}"),
            ),
            RejectionCause::SingularMatrix => (
                "the solver's linear system became singular (the design's dynamics are \
                 degenerate at this state)"
                    .into(),
                "singular iteration matrix".into(),
            ),
        }
    };
    match e {
        OdeError::NonFinite {
            t,
            quantity,
            index,
            name: n,
            ..
        } => {
            let (what, detail) = match *quantity {
                NonFiniteQuantity::State => (
                    format!(
                        "{} became non-finite{}",
                        state(*index),
                        governed(engine, Some(*index))
                    ),
                    format!("state {n}"),
                ),
                NonFiniteQuantity::Derivative => (
                    format!(
                        "the rate of change of {} became non-finite{}",
                        state(*index),
                        governed(engine, Some(*index))
                    ),
                    format!("derivative of state {n}"),
                ),
                NonFiniteQuantity::EventFunction => match engine.event_quantity(*index) {
                    Some(q) => (
                        format!(
                            "the distance of {} to its {} became non-finite; {} is governed by {}",
                            q.component.name, q.what, q.component.name, q.component.sections
                        ),
                        format!("event function {n}"),
                    ),
                    None => (
                        format!("event function {index} became non-finite"),
                        format!("event function {n}"),
                    ),
                },
                NonFiniteQuantity::JacobianEntry => {
                    let dim = l.dimension.max(1);
                    let (row, col) = (index / dim, index % dim);
                    (
                        format!(
                            "the sensitivity of the rate of change of {} to {} became non-finite{}",
                            state(row),
                            state(col),
                            governed(engine, Some(row))
                        ),
                        format!("Jacobian entry d({})/d({})", name(row), name(col)),
                    )
                }
                NonFiniteQuantity::TimeDerivative => (
                    format!(
                        "the explicit time derivative of the rate of change of {} became \
                         non-finite{}",
                        state(*index),
                        governed(engine, Some(*index))
                    ),
                    format!("df/dt of state {n}"),
                ),
            };
            (Some(*t), what, detail)
        }
        OdeError::NonPhysical {
            t, during, cause, ..
        } => {
            let (what, n) = non_physical_words(engine, cause);
            let detail = match n {
                Some(n) => format!("state {n}, during {during}"),
                None => format!("during {during}"),
            };
            (Some(*t), what, detail)
        }
        OdeError::StepSizeUnderflow {
            t,
            h,
            min_step,
            cause,
        } => {
            let (what, d) = rejection(cause);
            (
                Some(*t),
                what,
                format!(
                    "{d}; the step size shrank to {h:.1e} s, below the minimum {min_step:.1e} s"
                ),
            )
        }
        OdeError::TooManyRejections { t, h, count, cause } => {
            let (what, d) = rejection(cause);
            (
                Some(*t),
                what,
                format!("{d}; {count} steps rejected in a row, the last of {h:.1e} s"),
            )
        }
        OdeError::FixedStepFailed { t, h, cause } => {
            let (what, d) = rejection(cause);
            (
                Some(*t),
                what,
                format!("{d}; the fixed step of {h:.1e} s failed"),
            )
        }
        OdeError::Chattering {
            index,
            name: n,
            t,
            count,
            window_s,
            ..
        } => {
            let what = match engine.event_quantity(*index) {
                Some(q) => format!(
                    "{} chattered: it met its {} {count} times within {window_s} s; {} is governed by {}",
                    q.component.name, q.what, q.component.name, q.component.sections
                ),
                None => format!("event {index} fired {count} times within {window_s} s"),
            };
            (Some(*t), what, format!("event {n}"))
        }
        other => (
            None,
            "the plant's stepping failed (an internal error: please report it with the scenario)"
                .into(),
            other.to_string(),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Configuration, PlantParams};
    use flpec_ode::System;

    fn device_with_reservoir() -> Engine {
        let mut p = PlantParams::default();
        p.reservoir.volume_m3 = 1e-3;
        let e = Engine::new(p, Configuration::Device).unwrap();
        assert!(e.layout().reservoir.is_some(), "every state present");
        e
    }

    fn message(engine: &Engine, e: OdeError) -> String {
        let m = PlantError::solver(engine, 0.5, e).to_string();
        assert!(m.starts_with("at t = 0.2"), "{m}");
        assert!(m.contains("the solver could not proceed: the "), "{m}");
        assert_eq!(m.lines().count(), 1, "{m}");
        assert!(!m.contains("state ?") && !m.contains("state 0 "), "{m}");
        m
    }

    #[test]
    fn every_state_is_named_in_words_with_its_part_and_its_internal_name() {
        let engine = device_with_reservoir();
        let l = engine.layout();
        for i in 0..l.dimension {
            let q = l.quantities[i];
            for quantity in [
                NonFiniteQuantity::State,
                NonFiniteQuantity::Derivative,
                NonFiniteQuantity::TimeDerivative,
            ] {
                let m = message(
                    &engine,
                    OdeError::NonFinite {
                        t: 0.25,
                        h: 1e-6,
                        quantity,
                        index: i,
                        name: engine.state_name(i).into(),
                    },
                );
                assert!(m.contains(&format!("{q} became non-finite")), "{m}");
                assert!(m.contains(q.component.sections), "{m}");
                assert!(m.contains(&format!("state {})", l.names[i])), "{m}");
            }
            // A trial step's rejection names the same.
            let m = message(
                &engine,
                OdeError::StepSizeUnderflow {
                    t: 0.25,
                    h: 1e-17,
                    min_step: 1e-15,
                    cause: RejectionCause::NonFinite {
                        index: i,
                        name: l.names[i].into(),
                    },
                },
            );
            assert!(m.contains(&q.to_string()) && m.contains(l.names[i]), "{m}");
            assert!(m.contains("below the minimum 1.0e-15 s"), "{m}");
        }
        // A Jacobian entry names both states.
        let (row, col) = (l.piston.unwrap() + 1, l.e.unwrap());
        let m = message(
            &engine,
            OdeError::NonFinite {
                t: 0.25,
                h: 1e-6,
                quantity: NonFiniteQuantity::JacobianEntry,
                index: row * l.dimension + col,
                name: String::new(),
            },
        );
        assert!(m.contains("the liquid piston's volume rate"), "{m}");
        assert!(m.contains("to the expansion chamber's gas mass"), "{m}");
        assert!(m.contains("d(ve_dot_m3_per_s)/d(me_kg)"), "{m}");
    }

    #[test]
    fn every_event_function_and_the_model_checks_are_named_in_words() {
        let mut engine = device_with_reservoir();
        for i in 0..engine.event_count() {
            let q = engine.event_quantity(i).unwrap();
            let m = message(
                &engine,
                OdeError::Chattering {
                    index: i,
                    name: engine.event_name(i).into(),
                    t: 0.25,
                    h: 1e-6,
                    count: 21,
                    window_s: 1e-3,
                },
            );
            assert!(
                m.contains(&format!("{} chattered", q.component.name)),
                "{m}"
            );
            assert!(
                m.contains(q.what) && m.contains(engine.event_name(i)),
                "{m}"
            );
        }
        // The model's own check: an emptied expansion chamber, through the integrator.
        let mut y = engine.initial_state();
        let e = engine.layout().e;
        y[e.unwrap()] = -1e-9;
        let cause = engine.evaluate(&y).unwrap_err();
        assert_eq!(cause.state, e);
        let m = message(
            &engine,
            OdeError::TooManyRejections {
                t: 0.25,
                h: 1e-9,
                count: 50,
                cause: RejectionCause::NonPhysical(cause),
            },
        );
        assert!(
            m.contains("the expansion chamber's gas mass (m_e) fell to zero or below (value -1.0e-9); the expansion chamber is governed by [piston]"),
            "{m}"
        );
        assert!(m.contains("(state me_kg; 50 steps rejected"), "{m}");
        // An error that is the plant's own fault says so.
        let m = PlantError::solver(
            &engine,
            0.5,
            OdeError::OutsideLastStep {
                t: 0.4,
                from: 0.45,
                to: 0.5,
            },
        )
        .to_string();
        assert!(
            m.starts_with("at t = 0.500000 s") && m.contains("internal error"),
            "{m}"
        );
    }

    #[test]
    fn a_plant_that_cannot_start_says_why_in_the_same_words() {
        use crate::plant::Plant;
        let make = || Engine::new(PlantParams::default(), Configuration::Device).unwrap();
        let refusal = |engine: Engine, y: Vec<f64>| {
            Plant::from_state(engine, y, flpec_ode::Options::default())
                .err()
                .unwrap()
                .to_string()
        };
        let mut engine = make();
        let l = engine.layout().clone();
        let mut y = engine.initial_state();
        y[l.e.unwrap()] = 0.0;
        let m = refusal(engine, y);
        assert!(
            m.starts_with("at t = 0.000000 s the state became non-physical"),
            "{m}"
        );
        assert!(
            m.contains("the expansion chamber's gas mass (m_e) fell to zero or below"),
            "{m}"
        );
        assert!(m.ends_with("(state me_kg)"), "{m}");
        let mut engine = make();
        let mut y = engine.initial_state();
        y[l.piston.unwrap() + 1] = f64::INFINITY;
        let m = refusal(engine, y);
        assert!(
            m.contains("the liquid piston's volume rate (expansion chamber volume rate V_e', m^3/s) became non-finite; the liquid piston is governed by [piston] (state ve_dot_m3_per_s)"),
            "{m}"
        );
    }
}
