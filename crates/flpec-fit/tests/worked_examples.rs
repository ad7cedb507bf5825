//! The two worked examples of the paper's hand fits (figures 5 and 6), on the synthetic data
//! shipped in `data/fit/` (made by `examples/make_data.rs` from known parameters moved
//! 20-30 % from the defaults, plus 2 kPa noise): the fit from the defaults recovers `Cd a`
//! within 1 % and `K`, `A`, `F_M` within 3 %, with 95 % intervals that hold the truth.

use std::path::PathBuf;

use flpec_fit::output::write_outputs;
use flpec_fit::report::{report, FitReport};
use flpec_fit::{fit, FitOptions, FitSpec, Problem};
use flpec_sim::Scenario;

fn data(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/fit")
        .join(file)
}

fn fit_file(file: &str) -> (Problem, FitReport) {
    let spec = FitSpec::load(&data(file)).expect("fit file");
    let problem = Problem::new(&spec).expect("problem");
    let fitted = fit(&problem, &FitOptions::default()).expect("fit");
    let r = report(&problem, &fitted).expect("report");
    (problem, r)
}

fn check(r: &FitReport, key: &str, truth: f64, tolerance: f64) {
    let p = r
        .parameters
        .iter()
        .find(|p| p.key == key)
        .expect("fitted key");
    let error = p.value / truth - 1.0;
    assert!(
        error.abs() < tolerance,
        "{key} = {} vs truth {truth}: {:.3} %",
        p.value,
        100.0 * error
    );
    assert!(
        p.ci95[0] <= truth && truth <= p.ci95[1],
        "{key}: 95 % interval [{}, {}] misses the truth {truth}",
        p.ci95[0],
        p.ci95[1]
    );
    assert!(
        (p.start / truth - 1.0).abs() > 0.19,
        "{key}: the start must be 20-30 % off"
    );
}

#[test]
fn injection_recovers_cd_a_within_1_percent() {
    let (_, r) = fit_file("injection.fit.toml");
    assert!(r.stopping.converged, "{:?}", r.stopping);
    check(&r, "injector.cd_area_m2", 8.125e-7, 0.01);
    let s = &r.signals[0];
    // the fit leaves the noise (2 kPa) and nothing else
    assert!(s.rms_fitted < 2200.0 && s.rms_fitted > 1800.0, "{s:?}");
    assert!(s.rms_start > 20.0 * s.rms_fitted);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    // cheap: each simulation is about a millisecond
    assert!(r.stopping.simulations < 60, "{:?}", r.stopping);
}

#[test]
fn open_combustion_recovers_k_a_and_latch_force_within_3_percent() {
    let (_, r) = fit_file("open-combustion.fit.toml");
    assert!(r.stopping.converged, "{:?}", r.stopping);
    check(&r, "combustion.k_per_s", 1.605e4, 0.03);
    check(&r, "combustion.a_k", 1760.0, 0.03);
    check(&r, "combustion_valve.latch_force_n", 150.0, 0.03);
    assert!(r.signals[0].rms_fitted < 2300.0, "{:?}", r.signals);
    // K and A enter (18) as K exp(-A / T_c): one pressure trace pins a combination of them
    // far better than each, and the fit says so.
    let c = r.correlation.matrix[0][1];
    assert!(c > 0.95, "{c}");
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("combustion.k_per_s and combustion.a_k are correlated")),
        "{:?}",
        r.warnings
    );
}

/// Beyond the paper: the piston's stiffness and damping from the pump pressure of the closed
/// loop, the controller in the loop, over the first 90 ms (before the second spark, so every
/// command but the first end-of-stroke detection is the same for nearby parameters and the
/// cost is smooth).
#[test]
fn closed_loop_recovers_piston_stiffness_and_damping() {
    let (_, r) = fit_file("closed-loop.fit.toml");
    assert!(r.stopping.converged, "{:?}", r.stopping);
    check(&r, "piston.stiffness_n_per_m", 6400.0, 0.03);
    check(&r, "piston.damping_ratio", 0.27, 0.03);
    assert!(r.signals[0].rms_fitted < 2200.0, "{:?}", r.signals);
}

#[test]
fn outputs_are_written_and_fitted_toml_runs() {
    let (problem, _) = fit_file("injection.fit.toml");
    let fitted = fit(&problem, &FitOptions::default()).unwrap();
    let dir = std::env::temp_dir().join(format!("flpec-fit-test-{}", std::process::id()));
    let files = write_outputs(&problem, &fitted, &dir, true).unwrap();
    for name in [
        "fitted.toml",
        "fit.json",
        "plots/fit_before_after.png",
        "plots/fit_residuals.svg",
        "plots/fit_correlation.png",
    ] {
        assert!(dir.join(name).is_file(), "{name} missing");
    }
    assert!(files.files.len() >= 8);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fit.json")).unwrap()).unwrap();
    for key in [
        "parameters",
        "correlation",
        "signals",
        "stopping",
        "wall_time_s",
        "warnings",
    ] {
        assert!(json.get(key).is_some(), "fit.json lacks {key}");
    }
    assert!(json["parameters"][0]["ci95"].is_array());
    let fitted_scenario =
        Scenario::load(dir.join("fitted.toml").to_str().unwrap(), &[]).expect("a scenario");
    assert_eq!(fitted_scenario.name, "injection-fitted");
    assert_eq!(
        fitted_scenario.plant.injector.cd_area_m2,
        files.report.parameters[0].value
    );
    std::fs::remove_dir_all(&dir).ok();
}
