//! A run's figures are handed to `run_to_dir` as an `output::Figures`: it sees the finished
//! run's trace and summary, what it writes is reported, and when it fails the folder's summary
//! says so. flpec-sim draws none itself; these writers draw nothing either.

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use flpec_sim::output::{run_to_dir, Figures};
use flpec_sim::record::Columns;
use flpec_sim::{Scenario, SimError, Summary};

fn temp_dir(tag: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let dir = std::env::temp_dir().join(format!(
        "flpec-figures-{tag}-{}-{nanos}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// What one call was handed.
struct Call {
    scenario: String,
    complete: bool,
    names: Vec<String>,
    rows: usize,
    dir: PathBuf,
}

/// Writes one text file per call and keeps what it was handed.
#[derive(Default)]
struct Seen {
    calls: RefCell<Vec<Call>>,
}

impl Figures for Seen {
    fn write(
        &self,
        scenario: &Scenario,
        summary: &Summary,
        trace: &Columns,
        dir: &Path,
    ) -> Result<Vec<PathBuf>, Box<dyn std::error::Error + Send + Sync>> {
        self.calls.borrow_mut().push(Call {
            scenario: scenario.name.clone(),
            complete: summary.complete,
            names: trace.names.clone(),
            rows: trace.rows(),
            dir: dir.to_path_buf(),
        });
        std::fs::create_dir_all(dir)?;
        let file = dir.join("seen.txt");
        std::fs::write(&file, format!("{} rows\n", trace.rows()))?;
        Ok(vec![file])
    }
}

struct NoInk;

impl Figures for NoInk {
    fn write(
        &self,
        _: &Scenario,
        _: &Summary,
        _: &Columns,
        _: &Path,
    ) -> Result<Vec<PathBuf>, Box<dyn std::error::Error + Send + Sync>> {
        Err("no ink".into())
    }
}

#[test]
fn figures_see_the_whole_trace_and_the_finished_summary() {
    let scenario = Scenario::load("injection", &[]).unwrap();
    let dir = temp_dir("seen");
    let seen = Seen::default();
    let files = run_to_dir(&scenario, &dir, Some(&seen), &mut []).unwrap();
    let calls = seen.calls.borrow();
    assert_eq!(calls.len(), 1);
    let call = &calls[0];
    assert_eq!(call.scenario, scenario.name);
    assert!(call.complete && files.summary.complete);
    assert_eq!(call.dir, dir.join("plots"));
    assert_eq!(files.plots, vec![dir.join("plots/seen.txt")]);
    // The trace handed over is trace.csv's: the same header and one row per line.
    let csv = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next().unwrap(), call.names.join(","));
    assert_eq!(lines.count(), call.rows);
    assert!(call.rows > 100, "{} rows", call.rows);
}

#[test]
fn a_failing_figure_writer_leaves_an_incomplete_summary_that_says_why() {
    let scenario = Scenario::load("injection", &[]).unwrap();
    let dir = temp_dir("no-ink");
    let err = match run_to_dir(&scenario, &dir, Some(&NoInk), &mut []) {
        Err(e) => e,
        Ok(_) => panic!("a failed figure writer must fail the run's folder"),
    };
    assert!(matches!(err, SimError::Io(_)), "{err:?}");
    assert!(err.to_string().contains("writing plots: no ink"), "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["complete"], false);
    assert_eq!(summary["failure"], "writing plots: no ink");
}

#[test]
fn without_figures_no_plots_folder_is_written() {
    let scenario = Scenario::load("injection", &[]).unwrap();
    let dir = temp_dir("none");
    // A plots/ folder of an earlier run is removed, and none is written again.
    std::fs::create_dir_all(dir.join("plots")).unwrap();
    let files = run_to_dir(&scenario, &dir, None, &mut []).unwrap();
    assert!(files.plots.is_empty());
    assert!(!dir.join("plots").exists());
    assert!(files.summary.complete);
}
