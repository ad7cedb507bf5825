//! What the controller returns per sample: the commands, and the events it detected.

/// The actuator commands for one sample period (zero-order hold): returned by
/// [`IterativeController::on_sample`](crate::IterativeController::on_sample) at `t_k`, they hold on
/// `[t_k, t_k + dt)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Commands {
    /// The air/fuel injector is open (`m_inj` flows).
    pub injector_open: bool,
    /// The spark: `true` for exactly one sample period per spark (a one-sample pulse): once
    /// per cycle, plus once per re-spark of a misfired charge
    /// ([`PulsePauseController`](crate::PulsePauseController)).
    pub spark: bool,
    /// The exhaust solenoid is energised (exhaust valve pushed open).
    pub exhaust_open: bool,
}

/// Why the controller had to recover in a cycle: an expected event did not come within
/// [`Detection::timeout_s`](crate::Detection::timeout_s), re-sparking a misfired charge failed, or a
/// sensor the controller relies on stopped reading.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Recovery {
    /// No end of the power stroke (neither end of pumping nor a `P_p` peak) within
    /// `timeout_s` of the spark: a misfire, a stuck piston or a dead sensor. The controller
    /// ends the stroke there: the pumped branch of (24) with `P_e` of that sample if pumping
    /// had been seen, else the no-pump branch with the `max P_p` seen so far (which lengthens
    /// the next injection), and starts the injection and exhaust as at a normal end of stroke.
    NoStrokeEndTimeout,
    /// No spark condition (neither a `P_p` minimum nor a piston at rest) within `timeout_s`
    /// of the end of the injection: the sensor is dead or `P_p` wanders without a clear
    /// minimum. The controller sparks anyway.
    NoSparkConditionTimeout,
    /// ([`PulsePauseController`](crate::PulsePauseController)) The spark of the cycle and
    /// each of its `max_resparks` re-sparks misfired ([`Event::Misfire`]): the ignition is
    /// taken to be failing. Misfire checks stop for this cycle and the stroke runs on to its
    /// timeout ([`Recovery::NoStrokeEndTimeout`], the paper's controller's recovery), with
    /// `T_d` kept: the missed cycle is a fault of the ignition, not a lack of fuel.
    ResparksExhausted,
    /// ([`PulsePauseController`](crate::PulsePauseController)) No valid reservoir pressure
    /// reading ([`Sample::ps_pa`](crate::Sample::ps_pa)) for `reservoir_sensor_hold_s`: the
    /// controller cannot see its reservoir, so it pauses at the next end of stroke (or stays
    /// paused) until the sensor reads again below the lower edge of the band.
    ReservoirSensorLost,
}

impl Recovery {
    /// A stable snake_case name for logs.
    pub fn as_str(&self) -> &'static str {
        match self {
            Recovery::NoStrokeEndTimeout => "no_stroke_end_timeout",
            Recovery::NoSparkConditionTimeout => "no_spark_condition_timeout",
            Recovery::ResparksExhausted => "resparks_exhausted",
            Recovery::ReservoirSensorLost => "reservoir_sensor_lost",
        }
    }
}

/// One kind of event the controller can report in [`Observed`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Event {
    /// `P_p > P_s + h` seen during the power stroke (the outlet check valve delivers).
    PumpingStarted,
    /// `P_p < P_s - h` after pumping was seen: the end of the power stroke of a pumping
    /// cycle, "`P_p = P_s` down"; `P_e` is taken here.
    EndOfPumping,
    /// `P_p` peaked without pumping (`P_p < min(max P_p, P_s) - h`, armed): the end of the
    /// power stroke of a cycle that did not pump.
    StrokePeak,
    /// The injector opened.
    InjectionStarted,
    /// The injector closed.
    InjectionEnded,
    /// The exhaust valve was commanded open.
    ExhaustOpened,
    /// The exhaust valve was commanded shut.
    ExhaustClosed,
    /// The spark fired (a new cycle starts).
    Spark,
    /// The spark fires because the piston is at rest: after the injection, the averaged `P_p`
    /// stayed within `2 h` for 20 ms (see [`RestDetector`](crate::detect::RestDetector)), so
    /// no minimum of `V_e` will come (the piston sits at its stop, or never moved).
    PistonAtRest,
    /// A cycle completed (at this spark); its record waits in
    /// [`IterativeController::take_completed_cycle`](crate::IterativeController::take_completed_cycle).
    CycleCompleted,
    /// The controller recovered from a timeout; the reason is in [`Observed::recovery`].
    Recovery,
    /// ([`PulsePauseController`](crate::PulsePauseController)) The last spark did not ignite:
    /// `P_c` did not rise `ignition_rise_pa` within `misfire_window_s` of it.
    Misfire,
    /// ([`PulsePauseController`](crate::PulsePauseController)) The charge already in the
    /// chamber is sparked again (a new one-sample spark pulse, no new injection) after a
    /// [`Event::Misfire`]; the cycle goes on.
    Respark,
    /// ([`PulsePauseController`](crate::PulsePauseController)) The reservoir is full (or its
    /// sensor lost): at this end of stroke no injection follows; the exhaust vents the stroke,
    /// then nothing fires until [`Event::Resume`]. The cycle completes here.
    Pause,
    /// ([`PulsePauseController`](crate::PulsePauseController)) The engine starts (at its first
    /// sample, or after a pause): the reservoir is below the band's lower edge; the injection
    /// for the next spark starts here.
    Resume,
}

impl Event {
    /// A stable snake_case name for logs (`events.csv`).
    pub fn as_str(&self) -> &'static str {
        match self {
            Event::PumpingStarted => "pumping_started",
            Event::EndOfPumping => "end_of_pumping",
            Event::StrokePeak => "stroke_peak",
            Event::InjectionStarted => "injection_started",
            Event::InjectionEnded => "injection_ended",
            Event::ExhaustOpened => "exhaust_opened",
            Event::ExhaustClosed => "exhaust_closed",
            Event::Spark => "spark",
            Event::PistonAtRest => "piston_at_rest",
            Event::CycleCompleted => "cycle_completed",
            Event::Recovery => "recovery",
            Event::Misfire => "misfire_detected",
            Event::Respark => "respark",
            Event::Pause => "pause",
            Event::Resume => "resume",
        }
    }

    /// Every kind, in the order in which they happen within one sample.
    pub const ALL: [Event; 15] = [
        Event::Misfire,
        Event::Recovery,
        Event::PumpingStarted,
        Event::EndOfPumping,
        Event::StrokePeak,
        Event::InjectionEnded,
        Event::ExhaustClosed,
        Event::PistonAtRest,
        Event::CycleCompleted,
        Event::Pause,
        Event::Resume,
        Event::Respark,
        Event::Spark,
        Event::InjectionStarted,
        Event::ExhaustOpened,
    ];
}

/// What the controller detected or did at one sample: a fixed-size set of flags.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Observed {
    /// See [`Event::PumpingStarted`].
    pub pumping_started: bool,
    /// See [`Event::EndOfPumping`].
    pub end_of_pumping: bool,
    /// See [`Event::StrokePeak`].
    pub stroke_peak: bool,
    /// See [`Event::InjectionStarted`].
    pub injection_started: bool,
    /// See [`Event::InjectionEnded`].
    pub injection_ended: bool,
    /// See [`Event::ExhaustOpened`].
    pub exhaust_opened: bool,
    /// See [`Event::ExhaustClosed`].
    pub exhaust_closed: bool,
    /// See [`Event::Spark`].
    pub spark: bool,
    /// See [`Event::PistonAtRest`].
    pub piston_at_rest: bool,
    /// See [`Event::CycleCompleted`].
    pub cycle_completed: bool,
    /// A timeout was handled at this sample, and why.
    pub recovery: Option<Recovery>,
    /// See [`Event::Misfire`].
    pub misfire: bool,
    /// See [`Event::Respark`].
    pub respark: bool,
    /// See [`Event::Pause`].
    pub pause: bool,
    /// See [`Event::Resume`].
    pub resume: bool,
}

impl Observed {
    /// Whether `event` is in the set.
    pub fn contains(&self, event: Event) -> bool {
        match event {
            Event::PumpingStarted => self.pumping_started,
            Event::EndOfPumping => self.end_of_pumping,
            Event::StrokePeak => self.stroke_peak,
            Event::InjectionStarted => self.injection_started,
            Event::InjectionEnded => self.injection_ended,
            Event::ExhaustOpened => self.exhaust_opened,
            Event::ExhaustClosed => self.exhaust_closed,
            Event::Spark => self.spark,
            Event::PistonAtRest => self.piston_at_rest,
            Event::CycleCompleted => self.cycle_completed,
            Event::Recovery => self.recovery.is_some(),
            Event::Misfire => self.misfire,
            Event::Respark => self.respark,
            Event::Pause => self.pause,
            Event::Resume => self.resume,
        }
    }

    /// No event at this sample.
    pub fn is_empty(&self) -> bool {
        self.iter().next().is_none()
    }

    /// The events in the set, in the order of [`Event::ALL`]; allocates nothing.
    pub fn iter(&self) -> impl Iterator<Item = Event> + '_ {
        Event::ALL.into_iter().filter(move |e| self.contains(*e))
    }

    /// Whether the end of the power stroke (either kind) was detected or forced here.
    pub fn end_of_stroke(&self) -> bool {
        self.end_of_pumping
            || self.stroke_peak
            || self.recovery == Some(Recovery::NoStrokeEndTimeout)
    }
}

/// What [`IterativeController::on_sample`](crate::IterativeController::on_sample) returns.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Output {
    /// The commands to hold for the next sample period.
    pub commands: Commands,
    /// What happened at this sample.
    pub events: Observed,
}
