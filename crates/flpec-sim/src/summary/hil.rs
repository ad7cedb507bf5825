//! The `hil` block of `summary.json`.

use serde::Serialize;

/// What the link did over a served run (`summary.json` key `hil`). Counts are datagrams or
/// sample instants; times are in microseconds, named with their unit. Percentiles are by
/// nearest rank over the run's samples (`null` when nothing was measured).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct HilSummary {
    /// `"lockstep"` or `"realtime"`.
    pub mode: String,
    /// The controller's address (where the hello came from).
    pub peer: String,
    /// The sample rate \[Hz\] (`sensors.sample_rate_hz`).
    pub sample_rate_hz: f64,
    /// Sample datagrams sent (one per sample instant reached).
    pub samples_sent: u64,
    /// Samples sent again while waiting (lockstep: every 100 ms without an answer).
    pub samples_resent: u64,
    /// Valid commands received from the controller, answering a sample sent and newer than
    /// every earlier one (hellos, duplicates and the dropped not counted).
    pub commands_received: u64,
    /// Commands applied to the plant.
    pub commands_applied: u64,
    /// (Real time) commands that arrived after their deadline, the instant after the sample
    /// they answer; each was applied from the next instant unless a newer one came first.
    pub late: u64,
    /// (Real time) sample instants `k >= 1` at which the command answering `k - 1` had not
    /// arrived: the previous command was held.
    pub missing: u64,
    /// Datagrams of the wrong length, magic or version, or with a bad boolean or padding.
    pub dropped_malformed: u64,
    /// Commands answering a sample not sent yet.
    pub dropped_unsent_seq: u64,
    /// Commands older than (or a duplicate of) one already received: dropped.
    pub out_of_order: u64,
    /// Datagrams from an address other than the controller's.
    pub dropped_foreign: u64,
    /// Hellos after the first.
    pub hellos_repeated: u64,
    /// (Real time) sample instants the plant itself reached after their time on the
    /// schedule `t0 + k dt`: its own compute (or the operating system) was too slow, whatever
    /// the controller did.
    pub deadline_misses: u64,
    /// The plant's compute per sample (from handing one sample over to being ready with the
    /// next: integration, sensors, trace rows), the thread's CPU time
    /// (`CLOCK_THREAD_CPUTIME_ID`), median \[us\].
    pub plant_cpu_p50_us: Option<f64>,
    /// See `plant_cpu_p50_us`, 99th percentile \[us\].
    pub plant_cpu_p99_us: Option<f64>,
    /// See `plant_cpu_p50_us`, 99.9th percentile \[us\].
    pub plant_cpu_p999_us: Option<f64>,
    /// See `plant_cpu_p50_us`, maximum \[us\].
    pub plant_cpu_max_us: Option<f64>,
    /// The same interval on the monotonic clock (wall time: includes the time the operating
    /// system gave the core to another thread), median \[us\].
    pub plant_wall_p50_us: Option<f64>,
    /// See `plant_wall_p50_us`, 99th percentile \[us\].
    pub plant_wall_p99_us: Option<f64>,
    /// See `plant_wall_p50_us`, 99.9th percentile \[us\].
    pub plant_wall_p999_us: Option<f64>,
    /// See `plant_wall_p50_us`, maximum \[us\].
    pub plant_wall_max_us: Option<f64>,
    /// (Real time) when each sample left against its time on the schedule, median \[us\].
    pub send_lateness_p50_us: Option<f64>,
    /// See `send_lateness_p50_us`, 99th percentile \[us\].
    pub send_lateness_p99_us: Option<f64>,
    /// See `send_lateness_p50_us`, 99.9th percentile \[us\].
    pub send_lateness_p999_us: Option<f64>,
    /// See `send_lateness_p50_us`, maximum \[us\].
    pub send_lateness_max_us: Option<f64>,
    /// From a sample's sending to the receipt of the command answering it, median \[us\]
    /// (receipts are stamped when the plant reads them: while it waits, as they arrive).
    pub round_trip_p50_us: Option<f64>,
    /// See `round_trip_p50_us`, 99th percentile \[us\].
    pub round_trip_p99_us: Option<f64>,
    /// See `round_trip_p50_us`, maximum \[us\].
    pub round_trip_max_us: Option<f64>,
    /// Samples sent per second of wall time over the run \[1/s\] (lockstep: its throughput).
    pub samples_per_s: f64,
    /// The scheduling policy obtained: `"priority N"` (`SCHED_FIFO`), `"not requested"`, or
    /// `"refused: ..."` (then time-sharing).
    pub sched_fifo: String,
    /// `"locked"` (`mlockall`), `"not requested"` or `"refused: ..."`.
    pub mlockall: String,
    /// Why the link stopped the run early, if it did.
    pub stopped: Option<String>,
}
