//! Reading a [`Sample`](crate::Sample): a clock that always advances, pressures that are finite
//! (clamped) or missing, and a sensed pressure that is filtered and held through short gaps.
//! Shared by every controller of the crate, so that they all read a sample the same way.

use crate::controller::{MAX_TIME_S, PRESSURE_LIMIT_PA};
use crate::detect::{MovingAverage, DETECTION_WINDOW_S};

/// `x` limited to `[lo, hi]`: `f64::clamp` without its panic when `lo > hi` (the settings'
/// validation orders every pair this is used with, but the compiler cannot see that, and the
/// sample step must have no panic path: docs/C-API.md). Bit for bit `x.clamp(lo, hi)` when
/// `lo <= hi`, a NaN `x` included (it is returned as it is).
pub(crate) fn limit(x: f64, lo: f64, hi: f64) -> f64 {
    let mut y = x;
    if y < lo {
        y = lo;
    }
    if y > hi {
        y = hi;
    }
    y
}

/// A finite reading clamped to [`PRESSURE_LIMIT_PA`] \[Pa\]; `None` for a missing one.
pub(crate) fn pressure(x_pa: f64) -> Option<f64> {
    if x_pa.is_finite() {
        Some(x_pa.clamp(-PRESSURE_LIMIT_PA, PRESSURE_LIMIT_PA))
    } else {
        None
    }
}

/// The time of one sample as the controller counts it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Tick {
    /// The time \[s\] the controller uses for this sample.
    pub(crate) t_s: f64,
    /// The sample's own stamp was replaced (not finite, backwards, or an unconfirmed leap).
    pub(crate) replaced: bool,
    /// This is the first sample the controller has seen.
    pub(crate) first: bool,
}

/// The controller's clock (see [`MAX_TIME_S`]): a sample's stamp is taken while it is
/// plausible, later than the previous time, and later by at most `timeout_s` unless the
/// previous stamp was one sample period earlier (a real leap, confirmed); otherwise the
/// previous time plus `sample_period_s` is used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Clock {
    started: bool,
    last_t_s: f64,
    /// The previous sample's own time stamp, if it was plausible.
    last_stamp_s: Option<f64>,
}

impl Clock {
    pub(crate) const fn new() -> Clock {
        Clock {
            started: false,
            last_t_s: 0.0,
            last_stamp_s: None,
        }
    }

    /// Whether `t_s` comes one sample period (within half of one) after the previous sample's
    /// own time stamp: after a leap of the clock, two consistent stamps are believed.
    fn follows_last_stamp(&self, t_s: f64, dt: f64) -> bool {
        self.last_stamp_s
            .is_some_and(|s| t_s - s > 0.5 * dt && t_s - s < 1.5 * dt)
    }

    /// The time of the sample stamped `stamp_s`, at sample period `dt` \[s\].
    pub(crate) fn read(&mut self, stamp_s: f64, dt: f64, timeout_s: f64) -> Tick {
        let plausible = stamp_s.is_finite() && stamp_s.abs() <= MAX_TIME_S;
        let first = !self.started;
        let (t_s, replaced) = if first {
            if plausible {
                (stamp_s, false)
            } else {
                (0.0, true)
            }
        } else if plausible
            && stamp_s > self.last_t_s
            && (stamp_s - self.last_t_s <= timeout_s || self.follows_last_stamp(stamp_s, dt))
        {
            (stamp_s, false)
        } else {
            (self.last_t_s + dt, true)
        };
        self.started = true;
        self.last_stamp_s = if plausible { Some(stamp_s) } else { None };
        self.last_t_s = t_s;
        Tick {
            t_s,
            replaced,
            first,
        }
    }
}

/// A sensed pressure that is not used sample by sample but as a slowly varying level (the
/// reservoir pressure `P_s`): the mean over [`DETECTION_WINDOW_S`] of its valid samples (the
/// same mean as `P_p`'s, so that `P_p - P_s` compares two signals with the same delay), held
/// through missing samples for at most `hold_s`.
///
/// Holding matters: replacing a missing sample by a nominal value, sample by sample, would
/// move the pumping thresholds `P_s +- h` by the difference for one sample and could fake an
/// end of pumping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct HeldLevel {
    mean: MovingAverage,
    hold_s: f64,
    /// The last mean \[Pa\] and the time \[s\] of the last valid sample.
    last: Option<(f64, f64)>,
}

impl HeldLevel {
    pub(crate) fn new(sample_period_s: f64, hold_s: f64) -> HeldLevel {
        HeldLevel {
            mean: MovingAverage::for_window(DETECTION_WINDOW_S, sample_period_s),
            hold_s,
            last: None,
        }
    }

    /// Feeds the sample at `t_s` (`None`: missing); returns whether it was valid.
    pub(crate) fn update(&mut self, t_s: f64, reading: Option<f64>) -> bool {
        if let Some(x) = reading {
            self.last = Some((self.mean.push(x), t_s));
        }
        reading.is_some()
    }

    /// The filtered level \[Pa\] if a valid sample came within `hold_s` of `t_s`.
    pub(crate) fn fresh(&self, t_s: f64) -> Option<f64> {
        match self.last {
            Some((level, since)) if t_s - since <= self.hold_s => Some(level),
            _ => None,
        }
    }

    /// The last filtered level \[Pa\], however old; `None` before any valid sample.
    pub(crate) fn last(&self) -> Option<f64> {
        self.last.map(|(level, _)| level)
    }
}
