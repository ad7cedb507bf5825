//! The sections of a scenario file: plain serde structs, units in the key names, every field
//! defaulted.

use serde::{Deserialize, Serialize};

use flpec_model::params::KeySpec;
use flpec_model::Configuration;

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
    /// Relative tolerance \[-\] of the integrator. Default 5e-6: chosen from the accuracy
    /// contract (`tests/accuracy_contract.rs`: open-loop headline numbers within 1e-3 of
    /// rtol 1e-9, mass and first-law residuals below 1e-9 and 1e-5, and 16-seed ensembles of
    /// the closed loops whose figures' means lie within 0.25 of the tight ensemble's
    /// seed-to-seed standard deviation) with a margin: `rodas4` holds the ensembles up to 3e-5
    /// and fails at 5e-5, but from 7e-6 the first-law residual of the closed loop reaches
    /// 4-11e-6 (at 1e-5 above 1e-5 at some end times), against at most 1.7e-6 at 5e-6
    /// (docs/speed.md has the table). 5e-6 takes 0.87x the steps of the previous default 3e-6.
    pub rtol: f64,
    /// Absolute tolerance \[-\], relative to each state's nominal magnitude (the engine states
    /// it: e.g. 1e-5 kg for a chamber's mass). Default 5e-6 (see `rtol`).
    pub atol: f64,
    /// Interval of `trace.csv` rows \[s\]. Default 1e-4.
    pub output_interval_s: f64,
    /// Integration method: `"rodas4"` (L-stable Rosenbrock, order 4), `"rodas5"` (L-stable
    /// Rosenbrock, order 5) or `"dopri5"` (Dormand-Prince 5(4)). Default `"rodas4"`: on the
    /// closed loop it takes 4.6x fewer steps and about 25 % less time than Dormand-Prince at
    /// rtol 1e-6, which is stability-bound by the dead volumes (see `cargo run --release -p
    /// flpec-sim --example bench`); `"rodas5"` costs about the same as `"rodas4"` at equal
    /// accuracy (see `flpec_ode::Method::Rodas5`).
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
    /// Accepted integration steps at most: a run that needs more stops with exit 1, naming
    /// the time reached. Default 5e6 (the closed loop takes about 8e3 per simulated second).
    pub max_steps: u64,
    /// Wall time \[s\] at most: a run that takes longer stops with exit 1. Default 600.
    pub max_wall_s: f64,
}

impl Default for SimulationSettings {
    fn default() -> Self {
        Self {
            t_end_s: 1.0,
            rtol: 5e-6,
            atol: 5e-6,
            output_interval_s: 1e-4,
            method: "rodas4".into(),
            max_step_s: 0.0,
            min_step_s: 0.0,
            land_on_samples: false,
            max_steps: 5_000_000,
            max_wall_s: 600.0,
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
    /// Noise of the reservoir pressure sensor \[Pa\] (std per sample, same filter as the
    /// others); read only with a finite reservoir. Default 2000.
    pub reservoir_noise_std_pa: f64,
}

impl Default for SensorSettings {
    fn default() -> Self {
        Self {
            sample_rate_hz: 10_000.0,
            pump_noise_std_pa: 2000.0,
            chamber_noise_std_pa: 0.0,
            noise_bandwidth_hz: 1000.0,
            seed: 1,
            reservoir_noise_std_pa: 2000.0,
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
    /// On-demand: the reservoir pressure to hold \[Pa\], absolute. Default 620000.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub set_point_pa: Option<f64>,
    /// On-demand: width of the band around the set point \[Pa\]. Default 30000.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub band_pa: Option<f64>,
    /// On-demand: the pumping margin `max (P_p - P_s)` each stroke aims at \[Pa\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pumping_margin_pa: Option<f64>,
    /// On-demand: the margin law's gain \[s/Pa\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub margin_gain_s_per_pa: Option<f64>,
    /// On-demand: the largest change of the injection per cycle \[s\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub injection_step_max_s: Option<f64>,
    /// On-demand: how long after a spark a flat `P_c` means a misfire \[s\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub misfire_window_s: Option<f64>,
    /// On-demand: the rise of `P_c` that confirms ignition \[Pa\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ignition_rise_pa: Option<f64>,
    /// On-demand: re-sparks per cycle at most before the timeout recovery.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_resparks: Option<u32>,
    /// The paper's law on a finite reservoir: `"sensor"` reads `P_s` from the reservoir
    /// sensor (the default with a finite reservoir), `"fixed"` uses `supply.pressure_pa`.
    /// Any other spelling is refused with these two named.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub supply_pressure_source: Option<SupplyPressureSourceSetting>,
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
            timeout_s: c.detection.timeout_s,
            no_pump_arming_pa: c.detection.no_pump_arming_pa,
            rest_duration_s: c.detection.rest_duration_s,
            set_point_pa: None,
            band_pa: None,
            pumping_margin_pa: None,
            margin_gain_s_per_pa: None,
            injection_step_max_s: None,
            misfire_window_s: None,
            ignition_rise_pa: None,
            max_resparks: None,
            supply_pressure_source: None,
        }
    }
}

/// Where the paper's law reads `P_s` (`[controller] supply_pressure_source`), as a scenario
/// file spells it: the controller crate's [`flpec_control::SupplyPressureSource`], which has no
/// serde (it builds without dependencies).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SupplyPressureSourceSetting {
    /// `"fixed"`: `supply.pressure_pa`.
    Fixed,
    /// `"sensor"`: the reservoir pressure sensor.
    Sensor,
}

impl From<SupplyPressureSourceSetting> for flpec_control::SupplyPressureSource {
    fn from(s: SupplyPressureSourceSetting) -> Self {
        match s {
            SupplyPressureSourceSetting::Fixed => flpec_control::SupplyPressureSource::Fixed,
            SupplyPressureSourceSetting::Sensor => flpec_control::SupplyPressureSource::Sensor,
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
    /// The pulse-pause controller of `flpec_control::pulse_pause`, holding a finite
    /// reservoir at `controller.set_point_pa`.
    OnDemand,
}

impl ControllerType {
    /// The name used in scenario files.
    pub fn as_str(self) -> &'static str {
        match self {
            ControllerType::Iterative => "iterative",
            ControllerType::Schedule => "schedule",
            ControllerType::OnDemand => "on-demand",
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

/// `[hil]`: the plant-controller link of `flpec serve` / `flpec control` (`docs/HIL.md`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HilSettings {
    /// Samples \[-\] between the sample a command answers and the sample instant it is first
    /// held from, in the built-in run loop: 0 (default) applies the commands of sample `k`
    /// from `t_k`, as the paper's loop does; 1 applies them from `t_(k+1)`, as a real-time
    /// plant does (`flpec serve --realtime`), so that an offline run can be compared with
    /// one. At most [`MAX_ACTUATION_DELAY_SAMPLES`]. Until then the commands are all off.
    pub actuation_delay_samples: u32,
}

/// The largest `[hil] actuation_delay_samples` \[-\] (0.1 s at the paper's 10 kHz).
pub const MAX_ACTUATION_DELAY_SAMPLES: u32 = 1000;

impl HilSettings {
    /// Whether every key has its default (the section is then left out of `to_toml`).
    pub fn is_default(&self) -> bool {
        *self == HilSettings::default()
    }
}

/// The fixed ranges of the scenario's own numeric keys (`[simulation]`, `[schedule]`,
/// `[sensors]`, `[hil]`), kept with the types that use them as the plant keeps its own
/// ([`flpec_model::params::PLANT_KEYS`]). What a key's range also owes to other keys (the
/// trace's interval and the step bounds to `t_end_s`, the noise bandwidth to the Nyquist
/// frequency, a dropout's end to its start) is checked after these, in `validate.rs`.
#[rustfmt::skip]
pub const SCENARIO_KEYS: &[KeySpec<super::Scenario>] = &[
    KeySpec::positive_to("simulation.t_end_s", "s", "the run's end time", 1e4, |s| s.simulation.t_end_s),
    KeySpec::closed("simulation.rtol", "", "the integrator's relative tolerance", 1e-13, 0.1, |s| s.simulation.rtol),
    KeySpec::closed("simulation.atol", "", "the integrator's absolute tolerance, in each state's unit", 1e-14, 1.0, |s| s.simulation.atol),
    KeySpec::positive_to("simulation.output_interval_s", "s", "the interval of trace.csv rows (at least t_end_s / 1e7)", 1e4, |s| s.simulation.output_interval_s),
    KeySpec::closed("simulation.max_step_s", "s", "the largest step (0: unbounded; else at least t_end_s / 1e6)", 0.0, 1e4, |s| s.simulation.max_step_s),
    KeySpec::closed("simulation.min_step_s", "s", "the least step (below max_step_s and t_end_s / 1000)", 0.0, 10.0, |s| s.simulation.min_step_s),
    KeySpec::closed("simulation.max_steps", "", "the integrator's steps at most", 1.0, 1e15, |s| s.simulation.max_steps as f64),
    KeySpec::positive_to("simulation.max_wall_s", "s", "the wall time at most (a run that takes longer stops with exit 1)", 1e6, |s| s.simulation.max_wall_s),
    KeySpec::closed("schedule.injection_start_s", "s", "when the scheduled injection opens", 0.0, 1e4, |s| s.schedule.injection_start_s),
    KeySpec::closed("schedule.injection_duration_s", "s", "how long the scheduled injection stays open", 0.0, 1e4, |s| s.schedule.injection_duration_s),
    KeySpec::closed("sensors.sample_rate_hz", "Hz", "the sample rate of the sensors and the controller", 100.0, 1e7, |s| s.sensors.sample_rate_hz),
    KeySpec::closed("sensors.pump_noise_std_pa", "Pa", "the standard deviation of the white noise per sample on P_p, before the filter", 0.0, 1e6, |s| s.sensors.pump_noise_std_pa),
    KeySpec::closed("sensors.chamber_noise_std_pa", "Pa", "the same on P_c and P_e", 0.0, 1e6, |s| s.sensors.chamber_noise_std_pa),
    KeySpec::positive_to("sensors.noise_bandwidth_hz", "Hz", "the bandwidth of the noise filter (below the Nyquist frequency)", 5e6, |s| s.sensors.noise_bandwidth_hz),
    KeySpec::closed("sensors.reservoir_noise_std_pa", "Pa", "the same on the reservoir pressure sensor", 0.0, 1e6, |s| s.sensors.reservoir_noise_std_pa),
    KeySpec::closed("hil.actuation_delay_samples", "", "samples between the sample a command answers and the one it is first held from", 0.0, MAX_ACTUATION_DELAY_SAMPLES as f64, |s| s.hil.actuation_delay_samples as f64),
];
