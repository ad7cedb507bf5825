//! Messages a user meets first (issue 24), through the binary: what is missing is named, the
//! built-in list is whole, `--help` says each default once, and `--jobs` beyond what can be
//! used is capped with a warning.

mod common;
use common::{flpec, fresh_dir};

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn missing_arguments_are_named() {
    let o = flpec(&["run"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("not provided: <SCENARIO>"),
        "{}",
        stderr(&o)
    );
    let o = flpec(&[
        "optimize",
        "closed-loop",
        "--vary",
        "piston.mass_kg=0.2:1.5",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("not provided: --maximize"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        stderr(&o).trim().lines().count(),
        1,
        "one line: {}",
        stderr(&o)
    );
}

#[test]
fn an_unreadable_scenario_lists_every_built_in() {
    let o = flpec(&["run", "nosuch.toml"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    for (name, _) in flpec_sim::scenario::BUILT_IN {
        assert!(e.contains(name), "{name} missing from: {e}");
    }
}

#[test]
fn help_gives_each_default_once_and_plain_metavars() {
    for cmd in ["sweep", "optimize"] {
        let o = flpec(&[cmd, "--help"]);
        let h = String::from_utf8_lossy(&o.stdout);
        let jobs = h.lines().find(|l| l.contains("--jobs")).unwrap();
        assert_eq!(jobs.matches("[default").count(), 1, "{jobs}");
        assert!(!h.contains(">=X>"), "{h}");
    }
}

#[test]
fn more_jobs_than_runs_or_cores_are_capped_with_a_warning() {
    let d = fresh_dir("messages", "jobs", false);
    let o = flpec(&[
        "sweep",
        "closed-loop",
        "--vary",
        "piston.mass_kg=0.2:0.4",
        "--design",
        "grid:2",
        "--set",
        "simulation.t_end_s=0.02",
        "--jobs",
        "100000",
        "--no-plots",
        "--quiet",
        "--out",
        &d.to_string_lossy(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: --jobs 100000: using"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn an_unusable_out_is_a_usage_error_for_every_command() {
    let d = fresh_dir("messages", "out-file", true);
    let file = d.join("a-file");
    std::fs::write(&file, "not a folder").unwrap();
    let f = file.to_string_lossy().into_owned();
    let vary = ["--vary", "piston.mass_kg=0.2:0.4"];
    let cases: Vec<Vec<&str>> = vec![
        vec!["run", "closed-loop", "--no-plots", "--out", &f],
        [
            &["sweep", "closed-loop"][..],
            &vary,
            &["--design", "grid:2", "--out", &f],
        ]
        .concat(),
        [
            &["optimize", "closed-loop"][..],
            &vary,
            &["--maximize", "air_delivered_kg", "--out", &f],
        ]
        .concat(),
    ];
    for args in cases {
        let o = flpec(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("exists and is not a folder"),
            "{args:?}: {}",
            stderr(&o)
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}
