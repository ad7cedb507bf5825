//! The run loop: integrate the plant between events and sample instants, hand each sample to
//! the controller (or the open-loop schedule), apply its commands exactly at the sample
//! instant (zero-order hold), handle the plant's own events, and feed the recorders.
//!
//! Samples and trace rows are taken from the integrator's dense output, so steps are not
//! forced onto the 10 kHz grid. When a command changes at a sample instant `t_k` inside the
//! last step, the integration is rolled back to `t_k` (the state there is the interpolated
//! one, with the old commands, which is what held up to `t_k`) and restarted with the new
//! inputs; a plant event located after `t_k` in that step is discarded and found again.

use std::time::Instant;

use flpec_control::{Commands, Controller, Sample};
use flpec_model::engine::Transition;
use flpec_model::{Engine, Inputs, Part};
use flpec_ode::{OdeError, Options, Solver, StepOutcome};

use crate::record::Recorder;
use crate::scenario::{Kind, Scenario, ScenarioError};
use crate::sensors::Sensors;
use crate::summary::{CombustionSummary, CycleSummary, Performance, SolverSummary, Summary};

/// Why a run could not start.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// Bad scenario.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The plant rejected its parameters.
    #[error(transparent)]
    Model(#[from] flpec_model::ModelError),
    /// The integrator rejected its settings or the initial state.
    #[error("cannot start the integrator: {0}")]
    Start(OdeError),
    /// A recorder failed to write.
    #[error("writing outputs: {0}")]
    Io(#[from] std::io::Error),
}

/// Who decides the commands at each sample instant.
enum Driver {
    /// The open-loop schedule of the injection and open-combustion tests.
    Schedule {
        open_from: u64,
        open_until: u64,
        spark_at: Option<u64>,
    },
    /// The pressure-based controller.
    Controller(Box<Controller>),
}

/// Per-spark bookkeeping kept by the run loop.
struct SparkMark {
    /// The spark did not ignite (`[faults]`).
    misfire: bool,
    combustion: CombustionSummary,
    reservoir_at_spark_kg: f64,
    heat_at_spark_j: f64,
}

struct RunLoop<'a, 'b> {
    scenario: &'a Scenario,
    engine: Engine,
    solver: Solver,
    y0: Vec<f64>,
    y: Vec<f64>,
    row: Vec<f64>,
    outputs: Vec<f64>,
    driver: Driver,
    sensors: Sensors,
    dt_sample: f64,
    next_sample: u64,
    dt_out: f64,
    next_out: u64,
    t_end: f64,
    held: Commands,
    spark_in_period: bool,
    sensed_pp: f64,
    sparks: Vec<SparkMark>,
    cycles: Vec<CycleSummary>,
    fuel_energy_j: f64,
    command_restarts: u64,
    recorders: &'a mut [&'b mut dyn Recorder],
}

fn sample_index(t: f64, dt: f64) -> u64 {
    (t / dt).round().max(0.0) as u64
}

/// Run a scenario, feeding `recorders`. A run that fails part-way returns `Ok` with
/// `complete = false` and the failure named in the summary; `Err` means it could not start.
pub fn run(scenario: &Scenario, recorders: &mut [&mut dyn Recorder]) -> Result<Summary, SimError> {
    let wall = Instant::now();
    let method = scenario.method()?;
    let mut engine = Engine::new(scenario.plant(), scenario.kind.configuration())?;
    let mut y = engine.initial_state();
    engine.set_inputs(Inputs::default());
    // The initial state of paper 4.2 is at rest on every stop: settling changes nothing, but
    // an initial state that cannot be evaluated is bad input, reported here.
    engine.settle(&mut y).map_err(|e| {
        SimError::Start(OdeError::NonPhysical {
            t: 0.0,
            h: 0.0,
            during: "initial state",
            cause: e,
        })
    })?;
    let s = &scenario.simulation;
    let options = Options {
        method,
        rtol: s.rtol,
        atol: s.atol,
        max_step_s: if s.max_step_s > 0.0 {
            s.max_step_s
        } else {
            f64::INFINITY
        },
        min_step_s: s.min_step_s,
        ..Options::default()
    };
    let mut solver = Solver::new(&engine, options, 0.0, &y).map_err(SimError::Start)?;
    solver.set_stop_time(s.t_end_s).map_err(SimError::Start)?;
    let dt_sample = 1.0 / scenario.sensors.sample_rate_hz;
    let driver = match scenario.kind {
        Kind::ClosedLoop => Driver::Controller(Box::new(
            Controller::new(scenario.controller_config()).map_err(|e| ScenarioError::Range {
                origin: String::new(),
                key: format!("controller.{}", e.field),
                value: e.value.to_string(),
                allowed: e.to_string(),
            })?,
        )),
        _ => {
            let sc = &scenario.schedule;
            Driver::Schedule {
                open_from: sample_index(sc.injection_start_s, dt_sample),
                open_until: sample_index(sc.injection_start_s + sc.injection_duration_s, dt_sample),
                spark_at: sc.spark_s.map(|t| sample_index(t, dt_sample)),
            }
        }
    };
    let mut columns: Vec<String> = vec!["t_s".into()];
    columns.extend(engine.output_names().iter().map(|s| s.to_string()));
    if scenario.kind == Kind::ClosedLoop {
        columns.push("pp_sensor_pa".into());
        columns.extend(["injector_open".into(), "exhaust_open".into()]);
    } else {
        columns.push("injector_open".into());
    }
    columns.push("spark".into());
    for r in recorders.iter_mut() {
        r.start(&columns)?;
    }
    let patm = scenario.ambient.pressure_pa;
    let mut run = RunLoop {
        scenario,
        y0: y.clone(),
        row: Vec::with_capacity(columns.len()),
        outputs: Vec::with_capacity(columns.len()),
        y,
        engine,
        solver,
        driver,
        sensors: Sensors::new(&scenario.sensors),
        dt_sample,
        next_sample: 0,
        dt_out: s.output_interval_s,
        next_out: 0,
        t_end: s.t_end_s,
        held: Commands::default(),
        spark_in_period: false,
        sensed_pp: patm,
        sparks: Vec::new(),
        cycles: Vec::new(),
        fuel_energy_j: 0.0,
        command_restarts: 0,
        recorders,
    };
    let failure = run.integrate().err();
    if let Some(f) = &failure {
        // Mark what was written as partial, in the event log too.
        let t = run.solver.t();
        for r in run.recorders.iter_mut() {
            r.event(t, "run_incomplete", &f.to_string())?;
        }
    }
    let summary = run.summary(failure, wall.elapsed().as_secs_f64());
    for r in run.recorders.iter_mut() {
        r.finish(&summary)?;
    }
    Ok(summary)
}

/// A failure during the run, with the time it happened.
#[derive(Debug)]
enum Failure {
    Solver(OdeError),
    NonPhysical { t: f64, what: String },
    Io(std::io::Error),
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::Solver(e) => write!(f, "integrator: {e}"),
            Failure::NonPhysical { t, what } => {
                write!(f, "at t = {t:.9} s: non-physical state: {what}")
            }
            Failure::Io(e) => write!(f, "writing outputs: {e}"),
        }
    }
}

impl From<OdeError> for Failure {
    fn from(e: OdeError) -> Self {
        Failure::Solver(e)
    }
}
impl From<std::io::Error> for Failure {
    fn from(e: std::io::Error) -> Self {
        Failure::Io(e)
    }
}

impl RunLoop<'_, '_> {
    fn integrate(&mut self) -> Result<(), Failure> {
        self.process_instants()?;
        let land = self.scenario.simulation.land_on_samples;
        while self.solver.t() < self.t_end {
            if land {
                let ts = (self.next_sample as f64 * self.dt_sample).min(self.t_end);
                self.solver.set_stop_time(ts)?;
            }
            let outcome = self.solver.step(&self.engine)?;
            if self.process_instants()? {
                continue; // rolled back to a sample instant where a command changed
            }
            self.track_peaks_at_step_end()?;
            if let StepOutcome::Event = outcome {
                let t = self.solver.t();
                self.y.copy_from_slice(self.solver.y());
                let fired: Vec<usize> = self
                    .solver
                    .located_events()
                    .iter()
                    .map(|e| e.index)
                    .collect();
                self.settle(t, &fired)?;
                self.solver.reset(&self.engine, t, &self.y)?;
            }
            let t = self.solver.t();
            for r in self.recorders.iter_mut() {
                r.progress(t, self.t_end);
            }
            if let StepOutcome::StopTime = outcome {
                if self.solver.t() >= self.t_end {
                    break;
                }
            }
        }
        Ok(())
    }

    /// Settle the plant's modes at `t` on `self.y` (`fired`: the event functions located
    /// here), log transitions and book them.
    fn settle(&mut self, t: f64, fired: &[usize]) -> Result<Vec<Transition>, Failure> {
        let transitions = self
            .engine
            .settle_after_events(&mut self.y, fired)
            .map_err(|e| Failure::NonPhysical {
                t,
                what: e.to_string(),
            })?;
        for tr in &transitions {
            let detail = match tr.impact_velocity {
                Some(v) => format!(
                    "impact velocity {v:.4e}, kinetic energy lost {:.4e} J",
                    tr.impact_loss_j
                ),
                None => String::new(),
            };
            let name = format!("{}_{}", tr.part.name(), tr.label());
            for r in self.recorders.iter_mut() {
                r.event(t, &name, &detail)?;
            }
            if tr.part == Part::CombustionValve {
                if let Some(mark) = self.sparks.last_mut() {
                    let c = &mut mark.combustion;
                    match tr.label() {
                        "lift_off" if c.valve_liftoff_s.is_none() => c.valve_liftoff_s = Some(t),
                        "seat" if c.valve_liftoff_s.is_some() && c.valve_seat_s.is_none() => {
                            c.valve_seat_s = Some(t)
                        }
                        _ => {}
                    }
                }
            }
        }
        Ok(transitions)
    }

    /// The state at `t` inside the last step, into `self.y`.
    fn state_at(&mut self, t: f64) -> Result<(), Failure> {
        if t == self.solver.t() {
            self.y.copy_from_slice(self.solver.y());
        } else {
            self.solver.interpolate(t, &mut self.y)?;
        }
        Ok(())
    }

    /// Process every sample instant and output instant up to the solver's time, in time
    /// order (a sample before a row at the same instant). Returns `true` if a command changed
    /// and the solver was restarted at that sample instant.
    fn process_instants(&mut self) -> Result<bool, Failure> {
        let t_now = self.solver.t();
        loop {
            let ts = self.next_sample as f64 * self.dt_sample;
            let mut to = self.next_out as f64 * self.dt_out;
            if (to - self.t_end).abs() < 1e-9 * self.dt_out {
                to = self.t_end; // the last row lands on the end time, not a rounding past it
            }
            let sample_due = ts <= t_now && ts < self.t_end;
            let out_due = to <= t_now && to <= self.t_end;
            if sample_due && (ts <= to || !out_due) {
                self.next_sample += 1;
                if self.sample(ts)? {
                    return Ok(true);
                }
            } else if out_due {
                self.next_out += 1;
                self.output_row(to)?;
            } else {
                return Ok(false);
            }
        }
    }

    /// One sample instant: sense, decide, apply. Returns whether the commands changed.
    fn sample(&mut self, t: f64) -> Result<bool, Failure> {
        self.state_at(t)?;
        let ev = self
            .engine
            .evaluate(&self.y)
            .map_err(|e| Failure::NonPhysical {
                t,
                what: e.to_string(),
            })?;
        self.track_peaks(t, ev.pc_pa, ev.xv_m);
        let (pc, pe, mut pp) = self.sensors.sample(ev.pc_pa, ev.pe_pa, ev.pp_pa);
        if self.scenario.faults.pp_sensor_dead(t) {
            pp = f64::NAN;
        }
        self.sensed_pp = pp;
        let k = self.next_sample - 1;
        let (commands, observed) = match &mut self.driver {
            Driver::Schedule {
                open_from,
                open_until,
                spark_at,
            } => (
                Commands {
                    injector_open: (*open_from..*open_until).contains(&k),
                    spark: *spark_at == Some(k),
                    exhaust_open: false,
                },
                None,
            ),
            Driver::Controller(c) => {
                let out = c.on_sample(&Sample {
                    t_s: t,
                    pc_pa: pc,
                    pe_pa: pe,
                    pp_pa: pp,
                });
                while let Some(rec) = c.take_completed_cycle() {
                    self.cycles.push(cycle_summary(&rec));
                }
                (out.commands, Some(out.events))
            }
        };
        // What the controller detected (the command edges are logged below, from the commands).
        for e in observed.iter().flat_map(|o| o.iter()) {
            use flpec_control::Event;
            let detail = match e {
                Event::Spark
                | Event::InjectionStarted
                | Event::InjectionEnded
                | Event::ExhaustOpened
                | Event::ExhaustClosed => continue,
                Event::EndOfPumping => format!("sensed P_e {pe:.0} Pa, P_p {pp:.0} Pa"),
                Event::Recovery => observed
                    .and_then(|o| o.recovery)
                    .map_or(String::new(), |r| r.as_str().to_string()),
                _ => String::new(),
            };
            for r in self.recorders.iter_mut() {
                r.event(t, e.as_str(), &detail)?;
            }
        }
        let changed = commands != self.held;
        self.spark_in_period = commands.spark;
        if !changed {
            return Ok(false);
        }
        let log = |on: bool, was: bool, start: &'static str, stop: &'static str| {
            if on && !was {
                Some(start)
            } else if !on && was {
                Some(stop)
            } else {
                None
            }
        };
        let mut names = Vec::new();
        names.extend(log(
            commands.injector_open,
            self.held.injector_open,
            "injection_start",
            "injection_stop",
        ));
        names.extend(log(
            commands.exhaust_open,
            self.held.exhaust_open,
            "exhaust_open",
            "exhaust_close",
        ));
        for n in names {
            for r in self.recorders.iter_mut() {
                r.event(t, n, "")?;
            }
        }
        self.held = commands;
        self.engine.set_inputs(Inputs {
            injector_open: commands.injector_open,
            exhaust_solenoid_on: commands.exhaust_open,
            combustion_valve_held_shut: false,
        });
        if commands.spark && self.scenario.faults.misfires(self.sparks.len() as u32) {
            let a = self.engine.layout().accumulators;
            self.sparks.push(SparkMark {
                misfire: true,
                combustion: CombustionSummary {
                    t_spark_s: t,
                    peak_pc_pa: ev.pc_pa,
                    t_peak_pc_s: t,
                    ..Default::default()
                },
                reservoir_at_spark_kg: self.engine.reservoir_mass_out_kg(&self.y),
                heat_at_spark_j: self.y[a + flpec_model::engine::layout::acc::HEAT_RELEASED],
            });
            for r in self.recorders.iter_mut() {
                r.event(
                    t,
                    "misfire",
                    "spark commanded, no ignition (faults.misfire_sparks)",
                )?;
            }
        } else if commands.spark {
            let a = self.engine.layout().accumulators;
            let spark = self.engine.spark(t, &mut self.y);
            self.fuel_energy_j += spark.charge_energy_j;
            self.sparks.push(SparkMark {
                misfire: false,
                combustion: CombustionSummary {
                    t_spark_s: t,
                    charge_kg: spark.charge_kg,
                    ec_j: spark.charge_energy_j,
                    peak_pc_pa: ev.pc_pa,
                    t_peak_pc_s: t,
                    ..Default::default()
                },
                reservoir_at_spark_kg: self.engine.reservoir_mass_out_kg(&self.y),
                heat_at_spark_j: self.y[a + flpec_model::engine::layout::acc::HEAT_RELEASED],
            });
            let detail = format!(
                "E_c {:.3} J from {:.4e} kg",
                spark.charge_energy_j, spark.charge_kg
            );
            for r in self.recorders.iter_mut() {
                r.event(t, "spark", &detail)?;
            }
        }
        self.settle(t, &[])?;
        self.solver.reset(&self.engine, t, &self.y)?;
        self.command_restarts += 1;
        Ok(true)
    }

    fn track_peaks(&mut self, t: f64, pc: f64, xv: f64) {
        if let Some(mark) = self.sparks.last_mut() {
            let c = &mut mark.combustion;
            if pc > c.peak_pc_pa {
                c.peak_pc_pa = pc;
                c.t_peak_pc_s = t;
            }
            c.max_valve_lift_m = c.max_valve_lift_m.max(xv);
        }
    }

    fn track_peaks_at_step_end(&mut self) -> Result<(), Failure> {
        let t = self.solver.t();
        let ev = self
            .engine
            .evaluate(self.solver.y())
            .map_err(|e| Failure::NonPhysical {
                t,
                what: e.to_string(),
            })?;
        self.track_peaks(t, ev.pc_pa, ev.xv_m);
        Ok(())
    }

    fn output_row(&mut self, t: f64) -> Result<(), Failure> {
        self.state_at(t)?;
        self.engine
            .outputs(&self.y, &mut self.outputs)
            .map_err(|e| Failure::NonPhysical {
                t,
                what: e.to_string(),
            })?;
        self.row.clear();
        self.row.push(t);
        self.row.extend_from_slice(&self.outputs);
        let b = |v: bool| if v { 1.0 } else { 0.0 };
        if self.scenario.kind == Kind::ClosedLoop {
            self.row.push(self.sensed_pp);
            self.row.push(b(self.held.injector_open));
            self.row.push(b(self.held.exhaust_open));
        } else {
            self.row.push(b(self.held.injector_open));
        }
        self.row.push(b(self.spark_in_period));
        for r in self.recorders.iter_mut() {
            r.row(&self.row)?;
        }
        Ok(())
    }

    fn summary(&mut self, failure: Option<Failure>, wall_time_s: f64) -> Summary {
        let t_reached = self.solver.t();
        let y_end = self.solver.y().to_vec();
        let balance = self.engine.balance(&self.y0, &y_end, self.fuel_energy_j);
        let heat_end = self.engine.heat_released_j(&y_end);
        let reservoir_end = self.engine.reservoir_mass_out_kg(&y_end);
        let n = self.sparks.len();
        let mut combustion = Vec::with_capacity(n);
        for i in 0..n {
            if self.sparks[i].misfire {
                continue;
            }
            // The combustion lasts until the next spark that fires.
            let heat_next = self.sparks[i + 1..]
                .iter()
                .find(|m| !m.misfire)
                .map_or(heat_end, |m| m.heat_at_spark_j);
            let mut c = self.sparks[i].combustion.clone();
            c.heat_released_j = heat_next - self.sparks[i].heat_at_spark_j;
            combustion.push(c);
        }
        let (cycles, converged) = if let Driver::Controller(c) = &self.driver {
            let mut cycles = std::mem::take(&mut self.cycles);
            if let Some(rec) = c.current_cycle() {
                if cycles.last().is_none_or(|l| l.index < rec.index) {
                    cycles.push(cycle_summary(&rec));
                }
            }
            for cy in cycles.iter_mut() {
                let i = cy.index as usize;
                if let Some(mark) = self.sparks.get(i) {
                    cy.misfire = mark.misfire;
                    cy.peak_pc_pa = mark.combustion.peak_pc_pa;
                    cy.pumped_mass_kg = self
                        .sparks
                        .get(i + 1)
                        .map(|next| next.reservoir_at_spark_kg - mark.reservoir_at_spark_kg);
                }
            }
            let tail: Vec<f64> = cycles
                .iter()
                .rev()
                .take(5)
                .map(|c| c.injection_duration_s)
                .collect();
            let converged =
                (!tail.is_empty()).then(|| tail.iter().sum::<f64>() / tail.len() as f64);
            (Some(cycles), converged)
        } else {
            (None, None)
        };
        let st = self.solver.stats();
        let sc = self.scenario;
        let isothermal_work_j = reservoir_end
            * sc.gas.r_j_per_kg_k
            * sc.ambient.temperature_k
            * (sc.supply.pressure_pa / sc.ambient.pressure_pa).ln();
        let performance = Performance {
            pumped_mass_kg: reservoir_end,
            fuel_energy_j: self.fuel_energy_j,
            supply_mass_used_kg: balance.mass.supply_in_kg,
            isothermal_work_j,
            isothermal_efficiency: if self.fuel_energy_j > 0.0 {
                isothermal_work_j / self.fuel_energy_j
            } else {
                0.0
            },
            net_delivered_kg: reservoir_end - balance.mass.supply_in_kg,
            spark_rate_hz: if t_reached > 0.0 {
                combustion.len() as f64 / t_reached
            } else {
                0.0
            },
        };
        Summary {
            scenario: self.scenario.name.clone(),
            kind: self.scenario.kind.as_str().into(),
            complete: failure.is_none(),
            failure: failure.map(|f| f.to_string()),
            t_end_s: self.t_end,
            t_reached_s: t_reached,
            solver: SolverSummary {
                method: self.solver.method().name().into(),
                steps: st.steps,
                rejected_steps: st.rejected_steps,
                rhs_evaluations: st.rhs_evaluations,
                jacobian_evaluations: st.jacobian_evaluations,
                lu_factorisations: st.lu_factorisations,
                events: st.events,
                command_restarts: self.command_restarts,
            },
            wall_time_s,
            mass_balance: balance.mass,
            energy_balance: balance.energy,
            combustion,
            cycles,
            converged_injection_duration_s: converged,
            pumped_mass_kg: reservoir_end,
            performance,
        }
    }
}

fn cycle_summary(rec: &flpec_control::CycleRecord) -> CycleSummary {
    CycleSummary {
        index: rec.index,
        t_spark_s: rec.t_spark_s,
        period_s: rec.period_s,
        injection_duration_s: rec.injection_duration_s,
        max_pp_pa: rec.max_pp_pa,
        pe_at_pump_end_pa: rec.pe_at_pump_end_pa,
        pumped: rec.pumped,
        pumped_mass_kg: None,
        next_injection_s: rec.next_injection_s,
        t_end_of_stroke_s: rec.t_end_of_stroke_s,
        recovery: rec.recovery.map(|r| r.as_str().to_string()),
        peak_pc_pa: 0.0,
        misfire: false,
    }
}
