//! `flpec sweep` and `flpec optimize` as a user meets them (issue 12): outputs, and bad
//! studies refused with exit 2 and a message naming what is wrong. Engine runs are kept short
//! (0.2 s of simulated time).

use std::path::PathBuf;

mod common;
use common::{flpec, fresh_dir};

fn temp_dir(name: &str) -> PathBuf {
    fresh_dir("cli-study", name, false)
}

#[test]
fn bad_studies_exit_2_naming_what_is_wrong() {
    let out = temp_dir("bad");
    let o = out.to_string_lossy().into_owned();
    let mass = "--vary=piston.mass_kg=0.3:1";
    let cases: [(&[&str], &str); 8] = [
        (
            &["sweep", "closed-loop", "--vary=piston.mas_kg=0.3:1"],
            "piston.mas_kg",
        ),
        (
            &["sweep", "closed-loop", "--vary=piston.mass_kg=1:1"],
            "empty range",
        ),
        (
            &["sweep", "closed-loop", "--vary=piston.mass_kg=1.2:0.3"],
            "inverted range",
        ),
        (
            &["sweep", "closed-loop", mass, "--constraint=nope>=1"],
            "unknown metric `nope`",
        ),
        (
            &[
                "sweep",
                "closed-loop",
                mass,
                "--vary=supply.pressure_pa=4e5:9e5",
                "--design=sobol:10",
                "--sensitivity",
            ],
            "need at least 16 x (d + 2) = 64 samples",
        ),
        (
            &["sweep", "closed-loop", "--vary=piston.mass_kg=-1:1"],
            "piston.mass_kg",
        ),
        (
            &["optimize", "closed-loop", mass, "--maximize=nope"],
            "nope",
        ),
        (
            &[
                "optimize",
                "closed-loop",
                mass,
                "--maximize=isothermal_efficiency",
                "--constraint=zz>=1",
            ],
            "zz",
        ),
    ];
    for (args, says) in cases {
        let mut a = args.to_vec();
        a.extend(["--out", &o, "--quiet"]);
        let r = flpec(&a);
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(says), "{args:?}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

#[test]
fn a_small_grid_writes_results_study_json_and_heat_maps() {
    let out = temp_dir("grid");
    let o = out.to_string_lossy().into_owned();
    let r = flpec(&[
        "sweep",
        "closed-loop",
        "--set=simulation.t_end_s=0.2",
        "--vary=piston.mass_kg=0.35:0.7",
        "--vary=supply.pressure_pa=150e3:800e3:log",
        "--design=grid:3",
        "--jobs=2",
        "--out",
        &o,
        "--quiet",
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 10);
    assert!(lines[0].starts_with("index,piston.mass_kg,supply.pressure_pa,status,warnings,"));
    assert!(lines[0].contains(",wall_time_s,"));
    // At 150 kPa the combustion valve never lifts: the row says so.
    assert!(lines[1].contains("valve_never_lifted"), "{}", lines[1]);
    let json = std::fs::read_to_string(out.join("study.json")).unwrap();
    assert!(
        json.contains("\"ok\": 9") && json.contains("\"statistics\""),
        "{json}"
    );
    for f in [
        "regions.png",
        "heatmap_isothermal_efficiency.png",
        "heatmap_net_air_kg_per_s.svg",
    ] {
        assert!(out.join("plots").join(f).exists(), "{f}");
    }
}

#[test]
fn optimize_writes_a_runnable_best_scenario() {
    let out = temp_dir("opt");
    let o = out.to_string_lossy().into_owned();
    let r = flpec(&[
        "optimize",
        "closed-loop",
        "--set=simulation.t_end_s=0.2",
        "--vary=piston.mass_kg=0.3:0.9",
        "--maximize=isothermal_efficiency",
        "--budget=9",
        "--starts=1",
        "--out",
        &o,
    ]);
    let stdout = String::from_utf8_lossy(&r.stdout);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(
        stdout.contains("maximised isothermal_efficiency from"),
        "{stdout}"
    );
    for f in [
        "best.toml",
        "history.csv",
        "optimize.json",
        "plots/convergence.png",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let best = out.join("best.toml");
    let check = flpec(&["check", best.to_str().unwrap()]);
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
}
