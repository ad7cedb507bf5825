//! Health warnings (issue 24) through the binary: a run that finishes with closed balances but
//! whose numbers would mislead says so, on stderr and in `summary.json`'s `warnings`, and still
//! exits 0; a healthy run says nothing.

mod common;
use common::{flpec, fresh_dir};

/// Run `scenario` with `sets`, no plots; returns (stderr, summary.json's warnings).
fn warnings(name: &str, scenario: &str, sets: &[&str]) -> (String, Vec<String>) {
    let out = fresh_dir("health", name, false);
    let out_s = out.to_string_lossy().into_owned();
    let mut args = vec!["run", scenario, "--no-plots", "--out", &out_s];
    for s in sets {
        args.extend(["--set", s]);
    }
    let o = flpec(&args);
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{scenario} {sets:?} exits 0: {stderr}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let w = summary["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    let _ = std::fs::remove_dir_all(&out);
    (stderr, w)
}

fn has(w: &[String], part: &str) -> bool {
    w.iter().any(|x| x.contains(part))
}

#[test]
fn the_paper_law_on_the_air_supply_warns_that_the_engine_stopped_firing() {
    let (stderr, w) = warnings("iterative", "air-supply", &["controller.type=iterative"]);
    assert!(has(&w, "the engine stopped firing"), "{w:?}");
    assert!(has(&w, "of 135 sparks"), "{w:?}");
    assert!(
        has(&w, "within +-5 % of 620 kPa for 0 % of the time"),
        "{w:?}"
    );
    assert!(has(&w, "below the controller's band"), "{w:?}");
    for x in &w {
        assert!(stderr.contains(x.as_str()), "printed too: {x}");
    }
}

#[test]
fn the_load_step_warns_of_the_band_and_the_injection_at_its_bound() {
    let (_, w) = warnings("load-step", "load-step", &[]);
    assert!(has(&w, "for 68 % of the time after its start-up"), "{w:?}");
    assert!(has(&w, "ended at 517 kPa"), "{w:?}");
    assert!(
        has(&w, "controller.injection_max_s = 0.08 s in 35 of 64 cycles"),
        "{w:?}"
    );
    assert!(!has(&w, "stopped firing"), "{w:?}");
}

#[test]
fn healthy_runs_raise_no_health_warning() {
    for sc in ["air-supply", "fill"] {
        let (_, w) = warnings(sc, sc, &[]);
        assert!(w.is_empty(), "{sc}: {w:?}");
    }
    let (_, w) = warnings("closed-loop", "closed-loop", &[]);
    assert!(w.is_empty(), "closed-loop: {w:?}");
}
