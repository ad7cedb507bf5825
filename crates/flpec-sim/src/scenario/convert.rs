//! From a scenario to what the plant, the integrator and the controller take.

use flpec_ode::Method;

use super::{ControllerType, Kind, Scenario, ScenarioError, MIN_DEFAULT_HYSTERESIS_PA};

impl Scenario {
    /// The integration method named by `simulation.method`.
    pub fn method(&self) -> Result<Method, ScenarioError> {
        Method::from_name(&self.simulation.method).ok_or_else(|| {
            ScenarioError::range(
                "",
                "simulation.method",
                format!("\"{}\"", self.simulation.method),
                "\"rodas4\", \"rodas5\" or \"dopri5\"",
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
            atmosphere_pressure_pa: self.plant.ambient.pressure_pa,
            supply_pressure_pa: self.plant.supply.pressure_pa,
            initial_injection_s: c.initial_injection_s,
            small_gain_s_per_pa: c.small_gain_s_per_pa,
            large_gain_s_per_pa: c.large_gain_s_per_pa,
            injection_min_s: c.injection_min_s,
            injection_max_s: c.injection_max_s,
            exhaust_duration_s: c.exhaust_duration_s,
            detection: flpec_control::Detection {
                hysteresis_pa: h,
                timeout_s: c.timeout_s,
                no_pump_arming_pa: c.no_pump_arming_pa,
                rest_duration_s: c.rest_duration_s,
            },
        }
    }

    /// The pulse-pause controller's settings (`[controller] type = "on-demand"`).
    pub fn pulse_pause_config(&self) -> flpec_control::PulsePauseConfig {
        let c = &self.controller;
        let d = flpec_control::PulsePauseConfig::default();
        let base = self.controller_config();
        flpec_control::PulsePauseConfig {
            sample_period_s: base.sample_period_s,
            atmosphere_pressure_pa: base.atmosphere_pressure_pa,
            set_point_pa: c.set_point_pa.unwrap_or(d.set_point_pa),
            band_pa: c.band_pa.unwrap_or(d.band_pa),
            reservoir_sensor_hold_s: d.reservoir_sensor_hold_s,
            initial_injection_s: c.initial_injection_s,
            injection_min_s: c.injection_min_s,
            injection_max_s: c.injection_max_s,
            pumping_margin_pa: c.pumping_margin_pa.unwrap_or(d.pumping_margin_pa),
            margin_gain_s_per_pa: c.margin_gain_s_per_pa.unwrap_or(d.margin_gain_s_per_pa),
            injection_step_max_s: c.injection_step_max_s.unwrap_or(d.injection_step_max_s),
            exhaust_duration_s: base.exhaust_duration_s,
            detection: base.detection,
            misfire_window_s: c.misfire_window_s.unwrap_or(d.misfire_window_s),
            ignition_rise_pa: c.ignition_rise_pa.unwrap_or(d.ignition_rise_pa),
            max_resparks: c.max_resparks.unwrap_or(d.max_resparks),
        }
    }

    /// The settings this scenario gives the closed-loop controller `kind`, whatever its own
    /// `[controller] type` (the same fields [`crate::run::controller_for`] builds from).
    pub fn controller_settings(
        &self,
        kind: flpec_control::ControllerKind,
    ) -> flpec_control::Settings {
        match kind {
            flpec_control::ControllerKind::Iterative => flpec_control::Settings::Iterative {
                config: self.controller_config(),
                supply_pressure_source: self.supply_pressure_source(),
            },
            flpec_control::ControllerKind::OnDemand => {
                flpec_control::Settings::OnDemand(self.pulse_pause_config())
            }
        }
    }

    /// Where the paper's law reads `P_s`: the reservoir sensor with a finite reservoir (unless
    /// `controller.supply_pressure_source = "fixed"`), else the constant.
    pub fn supply_pressure_source(&self) -> flpec_control::SupplyPressureSource {
        use flpec_control::SupplyPressureSource as S;
        match self.controller.supply_pressure_source {
            Some(source) => source.into(),
            None if self.plant.reservoir.is_finite() => S::Sensor,
            None => S::Fixed,
        }
    }
}
