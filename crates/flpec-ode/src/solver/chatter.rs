//! The chattering guard: a ring of the last located times of each event function.

/// The last `max_events` located times of each event function, to stop a Zeno cascade
/// ([`crate::OdeError::Chattering`]) when one function fires more than `max_events` times
/// within `window_s`.
#[derive(Clone, Debug)]
pub(super) struct ChatterGuard {
    max_events: usize,
    window_s: f64,
    /// `max_events` times per event function, a ring each.
    times: Vec<f64>,
    /// Where the next time of each function goes in its ring.
    head: Vec<usize>,
    /// How many times each ring holds (at most `max_events`).
    count: Vec<usize>,
}

impl ChatterGuard {
    /// A guard for `m` event functions ([`crate::Options::chatter_max_events`] `>= 1` and
    /// [`crate::Options::chatter_window_s`], validated by the caller).
    pub(super) fn new(m: usize, max_events: usize, window_s: f64) -> ChatterGuard {
        ChatterGuard {
            max_events,
            window_s,
            times: vec![0.0; m * max_events],
            head: vec![0; m],
            count: vec![0; m],
        }
    }

    /// Record an event of function `i` at `t`; `Err(count)` when it makes more than
    /// `max_events` within the window.
    pub(super) fn record(&mut self, i: usize, t: f64) -> Result<(), usize> {
        let k = self.max_events;
        let base = i * k;
        let head = self.head[i];
        if self.count[i] == k {
            let oldest = self.times[base + head];
            if t - oldest <= self.window_s {
                return Err(k + 1);
            }
        }
        self.times[base + head] = t;
        self.head[i] = (head + 1) % k;
        self.count[i] = (self.count[i] + 1).min(k);
        Ok(())
    }

    /// Forget recorded events after `t` (a roll-back).
    pub(super) fn rollback(&mut self, t: f64) {
        let k = self.max_events;
        for i in 0..self.head.len() {
            while self.count[i] > 0 {
                let newest = (self.head[i] + k - 1) % k;
                if self.times[i * k + newest] > t {
                    self.head[i] = newest;
                    self.count[i] -= 1;
                } else {
                    break;
                }
            }
        }
    }
}
