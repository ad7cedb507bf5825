//! Controller settings by name: the one setter that `flpec replay --set controller.KEY=VALUE`,
//! the C interface (`flpec_controller_set`) and the firmware all call, and [`AnyController`],
//! the closed-loop controller chosen at run time that they all step.
//!
//! A key is a scenario's `[controller]` key name (`small_gain_s_per_pa`, `band_pa`, ...), or,
//! for the settings a scenario derives from other sections, the controller's own field name:
//! `sample_period_s` (a scenario's `1 / sensors.sample_rate_hz`), `atmosphere_pressure_pa`
//! (`ambient.pressure_pa`), `supply_pressure_pa` (`supply.pressure_pa`, iterative only) and
//! `reservoir_sensor_hold_s` (on-demand only, not in scenarios). Every key is listed, with its
//! allowed range, in [`ITERATIVE_KEYS`] and [`ON_DEMAND_KEYS`].
//!
//! A set is atomic: the value is applied to a copy of the settings, the whole copy is
//! validated ([`Config::validate`], [`PulsePauseConfig::validate`]), and only a valid copy
//! replaces the settings. Settings are therefore valid at every moment, and a set that would
//! break a range another setting bounds (say `injection_min_s` above `injection_max_s`) is
//! refused; to move such a pair, set first the one that makes room.
//!
//! ```
//! use flpec_control::settings::{ControllerKind, SetError, Settings};
//! use flpec_control::Controller;
//! let mut s = Settings::new(ControllerKind::Iterative);
//! s.set("small_gain_s_per_pa", 5e-8).unwrap();
//! let e = s.set("small_gain_s_per_pa", 1.0).unwrap_err();
//! assert_eq!(
//!     e.to_string(),
//!     "iterative controller setting small_gain_s_per_pa = 1 is out of range: allowed [0, 1e-5] s/Pa"
//! );
//! assert!(matches!(s.set("band_pa", 1e4), Err(SetError::UnknownKey { .. })));
//! let mut c = s.controller().unwrap();
//! assert_eq!(c.name(), "iterative");
//! ```

use core::fmt;

use crate::config::{Config, ConfigError, Detection, SupplyPressureSource};
use crate::controller::{Controller, Sample};
use crate::events::Output;
use crate::pulse_pause::{PulsePauseConfig, PulsePauseController};
use crate::record::CycleRecord;
use crate::IterativeController;

/// The closed-loop controllers that can be chosen by name at run time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ControllerKind {
    /// The paper's law, [`IterativeController`] (`[controller] type = "iterative"`).
    Iterative,
    /// The pulse-pause controller, [`PulsePauseController`] (`type = "on-demand"`).
    OnDemand,
}

impl ControllerKind {
    /// As a scenario's `[controller] type` spells it: `"iterative"`, `"on-demand"`.
    pub fn as_str(self) -> &'static str {
        match self {
            ControllerKind::Iterative => "iterative",
            ControllerKind::OnDemand => "on-demand",
        }
    }

    /// Every key this controller takes, in the order of its settings struct.
    pub fn keys(self) -> &'static [Key] {
        match self {
            ControllerKind::Iterative => ITERATIVE_KEYS,
            ControllerKind::OnDemand => ON_DEMAND_KEYS,
        }
    }

    /// The key named `name`, and its position in [`ControllerKind::keys`].
    pub fn key(self, name: &str) -> Option<(usize, &'static Key)> {
        self.keys().iter().enumerate().find(|(_, k)| k.name == name)
    }
}

/// One setting a controller takes by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Key {
    /// The key, e.g. `"small_gain_s_per_pa"`.
    pub name: &'static str,
    /// Every constraint on the value, with its unit, in words: the field's own range and the
    /// ranges of other fields it bounds, e.g. `"[sample_period_s, 1] s, at most injection_max_s
    /// and initial_injection_s"`.
    pub allowed: &'static str,
    /// `"<kind> controller setting <name> is out of range: allowed <allowed>"`, ending in a NUL
    /// byte, so that a C caller can be handed it as it is (see [`Key::message`]).
    pub message_nul: &'static str,
}

impl Key {
    /// [`Key::message_nul`] without its NUL.
    pub fn message(&self) -> &'static str {
        self.message_nul.trim_end_matches('\0')
    }
}

macro_rules! keys {
    ($kind:literal; $($name:literal: $allowed:literal,)*) => {
        &[$(Key {
            name: $name,
            allowed: $allowed,
            message_nul: concat!(
                $kind, " controller setting ", $name, " is out of range: allowed ", $allowed, "\0"
            ),
        },)*]
    };
}

/// The keys of the paper's controller: the fields of [`Config`] and `supply_pressure_source`
/// (`0` = [`SupplyPressureSource::Fixed`], `1` = [`SupplyPressureSource::Sensor`]).
pub const ITERATIVE_KEYS: &[Key] = keys! { "iterative";
    "sample_period_s": "[1e-6, 0.01] s, at most injection_min_s, rest_duration_s and timeout_s / 10",
    "atmosphere_pressure_pa": "[1e3, 1e6] Pa, below supply_pressure_pa by at least 4 detection_hysteresis_pa and no_pump_arming_pa",
    "supply_pressure_pa": "(atmosphere_pressure_pa, 1e8] Pa, above atmosphere_pressure_pa by at least 4 detection_hysteresis_pa and no_pump_arming_pa",
    "initial_injection_s": "[injection_min_s, injection_max_s] s",
    "small_gain_s_per_pa": "[0, 1e-5] s/Pa",
    "large_gain_s_per_pa": "[0, 1e-5] s/Pa",
    "injection_min_s": "[sample_period_s, 1] s, at most injection_max_s and initial_injection_s",
    "injection_max_s": "[injection_min_s, 1] s, at least initial_injection_s",
    "exhaust_duration_s": "[0, 1] s",
    "detection_hysteresis_pa": "(0, (supply_pressure_pa - atmosphere_pressure_pa) / 4] Pa",
    "timeout_s": "[10 sample_period_s, 10] s, at least rest_duration_s",
    "no_pump_arming_pa": "[0, supply_pressure_pa - atmosphere_pressure_pa] Pa",
    "rest_duration_s": "[sample_period_s, timeout_s] s",
    "supply_pressure_source": "0 (fixed: supply_pressure_pa) or 1 (sensor: the sample's ps_pa)",
};

/// The keys of the pulse-pause controller: the fields of [`PulsePauseConfig`].
pub const ON_DEMAND_KEYS: &[Key] = keys! { "on-demand";
    "sample_period_s": "[1e-6, 0.01] s, at most injection_min_s, rest_duration_s, reservoir_sensor_hold_s, misfire_window_s / 2 and timeout_s / 10",
    "atmosphere_pressure_pa": "[1e3, 1e6] Pa, below set_point_pa by at least band_pa, pumping_margin_pa, no_pump_arming_pa and 4 detection_hysteresis_pa",
    "set_point_pa": "(atmosphere_pressure_pa, 1e8] Pa, above atmosphere_pressure_pa by at least band_pa, pumping_margin_pa, no_pump_arming_pa and 4 detection_hysteresis_pa",
    "band_pa": "[0, set_point_pa - atmosphere_pressure_pa] Pa",
    "reservoir_sensor_hold_s": "[sample_period_s, 10] s",
    "initial_injection_s": "[injection_min_s, injection_max_s] s",
    "injection_min_s": "[sample_period_s, 1] s, at most injection_max_s and initial_injection_s",
    "injection_max_s": "[injection_min_s, 1] s, at least initial_injection_s and injection_step_max_s",
    "pumping_margin_pa": "[0, set_point_pa - atmosphere_pressure_pa] Pa",
    "margin_gain_s_per_pa": "[0, 1e-5] s/Pa",
    "injection_step_max_s": "[0, injection_max_s] s",
    "exhaust_duration_s": "[0, 1] s",
    "detection_hysteresis_pa": "(0, (set_point_pa - atmosphere_pressure_pa) / 4] Pa, at most ignition_rise_pa",
    "timeout_s": "[10 sample_period_s, 10] s, at least rest_duration_s and 2 misfire_window_s",
    "no_pump_arming_pa": "[0, set_point_pa - atmosphere_pressure_pa] Pa",
    "rest_duration_s": "[sample_period_s, timeout_s] s",
    "misfire_window_s": "[2 sample_period_s, timeout_s / 2] s",
    "ignition_rise_pa": "[detection_hysteresis_pa, 1e7] Pa",
    "max_resparks": "a whole number in [0, 10]",
};

/// Why a setting was refused. The settings are unchanged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SetError {
    /// The controller has no setting of that name ([`ControllerKind::keys`] lists them).
    UnknownKey {
        /// The controller asked.
        kind: ControllerKind,
    },
    /// The value is outside the key's range, or would put a setting it bounds out of range.
    OutOfRange {
        /// The controller asked.
        kind: ControllerKind,
        /// The key, with its allowed range.
        key: &'static Key,
        /// Its position in [`ControllerKind::keys`].
        index: usize,
        /// The refused value.
        value: f64,
        /// What the validation of the whole settings found, where it found something: the key
        /// itself, or the setting whose range the value would break (`None` for
        /// `supply_pressure_source` and `max_resparks` not given as an allowed whole number).
        error: Option<ConfigError>,
    },
}

impl fmt::Display for SetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SetError::UnknownKey { kind } => {
                write!(
                    f,
                    "not a setting of the {} controller; its settings:",
                    kind.as_str()
                )?;
                for (i, k) in kind.keys().iter().enumerate() {
                    write!(f, "{}{}", if i == 0 { " " } else { ", " }, k.name)?;
                }
                Ok(())
            }
            SetError::OutOfRange {
                kind,
                key,
                value,
                error,
                ..
            } => {
                write!(
                    f,
                    "{} controller setting {} = {} is out of range: allowed {}",
                    kind.as_str(),
                    key.name,
                    value,
                    key.allowed
                )?;
                match error {
                    Some(e) if e.field != key.name => write!(f, " (it would leave {e})"),
                    _ => Ok(()),
                }
            }
        }
    }
}

impl core::error::Error for SetError {}

/// Applies `value` to `next` (a copy), validates it, and on success stores it in `current`.
fn commit<C: Copy>(
    current: &mut C,
    next: C,
    validate: fn(&C) -> Result<(), ConfigError>,
    refused: impl Fn(Option<ConfigError>) -> SetError,
) -> Result<(), SetError> {
    validate(&next).map_err(|e| refused(Some(e)))?;
    *current = next;
    Ok(())
}

fn out_of_range(
    kind: ControllerKind,
    index: usize,
    key: &'static Key,
    value: f64,
) -> impl Fn(Option<ConfigError>) -> SetError {
    move |error| SetError::OutOfRange {
        kind,
        key,
        index,
        value,
        error,
    }
}

impl Config {
    /// Sets the field named `key` to `value` \[its unit\], if the settings stay valid
    /// ([`Config::validate`]); see [`crate::settings`]. `exhaust_duration_s` becomes
    /// `Some(value)`. `supply_pressure_source` is not a field of `Config`: set it through
    /// [`Settings::set`].
    pub fn set(&mut self, key: &str, value: f64) -> Result<(), SetError> {
        let kind = ControllerKind::Iterative;
        let (index, k) = kind.key(key).ok_or(SetError::UnknownKey { kind })?;
        let mut next = *self;
        let field = match k.name {
            "sample_period_s" => &mut next.sample_period_s,
            "atmosphere_pressure_pa" => &mut next.atmosphere_pressure_pa,
            "supply_pressure_pa" => &mut next.supply_pressure_pa,
            "initial_injection_s" => &mut next.initial_injection_s,
            "small_gain_s_per_pa" => &mut next.small_gain_s_per_pa,
            "large_gain_s_per_pa" => &mut next.large_gain_s_per_pa,
            "injection_min_s" => &mut next.injection_min_s,
            "injection_max_s" => &mut next.injection_max_s,
            "exhaust_duration_s" => next.exhaust_duration_s.insert(0.0),
            name => match next.detection.field_mut(name) {
                Some(field) => field,
                None => return Err(SetError::UnknownKey { kind }),
            },
        };
        *field = value;
        commit(
            self,
            next,
            Config::validate,
            out_of_range(kind, index, k, value),
        )
    }
}

impl PulsePauseConfig {
    /// Sets the field named `key` to `value` \[its unit\], if the settings stay valid
    /// ([`PulsePauseConfig::validate`]); see [`crate::settings`]. `exhaust_duration_s` becomes
    /// `Some(value)`; `max_resparks` must be a whole number.
    pub fn set(&mut self, key: &str, value: f64) -> Result<(), SetError> {
        let kind = ControllerKind::OnDemand;
        let (index, k) = kind.key(key).ok_or(SetError::UnknownKey { kind })?;
        let refused = out_of_range(kind, index, k, value);
        let mut next = *self;
        let field = match k.name {
            "sample_period_s" => &mut next.sample_period_s,
            "atmosphere_pressure_pa" => &mut next.atmosphere_pressure_pa,
            "set_point_pa" => &mut next.set_point_pa,
            "band_pa" => &mut next.band_pa,
            "reservoir_sensor_hold_s" => &mut next.reservoir_sensor_hold_s,
            "initial_injection_s" => &mut next.initial_injection_s,
            "injection_min_s" => &mut next.injection_min_s,
            "injection_max_s" => &mut next.injection_max_s,
            "pumping_margin_pa" => &mut next.pumping_margin_pa,
            "margin_gain_s_per_pa" => &mut next.margin_gain_s_per_pa,
            "injection_step_max_s" => &mut next.injection_step_max_s,
            "exhaust_duration_s" => next.exhaust_duration_s.insert(0.0),
            "misfire_window_s" => &mut next.misfire_window_s,
            "ignition_rise_pa" => &mut next.ignition_rise_pa,
            "max_resparks" => {
                // A whole number within u32 converts exactly; the range [0, 10] is validate's.
                if !(value >= 0.0 && value <= f64::from(u32::MAX) && value == (value as u32) as f64)
                {
                    return Err(refused(None));
                }
                next.max_resparks = value as u32;
                return commit(self, next, PulsePauseConfig::validate, refused);
            }
            name => match next.detection.field_mut(name) {
                Some(field) => field,
                None => return Err(SetError::UnknownKey { kind }),
            },
        };
        *field = value;
        commit(self, next, PulsePauseConfig::validate, refused)
    }
}

/// The detection hysteresis the built-in scenarios derive \[Pa\]: 3 x the standard deviation
/// of their `P_p` sensor noise (2000 Pa white, 1 kHz second-order Butterworth, sampled at
/// 10 kHz) after the filter (`flpec_sim::sensors::filtered_noise_std_pa`): computed, not typed,
/// so written in full (the shortest text that reads back to its bits, `0x40A5_B285_56A2_88EC`).
#[allow(clippy::excessive_precision)] // every digit is needed for the exact bits
const SCENARIO_HYSTERESIS_PA: f64 = 2777.2604265968457;

/// The built-in scenarios' detection settings: the defaults but for the derived hysteresis.
const SCENARIO_DETECTION: Detection = Detection {
    hysteresis_pa: SCENARIO_HYSTERESIS_PA,
    ..Detection::DEFAULT
};

/// A closed-loop controller's complete settings, for one chosen at run time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Settings {
    /// The paper's controller: its [`Config`] and where it reads `P_s`.
    Iterative {
        /// The law's settings.
        config: Config,
        /// Where `P_s` comes from ([`IterativeController::with_supply_pressure_source`]).
        supply_pressure_source: SupplyPressureSource,
    },
    /// The pulse-pause controller's settings.
    OnDemand(PulsePauseConfig),
}

impl Settings {
    /// The crate's defaults for `kind` ([`Config::default`] with
    /// [`SupplyPressureSource::Fixed`], [`PulsePauseConfig::default`]).
    pub fn new(kind: ControllerKind) -> Settings {
        match kind {
            ControllerKind::Iterative => Settings::Iterative {
                config: Config::default(),
                supply_pressure_source: SupplyPressureSource::Fixed,
            },
            ControllerKind::OnDemand => Settings::OnDemand(PulsePauseConfig::default()),
        }
    }

    /// The settings the built-in scenario gives `kind`, bit for bit: `closed-loop` for the
    /// iterative controller, `air-supply` for the on-demand one (the defaults of
    /// `flpec replay`, of the C interface and of the firmware, so that all three run the same
    /// controller without a `--set`). Written out here because the scenarios are TOML read by
    /// `flpec-sim`, which a microcontroller does not carry; `flpec-control-c`'s test
    /// `tests/defaults.rs` checks them against the scenarios field for field.
    pub fn built_in(kind: ControllerKind) -> Settings {
        match kind {
            // closed-loop: the crate's defaults but for the derived hysteresis; an infinite
            // supply at supply.pressure_pa = 653 kPa, so P_s is the fixed value.
            ControllerKind::Iterative => Settings::Iterative {
                config: Config {
                    detection: SCENARIO_DETECTION,
                    ..Config::default()
                },
                supply_pressure_source: SupplyPressureSource::Fixed,
            },
            // air-supply: set_point_pa = 620 kPa, band_pa = 20 kPa, the derived hysteresis.
            ControllerKind::OnDemand => Settings::OnDemand(PulsePauseConfig {
                set_point_pa: 620_000.0,
                band_pa: 20_000.0,
                detection: SCENARIO_DETECTION,
                ..PulsePauseConfig::default()
            }),
        }
    }

    /// Which controller these settings are for.
    pub fn kind(&self) -> ControllerKind {
        match self {
            Settings::Iterative { .. } => ControllerKind::Iterative,
            Settings::OnDemand(_) => ControllerKind::OnDemand,
        }
    }

    /// Sets `key` to `value` ([`Config::set`], [`PulsePauseConfig::set`], and for the
    /// iterative controller `supply_pressure_source`: `0` fixed, `1` sensor). On an error the
    /// settings are unchanged.
    pub fn set(&mut self, key: &str, value: f64) -> Result<(), SetError> {
        match self {
            Settings::Iterative {
                config,
                supply_pressure_source,
            } => {
                if key != "supply_pressure_source" {
                    return config.set(key, value);
                }
                let kind = ControllerKind::Iterative;
                let (index, k) = kind.key(key).ok_or(SetError::UnknownKey { kind })?;
                *supply_pressure_source = match value {
                    0.0 => SupplyPressureSource::Fixed,
                    1.0 => SupplyPressureSource::Sensor,
                    _ => return Err(out_of_range(kind, index, k, value)(None)),
                };
                Ok(())
            }
            Settings::OnDemand(config) => config.set(key, value),
        }
    }

    /// A controller at rest with these settings. Fails only if settings built by hand (not
    /// through [`Settings::set`]) do not validate.
    pub fn controller(&self) -> Result<AnyController, ConfigError> {
        Ok(match *self {
            Settings::Iterative {
                config,
                supply_pressure_source,
            } => AnyController::Iterative(
                IterativeController::new(config)?
                    .with_supply_pressure_source(supply_pressure_source),
            ),
            Settings::OnDemand(config) => {
                AnyController::OnDemand(PulsePauseController::new(config)?)
            }
        })
    }
}

/// One of the closed-loop controllers, chosen at run time, held by value (no allocation, no
/// `dyn`): what the C interface and the firmware step.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)] // held in place, never moved per sample
pub enum AnyController {
    /// The paper's controller.
    Iterative(IterativeController),
    /// The pulse-pause controller.
    OnDemand(PulsePauseController),
}

impl Controller for AnyController {
    fn on_sample(&mut self, sample: &Sample) -> Output {
        match self {
            AnyController::Iterative(c) => c.on_sample(sample),
            AnyController::OnDemand(c) => c.on_sample(sample),
        }
    }

    fn take_completed_cycle(&mut self) -> Option<CycleRecord> {
        match self {
            AnyController::Iterative(c) => c.take_completed_cycle(),
            AnyController::OnDemand(c) => c.take_completed_cycle(),
        }
    }

    fn current_cycle(&self) -> Option<CycleRecord> {
        match self {
            AnyController::Iterative(c) => c.current_cycle(),
            AnyController::OnDemand(c) => c.current_cycle(),
        }
    }

    fn name(&self) -> &'static str {
        match self {
            AnyController::Iterative(c) => c.name(),
            AnyController::OnDemand(c) => c.name(),
        }
    }
}
