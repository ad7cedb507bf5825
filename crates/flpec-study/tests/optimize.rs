//! `optimize` on test functions with known optima.

mod common;

use flpec_study::optimize::OptimizeOptions;
use flpec_study::{optimize, Constraint, OptimizeSpec, Sense, Variable};

fn spec(ranges: &[&str], metric: &str, sense: Sense, budget: usize) -> OptimizeSpec {
    OptimizeSpec {
        variables: ranges
            .iter()
            .map(|r| Variable::from_flag(r).unwrap())
            .collect(),
        metric: metric.into(),
        sense,
        constraints: Vec::new(),
        budget,
        starts: 2,
        seed: 1,
        base: None,
        cost_tolerance: 1e-14,
    }
}

#[test]
fn finds_the_rosenbrock_minimum() {
    let m = common::model(|x: &[f64]| {
        Some((1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2))
    });
    let s = spec(&["a=-2:2", "b=-2:2"], "y", Sense::Minimize, 1201);
    let r = optimize(&s, &m, &OptimizeOptions::default()).unwrap();
    let b = &r.best.values;
    assert!(
        (b[0] - 1.0).abs() < 1e-2 && (b[1] - 1.0).abs() < 2e-2,
        "best at {b:?}"
    );
    assert!(r.best.objective.unwrap() < 1e-4);
    assert!(r.history.len() <= 1201);
    assert!(r.improvement().unwrap() < 0.0);
}

#[test]
fn respects_a_constraint_at_the_optimum() {
    // Maximise -(a-2)^2 - (b-1)^2 with a + b <= 2: the optimum is on the line, at (1.5, 0.5).
    struct Two;
    impl flpec_study::Model for Two {
        fn metrics(&self) -> &[String] {
            static NAMES: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
            NAMES.get_or_init(|| vec!["y".into(), "sum".into()])
        }
        fn evaluate(&self, p: &flpec_study::Point) -> flpec_study::Evaluation {
            let (a, b) = (p.values[0], p.values[1]);
            flpec_study::Evaluation::ok(vec![
                Some(-(a - 2.0).powi(2) - (b - 1.0).powi(2)),
                Some(a + b),
            ])
        }
    }
    let mut s = spec(&["a=0:3", "b=0:3"], "y", Sense::Maximize, 801);
    s.constraints = vec![Constraint::parse("sum<=2").unwrap()];
    let r = optimize(&s, &Two, &OptimizeOptions::default()).unwrap();
    let b = &r.best.values;
    assert!(r.best.feasible());
    assert!(
        (b[0] - 1.5).abs() < 0.03 && (b[1] - 0.5).abs() < 0.03,
        "best at {b:?}"
    );
}

#[test]
fn refuses_unknown_metrics_and_small_budgets() {
    let m = common::model(|x: &[f64]| Some(x[0]));
    let s = spec(&["a=0:1"], "nope", Sense::Minimize, 50);
    let e = optimize(&s, &m, &OptimizeOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("nope"), "{e}");
    let s = spec(&["a=0:1"], "y", Sense::Minimize, 3);
    let e = optimize(&s, &m, &OptimizeOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("--budget 3") && e.contains("at least"), "{e}");
    let mut s = spec(&["a=0:1"], "y", Sense::Minimize, 50);
    s.constraints = vec![Constraint::parse("zz>=1").unwrap()];
    let e = optimize(&s, &m, &OptimizeOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("zz"), "{e}");
}

#[test]
fn same_result_on_one_and_two_threads() {
    let m = common::model(|x: &[f64]| Some((x[0] - 0.3).powi(2) + (x[1] + 0.2).powi(2)));
    let s = spec(&["a=-1:1", "b=-1:1"], "y", Sense::Minimize, 81);
    let one = optimize(
        &s,
        &m,
        &OptimizeOptions {
            jobs: 1,
            ..OptimizeOptions::default()
        },
    )
    .unwrap();
    let two = optimize(
        &s,
        &m,
        &OptimizeOptions {
            jobs: 2,
            ..OptimizeOptions::default()
        },
    )
    .unwrap();
    assert_eq!(one.history, two.history);
}

/// Keeps the evaluations it is shown; fails at the `fail_at`-th.
struct Watch {
    seen: std::sync::Mutex<Vec<flpec_study::Evaluated>>,
    fail_at: usize,
}

impl flpec_study::OptimizeObserver for Watch {
    fn evaluation(
        &self,
        e: &flpec_study::Evaluated,
        done: usize,
        budget: usize,
    ) -> Result<(), flpec_study::StudyError> {
        let mut seen = self.seen.lock().unwrap();
        seen.push(e.clone());
        assert!(done <= budget);
        if seen.len() == self.fail_at {
            return Err(flpec_study::StudyError::bad("disk full"));
        }
        Ok(())
    }
}

#[test]
fn the_observer_sees_every_evaluation_and_its_error_stops_every_start() {
    let m = common::model(|x: &[f64]| Some((x[0] - 0.3).powi(2) + (x[1] + 0.2).powi(2)));
    let s = spec(&["a=-1:1", "b=-1:1"], "y", Sense::Minimize, 81);
    let watch = Watch {
        seen: Default::default(),
        fail_at: usize::MAX,
    };
    let r = optimize(
        &s,
        &m,
        &OptimizeOptions {
            jobs: 2,
            observer: Some(&watch),
            ..OptimizeOptions::default()
        },
    )
    .unwrap();
    let seen = watch.seen.into_inner().unwrap();
    // The base point once (it is also start 0's first vertex in the history), then every
    // evaluation of every start.
    assert_eq!(seen.len(), r.history.len());
    assert_eq!(seen[0], r.base);
    for e in &r.history {
        assert!(seen
            .iter()
            .any(|o| o.values == e.values && o.cost == e.cost));
    }
    let failing = Watch {
        seen: Default::default(),
        fail_at: 5,
    };
    let e = optimize(
        &s,
        &m,
        &OptimizeOptions {
            jobs: 1,
            observer: Some(&failing),
            ..OptimizeOptions::default()
        },
    )
    .err()
    .unwrap()
    .to_string();
    assert_eq!(e, "disk full");
    // Each start may finish the evaluation it had begun, no more.
    assert!(failing.seen.into_inner().unwrap().len() <= 5 + s.starts);
}
