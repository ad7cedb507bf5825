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

/// A file flpec writes runs without warnings (issue 24): `flpec params` lists every section
/// with its defaults, and a section that changes nothing is not "ignored"; one that does is.
#[test]
fn a_file_flpec_wrote_runs_without_warnings() {
    let d = fresh_dir("messages", "params", true);
    for sc in ["closed-loop", "air-supply", "injection"] {
        let o = flpec(&["params", sc]);
        assert!(o.status.success());
        let file = d.join(format!("{sc}.toml"));
        std::fs::write(&file, &o.stdout).unwrap();
        let out = d.join(format!("out-{sc}"));
        let r = flpec(&[
            "run",
            &file.to_string_lossy(),
            "--no-plots",
            "--quiet",
            "--out",
            &out.to_string_lossy(),
        ]);
        assert!(r.status.success(), "{sc}: {}", stderr(&r));
        assert!(!stderr(&r).contains("warning"), "{sc}: {}", stderr(&r));
    }
    let r = flpec(&[
        "run",
        "closed-loop",
        "--no-plots",
        "--quiet",
        "--set",
        "simulation.t_end_s=0.05",
        "--set",
        "schedule.spark_s=0.02",
        "--out",
        &d.join("out-spark").to_string_lossy(),
    ]);
    assert!(
        stderr(&r).contains("[schedule] is ignored"),
        "{}",
        stderr(&r)
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn optimize_refuses_a_key_varied_twice_as_sweep_does() {
    for cmd in ["optimize", "sweep"] {
        let mut args = vec![
            cmd,
            "closed-loop",
            "--vary",
            "piston.mass_kg=0.2:1.5",
            "--vary",
            "piston.mass_kg=0.3:1.5",
        ];
        if cmd == "optimize" {
            args.extend(["--maximize", "air_delivered_kg"]);
        }
        let o = flpec(&args);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("piston.mass_kg: varied twice"),
            "{cmd}: {}",
            stderr(&o)
        );
    }
}

/// The optimize report line gives numbers for a person: six significant digits at most.
#[test]
fn the_optimize_report_prints_numbers_for_a_person() {
    let d = fresh_dir("messages", "optimize", false);
    let o = flpec(&[
        "optimize",
        "closed-loop",
        "--vary",
        "piston.mass_kg=0.2:1.5",
        "--maximize",
        "air_delivered_kg",
        "--budget",
        "9",
        "--set",
        "simulation.t_end_s=0.1",
        "--out",
        &d.to_string_lossy(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let line = String::from_utf8_lossy(&o.stdout).into_owned();
    let numbers: Vec<&str> = line
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
        .filter(|t| t.parse::<f64>().is_ok() && t.contains('.'))
        .collect();
    assert!(!numbers.is_empty(), "{line}");
    for n in numbers {
        let mantissa = n.split('e').next().unwrap();
        let digits = mantissa
            .trim_start_matches(['-', '0', '.'])
            .replace('.', "");
        assert!(digits.len() <= 6, "{n} in: {line}");
    }
    let _ = std::fs::remove_dir_all(&d);
}
