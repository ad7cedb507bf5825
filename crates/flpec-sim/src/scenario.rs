//! Scenario files: TOML with serde, every key defaulted, `--set KEY=VALUE` overrides by dotted
//! key, validated once at load with errors that name the file or flag, the key, the value and
//! the allowed range.

use std::path::Path;

use serde::{Deserialize, Serialize};

use flpec_model::params::{
    Ambient, BreatheIn, Combustion, CombustionChamber, CombustionValveParams, ExhaustValveParams,
    FlowParams, GasSection, Injector, PistonParams, PumpParams, Supply,
};
use flpec_model::{Configuration, PlantParams};
use flpec_ode::Method;

/// The built-in scenarios, name and file text (the files under `scenarios/`).
pub const BUILT_IN: [(&str, &str); 4] = [
    (
        "injection",
        include_str!("../../../scenarios/injection.toml"),
    ),
    (
        "open-combustion",
        include_str!("../../../scenarios/open-combustion.toml"),
    ),
    (
        "closed-loop",
        include_str!("../../../scenarios/closed-loop.toml"),
    ),
    ("misfire", include_str!("../../../scenarios/misfire.toml")),
];

/// What a scenario simulates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// Figure 5: the chamber alone, the injector open on a schedule.
    Injection,
    /// Figure 6: injection, spark, the valve venting to the atmosphere.
    OpenCombustion,
    /// Figure 8: the whole device with the controller and noisy sensors.
    ClosedLoop,
}

impl Kind {
    /// The scenario-file spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Injection => "injection",
            Kind::OpenCombustion => "open-combustion",
            Kind::ClosedLoop => "closed-loop",
        }
    }
    /// The plant configuration it needs.
    pub fn configuration(self) -> Configuration {
        match self {
            Kind::Injection => Configuration::Chamber,
            Kind::OpenCombustion => Configuration::OpenChamber,
            Kind::ClosedLoop => Configuration::Device,
        }
    }
}

/// `[simulation]`: the run's length, the integrator and the trace sampling.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationSettings {
    /// End time \[s\]. Default 1.0.
    pub t_end_s: f64,
    /// Relative tolerance \[-\] of the integrator. Default 1e-6.
    pub rtol: f64,
    /// Absolute tolerance \[-\], relative to each state's nominal magnitude (the engine states
    /// it: e.g. 1e-5 kg for a chamber's mass). Default 1e-6.
    pub atol: f64,
    /// Interval of `trace.csv` rows \[s\]. Default 1e-4.
    pub output_interval_s: f64,
    /// Integration method: `"rodas4"` (L-stable Rosenbrock) or `"dopri5"` (Dormand-Prince
    /// 5(4)). Default `"rodas4"`: on the closed loop it takes 4.6x fewer steps and about 25 %
    /// less time than Dormand-Prince at rtol 1e-6, which is stability-bound by the dead
    /// volumes (see `cargo run --release -p flpec-sim --example bench`).
    pub method: String,
    /// Largest step \[s\]. Default: unbounded (`0` = unbounded).
    pub max_step_s: f64,
    /// Smallest step \[s\] a rejection may shrink to before the run stops with an error (steps
    /// shortened to land on events and sample instants are exempt). Default 0: only round-off
    /// limits it.
    pub min_step_s: f64,
    /// Land a step on every sensor sample instant instead of reading the samples from the
    /// integrator's dense output. Default `false`: dense output is as accurate (it is of the
    /// method's order) and the benchmark shows it several times cheaper.
    pub land_on_samples: bool,
}

impl Default for SimulationSettings {
    fn default() -> Self {
        Self {
            t_end_s: 1.0,
            rtol: 1e-6,
            atol: 1e-6,
            output_interval_s: 1e-4,
            method: "rodas4".into(),
            max_step_s: 0.0,
            min_step_s: 0.0,
            land_on_samples: false,
        }
    }
}

/// `[schedule]`: open-loop commands for the injection and open-combustion tests.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Schedule {
    /// Injector opens \[s\]. Default 0.
    pub injection_start_s: f64,
    /// Injector open for \[s\]. Default 0.040.
    pub injection_duration_s: f64,
    /// Spark time \[s\]; absent: no spark.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spark_s: Option<f64>,
}

impl Default for Schedule {
    fn default() -> Self {
        Self {
            injection_start_s: 0.0,
            injection_duration_s: 0.040,
            spark_s: None,
        }
    }
}

/// `[sensors]`: sampling and band-limited noise (MODEL.md 8).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSettings {
    /// Sample rate \[Hz\] of the sensors and the controller. Default 10000.
    pub sample_rate_hz: f64,
    /// Standard deviation \[Pa\] of the white noise per sample on `P_p`, before the filter.
    /// Default 2000.
    pub pump_noise_std_pa: f64,
    /// The same on `P_c` and `P_e` (independent streams) \[Pa\]. Default 0.
    pub chamber_noise_std_pa: f64,
    /// Bandwidth \[Hz\] of the second-order Butterworth low-pass. Default 1000.
    pub noise_bandwidth_hz: f64,
    /// Seed of the ChaCha8 generator. Default 1.
    pub seed: u64,
}

impl Default for SensorSettings {
    fn default() -> Self {
        Self {
            sample_rate_hz: 10_000.0,
            pump_noise_std_pa: 2000.0,
            chamber_noise_std_pa: 0.0,
            noise_bandwidth_hz: 1000.0,
            seed: 1,
        }
    }
}

/// The least default detection hysteresis \[Pa\] (a noiseless sensor).
pub const MIN_DEFAULT_HYSTERESIS_PA: f64 = 500.0;

/// `[controller]`: the pressure-based iterative controller (MODEL.md 9).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSettings {
    /// Which controller runs: `"iterative"` (the paper's pressure-based law, MODEL.md 9) or
    /// `"schedule"` (the open-loop `[schedule]` of the injection and open-combustion tests).
    /// Absent: `"iterative"` for `kind = "closed-loop"`, `"schedule"` otherwise.
    #[serde(rename = "type", skip_serializing_if = "Option::is_none")]
    pub law: Option<ControllerType>,
    /// `T_d(0)` \[s\]. Default 0.040.
    pub initial_injection_s: f64,
    /// `L_small` \[s/Pa\] of (25). Default 6e-8.
    pub small_gain_s_per_pa: f64,
    /// `L_large` \[s/Pa\] of (25). Default 1e-7.
    pub large_gain_s_per_pa: f64,
    /// Lower bound of `T_d` \[s\]. Default 0.005.
    pub injection_min_s: f64,
    /// Upper bound of `T_d` \[s\]. Default 0.080.
    pub injection_max_s: f64,
    /// Exhaust open time \[s\]; absent: the cycle's injection duration.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exhaust_duration_s: Option<f64>,
    /// Detection hysteresis \[Pa\]; absent: 3 x the filtered noise standard deviation of
    /// `P_p`, and at least 500 Pa (so that a noiseless sensor still has a threshold above the
    /// plant's own ripple).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub detection_hysteresis_pa: Option<f64>,
    /// Timeout \[s\] for an expected event. Default 0.060.
    pub timeout_s: f64,
    /// Rise of `P_p` above its value at the spark that arms the no-pump end of stroke \[Pa\].
    /// Default 20000.
    pub no_pump_arming_pa: f64,
    /// How long `P_p` must stay within 2 h for the piston to count as at rest and the spark to
    /// fire without waiting for a `P_p` minimum \[s\]. Default 0.020.
    pub rest_duration_s: f64,
}

impl Default for ControllerSettings {
    /// The controller crate's own defaults (one source of truth); only the hysteresis is left
    /// to be derived from the sensor noise.
    fn default() -> Self {
        let c = flpec_control::Config::default();
        Self {
            law: None,
            initial_injection_s: c.initial_injection_s,
            small_gain_s_per_pa: c.small_gain_s_per_pa,
            large_gain_s_per_pa: c.large_gain_s_per_pa,
            injection_min_s: c.injection_min_s,
            injection_max_s: c.injection_max_s,
            exhaust_duration_s: c.exhaust_duration_s,
            detection_hysteresis_pa: None,
            timeout_s: c.timeout_s,
            no_pump_arming_pa: c.no_pump_arming_pa,
            rest_duration_s: c.rest_duration_s,
        }
    }
}

/// The controllers a scenario can choose (`[controller] type`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerType {
    /// The paper's pressure-based iterative controller.
    Iterative,
    /// The open-loop schedule of `[schedule]`.
    Schedule,
}

impl ControllerType {
    /// The name used in scenario files.
    pub fn as_str(self) -> &'static str {
        match self {
            ControllerType::Iterative => "iterative",
            ControllerType::Schedule => "schedule",
        }
    }
}

/// `[faults]`: what goes wrong on purpose, to see the controller cope (the paper's
/// conclusion names misfiring as the case its controller lacks).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Faults {
    /// Indices (0 = the first) of commanded sparks that do not ignite: the charge stays in the
    /// chamber unburned and counts towards the next spark that fires. Default none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub misfire_sparks: Vec<u32>,
    /// Start \[s\] of a dropout of the `P_p` sensor: it reads no value (NaN) from here...
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pp_sensor_dropout_start_s: Option<f64>,
    /// ...until here \[s\] (exclusive).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pp_sensor_dropout_end_s: Option<f64>,
}

impl Faults {
    /// Whether commanded spark `index` misfires.
    pub fn misfires(&self, index: u32) -> bool {
        self.misfire_sparks.contains(&index)
    }
    /// Whether the `P_p` sensor is dead at `t_s`.
    pub fn pp_sensor_dead(&self, t_s: f64) -> bool {
        matches!((self.pp_sensor_dropout_start_s, self.pp_sensor_dropout_end_s), (Some(a), Some(b)) if t_s >= a && t_s < b)
    }
}

/// A whole scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Scenario name, used for the default output folder.
    pub name: String,
    /// One line on what it shows.
    #[serde(default)]
    pub description: String,
    /// What it simulates.
    pub kind: Kind,
    /// `[simulation]`
    #[serde(default)]
    pub simulation: SimulationSettings,
    /// `[schedule]` (injection and open-combustion).
    #[serde(default)]
    pub schedule: Schedule,
    /// `[ambient]`
    #[serde(default)]
    pub ambient: Ambient,
    /// `[supply]`
    #[serde(default)]
    pub supply: Supply,
    /// `[gas]`
    #[serde(default)]
    pub gas: GasSection,
    /// `[combustion_chamber]`
    #[serde(default)]
    pub combustion_chamber: CombustionChamber,
    /// `[injector]`
    #[serde(default)]
    pub injector: Injector,
    /// `[breathe_in]`
    #[serde(default)]
    pub breathe_in: BreatheIn,
    /// `[combustion]`
    #[serde(default)]
    pub combustion: Combustion,
    /// `[combustion_valve]`
    #[serde(default)]
    pub combustion_valve: CombustionValveParams,
    /// `[exhaust_valve]`
    #[serde(default)]
    pub exhaust_valve: ExhaustValveParams,
    /// `[piston]`
    #[serde(default)]
    pub piston: PistonParams,
    /// `[pump]`
    #[serde(default)]
    pub pump: PumpParams,
    /// `[flow]`
    #[serde(default)]
    pub flow: FlowParams,
    /// `[sensors]`
    #[serde(default)]
    pub sensors: SensorSettings,
    /// `[controller]`
    #[serde(default)]
    pub controller: ControllerSettings,
    /// `[faults]`
    #[serde(default)]
    pub faults: Faults,
}

/// Why a scenario could not be loaded. Every message is one line naming the file or flag.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{path}: cannot read scenario file: {reason} (built-in scenarios: injection, open-combustion, closed-loop)")]
    Read {
        /// The path given.
        path: String,
        /// The OS's reason.
        reason: String,
    },
    /// The file is not valid TOML.
    #[error("{origin}: malformed TOML: {message}")]
    Malformed {
        /// File name.
        origin: String,
        /// The parser's message, on one line.
        message: String,
    },
    /// A `--set` flag is not `KEY=VALUE` or names a key that cannot exist.
    #[error("--set {flag}: {reason}")]
    BadSet {
        /// The flag's text.
        flag: String,
        /// What is wrong.
        reason: String,
    },
    /// A key is unknown or has the wrong type.
    #[error("{origin}: {key}: {message}")]
    Key {
        /// File name or `--set KEY=VALUE`.
        origin: String,
        /// Dotted key.
        key: String,
        /// The deserialiser's message.
        message: String,
    },
    /// A value is out of its allowed range.
    #[error("{origin}: {key} = {value}: allowed {allowed}")]
    Range {
        /// File name, or the `--set` flag that set the key.
        origin: String,
        /// Dotted key.
        key: String,
        /// The value.
        value: String,
        /// The allowed range.
        allowed: String,
    },
}

impl ScenarioError {
    fn range(origin: &str, key: &str, value: impl ToString, allowed: impl ToString) -> Self {
        ScenarioError::Range {
            origin: origin.to_string(),
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Parse a `--set` value as a TOML value (number, boolean, quoted string, array); anything
/// else is taken as a bare string (so `method=dopri5` works, and `mass_kg=heavy` is refused by
/// the type check with the key named).
fn parse_value(text: &str) -> toml::Value {
    match format!("v = {text}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").unwrap_or(toml::Value::String(text.into())),
        Err(_) => toml::Value::String(text.into()),
    }
}

fn apply_set(table: &mut toml::Table, flag: &str) -> Result<String, ScenarioError> {
    let bad = |reason: &str| ScenarioError::BadSet {
        flag: flag.to_string(),
        reason: reason.to_string(),
    };
    let (key, value) = flag
        .split_once('=')
        .ok_or_else(|| bad("expected KEY=VALUE, e.g. piston.mass_kg=0.6"))?;
    let key = key.trim();
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(bad("empty key segment"));
    }
    let mut t = table;
    for p in &parts[..parts.len() - 1] {
        let entry = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry
            .as_table_mut()
            .ok_or_else(|| bad(&format!("`{p}` is not a section")))?;
    }
    t.insert(
        parts[parts.len() - 1].to_string(),
        parse_value(value.trim()),
    );
    Ok(key.to_string())
}

impl Scenario {
    /// Load a scenario by built-in name or path, apply `--set` overrides in order, validate.
    pub fn load(source: &str, sets: &[String]) -> Result<Scenario, ScenarioError> {
        let (origin, text) = match BUILT_IN.iter().find(|(n, _)| *n == source) {
            Some((name, text)) if !Path::new(source).exists() => {
                (format!("built-in scenario {name}"), text.to_string())
            }
            _ => {
                let text = std::fs::read_to_string(source).map_err(|e| ScenarioError::Read {
                    path: source.to_string(),
                    reason: e.to_string(),
                })?;
                (source.to_string(), text)
            }
        };
        Self::from_toml(&origin, &text, sets)
    }

    /// Parse scenario text (`origin` names it in errors), apply overrides, validate.
    pub fn from_toml(origin: &str, text: &str, sets: &[String]) -> Result<Scenario, ScenarioError> {
        let mut table: toml::Table =
            text.parse()
                .map_err(|e: toml::de::Error| ScenarioError::Malformed {
                    origin: origin.into(),
                    message: one_line(&e.to_string()),
                })?;
        let mut set_keys = Vec::new();
        for flag in sets {
            set_keys.push((apply_set(&mut table, flag)?, flag.clone()));
        }
        let origin_of = |key: &str| {
            set_keys
                .iter()
                .rev()
                .find(|(k, _)| {
                    k == key
                        || key.starts_with(&format!("{k}."))
                        || k.starts_with(&format!("{key}."))
                })
                .map_or(origin.to_string(), |(_, f)| format!("--set {f}"))
        };
        let scenario: Scenario = serde_path_to_error::deserialize(toml::Value::Table(table))
            .map_err(|e| {
                let key = e.path().to_string();
                let message = one_line(&e.inner().to_string());
                let full_key = key.clone();
                ScenarioError::Key {
                    origin: origin_of(&full_key),
                    key: full_key,
                    message,
                }
            })?;
        scenario.validate().map_err(|e| match e {
            ScenarioError::Range {
                key,
                value,
                allowed,
                ..
            } => ScenarioError::Range {
                origin: origin_of(&key),
                key,
                value,
                allowed,
            },
            other => other,
        })?;
        Ok(scenario)
    }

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

    /// The fully resolved scenario as TOML (valid as a scenario file).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"))
    }

    /// Validate every value once; the error names the key, the value and the allowed range.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.plant().validate().map_err(|e| match e {
            flpec_model::ModelError::InvalidParameter {
                key,
                value,
                allowed,
            } => ScenarioError::range("", &key, value, allowed),
        })?;
        let s = &self.simulation;
        let positive = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ScenarioError::range("", key, v, "> 0 and finite"))
            }
        };
        positive("simulation.t_end_s", s.t_end_s)?;
        if !(s.rtol.is_finite() && s.rtol >= 1e-13 && s.rtol <= 0.1) {
            return Err(ScenarioError::range(
                "",
                "simulation.rtol",
                s.rtol,
                "[1e-13, 0.1]",
            ));
        }
        if !(s.atol.is_finite() && s.atol > 0.0 && s.atol <= 1.0) {
            return Err(ScenarioError::range(
                "",
                "simulation.atol",
                s.atol,
                "(0, 1]",
            ));
        }
        positive("simulation.output_interval_s", s.output_interval_s)?;
        if s.t_end_s / s.output_interval_s > 1e7 {
            return Err(ScenarioError::range(
                "",
                "simulation.output_interval_s",
                s.output_interval_s,
                format!(">= t_end_s / 1e7 = {}", s.t_end_s / 1e7),
            ));
        }
        if !(s.max_step_s.is_finite() && s.max_step_s >= 0.0) {
            return Err(ScenarioError::range(
                "",
                "simulation.max_step_s",
                s.max_step_s,
                ">= 0 (0 = unbounded)",
            ));
        }
        if !(s.min_step_s.is_finite()
            && s.min_step_s >= 0.0
            && (s.max_step_s == 0.0 || s.min_step_s < s.max_step_s))
        {
            return Err(ScenarioError::range(
                "",
                "simulation.min_step_s",
                s.min_step_s,
                ">= 0 and below simulation.max_step_s",
            ));
        }
        self.method()?;
        let sc = &self.schedule;
        if !(sc.injection_start_s.is_finite() && sc.injection_start_s >= 0.0) {
            return Err(ScenarioError::range(
                "",
                "schedule.injection_start_s",
                sc.injection_start_s,
                ">= 0",
            ));
        }
        if !(sc.injection_duration_s.is_finite() && sc.injection_duration_s >= 0.0) {
            return Err(ScenarioError::range(
                "",
                "schedule.injection_duration_s",
                sc.injection_duration_s,
                ">= 0",
            ));
        }
        if let Some(t) = sc.spark_s {
            if !(t.is_finite() && t >= 0.0) {
                return Err(ScenarioError::range("", "schedule.spark_s", t, ">= 0"));
            }
        }
        let n = &self.sensors;
        if !(n.sample_rate_hz.is_finite() && n.sample_rate_hz >= 100.0 && n.sample_rate_hz <= 1e7) {
            return Err(ScenarioError::range(
                "",
                "sensors.sample_rate_hz",
                n.sample_rate_hz,
                "[100, 1e7]",
            ));
        }
        for (key, v) in [
            ("sensors.pump_noise_std_pa", n.pump_noise_std_pa),
            ("sensors.chamber_noise_std_pa", n.chamber_noise_std_pa),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ScenarioError::range("", key, v, ">= 0 and finite"));
            }
        }
        let nyquist = 0.5 * n.sample_rate_hz;
        if !(n.noise_bandwidth_hz.is_finite()
            && n.noise_bandwidth_hz > 0.0
            && n.noise_bandwidth_hz < nyquist)
        {
            return Err(ScenarioError::range(
                "",
                "sensors.noise_bandwidth_hz",
                n.noise_bandwidth_hz,
                format!("(0, {nyquist}) (below the Nyquist frequency)"),
            ));
        }
        let f = &self.faults;
        match (f.pp_sensor_dropout_start_s, f.pp_sensor_dropout_end_s) {
            (None, None) => {}
            (Some(a), Some(b)) if a.is_finite() && b.is_finite() && 0.0 <= a && a < b => {}
            (a, _) => {
                return Err(ScenarioError::range(
                    "",
                    "faults.pp_sensor_dropout_start_s",
                    a.map_or("absent".into(), |v| v.to_string()),
                    ">= 0, with faults.pp_sensor_dropout_end_s after it (both or neither)",
                ))
            }
        }
        if self.kind == Kind::ClosedLoop {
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
                    e.min,
                    e.max,
                    if e.max_inclusive { ']' } else { ')' },
                    e.unit,
                    if e.bound_from.is_empty() {
                        String::new()
                    } else {
                        format!(" ({})", e.bound_from)
                    },
                );
                ScenarioError::range("", &key, e.value, allowed)
            })?;
        }
        Ok(())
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
