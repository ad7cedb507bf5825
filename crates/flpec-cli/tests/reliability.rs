//! The reliability findings (issue 11), each as a user met it, through the binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

mod common;
use common::{flpec, fresh_dir};

fn temp_dir(name: &str) -> PathBuf {
    fresh_dir("rel", name, true)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn no_panic(o: &Output) {
    let e = stderr(o);
    assert!(
        !e.contains("panicked") && !e.contains("backtrace") && o.status.code() != Some(101),
        "{e}"
    );
}

fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    serde_json::from_str(&text).expect("valid JSON")
}

// 1. Output errors are errors, not panics.

#[test]
fn a_closed_stdout_ends_quietly_and_a_full_one_is_an_error_naming_stdout() {
    for args in [
        &["list"][..],
        &["params", "closed-loop"],
        &["check", "closed-loop"],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_flpec"))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take()); // the reader goes away, as `| true` does
        let o = child.wait_with_output().unwrap();
        no_panic(&o);
        // Either it wrote everything before the pipe closed, or it met the closed pipe.
        assert!(
            matches!(o.status.code(), Some(0) | Some(141)),
            "{args:?}: {:?} {}",
            o.status,
            stderr(&o)
        );
        if o.status.code() == Some(141) {
            assert!(
                stderr(&o).is_empty() || args[0] == "check",
                "quiet: {}",
                stderr(&o)
            );
        }
    }
    if Path::new("/dev/full").exists() {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_flpec"))
            .args(["params", "closed-loop"])
            .stdout(full)
            .output()
            .unwrap();
        no_panic(&o);
        assert_eq!(o.status.code(), Some(1));
        assert!(stderr(&o).contains("stdout"), "{}", stderr(&o));
        // stderr full on a usage error: still exit 2, no panic.
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_flpec"))
            .args(["run", "closed-loop", "--set", "piston.mass_kg=-1"])
            .stderr(full)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2));
    }
}

// 2. A folder never holds two runs' outputs, nor a partial run presented as complete.

#[test]
fn a_failed_run_replaces_an_earlier_complete_one_and_says_it_is_incomplete() {
    let d = temp_dir("stale");
    let out = d.join("o");
    let o = out.to_str().unwrap();
    let ok = flpec(&["run", "closed-loop", "--out", o, "--quiet"]);
    assert_eq!(ok.status.code(), Some(0), "{}", stderr(&ok));
    assert_eq!(summary(&out)["complete"], true);
    let rows_before = std::fs::read_to_string(out.join("trace.csv"))
        .unwrap()
        .lines()
        .count();
    // The same folder, a run that stops part-way (its step budget).
    let bad = flpec(&[
        "run",
        "closed-loop",
        "--out",
        o,
        "--quiet",
        "--no-plots",
        "--set",
        "simulation.max_steps=200",
    ]);
    no_panic(&bad);
    assert_eq!(bad.status.code(), Some(1));
    assert!(
        stderr(&bad).contains("simulation.max_steps"),
        "{}",
        stderr(&bad)
    );
    let s = summary(&out);
    assert_eq!(s["complete"], false);
    assert!(s["failure"].as_str().unwrap().contains("max_steps"), "{s}");
    let rows_after = std::fs::read_to_string(out.join("trace.csv"))
        .unwrap()
        .lines()
        .count();
    assert!(rows_after < rows_before, "the trace is the new run's");
    // Plots of the earlier run are gone, not left beside the new outputs.
    assert!(!out.join("plots").exists());
    let events = std::fs::read_to_string(out.join("events.csv")).unwrap();
    assert!(events.contains("run_incomplete"));
}

// 4. The time reached never passes the end time.

#[test]
fn the_time_reached_is_the_end_time_when_complete() {
    let d = temp_dir("treach");
    let o = d.to_str().unwrap();
    let r = flpec(&[
        "run",
        "closed-loop",
        "--out",
        o,
        "--no-plots",
        "--quiet",
        "--set",
        "exhaust_valve.solenoid_force_n=12",
    ]);
    no_panic(&r);
    let s = summary(&d);
    assert_eq!(s["complete"], true, "{}", stderr(&r));
    assert_eq!(s["t_reached_s"].as_f64(), s["t_end_s"].as_f64());
}

// 5. Runs that end: budgets, and step bounds refused when they would never end.

#[test]
fn budgets_stop_a_run_with_exit_1_naming_the_limit() {
    let d = temp_dir("budget");
    let o = d.to_str().unwrap();
    let r = flpec(&[
        "run",
        "closed-loop",
        "--out",
        o,
        "--no-plots",
        "--quiet",
        "--set",
        "simulation.max_wall_s=0.001",
        "--set",
        "simulation.t_end_s=20",
    ]);
    no_panic(&r);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("simulation.max_wall_s"),
        "{}",
        stderr(&r)
    );
    assert_eq!(summary(&d)["complete"], false);
    let r = flpec(&[
        "run",
        "injection",
        "--out",
        o,
        "--quiet",
        "--set",
        "simulation.t_end_s=0.01",
        "--set",
        "simulation.max_step_s=1e-9",
    ]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("simulation.max_step_s"));
}

// 6. Absurd values refused at load, naming the key the user set, in compact numbers.

#[test]
fn absurd_values_are_refused_naming_the_key_set_in_compact_notation() {
    for (set, key) in [
        ("piston.mass_kg=1e308", "piston.mass_kg"),
        ("simulation.min_step_s=2", "simulation.min_step_s"),
        ("simulation.atol=1e-30", "simulation.atol"),
        ("simulation.t_end_s=1e308", "simulation.t_end_s"),
        (
            "sensors.pump_noise_std_pa=1e300",
            "sensors.pump_noise_std_pa",
        ),
        (
            "sensors.chamber_noise_std_pa=1e308",
            "sensors.chamber_noise_std_pa",
        ),
        ("pump.inlet_cd_area_m2=1e308", "pump.inlet_cd_area_m2"),
        ("breathe_in.cd_area_m2=1e12", "breathe_in.cd_area_m2"),
        (
            "combustion_chamber.volume_m3=1e-308",
            "combustion_chamber.volume_m3",
        ),
    ] {
        let r = flpec(&["check", "closed-loop", "--set", set]);
        no_panic(&r);
        let e = stderr(&r);
        assert_eq!(r.status.code(), Some(2), "{set}: {e}");
        assert!(
            e.contains(&format!("--set {set}")),
            "{set}: names the flag: {e}"
        );
        assert!(e.contains(key), "{set}: names {key}: {e}");
        assert!(e.len() < 300, "{set}: compact: {e}");
        assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    }
    let r = flpec(&["run", "--bogus"]);
    assert_eq!(r.status.code(), Some(2));
    assert_eq!(stderr(&r).trim_end().lines().count(), 1, "{}", stderr(&r));
}

// 7. No NaN in any output.

#[test]
fn a_sensor_dropout_is_an_empty_field_and_nothing_is_nan() {
    let d = temp_dir("nan");
    let o = d.to_str().unwrap();
    let r = flpec(&[
        "run",
        "closed-loop",
        "--out",
        o,
        "--no-plots",
        "--quiet",
        "--set",
        "simulation.t_end_s=0.2",
        "--set",
        "faults.pp_sensor_dropout_start_s=0.1",
        "--set",
        "faults.pp_sensor_dropout_end_s=0.11",
    ]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    let trace = std::fs::read_to_string(d.join("trace.csv")).unwrap();
    let events = std::fs::read_to_string(d.join("events.csv")).unwrap();
    assert!(!trace.to_lowercase().contains("nan") && !events.to_lowercase().contains("nan"));
    let header: Vec<&str> = trace.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "pp_sensor_pa").unwrap();
    let mut empty = 0;
    for line in trace.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), header.len());
        let t: f64 = f[0].parse().unwrap();
        if f[col].is_empty() {
            empty += 1;
            assert!(
                (0.1..0.11 + 1e-9).contains(&t),
                "empty outside the dropout at {t}"
            );
        }
    }
    assert!(empty >= 99, "{empty} empty fields");
}

// 8. Output paths.

#[test]
fn scenario_names_cannot_write_outside_out_and_a_bad_out_is_a_usage_error() {
    let d = temp_dir("paths");
    let file = d.join("a-file");
    std::fs::write(&file, "x").unwrap();
    for out in [file.clone(), file.join("below")] {
        let r = flpec(&[
            "run",
            "injection",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        no_panic(&r);
        assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
        assert!(stderr(&r).contains("--out"), "{}", stderr(&r));
    }
    for (name, expected) in [
        ("../../x", "_.._x"),
        ("", "scenario"),
        ("/abs/path", "_abs_path"),
    ] {
        let text =
            format!("name = {name:?}\nkind = \"injection\"\n[simulation]\nt_end_s = 0.002\n");
        let f = d.join("s.toml");
        std::fs::write(&f, text).unwrap();
        let r = Command::new(env!("CARGO_BIN_EXE_flpec"))
            .args(["run", f.to_str().unwrap(), "--no-plots", "--quiet"])
            .current_dir(&d)
            .output()
            .unwrap();
        assert_eq!(r.status.code(), Some(0), "{name}: {}", stderr(&r));
        assert!(
            d.join("out").join(expected).join("summary.json").exists(),
            "{name}"
        );
    }
}

// 9. Designs that do not work, and runs that should not be trusted, say so.

fn warnings_of(sets: &[&str]) -> Vec<String> {
    let d = temp_dir(&format!("warn-{}", sets.join("-").replace(['/', '='], "_")));
    let mut args = vec![
        "run",
        "closed-loop",
        "--no-plots",
        "--quiet",
        "--out",
        d.to_str().unwrap(),
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    let r = flpec(&args);
    no_panic(&r);
    let s = summary(&d);
    let w: Vec<String> = s["warnings"]
        .as_array()
        .expect("warnings list")
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    for x in &w {
        assert!(stderr(&r).contains(x.as_str()), "printed too: {x}");
    }
    w
}

#[test]
fn a_valve_that_never_lifts_and_cycles_that_all_time_out_are_reported() {
    let w = warnings_of(&["combustion.a_k=4400", "simulation.t_end_s=0.5"]);
    assert!(w.iter().any(|x| x.contains("never lifted")), "{w:?}");
    assert!(w.iter().any(|x| x.contains("controller timeout")), "{w:?}");
}

#[test]
fn an_engine_that_never_pumps_is_reported() {
    let w = warnings_of(&["supply.pressure_pa=979500", "simulation.t_end_s=0.5"]);
    assert!(w.iter().any(|x| x.contains("never pumped")), "{w:?}");
}

#[test]
fn a_balance_above_its_bar_is_reported() {
    let w = warnings_of(&[
        "simulation.method=dopri5",
        "simulation.rtol=0.1",
        "simulation.atol=0.1",
        "simulation.t_end_s=0.3",
    ]);
    assert!(w.iter().any(|x| x.contains("balance not closed")), "{w:?}");
}

#[test]
fn the_default_runs_have_nothing_to_say() {
    assert!(warnings_of(&["simulation.t_end_s=0.3"]).is_empty());
}

#[test]
fn an_ignored_section_is_reported() {
    let d = temp_dir("ignored");
    let f = d.join("s.toml");
    std::fs::write(
        &f,
        "name = \"x\"\nkind = \"closed-loop\"\n[simulation]\nt_end_s = 0.05\n[schedule]\nspark_s = 0.01\n",
    )
    .unwrap();
    let o = d.join("o");
    let r = flpec(&[
        "run",
        f.to_str().unwrap(),
        "--out",
        o.to_str().unwrap(),
        "--no-plots",
        "--quiet",
    ]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    let s = summary(&o);
    let w = s["warnings"].as_array().unwrap();
    assert!(
        w.iter()
            .any(|x| x.as_str().unwrap().contains("[schedule] is ignored")),
        "{w:?}"
    );
}
