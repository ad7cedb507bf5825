//! When to run: the set point band on the sensed reservoir pressure (pulse-pause modulation).

/// The run/pause decision: a two-level hysteresis on the reservoir pressure `P_s`, with the
/// sensor's freshness.
///
/// - Before the first decision: run if `P_s < set point` (the middle of the band).
/// - Running: pause once `P_s >= upper edge`.
/// - Paused: run once `P_s < lower edge`.
/// - No valid reading for the hold time (see [`PulsePauseConfig::reservoir_sensor_hold_s`](crate::PulsePauseConfig::reservoir_sensor_hold_s)),
///   or none yet that long after the first sample: pause, and report the loss once. A
///   paused engine resumes only on a fresh reading below the lower edge.
///
/// The controller acts on the decision at two places only: at each end of a power stroke
/// (inject for the next cycle, or pause) and while paused (resume). So a cycle that has been
/// fuelled is always fired, and `P_s` overshoots the upper edge by at most what one stroke
/// delivers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Band {
    lower_pa: f64,
    upper_pa: f64,
    set_point_pa: f64,
    hold_s: f64,
    /// `None` before the first decision.
    running: Option<bool>,
    /// The sensor has been lost (reported), and not read since.
    lost: bool,
    /// Time of the first sample.
    first_s: Option<f64>,
}

impl Band {
    pub(crate) fn new(lower_pa: f64, upper_pa: f64, set_point_pa: f64, hold_s: f64) -> Band {
        Band {
            lower_pa,
            upper_pa,
            set_point_pa,
            hold_s,
            running: None,
            lost: false,
            first_s: None,
        }
    }

    /// Updates the decision at `t_s` with the filtered reservoir pressure, `None` when no valid
    /// reading came within the hold time. Returns `true` when the sensor is found lost here
    /// (once per loss).
    pub(crate) fn update(&mut self, t_s: f64, level_pa: Option<f64>) -> bool {
        let first = *self.first_s.get_or_insert(t_s);
        match level_pa {
            Some(p) => {
                self.lost = false;
                self.running = Some(match self.running {
                    None => p < self.set_point_pa,
                    Some(true) => p < self.upper_pa,
                    Some(false) => p < self.lower_pa,
                });
                false
            }
            None => {
                let never_read = self.running.is_none();
                if self.lost || (never_read && t_s - first < self.hold_s) {
                    return false;
                }
                self.lost = true;
                self.running = Some(false);
                true
            }
        }
    }

    /// Whether the engine should fire cycles now.
    pub(crate) fn run(&self) -> bool {
        self.running == Some(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hysteresis_between_the_edges() {
        let mut b = Band::new(605e3, 635e3, 620e3, 0.1);
        assert!(!b.run());
        b.update(0.0, Some(619e3));
        assert!(b.run()); // below the set point at the start
        b.update(0.1, Some(634e3));
        assert!(b.run());
        b.update(0.2, Some(635e3));
        assert!(!b.run()); // at the upper edge: pause
        b.update(0.3, Some(606e3));
        assert!(!b.run()); // inside the band: still paused
        b.update(0.4, Some(604e3));
        assert!(b.run());
        let mut b = Band::new(605e3, 635e3, 620e3, 0.1);
        b.update(0.0, Some(621e3));
        assert!(!b.run()); // above the set point at the start: wait for the lower edge
    }

    #[test]
    fn a_lost_sensor_pauses_once_and_a_fresh_low_reading_resumes() {
        let mut b = Band::new(605e3, 635e3, 620e3, 0.1);
        // Never read: lost after the hold time, reported once.
        assert!(!b.update(0.0, None));
        assert!(!b.update(0.099, None));
        assert!(b.update(0.1, None));
        assert!(!b.update(0.2, None));
        assert!(!b.run());
        b.update(0.3, Some(600e3));
        assert!(b.run());
        // Lost while running: paused, reported once; back in the band: still paused.
        assert!(b.update(0.5, None));
        assert!(!b.run());
        b.update(0.6, Some(620e3));
        assert!(!b.run());
        b.update(0.7, Some(600e3));
        assert!(b.run());
    }
}
