//! The controller's settings: one plain struct, every field with its unit, default and meaning,
//! validated once by [`Config::validate`].

use core::fmt;

/// Detection hysteresis per standard deviation of the filtered sensor noise: MODEL.md section 9
/// sizes `h` at 3 x the filtered noise standard deviation.
pub const HYSTERESIS_PER_NOISE_STD: f64 = 3.0;

/// The controller's settings. All pressures are absolute, in pascals; all times in seconds.
///
/// Defaults are MODEL.md section 10 (the closed-loop device). Every field is checked by
/// [`Config::validate`], which [`IterativeController::new`](crate::IterativeController::new) calls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Sample period `dt` \[s\], 1 / sample rate. Default `1e-4` (10 kHz). Allowed
    /// `[1e-6, 0.01]`.
    /// Every commanded duration is rounded to a whole number of samples (zero-order hold), and
    /// time is advanced by this when a sample's `t_s` is missing or not increasing.
    pub sample_period_s: f64,
    /// `P_atm` \[Pa\], atmospheric pressure. Default `101325`. Allowed `[1e3, 1e6]`. The error
    /// term of the pumped branch of (24) is `P_e - P_atm`.
    pub atmosphere_pressure_pa: f64,
    /// `P_s` \[Pa\], supply pressure, equal to the reservoir pressure the pump delivers into
    /// (MODEL.md section 1). Default `653000`. Allowed `(atmosphere_pressure_pa, 1e8]`. The
    /// pumping threshold: pumping is seen when `P_p > P_s + h`.
    pub supply_pressure_pa: f64,
    /// `T_d(0)` \[s\], the first injection, from rest, starting at the first sample. Default
    /// `0.040`. Allowed `[injection_min_s, injection_max_s]`.
    pub initial_injection_s: f64,
    /// `L_small` of (25) \[s/Pa\]: the gain of (24) after a cycle that pumped,
    /// `T_d(k+1) = T_d(k) - L_small (P_e|P_p=P_s down - P_atm)`. Default `6e-8`.
    /// Allowed `[0, 1e-5]`.
    pub small_gain_s_per_pa: f64,
    /// `L_large` of (25) \[s/Pa\]: the gain of (24) after a cycle that did not pump,
    /// `T_d(k+1) = T_d(k) - L_large (max P_p - P_s)` (a lengthening while `max P_p < P_s`).
    /// Default `1e-7`. Allowed `[0, 1e-5]`.
    pub large_gain_s_per_pa: f64,
    /// `T_d,min` \[s\], the lower bound of every computed injection. Default `0.005`.
    /// Allowed `[sample_period_s, 1]`.
    pub injection_min_s: f64,
    /// `T_d,max` \[s\], the upper bound of every computed injection. Default `0.080`.
    /// Allowed `[injection_min_s, 1]`.
    pub injection_max_s: f64,
    /// `T_ex,d` \[s\], how long the exhaust stays open from the end of the power stroke.
    /// Default `None`: the injection duration of that same end of stroke, `T_d(k+1)` (the
    /// paper's figure 7 pairs them). `Some(d)` allowed in `[0, 1]` (`0` keeps it shut). Whatever
    /// its length, the exhaust is shut at the latest at the spark.
    pub exhaust_duration_s: Option<f64>,
    /// How strokes, extrema and rest are detected: `h`, the event timeout, the no-pump arming
    /// rise and the rest duration ([`Detection`], shared with the pulse-pause controller). Its
    /// span `P_s - P_atm` is `supply_pressure_pa - atmosphere_pressure_pa`.
    pub detection: Detection,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            sample_period_s: 1e-4,
            atmosphere_pressure_pa: 101_325.0,
            supply_pressure_pa: 653_000.0,
            initial_injection_s: 0.040,
            small_gain_s_per_pa: 6e-8,
            large_gain_s_per_pa: 1e-7,
            injection_min_s: 0.005,
            injection_max_s: 0.080,
            exhaust_duration_s: None,
            detection: Detection::default(),
        }
    }
}

/// The detection settings both closed-loop controllers share (the paper's
/// [`Config::detection`] and the pulse-pause
/// [`PulsePauseConfig::detection`](crate::PulsePauseConfig::detection)): what they mean,
/// their defaults and their checks are the same for both. All pressures in pascals, all times
/// in seconds.
///
/// Two ranges depend on the controller's pressure span `P_s - P_atm` \[Pa\]
/// (`supply_pressure_pa - atmosphere_pressure_pa` for [`Config`],
/// `set_point_pa - atmosphere_pressure_pa` for the pulse-pause controller): [`Span`] carries
/// it into [`Detection::validate`]. By name (scenario keys, [`Config::set`]) the fields are
/// `detection_hysteresis_pa`, `timeout_s`, `no_pump_arming_pa` and `rest_duration_s`, and
/// an out-of-range error names them so.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detection {
    /// `h` \[Pa\], the detection hysteresis (key `detection_hysteresis_pa`). Default `2800`,
    /// 3 x the filtered noise standard deviation at the default sensor noise (see
    /// [`HYSTERESIS_PER_NOISE_STD`] and [`Config::hysteresis_for_noise`]). Allowed
    /// `(0, span / 4]`. Larger is more robust to noise and detects later: an extremum is
    /// confirmed once the signal has moved `h` away from it. It applies to the 0.8 ms mean of
    /// `P_p` the controller detects on (at the default noise its standard deviation is about
    /// 0.7 of the sensor's, its change over 0.3 ms under half), so 3 x the sensor's filtered
    /// noise is a conservative choice.
    pub hysteresis_pa: f64,
    /// Timeout \[s\] for an expected event: the end of the power stroke, counted from the
    /// spark (for the pulse-pause controller, the latest spark or re-spark), and the spark
    /// condition, counted from the end of the injection. Default `0.060` (a resonant period
    /// is about 50 ms). Allowed `[10 sample_period_s, 10]`.
    pub timeout_s: f64,
    /// \[Pa\] How far `P_p` must rise above its value at the spark before the no-pump end of
    /// stroke (`P_p` peaked) is armed, so that noise on a still piston (a misfire) is never
    /// taken for a stroke. Default `20000`. Allowed `[0, span]`.
    pub no_pump_arming_pa: f64,
    /// \[s\] How long `P_p` must stay within [`crate::detect::REST_BAND_PER_HYSTERESIS`] `h`
    /// for the piston to count as at rest, so that the spark need not wait for a `P_p` minimum
    /// that will not come (at the defaults the piston stops at `V_e,min` on the return
    /// stroke). Default `0.020` ([`crate::detect::REST_DURATION_S`]): a 20 Hz bounce stays
    /// that long near an extremum only if it is a few `h` deep. Shorter sparks sooner after a
    /// settled return; longer waits more often for a true minimum. Allowed
    /// `[sample_period_s, timeout_s]`.
    pub rest_duration_s: f64,
}

impl Default for Detection {
    fn default() -> Self {
        Detection::DEFAULT
    }
}

/// A controller's pressure span `P_s - P_atm` \[Pa\] and how its errors name it: the upper
/// bounds of [`Detection::hysteresis_pa`] (a quarter of it) and
/// [`Detection::no_pump_arming_pa`] (all of it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span {
    /// `P_s - P_atm` \[Pa\].
    pub pa: f64,
    /// The bound of `h` in words, e.g. `"max is (supply_pressure_pa - atmosphere_pressure_pa) / 4"`.
    pub quarter_words: &'static str,
    /// The bound of the arming rise in words, e.g.
    /// `"max is supply_pressure_pa - atmosphere_pressure_pa"`.
    pub whole_words: &'static str,
}

impl Detection {
    /// The defaults, as a constant (for `..Detection::DEFAULT` in constants).
    pub const DEFAULT: Detection = Detection {
        hysteresis_pa: 2800.0,
        timeout_s: 0.060,
        no_pump_arming_pa: 20_000.0,
        rest_duration_s: crate::detect::REST_DURATION_S,
    };

    /// The field named `key` (`detection_hysteresis_pa`, `timeout_s`, `no_pump_arming_pa`,
    /// `rest_duration_s`), for the by-name setters.
    pub fn field_mut(&mut self, key: &str) -> Option<&mut f64> {
        match key {
            "detection_hysteresis_pa" => Some(&mut self.hysteresis_pa),
            "timeout_s" => Some(&mut self.timeout_s),
            "no_pump_arming_pa" => Some(&mut self.no_pump_arming_pa),
            "rest_duration_s" => Some(&mut self.rest_duration_s),
            _ => None,
        }
    }

    /// Checks the four fields, in declaration order, for a controller sampled every
    /// `sample_period_s` \[s\] over `span`, and returns the first that is out of range (named
    /// by its key, as the by-name setters spell it).
    pub fn validate(&self, sample_period_s: f64, span: Span) -> Result<(), ConfigError> {
        Check {
            field: "detection_hysteresis_pa",
            value: self.hysteresis_pa,
            min: 0.0,
            min_inclusive: false,
            max: span.pa / 4.0,
            max_inclusive: true,
            unit: "Pa",
            bound_from: span.quarter_words,
        }
        .run()?;
        closed(
            "timeout_s",
            self.timeout_s,
            10.0 * sample_period_s,
            10.0,
            "s",
            "min is 10 sample_period_s",
        )
        .run()?;
        closed(
            "no_pump_arming_pa",
            self.no_pump_arming_pa,
            0.0,
            span.pa,
            "Pa",
            span.whole_words,
        )
        .run()?;
        closed(
            "rest_duration_s",
            self.rest_duration_s,
            sample_period_s,
            self.timeout_s,
            "s",
            "range is sample_period_s..timeout_s",
        )
        .run()
    }
}

/// Where a controller takes the supply (reservoir) pressure `P_s` from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SupplyPressureSource {
    /// The constant [`Config::supply_pressure_pa`]: the paper's infinite supply, today's
    /// behaviour. The default.
    #[default]
    Fixed,
    /// The reservoir sensor, [`Sample::ps_pa`](crate::Sample::ps_pa), filtered and held
    /// through short gaps (see
    /// [`IterativeController::with_supply_pressure_source`](crate::IterativeController::with_supply_pressure_source)).
    Sensor,
}

impl SupplyPressureSource {
    /// Every source, for parsers and documentation.
    pub const ALL: [SupplyPressureSource; 2] =
        [SupplyPressureSource::Fixed, SupplyPressureSource::Sensor];

    /// A stable snake_case name for settings files and logs (`"fixed"`, `"sensor"`).
    pub fn as_str(&self) -> &'static str {
        match self {
            SupplyPressureSource::Fixed => "fixed",
            SupplyPressureSource::Sensor => "sensor",
        }
    }

    /// The source named `name` (as [`SupplyPressureSource::as_str`] spells it), if any.
    pub fn from_name(name: &str) -> Option<SupplyPressureSource> {
        Self::ALL.into_iter().find(|s| s.as_str() == name)
    }
}

/// A [`Config`] field out of its allowed range (or not finite).
///
/// The allowed range is `min..max`, each end closed or open as `min_inclusive` and
/// `max_inclusive` say; where an end is another field's value, `bound_from` names that field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConfigError {
    /// The field's name, exactly as in [`Config`] (e.g. `"injection_max_s"`).
    pub field: &'static str,
    /// The rejected value (NaN or infinite when that is what was given).
    pub value: f64,
    /// Lower end of the allowed range.
    pub min: f64,
    /// Whether `min` itself is allowed.
    pub min_inclusive: bool,
    /// Upper end of the allowed range.
    pub max: f64,
    /// Whether `max` itself is allowed.
    pub max_inclusive: bool,
    /// The unit of `value`, `min` and `max` (`"s"`, `"Pa"`, `"s/Pa"`).
    pub unit: &'static str,
    /// Where an end of the range is another field, its description (else `""`), e.g.
    /// `"min is injection_min_s"`.
    pub bound_from: &'static str,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "controller setting {} = {} {} is out of range: allowed {}{}, {}{} {}",
            self.field,
            self.value,
            self.unit,
            if self.min_inclusive { "[" } else { "(" },
            self.min,
            self.max,
            if self.max_inclusive { "]" } else { ")" },
            self.unit,
        )?;
        if !self.bound_from.is_empty() {
            write!(f, " ({})", self.bound_from)?;
        }
        Ok(())
    }
}

impl core::error::Error for ConfigError {}

/// One range check: `value` finite and within the range.
pub(crate) struct Check {
    pub(crate) field: &'static str,
    pub(crate) value: f64,
    pub(crate) min: f64,
    pub(crate) min_inclusive: bool,
    pub(crate) max: f64,
    pub(crate) max_inclusive: bool,
    pub(crate) unit: &'static str,
    pub(crate) bound_from: &'static str,
}

impl Check {
    pub(crate) fn run(self) -> Result<(), ConfigError> {
        let v = self.value;
        let above = if self.min_inclusive {
            v >= self.min
        } else {
            v > self.min
        };
        let below = if self.max_inclusive {
            v <= self.max
        } else {
            v < self.max
        };
        if v.is_finite() && above && below {
            Ok(())
        } else {
            Err(ConfigError {
                field: self.field,
                value: v,
                min: self.min,
                min_inclusive: self.min_inclusive,
                max: self.max,
                max_inclusive: self.max_inclusive,
                unit: self.unit,
                bound_from: self.bound_from,
            })
        }
    }
}

/// The first checks both controllers share: `sample_period_s` in `[1e-6, 0.01]` \[s\],
/// `atmosphere_pressure_pa` in `[1e3, 1e6]` \[Pa\], and the upper pressure of the span
/// (`supply_pressure_pa`, `set_point_pa`: its field name and value) in
/// `(atmosphere_pressure_pa, 1e8]` \[Pa\].
pub(crate) fn check_sampling_and_pressures(
    sample_period_s: f64,
    atmosphere_pressure_pa: f64,
    (field, upper_pa): (&'static str, f64),
) -> Result<(), ConfigError> {
    closed("sample_period_s", sample_period_s, 1e-6, 0.01, "s", "").run()?;
    closed(
        "atmosphere_pressure_pa",
        atmosphere_pressure_pa,
        1e3,
        1e6,
        "Pa",
        "",
    )
    .run()?;
    Check {
        field,
        value: upper_pa,
        min: atmosphere_pressure_pa,
        min_inclusive: false,
        max: 1e8,
        max_inclusive: true,
        unit: "Pa",
        bound_from: "min is atmosphere_pressure_pa",
    }
    .run()
}

/// A law's gain `field` in `[0, 1e-5]` \[s/Pa\] (the paper's `L_small`, `L_large`, the
/// pulse-pause margin gain `L`).
pub(crate) fn check_gain(field: &'static str, gain_s_per_pa: f64) -> Result<(), ConfigError> {
    closed(field, gain_s_per_pa, 0.0, 1e-5, "s/Pa", "").run()
}

/// `exhaust_duration_s`, when given, in `[0, 1]` \[s\] (both controllers).
pub(crate) fn check_exhaust_duration(exhaust_duration_s: Option<f64>) -> Result<(), ConfigError> {
    match exhaust_duration_s {
        Some(d) => closed("exhaust_duration_s", d, 0.0, 1.0, "s", "").run(),
        None => Ok(()),
    }
}

/// The injection-duration bounds both controllers share: `injection_min_s` in
/// `[sample_period_s, 1]`, `injection_max_s` in `[injection_min_s, 1]`, `initial_injection_s`
/// between them \[s\].
pub(crate) fn check_injection_bounds(
    sample_period_s: f64,
    injection_min_s: f64,
    injection_max_s: f64,
    initial_injection_s: f64,
) -> Result<(), ConfigError> {
    closed(
        "injection_min_s",
        injection_min_s,
        sample_period_s,
        1.0,
        "s",
        "min is sample_period_s",
    )
    .run()?;
    closed(
        "injection_max_s",
        injection_max_s,
        injection_min_s,
        1.0,
        "s",
        "min is injection_min_s",
    )
    .run()?;
    closed(
        "initial_injection_s",
        initial_injection_s,
        injection_min_s,
        injection_max_s,
        "s",
        "range is injection_min_s..injection_max_s",
    )
    .run()
}

/// A check of a closed range `[min, max]`.
pub(crate) fn closed(
    field: &'static str,
    value: f64,
    min: f64,
    max: f64,
    unit: &'static str,
    bound_from: &'static str,
) -> Check {
    Check {
        field,
        value,
        min,
        min_inclusive: true,
        max,
        max_inclusive: true,
        unit,
        bound_from,
    }
}

impl Config {
    /// `h` for a given filtered noise standard deviation \[Pa\]: [`HYSTERESIS_PER_NOISE_STD`] x
    /// `filtered_noise_std_pa` (MODEL.md section 9). E.g. `0.93e3` Pa gives about 2.8 kPa.
    pub fn hysteresis_for_noise(filtered_noise_std_pa: f64) -> f64 {
        HYSTERESIS_PER_NOISE_STD * filtered_noise_std_pa
    }

    /// Checks every field, in declaration order, and returns the first that is out of range.
    /// Ranges that depend on another field are checked after that field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_sampling_and_pressures(
            self.sample_period_s,
            self.atmosphere_pressure_pa,
            ("supply_pressure_pa", self.supply_pressure_pa),
        )?;
        check_injection_bounds(
            self.sample_period_s,
            self.injection_min_s,
            self.injection_max_s,
            self.initial_injection_s,
        )?;
        check_gain("small_gain_s_per_pa", self.small_gain_s_per_pa)?;
        check_gain("large_gain_s_per_pa", self.large_gain_s_per_pa)?;
        check_exhaust_duration(self.exhaust_duration_s)?;
        self.detection.validate(
            self.sample_period_s,
            Span {
                pa: self.supply_pressure_pa - self.atmosphere_pressure_pa,
                quarter_words: "max is (supply_pressure_pa - atmosphere_pressure_pa) / 4",
                whole_words: "max is supply_pressure_pa - atmosphere_pressure_pa",
            },
        )
    }
}
