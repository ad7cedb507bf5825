//! The run loop: advance the plant from sample instant to sample instant, hand each sample to
//! the controller, apply its commands exactly at the sample instant (zero-order hold), and
//! emit everything that happens as a typed stream to the observers.
//!
//! Samples and trace rows are read from the plant at their instants; the plant's integrator
//! is not forced onto the 10 kHz grid (see [`flpec_model::plant`] for the rollback at a
//! command change). Instants are `k dt`, computed from their index (never accumulated), and a
//! sample comes before a row at the same instant.

mod error;
mod events;

pub use error::SimError;
pub use events::{CommandEdge, Observer, RunEvent, SparkRecord};

use std::cmp::Ordering;
use std::time::Instant;

use flpec_control::{
    Commands, Controller, IterativeController, PulsePauseController, Sample, Schedule,
};
use flpec_model::plant::{Actuators, Applied, PlantEvent};
use flpec_model::Plant;
use flpec_ode::Options;

use crate::scenario::{ControllerType, Kind, Scenario, ScenarioError};
use crate::sensors::Sensors;
use crate::summary::{RunEnd, Summary, SummaryBuilder};
use error::Failure;

/// The controller a scenario chooses, built from its settings.
pub fn controller_for(scenario: &Scenario) -> Result<Box<dyn Controller>, ScenarioError> {
    let dt_sample = 1.0 / scenario.sensors.sample_rate_hz;
    let config_error = |e: flpec_control::ConfigError| ScenarioError::Range {
        origin: String::new(),
        key: format!("controller.{}", e.field),
        value: e.value.to_string(),
        allowed: e.to_string(),
    };
    let controller: Box<dyn Controller> = match scenario.controller_type() {
        ControllerType::Iterative => Box::new(
            IterativeController::new(scenario.controller_config())
                .map_err(config_error)?
                .with_supply_pressure_source(scenario.supply_pressure_source()),
        ),
        ControllerType::OnDemand => Box::new(
            PulsePauseController::new(scenario.pulse_pause_config()).map_err(config_error)?,
        ),
        ControllerType::Schedule => {
            let s = &scenario.schedule;
            Box::new(
                Schedule::new(
                    dt_sample,
                    s.injection_start_s,
                    s.injection_duration_s,
                    s.spark_s,
                )
                .map_err(|e| ScenarioError::Range {
                    origin: String::new(),
                    key: format!("schedule.{}", e.field),
                    value: e.value.to_string(),
                    allowed: "finite and >= 0".into(),
                })?,
            )
        }
    };
    // [hil] actuation_delay_samples (issue 28); at 0 the controller itself.
    let delay = scenario.hil.actuation_delay_samples;
    Ok(crate::hil::with_actuation_delay(controller, delay))
}

/// The plant a scenario describes, at `t = 0`, with the run's horizon set.
pub fn plant_for(scenario: &Scenario) -> Result<Plant, SimError> {
    let s = &scenario.simulation;
    let options = Options {
        method: scenario.method()?,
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
    let mut plant = Plant::new(scenario.plant(), scenario.kind.configuration(), options)?;
    plant.set_horizon(s.t_end_s)?;
    plant.set_land_on_targets(s.land_on_samples);
    plant.set_budget(flpec_model::plant::Budget {
        max_steps: s.max_steps,
        max_wall_s: s.max_wall_s,
    });
    Ok(plant)
}

/// The trace's columns for `scenario` on `plant`.
fn columns(scenario: &Scenario, plant: &Plant) -> Vec<String> {
    let mut columns: Vec<String> = vec!["t_s".into()];
    columns.extend(plant.engine().output_names().iter().map(|s| s.to_string()));
    if scenario.kind == Kind::ClosedLoop {
        columns.push("pp_sensor_pa".into());
        if scenario.reservoir.is_finite() {
            columns.push("p_reservoir_sensor_pa".into());
        }
        columns.extend(["injector_open".into(), "exhaust_open".into()]);
    } else {
        columns.push("injector_open".into());
    }
    columns.push("spark".into());
    columns
}

/// Run a scenario with the controller it chooses, feeding `observers`. A run that fails
/// part-way returns `Ok` with `complete = false` and the failure named in the summary; `Err`
/// means it could not start.
pub fn run(scenario: &Scenario, observers: &mut [&mut dyn Observer]) -> Result<Summary, SimError> {
    let controller = controller_for(scenario)?;
    run_with(scenario, controller, observers)
}

/// How a run reports, beyond its summary.
#[derive(Clone, Debug)]
pub struct RunOptions<'p> {
    /// Emit a [`RunEvent::Row`] at every `simulation.output_interval_s` (default `true`).
    /// Studies and fits that need only the summary turn it off: the rows are most of a run's
    /// output cost.
    pub trace: bool,
    /// Extra instants \[s\], ascending, within `[0, t_end_s]`, at which a
    /// [`RunEvent::Probe`] carries the trace's columns (read from the dense output, so they
    /// cost no steps): measured data's time stamps, for a fit.
    pub probes_s: &'p [f64],
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        RunOptions {
            trace: true,
            probes_s: &[],
        }
    }
}

/// Run a scenario with any controller (one written outside this workspace too), feeding
/// `observers`. As [`run`] otherwise.
pub fn run_with(
    scenario: &Scenario,
    controller: Box<dyn Controller>,
    observers: &mut [&mut dyn Observer],
) -> Result<Summary, SimError> {
    run_with_options(scenario, controller, &RunOptions::default(), observers)
}

/// [`run_with`], reporting as `options` say.
pub fn run_with_options(
    scenario: &Scenario,
    mut controller: Box<dyn Controller>,
    options: &RunOptions<'_>,
    observers: &mut [&mut dyn Observer],
) -> Result<Summary, SimError> {
    let t_end = scenario.simulation.t_end_s;
    if let Some(bad) = options
        .probes_s
        .windows(2)
        .find(|w| {
            !matches!(
                w[0].partial_cmp(&w[1]),
                Some(Ordering::Less | Ordering::Equal)
            )
        })
        .map(|w| w[1])
        .or_else(|| {
            options
                .probes_s
                .iter()
                .copied()
                .find(|t| !(0.0..=t_end).contains(t))
        })
    {
        return Err(SimError::Scenario(ScenarioError::Range {
            origin: String::new(),
            key: "probe time".into(),
            value: format!("{bad:e}"),
            allowed: format!("ascending, within [0, t_end_s = {t_end:e}] s"),
        }));
    }
    let wall = Instant::now();
    let plant = plant_for(scenario)?;
    let columns = columns(scenario, &plant);
    let mut builder = SummaryBuilder::new(scenario);
    let mut run = RunLoop {
        scenario,
        plant,
        controller: controller.as_mut(),
        sensors: Sensors::new(&scenario.sensors),
        dt_sample: 1.0 / scenario.sensors.sample_rate_hz,
        dt_out: scenario.simulation.output_interval_s,
        t_end: scenario.simulation.t_end_s,
        held: Commands::default(),
        spark_in_period: false,
        sensed_pp: scenario.ambient.pressure_pa,
        sensed_pr: f64::NAN,
        next_load_change_s: if scenario.loads.is_empty() {
            f64::INFINITY
        } else {
            0.0
        },
        loads_open: 0,
        load_demands: vec![0.0; scenario.loads.len()],
        sparks_commanded: 0,
        row: Vec::with_capacity(columns.len()),
        outputs: Vec::with_capacity(columns.len()),
        plant_events: Vec::with_capacity(64),
        trace: options.trace,
        probes_s: options.probes_s,
        builder: &mut builder,
        observers,
    };
    run.emit(&RunEvent::Start { columns: &columns })?;
    let failure = run.integrate().err();
    if let Some(f) = &failure {
        let reason = f.to_string();
        let t_s = run.plant.t_s();
        run.emit(&RunEvent::Incomplete {
            t_s,
            reason: &reason,
        })?;
    }
    let end = RunEnd {
        t_reached_s: run.plant.t_s(),
        balance: run.plant.balance(),
        stats: run.plant.stats(),
        method: run.plant.method().name(),
        reservoir_mass_out_kg: run.plant.engine().reservoir_mass_out_kg(run.plant.state()),
        heat_released_j: run.plant.engine().heat_released_j(run.plant.state()),
        current_cycle: run.controller.current_cycle(),
        failure: failure.map(|f| f.to_string()),
        wall_time_s: wall.elapsed().as_secs_f64(),
        ledger_start: run.plant.engine().energy_ledger(run.plant.initial_state()),
        ledger_end: run.plant.engine().energy_ledger(run.plant.state()),
        supply_integrals: (0..flpec_model::engine::layout::supply_acc::COUNT)
            .map(|k| run.plant.engine().supply_integral(run.plant.state(), k))
            .collect(),
    };
    let observers = run.observers;
    let summary = builder.finish(end);
    for o in observers.iter_mut() {
        o.finish(&summary)?;
    }
    Ok(summary)
}

struct RunLoop<'a, 'o, 'b> {
    scenario: &'a Scenario,
    plant: Plant,
    controller: &'a mut dyn Controller,
    sensors: Sensors,
    dt_sample: f64,
    dt_out: f64,
    t_end: f64,
    held: Commands,
    /// The commands of the current sample period carry the spark pulse (trace column).
    spark_in_period: bool,
    sensed_pp: f64,
    /// The reservoir sensor's last reading \[Pa\] (NaN without a finite reservoir).
    sensed_pr: f64,
    /// The next instant a load switches or a demand changes \[s\] (infinite: none).
    next_load_change_s: f64,
    loads_open: u64,
    load_demands: Vec<f64>,
    sparks_commanded: u32,
    row: Vec<f64>,
    outputs: Vec<f64>,
    plant_events: Vec<PlantEvent>,
    trace: bool,
    probes_s: &'a [f64],
    builder: &'a mut SummaryBuilder,
    observers: &'o mut [&'b mut dyn Observer],
}

impl RunLoop<'_, '_, '_> {
    fn emit(&mut self, event: &RunEvent<'_>) -> std::io::Result<()> {
        self.builder.on_event(event)?;
        for o in self.observers.iter_mut() {
            o.on_event(event)?;
        }
        Ok(())
    }

    /// Every sample, output and probe instant in time order (at one instant: the sample,
    /// then the row, then the probe), then the end time.
    fn integrate(&mut self) -> Result<(), Failure> {
        let (mut next_sample, mut next_out, mut next_probe) = (0u64, 0u64, 0usize);
        loop {
            let ts = next_sample as f64 * self.dt_sample;
            let mut to = next_out as f64 * self.dt_out;
            if (to - self.t_end).abs() < 1e-9 * self.dt_out {
                to = self.t_end; // the last row lands on the end time, not a rounding past it
            }
            let sample_due = ts < self.t_end;
            let out_due = self.trace && to <= self.t_end;
            if let Some(&tp) = self.probes_s.get(next_probe) {
                if (!sample_due || tp < ts) && (!out_due || tp < to) {
                    next_probe += 1;
                    self.advance_to(tp)?;
                    self.output_row(tp, true)?;
                    continue;
                }
            }
            if sample_due && (ts <= to || !out_due) {
                next_sample += 1;
                self.advance_to(ts)?;
                self.sample(ts)?;
                self.emit(&RunEvent::Progress {
                    t_s: ts,
                    t_end_s: self.t_end,
                })?;
            } else if out_due {
                next_out += 1;
                self.advance_to(to)?;
                self.output_row(to, false)?;
            } else {
                break;
            }
        }
        self.advance_to(self.t_end)?;
        Ok(())
    }

    fn advance_to(&mut self, t: f64) -> Result<(), Failure> {
        // The loads' switchings and demand changes are discontinuities: each is applied at its
        // own instant, through the plant, like a command.
        while self.next_load_change_s <= t {
            let ts = self.next_load_change_s;
            let result = self.plant.advance_to(ts);
            self.forward_plant_events()?;
            result?;
            self.apply_loads(ts)?;
        }
        let result = self.plant.advance_to(t);
        self.forward_plant_events()?; // what happened up to the failure is kept
        Ok(result?)
    }

    /// The loads' inputs at `t` held from `t` on; the next change found.
    fn apply_loads(&mut self, t: f64) -> Result<(), Failure> {
        let mut next = f64::INFINITY;
        self.loads_open = 0;
        for (k, load) in self.scenario.loads.iter().enumerate() {
            if load.is_open_at(t) {
                self.loads_open |= 1u64 << k;
            }
            next = next.min(load.next_switch_after(t));
            if let Some(rows) = self.scenario.load_profiles.get(k).filter(|r| !r.is_empty()) {
                self.load_demands[k] = crate::scenario::profile::demand_at(rows, t);
                next = next.min(crate::scenario::profile::next_change_after(rows, t));
            }
        }
        self.next_load_change_s = if next > self.t_end {
            f64::INFINITY
        } else {
            next
        };
        self.plant.set_loads(self.loads_open, &self.load_demands)?;
        self.forward_plant_events()?;
        Ok(())
    }

    /// Move the plant's queued events into `self.plant_events` (a buffer reused all run).
    fn take_plant_events(&mut self) -> Vec<PlantEvent> {
        let mut events = std::mem::take(&mut self.plant_events);
        events.clear();
        events.extend(self.plant.drain_events());
        events
    }

    fn emit_plant_events(&mut self, events: Vec<PlantEvent>) -> std::io::Result<()> {
        let result = events
            .iter()
            .try_for_each(|e| self.emit(&RunEvent::Plant(e)));
        self.plant_events = events;
        result
    }

    fn forward_plant_events(&mut self) -> std::io::Result<()> {
        let events = self.take_plant_events();
        self.emit_plant_events(events)
    }

    /// One sample instant: sense, decide, apply.
    fn sample(&mut self, t: f64) -> Result<(), Failure> {
        let truth = *self.plant.evaluation();
        let (pc, pe, mut pp) = self.sensors.sample(truth.pc_pa, truth.pe_pa, truth.pp_pa);
        if self.scenario.faults.pp_sensor_dead(t) {
            pp = f64::NAN;
        }
        self.sensed_pp = pp;
        if self.scenario.reservoir.is_finite() {
            self.sensed_pr = self.sensors.sample_reservoir(truth.pr_pa);
        }
        let sensed = Sample {
            t_s: t,
            pc_pa: pc,
            pe_pa: pe,
            pp_pa: pp,
            ps_pa: self.sensed_pr,
        };
        self.emit(&RunEvent::Sample {
            truth: &truth,
            sensed: &sensed,
        })?;
        let out = self.controller.on_sample(&sensed);
        while let Some(record) = self.controller.take_completed_cycle() {
            self.emit(&RunEvent::Cycle(&record))?;
        }
        for event in out.events.iter() {
            use flpec_control::Event;
            if matches!(
                event,
                Event::Spark
                    | Event::InjectionStarted
                    | Event::InjectionEnded
                    | Event::ExhaustOpened
                    | Event::ExhaustClosed
            ) {
                continue; // logged below from the commands themselves
            }
            self.emit(&RunEvent::Detected {
                t_s: t,
                event,
                recovery: out.events.recovery,
                sensed: &sensed,
            })?;
        }
        self.hold(t, out.commands, truth.pc_pa)
    }

    /// Hold `commands` from sample instant `t` on.
    fn hold(&mut self, t: f64, commands: Commands, pc_pa: f64) -> Result<(), Failure> {
        self.spark_in_period = commands.spark;
        if commands == self.held {
            return Ok(());
        }
        let edges = [
            (
                commands.injector_open,
                self.held.injector_open,
                CommandEdge::InjectionStart,
                CommandEdge::InjectionStop,
            ),
            (
                commands.exhaust_open,
                self.held.exhaust_open,
                CommandEdge::ExhaustOpen,
                CommandEdge::ExhaustClose,
            ),
        ];
        for (now, was, on, off) in edges {
            if now != was {
                let edge = if now { on } else { off };
                self.emit(&RunEvent::Command { t_s: t, edge })?;
            }
        }
        let rising_spark = commands.spark && !self.held.spark;
        if rising_spark {
            let misfires = self.scenario.faults.misfires(self.sparks_commanded);
            self.plant.set_ignition_fault(misfires);
            self.sparks_commanded += 1;
        }
        self.held = commands;
        let applied = self.plant.apply(Actuators {
            injector_open: commands.injector_open,
            exhaust_solenoid_on: commands.exhaust_open,
            spark: commands.spark,
        });
        // The spark is reported before what the reset map found at the same instant.
        let events = self.take_plant_events();
        if let Ok(Applied {
            ignition: Some(ignition),
            ..
        }) = applied
        {
            let engine = self.plant.engine();
            let y = self.plant.state();
            let ec_j = match ignition {
                flpec_model::plant::Ignition::Fired(sp) => sp.charge_energy_j,
                flpec_model::plant::Ignition::Misfired => 0.0,
            };
            let record = SparkRecord {
                t_s: t,
                ignition,
                pc_pa,
                reservoir_mass_out_kg: engine.reservoir_mass_out_kg(y),
                heat_released_j: engine.heat_released_j(y),
                fuel_energy_before_j: self.plant.fuel_energy_j() - ec_j,
                ledger: engine.energy_ledger(y),
            };
            self.emit(&RunEvent::Spark(&record))?;
        }
        self.emit_plant_events(events)?;
        applied?;
        Ok(())
    }

    /// A trace row at `t`, as a [`RunEvent::Row`] or (`probe`) a [`RunEvent::Probe`].
    fn output_row(&mut self, t: f64, probe: bool) -> Result<(), Failure> {
        self.plant.outputs(&mut self.outputs)?;
        if let Some(i) = self.outputs.iter().position(|v| !v.is_finite()) {
            let engine = self.plant.engine();
            let (name, id) = (engine.output_names()[i], engine.output_ids()[i]);
            let q = id.quantity();
            return Err(Failure::Plant(flpec_model::PlantError::NonPhysical {
                t_s: t,
                what: format!(
                    "{q} became non-finite; {} is governed by {} (output {name} = {})",
                    q.component.name, q.component.sections, self.outputs[i]
                ),
            }));
        }
        self.row.clear();
        self.row.push(t);
        self.row.extend_from_slice(&self.outputs);
        let b = |v: bool| if v { 1.0 } else { 0.0 };
        if self.scenario.kind == Kind::ClosedLoop {
            self.row.push(self.sensed_pp);
            if self.scenario.reservoir.is_finite() {
                self.row.push(self.sensed_pr);
            }
            self.row.push(b(self.held.injector_open));
            self.row.push(b(self.held.exhaust_open));
        } else {
            self.row.push(b(self.held.injector_open));
        }
        self.row.push(b(self.spark_in_period));
        let row = std::mem::take(&mut self.row);
        let emitted = if probe {
            self.emit(&RunEvent::Probe { values: &row })
        } else {
            self.emit(&RunEvent::Row { values: &row })
        };
        self.row = row;
        Ok(emitted?)
    }
}
