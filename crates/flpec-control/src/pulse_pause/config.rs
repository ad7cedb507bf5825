//! The pulse-pause controller's settings: one plain struct, every field with its unit, default,
//! meaning and range, validated once by [`PulsePauseConfig::validate`].

use crate::config::{
    check_exhaust_duration, check_gain, check_injection_bounds, check_sampling_and_pressures,
    closed, ConfigError, Detection, Span,
};

/// The settings of the [`PulsePauseController`](crate::PulsePauseController). All pressures are
/// absolute, in pascals; all times in seconds.
///
/// The detection settings ([`Detection`]: `detection_hysteresis_pa`, `timeout_s`,
/// `no_pump_arming_pa`, `rest_duration_s`) are the very struct of the paper's controller
/// ([`Config::detection`](crate::Config::detection)), with the same defaults and checks. Every field is checked by
/// [`PulsePauseConfig::validate`], which
/// [`PulsePauseController::new`](crate::PulsePauseController::new) calls; an error names the
/// field, its value and the allowed range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PulsePauseConfig {
    /// Sample period `dt` \[s\]. Default `1e-4` (10 kHz). Allowed `[1e-6, 0.01]`.
    pub sample_period_s: f64,
    /// `P_atm` \[Pa\]. Default `101325`. Allowed `[1e3, 1e6]`.
    pub atmosphere_pressure_pa: f64,
    /// `P_set` \[Pa\], the reservoir pressure to hold: the middle of the band. Default
    /// `620000`. Allowed `(atmosphere_pressure_pa, 1e8]`. Also the `P_s` of the pumping
    /// detections before the reservoir sensor has given any reading.
    pub set_point_pa: f64,
    /// The full width of the band \[Pa\]: cycles fire while the sensed `P_s` is below
    /// `set_point_pa + band_pa / 2` (checked at each end of stroke), pause above it, and
    /// resume once it falls below `set_point_pa - band_pa / 2`. Default `30000` (+-2.4 % of
    /// the default set point). Allowed `[0, set_point_pa - atmosphere_pressure_pa]`. Narrower
    /// holds `P_s` closer and pauses more often (each restart costs a stroke from rest).
    pub band_pa: f64,
    /// \[s\] How long the last reservoir reading is trusted while the sensor reads nothing
    /// valid. Default `0.100` (a few cycles, far shorter than the reservoir's time constant).
    /// Allowed `[sample_period_s, 10]`. Beyond it the controller pauses at the next end of
    /// stroke ([`Recovery::ReservoirSensorLost`](crate::Recovery::ReservoirSensorLost)): it
    /// must not pump into a reservoir it cannot see.
    pub reservoir_sensor_hold_s: f64,
    /// `T_d(0)` \[s\], the first injection (at the first start from rest). Default `0.040`.
    /// Allowed `[injection_min_s, injection_max_s]`. After a pause the learned `T_d` is kept.
    pub initial_injection_s: f64,
    /// `T_d,min` \[s\]. Default `0.005`. Allowed `[sample_period_s, 1]`.
    pub injection_min_s: f64,
    /// `T_d,max` \[s\]. Default `0.080`. Allowed `[injection_min_s, 1]`.
    pub injection_max_s: f64,
    /// `M*` \[Pa\], the pumping margin aimed at: the largest `P_p - P_s` of a power stroke.
    /// Default `60000`. Allowed `[0, set_point_pa - atmosphere_pressure_pa]`. On the default
    /// plant the margin grows from 0 at the edge of pumping (`T_d` about 29 ms) to about
    /// 90 kPa where the chamber is full (`T_d` about 50 ms); 60 kPa (`T_d` about 38 ms) pumps
    /// about 1.5 times the charge's mass per cycle, 85 % of the best. A target above what the
    /// plant can reach drives `T_d` to `injection_max_s`.
    pub pumping_margin_pa: f64,
    /// `L` \[s/Pa\], the gain of the margin law `T_d(k+1) = T_d(k) + L (M* - M(k))`. Default
    /// `1e-7`. Allowed `[0, 1e-5]`. With the default plant's slope `dM/dT_d` of 3-6 kPa per ms
    /// the error shrinks by a factor 0.4-0.7 per cycle; the loop stays stable up to a slope of
    /// `2 / L` (20 kPa/ms).
    pub margin_gain_s_per_pa: f64,
    /// \[s\] The largest change of `T_d` from one cycle to the next. Default `0.005`. Allowed
    /// `[0, injection_max_s]`. Bounds the step after a cycle that did not pump at all (whose
    /// margin is hundreds of kPa short) or a reading that is absurd.
    pub injection_step_max_s: f64,
    /// `T_ex,d` \[s\], how long the exhaust stays open from the end of the power stroke.
    /// Default `None`: the `T_d` computed at that end of stroke (as the paper pairs them), also
    /// before a pause. `Some(d)` allowed in `[0, 1]`. Shut at the latest at the next spark.
    pub exhaust_duration_s: Option<f64>,
    /// How strokes, extrema and rest are detected ([`Detection`], as for the paper's
    /// controller). Its span `P_s - P_atm` is `set_point_pa - atmosphere_pressure_pa`; its
    /// timeout counts from the latest spark or re-spark.
    pub detection: Detection,
    /// \[s\] How long after a spark `P_c` has to show the ignition. Default `0.005`. Allowed
    /// `[2 sample_period_s, timeout_s / 2]`. At the verdict the re-spark follows on the next
    /// sample, so a misfire is re-sparked `misfire_window_s + dt` after it (5.1 ms by
    /// default, the bar being 10 ms). On the default plant `P_c` rises 10 kPa within
    /// 0.7 ms in running cycles (a hot chamber) and within 1.5-3.5 ms after a 20-40 ms
    /// injection into a cold one; small charges into a cold chamber ignite slower still
    /// (a 10 ms injection: 5 ms to +14 kPa) and need a longer window.
    pub misfire_window_s: f64,
    /// \[Pa\] How far the 0.8 ms mean of `P_c` must rise above its value at the spark to show
    /// an ignition. Default `10000`. Allowed `[detection_hysteresis_pa, 1e7]`. A misfire
    /// leaves `P_c` flat (the charge sits in a closed chamber); a real ignition raises it by
    /// hundreds of kPa within a few ms. 10 kPa is over 10 standard deviations of the default
    /// noise after the mean, yet reached early in the rise.
    pub ignition_rise_pa: f64,
    /// How many times a misfired charge is re-sparked before the controller falls back to the
    /// stroke timeout ([`Recovery::ResparksExhausted`](crate::Recovery::ResparksExhausted)).
    /// Default `2`. Allowed `[0, 10]` (`0`: misfires are reported, never re-sparked).
    pub max_resparks: u32,
}

impl Default for PulsePauseConfig {
    fn default() -> Self {
        PulsePauseConfig {
            sample_period_s: 1e-4,
            atmosphere_pressure_pa: 101_325.0,
            set_point_pa: 620_000.0,
            band_pa: 30_000.0,
            reservoir_sensor_hold_s: 0.100,
            initial_injection_s: 0.040,
            injection_min_s: 0.005,
            injection_max_s: 0.080,
            pumping_margin_pa: 60_000.0,
            margin_gain_s_per_pa: 1e-7,
            injection_step_max_s: 0.005,
            exhaust_duration_s: None,
            detection: Detection::default(),
            misfire_window_s: 0.005,
            ignition_rise_pa: 10_000.0,
            max_resparks: 2,
        }
    }
}

impl PulsePauseConfig {
    /// The lower edge of the band \[Pa\]: `set_point_pa - band_pa / 2`; resume below it.
    pub fn lower_edge_pa(&self) -> f64 {
        self.set_point_pa - 0.5 * self.band_pa
    }

    /// The upper edge of the band \[Pa\]: `set_point_pa + band_pa / 2`; pause at or above it.
    pub fn upper_edge_pa(&self) -> f64 {
        self.set_point_pa + 0.5 * self.band_pa
    }

    /// Checks every field, in declaration order (a range that depends on another field after
    /// that field), and returns the first that is out of range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let dt = self.sample_period_s;
        check_sampling_and_pressures(
            dt,
            self.atmosphere_pressure_pa,
            ("set_point_pa", self.set_point_pa),
        )?;
        let span = self.set_point_pa - self.atmosphere_pressure_pa;
        let span_note = "max is set_point_pa - atmosphere_pressure_pa";
        closed("band_pa", self.band_pa, 0.0, span, "Pa", span_note).run()?;
        closed(
            "reservoir_sensor_hold_s",
            self.reservoir_sensor_hold_s,
            dt,
            10.0,
            "s",
            "min is sample_period_s",
        )
        .run()?;
        check_injection_bounds(
            dt,
            self.injection_min_s,
            self.injection_max_s,
            self.initial_injection_s,
        )?;
        closed(
            "pumping_margin_pa",
            self.pumping_margin_pa,
            0.0,
            span,
            "Pa",
            span_note,
        )
        .run()?;
        check_gain("margin_gain_s_per_pa", self.margin_gain_s_per_pa)?;
        closed(
            "injection_step_max_s",
            self.injection_step_max_s,
            0.0,
            self.injection_max_s,
            "s",
            "max is injection_max_s",
        )
        .run()?;
        check_exhaust_duration(self.exhaust_duration_s)?;
        self.detection.validate(
            dt,
            Span {
                pa: span,
                quarter_words: "max is (set_point_pa - atmosphere_pressure_pa) / 4",
                whole_words: span_note,
            },
        )?;
        closed(
            "misfire_window_s",
            self.misfire_window_s,
            2.0 * dt,
            0.5 * self.detection.timeout_s,
            "s",
            "range is 2 sample_period_s..timeout_s / 2",
        )
        .run()?;
        closed(
            "ignition_rise_pa",
            self.ignition_rise_pa,
            self.detection.hysteresis_pa,
            1e7,
            "Pa",
            "min is detection_hysteresis_pa",
        )
        .run()?;
        closed(
            "max_resparks",
            f64::from(self.max_resparks),
            0.0,
            10.0,
            "re-sparks",
            "",
        )
        .run()?;
        Ok(())
    }
}
