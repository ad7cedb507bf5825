//! The open-loop schedule of the injection and open-combustion tests (paper figures 5 and 6):
//! the injector open over a fixed window and, optionally, one spark, all on the sample grid.

use crate::controller::{Controller, Sample};
use crate::events::{Commands, Output};

/// Why a [`Schedule`] cannot be built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScheduleError {
    /// The offending field.
    pub field: &'static str,
    /// Its value.
    pub value: f64,
}

impl core::fmt::Display for ScheduleError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "schedule.{} = {} must be finite and >= 0",
            self.field, self.value
        )
    }
}

impl core::error::Error for ScheduleError {}

/// Commands fixed in advance, counted in samples: the injector is open on samples
/// `[round(start / dt), round((start + duration) / dt))` and the spark is the one-sample pulse
/// at `round(spark / dt)`. The `k`-th call of [`Controller::on_sample`] is sample `k` (the
/// sample times are not read: an open-loop schedule runs on its own clock).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Schedule {
    open_from: u64,
    open_until: u64,
    spark_at: Option<u64>,
    next: u64,
}

/// `round(t_s / sample_period_s)` (half away from zero, as `f64::round`, which `core` lacks),
/// clamped at 0; `as` saturates, so a time beyond 2^64 samples is simply never reached.
fn sample_index(t_s: f64, sample_period_s: f64) -> u64 {
    let x = t_s / sample_period_s;
    if x.is_nan() || x <= 0.0 {
        return 0;
    }
    let whole = x as u64;
    // Exact below 2^52; above, `x` is an integer and the fraction is 0.
    if x - whole as f64 >= 0.5 {
        whole.saturating_add(1)
    } else {
        whole
    }
}

impl Schedule {
    /// A schedule at sample period `sample_period_s` \[s\]: injection from
    /// `injection_start_s` \[s\] for `injection_duration_s` \[s\], and a spark at `spark_s`
    /// \[s\] if given. Every time must be finite and `>= 0`, the period finite and `> 0`.
    pub fn new(
        sample_period_s: f64,
        injection_start_s: f64,
        injection_duration_s: f64,
        spark_s: Option<f64>,
    ) -> Result<Schedule, ScheduleError> {
        let check = |field, value: f64| {
            if value.is_finite() && value >= 0.0 {
                Ok(())
            } else {
                Err(ScheduleError { field, value })
            }
        };
        if !(sample_period_s.is_finite() && sample_period_s > 0.0) {
            return Err(ScheduleError {
                field: "sample_period_s",
                value: sample_period_s,
            });
        }
        check("injection_start_s", injection_start_s)?;
        check("injection_duration_s", injection_duration_s)?;
        if let Some(t) = spark_s {
            check("spark_s", t)?;
        }
        Ok(Schedule {
            open_from: sample_index(injection_start_s, sample_period_s),
            open_until: sample_index(injection_start_s + injection_duration_s, sample_period_s),
            spark_at: spark_s.map(|t| sample_index(t, sample_period_s)),
            next: 0,
        })
    }

    /// The commands of sample `k`.
    pub fn commands_at(&self, k: u64) -> Commands {
        Commands {
            injector_open: (self.open_from..self.open_until).contains(&k),
            spark: self.spark_at == Some(k),
            exhaust_open: false,
        }
    }
}

impl Controller for Schedule {
    fn on_sample(&mut self, _sample: &Sample) -> Output {
        let commands = self.commands_at(self.next);
        self.next = self.next.saturating_add(1);
        Output {
            commands,
            ..Output::default()
        }
    }
    fn name(&self) -> &'static str {
        "schedule"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Sample {
        Sample {
            t_s: 0.0,
            pc_pa: 1e5,
            pe_pa: 1e5,
            pp_pa: 1e5,
            ps_pa: f64::NAN,
        }
    }

    #[test]
    fn window_and_spark_on_the_sample_grid() {
        // 10 kHz; injection 1.00 ms .. 3.00 ms (samples 10..30); spark at 4.04 ms -> sample 40.
        let mut s = Schedule::new(1e-4, 1e-3, 2e-3, Some(4.04e-3)).unwrap();
        let out: [Commands; 50] = core::array::from_fn(|_| s.on_sample(&sample()).commands);
        for (k, c) in out.iter().enumerate() {
            assert_eq!(c.injector_open, (10..30).contains(&k), "sample {k}");
            assert_eq!(c.spark, k == 40, "sample {k}");
            assert!(!c.exhaust_open);
        }
    }

    #[test]
    fn bad_times_are_refused() {
        assert_eq!(
            Schedule::new(0.0, 0.0, 1.0, None).unwrap_err().field,
            "sample_period_s"
        );
        assert_eq!(
            Schedule::new(1e-4, f64::NAN, 1.0, None).unwrap_err().field,
            "injection_start_s"
        );
        assert_eq!(
            Schedule::new(1e-4, 0.0, -1.0, None).unwrap_err().field,
            "injection_duration_s"
        );
        assert_eq!(
            Schedule::new(1e-4, 0.0, 1.0, Some(f64::INFINITY))
                .unwrap_err()
                .field,
            "spark_s"
        );
    }

    #[test]
    fn sample_index_rounds_half_away_from_zero() {
        assert_eq!(sample_index(0.49999999999999994, 1.0), 0);
        assert_eq!(sample_index(0.5, 1.0), 1);
        assert_eq!(sample_index(2.5, 1.0), 3);
        assert_eq!(sample_index(-3.0, 1.0), 0);
        assert_eq!(sample_index(f64::NAN, 1.0), 0);
        assert_eq!(sample_index(1e300, 1.0), u64::MAX);
        for k in 0..100_000u64 {
            let t = k as f64 * 1e-4;
            assert_eq!(sample_index(t, 1e-4), (t / 1e-4).round() as u64, "{k}");
        }
    }

    #[test]
    fn no_spark_without_a_spark_time() {
        let mut s = Schedule::new(1e-4, 0.0, 1e-3, None).unwrap();
        assert!((0..100).all(|_| !s.on_sample(&sample()).commands.spark));
        assert_eq!(s.name(), "schedule");
    }
}
