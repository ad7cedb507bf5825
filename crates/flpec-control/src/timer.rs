//! An on/off actuator (injector, exhaust solenoid) held open for a duration counted in samples.

/// An on/off actuator held open for a duration rounded to whole samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Timer {
    pub(crate) open: bool,
    start_s: f64,
    duration_s: f64,
}

impl Timer {
    pub(crate) const CLOSED: Timer = Timer {
        open: false,
        start_s: 0.0,
        duration_s: 0.0,
    };

    /// Opens at `t_s` for `duration_s` (rounded to whole samples of `dt`); a duration under
    /// half a sample does not open it. Returns whether it opened.
    pub(crate) fn start(&mut self, t_s: f64, duration_s: f64, dt: f64) -> bool {
        *self = Timer {
            open: duration_s >= 0.5 * dt,
            start_s: t_s,
            duration_s,
        };
        self.open
    }

    /// Open, and due to close at `t_s`: it has been open for `round(duration / dt)` samples.
    pub(crate) fn due(&self, t_s: f64, dt: f64) -> bool {
        self.open && t_s - self.start_s >= self.duration_s - 0.5 * dt
    }

    /// Closes it if it is due at `t_s`; returns whether it closed here.
    pub(crate) fn close_if_due(&mut self, t_s: f64, dt: f64) -> bool {
        let due = self.due(t_s, dt);
        if due {
            self.open = false;
        }
        due
    }
}
