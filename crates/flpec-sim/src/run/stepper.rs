//! The closed loop (or the bare plant with its sensors) as an object stepped from outside:
//! [`Stepper::advance_to`] handles every sample, output and probe instant up to a time, in the
//! run loop's order, and stops the plant there. [`super::run_with_options`] is one call of it
//! to the end time; an FMU's `doStep` is one call per communication step; a controller outside
//! (plant-only) injects its commands with [`Stepper::set_commands`] between calls.
//!
//! Everything the stepper does is emitted as [`RunEvent`]s to the [`Observer`] passed to each
//! call, so the run's recorders and summary are fed exactly as before.
//!
//! ```
//! use flpec_sim::run::{NullObserver, Stepper};
//! use flpec_sim::Scenario;
//!
//! let scenario = Scenario::load("closed-loop", &["simulation.t_end_s=0.002".into()])?;
//! let mut stepper = Stepper::closed_loop(&scenario, &Default::default())?;
//! stepper.advance_to(0.001, &mut NullObserver)?;
//! let i = stepper.column("pp_pa").ok_or("no pp_pa column")?;
//! assert!(stepper.row_now()?[i] > 0.9e5);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::cmp::Ordering;

use flpec_control::{Commands, Controller, Sample};
use flpec_model::plant::{Actuators, Applied, PlantEvent};
use flpec_model::Plant;

use super::error::Failure;
use super::{cloneable_controller_for, columns, plant_for, CloneableController};
use super::{CommandEdge, RunEvent, RunOptions, SimError};
use super::{Observer, SparkRecord};
use crate::scenario::{Kind, Scenario, ScenarioError};
use crate::sensors::Sensors;

/// An observer that ignores everything (for callers that read the stepper's state instead).
#[derive(Clone, Copy, Debug, Default)]
pub struct NullObserver;

impl Observer for NullObserver {}

/// The controller a stepper holds: one from outside, or the scenario's own (which can be
/// copied, so that the stepper can be: [`Stepper::try_clone`]).
enum Held {
    Plain(Box<dyn Controller>),
    Cloneable(Box<dyn CloneableController>),
}

impl Held {
    fn as_mut(&mut self) -> &mut dyn Controller {
        match self {
            Held::Plain(c) => c.as_mut(),
            Held::Cloneable(c) => c.as_mut(),
        }
    }
    fn as_ref(&self) -> &dyn Controller {
        match self {
            Held::Plain(c) => c.as_ref(),
            Held::Cloneable(c) => c.as_ref(),
        }
    }
}

/// The plant, its sensors and (closed loop) the scenario's controller, advanced from outside.
pub struct Stepper {
    scenario: Scenario,
    plant: Plant,
    /// `None`: plant-only, the commands come from [`Stepper::set_commands`].
    controller: Option<Held>,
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
    columns: Vec<String>,
    row: Vec<f64>,
    outputs: Vec<f64>,
    plant_events: Vec<PlantEvent>,
    trace: bool,
    probes_s: Vec<f64>,
    next_sample: u64,
    next_out: u64,
    next_probe: usize,
}

impl Stepper {
    /// The closed loop of `scenario` with the controller it chooses, at `t = 0`.
    pub fn closed_loop(scenario: &Scenario, options: &RunOptions<'_>) -> Result<Stepper, SimError> {
        let controller = cloneable_controller_for(scenario)?;
        let mut stepper = Stepper::new(scenario, None, options)?;
        stepper.controller = Some(Held::Cloneable(controller));
        Ok(stepper)
    }

    /// The plant of `scenario` and its sensors, at `t = 0`, every command off: a controller
    /// outside sets the commands ([`Stepper::set_commands`]).
    pub fn plant_only(scenario: &Scenario, options: &RunOptions<'_>) -> Result<Stepper, SimError> {
        Stepper::new(scenario, None, options)
    }

    /// `scenario`'s plant driven by `controller` (`None`: by [`Stepper::set_commands`]).
    /// `Err` for probe instants that are not ascending within `[0, t_end_s]`, and for a plant
    /// that cannot start.
    pub fn new(
        scenario: &Scenario,
        controller: Option<Box<dyn Controller>>,
        options: &RunOptions<'_>,
    ) -> Result<Stepper, SimError> {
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
        let plant = plant_for(scenario)?;
        let columns = columns(scenario, &plant);
        Ok(Stepper {
            scenario: scenario.clone(),
            plant,
            controller: controller.map(Held::Plain),
            sensors: Sensors::new(&scenario.sensors),
            dt_sample: 1.0 / scenario.sensors.sample_rate_hz,
            dt_out: scenario.simulation.output_interval_s,
            t_end,
            held: Commands::default(),
            spark_in_period: false,
            sensed_pp: scenario.plant.ambient.pressure_pa,
            sensed_pr: f64::NAN,
            next_load_change_s: if scenario.plant.loads.is_empty() {
                f64::INFINITY
            } else {
                0.0
            },
            loads_open: 0,
            load_demands: vec![0.0; scenario.plant.loads.len()],
            sparks_commanded: 0,
            row: Vec::with_capacity(columns.len()),
            outputs: Vec::with_capacity(columns.len()),
            columns,
            plant_events: Vec::with_capacity(64),
            trace: options.trace,
            probes_s: options.probes_s.to_vec(),
            next_sample: 0,
            next_out: 0,
            next_probe: 0,
        })
    }

    /// The trace's column names (first `t_s`), as [`RunEvent::Start`] gives them.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// The index of the column named `name` in [`Stepper::columns`].
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// The plant (its state, balances and statistics at the current time).
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The controller, `None` for a plant-only stepper.
    pub fn controller(&self) -> Option<&dyn Controller> {
        self.controller.as_ref().map(Held::as_ref)
    }

    /// A copy of the stepper, state and all (the plant, its integrator, the sensors' noise
    /// generators, the controller): advancing the copy gives bit for bit what advancing the
    /// original would. `None` if its controller came from outside ([`Stepper::new`] with a
    /// controller) and so cannot be copied; [`Stepper::closed_loop`]'s and plant-only
    /// steppers always can.
    pub fn try_clone(&self) -> Option<Stepper> {
        let controller = match &self.controller {
            None => None,
            Some(Held::Cloneable(c)) => Some(Held::Cloneable(c.clone_box())),
            Some(Held::Plain(_)) => return None,
        };
        Some(Stepper {
            scenario: self.scenario.clone(),
            plant: self.plant.clone(),
            controller,
            sensors: self.sensors.clone(),
            dt_sample: self.dt_sample,
            dt_out: self.dt_out,
            t_end: self.t_end,
            held: self.held,
            spark_in_period: self.spark_in_period,
            sensed_pp: self.sensed_pp,
            sensed_pr: self.sensed_pr,
            next_load_change_s: self.next_load_change_s,
            loads_open: self.loads_open,
            load_demands: self.load_demands.clone(),
            sparks_commanded: self.sparks_commanded,
            columns: self.columns.clone(),
            row: self.row.clone(),
            outputs: self.outputs.clone(),
            plant_events: self.plant_events.clone(),
            trace: self.trace,
            probes_s: self.probes_s.clone(),
            next_sample: self.next_sample,
            next_out: self.next_out,
            next_probe: self.next_probe,
        })
    }

    /// The scenario it runs.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The current time \[s\].
    pub fn t_s(&self) -> f64 {
        self.plant.t_s()
    }

    /// The end time \[s\] (`simulation.t_end_s`): no call advances past it.
    pub fn t_end_s(&self) -> f64 {
        self.t_end
    }

    /// The sensors' sample period \[s\]: the instants `k dt` at which the controller runs and
    /// commands change.
    pub fn sample_period_s(&self) -> f64 {
        self.dt_sample
    }

    /// The commands held now.
    pub fn commands(&self) -> Commands {
        self.held
    }

    /// Every sample, output and probe instant up to `t_s` \[s\] (`<= t_end_s`) in time order
    /// (at one instant: the sample, then the row, then the probe), then the plant to `t_s`.
    /// What happened on the way is emitted to `out`. An `Err` leaves the stepper at the
    /// failure: it cannot be advanced further.
    pub fn advance_to(&mut self, t_s: f64, out: &mut dyn Observer) -> Result<(), Failure> {
        loop {
            let ts = self.next_sample as f64 * self.dt_sample;
            let mut to = self.next_out as f64 * self.dt_out;
            if (to - self.t_end).abs() < 1e-9 * self.dt_out {
                to = self.t_end; // the last row lands on the end time, not a rounding past it
            }
            let sample_due = ts < self.t_end && ts <= t_s;
            let out_due = self.trace && to <= self.t_end && to <= t_s;
            if let Some(&tp) = self.probes_s.get(self.next_probe) {
                if tp <= t_s && (!sample_due || tp < ts) && (!out_due || tp < to) {
                    self.next_probe += 1;
                    self.advance_plant(tp, out)?;
                    self.output_row(tp, true, out)?;
                    continue;
                }
            }
            if sample_due && (ts <= to || !out_due) {
                self.next_sample += 1;
                self.advance_plant(ts, out)?;
                self.sample(ts, out)?;
                out.on_event(&RunEvent::Progress {
                    t_s: ts,
                    t_end_s: self.t_end,
                })?;
            } else if out_due {
                self.next_out += 1;
                self.advance_plant(to, out)?;
                self.output_row(to, false, out)?;
            } else {
                break;
            }
        }
        self.advance_plant(t_s, out)
    }

    /// Plant-only: hold `commands` from the current time on (a spark's rising edge ignites
    /// here), as the run loop holds a controller's commands from its sample instant. The
    /// spark column of the trace shows `commands.spark` until the next call.
    pub fn set_commands(
        &mut self,
        commands: Commands,
        out: &mut dyn Observer,
    ) -> Result<(), Failure> {
        let t = self.plant.t_s();
        let pc = self.plant.evaluation().pc_pa;
        self.hold(t, commands, pc, out)
    }

    /// Hold an external demand out of the finite reservoir, `mdot_kg_per_s` \[kg/s\], from the
    /// current time on (an importer's model of what draws air; see
    /// [`flpec_model::Engine::set_external_demand`]): piecewise constant between calls, added
    /// to the scenario's `[[loads]]` and counted in the mass balance with them. Setting the
    /// value held changes nothing; a new value restarts the integrator here, like a command.
    /// `Err` for a value that is not finite and `>= 0`, or a plant without a finite reservoir.
    pub fn set_external_demand(
        &mut self,
        mdot_kg_per_s: f64,
        out: &mut dyn Observer,
    ) -> Result<(), Failure> {
        let result = self.plant.set_external_demand(mdot_kg_per_s);
        self.forward_plant_events(out)?;
        result?;
        Ok(())
    }

    /// The trace's columns at the current time, as a row of `trace.csv` would show them
    /// (`[0]` is `t_s`): the plant's outputs, the last sensor readings and the held
    /// commands. `Err` if an output is not finite.
    pub fn row_now(&mut self) -> Result<&[f64], Failure> {
        self.fill_row(self.plant.t_s())?;
        Ok(&self.row)
    }

    fn advance_plant(&mut self, t: f64, out: &mut dyn Observer) -> Result<(), Failure> {
        // The loads' switchings and demand changes are discontinuities: each is applied at its
        // own instant, through the plant, like a command.
        while self.next_load_change_s <= t {
            let ts = self.next_load_change_s;
            let result = self.plant.advance_to(ts);
            self.forward_plant_events(out)?;
            result?;
            self.apply_loads(ts, out)?;
        }
        let result = self.plant.advance_to(t);
        self.forward_plant_events(out)?; // what happened up to the failure is kept
        Ok(result?)
    }

    /// The loads' inputs at `t` held from `t` on; the next change found.
    fn apply_loads(&mut self, t: f64, out: &mut dyn Observer) -> Result<(), Failure> {
        let mut next = f64::INFINITY;
        self.loads_open = 0;
        for (k, load) in self.scenario.plant.loads.iter().enumerate() {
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
        self.forward_plant_events(out)?;
        Ok(())
    }

    /// Move the plant's queued events into `self.plant_events` (a buffer reused all run).
    fn take_plant_events(&mut self) -> Vec<PlantEvent> {
        let mut events = std::mem::take(&mut self.plant_events);
        events.clear();
        events.extend(self.plant.drain_events());
        events
    }

    fn emit_plant_events(
        &mut self,
        events: Vec<PlantEvent>,
        out: &mut dyn Observer,
    ) -> std::io::Result<()> {
        let result = events
            .iter()
            .try_for_each(|e| out.on_event(&RunEvent::Plant(e)));
        self.plant_events = events;
        result
    }

    fn forward_plant_events(&mut self, out: &mut dyn Observer) -> std::io::Result<()> {
        let events = self.take_plant_events();
        self.emit_plant_events(events, out)
    }

    /// One sample instant: sense, and (closed loop) decide and apply.
    fn sample(&mut self, t: f64, out: &mut dyn Observer) -> Result<(), Failure> {
        let truth = *self.plant.evaluation();
        let (pc, pe, mut pp) = self.sensors.sample(truth.pc_pa, truth.pe_pa, truth.pp_pa);
        if self.scenario.faults.pp_sensor_dead(t) {
            pp = f64::NAN;
        }
        self.sensed_pp = pp;
        if self.scenario.plant.reservoir.is_finite() {
            self.sensed_pr = self.sensors.sample_reservoir(truth.pr_pa);
        }
        let sensed = Sample {
            t_s: t,
            pc_pa: pc,
            pe_pa: pe,
            pp_pa: pp,
            ps_pa: self.sensed_pr,
        };
        out.on_event(&RunEvent::Sample {
            truth: &truth,
            sensed: &sensed,
        })?;
        let Some(controller) = self.controller.as_mut().map(Held::as_mut) else {
            return Ok(()); // plant-only: the commands come from outside
        };
        let decided = controller.on_sample(&sensed);
        out.on_event(&RunEvent::Decision {
            sensed: &sensed,
            commands: decided.commands,
        })?;
        while let Some(record) = controller.take_completed_cycle() {
            out.on_event(&RunEvent::Cycle(&record))?;
        }
        for event in decided.events.iter() {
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
            out.on_event(&RunEvent::Detected {
                t_s: t,
                event,
                recovery: decided.events.recovery,
                sensed: &sensed,
            })?;
        }
        self.hold(t, decided.commands, truth.pc_pa, out)
    }

    /// Hold `commands` from sample instant `t` on.
    fn hold(
        &mut self,
        t: f64,
        commands: Commands,
        pc_pa: f64,
        out: &mut dyn Observer,
    ) -> Result<(), Failure> {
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
                out.on_event(&RunEvent::Command { t_s: t, edge })?;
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
            out.on_event(&RunEvent::Spark(&record))?;
        }
        self.emit_plant_events(events, out)?;
        applied?;
        Ok(())
    }

    /// `self.row` = the trace's columns at `t`; `Err` naming the first non-finite output.
    fn fill_row(&mut self, t: f64) -> Result<(), Failure> {
        self.plant.outputs(&mut self.outputs);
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
            if self.scenario.plant.reservoir.is_finite() {
                self.row.push(self.sensed_pr);
            }
            self.row.push(b(self.held.injector_open));
            self.row.push(b(self.held.exhaust_open));
        } else {
            self.row.push(b(self.held.injector_open));
        }
        self.row.push(b(self.spark_in_period));
        Ok(())
    }

    /// A trace row at `t`, as a [`RunEvent::Row`] or (`probe`) a [`RunEvent::Probe`].
    fn output_row(&mut self, t: f64, probe: bool, out: &mut dyn Observer) -> Result<(), Failure> {
        self.fill_row(t)?;
        let row = &self.row;
        let emitted = if probe {
            out.on_event(&RunEvent::Probe { values: row })
        } else {
            out.on_event(&RunEvent::Row { values: row })
        };
        Ok(emitted?)
    }
}
