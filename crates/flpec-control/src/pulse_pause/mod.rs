//! # The pulse-pause controller (`[controller] type = "on-demand"`)
//!
//! The paper's law (24)-(25) drives `P_e` at the end of pumping towards `P_atm`, which it
//! reaches only where the stroke barely pumps: run honestly it settles at the edge of pumping,
//! where a cycle burns a whole charge and delivers almost no air (issue 9). This controller
//! does the user's job instead: hold a finite reservoir near a set point under a varying load,
//! with little fuel per kg of air delivered. Per cycle it answers three questions, one file
//! each:
//! - **when to run** (`band.rs`): pulse-pause modulation on the sensed reservoir pressure, as
//!   hydraulic free-piston engines regulate their flow. Whole cycles fire at the engine's own
//!   rate while the reservoir is low, none while it is full: the output is set by the pauses,
//!   never by weakening the cycles, so every cycle can run at its efficient point;
//! - **how much to inject** ([`MarginLaw`], `margin.rs`): the injection that makes every
//!   stroke pump with a set margin;
//! - **did it fire** (`ignition.rs`): a spark that did not ignite is seen on `P_c` within a
//!   few ms and the charge already in the chamber is sparked again.
//!
//! It sees only [`Sample`]s and its [`PulsePauseConfig`]: `P_p` (every stroke event, as the
//! paper's), `P_e` (kept in the record at the end of pumping), `P_c` (the ignition) and `P_s`
//! = [`Sample::ps_pa`] (the band, and every pumping threshold). Without `P_c` it works but
//! cannot re-spark; without `P_s` it does not run (it must not pump into a reservoir it
//! cannot see).
//!
//! ## Modes and transitions
//! ```text
//!  (new) PAUSED   no fuel, no spark; the exhaust shuts once the last stroke is vented;
//!    |            the bounce of P_p is tracked (minima, rest)
//!    | the band says run: P_s < lower edge (at the first reading: P_s < set point)
//!    |   : resume; injector on for T_d (initial_injection_s the first time, then the learned)
//!    v
//!  INJECTING --injection ended--> AWAITING_SPARK
//!    ^                              | a P_p minimum confirmed at or after the injection's end
//!    |                              | P_p within 2 h for rest_duration_s : piston_at_rest
//!    |                              |   (so a restart from rest sparks when the injection ends)
//!    |                              | timeout_s after the injection : NoSparkConditionTimeout
//!    |                              v
//!    |                [spark: cycle k starts; exhaust shut] --> POWER_STROKE
//!    |
//!    |  POWER_STROKE  (since the spark or re-spark: max P_p, max (P_p - P_s), P_c at the spark)
//!    |    | mean P_c >= P_c(spark) + ignition_rise_pa within misfire_window_s : ignited
//!    |    | mean P_c flat for misfire_window_s : misfire_detected; respark at the next sample
//!    |    |   (no fuel; the stroke restarts from it; at most max_resparks per cycle, then
//!    |    |   ResparksExhausted: from then on only pumping or the timeout ends the stroke)
//!    |    | P_p > P_s + h                          : pumping_started
//!    |    | pumping seen and P_p < P_s - h         : end_of_pumping      --+
//!    |    | no pumping, armed, P_p < min(max P_p, P_s) - h : stroke_peak --+
//!    |    | timeout_s after the last spark or re-spark : NoStrokeEndTimeout +
//!    |    v                                                                 |
//!    |  end of stroke: T_d(k+1) by the margin law; exhaust on for T_ex,d <--+
//!    +--- the band says run: injector on for T_d(k+1)
//!         the band says pause (P_s >= upper edge, or the sensor lost): pause; cycle k
//!         completes here --> PAUSED
//! ```
//! `P_p`, `P_c` and `P_s` in the diagram are 0.8 ms means of the sensed values
//! ([`crate::detect::DETECTION_WINDOW_S`]; the same window for `P_p` and `P_s`, so that
//! `P_p - P_s` compares two signals with the same delay); `h` is
//! [`Detection::hysteresis_pa`](crate::Detection::hysteresis_pa). The stroke and spark rules are the paper's
//! controller's (crate docs), with `P_s` the sensed reservoir pressure of the current sample
//! instead of a constant. A cycle runs from its spark to the next spark, or to its end of
//! stroke when a pause follows ([`CycleRecord::pause_follows`]); a re-spark stays in its cycle
//! ([`CycleRecord::resparks`]).
//!
//! ## When to run: the band
//! With `P_set` = [`PulsePauseConfig::set_point_pa`] and `B` =
//! [`PulsePauseConfig::band_pa`], cycles fire while `P_s < P_set + B/2` and resume once
//! `P_s < P_set - B/2`. The decision is acted on only at an end of stroke (inject again, or
//! pause) and while paused (resume): a charge once injected is always fired, so `P_s`
//! overshoots the upper edge by at most one stroke's delivery, and undershoots the lower edge
//! by what the load draws during the restart (an injection and a stroke, about 70 ms). A pause
//! vents the last stroke through the exhaust and then shuts everything, so the piston settles
//! at rest; the restart is the paper's start-up: an injection, then the spark as soon as the
//! injection has ended if the piston is at rest (else at the next minimum of `V_e`). The
//! injection of a restart is the learned `T_d`.
//!
//! A missing `P_s` reading is bridged by the last mean for
//! [`PulsePauseConfig::reservoir_sensor_hold_s`]; beyond that the controller reports
//! [`Recovery::ReservoirSensorLost`] and pauses at the next end of stroke, and resumes only on
//! a fresh reading below the lower edge. The pumping thresholds keep the last mean (before any
//! reading: `P_set`).
//!
//! ## How much to inject: the pumping margin
//! ```text
//!  M(k)     = max over the power stroke of (P_p - P_s)            (sample by sample)
//!  T_d(k+1) = clamp( T_d(k) + clamp( L (M* - M(k)), -dT_max, dT_max ), T_d,min, T_d,max )
//! ```
//! `M*` = [`PulsePauseConfig::pumping_margin_pa`], `L` =
//! [`PulsePauseConfig::margin_gain_s_per_pa`], `dT_max` =
//! [`PulsePauseConfig::injection_step_max_s`]. Why this measure: while the outlet check valve
//! delivers, `P_p` sits above `P_s` by the valve's pressure drop, which grows with the
//! delivery rate; so `M` is 0 at the edge of pumping and grows with the air each stroke
//! delivers, monotonically and steeply (it is also the one stroke feature that does not need
//! `P_e`). On the default plant (infinite supply at 653 kPa, fixed injections, measured with
//! this build):
//! ```text
//!  T_d [ms]              25     30     35     40     45     50     60
//!  M [kPa]              -70     14     46     71     87     92     86
//!  pumped / charge [-]    0   0.61   1.31   1.68   1.82   1.83   1.74
//! ```
//! Delivered air per kg of charge rises from 0 at the edge to a flat top where the chamber is
//! full (the injector cannot add more above about 50 ms), while the cycle lengthens. The
//! default `M* = 60 kPa` sits at about 38 ms, 85 % of the best air per charge, 30 kPa below the
//! top of `M`: a target above what the plant can reach would only drive `T_d` to its upper
//! bound. The law is the discrete integrator of the error, so it has no steady error; its loop
//! gain is `L dM/dT_d`, 0.3-0.6 on the default plant (3-6 kPa/ms), so the error shrinks by half
//! or more per cycle without overshoot, and it stays stable up to a slope of 20 kPa/ms (the
//! steepest, below the edge of pumping). `dT_max` bounds the step after a stroke that did not
//! pump at all (its `M` is hundreds of kPa short: the law then lengthens by `dT_max`, as the
//! large gain of (25) does) and after an absurd reading. A stroke that cannot teach keeps
//! `T_d`: one with no valid `P_p`, one ended by its timeout without a seen ignition (a misfire:
//! it must not cost fuel), and one after the re-sparks were exhausted.
//!
//! ## Did it fire: the misfire check
//! From each spark (or re-spark), the 0.8 ms mean of `P_c` must rise
//! [`PulsePauseConfig::ignition_rise_pa`] (10 kPa) above its value at the spark within
//! [`PulsePauseConfig::misfire_window_s`] (5 ms); pumping also counts as an ignition. A
//! misfire leaves the charge in a closed chamber and `P_c` flat; a real ignition raises `P_c`
//! by hundreds of kPa before the combustion valve lifts near 1 MPa. Measured on the default
//! plant: +10 kPa within 0.7 ms of the spark in running cycles (the chamber is hot), within
//! 1.5-3.5 ms after a 20-40 ms injection into a cold chamber (the first start); only small
//! charges into a cold chamber are slower (10 ms: +14 kPa after 5 ms). 10 kPa is more than
//! 10 standard deviations of the default noise after the mean. At the end of the window with
//! no rise the verdict is [`Event::Misfire`](crate::Event::Misfire), and on the next sample the charge is sparked
//! again ([`Event::Respark`](crate::Event::Respark); the injector stays shut): 5.1 ms after the missed spark by
//! default. The verdict needs valid `P_c` on at least half of the window's samples; with fewer
//! the check cannot tell and does nothing (a needless re-spark is not free: it may restart the
//! heat release of a charge that burns slowly). After
//! [`PulsePauseConfig::max_resparks`] failed re-sparks the ignition is taken to be failing
//! ([`Recovery::ResparksExhausted`]): the stroke runs on to its timeout, which is the paper's
//! controller's recovery ([`Recovery::NoStrokeEndTimeout`]: injection and exhaust, then a new
//! spark), with `T_d` kept; the bounce of the piston meanwhile is not taken for a stroke.
//!
//! ## Layout
//! [`PulsePauseConfig`] (`config.rs`), the band (`band.rs`), [`MarginLaw`] (`margin.rs`), the
//! misfire check (`ignition.rs`), and here the state machine that ties them to the detectors
//! of [`crate::detect`].

mod band;
mod config;
mod ignition;
mod margin;

pub use config::PulsePauseConfig;
pub use margin::MarginLaw;

use crate::config::ConfigError;
use crate::controller::{Controller, Sample};
use crate::detect::{
    MovingAverage, RestDetector, StrokeDetector, StrokeStep, SwingTracker, DETECTION_WINDOW_S,
    REST_BAND_PER_HYSTERESIS,
};
use crate::events::{Commands, Observed, Output, Recovery};
use crate::input::{pressure, Clock, HeldLevel};
use crate::record::CycleRecord;
use crate::timer::Timer;
use band::Band;
use ignition::{IgnitionCheck, Verdict};

/// The pulse-pause controller's mode (see the state diagram in the crate docs). The exhaust
/// runs on its own timer and is not a mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PulsePauseMode {
    /// No cycle runs: no fuel, no spark; the exhaust shuts when the last stroke has been
    /// vented. The state of a new controller, and of one whose reservoir is full. The bounce
    /// of `P_p` is still tracked, so that a restart knows whether the piston is at rest.
    Paused,
    /// The injection for the next spark runs (started at an end of stroke, or at a resume).
    Injecting,
    /// The injection has ended: waiting for a minimum of `V_e` (of `P_p`) or a piston at rest.
    AwaitingSpark,
    /// From a spark (or re-spark) to the end of the power stroke; the ignition is checked in
    /// the first `misfire_window_s`.
    PowerStroke,
}

impl PulsePauseMode {
    /// A stable snake_case name for logs.
    pub fn as_str(&self) -> &'static str {
        match self {
            PulsePauseMode::Paused => "paused",
            PulsePauseMode::Injecting => "injecting",
            PulsePauseMode::AwaitingSpark => "awaiting_spark",
            PulsePauseMode::PowerStroke => "power_stroke",
        }
    }
}

/// One sample as the controller reads it.
#[derive(Clone, Copy, Debug)]
struct Reading {
    t_s: f64,
    /// The 0.8 ms mean of `P_p`; `None` when this sample's is missing.
    pp_pa: Option<f64>,
    /// The 0.8 ms mean of `P_c`; `None` when this sample's is missing.
    pc_pa: Option<f64>,
    /// `P_s` for the detections: the filtered reservoir reading (the last one while the
    /// sensor is silent), `set_point_pa` before the first.
    ps_pa: f64,
}

/// The pulse-pause controller: pulse-pause modulation on the sensed reservoir pressure, the
/// pumping-margin injection law, and misfire re-sparking (crate docs, "The pulse-pause
/// controller").
///
/// Feed it every sample with [`PulsePauseController::on_sample`]; apply the commands it
/// returns for the next sample period. It holds a fixed, small state and never allocates.
///
/// ```
/// use flpec_control::{PulsePauseConfig, PulsePauseController, Sample};
/// let mut c = PulsePauseController::new(PulsePauseConfig::default()).unwrap();
/// let rest = 101_325.0;
/// let low = Sample { t_s: 0.0, pc_pa: rest, pe_pa: rest, pp_pa: rest, ps_pa: 550e3 };
/// let out = c.on_sample(&low); // the reservoir is below its band: start from rest
/// assert!(out.events.resume && out.commands.injector_open);
/// let mut full = PulsePauseController::new(PulsePauseConfig::default()).unwrap();
/// let out = full.on_sample(&Sample { ps_pa: 630e3, ..low }); // above the set point: wait
/// assert!(!out.commands.injector_open && !out.events.resume);
/// ```
#[derive(Clone, Debug)]
pub struct PulsePauseController {
    config: PulsePauseConfig,
    law: MarginLaw,
    mode: PulsePauseMode,
    clock: Clock,
    pp_mean: MovingAverage,
    pc_mean: MovingAverage,
    reservoir: HeldLevel,
    band: Band,
    injector: Timer,
    exhaust: Timer,
    injection_end_s: f64,
    stroke: StrokeDetector,
    /// Time of the spark or re-spark that started the power stroke.
    stroke_start_s: f64,
    ignition: IgnitionCheck,
    /// The ignition of the latest spark was seen (`P_c` rose, or pumping began).
    ignition_seen: bool,
    /// The latest spark misfired and will not be re-sparked (the re-sparks are exhausted).
    misfired: bool,
    /// A misfire was found at the previous sample: re-spark at this one.
    respark_due: bool,
    swing: SwingTracker,
    rest: RestDetector,
    /// `T_d` \[s\] of the injection running or last delivered, or of the next one during a
    /// pause: it fuels the next spark.
    injection_s: f64,
    last_pe_pa: f64,
    cycle: Option<CycleRecord>,
    completed: Option<CycleRecord>,
    next_index: u32,
    invalid_outside_cycles: u32,
}

impl PulsePauseController {
    /// A controller at rest and paused, before its first sample. Fails if `config` does not
    /// validate.
    pub fn new(config: PulsePauseConfig) -> Result<PulsePauseController, ConfigError> {
        config.validate()?;
        let dt = config.sample_period_s;
        let h = config.detection.hysteresis_pa;
        Ok(PulsePauseController {
            config,
            law: MarginLaw {
                target_pa: config.pumping_margin_pa,
                gain_s_per_pa: config.margin_gain_s_per_pa,
                step_max_s: config.injection_step_max_s,
                min_s: config.injection_min_s,
                max_s: config.injection_max_s,
            },
            mode: PulsePauseMode::Paused,
            clock: Clock::new(),
            pp_mean: MovingAverage::for_window(DETECTION_WINDOW_S, dt),
            pc_mean: MovingAverage::for_window(DETECTION_WINDOW_S, dt),
            reservoir: HeldLevel::new(dt, config.reservoir_sensor_hold_s),
            band: Band::new(
                config.lower_edge_pa(),
                config.upper_edge_pa(),
                config.set_point_pa,
                config.reservoir_sensor_hold_s,
            ),
            injector: Timer::CLOSED,
            exhaust: Timer::CLOSED,
            injection_end_s: 0.0,
            stroke: StrokeDetector::new(h, config.detection.no_pump_arming_pa),
            stroke_start_s: 0.0,
            ignition: IgnitionCheck::new(config.ignition_rise_pa, config.misfire_window_s),
            ignition_seen: false,
            misfired: false,
            respark_due: false,
            swing: SwingTracker::new(h, config.atmosphere_pressure_pa),
            rest: RestDetector::new(
                REST_BAND_PER_HYSTERESIS * h,
                config.detection.rest_duration_s,
            ),
            injection_s: config.initial_injection_s,
            last_pe_pa: config.atmosphere_pressure_pa,
            cycle: None,
            completed: None,
            next_index: 0,
            invalid_outside_cycles: 0,
        })
    }

    /// The settings this controller runs with.
    pub fn config(&self) -> &PulsePauseConfig {
        &self.config
    }

    /// The current mode.
    pub fn mode(&self) -> PulsePauseMode {
        self.mode
    }

    /// The injection law this controller applies at each end of stroke.
    pub fn law(&self) -> &MarginLaw {
        &self.law
    }

    /// `T_d` \[s\] of the injection running now or last delivered, or of the next one while
    /// paused: `initial_injection_s` until the first end of stroke.
    pub fn injection_duration_s(&self) -> f64 {
        self.injection_s
    }

    /// The filtered reservoir pressure \[Pa\] the detections use now (the last reading while
    /// the sensor is silent); `None` before the first valid reading.
    pub fn reservoir_pressure_pa(&self) -> Option<f64> {
        self.reservoir.last()
    }

    /// The record of the last completed cycle, once. A cycle completes at the next spark, or
    /// at its own end of stroke when a pause follows it.
    pub fn take_completed_cycle(&mut self) -> Option<CycleRecord> {
        self.completed.take()
    }

    /// The cycle running now (since its spark), with the fields not yet known `None`; `None`
    /// while paused and before the first spark.
    pub fn current_cycle(&self) -> Option<CycleRecord> {
        self.cycle
    }

    /// Steps the controller on the sample taken at `t_k` and returns the commands to hold on
    /// `[t_k, t_k + dt)`, with the events detected at this sample.
    pub fn on_sample(&mut self, sample: &Sample) -> Output {
        let s = self.read(sample);
        let mut ev = Observed::default();
        if self.band.update(s.t_s, self.reservoir.fresh(s.t_s)) {
            self.recover(Recovery::ReservoirSensorLost, &mut ev);
        }
        self.run_timers(s.t_s, &mut ev);
        let (valley, at_rest) = match (self.mode, s.pp_pa) {
            (PulsePauseMode::PowerStroke, _) | (_, None) => (false, false),
            (_, Some(p)) => (
                self.swing.update(p),
                self.rest.update(s.t_s, p, self.config.sample_period_s),
            ),
        };
        match self.mode {
            PulsePauseMode::Paused => {
                if self.band.run() {
                    ev.resume = true;
                    self.start_injection(s.t_s, &mut ev);
                }
            }
            PulsePauseMode::Injecting => {
                if !self.injector.open {
                    self.mode = PulsePauseMode::AwaitingSpark;
                }
            }
            PulsePauseMode::AwaitingSpark => {}
            PulsePauseMode::PowerStroke => self.power_stroke(&s, &mut ev),
        }
        if self.mode == PulsePauseMode::AwaitingSpark {
            self.await_spark(&s, valley, at_rest, &mut ev);
        }
        Output {
            commands: Commands {
                injector_open: self.injector.open,
                spark: ev.spark || ev.respark,
                exhaust_open: self.exhaust.open,
            },
            events: ev,
        }
    }

    /// Reads the sample: the clock, the means of `P_p` and `P_c`, `P_e`, the reservoir.
    fn read(&mut self, sample: &Sample) -> Reading {
        let cfg = self.config;
        let tick = self
            .clock
            .read(sample.t_s, cfg.sample_period_s, cfg.detection.timeout_s);
        let t = tick.t_s;
        let pp = pressure(sample.pp_pa).map(|p| self.pp_mean.push(p));
        let pc = pressure(sample.pc_pa).map(|p| self.pc_mean.push(p));
        let pe = pressure(sample.pe_pa);
        if let Some(p) = pe {
            self.last_pe_pa = p;
        }
        self.reservoir.update(t, pressure(sample.ps_pa));
        if tick.replaced || pp.is_none() || pe.is_none() {
            match self.cycle.as_mut() {
                Some(c) => c.invalid_samples = c.invalid_samples.saturating_add(1),
                None => self.invalid_outside_cycles = self.invalid_outside_cycles.saturating_add(1),
            }
        }
        Reading {
            t_s: t,
            pp_pa: pp,
            pc_pa: pc,
            ps_pa: self.reservoir.last().unwrap_or(cfg.set_point_pa),
        }
    }

    fn run_timers(&mut self, t: f64, ev: &mut Observed) {
        let dt = self.config.sample_period_s;
        if self.injector.close_if_due(t, dt) {
            self.injection_end_s = t;
            ev.injection_ended = true;
            if self.mode == PulsePauseMode::Injecting {
                if let Some(c) = self.cycle.as_mut() {
                    c.t_injection_end_s = Some(t);
                }
            }
        }
        if self.exhaust.close_if_due(t, dt) {
            ev.exhaust_closed = true;
        }
    }

    /// Reports a recovery. [`Observed`] holds one per sample: a stroke or spark timeout at the
    /// sample where the reservoir sensor is found lost replaces that report (the record keeps
    /// the cycle's first).
    fn recover(&mut self, why: Recovery, ev: &mut Observed) {
        ev.recovery = Some(why);
        if let Some(c) = self.cycle.as_mut() {
            c.recovery.get_or_insert(why);
        }
    }

    /// The injection for the next spark, `T_d` = [`Self::injection_duration_s`].
    fn start_injection(&mut self, t: f64, ev: &mut Observed) {
        ev.injection_started =
            self.injector
                .start(t, self.injection_s, self.config.sample_period_s);
        self.mode = PulsePauseMode::Injecting;
    }

    /// The power stroke: a due re-spark, the ignition check, then the stroke's end.
    fn power_stroke(&mut self, s: &Reading, ev: &mut Observed) {
        let cfg = self.config;
        let dt = cfg.sample_period_s;
        if self.respark_due {
            self.respark(s, ev);
            return;
        }
        match self.ignition.update(s.t_s, s.pc_pa, dt) {
            Verdict::Ignited => self.ignition_seen = true,
            Verdict::Misfire => {
                ev.misfire = true;
                let resparks = self.cycle.map_or(0, |c| c.resparks);
                if resparks < cfg.max_resparks {
                    self.respark_due = true;
                } else {
                    self.misfired = true;
                    self.recover(Recovery::ResparksExhausted, ev);
                }
            }
            Verdict::Pending | Verdict::Unknown => {}
        }
        let step = match s.pp_pa {
            Some(p) => self.stroke.update(p, s.ps_pa),
            None => StrokeStep::Nothing,
        };
        match step {
            StrokeStep::PumpingStarted => {
                // The piston pumps: the charge burns, whatever P_c said.
                ev.pumping_started = true;
                self.ignition_seen = true;
                self.misfired = false;
                self.respark_due = false;
                self.ignition.stop();
            }
            StrokeStep::EndOfPumping => {
                ev.end_of_pumping = true;
                self.end_stroke(s, true, true, ev);
            }
            // After the re-sparks are exhausted nothing burnt: a P_p peak now is the piston
            // bouncing on, not a power stroke; only pumping (a late ignition) or the timeout
            // ends the stroke.
            StrokeStep::StrokePeak if !self.misfired => {
                ev.stroke_peak = true;
                self.end_stroke(s, false, true, ev);
            }
            StrokeStep::StrokePeak | StrokeStep::Nothing => {
                if s.t_s - self.stroke_start_s >= cfg.detection.timeout_s - 0.5 * dt {
                    self.recover(Recovery::NoStrokeEndTimeout, ev);
                    let pumped = self.stroke.pumping_seen();
                    self.end_stroke(s, pumped, self.ignition_seen, ev);
                }
            }
        }
    }

    /// Sparks the charge already in the chamber again: a new power stroke in the same cycle.
    fn respark(&mut self, s: &Reading, ev: &mut Observed) {
        self.respark_due = false;
        ev.respark = true;
        if let Some(c) = self.cycle.as_mut() {
            c.resparks = c.resparks.saturating_add(1);
        }
        self.begin_stroke(s, ev);
    }

    /// A new power stroke from a spark or re-spark at this sample.
    fn begin_stroke(&mut self, s: &Reading, ev: &mut Observed) {
        let cfg = self.config;
        self.stroke =
            StrokeDetector::new(cfg.detection.hysteresis_pa, cfg.detection.no_pump_arming_pa);
        self.stroke_start_s = s.t_s;
        self.ignition.start(s.t_s, s.pc_pa);
        self.ignition_seen = false;
        self.misfired = false;
        if let Some(p) = s.pp_pa {
            // The value at the spark: the reference of the no-pump arming.
            if self.stroke.update(p, s.ps_pa) == StrokeStep::PumpingStarted {
                ev.pumping_started = true;
                self.ignition_seen = true;
            }
        }
        self.mode = PulsePauseMode::PowerStroke;
    }

    /// The end of the power stroke: the margin law (when the stroke can teach it), the
    /// exhaust, then the next injection or a pause.
    fn end_stroke(&mut self, s: &Reading, pumped: bool, learn: bool, ev: &mut Observed) {
        let cfg = self.config;
        let dt = cfg.sample_period_s;
        let t = s.t_s;
        let max_pp = self.stroke.max_pa();
        let margin = if learn {
            self.stroke.max_excess_pa()
        } else {
            None
        };
        let next = self.law.next(self.injection_s, margin);
        if let Some(c) = self.cycle.as_mut() {
            c.max_pp_pa = max_pp;
            c.pe_at_pump_end_pa = if pumped { Some(self.last_pe_pa) } else { None };
            c.pumped = Some(pumped);
            c.t_end_of_stroke_s = Some(t);
            c.next_injection_s = Some(next);
        }
        self.injection_s = next;
        self.ignition.stop();
        self.respark_due = false;
        ev.exhaust_opened = self
            .exhaust
            .start(t, cfg.exhaust_duration_s.unwrap_or(next), dt);
        // P_p falls from the stroke's maximum now (an unknown one lets any minimum count).
        self.swing.fall_from(max_pp.unwrap_or(f64::INFINITY));
        self.rest.restart();
        if let Some(p) = s.pp_pa {
            self.swing.update(p);
            self.rest.update(t, p, dt);
        }
        if self.band.run() {
            self.start_injection(t, ev);
        } else {
            ev.pause = true;
            self.complete_cycle(t, true, ev);
            self.mode = PulsePauseMode::Paused;
        }
    }

    /// Waiting for the spark: a minimum of `V_e`, a piston at rest, or the timeout.
    fn await_spark(&mut self, s: &Reading, valley: bool, at_rest: bool, ev: &mut Observed) {
        let cfg = self.config;
        if valley {
            self.spark(s, ev);
        } else if at_rest {
            ev.piston_at_rest = true;
            self.spark(s, ev);
        } else if s.t_s - self.injection_end_s
            >= cfg.detection.timeout_s - 0.5 * cfg.sample_period_s
        {
            self.recover(Recovery::NoSparkConditionTimeout, ev);
            self.spark(s, ev);
        }
    }

    /// The running cycle completes at `t`.
    fn complete_cycle(&mut self, t: f64, pause_follows: bool, ev: &mut Observed) {
        if let Some(mut done) = self.cycle.take() {
            done.period_s = Some(t - done.t_spark_s);
            done.pause_follows = pause_follows;
            self.completed = Some(done);
            ev.cycle_completed = true;
        }
    }

    /// The spark of a new cycle at this sample.
    fn spark(&mut self, s: &Reading, ev: &mut Observed) {
        if self.exhaust.open {
            // Never fire into an open exhaust.
            self.exhaust.open = false;
            ev.exhaust_closed = true;
        }
        self.complete_cycle(s.t_s, false, ev);
        self.cycle = Some(CycleRecord::at_spark(
            self.next_index,
            s.t_s,
            self.injection_s,
            core::mem::take(&mut self.invalid_outside_cycles),
        ));
        self.next_index = self.next_index.wrapping_add(1);
        ev.spark = true;
        self.begin_stroke(s, ev);
    }
}

impl Controller for PulsePauseController {
    fn on_sample(&mut self, sample: &Sample) -> Output {
        PulsePauseController::on_sample(self, sample)
    }
    fn take_completed_cycle(&mut self) -> Option<CycleRecord> {
        PulsePauseController::take_completed_cycle(self)
    }
    fn current_cycle(&self) -> Option<CycleRecord> {
        PulsePauseController::current_cycle(self)
    }
    /// `"on-demand"`, as the scenario's `[controller] type` names it.
    fn name(&self) -> &'static str {
        "on-demand"
    }
}
