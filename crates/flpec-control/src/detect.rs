//! Event detection on the sampled pump pressure `P_p`, with hysteresis `h`.
//!
//! Two small detectors, each fed one valid sample at a time and holding a few numbers:
//! - [`StrokeDetector`]: from a spark to the end of the power stroke;
//! - [`SwingTracker`]: from the end of the power stroke to the spark, the minima and maxima of
//!   the bouncing `P_p` (the pump chamber is a bounce chamber then).

/// How deep a `P_p` minimum must be, in units of `h`, below the last confirmed maximum before
/// it is taken for a minimum of `V_e` (a spark condition). A shallower dip is noise on a
/// flat top: it is ignored and the maximum is kept. At `h` = 3 sigma a fall of `3 h` (9 sigma
/// of the filtered noise) cannot come from noise; a real bounce swings tens of kPa.
pub const VALLEY_MIN_DEPTH_PER_HYSTERESIS: f64 = 3.0;

/// What the stroke detector saw at one sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StrokeStep {
    /// Nothing new.
    Nothing,
    /// `P_p > P_s + h` for the first time in this stroke.
    PumpingStarted,
    /// Pumping was seen and `P_p < P_s - h` now: end of pumping.
    EndOfPumping,
    /// No pumping, armed, and `P_p < max P_p - h` (or `< P_s - h` when `max P_p` came within
    /// `h` of `P_s`): `P_p` has peaked.
    StrokePeak,
}

/// The power-stroke detector: pumping seen, end of pumping, or the no-pump peak of `P_p`.
///
/// Rules (MODEL.md section 9), with `h` the hysteresis, `P_0` the first valid `P_p` of the
/// stroke (at the spark) and `max` the running maximum of `P_p` since the spark:
/// - pumping is seen when `P_p > P_s + h`; this also arms the end-of-stroke rule;
/// - otherwise the rule is armed once `P_p >= P_0 + no_pump_arming`;
/// - once armed, the stroke ends when `P_p < min(max, P_s) - h`: that is `P_p < P_s - h`
///   after pumping (end of pumping), and `P_p < max - h` for a stroke whose peak stayed below
///   `P_s` (the no-pump peak). The `min` keeps the two consistent when `max` lands within `h`
///   of `P_s`: such a stroke ends only when `P_p` has fallen below `P_s - h`, so that a peak
///   that is almost pumping is never cut short by noise on its top.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrokeDetector {
    supply_pa: f64,
    hysteresis_pa: f64,
    arming_pa: f64,
    start_pa: Option<f64>,
    max_pa: Option<f64>,
    pumping_seen: bool,
    armed: bool,
}

impl StrokeDetector {
    /// A detector for a new stroke, before its first sample.
    pub fn new(supply_pa: f64, hysteresis_pa: f64, arming_pa: f64) -> Self {
        StrokeDetector {
            supply_pa,
            hysteresis_pa,
            arming_pa,
            start_pa: None,
            max_pa: None,
            pumping_seen: false,
            armed: false,
        }
    }

    /// Whether `P_p > P_s + h` has been seen in this stroke.
    pub fn pumping_seen(&self) -> bool {
        self.pumping_seen
    }

    /// The running maximum of `P_p` in this stroke \[Pa\], `None` before any valid sample.
    pub fn max_pa(&self) -> Option<f64> {
        self.max_pa
    }

    /// Feeds one finite sample of `P_p` \[Pa\].
    pub fn update(&mut self, pp_pa: f64) -> StrokeStep {
        let start = *self.start_pa.get_or_insert(pp_pa);
        let max = match self.max_pa {
            Some(m) if m >= pp_pa => m,
            _ => pp_pa,
        };
        self.max_pa = Some(max);
        let h = self.hysteresis_pa;
        if !self.pumping_seen && pp_pa > self.supply_pa + h {
            self.pumping_seen = true;
            self.armed = true;
            return StrokeStep::PumpingStarted;
        }
        if !self.armed && pp_pa >= start + self.arming_pa {
            self.armed = true;
        }
        if self.armed && pp_pa < max.min(self.supply_pa) - h {
            if self.pumping_seen {
                StrokeStep::EndOfPumping
            } else {
                StrokeStep::StrokePeak
            }
        } else {
            StrokeStep::Nothing
        }
    }
}

/// Tracks the alternating extrema of `P_p` with hysteresis `h` after the power stroke, and
/// reports each confirmed minimum deep enough to be a minimum of `V_e`.
///
/// Falling: track the running minimum; when `P_p > min + h` the minimum is confirmed, and it
/// counts (the update returns `true`) if it lies at least
/// [`VALLEY_MIN_DEPTH_PER_HYSTERESIS`] `h` below the last confirmed maximum; either way the
/// tracker turns to rising (keeping the old maximum when the dip did not count). Rising: track
/// the running maximum; when `P_p < max - h` the maximum is confirmed and the tracker turns to
/// falling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SwingTracker {
    /// `P_p` falling since the maximum `peak_pa`; lowest value so far `min_pa`.
    Falling {
        /// The last confirmed maximum \[Pa\].
        peak_pa: f64,
        /// The running minimum \[Pa\], `None` before a valid sample.
        min_pa: Option<f64>,
    },
    /// `P_p` rising; highest value so far `max_pa`.
    Rising {
        /// The running maximum \[Pa\].
        max_pa: f64,
    },
}

impl SwingTracker {
    /// Starts falling from the peak `peak_pa` (the end of the power stroke).
    pub fn falling_from(peak_pa: f64) -> Self {
        SwingTracker::Falling { peak_pa, min_pa: None }
    }

    /// Feeds one finite sample of `P_p` \[Pa\]; `true` when a minimum of `V_e` is confirmed at
    /// this sample.
    pub fn update(&mut self, pp_pa: f64, hysteresis_pa: f64) -> bool {
        let h = hysteresis_pa;
        match *self {
            SwingTracker::Falling { peak_pa, min_pa } => {
                let min = match min_pa {
                    Some(m) if m <= pp_pa => m,
                    _ => pp_pa,
                };
                if pp_pa > min + h {
                    if peak_pa - min >= VALLEY_MIN_DEPTH_PER_HYSTERESIS * h {
                        *self = SwingTracker::Rising { max_pa: pp_pa };
                        true
                    } else {
                        *self = SwingTracker::Rising { max_pa: peak_pa.max(pp_pa) };
                        false
                    }
                } else {
                    *self = SwingTracker::Falling { peak_pa, min_pa: Some(min) };
                    false
                }
            }
            SwingTracker::Rising { max_pa } => {
                let max = max_pa.max(pp_pa);
                if pp_pa < max - h {
                    *self = SwingTracker::Falling { peak_pa: max, min_pa: Some(pp_pa) };
                } else {
                    *self = SwingTracker::Rising { max_pa: max };
                }
                false
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stroke_detector_needs_arming_before_a_peak() {
        let mut d = StrokeDetector::new(653e3, 2800.0, 20e3);
        // A 10 kPa bump and back: never armed, so no peak.
        for p in [101e3, 106e3, 111e3, 106e3, 101e3, 95e3] {
            assert_eq!(d.update(p), StrokeStep::Nothing);
        }
        // Now rise 25 kPa above the start and fall 3 kPa: a peak.
        assert_eq!(d.update(126e3), StrokeStep::Nothing);
        assert_eq!(d.update(123e3), StrokeStep::StrokePeak);
    }

    #[test]
    fn stroke_peak_near_supply_waits_for_supply_minus_h() {
        let mut d = StrokeDetector::new(653e3, 2800.0, 20e3);
        assert_eq!(d.update(101e3), StrokeStep::Nothing);
        // Above P_s but not by h: not pumping.
        assert_eq!(d.update(654e3), StrokeStep::Nothing);
        // 3.5 kPa below the max, more than h, but still above P_s - h: not yet.
        assert_eq!(d.update(650.5e3), StrokeStep::Nothing);
        assert_eq!(d.update(650.1e3), StrokeStep::StrokePeak);
        assert!(!d.pumping_seen());
    }

    #[test]
    fn shallow_dip_on_a_top_is_not_a_valley() {
        let h = 2800.0;
        let mut s = SwingTracker::Rising { max_pa: 300e3 };
        assert!(!s.update(296e3, h)); // confirms the maximum, now falling
        assert!(!s.update(294e3, h));
        assert!(!s.update(299e3, h)); // 5 kPa dip < 3 h: ignored, back to rising
        assert_eq!(s, SwingTracker::Rising { max_pa: 300e3 });
        assert!(!s.update(290e3, h));
        assert!(!s.update(200e3, h));
        assert!(s.update(203e3, h)); // a 100 kPa deep minimum: counts
    }
}
