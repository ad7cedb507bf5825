//! The paper's pressure-based iterative controller (section 4, MODEL.md 9): a state machine
//! stepped once per sensor sample.

use crate::config::{Config, ConfigError, SupplyPressureSource};
use crate::controller::{Controller, Sample};
use crate::detect::{
    MovingAverage, RestDetector, StrokeDetector, StrokeStep, SwingTracker, DETECTION_WINDOW_S,
    REST_BAND_PER_HYSTERESIS,
};
use crate::events::{Commands, Observed, Output, Recovery};
use crate::input::{pressure, Clock, HeldLevel};
use crate::record::CycleRecord;
use crate::timer::Timer;

/// The controller's mode (see the state diagram in the crate docs). The exhaust valve runs on
/// its own timer and is not a mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Mode {
    /// From rest: the first injection (`initial_injection_s`) runs; the spark follows its end.
    StartupInjection,
    /// From a spark to the end of the power stroke: watching `P_p` for pumping and its end,
    /// or for the no-pump peak.
    PowerStroke,
    /// From the end of the power stroke until the injection `T_d(k+1)` has been delivered;
    /// the bounce of `P_p` is tracked already.
    Injecting,
    /// The injection has ended: waiting for the next minimum of `V_e` (of `P_p`) to spark.
    AwaitingSpark,
}

impl Mode {
    /// A stable snake_case name for logs.
    pub fn as_str(&self) -> &'static str {
        match self {
            Mode::StartupInjection => "startup_injection",
            Mode::PowerStroke => "power_stroke",
            Mode::Injecting => "injecting",
            Mode::AwaitingSpark => "awaiting_spark",
        }
    }
}

/// The pressure-based iterative controller (paper section 4, MODEL.md section 9).
///
/// Feed it every sample with [`IterativeController::on_sample`]; apply the commands it returns for
/// the next sample period. It holds a fixed, small state and never allocates.
#[derive(Clone, Debug)]
pub struct IterativeController {
    config: Config,
    mode: Mode,
    clock: Clock,
    /// Where `P_s` comes from, and the sensed one (used with [`SupplyPressureSource::Sensor`]).
    supply_source: SupplyPressureSource,
    sensed_supply: HeldLevel,
    last_pe_pa: f64,
    smoother: MovingAverage,
    injector: Timer,
    exhaust: Timer,
    injection_end_s: f64,
    stroke: StrokeDetector,
    swing: SwingTracker,
    rest: RestDetector,
    /// `T_d` of the injection running or last delivered: it fuels the next spark.
    fuel_injection_s: f64,
    cycle: Option<CycleRecord>,
    completed: Option<CycleRecord>,
    invalid_before_first_cycle: u32,
}

impl IterativeController {
    /// A controller at rest, before its first sample. Fails if `config` does not validate.
    pub fn new(config: Config) -> Result<IterativeController, ConfigError> {
        config.validate()?;
        Ok(IterativeController {
            config,
            mode: Mode::StartupInjection,
            clock: Clock::new(),
            supply_source: SupplyPressureSource::Fixed,
            sensed_supply: HeldLevel::new(config.sample_period_s, config.detection.timeout_s),
            last_pe_pa: config.atmosphere_pressure_pa,
            smoother: MovingAverage::for_window(DETECTION_WINDOW_S, config.sample_period_s),
            injector: Timer::CLOSED,
            exhaust: Timer::CLOSED,
            injection_end_s: 0.0,
            stroke: Self::new_stroke(&config),
            rest: RestDetector::new(
                REST_BAND_PER_HYSTERESIS * config.detection.hysteresis_pa,
                config.detection.rest_duration_s,
            ),
            swing: SwingTracker::new(
                config.detection.hysteresis_pa,
                config.atmosphere_pressure_pa,
            ),
            fuel_injection_s: config.initial_injection_s,
            cycle: None,
            completed: None,
            invalid_before_first_cycle: 0,
        })
    }

    fn new_stroke(config: &Config) -> StrokeDetector {
        StrokeDetector::new(
            config.detection.hysteresis_pa,
            config.detection.no_pump_arming_pa,
        )
    }

    /// The same controller with `P_s` taken from `source` (default
    /// [`SupplyPressureSource::Fixed`], the paper's constant `supply_pressure_pa`). With
    /// [`SupplyPressureSource::Sensor`], every use of `P_s` (pumping `P_p > P_s + h`, its end
    /// `P_p < P_s - h`, the no-pump branch of (24)) takes the 0.8 ms mean of the sensed
    /// [`Sample::ps_pa`] at the current sample, like `P_p`'s; through missing readings the last
    /// mean is held for up to `timeout_s`, and `supply_pressure_pa` is used before the first
    /// valid reading and after a longer gap (a nominal value swapped in sample by sample would
    /// move the thresholds and could fake an end of pumping).
    pub fn with_supply_pressure_source(mut self, source: SupplyPressureSource) -> Self {
        self.supply_source = source;
        self
    }

    /// Where `P_s` comes from.
    pub fn supply_pressure_source(&self) -> SupplyPressureSource {
        self.supply_source
    }

    /// `P_s` \[Pa\] at the sample at `t_s`.
    fn supply_pa(&self, t_s: f64) -> f64 {
        match self.supply_source {
            SupplyPressureSource::Fixed => self.config.supply_pressure_pa,
            SupplyPressureSource::Sensor => self
                .sensed_supply
                .fresh(t_s)
                .unwrap_or(self.config.supply_pressure_pa),
        }
    }

    /// The settings this controller runs with.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The current mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The duration \[s\] of the injection running now or last delivered (`T_d` of the next
    /// spark): `initial_injection_s` until the first end of stroke.
    pub fn injection_duration_s(&self) -> f64 {
        self.fuel_injection_s
    }

    /// The record of the last completed cycle, once: a cycle completes at the next spark
    /// (then [`Observed::cycle_completed`] is set). Only the latest is kept, so read it after
    /// every sample that completes a cycle.
    pub fn take_completed_cycle(&mut self) -> Option<CycleRecord> {
        self.completed.take()
    }

    /// The cycle running now (since the last spark), with the fields not yet known `None`;
    /// `None` before the first spark.
    pub fn current_cycle(&self) -> Option<CycleRecord> {
        self.cycle
    }

    /// Steps the controller on the sample taken at `t_k` and returns the commands to hold on
    /// `[t_k, t_k + dt)`, with the events detected at this sample.
    pub fn on_sample(&mut self, sample: &Sample) -> Output {
        let cfg = self.config;
        let dt = cfg.sample_period_s;

        // Read the sample: substitute what is missing.
        let tick = self.clock.read(sample.t_s, dt, cfg.detection.timeout_s);
        let t = tick.t_s;
        let mut invalid = tick.replaced;
        let pp = match pressure(sample.pp_pa) {
            Some(p) => Some(self.smoother.push(p)),
            None => {
                invalid = true;
                None
            }
        };
        match pressure(sample.pe_pa) {
            Some(p) => self.last_pe_pa = p,
            None => invalid = true,
        }
        if self.supply_source == SupplyPressureSource::Sensor {
            self.sensed_supply.update(t, pressure(sample.ps_pa));
        }
        let ps = self.supply_pa(t);
        if invalid {
            match self.cycle.as_mut() {
                Some(c) => c.invalid_samples = c.invalid_samples.saturating_add(1),
                None => {
                    self.invalid_before_first_cycle =
                        self.invalid_before_first_cycle.saturating_add(1)
                }
            }
        }

        let mut ev = Observed::default();

        // Start-up from rest: the first injection opens at the first sample.
        if tick.first {
            self.mode = Mode::StartupInjection;
            ev.injection_started = self.injector.start(t, cfg.initial_injection_s, dt);
        }

        // The actuator timers.
        if self.injector.due(t, dt) {
            self.injector.open = false;
            self.injection_end_s = t;
            ev.injection_ended = true;
            if self.mode == Mode::Injecting {
                if let Some(c) = self.cycle.as_mut() {
                    c.t_injection_end_s = Some(t);
                }
            }
        }
        if self.exhaust.due(t, dt) {
            self.exhaust.open = false;
            ev.exhaust_closed = true;
        }

        // The bounce of P_p after the power stroke, or its absence.
        let (valley, at_rest) = match (self.mode, pp) {
            (Mode::Injecting | Mode::AwaitingSpark, Some(p)) => {
                (self.swing.update(p), self.rest.update(t, p, dt))
            }
            _ => (false, false),
        };

        match self.mode {
            Mode::StartupInjection => {
                if !self.injector.open {
                    self.spark(t, pp, ps, &mut ev);
                }
            }
            Mode::PowerStroke => {
                let step = match pp {
                    Some(p) => self.stroke.update(p, ps),
                    None => StrokeStep::Nothing,
                };
                match step {
                    StrokeStep::PumpingStarted => ev.pumping_started = true,
                    StrokeStep::EndOfPumping => {
                        ev.end_of_pumping = true;
                        self.end_stroke(t, true, pp, ps, &mut ev);
                    }
                    StrokeStep::StrokePeak => {
                        ev.stroke_peak = true;
                        self.end_stroke(t, false, pp, ps, &mut ev);
                    }
                    StrokeStep::Nothing => {
                        let t_spark = self.cycle.map_or(t, |c| c.t_spark_s);
                        if t - t_spark >= cfg.detection.timeout_s - 0.5 * dt {
                            self.recover(Recovery::NoStrokeEndTimeout, &mut ev);
                            let pumped = self.stroke.pumping_seen();
                            self.end_stroke(t, pumped, pp, ps, &mut ev);
                        }
                    }
                }
            }
            Mode::Injecting => {
                if !self.injector.open {
                    self.mode = Mode::AwaitingSpark;
                }
            }
            Mode::AwaitingSpark => {}
        }

        if self.mode == Mode::AwaitingSpark {
            if valley {
                self.spark(t, pp, ps, &mut ev);
            } else if at_rest {
                ev.piston_at_rest = true;
                self.spark(t, pp, ps, &mut ev);
            } else if t - self.injection_end_s >= cfg.detection.timeout_s - 0.5 * dt {
                self.recover(Recovery::NoSparkConditionTimeout, &mut ev);
                self.spark(t, pp, ps, &mut ev);
            }
        }

        Output {
            commands: Commands {
                injector_open: self.injector.open,
                spark: ev.spark,
                exhaust_open: self.exhaust.open,
            },
            events: ev,
        }
    }

    fn recover(&mut self, why: Recovery, ev: &mut Observed) {
        ev.recovery = Some(why);
        if let Some(c) = self.cycle.as_mut() {
            c.recovery.get_or_insert(why);
        }
    }

    /// The end of the power stroke at `t`: the update (24)-(25), then injection and exhaust.
    fn end_stroke(&mut self, t: f64, pumped: bool, pp: Option<f64>, ps: f64, ev: &mut Observed) {
        let cfg = self.config;
        let dt = cfg.sample_period_s;
        let max_pp = self.stroke.max_pa();
        let td = self.fuel_injection_s;
        let pe = self.last_pe_pa;
        // (24) with the gains of (25). With no valid P_p in the whole stroke there is nothing
        // to learn from: T_d is kept.
        let raw = if pumped {
            td - cfg.small_gain_s_per_pa * (pe - cfg.atmosphere_pressure_pa)
        } else {
            match max_pp {
                Some(m) => td - cfg.large_gain_s_per_pa * (m - ps),
                None => td,
            }
        };
        let raw = if raw.is_finite() { raw } else { td };
        let next = crate::input::limit(raw, cfg.injection_min_s, cfg.injection_max_s);

        if let Some(c) = self.cycle.as_mut() {
            c.max_pp_pa = max_pp;
            c.pe_at_pump_end_pa = if pumped { Some(pe) } else { None };
            c.pumped = Some(pumped);
            c.t_end_of_stroke_s = Some(t);
            c.next_injection_s = Some(next);
        }
        self.fuel_injection_s = next;
        ev.injection_started = self.injector.start(t, next, dt);
        let exhaust_s = cfg.exhaust_duration_s.unwrap_or(next);
        ev.exhaust_opened = self.exhaust.start(t, exhaust_s, dt);
        // P_p is falling from the stroke's maximum now. An unknown maximum lets any confirmed
        // minimum count.
        self.swing.fall_from(max_pp.unwrap_or(f64::INFINITY));
        self.rest.restart();
        if let Some(p) = pp {
            self.swing.update(p);
            self.rest.update(t, p, dt);
        }
        self.mode = Mode::Injecting;
    }

    /// The spark at `t`: the running cycle completes and a new one starts.
    fn spark(&mut self, t: f64, pp: Option<f64>, ps: f64, ev: &mut Observed) {
        if self.exhaust.open {
            // Never fire into an open exhaust: it shuts at the spark at the latest.
            self.exhaust.open = false;
            ev.exhaust_closed = true;
        }
        let (index, invalid) = match self.cycle.take() {
            Some(mut done) => {
                done.period_s = Some(t - done.t_spark_s);
                self.completed = Some(done);
                ev.cycle_completed = true;
                (done.index.wrapping_add(1), 0)
            }
            None => (0, self.invalid_before_first_cycle),
        };
        self.cycle = Some(CycleRecord::at_spark(
            index,
            t,
            self.fuel_injection_s,
            invalid,
        ));
        self.stroke = Self::new_stroke(&self.config);
        if let Some(p) = pp {
            // The value at the spark: the reference of the no-pump arming. On this first sample
            // only pumping can be seen (the end-of-stroke rule cannot be armed yet).
            if self.stroke.update(p, ps) == StrokeStep::PumpingStarted {
                ev.pumping_started = true;
            }
        }
        ev.spark = true;
        self.mode = Mode::PowerStroke;
    }
}

impl Controller for IterativeController {
    fn on_sample(&mut self, sample: &Sample) -> Output {
        IterativeController::on_sample(self, sample)
    }
    fn take_completed_cycle(&mut self) -> Option<CycleRecord> {
        IterativeController::take_completed_cycle(self)
    }
    fn current_cycle(&self) -> Option<CycleRecord> {
        IterativeController::current_cycle(self)
    }
    fn name(&self) -> &'static str {
        "iterative"
    }
}
