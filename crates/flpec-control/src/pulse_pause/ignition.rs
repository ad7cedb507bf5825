//! Did the spark ignite? The misfire check on `P_c` after each spark.

/// What the check concluded at one sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Verdict {
    /// No check running, or still inside the window.
    Pending,
    /// `P_c` rose: the charge burns (reported once).
    Ignited,
    /// The window ended with `P_c` flat (reported once).
    Misfire,
    /// The window ended with too few valid `P_c` readings to tell (reported once): no
    /// re-spark; the stroke's timeout covers a real misfire.
    Unknown,
}

/// The ignition check of one spark: from the spark at `since_s`, the (averaged) `P_c` must
/// rise `rise_pa` above its value at the spark within `window_s`.
///
/// A real ignition at these charges raises `P_c` by hundreds of kPa within a few ms of the
/// spark (the charge burns in a closed chamber until the combustion valve lifts at about
/// 1 MPa); a misfire leaves it flat. The verdict `Misfire` needs valid `P_c` readings on at
/// least half the window's samples (rounded down); with fewer the check says `Unknown` rather than guess,
/// since a needless re-spark is not free (it may restart the heat release of a charge that
/// burns slowly).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct IgnitionCheck {
    rise_pa: f64,
    window_s: f64,
    running: bool,
    since_s: f64,
    reference_pa: Option<f64>,
    valid: u32,
}

impl IgnitionCheck {
    pub(crate) fn new(rise_pa: f64, window_s: f64) -> IgnitionCheck {
        IgnitionCheck {
            rise_pa,
            window_s,
            running: false,
            since_s: 0.0,
            reference_pa: None,
            valid: 0,
        }
    }

    /// Starts the check of the spark at `t_s`, with the `P_c` of that sample.
    pub(crate) fn start(&mut self, t_s: f64, pc_pa: Option<f64>) {
        *self = IgnitionCheck {
            running: true,
            since_s: t_s,
            reference_pa: pc_pa,
            valid: u32::from(pc_pa.is_some()),
            ..*self
        };
    }

    /// Stops the check (the stroke ended, or the ignition was seen some other way).
    pub(crate) fn stop(&mut self) {
        self.running = false;
    }

    /// Feeds the `P_c` of the sample at `t_s` (`None`: missing), at sample period `dt`.
    pub(crate) fn update(&mut self, t_s: f64, pc_pa: Option<f64>, dt: f64) -> Verdict {
        if !self.running {
            return Verdict::Pending;
        }
        if let Some(p) = pc_pa {
            self.valid = self.valid.saturating_add(1);
            let reference = *self.reference_pa.get_or_insert(p);
            if p - reference >= self.rise_pa {
                self.running = false;
                return Verdict::Ignited;
            }
        }
        if t_s - self.since_s < self.window_s - 0.5 * dt {
            return Verdict::Pending;
        }
        self.running = false;
        // Samples in the window, the spark's included: round(window / dt) + 1 (`as`
        // saturates; the window is validated to a few hundred samples).
        let samples = (self.window_s / dt + 0.5) as u32 + 1;
        if self.valid >= samples / 2 {
            Verdict::Misfire
        } else {
            Verdict::Unknown
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 1e-4;

    #[test]
    fn flat_is_a_misfire_at_the_end_of_the_window() {
        let mut c = IgnitionCheck::new(10e3, 0.005);
        c.start(0.0, Some(500e3));
        for n in 1..50 {
            assert_eq!(
                c.update(n as f64 * DT, Some(509e3), DT),
                Verdict::Pending,
                "{n}"
            );
        }
        assert_eq!(c.update(50.0 * DT, Some(509e3), DT), Verdict::Misfire);
        assert_eq!(c.update(51.0 * DT, Some(509e3), DT), Verdict::Pending); // once
    }

    #[test]
    fn a_rise_is_an_ignition_at_once() {
        let mut c = IgnitionCheck::new(10e3, 0.005);
        c.start(0.0, Some(500e3));
        assert_eq!(c.update(DT, Some(505e3), DT), Verdict::Pending);
        assert_eq!(c.update(2.0 * DT, Some(510e3), DT), Verdict::Ignited);
        assert_eq!(c.update(3.0 * DT, Some(510e3), DT), Verdict::Pending); // once
    }

    #[test]
    fn without_enough_readings_it_cannot_tell() {
        let mut c = IgnitionCheck::new(10e3, 0.005);
        c.start(0.0, None);
        for n in 1..50 {
            let pc = (n % 3 == 0).then_some(500e3); // a third of the samples
            assert_eq!(c.update(n as f64 * DT, pc, DT), Verdict::Pending);
        }
        assert_eq!(c.update(50.0 * DT, None, DT), Verdict::Unknown);
        // Two thirds are enough; the reference is the first valid reading.
        c.start(0.0, None);
        for n in 1..50 {
            let pc = (n % 3 != 0).then_some(500e3 + n as f64);
            c.update(n as f64 * DT, pc, DT);
        }
        assert_eq!(c.update(50.0 * DT, Some(500e3), DT), Verdict::Misfire);
    }
}
