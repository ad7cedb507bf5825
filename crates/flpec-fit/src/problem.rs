//! The fit problem: a scenario with some of its keys free, the measured data, and the
//! residuals between them.
//!
//! The model is read at the data's own instants: each simulation asks the run loop for a
//! [`RunEvent::Probe`] at every measured time stamp ([`RunOptions::probes_s`]), which reads
//! the integrator's dense output, so irregular data cost no extra steps and need no
//! interpolation of a trace.
//!
//! Residuals are ordered signal by signal, row by row: `r = sqrt(w_s) (model - measured)` \[Pa\]
//! for pressure signals. A simulation that stops part-way leaves the rows after its end
//! without a model value; they get a large residual ([`FAILED_RUN_PENALTY`] times the
//! signal's largest measured magnitude), so the optimiser rejects such a step instead of
//! stopping.

use std::sync::atomic::{AtomicUsize, Ordering};

use flpec_sim::record::Columns;
use flpec_sim::run::controller_for;
use flpec_sim::scenario::{lookup, Override, ScenarioBase};
use flpec_sim::{run_with_options, Observer, RunEvent, RunOptions, Scenario};

use crate::data::Measured;
use crate::spec::{parse_weight, parse_window, FitSpec, Loss, ParamArg};
use crate::stats::noise_std;
use crate::FitError;

/// Residual of a row the model did not reach, in units of the signal's largest measured
/// magnitude.
pub const FAILED_RUN_PENALTY: f64 = 10.0;

/// Huber's threshold in noise standard deviations when `--loss huber` gives none (95 %
/// asymptotic efficiency for Gaussian noise).
pub const HUBER_DEFAULT_SIGMAS: f64 = 1.345;

/// The least number of trace rows over the data's span in [`Problem::trace`].
pub const PLOT_TRACE_ROWS: f64 = 2000.0;

/// One fitted scenario key.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// Dotted scenario key.
    pub key: String,
    /// Lower bound, in the key's unit.
    pub lo: f64,
    /// Upper bound, in the key's unit.
    pub hi: f64,
    /// The scenario's value, where the fit starts.
    pub start: f64,
}

/// Bounds when `--param KEY` gives none: `[start / 2, 2 start]` (ordered for a negative
/// start); `None` for a start of 0, which has no scale to take them from.
pub fn default_bounds(start: f64) -> Option<(f64, f64)> {
    if start == 0.0 || !start.is_finite() {
        return None;
    }
    let (a, b) = (0.5 * start, 2.0 * start);
    Some((a.min(b), a.max(b)))
}

/// The model's values at the data's instants, one vector per fitted signal (NaN where the
/// run did not get to).
#[derive(Clone, Debug)]
pub struct Simulated {
    /// Per signal, per data row.
    pub values: Vec<Vec<f64>>,
    /// Whether the run reached its end.
    pub complete: bool,
    /// Why not.
    pub failure: Option<String>,
}

/// A scenario, its free keys, the data and how residuals are weighed.
pub struct Problem {
    /// The starting scenario as a base (every value, defaults included): each iterate is
    /// [`ScenarioBase::at`] the fitted keys' overrides.
    base: ScenarioBase,
    /// The scenario at the starting values (with `set` applied).
    pub scenario: Scenario,
    /// The free keys.
    pub parameters: Vec<Parameter>,
    /// The measured rows (window applied) and the fitted signals only.
    pub data: Measured,
    /// The window \[s\] the rows were taken from, if one was given.
    pub window_s: Option<(f64, f64)>,
    /// Weight per signal.
    pub weights: Vec<f64>,
    /// Noise standard deviation per signal \[Pa\], estimated from the data alone
    /// ([`noise_std`]).
    pub noise_std_pa: Vec<f64>,
    /// The loss as given.
    pub loss: Loss,
    /// Huber threshold per signal, of the weighted residual (`None`: least squares).
    pub huber_delta: Option<Vec<f64>>,
    /// The scenario's trace columns.
    pub columns: Vec<String>,
    penalty: Vec<f64>,
    simulations: AtomicUsize,
}

/// Collects the fitted signals at the probe instants.
struct ProbeRecorder<'a> {
    names: &'a [String],
    index: Vec<Option<usize>>,
    columns: Vec<String>,
    values: Vec<Vec<f64>>,
}

impl Observer for ProbeRecorder<'_> {
    fn on_event(&mut self, event: &RunEvent<'_>) -> std::io::Result<()> {
        match event {
            RunEvent::Start { columns } => {
                self.columns = columns.to_vec();
                self.index = self
                    .names
                    .iter()
                    .map(|n| columns.iter().position(|c| c == n))
                    .collect();
            }
            RunEvent::Probe { values } => {
                for (k, i) in self.index.iter().enumerate() {
                    self.values[k].push(i.map_or(f64::NAN, |i| values[i]));
                }
            }
            _ => {}
        }
        Ok(())
    }
}

/// Collects the trace rows between two instants, for the plots.
struct RowRecorder {
    t0: f64,
    t1: f64,
    columns: Columns,
}

impl Observer for RowRecorder {
    fn on_event(&mut self, event: &RunEvent<'_>) -> std::io::Result<()> {
        match event {
            RunEvent::Start { columns } => {
                self.columns.names = columns.to_vec();
                self.columns.data = vec![Vec::new(); columns.len()];
            }
            RunEvent::Row { values } if values[0] >= self.t0 && values[0] <= self.t1 => {
                for (d, v) in self.columns.data.iter_mut().zip(values.iter()) {
                    d.push(*v);
                }
            }
            _ => {}
        }
        Ok(())
    }
}

/// A number for messages, as every message writes one (`0.045`, `6.5e-7`).
pub(crate) use flpec_sim::text::compact as num;

/// The real-valued keys under the section of `key` (for messages).
fn numeric_keys_near(table: &toml::Table, key: &str) -> String {
    let section = key.rsplit_once('.').map_or("", |(s, _)| s);
    let t = if section.is_empty() {
        Some(table)
    } else {
        lookup(table, section).and_then(toml::Value::as_table)
    };
    match t {
        Some(t) => {
            let keys: Vec<String> = t
                .iter()
                .filter(|(_, v)| v.is_float())
                .map(|(k, _)| {
                    if section.is_empty() {
                        k.clone()
                    } else {
                        format!("{section}.{k}")
                    }
                })
                .collect();
            if keys.is_empty() {
                let sections: Vec<&String> = t
                    .iter()
                    .filter(|(_, v)| v.is_table())
                    .map(|(k, _)| k)
                    .collect();
                format!(
                    "sections: {}",
                    sections
                        .iter()
                        .map(|s| s.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            } else {
                keys.join(", ")
            }
        }
        None => {
            let sections: Vec<&str> = table
                .iter()
                .filter(|(_, v)| v.is_table())
                .map(|(k, _)| k.as_str())
                .collect();
            format!("no section `{section}`; sections: {}", sections.join(", "))
        }
    }
}

impl Problem {
    /// Load the scenario and the data, and check everything a fit needs before it starts: the
    /// data's columns, span and values, the keys and their bounds, the weights, and a first
    /// simulation at the starting values.
    pub fn new(spec: &FitSpec) -> Result<Problem, FitError> {
        let name = spec.scenario.as_deref().ok_or_else(|| {
            FitError::spec(
                "flpec fit",
                "no scenario: give SCENARIO (a built-in name or a file) or `scenario` in the fit file",
            )
        })?;
        let scenario = Scenario::load(name, &spec.set)?;
        let data_path = spec.data.as_deref().ok_or_else(|| {
            FitError::spec(
                "flpec fit",
                "no measured data: give --data FILE.csv or `data` in the fit file",
            )
        })?;
        let mut data = Measured::load(data_path)?;
        let window_s = spec.window.as_deref().map(parse_window).transpose()?;
        if let Some((t0, t1)) = window_s {
            data = data.window(t0, t1)?;
        }
        let signals = if spec.signal.is_empty() {
            data.names.clone()
        } else {
            spec.signal.clone()
        };
        let data = data.select(&signals)?;
        data.check_span(scenario.simulation.t_end_s, &scenario.name)?;

        let origin = format!("scenario {} (fitted)", scenario.name);
        let base = ScenarioBase::of(&scenario, &origin);
        let table = base.table();
        if spec.param.is_empty() {
            return Err(FitError::spec(
                "flpec fit",
                "no parameter to fit: give --param KEY[=LO:HI] (e.g. --param injector.cd_area_m2=3e-7:1.3e-6)",
            ));
        }
        let mut parameters: Vec<Parameter> = Vec::new();
        for flag in &spec.param {
            let arg = ParamArg::parse(flag)?;
            let origin = format!("--param {flag}");
            if parameters.iter().any(|p| p.key == arg.key) {
                return Err(FitError::spec(
                    origin,
                    "the key is given twice; allowed: each key once",
                ));
            }
            let start = match base.get(&arg.key) {
                Some(toml::Value::Float(v)) => *v,
                Some(v) => {
                    return Err(FitError::spec(
                        origin,
                        format!(
                            "`{}` = {v} is not a real number; allowed: a real-valued key of scenario {} ({})",
                            arg.key,
                            scenario.name,
                            numeric_keys_near(table, &arg.key)
                        ),
                    ))
                }
                None => {
                    return Err(FitError::spec(
                        origin,
                        format!(
                            "no key `{}` in scenario {}; allowed: a real-valued key ({}; all: flpec params {})",
                            arg.key,
                            scenario.name,
                            numeric_keys_near(table, &arg.key),
                            name
                        ),
                    ))
                }
            };
            let (lo, hi) = match arg.bounds.or_else(|| default_bounds(start)) {
                Some(b) => b,
                None => {
                    return Err(FitError::spec(
                        origin,
                        format!(
                            "the start value is {}, so no default bounds can be scaled from it; allowed: KEY=LO:HI",
                            num(start)
                        ),
                    ))
                }
            };
            if !(lo < start && start < hi) {
                return Err(FitError::spec(
                    origin,
                    format!(
                        "the start value {} = {} (from the scenario) is not inside the bounds ({}, {}); allowed: LO < start < HI (move the bounds, or --set {}=...)",
                        arg.key,
                        num(start),
                        num(lo),
                        num(hi),
                        arg.key
                    ),
                ));
            }
            for bound in [lo, hi] {
                if let Err(e) = base.at(&[Override::new(&arg.key, bound)]) {
                    return Err(FitError::spec(
                        origin,
                        format!(
                            "the bound {} is refused by the scenario ({e}); allowed: bounds within the key's valid range",
                            num(bound)
                        ),
                    ));
                }
            }
            parameters.push(Parameter {
                key: arg.key,
                lo,
                hi,
                start,
            });
        }

        let mut weights = vec![1.0; data.names.len()];
        for flag in &spec.weight {
            let (signal, w) = parse_weight(flag)?;
            let Some(k) = data.names.iter().position(|n| *n == signal) else {
                return Err(FitError::spec(
                    format!("--weight {flag}"),
                    format!(
                        "`{signal}` is not a fitted signal; allowed: one of {}",
                        data.names.join(", ")
                    ),
                ));
            };
            weights[k] = w;
        }
        let loss = spec
            .loss
            .as_deref()
            .map(Loss::parse)
            .transpose()?
            .unwrap_or(Loss::Linear);
        let noise_std_pa: Vec<f64> = data
            .values
            .iter()
            .map(|v| noise_std(&data.t_s, v))
            .collect();
        let huber_delta = match loss {
            Loss::Linear => None,
            Loss::Huber { delta_pa } => Some(
                weights
                    .iter()
                    .zip(&noise_std_pa)
                    .map(|(w, s)| {
                        let d = delta_pa.unwrap_or(HUBER_DEFAULT_SIGMAS * s);
                        w.sqrt() * d.max(f64::MIN_POSITIVE)
                    })
                    .collect(),
            ),
        };
        let penalty = data
            .values
            .iter()
            .map(|v| FAILED_RUN_PENALTY * v.iter().fold(1.0_f64, |m, x| m.max(x.abs())))
            .collect();
        let mut problem = Problem {
            base,
            scenario,
            parameters,
            data,
            window_s,
            weights,
            noise_std_pa,
            loss,
            huber_delta,
            columns: Vec::new(),
            penalty,
            simulations: AtomicUsize::new(0),
        };
        let start = problem.start();
        let (first, columns) = problem.simulate_with_columns(&start)?;
        problem.columns = columns;
        if let Some(missing) = problem
            .data
            .names
            .iter()
            .find(|n| !problem.columns.contains(n))
        {
            return Err(FitError::Data {
                file: problem.data.file.clone(),
                location: format!("column {missing}"),
                message: format!(
                    "not a trace column of scenario {} ({} kind); allowed: {}",
                    problem.scenario.name,
                    problem.scenario.kind.as_str(),
                    problem.columns[1..].join(", ")
                ),
            });
        }
        if !first.complete {
            let reached = first
                .values
                .first()
                .map_or(0, |v| v.iter().take_while(|x| x.is_finite()).count());
            return Err(FitError::StartFailed {
                t_s: problem.data.t_s.get(reached).copied().unwrap_or(0.0),
                reason: first.failure.unwrap_or_default(),
            });
        }
        Ok(problem)
    }

    /// The starting values.
    pub fn start(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.start).collect()
    }

    /// Number of residuals (signals x rows).
    pub fn residual_count(&self) -> usize {
        self.data.names.len() * self.data.t_s.len()
    }

    /// Simulations run so far (by every method of this problem, from every thread).
    pub fn simulations(&self) -> usize {
        self.simulations.load(Ordering::Relaxed)
    }

    /// The overrides that put `x` at the fitted keys.
    pub fn sets_for(&self, x: &[f64]) -> Vec<Override> {
        self.parameters
            .iter()
            .zip(x)
            .map(|(p, &v)| Override::new(&p.key, v))
            .collect()
    }

    /// The scenario with the fitted keys at `x`.
    pub fn scenario_at(&self, x: &[f64]) -> Result<Scenario, FitError> {
        Ok(self.base.at(&self.sets_for(x))?)
    }

    fn simulate_with_columns(&self, x: &[f64]) -> Result<(Simulated, Vec<String>), FitError> {
        let scenario = self.scenario_at(x)?;
        let controller = controller_for(&scenario)?;
        let mut probes = ProbeRecorder {
            names: &self.data.names,
            index: Vec::new(),
            columns: Vec::new(),
            values: vec![Vec::with_capacity(self.data.t_s.len()); self.data.names.len()],
        };
        self.simulations.fetch_add(1, Ordering::Relaxed);
        let summary = run_with_options(
            &scenario,
            controller,
            &RunOptions {
                trace: false,
                probes_s: &self.data.t_s,
            },
            &mut [&mut probes],
        )?;
        for v in probes.values.iter_mut() {
            v.resize(self.data.t_s.len(), f64::NAN);
        }
        Ok((
            Simulated {
                values: probes.values,
                complete: summary.complete,
                failure: summary.failure,
            },
            probes.columns,
        ))
    }

    /// Run the scenario at `x` and read the fitted signals at the data's instants.
    pub fn simulate(&self, x: &[f64]) -> Result<Simulated, FitError> {
        self.simulate_with_columns(x).map(|(s, _)| s)
    }

    /// The weighted residuals `sqrt(w_s) (model - measured)` of a simulation, signal by
    /// signal (before the loss).
    pub fn residuals(&self, sim: &Simulated) -> Vec<f64> {
        let mut r = Vec::with_capacity(self.residual_count());
        for (k, (model, measured)) in sim.values.iter().zip(&self.data.values).enumerate() {
            let w = self.weights[k].sqrt();
            r.extend(model.iter().zip(measured).map(|(m, y)| {
                if m.is_finite() {
                    w * (m - y)
                } else {
                    w * self.penalty[k]
                }
            }));
        }
        r
    }

    /// Apply the loss to weighted residuals in place: for Huber, `r -> sign(r) sqrt(2 rho(r))`,
    /// so that half the sum of squares is the Huber cost and least squares on the result is
    /// the robust fit.
    pub fn apply_loss(&self, r: &mut [f64]) {
        let Some(deltas) = &self.huber_delta else {
            return;
        };
        let rows = self.data.t_s.len();
        for (k, &d) in deltas.iter().enumerate() {
            for v in &mut r[k * rows..(k + 1) * rows] {
                let a = v.abs();
                if a > d {
                    *v = v.signum() * (2.0 * d * a - d * d).sqrt();
                }
            }
        }
    }

    /// The residuals the optimiser sees at `x` (weighted, loss applied); a scenario the
    /// values make invalid counts as a failed run.
    pub fn loss_residuals(&self, x: &[f64]) -> Vec<f64> {
        let mut r = match self.simulate(x) {
            Ok(sim) => self.residuals(&sim),
            Err(_) => (0..self.residual_count())
                .map(|i| {
                    let k = i / self.data.t_s.len();
                    self.weights[k].sqrt() * self.penalty[k]
                })
                .collect(),
        };
        self.apply_loss(&mut r);
        r
    }

    /// The trace within the data's span, for plots: every `output_interval_s`, or finer so
    /// that the span has at least [`PLOT_TRACE_ROWS`] rows.
    pub fn trace(&self, x: &[f64]) -> Result<Columns, FitError> {
        let mut scenario = self.scenario_at(x)?;
        let n = self.data.t_s.len();
        let span = self.data.t_s[n - 1] - self.data.t_s[0];
        if span > 0.0 {
            let s = &mut scenario.simulation;
            s.output_interval_s = s.output_interval_s.min(span / PLOT_TRACE_ROWS);
        }
        let controller = controller_for(&scenario)?;
        let mut rows = RowRecorder {
            t0: self.data.t_s[0],
            t1: self.data.t_s[n - 1],
            columns: Columns::default(),
        };
        self.simulations.fetch_add(1, Ordering::Relaxed);
        run_with_options(
            &scenario,
            controller,
            &RunOptions::default(),
            &mut [&mut rows],
        )?;
        Ok(rows.columns)
    }
}
