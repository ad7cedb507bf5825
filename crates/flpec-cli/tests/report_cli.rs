//! `flpec report` and `flpec run --report` from the command line (issue 26): the file is
//! written, self-contained, records the scenario and its overrides; a folder that is no
//! run, study or fit is refused with exit status 2 and a message naming it. What the page
//! does in a browser is checked by `crates/flpec-report/browser/check_reports.py`
//! (`.ci/report.sh`).

use std::path::Path;
use std::process::Output;

mod common;
use common::{flpec, fresh_dir};

fn refused(out: &Output, words: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    for w in words {
        assert!(stderr.contains(w), "message does not say {w:?}: {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn run_with_report_writes_one_self_contained_file_and_the_scenario() {
    let d = fresh_dir("report-cli", "run", false);
    let out = flpec(&[
        "run",
        "closed-loop",
        "--set",
        "simulation.t_end_s=0.06",
        "--out",
        s(&d),
        "--no-plots",
        "--report",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("report.html") && stdout.contains(" MB)"),
        "{stdout}"
    );
    let scenario = std::fs::read_to_string(d.join("scenario.toml")).unwrap();
    assert!(scenario.starts_with("# flpec run closed-loop\n# --set simulation.t_end_s=0.06\n"));
    assert!(scenario.contains("t_end_s = 0.06"), "{scenario}");
    let html = std::fs::read_to_string(d.join("report.html")).unwrap();
    for external in ["http://", "https://", "src=\"//", "href=\"//"] {
        assert!(!html.contains(external), "{external} in the report");
    }
    assert!(html.contains("simulation.t_end_s=0.06"));
    assert!(html.contains("\"complete\":true"));

    // `flpec report` rewrites it elsewhere from the folder alone.
    let other = d.join("again.html");
    let out = flpec(&["report", s(&d), "--out", s(&other), "--quiet"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout.is_empty());
    let again = std::fs::read_to_string(&other).unwrap();
    assert!(
        again.contains("simulation.t_end_s=0.06"),
        "scenario.toml read back"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn folders_that_are_no_run_study_or_fit_are_refused() {
    let d = fresh_dir("report-cli", "bad", true);
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    refused(
        &flpec(&["report", s(&empty)]),
        &["empty", "not a run, study or fit folder", "an empty folder"],
    );
    let notes = d.join("notes");
    std::fs::create_dir_all(&notes).unwrap();
    std::fs::write(notes.join("readme.txt"), "x").unwrap();
    refused(&flpec(&["report", s(&notes)]), &["readme.txt"]);
    refused(
        &flpec(&["report", s(&d.join("nowhere"))]),
        &["nowhere", "no such folder"],
    );

    // A trace that is not flpec's.
    let run = d.join("run");
    std::fs::create_dir_all(&run).unwrap();
    std::fs::write(run.join("trace.csv"), "time,pc_pa\n0,1\n").unwrap();
    refused(
        &flpec(&["report", s(&run)]),
        &["trace.csv", "\"time\"", "t_s"],
    );

    // A study cannot be overlaid on a run.
    let study = d.join("study");
    std::fs::create_dir_all(&study).unwrap();
    std::fs::write(study.join("results.csv"), "index\n0\n").unwrap();
    std::fs::write(study.join("study.json"), "{}").unwrap();
    std::fs::write(run.join("trace.csv"), "t_s,pc_pa\n0,1\n").unwrap();
    refused(
        &flpec(&["report", s(&run), s(&study)]),
        &["only two run folders can be overlaid", "study"],
    );
    let _ = std::fs::remove_dir_all(&d);
}
