//! Every value checked once at load, each error naming the key, the value (in compact
//! notation) and its allowed range.

use super::{ControllerType, Kind, Scenario, ScenarioError};

pub(crate) use crate::text::compact;

/// `Err` naming `key`, `v` and `allowed` unless `ok`.
fn require(ok: bool, key: &str, v: f64, allowed: impl ToString) -> Result<(), ScenarioError> {
    if ok {
        Ok(())
    } else {
        Err(ScenarioError::range("", key, compact(v), allowed))
    }
}

/// Every numeric leaf of a TOML table outside arrays, by dotted key under `prefix`: `(key,
/// value, written as an integer)`: the FMU's parameter list (`flpec-fmu`).
pub fn numeric_leaves(prefix: &str, v: &toml::Value, out: &mut Vec<(String, f64, bool)>) {
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                numeric_leaves(&key, v, out);
            }
        }
        toml::Value::Float(f) => out.push((prefix.to_string(), *f, false)),
        toml::Value::Integer(i) => out.push((prefix.to_string(), *i as f64, true)),
        _ => {}
    }
}

impl Scenario {
    /// Validate every value once; the error names the key, the value and the allowed range.
    /// The plant's keys are the plant's to check ([`flpec_model::params::PLANT_KEYS`] holds
    /// each one's range), the controllers' the controller crate's; this layer checks only the
    /// sections it owns (`[simulation]`, `[schedule]`, `[sensors]`, `[faults]`, `[hil]`) and
    /// the conditions between a controller and the plant.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.plant.validate().map_err(|e| match e {
            flpec_model::ModelError::InvalidParameter {
                key,
                value,
                allowed,
            } => ScenarioError::range("", &key, compact(value), allowed),
        })?;
        self.validate_own_keys()?;
        self.validate_faults()?;
        match self.controller_type() {
            ControllerType::Iterative => self.validate_controller()?,
            ControllerType::OnDemand => self.validate_on_demand()?,
            ControllerType::Schedule => {}
        }
        self.validate_loads()
    }

    /// Loads: at most 64; a profile load names its CSV.
    fn validate_loads(&self) -> Result<(), ScenarioError> {
        if self.plant.loads.len() > 64 {
            return Err(ScenarioError::range(
                "",
                "loads",
                format!("{} loads", self.plant.loads.len()),
                "at most 64",
            ));
        }
        for (i, l) in self.plant.loads.iter().enumerate() {
            if l.kind == flpec_model::params::LoadKind::Profile && l.profile_csv.is_empty() {
                return Err(ScenarioError::range(
                    "",
                    &format!("loads[{i}].profile_csv"),
                    "\"\"",
                    "a CSV file with columns t_s, mdot_kg_per_s",
                ));
            }
        }
        Ok(())
    }

    /// The on-demand controller: a closed-loop scenario with a finite reservoir, a set point
    /// the supply allows, and the pulse-pause settings in range.
    fn validate_on_demand(&self) -> Result<(), ScenarioError> {
        if self.kind != Kind::ClosedLoop {
            return Err(ScenarioError::range(
                "",
                "controller.type",
                "\"on-demand\"",
                format!("\"schedule\" for kind = \"{}\"", self.kind.as_str()),
            ));
        }
        if !self.plant.reservoir.is_finite() {
            return Err(ScenarioError::range(
                "",
                "reservoir.volume_m3",
                compact(self.plant.reservoir.volume_m3),
                "> 0 (the on-demand controller holds a finite reservoir)",
            ));
        }
        let c = self.pulse_pause_config();
        if c.upper_edge_pa() > self.plant.supply.pressure_pa {
            return Err(ScenarioError::range(
                "",
                "controller.set_point_pa",
                compact(c.set_point_pa),
                format!(
                    "set_point_pa + band_pa/2 <= supply.pressure_pa = {} (the reservoir's rated \
                     pressure), i.e. <= {}",
                    compact(self.plant.supply.pressure_pa),
                    compact(self.plant.supply.pressure_pa - 0.5 * c.band_pa)
                ),
            ));
        }
        c.validate().map_err(|e| {
            let key = match e.field {
                "sample_period_s" => "sensors.sample_rate_hz".to_string(),
                "atmosphere_pressure_pa" => "ambient.pressure_pa".to_string(),
                f => format!("controller.{f}"),
            };
            ScenarioError::range("", &key, compact(e.value), e.to_string())
        })
    }

    /// The fixed ranges of [`super::SCENARIO_KEYS`], then what a key owes to another.
    fn validate_own_keys(&self) -> Result<(), ScenarioError> {
        for k in super::SCENARIO_KEYS {
            let v = (k.get)(self);
            require(k.allows(v), k.key, v, k.allowed())?;
        }
        let s = &self.simulation;
        require(
            s.t_end_s / s.output_interval_s <= 1e7,
            "simulation.output_interval_s",
            s.output_interval_s,
            format!(">= t_end_s / 1e7 = {}", compact(s.t_end_s / 1e7)),
        )?;
        require(
            s.max_step_s == 0.0 || s.max_step_s >= s.t_end_s * 1e-6,
            "simulation.max_step_s",
            s.max_step_s,
            format!(
                "0 (unbounded) or >= t_end_s / 1e6 = {} s",
                compact(s.t_end_s * 1e-6)
            ),
        )?;
        require(
            s.max_step_s == 0.0 || s.min_step_s < s.max_step_s,
            "simulation.min_step_s",
            s.min_step_s,
            ">= 0 and below simulation.max_step_s",
        )?;
        require(
            s.min_step_s < 1e-3 * s.t_end_s,
            "simulation.min_step_s",
            s.min_step_s,
            format!("below t_end_s / 1000 = {} s", compact(1e-3 * s.t_end_s)),
        )?;
        self.method()?;
        if let Some(t) = self.schedule.spark_s {
            require(t.is_finite() && t >= 0.0, "schedule.spark_s", t, ">= 0")?;
        }
        let n = &self.sensors;
        let nyquist = 0.5 * n.sample_rate_hz;
        require(
            n.noise_bandwidth_hz < nyquist,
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
