//! `Scenario::with_numbers` (an FMU's start values): the same scenario as the `--set` flags,
//! and the same errors as a file's, naming the key.

use flpec_sim::Scenario;

#[test]
fn numbers_give_the_scenario_of_the_set_flags() {
    let base = Scenario::load("closed-loop", &[]).unwrap();
    let numbers = base
        .with_numbers(
            "start value",
            &[("piston.mass_kg", 0.6), ("sensors.seed", 7.0)],
        )
        .unwrap();
    let flags = Scenario::load(
        "closed-loop",
        &["piston.mass_kg=0.6".into(), "sensors.seed=7".into()],
    )
    .unwrap();
    assert_eq!(numbers.to_toml(), flags.to_toml());
    assert_eq!(numbers.sections_given, base.sections_given);
}

#[test]
fn bad_numbers_are_errors_naming_the_key_and_the_origin() {
    let base = Scenario::load("closed-loop", &[]).unwrap();
    let message = |key: &str, v: f64| {
        base.with_numbers("start value", &[(key, v)])
            .unwrap_err()
            .to_string()
    };
    let m = message("piston.mass_kg", 1e9);
    assert!(
        m.starts_with("start value: piston.mass_kg = 1e9: allowed"),
        "{m}"
    );
    let m = message("piston.no_such_kg", 1.0);
    assert!(
        m.contains("piston.no_such_kg") && m.contains("no such numeric key"),
        "{m}"
    );
    let m = message("sensors.seed", 1.5);
    assert!(m.contains("sensors.seed") && m.contains("integer"), "{m}");
    let m = message("name", 1.0);
    assert!(m.contains("no such numeric key"), "{m}");
}
