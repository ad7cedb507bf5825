//! Optimisation: maximise or minimise one metric over chosen keys within bounds, subject to
//! constraints on other metrics.
//!
//! The method is argmin's Nelder-Mead simplex (derivative-free, so it copes with the
//! engine's metrics, which step where a cycle starts or stops pumping), run from several
//! starts in parallel (one start per rayon task; a simplex is sequential by nature). Start 0
//! begins at the base scenario's values of the keys, the others at scrambled Sobol points of
//! the box. Each start gets an equal share of the evaluation budget.
//!
//! The simplex moves in the unit box (`[0, 1]` per key, through the key's linear or log
//! scale). What it minimises, in order of badness:
//! - a vertex outside the box: `1e18 (1 + distance)`, not evaluated;
//! - a failed run, or one without the metric: `1e15`;
//! - a run that violates a constraint: `1e12 (1 + sum of relative violations)`;
//! - otherwise the metric (negated to maximise).
//!
//! So every feasible point beats every infeasible one as long as the metric's magnitude stays
//! below 1e12, true of every engine metric in SI units.
//!
//! This module computes; it writes nothing. An [`OptimizeObserver`] sees each evaluation as
//! it is made; the files are the writing layer's ([`crate::write::optimize`]).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

use argmin::core::{CostFunction, Error as ArgminError, Executor, State};
use argmin::solver::neldermead::NelderMead;
use rayon::prelude::*;
use serde::Serialize;

use crate::constraint::Constraint;
use crate::error::StudyError;
use crate::model::{Model, Point};
use crate::result::{Evaluated, OptimizeResult, StartReport, Status};
use crate::run::{evaluate_caught, run_seed, thread_pool};
use crate::setup::{Distribution, Draw, Variable};

const OUT_OF_BOUNDS_COST: f64 = 1e18;
const FAILED_COST: f64 = 1e15;
const INFEASIBLE_COST: f64 = 1e12;
/// Edge of the initial simplex in the unit box.
const INITIAL_STEP: f64 = 0.25;

/// Maximise or minimise.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Sense {
    /// Larger is better.
    Maximize,
    /// Smaller is better.
    Minimize,
}

/// An optimisation problem.
#[derive(Clone, Debug, Serialize)]
pub struct OptimizeSpec {
    /// The keys and their bounds (uniform or log-uniform ranges).
    pub variables: Vec<Variable>,
    /// The metric to optimise.
    pub metric: String,
    /// Maximise or minimise it.
    pub sense: Sense,
    /// Constraints on metrics.
    pub constraints: Vec<Constraint>,
    /// Evaluations in all, the base point's included.
    pub budget: usize,
    /// Nelder-Mead starts (run in parallel).
    pub starts: usize,
    /// Seed of the start points (and of each evaluation's [`Point::seed`]).
    pub seed: u64,
    /// The base design (the scenario's values of the keys); `None`: the centre of the box.
    pub base: Option<Vec<f64>>,
    /// Nelder-Mead stops when the standard deviation of the simplex's costs falls below this.
    pub cost_tolerance: f64,
}

/// How to run [`optimize`].
#[derive(Default)]
pub struct OptimizeOptions<'a> {
    /// Worker threads; 0: one per core.
    pub jobs: usize,
    /// Set to stop: the evaluations so far are kept.
    pub cancel: Option<&'a AtomicBool>,
    /// Called after each evaluation with (evaluations done, budget), after the observer.
    pub progress: Option<&'a (dyn Fn(usize, usize) + Sync)>,
    /// Watches every evaluation as it is made.
    pub observer: Option<&'a dyn OptimizeObserver>,
}

/// Watches an optimisation evaluation by evaluation (argmin's observers: the solver
/// computes, observers log and write). Called from worker threads (one per start), in the
/// order evaluations finish.
pub trait OptimizeObserver: Sync {
    /// An evaluation was made; `done` of `budget` evaluations are. An error stops every
    /// start, and [`optimize`] returns the first such error.
    fn evaluation(&self, e: &Evaluated, done: usize, budget: usize) -> Result<(), StudyError>;
}

#[derive(Debug)]
struct Stop;
impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("evaluation budget reached")
    }
}
impl std::error::Error for Stop {}

/// What every start shares.
struct Shared<'a> {
    spec: &'a OptimizeSpec,
    model: &'a dyn Model,
    metric: usize,
    constraint_columns: Vec<Option<usize>>,
    options: &'a OptimizeOptions<'a>,
    done: AtomicUsize,
    /// The observer's first error; set, no start evaluates again.
    observer_error: Mutex<Option<StudyError>>,
}

/// The simplex's view of one start.
struct StartProblem<'a> {
    shared: &'a Shared<'a>,
    start: usize,
    budget: usize,
    /// The base point's cost at its coordinates, so start 0 does not run it again.
    known: Option<(Vec<f64>, Evaluated)>,
    history: &'a Mutex<Vec<Evaluated>>,
    /// Vertices of the initial simplex not yet costed. argmin's Nelder-Mead unwraps their
    /// costs (an error there panics), so a start stopped while they are costed answers the
    /// rest with [`OUT_OF_BOUNDS_COST`], unevaluated and unrecorded, and stops at its first
    /// iteration.
    initial_left: AtomicUsize,
}

impl Shared<'_> {
    fn evaluate(&self, u: &[f64], start: Option<usize>, evaluation: usize) -> Evaluated {
        let values: Vec<f64> = self
            .spec
            .variables
            .iter()
            .zip(u)
            .map(|(v, &x)| v.value_at(x))
            .collect();
        let index = start.map_or(0, |s| 1 + s * self.spec.budget + evaluation);
        let point = Point {
            index,
            lists: vec![None; values.len()],
            values: values.clone(),
            seed: run_seed(self.spec.seed, index),
        };
        let e = evaluate_caught(self.model, &point);
        let objective = e.metrics.get(self.metric).copied().flatten();
        let violation: f64 = self
            .spec
            .constraints
            .iter()
            .zip(&self.constraint_columns)
            .map(|(c, col)| c.violation(col.and_then(|k| e.metrics.get(k).copied().flatten())))
            .sum();
        let cost = match (e.status, objective) {
            (Status::Failed, _) | (_, None) => FAILED_COST,
            _ if violation > 0.0 => INFEASIBLE_COST * (1.0 + violation),
            (_, Some(o)) => match self.spec.sense {
                Sense::Maximize => -o,
                Sense::Minimize => o,
            },
        };
        let cost = if e.status == Status::Incomplete {
            cost.max(INFEASIBLE_COST)
        } else {
            cost
        };
        let n = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        let evaluated = Evaluated {
            start,
            evaluation,
            values,
            status: e.status,
            objective,
            violation,
            cost,
            metrics: e.metrics,
        };
        if let Some(observer) = self.options.observer {
            if let Err(err) = observer.evaluation(&evaluated, n, self.spec.budget) {
                self.observer_error
                    .lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .get_or_insert(err);
            }
        }
        if let Some(p) = self.options.progress {
            p(n, self.spec.budget);
        }
        evaluated
    }

    /// Cancelled, or the observer failed: no more evaluations.
    fn stopped(&self) -> bool {
        self.options
            .cancel
            .is_some_and(|c| c.load(Ordering::Relaxed))
            || self
                .observer_error
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .is_some()
    }
}

impl CostFunction for StartProblem<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> Result<f64, ArgminError> {
        let initial = self
            .initial_left
            .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |n| n.checked_sub(1))
            .is_ok();
        let outside: f64 = u.iter().map(|&x| (-x).max(0.0) + (x - 1.0).max(0.0)).sum();
        if outside > 0.0 {
            return Ok(OUT_OF_BOUNDS_COST * (1.0 + outside));
        }
        let history = self.history.lock().unwrap_or_else(|p| p.into_inner());
        if let Some((at, e)) = &self.known {
            if at == u {
                return Ok(e.cost);
            }
        }
        if history.len() >= self.budget || self.shared.stopped() {
            if initial {
                return Ok(OUT_OF_BOUNDS_COST);
            }
            return Err(ArgminError::new(Stop));
        }
        let k = history.len();
        drop(history);
        let e = self.shared.evaluate(u, Some(self.start), k);
        let cost = e.cost;
        self.history
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .push(e);
        Ok(cost)
    }
}

/// Coordinates in the unit box of a value of `v` (clamped into it).
fn coordinate(v: &Variable, value: f64) -> f64 {
    v.distribution
        .coordinate_of(value)
        .filter(|u| u.is_finite())
        .unwrap_or(0.5)
        .clamp(0.0, 1.0)
}

/// Check a problem against a model's metrics; the message names what is wrong.
pub fn check(spec: &OptimizeSpec, metrics: &[String]) -> Result<(), StudyError> {
    if spec.variables.is_empty() {
        return Err(StudyError::bad("no key to optimise: give --vary KEY=LO:HI"));
    }
    crate::setup::no_key_twice(&spec.variables)?;
    for v in &spec.variables {
        let bounded = matches!(
            v.distribution,
            Distribution::Uniform { .. } | Distribution::LogUniform { .. }
        );
        if !bounded || !matches!(v.draw, Draw::Value { .. }) {
            return Err(StudyError::bad(format!(
                "--vary {}: optimize takes a range LO:HI[:log] per key",
                v.key
            )));
        }
    }
    let known = |m: &str| metrics.iter().any(|a| a == m);
    if !known(&spec.metric) {
        return Err(StudyError::bad(format!(
            "metric `{}`: unknown (metrics: {})",
            spec.metric,
            metrics.join(", ")
        )));
    }
    for c in &spec.constraints {
        if !known(&c.metric) {
            return Err(StudyError::bad(format!(
                "--constraint {c}: unknown metric `{}` (metrics: {})",
                c.metric,
                metrics.join(", ")
            )));
        }
    }
    if spec.starts == 0 {
        return Err(StudyError::bad("--starts: at least 1"));
    }
    let d = spec.variables.len();
    let needed = 1 + spec.starts * 2 * (d + 1);
    if spec.budget < needed {
        return Err(StudyError::bad(format!(
            "--budget {}: {} starts over {d} keys need at least 1 + starts x 2 (d + 1) = {needed} evaluations",
            spec.budget, spec.starts
        )));
    }
    Ok(())
}

/// Optimise: see the [module documentation](self).
pub fn optimize(
    spec: &OptimizeSpec,
    model: &dyn Model,
    options: &OptimizeOptions,
) -> Result<OptimizeResult, StudyError> {
    let names = model.metrics().to_vec();
    check(spec, &names)?;
    let metric = names.iter().position(|m| *m == spec.metric).unwrap_or(0);
    let constraint_columns: Vec<Option<usize>> = spec
        .constraints
        .iter()
        .map(|c| names.iter().position(|m| *m == c.metric))
        .collect();
    let d = spec.variables.len();
    let base_u: Vec<f64> = match &spec.base {
        Some(b) => spec
            .variables
            .iter()
            .zip(b)
            .map(|(v, &x)| coordinate(v, x))
            .collect(),
        None => vec![0.5; d],
    };
    let per_start = (spec.budget - 1) / spec.starts;
    let shared = Shared {
        spec,
        model,
        metric,
        constraint_columns,
        options,
        done: AtomicUsize::new(0),
        observer_error: Mutex::new(None),
    };
    let base = shared.evaluate(&base_u, None, 0);
    let mut from: Vec<Vec<f64>> = vec![base_u.clone()];
    from.extend(
        crate::design::Design::Sobol {
            samples: spec.starts,
        }
        .plan(d, spec.seed, false)
        .into_iter()
        .skip(1)
        .map(|p| p.u),
    );
    from.truncate(spec.starts);
    let pool = thread_pool(options.jobs)?;
    let runs: Vec<(StartReport, Vec<Evaluated>)> = pool.install(|| {
        from.par_iter()
            .enumerate()
            .with_max_len(1)
            .map(|(s, x0)| {
                let known = (s == 0).then(|| (x0.clone(), base.clone()));
                let history = Mutex::new(Vec::new());
                let p = StartProblem {
                    shared: &shared,
                    start: s,
                    budget: per_start,
                    known,
                    history: &history,
                    initial_left: AtomicUsize::new(d + 1),
                };
                let simplex: Vec<Vec<f64>> = std::iter::once(x0.clone())
                    .chain((0..d).map(|i| {
                        let mut x = x0.clone();
                        x[i] = if x[i] + INITIAL_STEP <= 1.0 {
                            x[i] + INITIAL_STEP
                        } else {
                            x[i] - INITIAL_STEP
                        };
                        x
                    }))
                    .collect();
                let termination = match NelderMead::new(simplex)
                    .with_sd_tolerance(spec.cost_tolerance.max(0.0))
                    .map_err(|e| e.to_string())
                    .and_then(|nm| {
                        Executor::new(p, nm)
                            .configure(|state| state.max_iters(spec.budget as u64))
                            .run()
                            .map_err(|e| {
                                if e.downcast_ref::<Stop>().is_some() {
                                    if options.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                                        "cancelled".to_string()
                                    } else {
                                        Stop.to_string()
                                    }
                                } else {
                                    e.to_string()
                                }
                            })
                    }) {
                    Ok(r) => r
                        .state()
                        .get_termination_reason()
                        .map_or("stopped".to_string(), |t| t.text().to_string()),
                    Err(reason) => reason,
                };
                let mut history = history.into_inner().unwrap_or_else(|p| p.into_inner());
                if s == 0 {
                    // The base point is start 0's first vertex: count it there too.
                    let mut b = base.clone();
                    b.start = Some(0);
                    history.insert(0, b);
                    for (k, e) in history.iter_mut().enumerate() {
                        e.evaluation = k;
                    }
                }
                let best = history
                    .iter()
                    .min_by(|a, b| a.cost.total_cmp(&b.cost))
                    .cloned();
                (
                    StartReport {
                        start: s,
                        from: spec
                            .variables
                            .iter()
                            .zip(x0)
                            .map(|(v, &x)| v.value_at(x))
                            .collect(),
                        evaluations: history.len(),
                        termination,
                        best,
                    },
                    history,
                )
            })
            .collect()
    });
    if let Some(e) = shared
        .observer_error
        .into_inner()
        .unwrap_or_else(|p| p.into_inner())
    {
        return Err(e);
    }
    let interrupted = options.cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    let mut history = Vec::new();
    let mut starts = Vec::new();
    for (report, h) in runs {
        starts.push(report);
        history.extend(h);
    }
    let best = history
        .iter()
        .chain(std::iter::once(&base))
        .min_by(|a, b| a.cost.total_cmp(&b.cost))
        .cloned()
        .unwrap_or_else(|| base.clone());
    Ok(OptimizeResult {
        metric_names: names,
        base,
        best,
        history,
        starts,
        interrupted,
    })
}
