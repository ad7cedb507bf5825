#![no_std]
//! # flpec-control: the pressure-based controllers of the FLPEC
//!
//! The controller of the paper's section 4, as section 9 of the repository's `docs/MODEL.md` states
//! it (cited as `MODEL.md N` throughout), and the on-demand [`PulsePauseController`] that holds a
//! finite reservoir (its design is in [`pulse_pause`]), written as the code that would run on the
//! engine's microcontroller: `#![no_std]`, no allocation (the crate has no dependency at all, not
//! even `alloc`: a controller is a fixed-size value stepped in place), and no NaN ever leaves it
//! (the configuration is validated, non-finite samples are treated as missing, every computed
//! duration is bounded). It cannot name the plant: all it sees is a stream of [`Sample`]s (time,
//! `P_c`, `P_e`, `P_p`, and the reservoir's `P_s` where a sensor is fitted) at a fixed rate and its
//! own settings ([`Config`], [`PulsePauseConfig`]).
//!
//! The rest of this page is the paper's controller, [`IterativeController`].
//!
//! ```
//! use flpec_control::{Config, IterativeController, Sample};
//! let mut controller = IterativeController::new(Config::default()).unwrap();
//! let rest = 101_325.0;
//! let sample = Sample { t_s: 0.0, pc_pa: rest, pe_pa: rest, pp_pa: rest, ps_pa: f64::NAN };
//! let out = controller.on_sample(&sample);
//! assert!(out.commands.injector_open); // start-up from rest: the first injection
//! assert!(out.events.injection_started);
//! ```
//!
//! ## Timing
//! [`IterativeController::on_sample`] at `t_k` returns the [`Commands`] that hold on `[t_k, t_k+1)`
//! (zero-order hold). Durations are counted in samples: an injection of `T_d` keeps the
//! injector open for `round(T_d / dt)` samples from the sample that starts it. A cycle `k`
//! starts at its spark and completes at the next spark.
//!
//! ## Modes and transitions
//! ```text
//!  (new) --first sample: injector on for initial_injection_s--> STARTUP_INJECTION
//!
//!  STARTUP_INJECTION --injection ended--> [spark: cycle 0 starts] --> POWER_STROKE
//!
//!  POWER_STROKE  (since the spark: max P_p, P_p at the spark P_0)
//!    | P_p > P_s + h                        : pumping_started (arms the end of stroke)
//!    | pumping seen and P_p < P_s - h       : end_of_pumping   (P_e taken here)     --+
//!    | no pumping, P_p >= P_0 + arming once,                                          |
//!    |   then P_p < min(max P_p, P_s) - h   : stroke_peak                           --+
//!    | timeout_s after the spark            : recovery NoStrokeEndTimeout          --+
//!    |                                                                                |
//!    |   end of stroke: T_d(k+1) by (24) with the gain of (25), clamped to            |
//!    |   [injection_min_s, injection_max_s]; injector on for T_d(k+1);                |
//!    |   exhaust on for exhaust_duration_s (None: T_d(k+1))              <-----------+
//!    v
//!  INJECTING  (P_p minima and maxima tracked with hysteresis h from here on)
//!    | injection ended (T_d(k+1) elapsed)
//!    v
//!  AWAITING_SPARK
//!    | a P_p minimum confirmed (P_p > running min + h; the minimum at least 3 h
//!    |   below the last maximum and in the lower half of the way from it to P_atm),
//!    |   at or after the end of the injection                           : spark
//!    | P_p within 2 h for the last 20 ms (the piston is at rest: at its
//!    |   stop, or it never moved)                                       : piston_at_rest, spark
//!    | timeout_s after the end of the injection                         : recovery
//!    |   NoSparkConditionTimeout, spark anyway
//!    v
//!  [spark: cycle k completes, cycle k+1 starts; exhaust shut if still open] --> POWER_STROKE
//! ```
//! `P_p` in the diagram is the 0.8 ms mean of the sensed `P_p` (see below); `h` is
//! [`Detection::hysteresis_pa`]. A recovery is reported as an event when it happens and
//! the first one of a cycle is kept in its [`CycleRecord`].
//!
//! The exhaust is a timer beside the modes: opened at the end of the power stroke, shut after
//! its duration or at the spark, whichever comes first (combustion never vents straight out of
//! an open exhaust; with the default duration, equal to the injection's, it has always shut
//! by then, since the spark waits for the end of the injection).
//!
//! ## The update law (24)-(25)
//! At the end of the power stroke of cycle `k`, with `T_d(k)` the injection that fuelled its
//! spark:
//! ```text
//!  T_d(k+1) = T_d(k) - L_small (P_e|P_p=P_s down - P_atm)   if pumping was seen (P_p > P_s + h)
//!  T_d(k+1) = T_d(k) - L_large (max P_p - P_s)              otherwise (lengthens while max P_p < P_s)
//!  T_d(k+1) = clamp(T_d(k+1), injection_min_s, injection_max_s)
//! ```
//! with `L_small` = [`Config::small_gain_s_per_pa`] and `L_large` =
//! [`Config::large_gain_s_per_pa`]; after a stroke with no valid `P_p` sample at all, `T_d` is
//! kept. The injection `T_d(k+1)` starts at once and fuels spark `k+1`.
//!
//! ## Detection design (thresholds)
//! All events are detected on `P_p`, averaged over the last
//! [`detect::DETECTION_WINDOW_S`] (0.8 ms: 8 samples at 10 kHz, delay 0.35 ms), with one
//! hysteresis `h` ([`Detection::hysteresis_pa`], 3 x the filtered noise standard
//! deviation, 2.8 kPa at the default sensor noise). The average matters: `h` = 3 sigma bounds
//! the noise of one sample, but a running extremum compares the signal with its own noisy
//! past, and on the slow parts of a bounce (a flank, a flat bottom) the raw noise of the
//! default sensor fakes a minimum or a peak in about one stroke in a hundred (seeded tests,
//! random 20 Hz strokes with bounces of 60-300 kPa). The 0.8 ms mean (about one period of the
//! noise's 1 kHz bandwidth) leaves 0.7 of the noise's standard deviation but less than half
//! of its change over 0.3 ms, the fast wiggle that fakes extrema; it removed every such error
//! in those tests (none in 34 000 strokes), for 0.35 ms of delay on a 50 ms stroke.
//! - **Pumping** (`max P_p > P_s` of (24)): `P_p > P_s + h`.
//! - **End of pumping** ("`P_p = P_s` down"): after pumping, `P_p < P_s - h`; `P_e` is read at
//!   this sample (the last finite `P_e` if this one is missing).
//! - **No-pump end of stroke** (`P_p` peaked): armed once `P_p` has risen
//!   [`Detection::no_pump_arming_pa`] above its value at the spark (so a still piston's noise
//!   never ends a stroke), then `P_p < min(max P_p, P_s) - h` (the `min` makes a peak that
//!   came within `h` of `P_s` wait for `P_s - h`, as a pumping stroke would).
//! - **Spark**: the bounce after the power stroke is followed by a [`detect::SwingTracker`]
//!   that confirms each minimum of `P_p` once `P_p` has risen `h` above it, and each maximum
//!   once `P_p` has fallen `h` below it. A minimum counts as a minimum of `V_e` only if it lies
//!   at least [`detect::VALLEY_MIN_DEPTH_PER_HYSTERESIS`] `h` below the last maximum (noise on a
//!   flat top is not a bounce) and in the lower half of the way from that maximum down to
//!   `P_atm` (the paper's "`P_p` approaching atmospheric pressure": the pump chamber breathes
//!   in at `P_atm`, so its minima sit there; a dip high on a flank is not one). The spark fires
//!   at the first counted minimum confirmed at or after the end of the injection. Tracking
//!   from the end of the stroke, not from the end of the injection, matters: an injection that
//!   ends while `P_p` rises (just after a minimum) must wait for the next maximum and minimum,
//!   not spark at once on the rise. The confirmation comes after the true minimum by the time
//!   `P_p` takes to rise `h`, about `sqrt(2 h / P_p'')`, plus the averaging delay: 1-4 ms for
//!   bounces of 60-300 kPa.
//! - **Piston at rest**: if, after the injection, the averaged `P_p` has stayed within
//!   [`detect::REST_BAND_PER_HYSTERESIS`] `h` for [`Detection::rest_duration_s`] (20 ms), the
//!   piston has stopped (it hit its end stop and stayed there, or a misfire left it still): no
//!   minimum of `V_e` will come and it sits where it will stay, so the spark fires at once, as
//!   at start-up, instead of waiting for the timeout. Counted from the end of the stroke, so a
//!   piston that has been still during the injection sparks at the injection's end. A 20 Hz
//!   bounce stays that long within `2 h` of an extremum only if its amplitude in `P_p` is under
//!   about 3 h.
//! - Each event fires at most once per cycle: the mode leaves the state that can produce it.
//!
//! ## Where `P_s` comes from
//! `P_s` in every rule above is [`Config::supply_pressure_pa`], the paper's infinite supply
//! ([`SupplyPressureSource::Fixed`], the default). With a finite reservoir its pressure varies,
//! and [`IterativeController::with_supply_pressure_source`]`(`[`SupplyPressureSource::Sensor`]`)`
//! makes every rule use the sensed [`Sample::ps_pa`] of the current sample instead, averaged
//! like `P_p` (so that `P_p - P_s` compares two signals with the same 0.35 ms delay), held
//! through missing readings for up to `timeout_s`, and `supply_pressure_pa` before the first
//! reading or after a longer gap.
//!
//! ## Layout
//! - [`config`] holds [`Config`] (every field with unit, default, meaning and range),
//!   [`ConfigError`] and [`SupplyPressureSource`];
//! - [`detect`] holds the detectors, pure and small, shared by both closed-loop controllers;
//! - [`controller`] holds the [`Controller`] trait every controller implements, and [`Sample`];
//! - [`iterative`] holds the paper's [`IterativeController`] and its [`Mode`];
//! - [`pulse_pause`] holds the on-demand [`PulsePauseController`] (a folder: its settings, its
//!   band, its injection law and its misfire check, one file each);
//! - [`schedule`] holds the open-loop [`Schedule`] of the injection and open-combustion tests;
//! - [`events`] holds [`Commands`], [`Observed`], [`Event`], [`Recovery`], [`Output`];
//! - [`record`] holds [`CycleRecord`];
//! - [`settings`] holds the by-name setter ([`Config::set`], [`PulsePauseConfig::set`],
//!   [`Settings`]) and [`AnyController`], one of the two chosen at run time;
//! - `input` (how a sample is read: the clock, missing pressures, a held level) and `timer`
//!   (an on/off actuator counted in samples) are private, shared by the controllers.
#![warn(missing_docs)]

pub mod config;
pub mod controller;
pub mod detect;
pub mod events;
mod input;
pub mod iterative;
pub mod pulse_pause;
pub mod record;
pub mod schedule;
pub mod settings;
mod timer;

pub use config::{
    Config, ConfigError, Detection, Span, SupplyPressureSource, HYSTERESIS_PER_NOISE_STD,
};
pub use controller::{Controller, Sample, MAX_TIME_S, PRESSURE_LIMIT_PA};
pub use events::{Commands, Event, Observed, Output, Recovery};
pub use iterative::{IterativeController, Mode};
pub use pulse_pause::{MarginLaw, PulsePauseConfig, PulsePauseController, PulsePauseMode};
pub use record::CycleRecord;
pub use schedule::{Schedule, ScheduleError};
pub use settings::{AnyController, ControllerKind, SetError, Settings};
