//! What every controller is: something that turns sensor samples into actuator commands.
//!
//! The run loop (or firmware, or a Python object behind a binding) owns the clock: at each
//! sample instant `t_k` it hands the controller one [`Sample`] and holds the [`Commands`](crate::Commands) it
//! returns on `[t_k, t_k + dt)` (zero-order hold). A controller sees nothing else: no plant
//! type can be named here, since this crate depends on no other crate of ours.

use crate::events::Output;
use crate::record::CycleRecord;

/// Finite pressure readings are clamped to `[-PRESSURE_LIMIT_PA, PRESSURE_LIMIT_PA]` \[Pa\]
/// (10 GPa, far beyond any sensor) so that no sum or difference of them can overflow.
pub const PRESSURE_LIMIT_PA: f64 = 1e10;

/// Sample times are taken as given while finite, within `[-MAX_TIME_S, MAX_TIME_S]` \[s\]
/// (11.6 days, where a sample period of 1 us still moves the clock by thousands of ulps) and
/// later than the previous one by at most `timeout_s`, or by more when the previous sample's
/// own stamp was one sample period earlier (a real leap of the clock, confirmed); any other
/// time stamp is replaced by the previous time plus `sample_period_s`, so the clock always
/// advances and no timer can stall.
pub const MAX_TIME_S: f64 = 1e6;

/// One sensor sample, as the real controller would read it. Pressures are absolute \[Pa\].
/// A non-finite pressure is treated as a missing reading and a finite one is clamped to
/// [`PRESSURE_LIMIT_PA`]; a time that is not finite, goes backwards or leaps ahead (see
/// [`MAX_TIME_S`]) is replaced by the previous time plus `sample_period_s`.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// Sample time \[s\].
    pub t_s: f64,
    /// `P_c`, combustion chamber pressure \[Pa\]: the paper's law does not use it; the
    /// [`PulsePauseController`](crate::PulsePauseController) checks the ignition on it.
    pub pc_pa: f64,
    /// `P_e`, expansion chamber pressure \[Pa\]: read at the end of pumping for (24).
    pub pe_pa: f64,
    /// `P_p`, pump chamber pressure \[Pa\]: every event is detected on it.
    pub pp_pa: f64,
    /// `P_s`, reservoir pressure \[Pa\], where a reservoir sensor is fitted; NaN where not
    /// (an infinite supply at a known pressure). The paper's law ignores it unless told
    /// otherwise ([`SupplyPressureSource::Sensor`](crate::SupplyPressureSource::Sensor)); the
    /// [`PulsePauseController`](crate::PulsePauseController) needs it.
    pub ps_pa: f64,
}

/// A controller of the FLPEC: sampled sensor readings in, commands out.
///
/// Implementations allocate nothing per sample and own all their state, so the trait is the
/// same for a controller on a microcontroller, one in this workspace, and one written outside
/// it (the trait is object-safe: the run loop holds a `Box<dyn Controller>`).
///
/// A controller that works in cycles (spark to spark) reports each completed cycle once
/// through [`Controller::take_completed_cycle`], and the one running through
/// [`Controller::current_cycle`]; the run loop copies them into `summary.json` without knowing
/// which controller produced them. Controllers without cycles keep the defaults (`None`).
///
/// ```
/// use flpec_control::{Commands, Controller, Output, Sample};
/// /// Opens the injector for the first 100 samples, then sparks once.
/// struct Pulse { k: u32 }
/// impl Controller for Pulse {
///     fn on_sample(&mut self, _s: &Sample) -> Output {
///         self.k += 1;
///         let commands = Commands { injector_open: self.k <= 100, spark: self.k == 101, ..Commands::default() };
///         Output { commands, ..Output::default() }
///     }
///     fn name(&self) -> &'static str { "pulse" }
/// }
/// let mut c: Box<dyn Controller> = Box::new(Pulse { k: 0 });
/// let s = Sample { t_s: 0.0, pc_pa: 1e5, pe_pa: 1e5, pp_pa: 1e5, ps_pa: f64::NAN };
/// assert!(c.on_sample(&s).commands.injector_open);
/// assert!(c.take_completed_cycle().is_none());
/// ```
pub trait Controller {
    /// Step on the sample taken at `t_k`; return the commands to hold on `[t_k, t_k + dt)` and
    /// what was detected at this sample.
    fn on_sample(&mut self, sample: &Sample) -> Output;
    /// The record of the last completed cycle, once (`None` when none completed since the
    /// last call, or for a controller without cycles).
    fn take_completed_cycle(&mut self) -> Option<CycleRecord> {
        None
    }
    /// The cycle running now, with the fields not yet known `None`.
    fn current_cycle(&self) -> Option<CycleRecord> {
        None
    }
    /// A stable lowercase name for logs and `summary.json`, as the scenario's
    /// `[controller] type` spells it (`"iterative"`, `"schedule"`, `"on-demand"`).
    fn name(&self) -> &'static str;
}
