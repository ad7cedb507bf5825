//! The sweep machinery on plain functions: thread independence, failures, cancel and resume,
//! bad studies.

mod common;

use std::sync::atomic::{AtomicBool, Ordering};

use flpec_study::{sweep, sweep_into, Folder, Overrides, RunOptions, Status, Study};

fn study(varies: &[&str], design: &str) -> Study {
    let o = Overrides {
        scenario: Some("none".into()),
        varies: varies.iter().map(|s| s.to_string()).collect(),
        design: Some(design.into()),
        seed: Some(7),
        ..Overrides::default()
    };
    Study::resolve(None, &o).unwrap()
}

/// Fails where a + b > 1.5, panics at exactly a = 0.
fn f(x: &[f64]) -> Option<f64> {
    assert!(x[0] != 0.0, "a is zero");
    (x[0] + x[1] <= 1.5).then(|| x[0] * x[0] - x[1])
}

/// The folder `dir`, without plots.
fn no_plots(dir: &std::path::Path) -> Folder {
    Folder {
        plots: false,
        ..Folder::new(dir)
    }
}

/// The folder `dir` resumed, without plots.
fn resumed(dir: &std::path::Path) -> Folder {
    Folder {
        resume: true,
        ..no_plots(dir)
    }
}

fn results(dir: &std::path::Path) -> String {
    std::fs::read_to_string(dir.join("results.csv")).unwrap()
}

#[test]
fn every_design_gives_the_same_rows_on_one_and_two_threads() {
    for design in ["grid:7", "lhs:40", "sobol:40", "mc:40"] {
        let s = study(&["a=0.05:1", "b=0.1:1:log"], design);
        let m = common::model(f);
        let (d1, d2) = (
            common::temp_dir(&format!("j1-{design}")),
            common::temp_dir(&format!("j2-{design}")),
        );
        for (dir, jobs) in [(&d1, 1), (&d2, 2)] {
            let o = RunOptions {
                jobs,
                ..RunOptions::default()
            };
            sweep_into(&s, &m, &o, &no_plots(dir)).unwrap();
        }
        // The test model reports no wall time, so the files are identical byte for byte.
        assert_eq!(results(&d1), results(&d2), "{design}");
        let text = results(&d1);
        assert!(
            text.starts_with("index,a,b,status,warnings,y,wall_time_s,message\n"),
            "{text}"
        );
    }
}

#[test]
fn failures_and_panics_are_rows_not_errors() {
    let s = study(&["a=0:1", "b=0:1"], "grid:3");
    let r = sweep(&s, &common::model(f), &RunOptions::default()).unwrap();
    assert_eq!(r.rows.len(), 9);
    let failed: Vec<usize> = r
        .rows
        .iter()
        .filter(|x| x.status == Status::Failed)
        .map(|x| x.index)
        .collect();
    // a = 0 panics (rows 0, 1, 2); a = 1 with b = 1 fails (row 8).
    assert_eq!(failed, vec![0, 1, 2, 8]);
    assert!(r.rows[0].message.contains("panicked: a is zero"));
    assert_eq!(r.rows[4].metrics[0], Some(0.25 - 0.5));
}

#[test]
fn cancel_keeps_finished_rows_and_resume_completes_them_identically() {
    let s = study(&["a=0.1:1", "b=0:1"], "grid:6");
    let m = common::model(f);
    let whole = common::temp_dir("whole");
    sweep_into(&s, &m, &RunOptions::default(), &no_plots(&whole)).unwrap();
    let part = common::temp_dir("part");
    let cancel = AtomicBool::new(false);
    let stop_after = |p: &flpec_study::Progress| {
        if p.done >= 10 {
            cancel.store(true, Ordering::Relaxed);
        }
    };
    let o = RunOptions {
        jobs: 2,
        cancel: Some(&cancel),
        progress: Some(&stop_after),
    };
    let r = sweep_into(&s, &m, &o, &no_plots(&part)).unwrap().result;
    assert!(
        r.interrupted && r.rows.len() >= 10 && r.rows.len() < 36,
        "{} rows",
        r.rows.len()
    );
    assert_eq!(results(&part).lines().count(), r.rows.len() + 1);
    // A line cut short by a kill is dropped and run again.
    let mut text = results(&part);
    text.push_str("35,1.0,1.0,o");
    std::fs::write(part.join("results.csv"), text).unwrap();
    let o = RunOptions {
        jobs: 2,
        ..RunOptions::default()
    };
    let r2 = sweep_into(&s, &m, &o, &resumed(&part)).unwrap().result;
    assert!(!r2.interrupted);
    assert_eq!(r2.resumed, r.rows.len());
    assert_eq!(results(&part), results(&whole));
    // Resuming into the folder of another study is refused.
    let other = study(&["a=0.1:1", "b=0:2"], "grid:6");
    let e = sweep_into(&other, &m, &RunOptions::default(), &resumed(&part))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("different study"), "{e}");
}

#[test]
fn bad_studies_name_what_is_wrong() {
    let bad = |varies: &[&str], design: &str, sensitivity: bool| {
        let o = Overrides {
            scenario: Some("none".into()),
            varies: varies.iter().map(|s| s.to_string()).collect(),
            design: Some(design.into()),
            sensitivity,
            ..Overrides::default()
        };
        Study::resolve(None, &o).unwrap_err().to_string()
    };
    assert!(bad(&["a=1:1"], "grid:3", false).contains("empty range"));
    assert!(bad(&["a=2:1"], "grid:3", false).contains("inverted range"));
    assert!(bad(&["a=0:1", "b=0:1", "c=0:1"], "sobol:40", true)
        .contains("need at least 16 x (d + 2) = 80 samples"));
    assert!(bad(&["a=0:1"], "grid:1", false).contains("at least 2 points"));
    assert!(bad(&[], "grid:3", false).contains("no varied key"));
    assert!(bad(&["a=0:1", "a=0:2"], "grid:3", false).contains("varied twice"));
    // A constraint on a metric the model does not have.
    let mut s = study(&["a=0:1"], "grid:3");
    s.constraints = vec![flpec_study::Constraint::parse("nope>=1").unwrap()];
    let e = sweep(&s, &common::model(f), &RunOptions::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("unknown metric `nope`"), "{e}");
}

#[test]
fn a_study_file_reads_every_distribution() {
    let dir = common::temp_dir("file");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("study.toml");
    std::fs::write(
        &path,
        r#"
scenario = "closed-loop"
design = "mc:50"
seed = 4
[[vary]]
key = "a"
range = [1, 10]
scale = "log"
[[vary]]
key = "b"
distribution = "normal"
mean = 5
std = 0.5
[[vary]]
key = "c"
distribution = "lognormal"
median = 2
sigma_log = 0.1
[[vary]]
key = "faults.misfire_sparks"
misfire_probability = 0.25
sparks = 40
"#,
    )
    .unwrap();
    let s = Study::from_file(&path).unwrap();
    assert_eq!(s.dimensions(), 3);
    let points = flpec_study::run::points(&s);
    assert_eq!(points.len(), 50);
    let mean_b = points.iter().map(|(p, _)| p.values[1]).sum::<f64>() / 50.0;
    assert!((mean_b - 5.0).abs() < 0.3, "{mean_b}");
    assert!(points
        .iter()
        .all(|(p, _)| (1.0..=10.0).contains(&p.values[0]) && p.values[2] > 0.0));
    // About a quarter of 40 sparks misfire in each run, drawn from the run's own seed.
    let drawn: usize = points
        .iter()
        .map(|(p, _)| p.lists[3].as_ref().unwrap().len())
        .sum();
    assert!((drawn as f64 / 50.0 - 10.0).abs() < 2.0, "{drawn}");
    assert_ne!(points[0].0.lists[3], points[1].0.lists[3]);
    // An unknown key in the file is named.
    std::fs::write(&path, "scenario = \"closed-loop\"\ndesing = \"grid:3\"\n").unwrap();
    let e = Study::from_file(&path).unwrap_err().to_string();
    assert!(e.contains("desing"), "{e}");
}

/// Collects the rows an observer is handed; fails at the `fail_at`-th row.
struct Collect {
    rows: std::sync::Mutex<Vec<flpec_study::Row>>,
    fail_at: usize,
}

impl flpec_study::SweepObserver for Collect {
    fn row(
        &self,
        row: &flpec_study::Row,
        progress: &flpec_study::Progress,
    ) -> Result<(), flpec_study::StudyError> {
        let mut rows = self.rows.lock().unwrap();
        rows.push(row.clone());
        assert_eq!(progress.done, rows.len() + progress.resumed);
        if rows.len() == self.fail_at {
            return Err(flpec_study::StudyError::bad("disk full"));
        }
        Ok(())
    }
}

#[test]
fn the_observer_sees_every_new_row_once_and_its_error_stops_the_study() {
    let s = study(&["a=0.1:1", "b=0:1"], "grid:4");
    let m = common::model(f);
    let whole = sweep(&s, &m, &RunOptions::default()).unwrap();
    // Rows 0..5 kept from an earlier run (one of them twice, one outside the plan): the
    // observer sees the other 11, and the result is the whole study's.
    let mut kept: Vec<flpec_study::Row> = whole.rows[..5].to_vec();
    kept.push(whole.rows[2].clone());
    let mut stray = whole.rows[0].clone();
    stray.index = 99;
    kept.push(stray);
    let seen = Collect {
        rows: Default::default(),
        fail_at: usize::MAX,
    };
    let o = RunOptions {
        jobs: 2,
        ..RunOptions::default()
    };
    let r = flpec_study::sweep_from(&s, &m, &o, kept, &seen).unwrap();
    assert_eq!(r.resumed, 5);
    assert_eq!(r.rows, whole.rows);
    let mut seen = seen.rows.into_inner().unwrap();
    seen.sort_by_key(|row| row.index);
    assert_eq!(seen, whole.rows[5..].to_vec());
    // An observer that fails (a full disk) stops the study with its error.
    let failing = Collect {
        rows: Default::default(),
        fail_at: 3,
    };
    let o = RunOptions {
        jobs: 1,
        ..RunOptions::default()
    };
    let e = flpec_study::sweep_from(&s, &m, &o, Vec::new(), &failing)
        .err()
        .unwrap()
        .to_string();
    assert_eq!(e, "disk full");
    assert_eq!(failing.rows.into_inner().unwrap().len(), 3);
}
