//! `[hil] actuation_delay_samples`: the commands a controller returns at sample `k` held from
//! `t_(k+n)`, as a real-time plant holds them (`flpec serve --realtime` has `n = 1`).

use flpec_control::{Commands, Controller, CycleRecord, Output, Sample};

use crate::run::CloneableController;

/// A controller whose commands reach the actuators `n` samples late: at sample `k` it hands
/// the wrapped controller the sample and returns the commands it returned at sample `k - n`
/// (all off for the first `n` samples). What the controller detected is reported at the
/// sample it detected it, and its cycles are its own (a cycle's `t_spark_s` is when the spark
/// was *commanded*; the plant sparks `n` samples later). Allocates once, at construction.
/// `C` is the wrapped controller's type (a [`CloneableController`] one makes the delay one).
pub struct ActuationDelay<C: Controller + ?Sized = dyn Controller> {
    inner: Box<C>,
    /// The last `n` commands, oldest at `next`.
    queue: Vec<Commands>,
    next: usize,
}

impl ActuationDelay {
    /// `inner` delayed by `samples` (at least 1; see [`with_actuation_delay`] for 0).
    pub fn new(inner: Box<dyn Controller>, samples: u32) -> ActuationDelay {
        ActuationDelay::of(inner, samples)
    }
}

impl<C: Controller + ?Sized> ActuationDelay<C> {
    /// `inner` (of any controller type) delayed by `samples` (at least 1).
    pub fn of(inner: Box<C>, samples: u32) -> ActuationDelay<C> {
        ActuationDelay {
            inner,
            queue: vec![Commands::default(); samples.max(1) as usize],
            next: 0,
        }
    }
}

impl Clone for ActuationDelay<dyn CloneableController> {
    fn clone(&self) -> Self {
        ActuationDelay {
            inner: self.inner.clone_box(),
            queue: self.queue.clone(),
            next: self.next,
        }
    }
}

/// `controller` as it is for `samples = 0` (bitwise the same run), otherwise wrapped in an
/// [`ActuationDelay`].
pub fn with_actuation_delay(controller: Box<dyn Controller>, samples: u32) -> Box<dyn Controller> {
    if samples == 0 {
        controller
    } else {
        Box::new(ActuationDelay::new(controller, samples))
    }
}

impl<C: Controller + ?Sized> Controller for ActuationDelay<C> {
    fn on_sample(&mut self, sample: &Sample) -> Output {
        let out = self.inner.on_sample(sample);
        let due = std::mem::replace(&mut self.queue[self.next], out.commands);
        self.next = (self.next + 1) % self.queue.len();
        Output {
            commands: due,
            events: out.events,
        }
    }
    fn take_completed_cycle(&mut self) -> Option<CycleRecord> {
        self.inner.take_completed_cycle()
    }
    fn current_cycle(&self) -> Option<CycleRecord> {
        self.inner.current_cycle()
    }
    fn name(&self) -> &'static str {
        self.inner.name()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Commands that encode the sample index: injector on odd samples, spark every third.
    struct Counter(u32);
    impl Controller for Counter {
        fn on_sample(&mut self, _s: &Sample) -> Output {
            self.0 += 1;
            Output {
                commands: Commands {
                    injector_open: self.0 % 2 == 1,
                    spark: self.0 % 3 == 2,
                    exhaust_open: self.0 % 5 == 4,
                },
                ..Output::default()
            }
        }
        fn name(&self) -> &'static str {
            "counter"
        }
    }

    fn stream(c: &mut dyn Controller, n: usize) -> Vec<Commands> {
        let s = Sample {
            t_s: 0.0,
            pc_pa: 1e5,
            pe_pa: 1e5,
            pp_pa: 1e5,
            ps_pa: f64::NAN,
        };
        (0..n).map(|_| c.on_sample(&s).commands).collect()
    }

    #[test]
    fn delay_shifts_the_stream_by_n_samples_and_starts_with_all_off() {
        let plain = stream(&mut Counter(0), 40);
        for n in [1u32, 2, 7] {
            let delayed = stream(&mut ActuationDelay::new(Box::new(Counter(0)), n), 40);
            let n = n as usize;
            assert!(delayed[..n].iter().all(|c| *c == Commands::default()));
            assert_eq!(&delayed[n..], &plain[..40 - n], "n = {n}");
        }
    }

    #[test]
    fn zero_delay_is_the_controller_itself() {
        let mut c = with_actuation_delay(Box::new(Counter(0)), 0);
        assert_eq!(stream(c.as_mut(), 10), stream(&mut Counter(0), 10));
        assert_eq!(c.name(), "counter");
    }
}
