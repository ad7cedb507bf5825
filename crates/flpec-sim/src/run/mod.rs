//! The run loop: advance the plant from sample instant to sample instant, hand each sample to
//! the controller, apply its commands exactly at the sample instant (zero-order hold), and
//! emit everything that happens as a typed stream to the observers.
//!
//! Samples and trace rows are read from the plant at their instants; the plant's integrator
//! is not forced onto the 10 kHz grid (see [`flpec_model::plant`] for the rollback at a
//! command change). Instants are `k dt`, computed from their index (never accumulated), and a
//! sample comes before a row at the same instant.

mod cloneable;
mod delay;
mod error;
mod events;
mod stepper;

pub use cloneable::CloneableController;
pub use delay::{with_actuation_delay, ActuationDelay};
pub use error::{Failure, SimError};
pub use events::{CommandEdge, Observer, RunEvent, SparkRecord};
pub use stepper::{NullObserver, Stepper};

use std::time::Instant;

use flpec_control::{Controller, ControllerKind, Schedule};
use flpec_model::Plant;
use flpec_ode::Options;

use crate::scenario::{ControllerType, Kind, Scenario, ScenarioError};
use crate::summary::{RunEnd, Summary, SummaryBuilder};

/// The controller a scenario chooses, built from its settings.
pub fn controller_for(scenario: &Scenario) -> Result<Box<dyn Controller>, ScenarioError> {
    let controller: Box<dyn Controller> = cloneable_controller_for(scenario)?;
    Ok(controller)
}

/// [`controller_for`] as a controller that can be copied, state and all.
pub fn cloneable_controller_for(
    scenario: &Scenario,
) -> Result<Box<dyn CloneableController>, ScenarioError> {
    let dt_sample = 1.0 / scenario.sensors.sample_rate_hz;
    let config_error = |e: flpec_control::ConfigError| ScenarioError::Range {
        origin: String::new(),
        key: format!("controller.{}", e.field),
        value: e.value.to_string(),
        allowed: e.to_string(),
    };
    let controller: Box<dyn CloneableController> = match scenario.controller_type() {
        // One path for the closed-loop controllers, shared with `flpec replay`.
        ControllerType::Iterative => Box::new(
            scenario
                .controller_settings(ControllerKind::Iterative)
                .controller()
                .map_err(config_error)?,
        ),
        ControllerType::OnDemand => Box::new(
            scenario
                .controller_settings(ControllerKind::OnDemand)
                .controller()
                .map_err(config_error)?,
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
    Ok(if delay == 0 {
        controller // bitwise the same run as without a delay
    } else {
        Box::new(ActuationDelay::of(controller, delay))
    })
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
    let mut plant = Plant::new(
        scenario.plant.clone(),
        scenario.kind.configuration(),
        options,
    )?;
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
        if scenario.plant.reservoir.is_finite() {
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
    controller: Box<dyn Controller>,
    options: &RunOptions<'_>,
    observers: &mut [&mut dyn Observer],
) -> Result<Summary, SimError> {
    let wall = Instant::now();
    let mut stepper = Stepper::new(scenario, Some(controller), options)?;
    let mut builder = SummaryBuilder::new(scenario);
    let mut out = Fanout {
        builder: &mut builder,
        observers,
    };
    out.on_event(&RunEvent::Start {
        columns: stepper.columns(),
    })?;
    let failure = stepper
        .advance_to(scenario.simulation.t_end_s, &mut out)
        .err();
    if let Some(f) = &failure {
        let reason = f.to_string();
        let t_s = stepper.t_s();
        out.on_event(&RunEvent::Incomplete {
            t_s,
            reason: &reason,
        })?;
    }
    let plant = stepper.plant();
    let end = RunEnd {
        t_reached_s: plant.t_s(),
        balance: plant.balance(),
        stats: plant.stats(),
        method: plant.method().name(),
        reservoir_mass_out_kg: plant.engine().reservoir_mass_out_kg(plant.state()),
        heat_released_j: plant.engine().heat_released_j(plant.state()),
        current_cycle: stepper.controller().and_then(|c| c.current_cycle()),
        failure: failure.map(|f| f.to_string()),
        wall_time_s: wall.elapsed().as_secs_f64(),
        ledger_start: plant.engine().energy_ledger(plant.initial_state()),
        ledger_end: plant.engine().energy_ledger(plant.state()),
        supply_integrals: (0..flpec_model::engine::layout::supply_acc::COUNT)
            .map(|k| plant.engine().supply_integral(plant.state(), k))
            .collect(),
    };
    let observers = out.observers;
    let summary = builder.finish(end);
    for o in observers.iter_mut() {
        o.finish(&summary)?;
    }
    Ok(summary)
}

/// The summary's builder, then every observer, in that order: what the run loop feeds.
struct Fanout<'x, 'o, 'b> {
    builder: &'x mut SummaryBuilder,
    observers: &'o mut [&'b mut dyn Observer],
}

impl Observer for Fanout<'_, '_, '_> {
    fn on_event(&mut self, event: &RunEvent<'_>) -> std::io::Result<()> {
        self.builder.on_event(event)?;
        for o in self.observers.iter_mut() {
            o.on_event(event)?;
        }
        Ok(())
    }
}
