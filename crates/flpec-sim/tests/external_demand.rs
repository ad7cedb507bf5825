//! The external demand on the reservoir (`Stepper::set_external_demand`, an FMU's
//! `load_mdot_kg_per_s`): a constant one draws as a constant `[[loads]] kind = "profile"` with
//! its regulator at the atmosphere does, the mass balance closes with it, and bad values are
//! refused.

use flpec_sim::run::{NullObserver, RunOptions, Stepper};
use flpec_sim::scenario::Scenario;

/// The `fill` scenario started at the set point, short.
fn scenario(extra: &str) -> Scenario {
    let base = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/fill.toml"
    ))
    .expect("scenarios/fill.toml");
    let text = format!("{base}\n{extra}");
    Scenario::from_toml(
        "external-demand test",
        &text,
        &[
            "simulation.t_end_s=0.2".into(),
            "reservoir.initial_pressure_pa=600000".into(),
        ],
    )
    .expect("scenario")
}

const DEMAND_KG_PER_S: f64 = 4e-4;

fn stepper(s: &Scenario) -> Stepper {
    let options = RunOptions {
        trace: true,
        probes_s: &[],
    };
    Stepper::closed_loop(s, &options).expect("stepper")
}

/// `(t, p_reservoir_pa)` at every 1 ms to 0.2 s (the controller fires from about 0.05 s).
fn reservoir_pressures(stepper: &mut Stepper, demand: Option<f64>) -> Vec<(f64, f64)> {
    let i = stepper.column("p_reservoir_pa").expect("p_reservoir_pa");
    let mut out = Vec::new();
    for k in 0..=200 {
        let t = k as f64 * 1e-3;
        stepper.advance_to(t, &mut NullObserver).expect("advances");
        if let (0, Some(d)) = (k, demand) {
            stepper
                .set_external_demand(d, &mut NullObserver)
                .expect("demand accepted");
        }
        out.push((t, stepper.row_now().expect("row")[i]));
    }
    out
}

#[test]
fn a_constant_external_demand_draws_as_a_constant_profile_load() {
    let dir = std::env::temp_dir().join(format!("flpec-external-demand-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("constant.csv");
    std::fs::write(&csv, format!("t_s,mdot_kg_per_s\n0,{DEMAND_KG_PER_S}\n")).unwrap();
    let profile = scenario(&format!(
        "[[loads]]\nkind = \"profile\"\nprofile_csv = {:?}\nregulator_pa = 101325\n",
        csv.display().to_string()
    ));
    let plain = scenario("");
    let with_profile = reservoir_pressures(&mut stepper(&profile), None);
    let mut external = stepper(&plain);
    let with_external = reservoir_pressures(&mut external, Some(DEMAND_KG_PER_S));
    let untouched = reservoir_pressures(&mut stepper(&plain), None);
    for ((a, b), c) in with_profile.iter().zip(&with_external).zip(&untouched) {
        assert_eq!(a.0, b.0);
        let rel = (a.1 - b.1).abs() / a.1.abs();
        assert!(rel <= 1e-9, "t = {} s: {} vs {} Pa", a.0, a.1, b.1);
        if (0.01..=0.05).contains(&a.0) {
            // before the controller's first injection: the demand alone lowers P_r
            assert!(b.1 < c.1 - 100.0, "t = {} s: the demand lowers P_r", a.0);
        }
    }
    std::fs::remove_dir_all(&dir).ok();

    // The mass balance closes with it, and the ledger books the demand as delivered.
    let balance = external.plant().balance();
    assert!(
        balance.mass.relative < 1e-12,
        "mass {}",
        balance.mass.relative
    );
    assert!(
        balance.energy.relative < 1e-5,
        "energy {}",
        balance.energy.relative
    );
    let drawn = DEMAND_KG_PER_S * 0.2;
    assert!(
        (balance.mass.load_out_kg - drawn).abs() <= 1e-9 * drawn,
        "load out {} kg, demanded {drawn} kg",
        balance.mass.load_out_kg
    );
}

#[test]
fn a_demand_held_again_changes_nothing_and_bad_demands_are_refused() {
    let plain = scenario("");
    let mut once = stepper(&plain);
    let mut again = stepper(&plain);
    let a = reservoir_pressures(&mut once, Some(DEMAND_KG_PER_S));
    let i = again.column("p_reservoir_pa").unwrap();
    for &(t, p) in &a {
        again.advance_to(t, &mut NullObserver).unwrap();
        again
            .set_external_demand(DEMAND_KG_PER_S, &mut NullObserver)
            .unwrap();
        assert_eq!(again.row_now().unwrap()[i].to_bits(), p.to_bits());
    }
    assert_eq!(
        once.plant().stats().command_restarts,
        again.plant().stats().command_restarts
    );
    for bad in [-1e-6, f64::NAN, f64::INFINITY] {
        let e = once
            .set_external_demand(bad, &mut NullObserver)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("load_mdot_kg_per_s") && e.contains(">= 0"),
            "{e}"
        );
    }
    let closed = Scenario::load("closed-loop", &["simulation.t_end_s=0.001".into()]).unwrap();
    let e = stepper(&closed)
        .set_external_demand(1e-4, &mut NullObserver)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no finite reservoir"), "{e}");
}
