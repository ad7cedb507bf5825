//! What a study computed: the rows of a sweep, their statistics and sensitivity indices, and
//! the evaluations of an optimisation. Plain data, no behaviour beyond small derived facts.
//!
//! This module is the study's leaf: it imports none of the crate's other modules, so the
//! computing modules ([`crate::run`], [`crate::optimize`](mod@crate::optimize), [`crate::stats`],
//! [`crate::sensitivity`]) produce these types and the writing layer ([`crate::write`])
//! reads them without either knowing the other.

use serde::Serialize;

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Ran to the end.
    Ok,
    /// Stopped before the end time (the metrics cover the part that ran).
    Incomplete,
    /// Could not run at all (the point's values were refused, or the run panicked).
    Failed,
}

impl Status {
    /// The `results.csv` spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Incomplete => "incomplete",
            Status::Failed => "failed",
        }
    }
    /// Parse the `results.csv` spelling.
    pub fn parse(s: &str) -> Option<Status> {
        match s {
            "ok" => Some(Status::Ok),
            "incomplete" => Some(Status::Incomplete),
            "failed" => Some(Status::Failed),
            _ => None,
        }
    }
}

/// One run of a sweep: one row of `results.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Run index (0-based; the row order).
    pub index: usize,
    /// Saltelli block (`A`, `B`, `AB1`..) or empty.
    pub block: String,
    /// One value per varied key (for a drawn list: its probability).
    pub values: Vec<f64>,
    /// Drawn lists, per varied key.
    pub lists: Vec<Option<Vec<u32>>>,
    /// How the run ended.
    pub status: Status,
    /// Warning tags.
    pub warnings: Vec<String>,
    /// Metric values in the model's order.
    pub metrics: Vec<Option<f64>>,
    /// Wall time of the run \[s\].
    pub wall_time_s: f64,
    /// Why it failed or stopped early.
    pub message: String,
}

/// Where a sweep stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Rows finished, the resumed ones included.
    pub done: usize,
    /// Of them, rows whose status is not `ok`.
    pub failed: usize,
    /// Rows planned.
    pub total: usize,
    /// Rows taken from an earlier, interrupted run of the study.
    pub resumed: usize,
}

/// Statistics of one metric over the rows where it is defined and the run is `ok`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MetricStats {
    /// Metric name.
    pub metric: String,
    /// Rows that count.
    pub count: usize,
    /// Mean.
    pub mean: Option<f64>,
    /// Sample standard deviation.
    pub std: Option<f64>,
    /// Smallest value.
    pub min: Option<f64>,
    /// 5th percentile (linear interpolation between order statistics).
    pub p05: Option<f64>,
    /// Median.
    pub median: Option<f64>,
    /// 95th percentile.
    pub p95: Option<f64>,
    /// Largest value.
    pub max: Option<f64>,
}

/// First- and total-order Sobol indices of one output, per input.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Indices {
    /// `S_i`.
    pub first: Vec<f64>,
    /// `ST_i`.
    pub total: Vec<f64>,
    /// Bootstrap 95 % half-width of `S_i`.
    pub first_ci95: Vec<f64>,
    /// Bootstrap 95 % half-width of `ST_i`.
    pub total_ci95: Vec<f64>,
}

/// The Sobol indices of one metric, with the keys they belong to.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MetricIndices {
    /// Metric name.
    pub metric: String,
    /// Varied keys (the design's dimensions), in order.
    pub keys: Vec<String>,
    /// Base points used.
    pub base_points: usize,
    /// The indices; `None` when the metric has no variance or too few base points.
    #[serde(flatten)]
    pub indices: Option<Indices>,
}

/// What a sweep computed. The study it ran is the caller's; the files are the writing
/// layer's ([`crate::write`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SweepResult {
    /// Metric names, the columns of `Row::metrics`.
    pub metric_names: Vec<String>,
    /// Finished rows in run-index order (all of them unless interrupted).
    pub rows: Vec<Row>,
    /// Rows planned.
    pub planned: usize,
    /// Rows taken from an earlier run (`--resume`).
    pub resumed: usize,
    /// Cancelled before every row was run.
    pub interrupted: bool,
    /// Summary statistics per metric over the `ok` rows.
    pub stats: Vec<MetricStats>,
    /// Sobol indices per metric (Saltelli designs with sensitivity).
    pub sensitivity: Vec<MetricIndices>,
    /// Wall time of the whole study \[s\].
    pub wall_time_s: f64,
}

/// One evaluation of an optimisation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Evaluated {
    /// Start it belongs to (`None`: the base point).
    pub start: Option<usize>,
    /// Evaluation number within its start, from 0.
    pub evaluation: usize,
    /// Key values.
    pub values: Vec<f64>,
    /// How the run ended.
    pub status: Status,
    /// The optimised metric.
    pub objective: Option<f64>,
    /// Sum of relative constraint violations (0: feasible).
    pub violation: f64,
    /// What the simplex minimised.
    pub cost: f64,
    /// Every metric of the model.
    pub metrics: Vec<Option<f64>>,
}

impl Evaluated {
    /// Ran to the end, has the metric and meets every constraint.
    pub fn feasible(&self) -> bool {
        self.status == Status::Ok && self.objective.is_some() && self.violation == 0.0
    }
}

/// How one start of an optimisation ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StartReport {
    /// Start index.
    pub start: usize,
    /// Its first point.
    pub from: Vec<f64>,
    /// Evaluations spent.
    pub evaluations: usize,
    /// Why it stopped.
    pub termination: String,
    /// Its best evaluation.
    pub best: Option<Evaluated>,
}

/// What an optimisation found. The problem it solved is the caller's.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OptimizeResult {
    /// Metric names of [`Evaluated::metrics`].
    pub metric_names: Vec<String>,
    /// The base point.
    pub base: Evaluated,
    /// The best feasible evaluation (or the least bad one when none is feasible).
    pub best: Evaluated,
    /// Every evaluation, by start then evaluation number.
    pub history: Vec<Evaluated>,
    /// Per start.
    pub starts: Vec<StartReport>,
    /// Cancelled before the budget was spent.
    pub interrupted: bool,
}

impl OptimizeResult {
    /// `best - base` of the metric, when both have it.
    pub fn improvement(&self) -> Option<f64> {
        Some(self.best.objective? - self.base.objective?)
    }
}
