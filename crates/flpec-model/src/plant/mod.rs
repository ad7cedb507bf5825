//! The plant stepper: the one place that owns the engine, the integrator and the state.
//!
//! A [`Plant`] is driven from outside by two calls, as a real engine is by its controller:
//! [`Plant::advance_to`] integrates to a time, handling every located event and the reset map
//! (settle the modes, restart) on the way, and [`Plant::apply`] changes the actuator commands
//! at the current time (a spark ignites the charge there). Between the calls, everything the
//! plant knows is readable: the state and every derived quantity at the current time, the
//! balances and the solver's statistics. What happened on the way is reported as typed
//! [`PlantEvent`]s, drained with [`Plant::drain_events`].
//!
//! # Time and the integrator
//! Steps are not forced onto the instants the plant is advanced to. The integrator runs ahead
//! of the plant's time by up to one step, and the state at the plant's time is read from its
//! dense output (of the method's order). When [`Plant::apply`] changes a command at a time
//! inside the last step, the integration is rolled back there: the interpolated state (with
//! the old commands, which held up to that instant) becomes the restart point, and an event
//! located later in that step is forgotten and found again with the new commands. A step's
//! end, and an event located at it, are reported once the plant's time reaches it. With
//! [`Plant::set_land_on_targets`] every step is shortened to land on the time asked for.
//!
//! ```
//! use flpec_model::plant::{Actuators, Plant, PlantEvent};
//! use flpec_model::{Configuration, PlantParams};
//! use flpec_ode::Options;
//!
//! let mut plant = Plant::new(PlantParams::default(), Configuration::Chamber, Options::default())?;
//! plant.apply(Actuators { injector_open: true, ..Actuators::default() })?;
//! plant.advance_to(0.005)?;
//! assert!(plant.evaluation().pc_pa > 1.5e5); // the chamber fills from the supply
//! let steps = plant.drain_events().filter(|e| matches!(e, PlantEvent::StepEnd { .. })).count();
//! assert!(steps > 0);
//! # Ok::<(), flpec_model::plant::PlantError>(())
//! ```

mod error;
mod events;
mod kept;

pub use error::PlantError;
pub use events::{CheckValve, PlantEvent, TransitionKind};

use flpec_ode::{Method, OdeError, Options, Solver, Stats, StepOutcome};

use crate::engine::{Balance, Evaluation, Spark};
use crate::{Configuration, Engine, Inputs, PlantParams};
use kept::{KeepingEnd, KeptEnd};

/// Check-valve openings and closings are located to this resolution \[s\] (far below the
/// integrator's steps, about 1e-5 s, and the sensors' 1e-4 s).
pub const CHECK_VALVE_TIME_RESOLUTION_S: f64 = 1e-9;

/// The actuator commands, held by the plant until the next [`Plant::apply`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Actuators {
    /// The air/fuel injector is open.
    pub injector_open: bool,
    /// The exhaust solenoid is energised (pushes the exhaust valve open).
    pub exhaust_solenoid_on: bool,
    /// The spark pulse. Its rising edge ignites the charge (unless an ignition fault is set).
    /// It is a command like the others: any change of any field restarts the integrator.
    pub spark: bool,
}

/// What [`Plant::apply`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Applied {
    /// The commands changed: the modes were settled and the integrator restarted here.
    pub restarted: bool,
    /// The spark's ignition, if a spark's rising edge came with these commands.
    pub ignition: Option<Ignition>,
}

/// The outcome of a spark.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Ignition {
    /// The charge ignited: its energy and mass.
    Fired(Spark),
    /// The spark did not ignite (an ignition fault was set): nothing changed in the chamber.
    Misfired,
}

/// Work counters of the plant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PlantStats {
    /// The integrator's counters.
    pub solver: Stats,
    /// Restarts at command changes ([`Plant::apply`] with new commands).
    pub command_restarts: u64,
    /// Steps that ended with a free part beyond a stop (a crossing the event location
    /// missed), rolled back to the stop and settled there.
    pub missed_stops_caught: u64,
}

/// Limits that stop a plant that would otherwise run for ever (a stiff design taking tiny
/// steps, a step bound far below the run's length). Checked after every accepted step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    /// Accepted steps at most. Default: unlimited.
    pub max_steps: u64,
    /// Wall time \[s\] since [`Plant::set_budget`] at most. Default: unlimited.
    pub max_wall_s: f64,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            max_steps: u64::MAX,
            max_wall_s: f64::INFINITY,
        }
    }
}

/// Where the plant's time stands against the end of the solver's last step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    /// The step's end has been reported (and an event there settled), or the integrator was
    /// just restarted: the next [`Plant::advance_to`] past it takes a new step.
    Reported,
    /// The step ended at a time the plant has not reached yet: its end is reported (by
    /// [`Plant::finish_step`]) once the plant's time reaches it.
    Ahead,
    /// As [`Phase::Ahead`], and the step was truncated at located events, settled once it is
    /// reported.
    AheadOnEvent,
}

/// The check valves' state as far as they have been scanned ([`Plant::scan_check_valves_to`]).
#[derive(Clone, Copy, Debug, PartialEq)]
struct ValveScan {
    /// Flowing at `t_s`, in the order of [`CheckValve::ALL`].
    open: [bool; 3],
    /// Scanned up to here \[s\].
    t_s: f64,
}

impl ValveScan {
    /// The valves as `ev` has them at `t_s`.
    fn at(t_s: f64, ev: &Evaluation) -> ValveScan {
        ValveScan {
            open: CheckValve::ALL.map(|v| v.is_open(ev)),
            t_s,
        }
    }
}

/// The integrator's error `e` while advancing `engine` at `t_s`, in words
/// ([`PlantError::solver`]), for `map_err`.
fn in_words(engine: &Engine, t_s: f64) -> impl FnOnce(OdeError) -> PlantError + '_ {
    move |e| PlantError::solver(engine, t_s, e)
}

/// The engine, its integrator and its state, advanced from outside (see the module docs).
/// `Clone` copies it whole (the integrator's step size, dense output and workspace too): the
/// copy advances bit for bit as the original would.
#[derive(Clone)]
pub struct Plant {
    engine: Engine,
    solver: Solver,
    /// No step passes it \[s\] (infinite: none).
    horizon_s: f64,
    land_on_targets: bool,
    /// The plant's time \[s\]: the last time advanced to.
    t_s: f64,
    /// The state at `t_s`.
    y: Vec<f64>,
    /// Every derived quantity at `t_s`.
    ev: Evaluation,
    /// The state the balances start from.
    y0: Vec<f64>,
    /// Where the plant's time stands against the solver's last step.
    phase: Phase,
    /// How far the check valves have been scanned.
    scan: ValveScan,
    held: Actuators,
    ignition_fault: bool,
    fuel_energy_j: f64,
    command_restarts: u64,
    budget: Budget,
    started: std::time::Instant,
    /// Stops caught after a missed crossing ([`PlantStats::missed_stops_caught`]).
    stop_catches: u64,
    events: Vec<PlantEvent>,
    fired: Vec<usize>,
    scratch: Vec<f64>,
    /// The states before the accumulators: all that the stop checks and the check-valve
    /// scan read (an evaluation reads no accumulator), so only these are interpolated there.
    dynamic_states: usize,
    /// The solver's evaluation of its last step's end, with the state it is of
    /// ([`kept`]).
    kept_end: KeptEnd,
}

impl Plant {
    /// Assemble `configuration` from `params`, put it in the initial state of paper 4.2 (every
    /// volume at `P_atm`, `T_atm`, the piston at rest at `V_e,rlx`, valves shut), with every
    /// actuator off, and start the integrator with `options` at `t = 0`.
    pub fn new(
        params: PlantParams,
        configuration: Configuration,
        options: Options,
    ) -> Result<Plant, PlantError> {
        let mut engine = Engine::new(params, configuration)?;
        let y = engine.initial_state();
        Plant::from_state(engine, y, options)
    }

    /// A plant started at `t = 0` from any state `y` of `engine` (a test's or a study's own
    /// initial condition), with every actuator off. The modes are settled on `y` first.
    pub fn from_state(
        mut engine: Engine,
        mut y: Vec<f64>,
        options: Options,
    ) -> Result<Plant, PlantError> {
        engine.set_inputs(Inputs::default());
        // The initial state is at rest on every stop: settling changes nothing, but a state
        // that cannot be evaluated is refused here, in words, as one reached later would be.
        engine
            .settle(&mut y)
            .map_err(|e| PlantError::non_physical(&engine, 0.0, e))?;
        let ev = engine
            .evaluate(&y)
            .map_err(|e| PlantError::non_physical(&engine, 0.0, e))?;
        let solver = Solver::new(&engine, options, 0.0, &y).map_err(|e| match e {
            // A state or derivative the integrator refuses: named as during the run.
            OdeError::NonFinite { .. } | OdeError::NonPhysical { .. } => {
                PlantError::solver(&engine, 0.0, e)
            }
            e => PlantError::Start(e),
        })?;
        let n = y.len();
        let dynamic_states = engine.layout().accumulators;
        Ok(Plant {
            scan: ValveScan::at(0.0, &ev),
            engine,
            solver,
            horizon_s: f64::INFINITY,
            land_on_targets: false,
            t_s: 0.0,
            y0: y.clone(),
            y,
            ev,
            phase: Phase::Reported,
            held: Actuators::default(),
            ignition_fault: false,
            fuel_energy_j: 0.0,
            command_restarts: 0,
            budget: Budget::default(),
            stop_catches: 0,
            started: std::time::Instant::now(),
            events: Vec::with_capacity(64),
            fired: Vec::new(),
            scratch: vec![0.0; n],
            dynamic_states,
            kept_end: KeptEnd::default(),
        })
    }

    /// No step will pass `horizon_s` \[s\] (the end of a run): the step that reaches it lands
    /// on it. `advance_to` beyond it is refused.
    pub fn set_horizon(&mut self, horizon_s: f64) -> Result<(), PlantError> {
        self.solver
            .set_stop_time(horizon_s)
            .map_err(PlantError::Start)?;
        self.horizon_s = horizon_s;
        Ok(())
    }

    /// Shorten every step to land on the time [`Plant::advance_to`] asks for, instead of
    /// reading the state there from the dense output (default `false`: as accurate, and
    /// several times cheaper).
    pub fn set_land_on_targets(&mut self, land: bool) {
        self.land_on_targets = land;
    }

    /// Stop with [`PlantError::Budget`] once `budget` is spent (the wall clock starts now).
    pub fn set_budget(&mut self, budget: Budget) {
        self.budget = budget;
        self.started = std::time::Instant::now();
    }

    /// One integrator step, within the budget. `keep_s` is the time the caller will read the
    /// state at next (see [`Self::catch_missed_stop`]).
    fn take_step(&mut self, stop_s: f64, keep_s: f64) -> Result<(), PlantError> {
        if stop_s.is_finite() {
            self.solver
                .set_stop_time(stop_s)
                .map_err(in_words(&self.engine, self.t_s))?;
        }
        let outcome = self
            .solver
            .step(&KeepingEnd::new(&self.engine, &mut self.kept_end))
            .map_err(in_words(&self.engine, self.t_s))?;
        self.phase = if outcome == StepOutcome::Event {
            Phase::AheadOnEvent
        } else {
            Phase::Ahead
        };
        self.check_stops(keep_s)?;
        let steps = self.solver.stats().steps;
        if steps > self.budget.max_steps {
            return Err(PlantError::Budget {
                t_s: self.solver.t(),
                what: format!(
                    "{steps} steps, more than simulation.max_steps = {}",
                    self.budget.max_steps
                ),
            });
        }
        if steps.is_multiple_of(256) && self.budget.max_wall_s.is_finite() {
            let wall = self.started.elapsed().as_secs_f64();
            if wall > self.budget.max_wall_s {
                return Err(PlantError::Budget {
                    t_s: self.solver.t(),
                    what: format!(
                        "{} s of wall time, more than simulation.max_wall_s = {} s",
                        // Enough digits to be seen above a limit of 0.01 s (not "0.0 s").
                        if wall < 1.0 {
                            format!("{wall:.3}")
                        } else {
                            format!("{wall:.1}")
                        },
                        crate::params::compact(self.budget.max_wall_s)
                    ),
                });
            }
        }
        Ok(())
    }

    /// Points inside a step where a free part near a stop is looked at (besides the end).
    const STOP_PROBES: u32 = 8;

    /// After a step: a free part beyond a stop at the step's end, or (when a free part is
    /// near a stop, where the step may carry it past and back) at one of
    /// [`Self::STOP_PROBES`] points inside the step, is caught there.
    fn check_stops(&mut self, keep_s: f64) -> Result<(), PlantError> {
        let (t0, t1) = (self.solver.last_step_start(), self.solver.t());
        let mut near = self.engine.near_a_stop(self.solver.y(), 0.05);
        if !near {
            self.leading_at(t0)?;
            near = self.engine.near_a_stop(&self.scratch, 0.05);
        }
        if near {
            let mut a = t0;
            for k in 1..Self::STOP_PROBES {
                let t = t0 + (t1 - t0) * f64::from(k) / f64::from(Self::STOP_PROBES);
                self.leading_at(t)?;
                if let Some(over) = self.engine.stop_overshoot(&self.scratch) {
                    return self.catch_missed_stop(over, (a, t), keep_s);
                }
                a = t;
            }
        }
        if let Some(over) = self.engine.stop_overshoot(self.solver.y()) {
            self.catch_missed_stop(over, (t0, t1), keep_s)?;
        }
        Ok(())
    }

    /// A free part ended the step beyond a stop (its crossing was missed, see
    /// [`crate::engine::Overshoot`]): locate where it reached the stop by bisection on the
    /// dense output, roll the integrator back there, report the step end there and settle
    /// with that stop's crossing, so that a stop holds in every mode.
    ///
    /// If it reached the stop after `keep_s` (the time the plant is being advanced to, inside
    /// this step), the restart there would drop the dense output the plant still reads at
    /// `keep_s`: the integration is rolled back to `keep_s` instead (the part has not reached
    /// its stop yet), and the next step meets the stop again.
    fn catch_missed_stop(
        &mut self,
        over: crate::engine::Overshoot,
        (a, mut b): (f64, f64),
        keep_s: f64,
    ) -> Result<(), PlantError> {
        let (step_start, step_end) = (self.solver.last_step_start(), self.solver.t());
        let past = |_: &Engine, y: &[f64], _: f64| -> Result<bool, PlantError> {
            let x = y[over.state];
            Ok(if over.upper {
                x > over.stop
            } else {
                x < over.stop
            })
        };
        self.leading_at(a)?;
        if past(&self.engine, &self.scratch, a)? {
            b = a;
        }
        // To the last bits of the time: the stop is met where the state crosses it.
        let b = self.locate((a, b), |b| 1e-15 * b.abs().max(1e-3), past)?;
        let reached = b <= keep_s;
        let b = b.min(keep_s);
        self.scan_check_valves(b)?;
        self.solver
            .interpolate(b, &mut self.y)
            .map_err(in_words(&self.engine, self.t_s))?;
        let evaluation = self
            .engine
            .evaluate(&self.y)
            .map_err(|e| PlantError::non_physical(&self.engine, b, e))?;
        self.events.push(PlantEvent::StepEnd { t_s: b, evaluation });
        self.restart_solver_at(b)?;
        if !reached {
            self.phase = Phase::Reported;
            return Ok(());
        }
        self.settle(b, &[over.event])?;
        self.restart_solver_at(b)?;
        // Bounded as after a located event: a part caught at the very start of a long step
        // (its interpolant there off by more than the stop's slack) is then looked at over a
        // step short enough to resolve it, instead of being caught there again and again
        // without time advancing.
        self.solver
            .bound_next_step_after(b - step_start, step_end - step_start);
        self.phase = Phase::Reported;
        self.stop_catches += 1;
        Ok(())
    }

    /// The dynamic states at `t_s` (inside the solver's last step) into `self.scratch`, from
    /// the dense output: all that the stop checks, the check-valve scan and an evaluation read.
    fn leading_at(&mut self, t_s: f64) -> Result<(), PlantError> {
        self.solver
            .interpolate_leading(t_s, &mut self.scratch[..self.dynamic_states])
            .map_err(in_words(&self.engine, t_s))
    }

    /// The one locator on the solver's last step: the time in `(a, b]` where `on_new_side`
    /// (of the engine, the dynamic states at a time, and that time) turns true, by bisection
    /// on the dense output, to `width(b)` \[s\] or to the last representable midpoint. It is
    /// false at `a` and true at `b` (not checked: `b` is returned if it never turns). The
    /// missed-stop catch and the check-valve scan both locate with it.
    fn locate(
        &mut self,
        (mut a, mut b): (f64, f64),
        width: impl Fn(f64) -> f64,
        mut on_new_side: impl FnMut(&Engine, &[f64], f64) -> Result<bool, PlantError>,
    ) -> Result<f64, PlantError> {
        while b - a > width(b) {
            let mid = 0.5 * (a + b);
            if mid <= a || mid >= b {
                break;
            }
            self.leading_at(mid)?;
            if on_new_side(&self.engine, &self.scratch[..self.dynamic_states], mid)? {
                b = mid;
            } else {
                a = mid;
            }
        }
        Ok(b)
    }

    /// Restart the integrator at `t_s` from `self.y` (after a settle, a command change or a
    /// caught stop).
    fn restart_solver_at(&mut self, t_s: f64) -> Result<(), PlantError> {
        self.solver
            .reset(&self.engine, t_s, &self.y)
            .map_err(in_words(&self.engine, self.t_s))
    }

    /// While set, sparks do not ignite ([`Ignition::Misfired`]): a fault of the ignition.
    pub fn set_ignition_fault(&mut self, fails: bool) {
        self.ignition_fault = fails;
    }

    /// Integrate to `t_s` \[s\] (`>=` the current time, within the horizon), handling every
    /// located event and the reset map on the way. The events are queued for
    /// [`Plant::drain_events`].
    pub fn advance_to(&mut self, t_s: f64) -> Result<(), PlantError> {
        if !(t_s >= self.t_s && t_s <= self.horizon_s) {
            return Err(PlantError::BadTime {
                to_s: t_s,
                t_s: self.t_s,
                horizon_s: self.horizon_s,
            });
        }
        loop {
            let step_end = self.solver.t();
            if step_end > t_s {
                break;
            }
            if self.phase != Phase::Reported {
                self.finish_step()?;
            }
            if step_end == t_s {
                break;
            }
            let stop = if self.land_on_targets {
                t_s
            } else {
                self.horizon_s
            };
            self.take_step(stop, t_s)?;
        }
        // The evaluation at `t_s` is the check-valve scan's end and then the plant's (an
        // evaluation reads the dynamic states only); the state is taken once all succeeded.
        self.leading_at(t_s)?;
        let ev = self
            .engine
            .evaluate(&self.scratch[..self.dynamic_states])
            .map_err(|e| PlantError::non_physical(&self.engine, t_s, e))?;
        self.scan_check_valves_to(t_s, Some(&ev))?;
        self.t_s = t_s;
        self.solver
            .interpolate(t_s, &mut self.y)
            .map_err(in_words(&self.engine, self.t_s))?;
        self.ev = ev;
        Ok(())
    }

    /// Advance to the end of the integrator's next step, or to `t_max_s` if that comes first
    /// (for callers that want to see every step: tests, a step-by-step viewer). Returns the
    /// time reached \[s\].
    pub fn advance_one_step(&mut self, t_max_s: f64) -> Result<f64, PlantError> {
        if self.solver.t() <= self.t_s {
            if self.phase != Phase::Reported {
                self.finish_step()?;
            }
            if self.solver.t() >= t_max_s.min(self.horizon_s) {
                let t = t_max_s.min(self.horizon_s).max(self.t_s);
                self.advance_to(t)?;
                return Ok(t);
            }
            let stop = if self.land_on_targets {
                t_max_s.min(self.horizon_s)
            } else {
                self.horizon_s
            };
            self.take_step(stop, t_max_s.min(self.horizon_s))?;
        }
        let t = self.solver.t().min(t_max_s);
        self.advance_to(t)?;
        Ok(t)
    }

    /// The plant's time reaches the end of the solver's last step: report the step end and
    /// the check valves up to it, then settle a located event there and restart.
    fn finish_step(&mut self) -> Result<(), PlantError> {
        let t = self.solver.t();
        let y = &self.solver.y()[..self.dynamic_states];
        let evaluation = match self.kept_end.of(y) {
            Some(ev) => *ev,
            None => self
                .engine
                .evaluate(y)
                .map_err(|e| PlantError::non_physical(&self.engine, t, e))?,
        };
        self.scan_check_valves_to(t, Some(&evaluation))?;
        self.events.push(PlantEvent::StepEnd { t_s: t, evaluation });
        let on_event = self.phase == Phase::AheadOnEvent;
        self.phase = Phase::Reported;
        if on_event {
            self.y.copy_from_slice(self.solver.y());
            self.fired.clear();
            self.fired
                .extend(self.solver.located_events().iter().map(|e| e.index));
            let fired = std::mem::take(&mut self.fired);
            let settled = self.settle(t, &fired);
            self.fired = fired;
            settled?;
            self.restart_solver_at(t)?;
        }
        Ok(())
    }

    /// The reset map on `self.y` at `t` (`fired`: the event functions located here); the
    /// transitions are queued.
    fn settle(&mut self, t: f64, fired: &[usize]) -> Result<(), PlantError> {
        let transitions = self
            .engine
            .settle_after_events(&mut self.y, fired)
            .map_err(|e| PlantError::non_physical(&self.engine, t, e))?;
        self.events
            .extend(transitions.iter().map(|tr| PlantEvent::transition(t, tr)));
        Ok(())
    }

    /// Find the check valves that opened or closed in `(scan.t_s, to_s]` (inside the solver's
    /// last step), locate each by bisection on the dense output, and queue them in time order.
    fn scan_check_valves(&mut self, to_s: f64) -> Result<(), PlantError> {
        self.scan_check_valves_to(to_s, None)
    }

    /// [`Plant::scan_check_valves`], given the evaluation at `to_s` if the caller has it.
    fn scan_check_valves_to(
        &mut self,
        to_s: f64,
        at_end: Option<&Evaluation>,
    ) -> Result<(), PlantError> {
        if to_s <= self.scan.t_s {
            return Ok(());
        }
        let open_at = |engine: &Engine, y: &[f64], t: f64| -> Result<[bool; 3], PlantError> {
            let ev = engine
                .evaluate(y)
                .map_err(|e| PlantError::non_physical(engine, t, e))?;
            Ok(CheckValve::ALL.map(|v| v.is_open(&ev)))
        };
        let end = match at_end {
            Some(ev) => CheckValve::ALL.map(|v| v.is_open(ev)),
            None => {
                self.leading_at(to_s)?;
                open_at(&self.engine, &self.scratch[..self.dynamic_states], to_s)?
            }
        };
        if end != self.scan.open {
            let mut found: [Option<PlantEvent>; 3] = [None; 3];
            for (i, valve) in CheckValve::ALL.into_iter().enumerate() {
                if end[i] == self.scan.open[i] {
                    continue;
                }
                let t_s = self.locate(
                    (self.scan.t_s, to_s),
                    |_| CHECK_VALVE_TIME_RESOLUTION_S,
                    |engine, y, t| Ok(open_at(engine, y, t)?[i] == end[i]),
                )?;
                found[i] = Some(PlantEvent::CheckValve {
                    t_s,
                    valve,
                    open: end[i],
                });
            }
            let mut found: Vec<PlantEvent> = found.into_iter().flatten().collect();
            found.sort_by(|x, y| x.t_s().total_cmp(&y.t_s()));
            self.events.extend(found);
        }
        self.scan = ValveScan {
            open: end,
            t_s: to_s,
        };
        Ok(())
    }

    /// Hold `commands` from the current time on. If they differ from those held, the inputs
    /// change here, a spark's rising edge ignites the charge (or misfires under an ignition
    /// fault), the modes are settled (a valve may lift off at once), and the integrator is
    /// restarted here (rolling back the part of its last step beyond the current time).
    pub fn apply(&mut self, commands: Actuators) -> Result<Applied, PlantError> {
        if commands == self.held {
            return Ok(Applied::default());
        }
        let t = self.t_s;
        let rising_spark = commands.spark && !self.held.spark;
        self.held = commands;
        self.engine.set_inputs(Inputs {
            injector_open: commands.injector_open,
            exhaust_solenoid_on: commands.exhaust_solenoid_on,
            combustion_valve_held_shut: false,
        });
        let ignition = if !rising_spark {
            None
        } else if self.ignition_fault {
            self.events.push(PlantEvent::Misfire { t_s: t });
            Some(Ignition::Misfired)
        } else {
            let spark = self.engine.spark(t, &mut self.y);
            self.fuel_energy_j += spark.charge_energy_j;
            self.events.push(PlantEvent::Ignition(spark));
            Some(Ignition::Fired(spark))
        };
        self.restart_here()?;
        Ok(Applied {
            restarted: true,
            ignition,
        })
    }

    /// After an input changed at the plant's time: settle the modes on the current state,
    /// restart the integrator there (dropping the part of its last step beyond it) and
    /// re-read the derived quantities and the check valves.
    fn restart_here(&mut self) -> Result<(), PlantError> {
        let t = self.t_s;
        self.settle(t, &[])?;
        self.restart_solver_at(t)?;
        self.command_restarts += 1;
        self.phase = Phase::Reported;
        self.ev = self
            .engine
            .evaluate(&self.y)
            .map_err(|e| PlantError::non_physical(&self.engine, t, e))?;
        self.scan = ValveScan::at(t, &self.ev);
        Ok(())
    }

    /// Hold the loads' inputs from the current time on (see [`Engine::set_loads`]): a switched
    /// load's opening or closing, a profile load's new demand. Like a command, a change is a
    /// discontinuity of the right-hand side: the modes are settled and the integrator restarted
    /// here. Returns whether anything changed.
    pub fn set_loads(&mut self, open: u64, demands: &[f64]) -> Result<bool, PlantError> {
        if open == self.engine.loads_open() && demands == self.engine.load_demands() {
            return Ok(false);
        }
        self.engine.set_loads(open, demands);
        self.restart_here()?;
        Ok(true)
    }

    /// Hold an external demand out of the reservoir from the current time on (see
    /// [`Engine::set_external_demand`]): like a load's new demand, a change restarts the
    /// integrator here. Returns whether it changed. `Err` for a demand that is not finite and
    /// `>= 0`, or one set on a plant without a finite reservoir.
    pub fn set_external_demand(&mut self, mdot_kg_per_s: f64) -> Result<bool, PlantError> {
        let valid = mdot_kg_per_s.is_finite() && mdot_kg_per_s >= 0.0;
        if !(valid && self.engine.has_reservoir()) {
            return Err(PlantError::Model(crate::ModelError::InvalidParameter {
                key: "load_mdot_kg_per_s (external demand on the reservoir)".into(),
                value: mdot_kg_per_s,
                allowed: if self.engine.has_reservoir() {
                    "finite, >= 0 kg/s".into()
                } else {
                    "0: the plant has no finite reservoir to draw from".into()
                },
            }));
        }
        if mdot_kg_per_s.to_bits() == self.engine.external_demand_kg_per_s().to_bits() {
            return Ok(false);
        }
        self.engine.set_external_demand(mdot_kg_per_s);
        self.restart_here()?;
        Ok(true)
    }

    /// The events since the last call, in time order.
    pub fn drain_events(&mut self) -> std::vec::Drain<'_, PlantEvent> {
        self.events.drain(..)
    }

    /// The plant's time \[s\].
    pub fn t_s(&self) -> f64 {
        self.t_s
    }
    /// The state at the current time (names and units: [`flpec_ode::System::state_name`]).
    pub fn state(&self) -> &[f64] {
        &self.y
    }
    /// Every derived quantity at the current time.
    pub fn evaluation(&self) -> &Evaluation {
        &self.ev
    }
    /// The quantities named by [`Engine::output_names`] at the current time, into `out`.
    pub fn outputs(&self, out: &mut Vec<f64>) {
        self.engine.outputs_of(&self.ev, &self.y, out);
    }
    /// The assembled engine (parameters, layout, modes, output names).
    pub fn engine(&self) -> &Engine {
        &self.engine
    }
    /// The commands held.
    pub fn actuators(&self) -> Actuators {
        self.held
    }
    /// `sum E_c` of the sparks that ignited \[J\].
    pub fn fuel_energy_j(&self) -> f64 {
        self.fuel_energy_j
    }
    /// Mass and first-law balances from the start to the current time.
    pub fn balance(&self) -> Balance {
        self.engine.balance(&self.y0, &self.y, self.fuel_energy_j)
    }
    /// The state the balances start from.
    pub fn initial_state(&self) -> &[f64] {
        &self.y0
    }
    /// Work counters.
    pub fn stats(&self) -> PlantStats {
        PlantStats {
            solver: self.solver.stats(),
            command_restarts: self.command_restarts,
            missed_stops_caught: self.stop_catches,
        }
    }
    /// The integration method.
    pub fn method(&self) -> Method {
        self.solver.method()
    }
    /// How far the integrator has gone \[s\] (`>=` [`Plant::t_s`], by up to one step).
    pub fn integrated_to_s(&self) -> f64 {
        self.solver.t()
    }
}
