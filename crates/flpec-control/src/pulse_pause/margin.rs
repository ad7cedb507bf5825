//! How much to inject: the pumping-margin law.

use crate::input::limit;

/// The injection law of the [`PulsePauseController`](crate::PulsePauseController): an
/// integral law that holds the pumping margin `M = max over the power stroke of (P_p - P_s)`
/// at a target `M*`,
/// ```text
///  T_d(k+1) = clamp( T_d(k) + clamp( L (M* - M(k)), -dT_max, dT_max ), T_d,min, T_d,max )
/// ```
/// with `L` = `margin_gain_s_per_pa`, `dT_max` = `injection_step_max_s`, and the bounds of (24).
/// `M(k)` is negative for a stroke that did not reach `P_s` (the law then lengthens by up to
/// `dT_max`, like the large gain of (25)); when it is unknown (no valid sample in the stroke,
/// or a stroke ended by its timeout without a seen ignition) `T_d` is kept.
///
/// ```
/// use flpec_control::MarginLaw;
/// let law = MarginLaw { target_pa: 60e3, gain_s_per_pa: 1e-7, step_max_s: 0.005,
///                       min_s: 0.005, max_s: 0.080 };
/// assert!((law.next(0.040, Some(40e3)) - 0.042).abs() < 1e-12); // 20 kPa short: +2 ms
/// assert_eq!(law.next(0.040, Some(-300e3)), 0.045);              // no pumping: +5 ms at most
/// assert_eq!(law.next(0.040, None), 0.040);
/// assert_eq!(law.next(0.079, Some(0.0)), 0.080);                  // bounded
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarginLaw {
    /// `M*` \[Pa\].
    pub target_pa: f64,
    /// `L` \[s/Pa\].
    pub gain_s_per_pa: f64,
    /// `dT_max` \[s\].
    pub step_max_s: f64,
    /// `T_d,min` \[s\].
    pub min_s: f64,
    /// `T_d,max` \[s\].
    pub max_s: f64,
}

impl MarginLaw {
    /// `T_d(k+1)` \[s\] from `T_d(k)` \[s\] and the margin `M(k)` \[Pa\] of its stroke. Finite
    /// and within `[min_s, max_s]` whatever the margin (a non-finite step keeps `T_d`).
    pub fn next(&self, injection_s: f64, margin_pa: Option<f64>) -> f64 {
        let step = match margin_pa {
            Some(m) => self.gain_s_per_pa * (self.target_pa - m),
            None => 0.0,
        };
        let step = if step.is_finite() {
            limit(step, -self.step_max_s, self.step_max_s)
        } else {
            0.0
        };
        limit(injection_s + step, self.min_s, self.max_s)
    }
}
