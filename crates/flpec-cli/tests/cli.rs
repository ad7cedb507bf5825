//! The `flpec` binary as a user meets it: outputs, exit codes, and bad input (issue 5).

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{flpec, fresh_dir};

fn temp_dir(name: &str) -> PathBuf {
    fresh_dir("cli-test", name, true)
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

/// Exit status 2, one line on stderr naming `key`, no panic, no backtrace.
fn assert_refused(out: &Output, key: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert!(
        stderr.contains(key),
        "message does not name {key:?}: {stderr}"
    );
    assert!(
        !stderr.contains("panicked") && !stderr.contains("backtrace"),
        "{stderr}"
    );
    assert_eq!(
        stderr.trim_end().lines().count(),
        1,
        "not one line: {stderr}"
    );
}

#[test]
fn bad_input_exits_2_naming_the_key() {
    let d = temp_dir("bad");
    let o = d.join("o").to_string_lossy().into_owned();
    let head = "name = \"x\"\nkind = \"closed-loop\"\n";
    let cases = [
        (
            "malformed.toml",
            format!("{head}[piston\nmass_kg = 1\n"),
            "malformed.toml",
        ),
        (
            "unknown.toml",
            format!("{head}[piston]\nmas_kg = 0.5\n"),
            "piston.mas_kg",
        ),
        (
            "negative.toml",
            format!("{head}[combustion_chamber]\nvolume_m3 = -8.5e-6\n"),
            "combustion_chamber.volume_m3",
        ),
        (
            "order.toml",
            format!("{head}[piston]\nmin_volume_m3 = 2e-4\nmax_volume_m3 = 1e-4\n"),
            "piston.min_volume_m3",
        ),
        (
            "xi.toml",
            format!("{head}[combustion]\ndamping_ratio = 0.5\n"),
            "combustion.damping_ratio",
        ),
        (
            "gamma.toml",
            format!("{head}[gas]\ngamma_c = 1.0\n"),
            "gas.gamma_c",
        ),
        (
            "gain.toml",
            format!("{head}[controller]\ninjection_min_s = 0.09\n"),
            "controller.injection",
        ),
    ];
    for (file, text, key) in &cases {
        let path = write(&d, file, text);
        assert_refused(&flpec(&["run", &path, "--out", &o, "--quiet"]), key);
        assert_refused(&flpec(&["check", &path]), key);
    }
    let range = flpec(&["run", &write(&d, "n.toml", &cases[2].1), "--out", &o]);
    assert!(
        String::from_utf8_lossy(&range.stderr).contains("allowed [8.5e-9, 0.0085] m3"),
        "range not stated"
    );
    assert_refused(
        &flpec(&[
            "run",
            "closed-loop",
            "--set",
            "piston.mass_kg=heavy",
            "--out",
            &o,
        ]),
        "piston.mass_kg",
    );
    assert_refused(
        &flpec(&[
            "run",
            "closed-loop",
            "--set",
            "piston.no_such_key=1",
            "--out",
            &o,
        ]),
        "no_such_key",
    );
    assert_refused(
        &flpec(&["run", "closed-loop", "--set", "piston.mass_kg", "--out", &o]),
        "piston.mass_kg",
    );
    assert_refused(
        &flpec(&[
            "run",
            "closed-loop",
            "--set",
            "simulation.method=euler",
            "--out",
            &o,
        ]),
        "simulation.method",
    );
    let missing = d.join("nope.toml").to_string_lossy().into_owned();
    assert_refused(&flpec(&["run", &missing, "--out", &o]), "nope.toml");
    assert_eq!(flpec(&["run"]).status.code(), Some(2), "usage error");
    assert!(
        !d.join("o").join("summary.json").exists(),
        "nothing written for bad input"
    );
}

#[test]
fn run_writes_the_contracted_outputs() {
    let d = temp_dir("run");
    let out = d.join("oc");
    let o = flpec(&[
        "run",
        "open-combustion",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let header: Vec<&str> = trace.lines().next().unwrap().split(',').collect();
    assert_eq!(header[0], "t_s");
    for col in [
        "pc_pa",
        "tc_k",
        "xv_m",
        "q_j",
        "qdot_w",
        "mdot_inj_kg_per_s",
        "mdot_1_kg_per_s",
        "mdot_2_kg_per_s",
    ] {
        assert!(header.contains(&col), "trace.csv lacks {col}");
    }
    assert_eq!(
        trace.lines().count(),
        1 + 601,
        "rows every 0.1 ms over 60 ms, both ends included"
    );
    let events = std::fs::read_to_string(out.join("events.csv")).unwrap();
    assert!(events.starts_with("t_s,event,detail\n"));
    assert!(events.contains(",spark,") && events.contains("combustion_valve_lift_off"));
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    for key in [
        "\"scenario\"",
        "\"complete\": true",
        "\"solver\"",
        "\"wall_time_s\"",
        "\"mass_balance\"",
        "\"energy_balance\"",
        "\"fuel_energy_j\"",
        "\"combustion\"",
        "\"valve_liftoff_s\"",
    ] {
        assert!(summary.contains(key), "summary.json lacks {key}");
    }
    let plots: Vec<_> = std::fs::read_dir(out.join("plots"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert!(plots
        .iter()
        .any(|p| p.extension().is_some_and(|e| e == "png")));
    assert!(plots
        .iter()
        .any(|p| p.extension().is_some_and(|e| e == "svg")));
}

#[test]
fn params_output_is_a_valid_scenario_and_list_names_the_builtins() {
    let d = temp_dir("params");
    let o = flpec(&["params", "open-combustion", "--set", "piston.mass_kg=0.6"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(
        text.contains("mass_kg = 0.6") && text.contains("charge_basis = \"chamber_mass\""),
        "{text}"
    );
    let path = write(&d, "resolved.toml", &text);
    let again = flpec(&["params", &path]);
    assert_eq!(
        String::from_utf8(again.stdout).unwrap(),
        text,
        "params is a fixed point"
    );
    let list = String::from_utf8(flpec(&["list"]).stdout).unwrap();
    for name in ["injection", "open-combustion", "closed-loop"] {
        assert!(list.lines().any(|l| l.starts_with(name)), "{list}");
    }
}

#[test]
fn a_run_that_cannot_complete_exits_1_and_marks_its_outputs() {
    let d = temp_dir("fail");
    let out = d.join("cl");
    // A minimum step larger than the piston impact needs: the integrator must give up.
    let o = flpec(&[
        "run",
        "closed-loop",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--set",
        "simulation.min_step_s=1e-5",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("t = ") && stderr.contains("incomplete"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"));
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"complete\": false"), "{summary}");
    assert!(summary.contains("the step size shrank"), "{summary}");
    let events = std::fs::read_to_string(out.join("events.csv")).unwrap();
    assert!(events.lines().last().unwrap().contains("run_incomplete"));
    let svg = std::fs::read_to_string(out.join("plots").join("fig8_closed_loop.svg")).unwrap();
    assert!(svg.contains("INCOMPLETE"));
}
