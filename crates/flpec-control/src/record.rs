//! The per-cycle record the caller reads for its logs.

use crate::events::Recovery;

/// One cycle, from its spark to the next spark. Fields not known yet are `None` (a cycle read
/// with [`Controller::current_cycle`](crate::Controller::current_cycle) while it runs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CycleRecord {
    /// `k`: 0 for the cycle that starts at the first spark.
    pub index: u32,
    /// Time of this cycle's spark \[s\] (the sample at which the spark pulse was commanded).
    pub t_spark_s: f64,
    /// `T_d(k)` \[s\]: the commanded duration of the injection that fuelled this cycle's spark
    /// (cycle 0: `initial_injection_s`). The injector is open for this rounded to whole samples.
    pub injection_duration_s: f64,
    /// `max P_p` \[Pa\] over the power stroke (spark to end of stroke), of the 0.8 ms mean of
    /// the sensed `P_p` that every detection uses (the value in (24)); known at the end of the
    /// stroke. `None` if no valid sample came in the stroke.
    pub max_pp_pa: Option<f64>,
    /// `P_e` \[Pa\] at the end of pumping, "`P_e|P_p = P_s` down", the sample at which
    /// `P_p < P_s - h` after pumping (or at the forced end of stroke of a pumping cycle that
    /// timed out). `None` when the cycle did not pump.
    pub pe_at_pump_end_pa: Option<f64>,
    /// Whether pumping was seen (`P_p > P_s + h`): selects the branch and gain of (24)-(25).
    pub pumped: Option<bool>,
    /// Time of the end of the power stroke \[s\]: end of pumping, the no-pump peak, or the
    /// forced end after [`Recovery::NoStrokeEndTimeout`]. Injection and exhaust start here.
    pub t_end_of_stroke_s: Option<f64>,
    /// `T_d(k+1)` \[s\] computed from this cycle by (24) with the gain of (25), bounded to
    /// `[injection_min_s, injection_max_s]`: the injection started at the end of this stroke.
    pub next_injection_s: Option<f64>,
    /// Time of the end of that injection \[s\] (the sample at which the injector closed).
    pub t_injection_end_s: Option<f64>,
    /// This cycle's period \[s\], from its spark to the next; known when the cycle completes.
    pub period_s: Option<f64>,
    /// The first recovery the cycle needed, if any (every recovery is also reported as an
    /// event in [`Observed::recovery`](crate::Observed::recovery) when it happens).
    pub recovery: Option<Recovery>,
    /// How many samples of the cycle had a non-finite `t_s`, `P_e` or `P_p` (a non-finite
    /// pressure is treated as a missing sample; a bad time is replaced by the previous time
    /// plus `sample_period_s`). Samples outside any cycle (before the first spark, or during a
    /// pause of the [`PulsePauseController`](crate::PulsePauseController)) count in the next.
    pub invalid_samples: u32,
    /// How many times the charge of this cycle was re-sparked after a misfire (always 0 for
    /// the paper's controller). The injection is not repeated: `injection_duration_s` is the
    /// one that fuelled the first spark, and the misfired spark costs no extra fuel.
    pub resparks: u32,
    /// ([`PulsePauseController`](crate::PulsePauseController)) A pause began at this cycle's
    /// end of stroke: no injection followed, `t_injection_end_s` stays `None`, and the cycle
    /// completed there, so `period_s` runs from its spark to the start of the pause.
    pub pause_follows: bool,
}

impl CycleRecord {
    /// A cycle as it begins at its spark: what is known then (index, spark time, the injection
    /// that fuelled it, the invalid samples carried into it); every result of the stroke is
    /// still `None`, no re-spark, no pause.
    pub const fn at_spark(
        index: u32,
        t_spark_s: f64,
        injection_duration_s: f64,
        invalid_samples: u32,
    ) -> Self {
        Self {
            index,
            t_spark_s,
            injection_duration_s,
            max_pp_pa: None,
            pe_at_pump_end_pa: None,
            pumped: None,
            t_end_of_stroke_s: None,
            next_injection_s: None,
            t_injection_end_s: None,
            period_s: None,
            recovery: None,
            invalid_samples,
            resparks: 0,
            pause_follows: false,
        }
    }
}
