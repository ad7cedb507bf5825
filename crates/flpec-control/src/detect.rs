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
/// stroke (at the spark), `max` the running maximum of `P_p` since the spark and `P_s` the
/// supply (reservoir) pressure given with each sample (a constant for the paper's infinite
/// supply, the sensed value of this sample for a finite reservoir):
/// - pumping is seen when `P_p > P_s + h`; this also arms the end-of-stroke rule;
/// - otherwise the rule is armed once `P_p >= P_0 + no_pump_arming`;
/// - once armed, the stroke ends when `P_p < min(max, P_s) - h`: that is `P_p < P_s - h`
///   after pumping (end of pumping), and `P_p < max - h` for a stroke whose peak stayed below
///   `P_s` (the no-pump peak). The `min` keeps the two consistent when `max` lands within `h`
///   of `P_s`: such a stroke ends only when `P_p` has fallen below `P_s - h`, so that a peak
///   that is almost pumping is never cut short by noise on its top.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrokeDetector {
    hysteresis_pa: f64,
    arming_pa: f64,
    start_pa: Option<f64>,
    max_pa: Option<f64>,
    max_excess_pa: Option<f64>,
    pumping_seen: bool,
    armed: bool,
}

impl StrokeDetector {
    /// A detector for a new stroke with hysteresis `h` and no-pump arming rise \[Pa\], before
    /// its first sample.
    pub fn new(hysteresis_pa: f64, arming_pa: f64) -> Self {
        StrokeDetector {
            hysteresis_pa,
            arming_pa,
            start_pa: None,
            max_pa: None,
            max_excess_pa: None,
            pumping_seen: false,
            armed: false,
        }
    }

    /// The running maximum of `P_p - P_s` in this stroke \[Pa\] (each sample against its own
    /// `P_s`): the pumping margin, negative for a stroke that did not reach `P_s`; `None`
    /// before any valid sample.
    pub fn max_excess_pa(&self) -> Option<f64> {
        self.max_excess_pa
    }

    /// Whether `P_p > P_s + h` has been seen in this stroke.
    pub fn pumping_seen(&self) -> bool {
        self.pumping_seen
    }

    /// The running maximum of `P_p` in this stroke \[Pa\], `None` before any valid sample.
    pub fn max_pa(&self) -> Option<f64> {
        self.max_pa
    }

    /// Feeds one finite sample of `P_p` with the `P_s` of the same sample \[Pa\].
    pub fn update(&mut self, pp_pa: f64, supply_pa: f64) -> StrokeStep {
        let start = *self.start_pa.get_or_insert(pp_pa);
        let max = match self.max_pa {
            Some(m) if m >= pp_pa => m,
            _ => pp_pa,
        };
        self.max_pa = Some(max);
        let excess = pp_pa - supply_pa;
        self.max_excess_pa = Some(match self.max_excess_pa {
            Some(m) if m >= excess => m,
            _ => excess,
        });
        let h = self.hysteresis_pa;
        if !self.pumping_seen && pp_pa > supply_pa + h {
            self.pumping_seen = true;
            self.armed = true;
            return StrokeStep::PumpingStarted;
        }
        if !self.armed && pp_pa >= start + self.arming_pa {
            self.armed = true;
        }
        if !self.armed || pp_pa >= max.min(supply_pa) - h {
            StrokeStep::Nothing
        } else if self.pumping_seen {
            StrokeStep::EndOfPumping
        } else {
            StrokeStep::StrokePeak
        }
    }
}

/// The state of a [`SwingTracker`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Swing {
    /// `P_p` falling since the maximum `peak_pa`; lowest value so far `min_pa`.
    Falling {
        /// The last confirmed maximum \[Pa\] (infinite when unknown).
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

/// Tracks the alternating extrema of `P_p` with hysteresis `h` after the power stroke, and
/// reports each confirmed minimum that can be a minimum of `V_e`.
///
/// Falling: track the running minimum; when `P_p > min + h` the minimum is confirmed. It
/// counts (the update returns `true`) if it lies at least
/// [`VALLEY_MIN_DEPTH_PER_HYSTERESIS`] `h` below the last confirmed maximum *and* in the lower
/// half of the way from that maximum down to `P_atm` (the paper's spark: "`P_p` approaching
/// atmospheric pressure"; the pump chamber breathes in at `P_atm`, so its minima sit there).
/// Either way the tracker turns to rising, keeping the old maximum when the minimum did not
/// count (it was noise on a flank or a top). Rising: track the running maximum; when
/// `P_p < max - h` the maximum is confirmed and the tracker turns to falling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwingTracker {
    hysteresis_pa: f64,
    atmosphere_pa: f64,
    state: Swing,
}

impl SwingTracker {
    /// A tracker with hysteresis `h` and atmospheric pressure `P_atm` \[Pa\], falling from an
    /// unknown maximum.
    pub fn new(hysteresis_pa: f64, atmosphere_pa: f64) -> Self {
        SwingTracker {
            hysteresis_pa,
            atmosphere_pa,
            state: Swing::Falling {
                peak_pa: f64::INFINITY,
                min_pa: None,
            },
        }
    }

    /// Restarts falling from the maximum `peak_pa` (the end of the power stroke).
    pub fn fall_from(&mut self, peak_pa: f64) {
        self.state = Swing::Falling {
            peak_pa,
            min_pa: None,
        };
    }

    /// The current state.
    pub fn state(&self) -> Swing {
        self.state
    }

    /// Feeds one finite sample of `P_p` \[Pa\]; `true` when a minimum of `V_e` is confirmed
    /// at this sample.
    pub fn update(&mut self, pp_pa: f64) -> bool {
        let h = self.hysteresis_pa;
        match self.state {
            Swing::Falling { peak_pa, min_pa } => {
                let min = match min_pa {
                    Some(m) if m <= pp_pa => m,
                    _ => pp_pa,
                };
                if pp_pa > min + h {
                    let deep = peak_pa - min >= VALLEY_MIN_DEPTH_PER_HYSTERESIS * h;
                    let low = min - self.atmosphere_pa <= 0.5 * (peak_pa - self.atmosphere_pa);
                    if deep && low {
                        self.state = Swing::Rising { max_pa: pp_pa };
                        return true;
                    }
                    self.state = Swing::Rising {
                        max_pa: peak_pa.max(pp_pa),
                    };
                } else {
                    self.state = Swing::Falling {
                        peak_pa,
                        min_pa: Some(min),
                    };
                }
                false
            }
            Swing::Rising { max_pa } => {
                let max = max_pa.max(pp_pa);
                if pp_pa < max - h {
                    self.state = Swing::Falling {
                        peak_pa: max,
                        min_pa: Some(pp_pa),
                    };
                } else {
                    self.state = Swing::Rising { max_pa: max };
                }
                false
            }
        }
    }
}

/// The length \[s\] of the moving average applied to `P_p` before any detection: about one
/// period of the sensor noise's bandwidth (1 kHz by default), so that the noise's fast
/// wiggles (its change over a fraction of a millisecond, which fakes extrema) are more than
/// halved while a 20 Hz stroke is delayed by only half the window.
pub const DETECTION_WINDOW_S: f64 = 0.8e-3;

/// The longest moving average, in samples (its buffer is fixed).
pub const MAX_WINDOW_SAMPLES: usize = 16;

/// A moving average of the last `n` valid samples, `n` in `1..=MAX_WINDOW_SAMPLES`; before
/// `n` samples have come, of those that have. Its delay is `(n - 1) / 2` samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MovingAverage {
    buffer: [f64; MAX_WINDOW_SAMPLES],
    window: usize,
    filled: usize,
    next: usize,
}

impl MovingAverage {
    /// The average over `round(window_s / sample_period_s)` samples, clamped to
    /// `1..=MAX_WINDOW_SAMPLES`.
    pub fn for_window(window_s: f64, sample_period_s: f64) -> Self {
        let n = window_s / sample_period_s + 0.5;
        let window = if n >= MAX_WINDOW_SAMPLES as f64 {
            MAX_WINDOW_SAMPLES
        } else if n >= 1.0 {
            n as usize
        } else {
            1
        };
        MovingAverage {
            buffer: [0.0; MAX_WINDOW_SAMPLES],
            window,
            filled: 0,
            next: 0,
        }
    }

    /// How many samples are averaged.
    pub fn window(&self) -> usize {
        self.window
    }

    /// Adds a finite sample and returns the average.
    pub fn push(&mut self, x: f64) -> f64 {
        // Written without indexing or `%`, so that the sample step has no panic path
        // (`window` is 1..=MAX_WINDOW_SAMPLES by construction, which the compiler cannot see).
        if let Some(slot) = self.buffer.get_mut(self.next) {
            *slot = x;
        }
        self.next += 1;
        if self.next >= self.window {
            self.next = 0;
        }
        if self.filled < self.window {
            self.filled += 1;
        }
        // Summed afresh each time (at most 16 terms, oldest slot first): no drift over a long
        // run.
        let sum: f64 = self.buffer.iter().take(self.filled).sum();
        sum / self.filled as f64
    }
}

/// How far, in units of `h`, the averaged `P_p` may wander (highest minus lowest) while the
/// piston still counts as at rest: 2 h is about 9 standard deviations of the averaged default
/// noise, which its range does not reach in tens of ms.
pub const REST_BAND_PER_HYSTERESIS: f64 = 2.0;

/// How long \[s\] the averaged `P_p` must stay within that band for the piston to count as
/// at rest. A 20 Hz bounce stays that long within `2 h` of an extremum only if its amplitude
/// in `P_p` is under about 3 h (8 kPa at the defaults), which no real stroke or bounce is.
pub const REST_DURATION_S: f64 = 0.020;

/// Tells when `P_p` has stayed within a band of width `band_pa` for a duration
/// ([`crate::Detection::rest_duration_s`], default [`REST_DURATION_S`]): the
/// piston has come to rest (it hit its end stop and stayed, or it never moved), so no minimum
/// of `V_e` will come, and it is already where it will stay.
///
/// A sample outside the band restarts the stretch from itself (no buffer is kept), so on a
/// slow approach the stretch may start up to the time `P_p` takes to move by one band after
/// it really settled: about 1 ms for a stroke that comes to rest at a smooth minimum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RestDetector {
    band_pa: f64,
    duration_s: f64,
    since_s: Option<f64>,
    low_pa: f64,
    high_pa: f64,
}

impl RestDetector {
    /// A detector for a band of `band_pa` \[Pa\] held for `duration_s` \[s\], not started.
    pub fn new(band_pa: f64, duration_s: f64) -> Self {
        RestDetector {
            band_pa,
            duration_s,
            since_s: None,
            low_pa: 0.0,
            high_pa: 0.0,
        }
    }

    /// Forgets the past: the next sample starts a new quiet stretch.
    pub fn restart(&mut self) {
        self.since_s = None;
    }

    /// Feeds one finite sample `pp_pa` \[Pa\] at `t_s` \[s\]; `true` once the quiet stretch
    /// has lasted its duration (to within half of `sample_period_s`).
    pub fn update(&mut self, t_s: f64, pp_pa: f64, sample_period_s: f64) -> bool {
        match self.since_s {
            Some(_) if pp_pa.max(self.high_pa) - pp_pa.min(self.low_pa) <= self.band_pa => {
                self.low_pa = self.low_pa.min(pp_pa);
                self.high_pa = self.high_pa.max(pp_pa);
            }
            _ => {
                self.since_s = Some(t_s);
                self.low_pa = pp_pa;
                self.high_pa = pp_pa;
            }
        }
        self.since_s
            .is_some_and(|s| t_s - s >= self.duration_s - 0.5 * sample_period_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stroke_detector_needs_arming_before_a_peak() {
        let mut d = StrokeDetector::new(2800.0, 20e3);
        // A 10 kPa bump and back: never armed, so no peak.
        for p in [101e3, 106e3, 111e3, 106e3, 101e3, 95e3] {
            assert_eq!(d.update(p, 653e3), StrokeStep::Nothing);
        }
        // Now rise 25 kPa above the start and fall 3 kPa: a peak.
        assert_eq!(d.update(126e3, 653e3), StrokeStep::Nothing);
        assert_eq!(d.update(123e3, 653e3), StrokeStep::StrokePeak);
        assert_eq!(d.max_excess_pa(), Some(126e3 - 653e3));
    }

    #[test]
    fn stroke_peak_near_supply_waits_for_supply_minus_h() {
        let mut d = StrokeDetector::new(2800.0, 20e3);
        assert_eq!(d.update(101e3, 653e3), StrokeStep::Nothing);
        // Above P_s but not by h: not pumping.
        assert_eq!(d.update(654e3, 653e3), StrokeStep::Nothing);
        // 3.5 kPa below the max, more than h, but still above P_s - h: not yet.
        assert_eq!(d.update(650.5e3, 653e3), StrokeStep::Nothing);
        assert_eq!(d.update(650.1e3, 653e3), StrokeStep::StrokePeak);
        assert!(!d.pumping_seen());
    }

    #[test]
    fn stroke_thresholds_follow_the_supply_of_each_sample() {
        // A reservoir rising from 600 to 610 kPa while P_p pumps into it.
        let mut d = StrokeDetector::new(2800.0, 20e3);
        assert_eq!(d.update(101e3, 600e3), StrokeStep::Nothing);
        assert_eq!(d.update(603e3, 600e3), StrokeStep::PumpingStarted);
        assert_eq!(d.update(640e3, 605e3), StrokeStep::Nothing);
        // Against the P_s of its own sample: 608 kPa is still above 610 - h, 607 is not.
        assert_eq!(d.update(608e3, 610e3), StrokeStep::Nothing);
        assert_eq!(d.update(607e3, 610e3), StrokeStep::EndOfPumping);
        assert_eq!(d.max_excess_pa(), Some(35e3));
    }

    #[test]
    fn shallow_dip_on_a_top_is_not_a_valley() {
        let mut s = SwingTracker::new(2800.0, 101e3);
        assert!(!s.update(300e3));
        assert_eq!(
            s.state(),
            Swing::Falling {
                peak_pa: f64::INFINITY,
                min_pa: Some(300e3)
            }
        );
        s.state = Swing::Rising { max_pa: 300e3 };
        assert!(!s.update(296e3)); // confirms the maximum, now falling
        assert!(!s.update(294e3));
        assert!(!s.update(299e3)); // 6 kPa dip < 3 h: ignored, back to rising
        assert_eq!(s.state(), Swing::Rising { max_pa: 300e3 });
        assert!(!s.update(290e3));
        assert!(!s.update(220e3));
        assert!(!s.update(223e3)); // deep enough, but in the upper half towards P_atm
        assert!(!s.update(180e3));
        assert!(!s.update(110e3));
        assert!(s.update(113e3)); // deep and low: counts
    }

    #[test]
    fn rest_needs_a_quiet_stretch_of_the_full_duration() {
        let mut r = RestDetector::new(5600.0, REST_DURATION_S);
        let dt = 1e-4;
        // 5 kPa of wander for 19.9 ms: not yet; at 20 ms: at rest.
        for n in 0..200 {
            let p = 101e3 + if n % 2 == 0 { 0.0 } else { 5e3 };
            assert!(!r.update(n as f64 * dt, p, dt), "{n}");
        }
        assert!(r.update(200.0 * dt, 101e3, dt));
        // A step of more than the band starts over.
        assert!(!r.update(201.0 * dt, 107e3, dt));
        assert!(!r.update(300.0 * dt, 107e3, dt));
        assert!(r.update(401.0 * dt, 107e3, dt));
        r.restart();
        assert!(!r.update(402.0 * dt, 107e3, dt));
    }
}
