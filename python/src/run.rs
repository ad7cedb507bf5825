//! One simulation from Python: `flpec_sim::run` (or `run_with` and a Python controller) with
//! the GIL released, recorded into [`Column`]s that numpy views without copying.
//!
//! A Python controller is any object with `on_sample(t_s, pc_pa, pe_pa, pp_pa, ps_pa)` (or a
//! callable taking those) returning `(injector_open, spark, exhaust_open)` or an object with
//! those attributes. [`PyController`] implements [`Controller`] over it: it attaches to the
//! interpreter for each sample only, so other Python threads run in between. If the callback
//! raises, the controller holds every actuator off from then on, the run stops at the next
//! sample (the `Watch` observer ends it), and the exception is raised to the caller.

use std::io;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use flpec_control::{Commands, Controller, Output, Sample};
use flpec_sim::record::event_line;
use flpec_sim::run::controller_for;
use flpec_sim::{Observer, RunEvent, RunOptions, Scenario, SimError, Summary};
use pyo3::exceptions::{PyOSError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use crate::errors::{catch_panic, panic_error, sim_error};
use crate::scenario::PyScenario;

/// One trace column, owned by Rust and exposed through numpy's `__array_interface__`:
/// `numpy.asarray(column)` is a read-only view of this memory (no copy), which keeps the column
/// alive as its `base`.
#[pyclass(module = "flpec._core", frozen)]
pub struct Column {
    data: Vec<f64>,
}

#[pymethods]
impl Column {
    /// numpy's array interface (version 3): a read-only 1-D float64 buffer.
    #[getter]
    fn __array_interface__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("version", 3)?;
        d.set_item("shape", (self.data.len(),))?;
        d.set_item(
            "typestr",
            if cfg!(target_endian = "little") {
                "<f8"
            } else {
                ">f8"
            },
        )?;
        // The vector is never changed after construction (the class is frozen), so the
        // pointer stays valid for as long as numpy holds this object.
        d.set_item("data", (self.data.as_ptr() as usize, true))?;
        Ok(d)
    }

    fn __len__(&self) -> usize {
        self.data.len()
    }
}

/// Keeps the trace columns and the events lines (as `events.csv` has them).
struct Recorder {
    trace: bool,
    events: bool,
    rows_hint: usize,
    columns: Vec<String>,
    data: Vec<Vec<f64>>,
    lines: Vec<(f64, String, String)>,
}

impl Observer for Recorder {
    fn on_event(&mut self, event: &RunEvent<'_>) -> io::Result<()> {
        match event {
            RunEvent::Start { columns } => {
                self.columns = columns.to_vec();
                let rows = if self.trace { self.rows_hint } else { 0 };
                self.data = (0..columns.len())
                    .map(|_| Vec::with_capacity(rows))
                    .collect();
            }
            RunEvent::Row { values } => {
                if self.trace {
                    for (c, v) in self.data.iter_mut().zip(values.iter()) {
                        c.push(*v);
                    }
                }
            }
            _ => {
                if self.events {
                    self.lines.extend(event_line(event));
                }
            }
        }
        Ok(())
    }
}

/// Samples between checks for Ctrl-C (on the main thread): 0.1 s of simulated time at 10 kHz.
const SIGNAL_CHECK_SAMPLES: u32 = 1000;

/// Ends a run early: when the Python controller has raised, or (on the main thread) when
/// Python has a signal pending (Ctrl-C); and reports progress to a Python callable
/// `progress(t_s, t_end_s)` every [`SIGNAL_CHECK_SAMPLES`] samples and once at the end, with the
/// time reached (a callable that raises ends the run, and its exception is raised to the
/// caller).
struct Watch {
    controller_failed: Arc<AtomicBool>,
    check_signals: bool,
    samples: u32,
    interrupt: Option<PyErr>,
    progress: Option<Py<PyAny>>,
}

impl Watch {
    fn report(&mut self, t_s: f64, t_end_s: f64) -> io::Result<()> {
        let Some(callback) = &self.progress else {
            return Ok(());
        };
        if let Err(e) = Python::attach(|py| callback.bind(py).call1((t_s, t_end_s)).map(drop)) {
            self.interrupt = Some(e);
            return Err(io::Error::other("the progress callback raised"));
        }
        Ok(())
    }
}

impl Observer for Watch {
    fn on_event(&mut self, event: &RunEvent<'_>) -> io::Result<()> {
        let RunEvent::Progress { t_s, t_end_s } = *event else {
            return Ok(());
        };
        if self.controller_failed.load(Ordering::Relaxed) {
            return Err(io::Error::other("the Python controller raised"));
        }
        self.samples = self.samples.wrapping_add(1);
        if self.samples.is_multiple_of(SIGNAL_CHECK_SAMPLES) {
            if self.check_signals {
                if let Err(e) = Python::attach(|py| py.check_signals()) {
                    self.interrupt = Some(e);
                    return Err(io::Error::other("interrupted"));
                }
            }
            self.report(t_s, t_end_s)?;
        }
        Ok(())
    }

    /// The last report: the time the run reached (the last sample is one period before the
    /// end time, which is integrated to after it).
    fn finish(&mut self, summary: &Summary) -> io::Result<()> {
        if self.interrupt.is_some() {
            return Ok(());
        }
        self.report(summary.t_reached_s, summary.t_end_s)
    }
}

/// A Python object as a [`Controller`] (see the module docs).
pub struct PyController {
    callback: Py<PyAny>,
    failed: Arc<AtomicBool>,
    error: Arc<Mutex<Option<PyErr>>>,
}

/// The commands a Python controller returned.
fn commands(returned: &Bound<'_, PyAny>) -> PyResult<Commands> {
    if returned.is_instance_of::<PyTuple>() || returned.is_instance_of::<PyList>() {
        let items: Vec<Bound<'_, PyAny>> = returned.try_iter()?.collect::<PyResult<_>>()?;
        if let [injector_open, spark, exhaust_open] = items.as_slice() {
            return Ok(Commands {
                injector_open: injector_open.is_truthy()?,
                spark: spark.is_truthy()?,
                exhaust_open: exhaust_open.is_truthy()?,
            });
        }
    } else if returned.hasattr("injector_open")? {
        let flag = |name: &str| -> PyResult<bool> {
            match returned.getattr(name) {
                Ok(v) => v.is_truthy(),
                Err(_) => Ok(false),
            }
        };
        return Ok(Commands {
            injector_open: flag("injector_open")?,
            spark: flag("spark")?,
            exhaust_open: flag("exhaust_open")?,
        });
    }
    Err(PyTypeError::new_err(format!(
        "a controller's on_sample returns (injector_open, spark, exhaust_open) or an object \
         with those attributes (flpec.Commands), not {}",
        returned.repr()?
    )))
}

impl PyController {
    /// The adapter over `controller` (an object with `on_sample`, or a callable).
    pub fn new(controller: &Bound<'_, PyAny>) -> PyResult<PyController> {
        let callback = if controller.hasattr("on_sample")? {
            controller.getattr("on_sample")?
        } else if controller.is_callable() {
            controller.clone()
        } else {
            return Err(PyTypeError::new_err(format!(
                "a controller has on_sample(t_s, pc_pa, pe_pa, pp_pa, ps_pa) or is callable \
                 with those arguments; {} is neither",
                controller.repr()?
            )));
        };
        Ok(PyController {
            callback: callback.unbind(),
            failed: Arc::new(AtomicBool::new(false)),
            error: Arc::new(Mutex::new(None)),
        })
    }

    fn step(&self, py: Python<'_>, s: &Sample) -> PyResult<Commands> {
        let args = (s.t_s, s.pc_pa, s.pe_pa, s.pp_pa, s.ps_pa);
        let returned = self.callback.bind(py).call1(args)?;
        commands(&returned)
    }
}

impl Controller for PyController {
    fn on_sample(&mut self, sample: &Sample) -> Output {
        if self.failed.load(Ordering::Relaxed) {
            return Output::default();
        }
        Python::attach(|py| match self.step(py, sample) {
            Ok(commands) => Output {
                commands,
                ..Output::default()
            },
            Err(e) => {
                let note = format!(
                    "raised by the controller's on_sample at t = {:.6} s",
                    sample.t_s
                );
                let value = e.value(py);
                if value.hasattr("add_note").unwrap_or(false) {
                    let _ = value.call_method1("add_note", (note,));
                }
                *self.error.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
                self.failed.store(true, Ordering::Relaxed);
                Output::default()
            }
        })
    }

    fn name(&self) -> &'static str {
        "python"
    }
}

/// What a run returns to Python: the trace's column names and columns, the events
/// `(t_s, event, detail)`, and the summary as JSON.
type RunOutput = (Vec<String>, Vec<Column>, Vec<(f64, String, String)>, String);

/// Whether the calling thread is Python's main thread (the one that receives signals).
pub(crate) fn on_main_thread(py: Python<'_>) -> PyResult<bool> {
    let threading = py.import("threading")?;
    let current = threading.call_method0("current_thread")?;
    let main = threading.call_method0("main_thread")?;
    Ok(current.is(&main))
}

/// Run `scenario` (with `controller` in the loop if given), the GIL released while Rust runs.
#[pyfunction]
#[pyo3(signature = (scenario, controller = None, trace = true, events = true, progress = None))]
pub fn run(
    py: Python<'_>,
    scenario: PyRef<'_, PyScenario>,
    controller: Option<&Bound<'_, PyAny>>,
    trace: bool,
    events: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<RunOutput> {
    let scenario: Scenario = scenario.scenario().clone();
    let controller = controller.map(PyController::new).transpose()?;
    let failed = controller
        .as_ref()
        .map_or_else(|| Arc::new(AtomicBool::new(false)), |c| c.failed.clone());
    let error = controller.as_ref().map(|c| c.error.clone());
    let s = &scenario.simulation;
    let mut recorder = Recorder {
        trace,
        events,
        rows_hint: (s.t_end_s / s.output_interval_s).ceil() as usize + 2,
        columns: Vec::new(),
        data: Vec::new(),
        lines: Vec::new(),
    };
    let mut watch = Watch {
        controller_failed: failed,
        check_signals: on_main_thread(py)?,
        samples: 0,
        interrupt: None,
        progress,
    };
    let outcome = py.detach(|| {
        catch_panic(|| -> Result<Summary, SimError> {
            let mut observers: [&mut dyn Observer; 2] = [&mut recorder, &mut watch];
            let controller: Box<dyn Controller> = match controller {
                Some(c) => Box::new(c),
                None => controller_for(&scenario)?,
            };
            let options = RunOptions {
                trace,
                ..RunOptions::default()
            };
            flpec_sim::run_with_options(&scenario, controller, &options, &mut observers)
        })
    });
    if let Some(e) = error.and_then(|e| e.lock().unwrap_or_else(|p| p.into_inner()).take()) {
        return Err(e);
    }
    if let Some(e) = watch.interrupt.take() {
        return Err(e);
    }
    let summary = match outcome {
        Err(panic) => return Err(panic_error(py, &panic)),
        Ok(Err(e)) => return Err(sim_error(py, &e)),
        Ok(Ok(summary)) => summary,
    };
    let json = serde_json::to_string(&summary).map_err(|e| panic_error(py, &e.to_string()))?;
    let columns = recorder
        .data
        .into_iter()
        .map(|data| Column { data })
        .collect();
    Ok((recorder.columns, columns, recorder.lines, json))
}

/// Run `scenario` into the folder `dir` exactly as `flpec run` does (the same library call,
/// [`flpec_sim::output::run_to_dir`] with [`flpec_plot::RunFigures`]: `trace.csv`,
/// `events.csv`, `summary.json` and, with `plots`, `plots/`), the GIL released; `progress(t_s, t_end_s)` as for [`run`]. Returns the
/// summary JSON and the number of plot files. A folder that cannot be used raises `OSError`.
#[pyfunction]
#[pyo3(signature = (scenario, dir, plots = true, progress = None))]
pub fn run_to_dir(
    py: Python<'_>,
    scenario: PyRef<'_, PyScenario>,
    dir: std::path::PathBuf,
    plots: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<(String, usize)> {
    let scenario: Scenario = scenario.scenario().clone();
    let mut watch = Watch {
        controller_failed: Arc::new(AtomicBool::new(false)),
        check_signals: on_main_thread(py)?,
        samples: 0,
        interrupt: None,
        progress,
    };
    let outcome = py.detach(|| {
        catch_panic(|| {
            flpec_sim::output::run_to_dir(
                &scenario,
                &dir,
                flpec_plot::RunFigures::when(plots),
                &mut [&mut watch],
            )
        })
    });
    if let Some(e) = watch.interrupt.take() {
        return Err(e);
    }
    let files = match outcome {
        Err(panic) => return Err(panic_error(py, &panic)),
        Ok(Err(e @ SimError::OutDir { .. })) => return Err(PyOSError::new_err(e.to_string())),
        Ok(Err(e)) => return Err(sim_error(py, &e)),
        Ok(Ok(files)) => files,
    };
    let json =
        serde_json::to_string(&files.summary).map_err(|e| panic_error(py, &e.to_string()))?;
    Ok((json, files.plots.len()))
}
