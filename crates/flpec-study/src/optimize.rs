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

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

use argmin::core::{CostFunction, Error as ArgminError, Executor, State};
use argmin::solver::neldermead::NelderMead;
use rayon::prelude::*;
use serde::Serialize;
use serde_json::json;

use crate::constraint::Constraint;
use crate::model::{Model, Point, Status};
use crate::output::number;
use crate::run::run_seed;
use crate::spec::{Distribution, Draw, Variable};
use crate::StudyError;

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

/// One evaluation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Evaluated {
    /// Start it belongs to (`None`: the base point).
    pub start: Option<usize>,
    /// Evaluation number within its start, from 0.
    pub evaluation: usize,
    /// Key values.
    pub values: Vec<f64>,
    /// How the run ended.
    pub status: Status,
    /// The optimised metric.
    pub objective: Option<f64>,
    /// Sum of relative constraint violations (0: feasible).
    pub violation: f64,
    /// What the simplex minimised.
    pub cost: f64,
    /// Every metric of the model.
    pub metrics: Vec<Option<f64>>,
}

impl Evaluated {
    /// Ran to the end, has the metric and meets every constraint.
    pub fn feasible(&self) -> bool {
        self.status == Status::Ok && self.objective.is_some() && self.violation == 0.0
    }
}

/// How one start ended.
#[derive(Clone, Debug, Serialize)]
pub struct StartReport {
    /// Start index.
    pub start: usize,
    /// Its first point.
    pub from: Vec<f64>,
    /// Evaluations spent.
    pub evaluations: usize,
    /// Why it stopped.
    pub termination: String,
    /// Its best evaluation.
    pub best: Option<Evaluated>,
}

/// What [`optimize`] found.
#[derive(Clone, Debug, Serialize)]
pub struct OptimizeResult {
    /// The problem.
    pub spec: OptimizeSpec,
    /// Metric names of [`Evaluated::metrics`].
    pub metric_names: Vec<String>,
    /// The base point.
    pub base: Evaluated,
    /// The best feasible evaluation (or the least bad one when none is feasible).
    pub best: Evaluated,
    /// Every evaluation, by start then evaluation number.
    pub history: Vec<Evaluated>,
    /// Per start.
    pub starts: Vec<StartReport>,
    /// Cancelled before the budget was spent.
    pub interrupted: bool,
}

impl OptimizeResult {
    /// `best - base` of the metric, when both have it.
    pub fn improvement(&self) -> Option<f64> {
        Some(self.best.objective? - self.base.objective?)
    }
}

/// How to run [`optimize`].
#[derive(Default)]
pub struct OptimizeOptions<'a> {
    /// Worker threads; 0: one per core.
    pub jobs: usize,
    /// Set to stop: the evaluations so far are kept.
    pub cancel: Option<&'a AtomicBool>,
    /// Called after each evaluation with (evaluations done, budget).
    pub progress: Option<&'a (dyn Fn(usize, usize) + Sync)>,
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
}

/// The simplex's view of one start.
struct StartProblem<'a> {
    shared: &'a Shared<'a>,
    start: usize,
    budget: usize,
    /// The base point's cost at its coordinates, so start 0 does not run it again.
    known: Option<(Vec<f64>, Evaluated)>,
    history: &'a Mutex<Vec<Evaluated>>,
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
        let e = crate::run::evaluate_caught(self.model, &point);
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
        if let Some(p) = self.options.progress {
            p(n, self.spec.budget);
        }
        Evaluated {
            start,
            evaluation,
            values,
            status: e.status,
            objective,
            violation,
            cost,
            metrics: e.metrics,
        }
    }
}

impl CostFunction for StartProblem<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> Result<f64, ArgminError> {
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
        let cancelled = self
            .shared
            .options
            .cancel
            .is_some_and(|c| c.load(Ordering::Relaxed));
        if history.len() >= self.budget || cancelled {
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
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs)
        .build()
        .map_err(|e| StudyError::bad(format!("--jobs {}: {e}", options.jobs)))?;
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
        spec: spec.clone(),
        metric_names: names,
        base,
        best,
        history,
        starts,
        interrupted,
    })
}

/// Write `history.csv`, `optimize.json`, `best.toml` (when given) and the convergence plot
/// into `dir`; returns the files written.
pub fn write_outputs(
    result: &OptimizeResult,
    dir: &Path,
    best_toml: Option<&str>,
) -> Result<Vec<PathBuf>, StudyError> {
    std::fs::create_dir_all(dir).map_err(|e| StudyError::io(dir, e))?;
    let mut written = Vec::new();
    let keys: Vec<&str> = result
        .spec
        .variables
        .iter()
        .map(|v| v.key.as_str())
        .collect();
    let mut header: Vec<String> = vec!["start".into(), "evaluation".into()];
    header.extend(keys.iter().map(|k| k.to_string()));
    header.extend(
        [
            "status",
            "feasible",
            "violation",
            "objective",
            "best_so_far",
        ]
        .iter()
        .map(|s| s.to_string()),
    );
    header.extend(result.metric_names.iter().cloned());
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    let io = |e: csv::Error| StudyError::io(&dir.join("history.csv"), e);
    w.write_record(&header).map_err(io)?;
    let mut best_cost = f64::INFINITY;
    let mut best_obj: Option<f64> = None;
    let mut current = None;
    for e in &result.history {
        if current != e.start {
            current = e.start;
            best_cost = f64::INFINITY;
            best_obj = None;
        }
        if e.cost < best_cost {
            best_cost = e.cost;
            best_obj = e.feasible().then_some(e.objective).flatten();
        }
        let mut r = vec![
            e.start.map_or(String::new(), |s| s.to_string()),
            e.evaluation.to_string(),
        ];
        r.extend(e.values.iter().map(|v| number(Some(*v))));
        r.push(e.status.as_str().into());
        r.push(e.feasible().to_string());
        r.push(number(Some(e.violation)));
        r.push(number(e.objective));
        r.push(number(best_obj));
        r.extend(e.metrics.iter().map(|m| number(*m)));
        w.write_record(&r).map_err(io)?;
    }
    let bytes = w.into_inner().map_err(|e| StudyError::io(dir, e))?;
    let path = dir.join("history.csv");
    std::fs::write(&path, bytes).map_err(|e| StudyError::io(&path, e))?;
    written.push(path);
    if let Some(toml) = best_toml {
        let path = dir.join("best.toml");
        let head = format!(
            "# flpec optimize: {} {} = {} (base {}); run it with `flpec run {}`\n",
            match result.spec.sense {
                Sense::Maximize => "maximised",
                Sense::Minimize => "minimised",
            },
            result.spec.metric,
            number(result.best.objective),
            number(result.base.objective),
            path.display()
        );
        std::fs::write(&path, head + toml).map_err(|e| StudyError::io(&path, e))?;
        written.push(path);
    }
    let doc = json!({
        "problem": result.spec,
        "base": result.base,
        "best": result.best,
        "improvement": result.improvement(),
        "relative_improvement": result.improvement().zip(result.base.objective)
            .and_then(|(d, b)| (b != 0.0).then(|| d / b.abs())),
        "best_feasible": result.best.feasible(),
        "evaluations": result.history.len(),
        "interrupted": result.interrupted,
        "starts": result.starts,
        "metrics": result.metric_names,
    });
    let path = dir.join("optimize.json");
    std::fs::write(
        &path,
        serde_json::to_string_pretty(&doc).unwrap_or_default() + "\n",
    )
    .map_err(|e| StudyError::io(&path, e))?;
    written.push(path);
    written.extend(crate::plots::write_convergence(result, &dir.join("plots"))?);
    Ok(written)
}
