//! The accuracy contract of the default solver settings (issue 10): against the same scenario
//! at `rtol = atol = 1e-9`, every spark on the same sample instant, the same pumped verdicts,
//! every injection duration within 5 us, mass residual below 1e-9 and first-law residual
//! below 1e-5 relative; the open-loop experiments' headline numbers as at the tight setting.
//! The defaults (method, rtol, atol) are whatever `Scenario` gives when the scenario does not
//! set them, so this test is what a change of defaults must pass.
//!
//! The spark criterion compares discrete decisions: the controller's detectors decide on the
//! sampled `P_p` against thresholds, and a decision whose margin lies inside the integration
//! error moves a spark by a whole piston swing (rodas5 at rtol 4e-6: `P_p` within 0.25 Pa of
//! the tight run's around cycle 12's spark, and the spark 11.3 ms later). Pass and fail are
//! therefore not monotonic in the tolerance (docs/speed.md has the table), and a
//! change that only moves round-off in the integrator can flip this test: if it fails after
//! such a change, look at the margins of the detector decisions of the first cycle that moved
//! before suspecting the change.

use flpec_sim::{run, Scenario, Summary};

fn run_builtin(name: &str, sets: &[&str]) -> Summary {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let scenario = Scenario::load(name, &sets).expect("built-in scenario loads");
    let summary = run(&scenario, &mut []).expect("run starts");
    assert!(summary.complete, "{name} failed: {:?}", summary.failure);
    summary
}

const TIGHT: [&str; 2] = ["simulation.rtol=1e-9", "simulation.atol=1e-9"];

fn assert_balances(s: &Summary, what: &str) {
    assert!(
        s.mass_balance.relative.abs() < 1e-9,
        "{what}: mass residual {:e}",
        s.mass_balance.relative
    );
    assert!(
        s.energy_balance.relative.abs() < 1e-5,
        "{what}: first-law residual {:e}",
        s.energy_balance.relative
    );
}

fn assert_same_cycles(name: &str) {
    let default = run_builtin(name, &[]);
    let tight = run_builtin(name, &TIGHT);
    assert_balances(&default, name);
    let (a, b) = (
        default.cycles.as_ref().expect("cycles"),
        tight.cycles.as_ref().expect("cycles"),
    );
    assert_eq!(a.len(), b.len(), "{name}: cycle count");
    assert!(a.len() >= 15, "{name}: only {} cycles", a.len());
    let mut worst = 0.0_f64;
    for (x, y) in a.iter().zip(b) {
        assert_eq!(
            x.t_spark_s, y.t_spark_s,
            "{name}: cycle {} sparks at {} s, {} s at rtol 1e-9",
            x.index, x.t_spark_s, y.t_spark_s
        );
        assert_eq!(
            x.pumped, y.pumped,
            "{name}: cycle {} pumped verdict",
            x.index
        );
        worst = worst.max((x.injection_duration_s - y.injection_duration_s).abs());
    }
    assert!(
        worst <= 5e-6,
        "{name}: an injection duration differs by {:.2} us from rtol 1e-9",
        worst * 1e6
    );
}

#[test]
fn closed_loop_matches_a_tight_run() {
    assert_same_cycles("closed-loop");
}

#[test]
fn misfire_matches_a_tight_run() {
    assert_same_cycles("misfire");
}

#[test]
fn open_combustion_headline_numbers_match_a_tight_run() {
    let default = run_builtin("open-combustion", &[]);
    let tight = run_builtin("open-combustion", &TIGHT);
    assert_balances(&default, "open-combustion");
    let (a, b) = (&default.combustion[0], &tight.combustion[0]);
    for (what, x, y) in [
        ("E_c", a.ec_j, b.ec_j),
        ("effective heat", a.heat_released_j, b.heat_released_j),
        ("peak P_c", a.peak_pc_pa, b.peak_pc_pa),
    ] {
        assert!(
            (x / y - 1.0).abs() < 1e-3,
            "{what}: {x} at the defaults, {y} at rtol 1e-9"
        );
    }
}

#[test]
fn injection_matches_a_tight_run() {
    let default = run_builtin("injection", &[]);
    let tight = run_builtin("injection", &TIGHT);
    assert_balances(&default, "injection");
    let (a, b) = (
        default.mass_balance.held_final_kg,
        tight.mass_balance.held_final_kg,
    );
    assert!(
        (a / b - 1.0).abs() < 1e-4,
        "charge {a} kg at the defaults, {b} kg at rtol 1e-9"
    );
}
