//! One FMU instance, whatever the FMI version: its state machine, its variables' values and
//! the stepper inside. Every refusal is an `Err` with a message naming the variable or the
//! call; the FMI layers turn it into an error status and a logged message.

use flpec_control::Commands;
use flpec_sim::run::{NullObserver, RunOptions, Stepper};
use flpec_sim::scenario::ScenarioBase;

use crate::describe::{self, MODE_FILE, SCENARIO_FILE};
use crate::model::{Command, Fmi, Model, Role, Source, Ty};

/// A status, numbered as both FMI versions number theirs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(i32)]
pub enum Status {
    /// `fmi2OK` / `fmi3OK`.
    Ok = 0,
    /// `fmi2Warning` / `fmi3Warning`.
    Warning = 1,
    /// `fmi2Discard` / `fmi3Discard`.
    Discard = 2,
    /// `fmi2Error` / `fmi3Error`.
    Error = 3,
    /// `fmi2Fatal` / `fmi3Fatal`.
    Fatal = 4,
}

/// Where the instance is in the FMI state machine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// After instantiation: start values may be set.
    Instantiated,
    /// Initialisation mode: start values may still be set; outputs may be read.
    Initialization,
    /// Step mode: `doStep`.
    Step,
    /// After `terminate`: values may be read.
    Terminated,
    /// A step failed (the plant could not advance): values may be read, nothing else.
    Failed,
}

/// A copy of an instance's state (`fmi2GetFMUstate` / `fmi3GetFMUState`): the values, the
/// state machine's phase and the stepper (plant, integrator, sensors, controller) whole, so
/// that setting it back and stepping gives bit for bit what stepping from it first gave.
pub struct Saved {
    values: Vec<f64>,
    phase: Phase,
    start_s: f64,
    stop_s: Option<f64>,
    stepper: Option<Stepper>,
    dirty: bool,
}

/// A copy of a stepper, or the reason there is none.
fn copy(stepper: &Option<Stepper>) -> Result<Option<Stepper>, String> {
    match stepper {
        None => Ok(None),
        Some(s) => s.try_clone().map(Some).ok_or_else(|| {
            "the FMU state cannot be copied: the controller inside is not copyable".to_string()
        }),
    }
}

/// A logger: (status, category, message).
pub type Log = Box<dyn Fn(Status, &str, &str)>;

/// One instance of the FMU.
pub struct Instance {
    /// The FMI version it was instantiated through.
    pub fmi: Fmi,
    model: Model,
    log: Log,
    /// Log the `logAll` messages (errors are always logged).
    pub logging_on: bool,
    /// By variable index: parameters' and inputs' values as set, outputs' last values.
    values: Vec<f64>,
    phase: Phase,
    start_s: f64,
    stop_s: Option<f64>,
    stepper: Option<Stepper>,
    /// The parameters changed since the stepper was built.
    dirty: bool,
}

impl Instance {
    /// Read the FMU's resources in `resource_dir` and check them against `token` (the GUID /
    /// instantiation token of the modelDescription the importer read).
    pub fn new(
        fmi: Fmi,
        resource_dir: &std::path::Path,
        token: &str,
        log: Log,
        logging_on: bool,
    ) -> Result<Instance, (Log, String)> {
        let read = |name: &str| {
            std::fs::read_to_string(resource_dir.join(name))
                .map_err(|e| format!("cannot read resources/{name} of the FMU: {e}"))
        };
        let loaded = (|| {
            let text = read(SCENARIO_FILE)?;
            let mode_text = read(MODE_FILE)?;
            let mode: toml::Table = mode_text
                .parse()
                .map_err(|e| format!("resources/{MODE_FILE}: {e}"))?;
            let plant_only = match mode.get("mode").and_then(|m| m.as_str()) {
                Some("closed-loop") => false,
                Some("plant-only") => true,
                _ => {
                    return Err(format!(
                        "resources/{MODE_FILE}: mode must be \"closed-loop\" or \"plant-only\""
                    ))
                }
            };
            let expected = describe::token(
                fmi,
                if plant_only {
                    "plant-only"
                } else {
                    "closed-loop"
                },
                &text,
            );
            if expected != token {
                return Err(format!(
                    "the instantiation token {token} is not this FMU's ({expected}): the \
                     modelDescription.xml does not belong to these resources"
                ));
            }
            let scenario = ScenarioBase::from_toml(&format!("resources/{SCENARIO_FILE}"), &text)
                .and_then(|base| base.at(&[]))
                .map_err(|e| e.to_string())?;
            Model::new(&scenario, plant_only).map_err(|e| e.to_string())
        })();
        match loaded {
            Ok(model) => {
                let values = model.vars.iter().map(|v| v.start).collect();
                Ok(Instance {
                    fmi,
                    model,
                    log,
                    logging_on,
                    values,
                    phase: Phase::Instantiated,
                    start_s: 0.0,
                    stop_s: None,
                    stepper: None,
                    dirty: true,
                })
            }
            Err(m) => Err((log, m)),
        }
    }

    /// Log `message` under `status` (errors always; the rest when logging is on).
    pub fn log(&self, status: Status, message: &str) {
        let category = match status {
            Status::Ok => "logAll",
            Status::Warning => "logStatusWarning",
            _ => "logStatusError",
        };
        if status != Status::Ok || self.logging_on {
            (self.log)(status, category, message);
        }
    }

    /// `Err(message)` logged as an error: the status to return.
    pub fn status(&self, result: Result<(), String>) -> Status {
        match result {
            Ok(()) => Status::Ok,
            Err(m) => {
                self.log(Status::Error, &m);
                Status::Error
            }
        }
    }

    /// The phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Mark the instance failed (after a caught panic).
    pub fn fail(&mut self) {
        self.phase = Phase::Failed;
    }

    /// The simulated time \[s\] (the start time before initialisation).
    pub fn time_s(&self) -> f64 {
        self.stepper.as_ref().map_or(self.start_s, |s| s.t_s())
    }

    fn require(&self, allowed: &[Phase], call: &str) -> Result<(), String> {
        if allowed.contains(&self.phase) {
            Ok(())
        } else {
            Err(format!(
                "{call} is not allowed in the {:?} state (allowed in: {:?})",
                self.phase, allowed
            ))
        }
    }

    /// `setupExperiment` (FMI 2.0) or the experiment half of `enterInitializationMode`
    /// (FMI 3.0). The importer's tolerance is not used: the scenario's `simulation.rtol` and
    /// `simulation.atol` (parameters) decide the integrator's.
    pub fn setup(&mut self, start_s: f64, stop_s: Option<f64>) -> Result<(), String> {
        self.require(&[Phase::Instantiated], "setupExperiment")?;
        if start_s != 0.0 {
            return Err(format!(
                "startTime = {start_s} s: the plant starts at rest at t = 0 s (startTime must be 0)"
            ));
        }
        if let Some(stop) = stop_s {
            if !(stop.is_finite() && stop > 0.0) {
                return Err(format!("stopTime = {stop} s: allowed (0, 1e4] s"));
            }
        }
        self.start_s = start_s;
        self.stop_s = stop_s;
        self.dirty = true;
        Ok(())
    }

    /// `enterInitializationMode`.
    pub fn enter_initialization(&mut self) -> Result<(), String> {
        self.require(&[Phase::Instantiated], "enterInitializationMode")?;
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// `exitInitializationMode`: the start values are checked (as a scenario file's values
    /// are) and the plant built and sampled at `t = 0`.
    pub fn exit_initialization(&mut self) -> Result<(), String> {
        self.require(&[Phase::Initialization], "exitInitializationMode")?;
        self.build()?;
        self.phase = Phase::Step;
        Ok(())
    }

    /// `terminate`.
    pub fn terminate(&mut self) -> Result<(), String> {
        self.require(&[Phase::Step, Phase::Failed], "terminate")?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    /// `getFMUstate`: a copy of everything a later step reads (into `into` if given, as FMI
    /// lets an importer reuse a state it got before).
    pub fn get_state(&self, into: Option<&mut Saved>) -> Result<Option<Saved>, String> {
        let saved = Saved {
            values: self.values.clone(),
            phase: self.phase,
            start_s: self.start_s,
            stop_s: self.stop_s,
            stepper: copy(&self.stepper)?,
            dirty: self.dirty,
        };
        match into {
            Some(old) => {
                *old = saved;
                Ok(None)
            }
            None => Ok(Some(saved)),
        }
    }

    /// `setFMUstate`: back to `saved` (from [`Instance::get_state`] of this FMU).
    pub fn set_state(&mut self, saved: &Saved) -> Result<(), String> {
        if saved.values.len() != self.values.len() {
            return Err(format!(
                "setFMUstate: the state has {} variables, this FMU {}: not a state of this FMU",
                saved.values.len(),
                self.values.len()
            ));
        }
        self.stepper = copy(&saved.stepper)?;
        self.values.clone_from(&saved.values);
        self.phase = saved.phase;
        self.start_s = saved.start_s;
        self.stop_s = saved.stop_s;
        self.dirty = saved.dirty;
        Ok(())
    }

    /// `reset`: back to the state after instantiation, every value at its start.
    pub fn reset(&mut self) {
        self.values = self.model.vars.iter().map(|v| v.start).collect();
        self.phase = Phase::Instantiated;
        self.stepper = None;
        self.start_s = 0.0;
        self.stop_s = None;
        self.dirty = true;
    }

    /// The stepper from the current start values, at `t = 0` after its first sample.
    fn build(&mut self) -> Result<(), String> {
        if !self.dirty && self.stepper.is_some() {
            return Ok(());
        }
        let mut numbers: Vec<(&str, f64)> = self
            .model
            .vars
            .iter()
            .zip(&self.values)
            .filter(|(v, x)| v.role == Role::Parameter && x.to_bits() != v.start.to_bits())
            .map(|(v, x)| (v.name.as_str(), *x))
            .collect();
        let base = &self.model.scenario;
        if let Some(stop) = self.stop_s.filter(|s| *s != base.simulation.t_end_s) {
            numbers.push(("simulation.t_end_s", stop));
        }
        let scenario = if numbers.is_empty() {
            base.clone()
        } else {
            let listed: Vec<String> = numbers.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            self.log(
                Status::Ok,
                &format!(
                    "start values changed from the scenario's: {}",
                    listed.join(", ")
                ),
            );
            base.with_numbers("start value (stopTime sets simulation.t_end_s)", &numbers)
                .map_err(|e| e.to_string())?
        };
        let options = RunOptions {
            trace: true, // the plant stops at the trace's instants as `flpec run`'s does
            probes_s: &[],
        };
        let stepper = if self.model.plant_only {
            Stepper::plant_only(&scenario, &options)
        } else {
            Stepper::closed_loop(&scenario, &options)
        };
        let mut stepper = stepper.map_err(|e| e.to_string())?;
        stepper
            .advance_to(0.0, &mut NullObserver)
            .map_err(|e| e.to_string())?;
        if self.model.plant_only {
            stepper
                .set_commands(self.commands(), &mut NullObserver)
                .map_err(|e| e.to_string())?;
        }
        if let Some(mdot) = self.demand() {
            stepper
                .set_external_demand(mdot, &mut NullObserver)
                .map_err(|e| e.to_string())?;
        }
        self.stepper = Some(stepper);
        self.dirty = false;
        self.refresh()
    }

    /// The commands the inputs hold now.
    fn commands(&self) -> Commands {
        let mut c = Commands::default();
        for (v, x) in self.model.vars.iter().zip(&self.values) {
            if let Role::Input(command) = v.role {
                let on = *x != 0.0;
                match command {
                    Command::Injector => c.injector_open = on,
                    Command::Exhaust => c.exhaust_open = on,
                    Command::Spark => c.spark = on,
                    Command::LoadDemand => {}
                }
            }
        }
        c
    }

    /// The demand input's value \[kg/s\] (`None`: the FMU has no reservoir).
    fn demand(&self) -> Option<f64> {
        self.model
            .vars
            .iter()
            .zip(&self.values)
            .find(|(v, _)| v.role == Role::Input(Command::LoadDemand))
            .map(|(_, x)| *x)
    }

    /// The outputs' values from the stepper's current state.
    fn refresh(&mut self) -> Result<(), String> {
        let Some(stepper) = self.stepper.as_mut() else {
            return Ok(());
        };
        let pumped = stepper
            .plant()
            .engine()
            .reservoir_mass_out_kg(stepper.plant().state());
        let fuel = stepper.plant().fuel_energy_j();
        let row = stepper.row_now().map_err(|e| e.to_string())?;
        for (v, x) in self.model.vars.iter().zip(self.values.iter_mut()) {
            if let Role::Output(source) = v.role {
                *x = match source {
                    Source::Column(i) => row[i],
                    Source::PumpedMass => pumped,
                    Source::FuelEnergy => fuel,
                };
            }
        }
        Ok(())
    }

    fn index(&self, vr: u32, ty: Ty) -> Result<usize, String> {
        let v = self.model.var(vr).ok_or_else(|| {
            format!(
                "value reference {vr} is not a variable of this FMU (1 to {})",
                self.model.vars.len()
            )
        })?;
        if v.ty != ty {
            return Err(format!(
                "value reference {vr} ({}) is a {}, not a {}",
                v.name,
                v.ty.name(),
                ty.name()
            ));
        }
        Ok(vr as usize - 1)
    }

    /// The value of `vr` as type `ty` (Booleans as 0/1).
    pub fn get(&mut self, vr: u32, ty: Ty) -> Result<f64, String> {
        let i = self.index(vr, ty)?;
        if matches!(self.model.vars[i].role, Role::Output(_)) {
            match self.phase {
                Phase::Instantiated => {
                    return Err(format!(
                    "{} (value reference {vr}) is an output: readable from initialisation mode on",
                    self.model.vars[i].name
                ))
                }
                Phase::Initialization => self.build()?,
                _ => {}
            }
        }
        Ok(self.values[i])
    }

    /// Set `vr` (of type `ty`) to `value` (Booleans as 0/1). Parameters take start values
    /// before the end of initialisation; inputs any time before `terminate`.
    pub fn set(&mut self, vr: u32, ty: Ty, value: f64) -> Result<(), String> {
        let i = self.index(vr, ty)?;
        let name = &self.model.vars[i].name;
        match self.model.vars[i].role {
            Role::Parameter => {
                if !matches!(self.phase, Phase::Instantiated | Phase::Initialization) {
                    return Err(format!(
                        "{name} (value reference {vr}) is a parameter: settable only before \
                         exitInitializationMode (now {:?})",
                        self.phase
                    ));
                }
                if !value.is_finite() {
                    return Err(format!("{name} = {value}: allowed a finite number"));
                }
                self.dirty = true;
            }
            Role::Input(command) => {
                if matches!(self.phase, Phase::Terminated | Phase::Failed) {
                    return Err(format!(
                        "{name} (value reference {vr}): inputs cannot be set in the {:?} state",
                        self.phase
                    ));
                }
                if command == Command::LoadDemand && !(value.is_finite() && value >= 0.0) {
                    return Err(format!(
                        "{name} (value reference {vr}) = {value} kg/s: allowed a finite flow \
                         >= 0 (what the importer's loads draw from the reservoir)"
                    ));
                }
            }
            Role::Output(_) => {
                return Err(format!(
                    "{name} (value reference {vr}) is an output: it cannot be set"
                ))
            }
        }
        self.values[i] = value;
        Ok(())
    }

    /// After a batch of `set`s: in step mode, hold the inputs from now on: the commands (a
    /// spark's rising edge ignites here) and the demand on the reservoir.
    pub fn commit_inputs(&mut self) -> Result<(), String> {
        if self.phase != Phase::Step {
            return Ok(());
        }
        let commands = self.model.plant_only.then(|| self.commands());
        let demand = self.demand();
        let Some(stepper) = self.stepper.as_mut() else {
            return Ok(());
        };
        let mut result = Ok(());
        if let Some(commands) = commands {
            result = stepper.set_commands(commands, &mut NullObserver);
        }
        if let (Ok(()), Some(mdot)) = (&result, demand) {
            result = stepper.set_external_demand(mdot, &mut NullObserver);
        }
        if let Err(e) = result {
            self.phase = Phase::Failed;
            return Err(format!("t = {} s: applying the inputs: {e}", self.time_s()));
        }
        self.refresh()
    }

    /// `doStep` from `t_s` over `h_s`: every sample of the sensors (and, closed loop, the
    /// controller's decision) on the way, then the plant at `t_s + h_s`. An end that lies
    /// within 1e-9 of a period of the trace's or the sensors' grid lands on it, so an
    /// importer's accumulated time steps on the same instants as `flpec run`.
    pub fn do_step(&mut self, t_s: f64, h_s: f64) -> Result<(), String> {
        self.require(&[Phase::Step], "doStep")?;
        let stepper = self
            .stepper
            .as_mut()
            .ok_or("doStep before initialisation")?;
        let now = stepper.t_s();
        let dt_sample = stepper.sample_period_s();
        let dt_out = stepper.scenario().simulation.output_interval_s;
        let t_end = stepper.t_end_s();
        if !(h_s.is_finite() && h_s >= 0.0) {
            return Err(format!("communicationStepSize = {h_s} s: allowed >= 0"));
        }
        if !t_s.is_finite()
            || (t_s - now).abs() > 1e-9 * dt_sample.min(dt_out) + 4.0 * f64::EPSILON * now.abs()
        {
            return Err(format!(
                "currentCommunicationPoint = {t_s} s, but the FMU is at t = {now} s"
            ));
        }
        let target = snap(now.max(t_s) + h_s, &[dt_out, dt_sample], t_end).max(now);
        if target > t_end {
            return Err(format!(
                "the step to t = {target} s goes past the end time {t_end} s (stopTime, or \
                 the scenario's simulation.t_end_s without one)"
            ));
        }
        if let Err(e) = stepper.advance_to(target, &mut NullObserver) {
            self.phase = Phase::Failed;
            let _ = self.refresh();
            return Err(e.to_string());
        }
        if let Err(e) = self.refresh() {
            self.phase = Phase::Failed;
            return Err(e);
        }
        Ok(())
    }
}

/// `t` moved onto the first grid (multiples of each period, then the end time) it lies within
/// 1e-9 of a period of, computed as the stepper computes its instants (`k as f64 * dt`).
fn snap(t: f64, periods: &[f64], t_end: f64) -> f64 {
    for &dt in periods {
        let k = (t / dt).round();
        let g = k * dt;
        if (t - g).abs() <= 1e-9 * dt {
            if (g - t_end).abs() < 1e-9 * dt {
                return t_end;
            }
            return g;
        }
    }
    if (t - t_end).abs() <= 1e-9 * periods[0] {
        return t_end;
    }
    t
}

#[cfg(test)]
mod tests {
    use super::snap;

    #[test]
    fn a_sum_of_steps_lands_on_the_grid_and_the_end() {
        // The first k at which summing k steps of 1e-4 misses k * 1e-4.
        let (mut t, mut k) = (0.0, 0);
        while k < 1000 && (k == 0 || t == k as f64 * 1e-4) {
            t += 1e-4;
            k += 1;
        }
        assert_ne!(t, k as f64 * 1e-4);
        assert_eq!(snap(t, &[1e-4], 1.0), k as f64 * 1e-4);
        assert_eq!(snap(1.0 + 1e-15, &[1e-4], 1.0), 1.0);
        assert_eq!(snap(2.5e-5, &[1e-4], 1.0), 2.5e-5);
    }
}
