//! Every value checked once at load, each error naming the key, the value (in compact
//! notation) and its allowed range.

use super::{ControllerType, Scenario, ScenarioError};

/// A number as a person writes it: `0.045`, `6e5`, `1e308`, never 300 digits.
pub(crate) fn compact(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// `Err` naming `key`, `v` and `allowed` unless `ok`.
fn require(ok: bool, key: &str, v: f64, allowed: impl ToString) -> Result<(), ScenarioError> {
    if ok {
        Ok(())
    } else {
        Err(ScenarioError::range("", key, compact(v), allowed))
    }
}

/// `v` finite and within `[lo, hi]`.
fn within(key: &str, v: f64, lo: f64, hi: f64) -> Result<(), ScenarioError> {
    require(
        v.is_finite() && (lo..=hi).contains(&v),
        key,
        v,
        format!("[{}, {}]", compact(lo), compact(hi)),
    )
}

impl Scenario {
    /// Validate every value once; the error names the key, the value and the allowed range.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.plant().validate().map_err(|e| match e {
            flpec_model::ModelError::InvalidParameter {
                key,
                value,
                allowed,
            } => ScenarioError::range("", &key, compact(value), allowed),
        })?;
        self.validate_simulation()?;
        self.validate_schedule()?;
        self.validate_sensors()?;
        self.validate_faults()?;
        if self.controller_type() == ControllerType::Iterative {
            self.validate_controller()?;
        }
        Ok(())
    }

    fn validate_simulation(&self) -> Result<(), ScenarioError> {
        let s = &self.simulation;
        require(
            s.t_end_s.is_finite() && s.t_end_s > 0.0,
            "simulation.t_end_s",
            s.t_end_s,
            "> 0 and finite",
        )?;
        within("simulation.rtol", s.rtol, 1e-13, 0.1)?;
        require(
            s.atol.is_finite() && s.atol > 0.0 && s.atol <= 1.0,
            "simulation.atol",
            s.atol,
            "(0, 1]",
        )?;
        require(
            s.output_interval_s.is_finite() && s.output_interval_s > 0.0,
            "simulation.output_interval_s",
            s.output_interval_s,
            "> 0 and finite",
        )?;
        require(
            s.t_end_s / s.output_interval_s <= 1e7,
            "simulation.output_interval_s",
            s.output_interval_s,
            format!(">= t_end_s / 1e7 = {}", compact(s.t_end_s / 1e7)),
        )?;
        require(
            s.max_step_s.is_finite() && s.max_step_s >= 0.0,
            "simulation.max_step_s",
            s.max_step_s,
            ">= 0 (0 = unbounded)",
        )?;
        require(
            s.min_step_s.is_finite()
                && s.min_step_s >= 0.0
                && (s.max_step_s == 0.0 || s.min_step_s < s.max_step_s),
            "simulation.min_step_s",
            s.min_step_s,
            ">= 0 and below simulation.max_step_s",
        )?;
        self.method()?;
        Ok(())
    }

    fn validate_schedule(&self) -> Result<(), ScenarioError> {
        let sc = &self.schedule;
        let non_negative = |key, v: f64| require(v.is_finite() && v >= 0.0, key, v, ">= 0");
        non_negative("schedule.injection_start_s", sc.injection_start_s)?;
        non_negative("schedule.injection_duration_s", sc.injection_duration_s)?;
        if let Some(t) = sc.spark_s {
            non_negative("schedule.spark_s", t)?;
        }
        Ok(())
    }

    fn validate_sensors(&self) -> Result<(), ScenarioError> {
        let n = &self.sensors;
        within("sensors.sample_rate_hz", n.sample_rate_hz, 100.0, 1e7)?;
        for (key, v) in [
            ("sensors.pump_noise_std_pa", n.pump_noise_std_pa),
            ("sensors.chamber_noise_std_pa", n.chamber_noise_std_pa),
        ] {
            require(v.is_finite() && v >= 0.0, key, v, ">= 0 and finite")?;
        }
        let nyquist = 0.5 * n.sample_rate_hz;
        require(
            n.noise_bandwidth_hz.is_finite()
                && n.noise_bandwidth_hz > 0.0
                && n.noise_bandwidth_hz < nyquist,
            "sensors.noise_bandwidth_hz",
            n.noise_bandwidth_hz,
            format!("(0, {}) (below the Nyquist frequency)", compact(nyquist)),
        )
    }

    fn validate_faults(&self) -> Result<(), ScenarioError> {
        let f = &self.faults;
        match (f.pp_sensor_dropout_start_s, f.pp_sensor_dropout_end_s) {
            (None, None) => Ok(()),
            (Some(a), Some(b)) if a.is_finite() && b.is_finite() && 0.0 <= a && a < b => Ok(()),
            (a, _) => Err(ScenarioError::range(
                "",
                "faults.pp_sensor_dropout_start_s",
                a.map_or("absent".into(), compact),
                ">= 0, with faults.pp_sensor_dropout_end_s after it (both or neither)",
            )),
        }
    }

    fn validate_controller(&self) -> Result<(), ScenarioError> {
        self.controller_config().validate().map_err(|e| {
            let key = match e.field {
                "sample_period_s" => "sensors.sample_rate_hz".to_string(),
                "atmosphere_pressure_pa" => "ambient.pressure_pa".to_string(),
                "supply_pressure_pa" => "supply.pressure_pa".to_string(),
                f => format!("controller.{f}"),
            };
            let allowed = format!(
                "{}{}, {}{} {}{}",
                if e.min_inclusive { '[' } else { '(' },
                compact(e.min),
                compact(e.max),
                if e.max_inclusive { ']' } else { ')' },
                e.unit,
                if e.bound_from.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", e.bound_from)
                },
            );
            ScenarioError::range("", &key, compact(e.value), allowed)
        })
    }
}
