//! `flpec.Plant`: the plant stepper of `flpec-model`, with the scenario's sensors and faults,
//! driven from Python one call at a time (advance to a time, read, apply commands).
//!
//! It makes the same calls in the same order as the library's run loop, so a Python loop that
//! advances to each sample instant, applies the commands there and reads the outputs at each
//! output instant reproduces the trace of `flpec.run` bit for bit.

use flpec_model::plant::{Actuators, Applied, Ignition, PlantEvent};
use flpec_model::Plant;
use flpec_sim::record::event_line;
use flpec_sim::run::plant_for;
use flpec_sim::sensors::Sensors;
use flpec_sim::RunEvent;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{catch_panic, panic_error, sim_error, simulation_error};
use crate::scenario::PyScenario;

/// The plant stepper (see the module docs).
#[pyclass(name = "Plant", module = "flpec")]
pub struct PyPlant {
    scenario: Py<PyScenario>,
    plant: Plant,
    sensors: Sensors,
    /// The last sensed sample `(t_s, P_c, P_e, P_p)`: one noise draw per instant.
    sensed: Option<(f64, f64, f64, f64)>,
    sparks_commanded: u32,
    outputs: Vec<f64>,
}

impl PyPlant {
    fn plant_error(py: Python<'_>, t_s: f64, e: impl std::fmt::Display) -> PyErr {
        simulation_error(py, e.to_string(), Some(t_s))
    }
}

#[pymethods]
impl PyPlant {
    /// The plant of `scenario` (a `Scenario`, a built-in name or a path, with `overrides`, a
    /// dict of dotted keys, then the keywords) at `t = 0`: at rest, every actuator off, the
    /// horizon at the scenario's end time.
    #[new]
    #[pyo3(signature = (scenario, overrides = None, /, **kwargs))]
    fn new(
        py: Python<'_>,
        scenario: &Bound<'_, PyAny>,
        overrides: Option<&Bound<'_, PyDict>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyPlant> {
        let resolved = PyScenario::resolve(py, scenario, overrides, kwargs)?;
        let s = resolved.scenario();
        let plant = match catch_panic(|| plant_for(s)) {
            Ok(Ok(p)) => p,
            Ok(Err(e)) => return Err(sim_error(py, &e)),
            Err(panic) => return Err(panic_error(py, &panic)),
        };
        let sensors = Sensors::new(&s.sensors);
        Ok(PyPlant {
            scenario: Py::new(py, resolved)?,
            plant,
            sensors,
            sensed: None,
            sparks_commanded: 0,
            outputs: Vec::new(),
        })
    }

    /// Integrate to `t_s` \[s\] (not before the current time, not past the end time), with the
    /// GIL released. Raises `SimulationError` if the plant cannot get there.
    fn advance_to(&mut self, py: Python<'_>, t_s: f64) -> PyResult<()> {
        let plant = &mut self.plant;
        match py.detach(|| catch_panic(|| plant.advance_to(t_s))) {
            Ok(Ok(())) => Ok(()),
            Ok(Err(e)) => Err(Self::plant_error(py, self.plant.t_s(), e)),
            Err(panic) => Err(panic_error(py, &panic)),
        }
    }

    /// Hold new commands from the current time on; a keyword left out keeps its command. A
    /// rising `spark` ignites the charge, or misfires if the scenario's `faults.misfire_sparks`
    /// names this spark. Returns the ignition as a dict (`t_s`, `fired`, `charge_kg`,
    /// `charge_energy_j`, `chamber_mass_kg`), or `None` without a spark.
    #[pyo3(signature = (*, injector_open = None, exhaust_open = None, spark = None))]
    fn apply<'py>(
        &mut self,
        py: Python<'py>,
        injector_open: Option<bool>,
        exhaust_open: Option<bool>,
        spark: Option<bool>,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        let held = self.plant.actuators();
        let commands = Actuators {
            injector_open: injector_open.unwrap_or(held.injector_open),
            exhaust_solenoid_on: exhaust_open.unwrap_or(held.exhaust_solenoid_on),
            spark: spark.unwrap_or(held.spark),
        };
        if commands.spark && !held.spark {
            let faults = &self.scenario.get().scenario().faults;
            self.plant
                .set_ignition_fault(faults.misfires(self.sparks_commanded));
            self.sparks_commanded += 1;
        }
        let t = self.plant.t_s();
        let plant = &mut self.plant;
        let applied = match catch_panic(|| plant.apply(commands)) {
            Ok(Ok(a)) => a,
            Ok(Err(e)) => return Err(Self::plant_error(py, t, e)),
            Err(panic) => return Err(panic_error(py, &panic)),
        };
        let Applied { ignition, .. } = applied;
        let Some(ignition) = ignition else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("t_s", t)?;
        match ignition {
            Ignition::Fired(s) => {
                d.set_item("fired", true)?;
                d.set_item("charge_kg", s.charge_kg)?;
                d.set_item("charge_energy_j", s.charge_energy_j)?;
                d.set_item("chamber_mass_kg", s.chamber_mass_kg)?;
            }
            Ignition::Misfired => {
                d.set_item("fired", false)?;
            }
        }
        Ok(Some(d))
    }

    /// The plant's true outputs at the current time: the trace's plant columns (names with
    /// units, e.g. `pc_pa`, `ve_m3`) and their values.
    fn outputs<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.plant.outputs(&mut self.outputs);
        let d = PyDict::new(py);
        for (name, v) in self.plant.engine().output_names().iter().zip(&self.outputs) {
            d.set_item(*name, *v)?;
        }
        Ok(d)
    }

    /// The true pressures `(P_c, P_e, P_p)` \[Pa\] at the current time (the atmosphere stands
    /// in for a chamber the configuration lacks).
    fn pressures(&self) -> (f64, f64, f64) {
        let ev = self.plant.evaluation();
        (ev.pc_pa, ev.pe_pa, ev.pp_pa)
    }

    /// What the sensors read at the current time, `(t_s, pc_pa, pe_pa, pp_pa, ps_pa)` \[s, Pa\]:
    /// the scenario's noise (one draw per instant: a second call at the same time returns the
    /// same reading) and `P_p` sensor dropout (NaN); `ps_pa` is NaN (no reservoir sensor).
    fn sense(&mut self) -> (f64, f64, f64, f64, f64) {
        let t = self.plant.t_s();
        let (pc, pe, pp) = match self.sensed {
            Some((ts, pc, pe, pp)) if ts == t => (pc, pe, pp),
            _ => {
                let ev = self.plant.evaluation();
                let (pc, pe, mut pp) = self.sensors.sample(ev.pc_pa, ev.pe_pa, ev.pp_pa);
                if self.scenario.get().scenario().faults.pp_sensor_dead(t) {
                    pp = f64::NAN;
                }
                self.sensed = Some((t, pc, pe, pp));
                (pc, pe, pp)
            }
        };
        (t, pc, pe, pp, f64::NAN)
    }

    /// The events since the last call, `(t_s, event, detail)` in time order, named as in
    /// `events.csv` (`combustion_valve_lift_off`, `pump_outlet_open`, `spark`, `misfire`, ...).
    /// Integration step ends are left out.
    fn drain_events(&mut self) -> Vec<(f64, String, String)> {
        self.plant
            .drain_events()
            .filter_map(|e| match e {
                PlantEvent::Ignition(s) => Some((
                    s.t_s,
                    "spark".to_string(),
                    format!("E_c {:.3} J from {:.4e} kg", s.charge_energy_j, s.charge_kg),
                )),
                PlantEvent::Misfire { t_s } => Some((t_s, "misfire".into(), String::new())),
                other => event_line(&RunEvent::Plant(&other)),
            })
            .collect()
    }

    /// Mass and first-law balances from the start to now, as `summary.json` has them:
    /// `{"mass": {...}, "energy": {...}}`.
    fn balance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let json = serde_json::to_string(&self.plant.balance())
            .map_err(|e| panic_error(py, &e.to_string()))?;
        py.import("json")?.call_method1("loads", (json,))
    }

    /// The integrator's work counters.
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.plant.stats();
        let d = PyDict::new(py);
        d.set_item("method", self.plant.method().name())?;
        d.set_item("steps", s.solver.steps)?;
        d.set_item("rejected_steps", s.solver.rejected_steps)?;
        d.set_item("rhs_evaluations", s.solver.rhs_evaluations)?;
        d.set_item("jacobian_evaluations", s.solver.jacobian_evaluations)?;
        d.set_item("lu_factorisations", s.solver.lu_factorisations)?;
        d.set_item("events", s.solver.events)?;
        d.set_item("command_restarts", s.command_restarts)?;
        Ok(d)
    }

    /// The plant's time \[s\].
    #[getter]
    fn t_s(&self) -> f64 {
        self.plant.t_s()
    }

    /// The end time \[s\]: the plant cannot advance past it.
    #[getter]
    fn t_end_s(&self) -> f64 {
        self.scenario.get().scenario().simulation.t_end_s
    }

    /// The sample period of the scenario's sensors and controller \[s\].
    #[getter]
    fn sample_period_s(&self) -> f64 {
        1.0 / self.scenario.get().scenario().sensors.sample_rate_hz
    }

    /// The names of [`outputs`](Self::outputs), in the trace's order.
    #[getter]
    fn output_names(&self) -> Vec<&'static str> {
        self.plant.engine().output_names().to_vec()
    }

    /// The commands held: `{"injector_open", "exhaust_open", "spark"}`.
    #[getter]
    fn actuators<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let a = self.plant.actuators();
        let d = PyDict::new(py);
        d.set_item("injector_open", a.injector_open)?;
        d.set_item("exhaust_open", a.exhaust_solenoid_on)?;
        d.set_item("spark", a.spark)?;
        Ok(d)
    }

    /// The scenario it was built from.
    #[getter]
    fn scenario(&self, py: Python<'_>) -> Py<PyScenario> {
        self.scenario.clone_ref(py)
    }

    fn __repr__(&self) -> String {
        let s = self.scenario.get().scenario();
        format!(
            "<flpec.Plant {:?} at t = {:.6} s of {} s>",
            s.name,
            self.plant.t_s(),
            s.simulation.t_end_s
        )
    }
}
