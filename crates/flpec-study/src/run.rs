//! Running a study: the plan's points in parallel on a rayon pool, one row per run.
//!
//! - Each run's seed is derived from the study seed and the run index alone
//!   ([`run_seed`]), and the plan is drawn before any run, so the rows do not depend on the
//!   number of threads or on the order runs finish in.
//! - A run that fails is a row with its status and message; it never stops the study.
//! - Rows are appended to `results.csv` as they finish (so a killed study keeps them); when
//!   the study ends, or is cancelled ([`RunOptions::cancel`], set by the CLI's Ctrl-C handler),
//!   the file is rewritten in run-index order.
//! - [`RunOptions::resume`] reads the rows already in `results.csv` and runs only the others.

use std::collections::BTreeMap;
use std::io::Write;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::model::{Evaluation, Model, Point, Status};
use crate::output;
use crate::sensitivity::{self, MetricIndices};
use crate::spec::{Draw, Study};
use crate::stats::{self, MetricStats};
use crate::StudyError;

/// How to run a study.
pub struct RunOptions<'a> {
    /// Worker threads; 0: one per core.
    pub jobs: usize,
    /// Study folder for `results.csv`, `study.json` and `plots/`; `None` writes nothing.
    pub out_dir: Option<PathBuf>,
    /// Keep the rows already in `out_dir/results.csv` and run only the missing ones.
    pub resume: bool,
    /// Draw the plots (needs `out_dir`).
    pub plots: bool,
    /// Set to stop starting runs: the finished rows are kept and written.
    pub cancel: Option<&'a AtomicBool>,
    /// Called after each finished run (from worker threads).
    pub progress: Option<&'a (dyn Fn(&Progress) + Sync)>,
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        RunOptions {
            jobs: 0,
            out_dir: None,
            resume: false,
            plots: true,
            cancel: None,
            progress: None,
        }
    }
}

/// Where a study stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Rows finished, the resumed ones included.
    pub done: usize,
    /// Of them, rows whose status is not `ok`.
    pub failed: usize,
    /// Rows planned.
    pub total: usize,
    /// Rows taken from an earlier, interrupted run of the study.
    pub resumed: usize,
}

/// One row of `results.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Run index (0-based; the row order).
    pub index: usize,
    /// Saltelli block (`A`, `B`, `AB1`..) or empty.
    pub block: String,
    /// One value per varied key (for a drawn list: its probability).
    pub values: Vec<f64>,
    /// Drawn lists, per varied key.
    pub lists: Vec<Option<Vec<u32>>>,
    /// How the run ended.
    pub status: Status,
    /// Warning tags.
    pub warnings: Vec<String>,
    /// Metric values in the model's order.
    pub metrics: Vec<Option<f64>>,
    /// Wall time of the run \[s\].
    pub wall_time_s: f64,
    /// Why it failed or stopped early.
    pub message: String,
}

/// What a sweep produced.
pub struct SweepResult {
    /// The study as resolved.
    pub study: Study,
    /// Metric names, the columns of `Row::metrics`.
    pub metric_names: Vec<String>,
    /// Finished rows in run-index order (all of them unless interrupted).
    pub rows: Vec<Row>,
    /// Rows planned.
    pub planned: usize,
    /// Rows taken from an earlier run (`--resume`).
    pub resumed: usize,
    /// Cancelled before every row was run.
    pub interrupted: bool,
    /// Summary statistics per metric over the `ok` rows.
    pub stats: Vec<MetricStats>,
    /// Sobol indices per metric (Saltelli designs with sensitivity).
    pub sensitivity: Vec<MetricIndices>,
    /// Plot files written.
    pub plots: Vec<PathBuf>,
    /// Wall time of the whole study \[s\].
    pub wall_time_s: f64,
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

/// Run a study on `model`: see the [module documentation](self).
pub fn sweep(
    study: &Study,
    model: &dyn Model,
    options: &RunOptions,
) -> Result<SweepResult, StudyError> {
    let wall = Instant::now();
    let names: Vec<String> = model.metrics().to_vec();
    study.check_metrics(&names)?;
    let points = points(study);
    let header = output::header(study, &names);
    let mut done: BTreeMap<usize, Row> = BTreeMap::new();
    let results_path = options.out_dir.as_ref().map(|d| d.join(output::RESULTS));
    if let Some(dir) = &options.out_dir {
        std::fs::create_dir_all(dir).map_err(|e| StudyError::io(dir, e))?;
        let path = dir.join(output::RESULTS);
        if options.resume {
            output::check_resumable(dir, study)?;
            if path.exists() {
                for row in output::read_rows(&path, &header, study, &names)? {
                    if row.index < points.len() {
                        done.insert(row.index, row);
                    }
                }
            }
        }
        output::write_study_json(dir, study, &names, None)?;
        // Start the file over with the rows kept, in order; new rows are appended.
        output::write_rows(&path, &header, study, done.values())?;
    }
    let resumed = done.len();
    let total = points.len();
    let failed_before = done.values().filter(|r| r.status != Status::Ok).count();
    let finished = AtomicUsize::new(resumed);
    let failed = AtomicUsize::new(failed_before);
    let appender = match &results_path {
        Some(p) => Some(Mutex::new(
            std::fs::OpenOptions::new()
                .append(true)
                .open(p)
                .map_err(|e| StudyError::io(p, e))?,
        )),
        None => None,
    };
    let write_error: Mutex<Option<StudyError>> = Mutex::new(None);
    let todo: Vec<&(Point, String)> = points
        .iter()
        .filter(|(p, _)| !done.contains_key(&p.index))
        .collect();
    let cancelled = || options.cancel.is_some_and(|c| c.load(Ordering::Relaxed));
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
                if let (Some(file), Some(path)) = (&appender, &results_path) {
                    let line = output::row_line(study, &row);
                    let mut f = file.lock().unwrap_or_else(|p| p.into_inner());
                    if let Err(err) = f.write_all(line.as_bytes()).and_then(|_| f.flush()) {
                        write_error
                            .lock()
                            .unwrap_or_else(|p| p.into_inner())
                            .get_or_insert(StudyError::io(path, err));
                    }
                }
                let n = finished.fetch_add(1, Ordering::Relaxed) + 1;
                let nf = failed.load(Ordering::Relaxed) + usize::from(row.status != Status::Ok);
                if row.status != Status::Ok {
                    failed.fetch_add(1, Ordering::Relaxed);
                }
                if let Some(progress) = options.progress {
                    progress(&Progress {
                        done: n,
                        failed: nf,
                        total,
                        resumed,
                    });
                }
                Some(row)
            })
            .collect()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs)
        .build()
        .map_err(|e| StudyError::bad(format!("--jobs {}: {e}", options.jobs)))?;
    let new_rows = pool.install(run_all);
    drop(appender);
    if let Some(e) = write_error.into_inner().unwrap_or_else(|p| p.into_inner()) {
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
    let mut result = SweepResult {
        study: study.clone(),
        metric_names: names,
        rows,
        planned: total,
        resumed,
        interrupted,
        stats,
        sensitivity,
        plots: Vec::new(),
        wall_time_s: 0.0,
    };
    if let (Some(dir), Some(path)) = (&options.out_dir, &results_path) {
        output::write_rows(path, &header, study, result.rows.iter())?;
        if options.plots && !interrupted {
            result.plots =
                pool.install(|| crate::plots::write_sweep_plots(&result, &dir.join("plots")))?;
        }
        result.wall_time_s = wall.elapsed().as_secs_f64();
        output::write_study_json(dir, study, &result.metric_names, Some(&result))?;
    }
    result.wall_time_s = wall.elapsed().as_secs_f64();
    Ok(result)
}

/// The study folder's results file.
pub fn results_path(dir: &Path) -> PathBuf {
    dir.join(output::RESULTS)
}
