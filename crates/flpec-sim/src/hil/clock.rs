//! Clocks and the real-time setup: the thread's CPU time, percentiles, `SCHED_FIFO`,
//! `mlockall`, and a sleep-then-spin wait on the monotonic clock.

use std::time::{Duration, Instant};

/// The calling thread's CPU time \[s\] (`CLOCK_THREAD_CPUTIME_ID`): what the thread itself
/// spent, excluding the time the operating system gave its core to another. `None` where the
/// clock does not exist (not a Unix).
pub fn thread_cpu_s() -> Option<f64> {
    #[cfg(unix)]
    {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: `ts` is a valid, writable timespec; the call writes only into it.
        let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
        (rc == 0).then_some(ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9)
    }
    #[cfg(not(unix))]
    {
        None
    }
}

/// The `p`-quantile (`0 < p <= 1`) of `sorted` (ascending) by nearest rank; `None` if empty.
pub fn quantile(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let rank = (p * sorted.len() as f64).ceil() as usize;
    Some(sorted[rank.clamp(1, sorted.len()) - 1])
}

/// p50, p99, p99.9 and the maximum of `values` \[same unit\], sorting them in place.
pub fn percentiles(values: &mut [f64]) -> [Option<f64>; 4] {
    values.sort_by(f64::total_cmp);
    [
        quantile(values, 0.5),
        quantile(values, 0.99),
        quantile(values, 0.999),
        values.last().copied(),
    ]
}

/// What the real-time setup obtained, in words for `summary.json`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RealtimeSetup {
    /// `"priority N"`, `"not requested"`, or `"refused: <reason>"`.
    pub sched_fifo: String,
    /// `"locked"`, `"not requested"`, or `"refused: <reason>"`.
    pub mlockall: String,
}

/// Ask for `SCHED_FIFO` at `priority` (1-99) for the calling thread and lock the process's
/// memory, each where permitted; what was refused is said, and the run goes on without it
/// (time-sharing, and pages that may fault: both show in the timing the summary reports).
pub fn realtime_setup(fifo_priority: Option<i32>, lock_memory: bool) -> RealtimeSetup {
    let mut setup = RealtimeSetup {
        sched_fifo: "not requested".into(),
        mlockall: "not requested".into(),
    };
    #[cfg(target_os = "linux")]
    {
        let last_error = || std::io::Error::last_os_error().to_string();
        // A timer slack of 1 ns: a sleep ends when asked, not up to 50 us later.
        // SAFETY: PR_SET_TIMERSLACK takes one integer argument and touches no memory of ours.
        unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong) };
        if let Some(p) = fifo_priority {
            let param = libc::sched_param { sched_priority: p };
            // SAFETY: `param` is a valid sched_param; pid 0 is the calling thread.
            let rc = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
            setup.sched_fifo = if rc == 0 {
                format!("priority {p}")
            } else {
                format!("refused: {}", last_error())
            };
        }
        if lock_memory {
            // SAFETY: mlockall takes flags only.
            let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
            setup.mlockall = if rc == 0 {
                "locked".into()
            } else {
                format!("refused: {}", last_error())
            };
        }
    }
    #[cfg(not(target_os = "linux"))]
    {
        if fifo_priority.is_some() {
            setup.sched_fifo = "refused: not Linux".into();
        }
        if lock_memory {
            setup.mlockall = "refused: not Linux".into();
        }
    }
    setup
}

/// Back to time-sharing (`SCHED_OTHER`) and unlocked memory after a real-time run, for the
/// plots and the files; a no-op where nothing was obtained.
pub fn realtime_teardown() {
    #[cfg(target_os = "linux")]
    {
        let param = libc::sched_param { sched_priority: 0 };
        // SAFETY: as in `realtime_setup`; both calls fail harmlessly if nothing was set.
        unsafe {
            libc::sched_setscheduler(0, libc::SCHED_OTHER, &param);
            libc::munlockall();
        }
    }
}

/// The last stretch of a wait spent spinning on the clock rather than asleep \[s\]: a sleep
/// ends late by the scheduler's wake-up latency (tens of microseconds on a stock kernel).
pub const SPIN_S: f64 = 50e-6;

/// Sleep until `SPIN_S` before `deadline`, then spin to it; returns at or after `deadline`.
/// `poll` runs at every turn, with the time left; it returns `true` when it has waited itself
/// (a receive that blocks until a datagram or the time it was given), and the turn then does
/// not sleep.
pub fn wait_until(deadline: Instant, mut poll: impl FnMut(Duration) -> bool) {
    let spin = Duration::from_secs_f64(SPIN_S);
    loop {
        let now = Instant::now();
        if now >= deadline {
            return;
        }
        let left = deadline - now;
        if poll(left) {
            continue;
        }
        if left > spin {
            std::thread::sleep((left - spin).min(spin));
        } else {
            std::hint::spin_loop();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_quantiles() {
        let mut v: Vec<f64> = (1..=1000).rev().map(f64::from).collect();
        let [p50, p99, p999, max] = percentiles(&mut v);
        assert_eq!(p50, Some(500.0));
        assert_eq!(p99, Some(990.0));
        assert_eq!(p999, Some(999.0));
        assert_eq!(max, Some(1000.0));
        assert_eq!(percentiles(&mut []), [None; 4]);
        assert_eq!(quantile(&[3.0], 0.999), Some(3.0));
    }

    #[test]
    fn thread_cpu_time_advances_with_work() {
        let Some(a) = thread_cpu_s() else { return };
        let mut x = 0u64;
        for i in 0..3_000_000u64 {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(i);
        }
        std::hint::black_box(x);
        let b = thread_cpu_s().unwrap_or(a);
        assert!(b > a, "{a} -> {b}");
    }

    #[test]
    fn wait_returns_at_or_after_the_deadline() {
        let t0 = Instant::now();
        let deadline = t0 + Duration::from_micros(300);
        let mut polls = 0;
        wait_until(deadline, |_| {
            polls += 1;
            false
        });
        assert!(Instant::now() >= deadline);
        assert!(polls >= 1);
    }
}
