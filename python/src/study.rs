//! `flpec._core.Study`: a design study of `flpec-study` over a base scenario, run whole on
//! local threads ([`flpec_study::sweep`]) or by lists of run indices (one Dask task each).
//!
//! The plan (every run's point and seed) depends on the study alone, so a worker process that
//! rebuilds the study from its pickled form computes the same points, and a row is the same
//! whether it ran in this process or in another: only `wall_time_s` differs.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

use flpec_study::run::{evaluate_caught, points};
use flpec_study::setup::SensorSeed;
use flpec_study::{EngineModel, Model, Point, Row, RunOptions, Status, Study, StudyError};
use pyo3::exceptions::{PyIndexError, PyOSError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use pyo3::IntoPyObjectExt;

use crate::errors::{catch_panic, panic_error, scenario_error};
use crate::run::on_main_thread;
use crate::scenario::PyScenario;

/// A resolved study with its plan (see the module docs).
#[pyclass(name = "Study", module = "flpec._core", frozen)]
pub struct PyStudy {
    base: Py<PyScenario>,
    varies: Vec<String>,
    design: String,
    seed: u64,
    sensor_seed: Option<String>,
    sensitivity: bool,
    replaced: Vec<(usize, Vec<f64>)>,
    study: Study,
    model: EngineModel,
    points: Vec<(Point, String)>,
    columns: Vec<String>,
}

/// A study error in the Python user's words (the library speaks of `--vary` flags).
fn study_error(py: Python<'_>, e: &StudyError) -> PyErr {
    match e {
        StudyError::Scenario(s) => scenario_error(py, s),
        StudyError::Io { .. } => PyOSError::new_err(e.to_string()),
        other => {
            let message = other
                .to_string()
                .replace("--vary ", "vary ")
                .replace("--design ", "design ");
            let kw = PyDict::new(py);
            let build = || -> PyResult<PyErr> {
                kw.set_item("origin", "sweep")?;
                let class = py.import("flpec._errors")?.getattr("ScenarioError")?;
                Ok(PyErr::from_value(class.call((message,), Some(&kw))?))
            };
            build().unwrap_or_else(|import_failed| import_failed)
        }
    }
}

/// How often a local study run from the main thread checks for Ctrl-C.
const SIGNAL_CHECK_INTERVAL: Duration = Duration::from_millis(50);

fn metric_value(m: Option<f64>) -> f64 {
    m.unwrap_or(f64::NAN)
}

impl PyStudy {
    /// One row as a tuple in the order of [`PyStudy::columns`] (`results.csv`'s columns; a
    /// missing metric is NaN, a drawn list its space-separated indices).
    fn row<'py>(&self, py: Python<'py>, row: &Row) -> PyResult<Bound<'py, PyTuple>> {
        let mut items: Vec<Bound<'py, PyAny>> = Vec::with_capacity(self.columns.len());
        items.push(row.index.into_bound_py_any(py)?);
        if self.study.sensitivity {
            items.push(row.block.clone().into_bound_py_any(py)?);
        }
        for (i, v) in self.study.variables.iter().enumerate() {
            items.push(metric_value(row.values.get(i).copied()).into_bound_py_any(py)?);
            if matches!(v.draw, flpec_study::setup::Draw::Misfires { .. }) {
                let list = row
                    .lists
                    .get(i)
                    .and_then(Option::as_ref)
                    .map_or_else(String::new, |l| {
                        l.iter().map(u32::to_string).collect::<Vec<_>>().join(" ")
                    });
                items.push(list.into_bound_py_any(py)?);
            }
        }
        items.push(row.status.as_str().into_bound_py_any(py)?);
        items.push(row.warnings.join(";").into_bound_py_any(py)?);
        for m in &row.metrics {
            items.push(metric_value(*m).into_bound_py_any(py)?);
        }
        items.push(row.wall_time_s.into_bound_py_any(py)?);
        items.push(row.message.clone().into_bound_py_any(py)?);
        PyTuple::new(py, items)
    }

    fn rows<'py>(&self, py: Python<'py>, rows: &[Row]) -> PyResult<Vec<Bound<'py, PyTuple>>> {
        rows.iter().map(|r| self.row(py, r)).collect()
    }

    fn point(&self, index: usize) -> PyResult<&(Point, String)> {
        self.points.get(index).ok_or_else(|| {
            PyIndexError::new_err(format!(
                "run index {index} out of range: the study has {} runs",
                self.points.len()
            ))
        })
    }
}

#[pymethods]
impl PyStudy {
    /// The study of `base` varying `varies` (`KEY=LO:HI`, `KEY=LO:HI:log`,
    /// `KEY=normal:MEAN:STD`, `faults.misfire_sparks=misfire:P`, ...) by `design` (`grid:N`,
    /// `lhs:N`, `sobol:N`, `mc:N`) with `seed`; `sensor_seed` `"common"` or `"per-run"`
    /// (default: per-run for Monte Carlo, common otherwise); `sensitivity`: the Saltelli scheme
    /// of `sobol:N` for Sobol indices (the CLI's `--sensitivity`). `replaced`: `(i, values)`
    /// pairs giving varied key `i` one value per run instead of the one its range gives (a
    /// distribution the library lacks, drawn in Python by its inverse CDF at
    /// [`unit_points`](Self::unit_points)); such a study runs by [`run_indices`](Self::run_indices)
    /// only, since [`flpec_study::sweep`] plans its own points.
    #[new]
    #[pyo3(signature = (base, varies, design, seed = 1, sensor_seed = None, sensitivity = false,
                        replaced = Vec::new()))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        base: Py<PyScenario>,
        varies: Vec<String>,
        design: String,
        seed: u64,
        sensor_seed: Option<String>,
        sensitivity: bool,
        replaced: Vec<(usize, Vec<f64>)>,
    ) -> PyResult<PyStudy> {
        let b = base.get();
        let source = b
            .loadable_source()
            .map_err(|e| PyOSError::new_err(format!("writing the base scenario: {e}")))?;
        let mut study = Study::from_flags(&source, b.sets(), &varies, &design, seed)
            .map_err(|e| study_error(py, &e))?;
        if sensitivity {
            study.sensitivity = true;
            study.check().map_err(|e| study_error(py, &e))?;
        }
        if let Some(s) = &sensor_seed {
            study.sensor_seed = match s.as_str() {
                "common" => SensorSeed::Common,
                "per-run" => SensorSeed::PerRun,
                other => {
                    return Err(scenario_error(
                        py,
                        &flpec_sim::ScenarioError::Range {
                            origin: "sweep".into(),
                            key: "sensor_seed".into(),
                            value: format!("\"{other}\""),
                            allowed: "\"common\" or \"per-run\"".into(),
                        },
                    ))
                }
            };
        }
        let model = EngineModel::new(&study).map_err(|e| study_error(py, &e))?;
        let columns = flpec_study::write::output::header(&study, model.metrics());
        let mut points = points(&study);
        for (i, values) in &replaced {
            if *i >= study.variables.len() || values.len() != points.len() {
                return Err(PyIndexError::new_err(format!(
                    "replaced values for key {i}: {} values for {} runs and {} keys",
                    values.len(),
                    points.len(),
                    study.variables.len()
                )));
            }
            for ((point, _), v) in points.iter_mut().zip(values) {
                point.values[*i] = *v;
            }
        }
        Ok(PyStudy {
            base,
            varies,
            design,
            seed,
            sensor_seed,
            sensitivity,
            replaced,
            study,
            model,
            points,
            columns,
        })
    }

    /// The table's columns: `index`, the varied keys, `status`, `warnings`, the metrics,
    /// `wall_time_s`, `message` (as `results.csv`).
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.columns.clone()
    }

    /// The design coordinates in \[0, 1\] of every run, one per design dimension (the varied
    /// keys that are not fixed, in order): what a range or a distribution maps to its value.
    fn unit_points(&self) -> Vec<Vec<f64>> {
        self.study
            .design
            .plan(
                self.study.dimensions(),
                self.study.seed,
                self.study.sensitivity,
            )
            .into_iter()
            .map(|p| p.u)
            .collect()
    }

    /// Whether some key's values were replaced (the study then runs by `run_indices` only).
    #[getter]
    fn replaced(&self) -> bool {
        !self.replaced.is_empty()
    }

    /// Runs planned.
    #[getter]
    fn n_runs(&self) -> usize {
        self.points.len()
    }

    /// The resolved study (design, seed, sensor seed, varied keys) as JSON.
    fn describe(&self) -> String {
        serde_json::to_string(&self.study).unwrap_or_default()
    }

    /// Every run, on `threads` threads (0: one per core), the GIL released; rows in run order.
    /// Called from the main thread, Ctrl-C stops the study (the runs under way finish) and
    /// raises `KeyboardInterrupt`. `progress(done, failed, total)`, if given, is called from
    /// this thread whenever runs have finished (at most every 50 ms, and once at the end); if
    /// it raises, the study stops as for Ctrl-C and its exception is raised.
    #[pyo3(signature = (threads = 0, progress = None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        threads: usize,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<Vec<Bound<'py, PyTuple>>> {
        if !self.replaced.is_empty() {
            return Err(pyo3::exceptions::PyValueError::new_err(
                "a study with replaced values runs by run_indices",
            ));
        }
        let cancel = AtomicBool::new(false);
        let done = AtomicUsize::new(0);
        let failed = AtomicUsize::new(0);
        let total = self.points.len();
        let count = |p: &flpec_study::Progress| {
            // Worker threads report in any order: keep the largest counts seen.
            done.fetch_max(p.done, Ordering::Relaxed);
            failed.fetch_max(p.failed, Ordering::Relaxed);
        };
        let options = RunOptions {
            jobs: threads,
            cancel: Some(&cancel),
            progress: Some(&count),
        };
        let watch_signals = on_main_thread(py)?;
        let (outcome, interrupt) = py.detach(|| {
            std::thread::scope(|scope| {
                let study = scope.spawn(|| {
                    catch_panic(|| flpec_study::sweep(&self.study, &self.model, &options))
                });
                let mut interrupt = None;
                let mut reported = None;
                let mut report = |interrupt: &mut Option<PyErr>| {
                    let Some(callback) = &progress else { return };
                    let now = (done.load(Ordering::Relaxed), failed.load(Ordering::Relaxed));
                    if interrupt.is_some() || reported == Some(now) {
                        return;
                    }
                    reported = Some(now);
                    if let Err(e) = Python::attach(|py| {
                        callback.bind(py).call1((now.0, now.1, total)).map(drop)
                    }) {
                        cancel.store(true, Ordering::Relaxed);
                        *interrupt = Some(e);
                    }
                };
                while (watch_signals || progress.is_some()) && !study.is_finished() {
                    std::thread::sleep(SIGNAL_CHECK_INTERVAL);
                    if watch_signals && interrupt.is_none() {
                        if let Err(e) = Python::attach(|py| py.check_signals()) {
                            cancel.store(true, Ordering::Relaxed);
                            interrupt = Some(e);
                        }
                    }
                    report(&mut interrupt);
                }
                let outcome = study
                    .join()
                    .unwrap_or_else(|_| Err("the study's thread panicked".to_string()));
                report(&mut interrupt);
                (outcome, interrupt)
            })
        });
        if let Some(e) = interrupt {
            return Err(e);
        }
        match outcome {
            Ok(Ok(result)) => self.rows(py, &result.rows),
            Ok(Err(e)) => Err(study_error(py, &e)),
            Err(panic) => Err(panic_error(py, &panic)),
        }
    }

    /// The runs `indices`, one after the other in this thread (a Dask task's batch), the GIL
    /// released; a run that fails is a row with its status and message.
    fn run_indices<'py>(
        &self,
        py: Python<'py>,
        indices: Vec<usize>,
    ) -> PyResult<Vec<Bound<'py, PyTuple>>> {
        let todo = indices
            .iter()
            .map(|&i| self.point(i))
            .collect::<PyResult<Vec<_>>>()?;
        let rows: Vec<Row> = py.detach(|| {
            todo.iter()
                .map(|(point, block)| {
                    let e = evaluate_caught(&self.model, point);
                    Row {
                        index: point.index,
                        block: block.clone(),
                        values: point.values.clone(),
                        lists: point.lists.clone(),
                        status: e.status,
                        warnings: e.warnings,
                        metrics: e.metrics,
                        wall_time_s: e.wall_time_s,
                        message: e.message,
                    }
                })
                .collect()
        });
        self.rows(py, &rows)
    }

    /// Rows for runs `indices` that could not run at all (a lost worker, a failed task): status
    /// `failed`, no metrics, `message`.
    fn failed_rows<'py>(
        &self,
        py: Python<'py>,
        indices: Vec<usize>,
        message: String,
    ) -> PyResult<Vec<Bound<'py, PyTuple>>> {
        let n = self.model.metrics().len();
        let rows = indices
            .iter()
            .map(|&i| {
                let (point, block) = self.point(i)?;
                Ok(Row {
                    index: point.index,
                    block: block.clone(),
                    values: point.values.clone(),
                    lists: point.lists.clone(),
                    status: Status::Failed,
                    warnings: Vec::new(),
                    metrics: vec![None; n],
                    wall_time_s: 0.0,
                    message: message.clone(),
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        self.rows(py, &rows)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let s = slf.get();
        let args = (
            s.base.clone_ref(py),
            s.varies.clone(),
            s.design.clone(),
            s.seed,
            s.sensor_seed.clone(),
            s.sensitivity,
            s.replaced.clone(),
        );
        PyTuple::new(
            py,
            [
                py.get_type::<PyStudy>().into_any(),
                args.into_pyobject(py)?.into_any(),
            ],
        )
    }

    fn __repr__(&self) -> String {
        format!(
            "<flpec._core.Study of {:?}: {} by {}, {} runs>",
            self.base.get().scenario().name,
            self.varies.join(", "),
            self.design,
            self.points.len()
        )
    }
}

/// `(first, total, first_ci95, total_ci95)`, one value per varied key.
type Indices = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

/// Sobol first- and total-order indices with bootstrap 95 % half-widths, by the estimator of
/// `flpec sweep --sensitivity` ([`flpec_study::sensitivity::sobol_indices`]): `fa`, `fb` the
/// metric at the Saltelli base points `A`, `B`, `fab[i]` at `A` with column `i` from `B`, and
/// the study `seed` (which seeds the bootstrap). `None` without variance or with fewer than
/// two base points; else `(first, total, first_ci95, total_ci95)`, one value per key.
#[pyfunction]
pub fn sobol_indices(fa: Vec<f64>, fb: Vec<f64>, fab: Vec<Vec<f64>>, seed: u64) -> Option<Indices> {
    flpec_study::sensitivity::sobol_indices(&fa, &fb, &fab, seed)
        .map(|i| (i.first, i.total, i.first_ci95, i.total_ci95))
}
