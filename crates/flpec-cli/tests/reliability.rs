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
    let d = temp_dir("pipe");
    let out = d.to_str().unwrap();
    for args in [
        &["list"][..],
        &["params", "closed-loop"],
        &["check", "closed-loop"],
        &["run", "closed-loop", "--no-plots", "--out", out],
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
        if args[0] == "run" {
            // Its report comes after the run, long after the pipe closed; the run is whole.
            assert_eq!(o.status.code(), Some(141), "{}", stderr(&o));
            assert_eq!(summary(&d)["complete"], true);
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
        // The same for a run's report.
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let r = Command::new(env!("CARGO_BIN_EXE_flpec"))
            .args(["run", "injection", "--no-plots", "--out", out])
            .stdout(full)
            .output()
            .unwrap();
        no_panic(&r);
        assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
        assert!(stderr(&r).contains("writing to stdout"), "{}", stderr(&r));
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

/// A complete 50 ms closed-loop run into `dir`; the lines of its trace.
fn complete_run_into(dir: &Path) -> usize {
    let ok = flpec(&[
        "run",
        "closed-loop",
        "--out",
        dir.to_str().unwrap(),
        "--quiet",
        "--no-plots",
        "--set",
        "simulation.t_end_s=0.05",
    ]);
    assert_eq!(ok.status.code(), Some(0), "{}", stderr(&ok));
    assert_eq!(summary(dir)["complete"], true);
    std::fs::read_to_string(dir.join("trace.csv"))
        .unwrap()
        .lines()
        .count()
}

#[test]
fn an_interrupted_run_replaces_an_earlier_complete_one_and_says_it_is_incomplete() {
    let d = temp_dir("sigint");
    complete_run_into(&d);
    let child = Command::new(env!("CARGO_BIN_EXE_flpec"))
        .args([
            "run",
            "closed-loop",
            "--out",
            d.to_str().unwrap(),
            "--quiet",
            "--no-plots",
            "--set",
            "simulation.t_end_s=1000",
        ])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until it is running and has written part of its trace.
    let start = std::time::Instant::now();
    loop {
        let rows = std::fs::read_to_string(d.join("trace.csv"))
            .map(|t| t.lines().count())
            .unwrap_or(0);
        if rows > 2000 && summary(&d)["status"] == "running" {
            break;
        }
        assert!(start.elapsed().as_secs() < 60, "the run never got going");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    no_panic(&o);
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("marked incomplete"), "{}", stderr(&o));
    let s = summary(&d);
    assert_eq!(s["complete"], false, "{s}");
    assert!(
        s["failure"].as_str().unwrap().contains("interrupted"),
        "{s}"
    );
    assert!(s["t_reached_s"].as_f64().unwrap() < 1000.0);
    let events = std::fs::read_to_string(d.join("events.csv")).unwrap();
    assert!(events.lines().last().unwrap().contains("run_incomplete"));
}

#[test]
fn a_disk_that_fills_during_the_trace_or_the_plots_is_exit_1_naming_the_file() {
    // A file-size limit stands in for a full disk: the trace's writes fail with EFBIG (the
    // signal that would kill the process is ignored, as the shell's `trap` passes on).
    let d = temp_dir("fsize");
    let rows = complete_run_into(&d);
    let o = Command::new("sh")
        .args([
            "-c",
            "trap '' XFSZ; ulimit -f 64 && exec \"$0\" run closed-loop --out \"$1\" --quiet --no-plots",
            env!("CARGO_BIN_EXE_flpec"),
            d.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    no_panic(&o);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("trace.csv") && e.contains("marked incomplete"),
        "{e}"
    );
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    let s = summary(&d);
    assert_eq!(s["complete"], false);
    assert!(s["failure"].as_str().unwrap().contains("trace.csv"), "{s}");
    assert!(s["t_reached_s"].as_f64().unwrap() < 1.0, "{s}");
    // The earlier run's trace is gone: what is there is the new run's part.
    let now = std::fs::read_to_string(d.join("trace.csv")).unwrap();
    assert!(now.len() <= 64 * 1024 && now.lines().count() != rows);

    // During the plots: the injection test's 41 kB trace fits under 100 kB, its 160 kB PNG
    // does not. The summary said complete before (finding 2); it says why not now.
    let p = temp_dir("fsize-plots");
    let o = Command::new("sh")
        .args([
            "-c",
            "trap '' XFSZ; ulimit -f 200 && exec \"$0\" run injection --out \"$1\" --quiet",
            env!("CARGO_BIN_EXE_flpec"),
            p.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    no_panic(&o);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("fig5_injection_pc.png"),
        "{}",
        stderr(&o)
    );
    let s = summary(&p);
    assert_eq!(s["complete"], false, "{s}");
    assert!(
        s["failure"].as_str().unwrap().contains("writing plots"),
        "{s}"
    );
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
        stderr(&r).contains("simulation.max_wall_s = 0.001 s"),
        "{}",
        stderr(&r)
    );
    // The wall time is written with the digits that show it above the limit (not "0.0 s").
    assert!(
        !stderr(&r).contains(": 0.0 s of wall time"),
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

/// Run closed-loop with `sets` (and `--no-plots --quiet`) into a fresh folder.
fn run_with(name: &str, sets: &[&str]) -> (Output, PathBuf) {
    let d = temp_dir(name);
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
    (r, d)
}

#[test]
fn a_run_that_fails_part_way_names_the_quantity_and_its_part_in_words() {
    // Within every validation range, yet the combustion chamber's gas empties of energy in a
    // stiff transient at 0.176 s (today: "step size underflow at t = 1.761340631653e-1 s ...
    // non-physical trial state: combustion chamber mass, energy <= 0").
    let (r, d) = run_with(
        "plain-energy",
        &[
            "combustion.k_per_s=3664.769",
            "injector.cd_area_m2=6.336573e-05",
            "simulation.t_end_s=0.2",
        ],
    );
    let e = stderr(&r);
    assert_eq!(r.status.code(), Some(1), "{e}");
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    assert!(e.contains("at t = 0.176"), "{e}");
    assert!(e.contains("the solver could not proceed"), "{e}");
    assert!(
        e.contains("the combustion chamber's gas internal energy (U_c) fell to zero or below"),
        "{e}"
    );
    assert!(
        e.contains("is governed by [combustion_chamber], [injector]"),
        "{e}"
    );
    assert!(
        e.contains("(state uc_j;"),
        "the internal name for experts: {e}"
    );
    let s = summary(&d);
    assert_eq!(s["complete"], false);
    let f = s["failure"].as_str().unwrap();
    assert!(
        f.contains("the combustion chamber's gas internal energy"),
        "{f}"
    );

    // A valve that chatters on its seat (today: "chattering: event 0 (combustion_valve_lower)
    // fired 21 times").
    let (r, _) = run_with(
        "plain-chatter",
        &[
            "combustion_valve.head_radius_m=0.2833553",
            "piston.max_volume_m3=0.01094451",
            "combustion.heating_value_j_per_kg=2.641769e9",
            "simulation.t_end_s=0.2",
            // Found at these tolerances (the former defaults); at others the valve may not
            // chatter.
            "simulation.rtol=1e-6",
            "simulation.atol=1e-6",
        ],
    );
    let e = stderr(&r);
    assert_eq!(r.status.code(), Some(1), "{e}");
    assert!(
        e.contains("the combustion valve chattered: it met its seat (x_v = 0) 21 times"),
        "{e}"
    );
    assert!(
        e.contains("governed by [combustion_valve] (event combustion_valve_lower)"),
        "{e}"
    );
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
    for out in [
        file.clone(),
        file.join("below"),
        PathBuf::from("/proc/flpec-cannot-be-here"),
    ] {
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
    warnings_and_stderr(sets).0
}

/// The warnings of a closed-loop run with `sets`, each checked to be printed on stderr too.
fn warnings_and_stderr(sets: &[&str]) -> (Vec<String>, String) {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    sets.hash(&mut h);
    let (r, d) = run_with(&format!("warn-{:016x}", h.finish()), sets);
    let s = summary(&d);
    let w: Vec<String> = s["warnings"]
        .as_array()
        .expect("warnings list")
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    for x in &w {
        assert!(
            stderr(&r).contains(&format!("flpec: warning: {x}")),
            "printed too: {x}"
        );
    }
    (w, stderr(&r))
}

#[test]
fn a_valve_that_never_lifts_is_reported() {
    let w = warnings_of(&["combustion.a_k=4400", "simulation.t_end_s=0.5"]);
    assert!(w.iter().any(|x| x.contains("never lifted")), "{w:?}");
}

#[test]
fn cycles_that_all_end_on_a_timeout_are_reported() {
    // A design of the random-design space (issue 11) whose valve lifts and whose engine
    // strokes, yet every cycle ends on the controller's timeout.
    let w = warnings_of(&[
        "supply.pressure_pa=5.205564114044111e5",
        "combustion_chamber.volume_m3=1.540756861081767e-5",
        "injector.cd_area_m2=1.1353184364515993e-6",
        "combustion.k_per_s=3.037935508663946e4",
        "combustion.a_k=1.7030447383091341e3",
        "combustion_valve.mass_kg=1.782090381442431e-2",
        "combustion_valve.latch_force_n=1.0975830065234166e2",
        "combustion_valve.latch_decay_m=3.098954743179928e-4",
        "combustion_valve.head_radius_m=1.563427680686172e-2",
        "exhaust_valve.head_radius_m=1.4858174939655147e-2",
        "piston.mass_kg=1.512460427231128e-1",
        "piston.stiffness_n_per_m=6.756782737840792e3",
        "piston.damping_ratio=1.135836878345903e-1",
        "pump.dead_volume_m3=8.969364616401587e-6",
        "simulation.t_end_s=0.4",
    ]);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("completed cycles ended on a controller timeout"),
        "{w:?}"
    );
}

#[test]
fn a_stalled_piston_is_reported() {
    // A design of the random-design space (issue 11) that parks the piston at V_e,max after
    // a few strokes: the hot gas stays in chamber e and no combustion follows.
    let (w, e) = warnings_and_stderr(&[
        "supply.pressure_pa=1.3703227998487e6",
        "combustion_chamber.volume_m3=1.1716119513337279e-5",
        "injector.cd_area_m2=1.3865397367375558e-6",
        "combustion.k_per_s=1.7518294216685397e4",
        "combustion_valve.mass_kg=4.2046788684851025e-2",
        "combustion_valve.latch_force_n=2.0999526977793747e2",
        "combustion_valve.latch_decay_m=2.1635703654310034e-4",
        "combustion_valve.head_radius_m=7.950795959127541e-3",
        "piston.mass_kg=9.45527548603669e-1",
        "piston.stiffness_n_per_m=2.430857698668461e3",
        "piston.damping_ratio=3.117529882982838e-1",
        "pump.dead_volume_m3=7.337595638131661e-6",
        "pump.outlet_cd_area_m2=2.0502049736301592e-5",
        "simulation.t_end_s=0.4",
    ]);
    let stalled: Vec<&String> = w.iter().filter(|x| x.contains("piston stalled")).collect();
    assert_eq!(stalled.len(), 1, "{w:?}");
    assert!(
        stalled[0].contains("parked at V_e,max from t = 0.2"),
        "{w:?}"
    );
    assert!(e.contains("flpec: warning: the piston stalled"), "{e}");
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
    let (w, e) = warnings_and_stderr(&["simulation.t_end_s=0.3"]);
    assert!(w.is_empty(), "{w:?}");
    assert!(!e.contains("warning"), "{e}");
    // The whole second of the closed loop strokes to the end: no stall.
    let (w, _) = warnings_and_stderr(&[]);
    assert!(w.iter().all(|x| !x.contains("stalled")), "{w:?}");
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
    // [faults] where there is no engine to misfire: the chamber alone.
    let r = flpec(&[
        "run",
        "injection",
        "--out",
        o.to_str().unwrap(),
        "--no-plots",
        "--quiet",
        "--set",
        "faults.misfire_sparks=[1]",
    ]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    let w = summary(&o)["warnings"].as_array().unwrap().clone();
    assert!(
        w.iter()
            .any(|x| x.as_str().unwrap().contains("[faults] is ignored")),
        "{w:?}"
    );
    assert!(stderr(&r).contains("[faults] is ignored"), "{}", stderr(&r));
}

// A folder named like a built-in scenario (an earlier run's `--out closed-loop`) does not hide
// it; a regular file of that name is read as the file.

#[test]
fn a_folder_named_like_a_built_in_does_not_hide_it_and_a_file_does() {
    let d = temp_dir("shadow");
    std::fs::create_dir_all(d.join("closed-loop")).unwrap();
    std::fs::write(d.join("closed-loop").join("summary.json"), "{}").unwrap();
    let run_in = |dir: &Path, args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_flpec"))
            .args(args)
            .current_dir(dir)
            .output()
            .unwrap();
        no_panic(&o);
        o
    };
    let r = run_in(
        &d,
        &[
            "run",
            "closed-loop",
            "--no-plots",
            "--quiet",
            "--set",
            "simulation.t_end_s=0.05",
        ],
    );
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    let s = summary(&d.join("out").join("closed-loop"));
    assert_eq!(s["scenario"], "closed-loop");
    assert_eq!(s["complete"], true);
    let r = run_in(&d, &["check", "closed-loop"]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    // A regular file of that name is the user's own scenario.
    let f = temp_dir("shadow-file");
    std::fs::write(
        f.join("closed-loop"),
        "name = \"mine\"\nkind = \"injection\"\n[simulation]\nt_end_s = 0.002\n",
    )
    .unwrap();
    let r = run_in(&f, &["run", "closed-loop", "--no-plots", "--quiet"]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    assert_eq!(summary(&f.join("out").join("mine"))["kind"], "injection");
    // A folder that names no built-in is still an unreadable scenario, a usage error.
    std::fs::create_dir_all(d.join("mine")).unwrap();
    let r = run_in(&d, &["check", "mine"]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("mine"), "{}", stderr(&r));
}
