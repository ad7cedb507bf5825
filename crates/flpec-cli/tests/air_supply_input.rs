//! Bad input to the air supply (issue 9) through the binary: a load profile CSV that is
//! missing, malformed, non-monotonic in time or negative, a reservoir of zero volume, a set
//! point above the supply. Each exits 2 with one line naming the file or key, the value and
//! what is allowed.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{flpec, fresh_dir};

const SCENARIO: &str = "name = \"profile-load\"\nkind = \"closed-loop\"\n\
[simulation]\nt_end_s = 0.05\n\
[injector]\nsource = \"reservoir\"\n\
[reservoir]\nvolume_m3 = 5e-4\ninitial_pressure_pa = 620000\n\
[[loads]]\nkind = \"profile\"\nprofile_csv = \"demand.csv\"\nregulator_pa = 400000\n\
[controller]\ntype = \"on-demand\"\nset_point_pa = 620000\nband_pa = 20000\n";

/// A folder holding the scenario and, if given, its demand profile `demand.csv`.
fn case(name: &str, csv: Option<&str>) -> (PathBuf, String) {
    let d = fresh_dir("air-input", name, true);
    let scenario = d.join("scenario.toml");
    std::fs::write(&scenario, SCENARIO).unwrap();
    if let Some(text) = csv {
        std::fs::write(d.join("demand.csv"), text).unwrap();
    }
    (d, scenario.to_string_lossy().into_owned())
}

fn run(dir: &Path, scenario: &str, sets: &[&str]) -> Output {
    let out = dir.join("out").to_string_lossy().into_owned();
    let mut args = vec!["run", scenario, "--out", &out, "--quiet", "--no-plots"];
    for s in sets {
        args.extend(["--set", s]);
    }
    flpec(&args)
}

/// Exit 2; one line on stderr holding every one of `parts` (the file or key, the value, what
/// is allowed); no panic; nothing written.
fn assert_refused(out: &Output, dir: &Path, parts: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert_eq!(
        stderr.trim_end().lines().count(),
        1,
        "not one line: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    for p in parts {
        assert!(stderr.contains(p), "message lacks {p:?}: {stderr}");
    }
    assert!(!dir.join("out").join("summary.json").exists());
}

#[test]
fn a_good_profile_runs() {
    // The reference for the cases below: the same files with a valid profile run.
    let (d, s) = case("good", Some("t_s,mdot_kg_per_s\n0,1e-4\n0.02,3e-4\n"));
    let out = run(&d, &s, &[]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(d.join("out").join("summary.json").exists());
}

#[test]
fn a_missing_profile_names_the_file_and_key() {
    let (d, s) = case("missing", None);
    let out = run(&d, &s, &[]);
    assert_refused(
        &out,
        &d,
        &["demand.csv", "loads[0].profile_csv", "cannot read"],
    );
}

#[test]
fn a_malformed_profile_names_the_line_value_and_allowed() {
    let (d, s) = case("malformed", Some("t_s,mdot_kg_per_s\n0,1e-4\n0.02,lots\n"));
    let out = run(&d, &s, &[]);
    assert_refused(
        &out,
        &d,
        &[
            "demand.csv",
            "loads[0].profile_csv",
            "line 3",
            "lots",
            "allowed a finite number",
        ],
    );
    let (d, s) = case("header", Some("time,flow\n0,1e-4\n"));
    let out = run(&d, &s, &[]);
    assert_refused(
        &out,
        &d,
        &["demand.csv", "time,flow", "allowed columns named t_s"],
    );
}

#[test]
fn a_profile_going_back_in_time_is_refused() {
    let (d, s) = case(
        "backwards",
        Some("t_s,mdot_kg_per_s\n0,1e-4\n0.03,2e-4\n0.01,1e-4\n"),
    );
    let out = run(&d, &s, &[]);
    assert_refused(
        &out,
        &d,
        &[
            "demand.csv",
            "line 4",
            "t_s = 0.01",
            "allowed > 0.03",
            "strictly increasing",
        ],
    );
    let (d, s) = case("repeated", Some("t_s,mdot_kg_per_s\n0,1e-4\n0,2e-4\n"));
    let out = run(&d, &s, &[]);
    assert_refused(
        &out,
        &d,
        &["demand.csv", "line 3", "t_s = 0", "allowed > 0"],
    );
}

#[test]
fn a_negative_demand_is_refused() {
    let (d, s) = case("negative", Some("t_s,mdot_kg_per_s\n0,1e-4\n0.02,-2e-4\n"));
    let out = run(&d, &s, &[]);
    assert_refused(
        &out,
        &d,
        &[
            "demand.csv",
            "line 3",
            "mdot_kg_per_s = -0.0002",
            "allowed >= 0",
        ],
    );
}

#[test]
fn a_reservoir_of_zero_volume_is_refused() {
    // Zero is the infinite reservoir's default; a profile load needs a finite one.
    let (d, s) = case("zero-volume", Some("t_s,mdot_kg_per_s\n0,1e-4\n"));
    let out = run(&d, &s, &["reservoir.volume_m3=0"]);
    assert_refused(
        &out,
        &d,
        &[
            "reservoir.volume_m3 = 0",
            "allowed > 0",
            "needs a finite reservoir",
        ],
    );
    // A negative volume: 0 (the infinite reservoir) would be allowed without the loads.
    let out = run(&d, &s, &["reservoir.volume_m3=-1e-4"]);
    assert_refused(
        &out,
        &d,
        &["reservoir.volume_m3 = -0.0001", "allowed [0, 1] m3"],
    );
    // The built-in scenario through --set.
    let out = run(&d, "air-supply", &["reservoir.volume_m3=0"]);
    assert_refused(&out, &d, &["reservoir.volume_m3 = 0", "> 0"]);
}

#[test]
fn a_set_point_above_the_supply_is_refused() {
    let (d, s) = case("set-point", Some("t_s,mdot_kg_per_s\n0,1e-4\n"));
    let out = run(&d, &s, &["controller.set_point_pa=700000"]);
    assert_refused(
        &out,
        &d,
        &["controller.set_point_pa", "700000", "supply.pressure_pa"],
    );
    let out = run(&d, "air-supply", &["controller.set_point_pa=650000"]);
    assert_refused(
        &out,
        &d,
        &["controller.set_point_pa", "650000", "supply.pressure_pa"],
    );
}
