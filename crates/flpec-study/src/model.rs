//! What a study evaluates: a [`Model`] maps the varied values of one design point to metrics.
//! The engine is one ([`crate::EngineModel`]); a test function is another.

pub use crate::result::Status;

/// One design point handed to a model.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Run index (row of `results.csv`).
    pub index: usize,
    /// One value per varied key, in the study's order (for a drawn list: its probability).
    pub values: Vec<f64>,
    /// One entry per varied key: the drawn list for list-valued keys, `None` otherwise.
    pub lists: Vec<Option<Vec<u32>>>,
    /// The run's seed, derived from the study seed and the index.
    pub seed: u64,
}

/// What one evaluation gave.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// How it ended.
    pub status: Status,
    /// Why it failed or stopped early.
    pub message: String,
    /// Short warning tags (`no_pumping`, `valve_never_lifted`, ...).
    pub warnings: Vec<String>,
    /// One value per [`Model::metrics`] entry; `None` where undefined.
    pub metrics: Vec<Option<f64>>,
    /// Wall time of the evaluation \[s\] (the only field that differs between identical runs).
    pub wall_time_s: f64,
}

impl Evaluation {
    /// A successful evaluation.
    pub fn ok(metrics: Vec<Option<f64>>) -> Evaluation {
        Evaluation {
            status: Status::Ok,
            message: String::new(),
            warnings: Vec::new(),
            metrics,
            wall_time_s: 0.0,
        }
    }
    /// A failed evaluation with no metrics.
    pub fn failed(n_metrics: usize, message: impl Into<String>) -> Evaluation {
        Evaluation {
            status: Status::Failed,
            message: message.into(),
            warnings: Vec::new(),
            metrics: vec![None; n_metrics],
            wall_time_s: 0.0,
        }
    }
}

/// Something a study can evaluate at a design point. Must be callable from several threads.
pub trait Model: Sync {
    /// Names of the metrics [`evaluate`](Self::evaluate) returns, in order.
    fn metrics(&self) -> &[String];
    /// Evaluate one point. Never panics on purpose; a panic is caught and recorded as a
    /// failed row.
    fn evaluate(&self, point: &Point) -> Evaluation;
}
