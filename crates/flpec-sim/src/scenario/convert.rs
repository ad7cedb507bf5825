//! From a scenario to what the plant, the integrator and the controller take.

use flpec_model::PlantParams;
use flpec_ode::Method;

use super::{ControllerType, Kind, Scenario, ScenarioError, MIN_DEFAULT_HYSTERESIS_PA};

impl Scenario {
    /// The plant's parameters.
    pub fn plant(&self) -> PlantParams {
        PlantParams {
            ambient: self.ambient.clone(),
            supply: self.supply.clone(),
            gas: self.gas.clone(),
            combustion_chamber: self.combustion_chamber.clone(),
            injector: self.injector.clone(),
            breathe_in: self.breathe_in.clone(),
            combustion: self.combustion.clone(),
            combustion_valve: self.combustion_valve.clone(),
            exhaust_valve: self.exhaust_valve.clone(),
            piston: self.piston.clone(),
            pump: self.pump.clone(),
            flow: self.flow.clone(),
        }
    }

    /// The integration method named by `simulation.method`.
    pub fn method(&self) -> Result<Method, ScenarioError> {
        Method::from_name(&self.simulation.method).ok_or_else(|| {
            ScenarioError::range(
                "",
                "simulation.method",
                format!("\"{}\"", self.simulation.method),
                "\"rodas4\" or \"dopri5\"",
            )
        })
    }

    /// The controller that runs: `[controller] type`, or the kind's default.
    pub fn controller_type(&self) -> ControllerType {
        self.controller.law.unwrap_or(match self.kind {
            Kind::ClosedLoop => ControllerType::Iterative,
            _ => ControllerType::Schedule,
        })
    }

    /// The controller's configuration (hysteresis defaulted from the sensor noise).
    pub fn controller_config(&self) -> flpec_control::Config {
        let c = &self.controller;
        let h = c.detection_hysteresis_pa.unwrap_or_else(|| {
            let sigma = crate::sensors::filtered_noise_std_pa(
                self.sensors.pump_noise_std_pa,
                self.sensors.noise_bandwidth_hz,
                self.sensors.sample_rate_hz,
            );
            (3.0 * sigma).max(MIN_DEFAULT_HYSTERESIS_PA)
        });
        flpec_control::Config {
            sample_period_s: 1.0 / self.sensors.sample_rate_hz,
            atmosphere_pressure_pa: self.ambient.pressure_pa,
            supply_pressure_pa: self.supply.pressure_pa,
            initial_injection_s: c.initial_injection_s,
            small_gain_s_per_pa: c.small_gain_s_per_pa,
            large_gain_s_per_pa: c.large_gain_s_per_pa,
            injection_min_s: c.injection_min_s,
            injection_max_s: c.injection_max_s,
            exhaust_duration_s: c.exhaust_duration_s,
            detection_hysteresis_pa: h,
            timeout_s: c.timeout_s,
            no_pump_arming_pa: c.no_pump_arming_pa,
            rest_duration_s: c.rest_duration_s,
        }
    }
}
