//! Running a study: the plan's points in parallel on a rayon pool, one row per run. This
//! module computes; it writes nothing. Files are the writing layer's ([`crate::write`]),
//! which watches the runs through a [`SweepObserver`].
//!
//! - Each run's seed is derived from the study seed and the run index alone
//!   ([`run_seed`]), and the plan is drawn before any run, so the rows do not depend on the
//!   number of threads or on the order runs finish in.
//! - A run that fails is a row with its status and message; it never stops the study.
//! - Each finished row is handed to the observer as it finishes (from a worker thread), so a
//!   writer can append it and a killed study keeps it; the result holds the rows in run-index
//!   order. [`RunOptions::cancel`] (set by the CLI's Ctrl-C handler) stops starting runs.
//! - [`sweep_from`] takes rows already run (read back from an interrupted study's table) and
//!   runs only the others.

use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::error::StudyError;
use crate::model::{Evaluation, Model, Point};
use crate::result::{Progress, Row, Status, SweepResult};
use crate::sensitivity;
use crate::setup::{Draw, Study};
use crate::stats;

/// How to run a study.
#[derive(Default)]
pub struct RunOptions<'a> {
    /// Worker threads; 0: one per core.
    pub jobs: usize,
    /// Set to stop starting runs: the finished rows are kept.
    pub cancel: Option<&'a AtomicBool>,
    /// Called after each finished run (from worker threads), after the observer.
    pub progress: Option<&'a (dyn Fn(&Progress) + Sync)>,
}

/// Watches a sweep row by row (argmin's observers: the loop computes, observers log and
/// write). Called from worker threads, once per finished run, in the order runs finish.
pub trait SweepObserver: Sync {
    /// A run finished with `row`; `progress` counts it. An error stops the study from
    /// starting more runs, and [`sweep_from`] returns the first such error.
    fn row(&self, row: &Row, progress: &Progress) -> Result<(), StudyError>;
}

/// The observer that watches nothing.
impl SweepObserver for () {
    fn row(&self, _row: &Row, _progress: &Progress) -> Result<(), StudyError> {
        Ok(())
    }
}

/// SplitMix64's finaliser: a well-mixed 64-bit hash.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Seed of run `index` of a study seeded with `study_seed`: a hash of both, nothing else.
pub fn run_seed(study_seed: u64, index: usize) -> u64 {
    mix(mix(study_seed).wrapping_add((index as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)))
}

/// The design points of a study, in run-index order.
pub fn points(study: &Study) -> Vec<(Point, String)> {
    let plan = study
        .design
        .plan(study.dimensions(), study.seed, study.sensitivity);
    plan.into_iter()
        .enumerate()
        .map(|(index, planned)| {
            let seed = run_seed(study.seed, index);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut dim = 0;
            let mut values = Vec::with_capacity(study.variables.len());
            let mut lists = Vec::with_capacity(study.variables.len());
            for v in &study.variables {
                let u = if v.dimensions() == 1 {
                    dim += 1;
                    planned.u[dim - 1]
                } else {
                    0.0
                };
                let value = v.value_at(u);
                values.push(value);
                lists.push(match v.draw {
                    Draw::Misfires { sparks } => Some(
                        (0..sparks)
                            .filter(|_| rng.random::<f64>() < value)
                            .collect(),
                    ),
                    Draw::Value { .. } => None,
                });
            }
            (
                Point {
                    index,
                    values,
                    lists,
                    seed,
                },
                planned.block,
            )
        })
        .collect()
}

/// `model.evaluate(point)`, with a panic recorded as a failed evaluation instead of ending the
/// study.
pub fn evaluate_caught(model: &dyn Model, point: &Point) -> Evaluation {
    let wall = Instant::now();
    match catch_unwind(AssertUnwindSafe(|| model.evaluate(point))) {
        Ok(e) => e,
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".into());
            let mut e =
                Evaluation::failed(model.metrics().len(), format!("the run panicked: {what}"));
            e.wall_time_s = wall.elapsed().as_secs_f64();
            e
        }
    }
}

/// Run a study on `model` with nothing watching: see the [module documentation](self).
pub fn sweep(
    study: &Study,
    model: &dyn Model,
    options: &RunOptions,
) -> Result<SweepResult, StudyError> {
    sweep_from(study, model, options, Vec::new(), &())
}

/// Run the rows of a study not in `kept` (rows of an earlier, interrupted run of the same
/// study; rows whose index is outside the plan are dropped, and of two with one index the
/// later is kept), handing each finished row to `observer`: see the
/// [module documentation](self).
pub fn sweep_from(
    study: &Study,
    model: &dyn Model,
    options: &RunOptions,
    kept: Vec<Row>,
    observer: &dyn SweepObserver,
) -> Result<SweepResult, StudyError> {
    let wall = Instant::now();
    let names: Vec<String> = model.metrics().to_vec();
    study.check_metrics(&names)?;
    let points = points(study);
    let total = points.len();
    let mut done: BTreeMap<usize, Row> = BTreeMap::new();
    for row in kept {
        if row.index < total {
            done.insert(row.index, row);
        }
    }
    let resumed = done.len();
    let failed_before = done.values().filter(|r| r.status != Status::Ok).count();
    let finished = AtomicUsize::new(resumed);
    let failed = AtomicUsize::new(failed_before);
    let observer_error: Mutex<Option<StudyError>> = Mutex::new(None);
    let stopped = AtomicBool::new(false);
    let todo: Vec<&(Point, String)> = points
        .iter()
        .filter(|(p, _)| !done.contains_key(&p.index))
        .collect();
    let cancelled = || {
        stopped.load(Ordering::Relaxed) || options.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
    };
    let run_all = || -> Vec<Row> {
        todo.par_iter()
            .with_max_len(1)
            .filter_map(|(point, block)| {
                if cancelled() {
                    return None;
                }
                let e = evaluate_caught(model, point);
                let row = Row {
                    index: point.index,
                    block: block.clone(),
                    values: point.values.clone(),
                    lists: point.lists.clone(),
                    status: e.status,
                    warnings: e.warnings,
                    metrics: e.metrics,
                    wall_time_s: e.wall_time_s,
                    message: e.message,
                };
                let n = finished.fetch_add(1, Ordering::Relaxed) + 1;
                let nf = failed.load(Ordering::Relaxed) + usize::from(row.status != Status::Ok);
                if row.status != Status::Ok {
                    failed.fetch_add(1, Ordering::Relaxed);
                }
                let progress = Progress {
                    done: n,
                    failed: nf,
                    total,
                    resumed,
                };
                if let Err(err) = observer.row(&row, &progress) {
                    stopped.store(true, Ordering::Relaxed);
                    observer_error
                        .lock()
                        .unwrap_or_else(|p| p.into_inner())
                        .get_or_insert(err);
                }
                if let Some(report) = options.progress {
                    report(&progress);
                }
                Some(row)
            })
            .collect()
    };
    let pool = thread_pool(options.jobs)?;
    let new_rows = pool.install(run_all);
    if let Some(e) = observer_error
        .into_inner()
        .unwrap_or_else(|p| p.into_inner())
    {
        return Err(e);
    }
    for row in new_rows {
        done.insert(row.index, row);
    }
    let rows: Vec<Row> = done.into_values().collect();
    let interrupted = rows.len() < total;
    let stats = stats::summarise(study, &names, &rows);
    let sensitivity = if study.sensitivity && !interrupted {
        sensitivity::from_rows(study, &names, &rows)
    } else {
        Vec::new()
    };
    Ok(SweepResult {
        metric_names: names,
        rows,
        planned: total,
        resumed,
        interrupted,
        stats,
        sensitivity,
        wall_time_s: wall.elapsed().as_secs_f64(),
    })
}

/// A rayon pool of `jobs` threads (0: one per core); the error names `--jobs`.
pub fn thread_pool(jobs: usize) -> Result<rayon::ThreadPool, StudyError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| StudyError::bad(format!("--jobs {jobs}: {e}")))
}
