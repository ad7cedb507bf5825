//! The accuracy contract of the default solver settings (issue 27): what users read, at the
//! defaults, against the same runs at `rtol = atol = 1e-9`.
//!
//! - **Deterministic quantities** stay tight: the open-loop experiments' headline numbers
//!   (the injection's choked slope, the open combustion's `E_c`, effective heat, peak `P_c`
//!   and valve lift-off time after the spark) within 1e-3 relative; the mass residual below
//!   1e-9 and the first-law residual below 1e-5 relative on every built-in scenario.
//! - **Closed-loop quantities as ensembles** (`tests/ensemble/mod.rs`): 16 noise seeds of
//!   `closed-loop`, `misfire` and `air-supply` (5 s) at the defaults against the same 16 at
//!   rtol 1e-9; each figure's mean (converged injection, pumped mass per second, spark rate,
//!   isothermal efficiency; for the air supply also time in band and net air made) within
//!   0.25 of the tight ensemble's seed-to-seed standard deviation, and the standard
//!   deviations within 25 % of each other.
//!
//! The defaults (method, rtol, atol) are whatever `Scenario` gives when the scenario does not
//! set them, so this test is what a change of defaults must pass; the same comparison at any
//! other settings is `cargo run --release -p flpec-sim --example accuracy_ensemble -- KEY=VALUE..`.
//! The previous contract (every spark on the same sample as the tight run, every injection
//! within 5 us) compared single discrete decisions taken on a noisy sensor and flipped on
//! round-off; it is kept as a diagnostic, `examples/bitwise_contract.rs`.

mod ensemble;

use flpec_sim::record::Memory;
use flpec_sim::{batch, run, Observer, Scenario, Summary};

fn scenario(name: &str, sets: &[&str]) -> Scenario {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::load(name, &sets).expect("built-in scenario loads")
}

fn run_builtin(name: &str, sets: &[&str]) -> (Summary, Memory) {
    let scenario = scenario(name, sets);
    let mut memory = Memory::default();
    let summary = {
        let mut recorders: Vec<&mut dyn Observer> = vec![&mut memory];
        run(&scenario, &mut recorders).expect("run starts")
    };
    assert!(summary.complete, "{name} failed: {:?}", summary.failure);
    (summary, memory)
}

const TIGHT: [&str; 2] = ensemble::TIGHT;

fn assert_close(what: &str, x: f64, y: f64, bar: f64) {
    assert!(
        (x / y - 1.0).abs() < bar,
        "{what}: {x} at the defaults, {y} at rtol 1e-9 ({:.2e} relative, bar {bar:e})",
        x / y - 1.0
    );
}

/// The least-squares slope \[Pa/s\] of `P_c` over the choked part of the injection (after
/// 0.5 ms, below 0.95 of the critical pressure): the figure `tests/scenarios.rs` checks
/// against the closed form within 0.5 %.
fn choked_slope(s: &Scenario, m: &Memory) -> f64 {
    let gamma = s.plant.gas.gamma_c;
    let pcr = (2.0 / (gamma + 1.0)).powf(gamma / (gamma - 1.0));
    let ps = s.plant.supply.pressure_pa;
    let t = m.trace.get("t_s").expect("t_s");
    let pc = m.trace.get("pc_pa").expect("pc_pa");
    let pts: Vec<(f64, f64)> = t
        .iter()
        .zip(pc)
        .filter(|(t, p)| **t > 5e-4 && **p < 0.95 * pcr * ps)
        .map(|(a, b)| (*a, *b))
        .collect();
    assert!(pts.len() > 50, "only {} choked samples", pts.len());
    let n = pts.len() as f64;
    let mt = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let mp = pts.iter().map(|p| p.1).sum::<f64>() / n;
    pts.iter().map(|(a, b)| (a - mt) * (b - mp)).sum::<f64>()
        / pts.iter().map(|(a, _)| (a - mt).powi(2)).sum::<f64>()
}

#[test]
fn injection_headline_numbers_match_a_tight_run() {
    let (default, m) = run_builtin("injection", &[]);
    let (tight, mt) = run_builtin("injection", &TIGHT);
    let s = scenario("injection", &[]);
    assert_close(
        "choked slope",
        choked_slope(&s, &m),
        choked_slope(&s, &mt),
        1e-3,
    );
    assert_close(
        "charge",
        default.mass_balance.held_final_kg,
        tight.mass_balance.held_final_kg,
        1e-4,
    );
}

#[test]
fn open_combustion_headline_numbers_match_a_tight_run() {
    let (default, _) = run_builtin("open-combustion", &[]);
    let (tight, _) = run_builtin("open-combustion", &TIGHT);
    let (a, b) = (&default.combustion[0], &tight.combustion[0]);
    assert_close("E_c", a.ec_j, b.ec_j, 1e-3);
    assert_close("effective heat", a.heat_released_j, b.heat_released_j, 1e-3);
    assert_close("peak P_c", a.peak_pc_pa, b.peak_pc_pa, 1e-3);
    let liftoff = |c: &flpec_sim::summary::CombustionSummary| {
        c.valve_liftoff_s.expect("the exhaust valve lifts off") - c.t_spark_s
    };
    assert_close(
        "valve lift-off after the spark",
        liftoff(a),
        liftoff(b),
        1e-3,
    );
}

#[test]
fn balances_close_on_every_scenario_at_the_defaults() {
    let names = [
        "injection",
        "open-combustion",
        "closed-loop",
        "misfire",
        "air-supply",
        "fill",
        "load-step",
    ];
    let scenarios: Vec<Scenario> = names.iter().map(|n| scenario(n, &[])).collect();
    for (name, r) in names.iter().zip(batch::run_all(&scenarios, None)) {
        let s = r.unwrap_or_else(|e| panic!("{name} did not start: {e}"));
        assert!(s.complete, "{name} failed: {:?}", s.failure);
        assert!(
            s.mass_balance.relative.abs() < 1e-9,
            "{name}: mass residual {:e} (bar 1e-9)",
            s.mass_balance.relative
        );
        assert!(
            s.energy_balance.relative.abs() < 1e-5,
            "{name}: first-law residual {:e} (bar 1e-5)",
            s.energy_balance.relative
        );
    }
}

#[test]
fn closed_loop_ensembles_match_tight_ensembles() {
    let outcome = ensemble::compare(&[], None);
    let table = ensemble::table(&outcome.rows);
    // The table is the diagnosis when a figure fails; `--nocapture` shows it on a pass.
    println!("{table}");
    assert_eq!(outcome.rows.len(), 13, "{table}");
    for r in &outcome.rows {
        assert!(
            r.mean.is_finite() && r.sd.is_finite() && r.mean_tight.is_finite(),
            "{} {}: not finite\n{table}",
            r.case,
            r.figure
        );
        assert!(
            r.passes(),
            "{} {}: mean {} against {} at rtol 1e-9 ({:.3} sd, bar {}), sd {} against {} ({:+.3}, bar {})\n{table}",
            r.case,
            r.figure,
            r.mean,
            r.mean_tight,
            r.mean_ratio(),
            ensemble::MEAN_BAR,
            r.sd,
            r.sd_tight,
            r.sd_ratio(),
            ensemble::SD_BAR
        );
    }
}
