//! The air supply (issue 9) end to end on short variants of the built-in scenarios: balances
//! closed with the reservoir and loads, the re-spark after a misfire, and bad input refused.

use flpec_sim::run::run;
use flpec_sim::scenario::Scenario;

fn load(name: &str, sets: &[&str]) -> Scenario {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::load(name, &sets).expect("scenario loads")
}

#[test]
fn balances_close_with_reservoir_loads_and_fuel() {
    let s = load("air-supply", &["simulation.t_end_s=1.5"]);
    let summary = run(&s, &mut []).expect("runs");
    assert!(summary.complete);
    let (m, e) = (&summary.mass_balance, &summary.energy_balance);
    assert!(m.relative < 1e-12, "mass {}", m.relative);
    assert!(e.relative < 1e-5, "energy {}", e.relative);
    assert!(m.load_out_kg > 0.0 && m.fuel_in_kg > 0.0);
    assert_eq!(m.reservoir_out_kg, 0.0); // the reservoir is inside the boundary
    assert!(e.wall_heat_out_j != 0.0);
    let supply = summary.supply.expect("a supply block");
    assert!(supply.reservoir_min_pa.is_nan() || supply.reservoir_min_pa > 5e5);
}

#[test]
fn on_demand_resparks_within_10_ms_and_the_misfire_costs_no_injection() {
    let s = load(
        "air-supply",
        &["simulation.t_end_s=1.5", "faults.misfire_sparks=[1]"],
    );
    let clean = run(&load("air-supply", &["simulation.t_end_s=1.5"]), &mut []).unwrap();
    let faulty = run(&s, &mut []).unwrap();
    let cycles = faulty.cycles.as_deref().expect("cycles");
    let t_misfire = cycles
        .iter()
        .find(|c| c.misfire)
        .expect("a misfire recorded")
        .t_spark_s;
    let t_next = faulty
        .combustion
        .iter()
        .map(|c| c.t_spark_s)
        .find(|&t| t > t_misfire)
        .expect("a spark after the misfire");
    assert!(
        t_next - t_misfire <= 0.010,
        "re-spark after {} s",
        t_next - t_misfire
    );
    // The re-sparked charge is the one injected before the misfire: no extra fuel.
    let f = faulty.supply.unwrap().fuel_used_kg;
    let c = clean.supply.unwrap().fuel_used_kg;
    assert!(f <= c * 1.02, "fuel {f} vs {c} without the misfire");
}

#[test]
fn bad_supply_inputs_name_key_value_and_allowed() {
    let err = |sets: &[&str]| match Scenario::load(
        "air-supply",
        &sets.iter().map(|s| s.to_string()).collect::<Vec<_>>(),
    ) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("{sets:?} accepted"),
    };
    let e = err(&["reservoir.volume_m3=0"]);
    assert!(
        e.contains("reservoir.volume_m3 = 0") && e.contains("> 0"),
        "{e}"
    );
    let e = err(&["controller.set_point_pa=700000"]);
    assert!(
        e.contains("controller.set_point_pa") && e.contains("supply.pressure_pa"),
        "{e}"
    );
    let e = err(&["loads=[{kind = \"profile\", profile_csv = \"/nonexistent/demand.csv\"}]"]);
    assert!(
        e.contains("/nonexistent/demand.csv") && e.contains("loads[0].profile_csv"),
        "{e}"
    );
}

#[test]
fn the_built_in_air_supply_holds_a_load_of_a_few_tenths_of_a_gram_per_second() {
    // The must-show on the full 10 s scenario, and the paper's law beside it.
    let s = load("air-supply", &[]);
    let summary = run(&s, &mut []).expect("runs");
    assert!(summary.complete);
    let sup = summary.supply.expect("a supply block");
    let load_kg_per_s = sup.delivered_to_loads_kg / summary.t_reached_s;
    assert!(load_kg_per_s >= 2e-4, "load {load_kg_per_s} kg/s");
    assert!(
        sup.fraction_within_5_percent >= 0.95,
        "{}",
        sup.fraction_within_5_percent
    );
    assert!(sup.unmet_kg <= 0.01 * sup.demanded_kg);
    assert!(sup.net_air_made_kg > 0.0, "net {}", sup.net_air_made_kg);
    assert!(summary.mass_balance.fuel_in_kg > 0.0); // the injector draws from the reservoir
    assert!(summary.mass_balance.relative < 1e-12);
    assert!(summary.energy_balance.relative < 1e-5);
    let paper = run(&load("air-supply", &["controller.type=iterative"]), &mut []).unwrap();
    let p = paper.supply.unwrap();
    assert!(p.fraction_within_5_percent < 0.5 * sup.fraction_within_5_percent);
    assert!(p.net_air_made_kg < sup.net_air_made_kg);
}
