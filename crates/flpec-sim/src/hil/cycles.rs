//! The cycles a plant can see: spark to spark, read from the commands it was sent.

use flpec_control::{Commands, CycleRecord};

/// Cycles rebuilt from the command stream alone, for a run whose controller is on the other
/// side of the link (its own records stay there; `flpec control` prints them). A cycle starts
/// at a rising spark that follows an injection (or at the first spark); a spark with no
/// injection since the previous one is a re-spark of the same charge
/// ([`CycleRecord::resparks`]). `injection_duration_s` is the time the injector was held
/// open before the spark (whole samples, as measured, not as the controller computed it);
/// what only the controller knows (its detections, `max_pp_pa`, `pumped`, `recovery`, ...)
/// is `None`.
#[derive(Clone, Debug, Default)]
pub struct CommandCycles {
    held: Commands,
    injection_start_s: Option<f64>,
    last_injection_s: f64,
    injected_since_spark: bool,
    current: Option<CycleRecord>,
    completed: Option<CycleRecord>,
    count: u32,
}

impl CommandCycles {
    /// `commands`, held from `t_s`.
    pub fn hold(&mut self, t_s: f64, commands: Commands) {
        if commands.injector_open && !self.held.injector_open {
            self.injection_start_s = Some(t_s);
            self.injected_since_spark = true;
        }
        if !commands.injector_open && self.held.injector_open {
            if let Some(t0) = self.injection_start_s.take() {
                self.last_injection_s = t_s - t0;
            }
        }
        if commands.spark && !self.held.spark {
            let new_cycle = self.current.is_none() || self.injected_since_spark;
            match self.current.as_mut() {
                Some(cur) if !new_cycle => cur.resparks += 1,
                _ => {
                    if let Some(mut done) = self.current.take() {
                        done.period_s = Some(t_s - done.t_spark_s);
                        self.completed = Some(done);
                    }
                    let injection_s = match self.injection_start_s {
                        Some(t0) => t_s - t0, // still open at the spark
                        None => self.last_injection_s,
                    };
                    self.current = Some(CycleRecord::at_spark(self.count, t_s, injection_s, 0));
                    self.count += 1;
                }
            }
            self.injected_since_spark = false;
        }
        self.held = commands;
    }

    /// The cycle completed at the last spark, once.
    pub fn take_completed(&mut self) -> Option<CycleRecord> {
        self.completed.take()
    }

    /// The cycle running.
    pub fn current(&self) -> Option<CycleRecord> {
        self.current
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(injector_open: bool, spark: bool) -> Commands {
        Commands {
            injector_open,
            spark,
            exhaust_open: false,
        }
    }

    #[test]
    fn cycles_from_injections_and_sparks_with_resparks_kept_in_their_cycle() {
        let mut t = CommandCycles::default();
        let dt = 1e-4;
        // k: 0-2 inject, 5 spark; 9 spark again (no injection: a re-spark); 12-13 inject;
        // 20 spark (a new cycle).
        let stream: Vec<Commands> = (0..30)
            .map(|k| match k {
                0..=2 | 12..=13 => c(true, false),
                5 | 9 | 20 => c(false, true),
                _ => c(false, false),
            })
            .collect();
        let mut done = Vec::new();
        for (k, cmd) in stream.into_iter().enumerate() {
            t.hold(k as f64 * dt, cmd);
            done.extend(t.take_completed());
        }
        assert_eq!(done.len(), 1);
        let first = done[0];
        assert_eq!(first.index, 0);
        assert_eq!(first.t_spark_s, 5.0 * dt);
        assert!((first.injection_duration_s - 3.0 * dt).abs() < 1e-15);
        assert_eq!(first.resparks, 1);
        assert!((first.period_s.unwrap() - 15.0 * dt).abs() < 1e-15);
        let cur = t.current().unwrap();
        assert_eq!(
            (cur.index, cur.t_spark_s, cur.period_s),
            (1, 20.0 * dt, None)
        );
        assert!((cur.injection_duration_s - 2.0 * dt).abs() < 1e-15);
        assert_eq!(cur.resparks, 0);
    }

    #[test]
    fn a_spark_held_over_samples_is_one_spark() {
        let mut t = CommandCycles::default();
        for k in 0..5 {
            t.hold(k as f64, c(false, true));
        }
        assert!(t.take_completed().is_none());
        assert_eq!(t.current().unwrap().resparks, 0);
    }
}
