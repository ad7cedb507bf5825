//! Typed overrides ([`Override`], [`ScenarioBase::at`] and `get`): every numeric key of every
//! built-in scenario set through an override comes back bit for bit, from the base and from
//! the resolved scenario's table; a bad override is refused naming it.

use flpec_sim::scenario::{numeric_leaves, Override, ScenarioBase, BUILT_IN};

/// Values that differ from `v`, to try in order until the scenario takes one: a relative
/// 1e-7 up for a real key (`1e-300`, then `1` for a zero: a zero may stand for "unbounded"
/// with a floor on other values), `v + 1` for an integer.
fn nudged(v: &toml::Value) -> Vec<toml::Value> {
    match v {
        toml::Value::Integer(i) => vec![toml::Value::Integer(i + 1)],
        toml::Value::Float(f) if *f == 0.0 => {
            vec![toml::Value::Float(1e-300), toml::Value::Float(1.0)]
        }
        toml::Value::Float(f) => vec![toml::Value::Float(f * 1.000_000_1)],
        _ => Vec::new(),
    }
}

fn same_bits(a: &toml::Value, b: &toml::Value) -> bool {
    match (a, b) {
        (toml::Value::Float(x), toml::Value::Float(y)) => x.to_bits() == y.to_bits(),
        (toml::Value::Integer(x), toml::Value::Integer(y)) => x == y,
        _ => false,
    }
}

#[test]
fn every_numeric_key_round_trips_through_at_and_get_bit_for_bit() {
    let mut checked = 0;
    for (name, _) in BUILT_IN {
        let base = ScenarioBase::read(name).unwrap();
        let resolved = base.at(&[]).unwrap();
        let mut leaves = Vec::new();
        numeric_leaves("", &toml::Value::Table(resolved.to_table()), &mut leaves);
        assert!(leaves.len() > 50, "{name}: {} numeric keys", leaves.len());
        let full = ScenarioBase::of(&resolved, name);
        for (key, _, _) in leaves {
            let default = full.get(&key).unwrap().clone();
            let mut refusals = Vec::new();
            let taken = nudged(&default).into_iter().find_map(|want| {
                assert!(!same_bits(&want, &default), "{name}: {key}: must change");
                match base.at(&[Override::new(key.as_str(), want.clone())]) {
                    Ok(s) => Some((want, s)),
                    Err(e) => {
                        refusals.push(e.to_string());
                        None
                    }
                }
            });
            let Some((want, scenario)) = taken else {
                panic!("{name}: {key} = {default}: no changed value taken: {refusals:?}");
            };
            // Read back from a base of the resolved scenario, and from its serialised table.
            let got = ScenarioBase::of(&scenario, name).get(&key).unwrap().clone();
            assert!(same_bits(&got, &want), "{name}: {key}: {got} != {want}");
            let got = scenario.get(&key).unwrap();
            assert!(same_bits(&got, &want), "{name}: {key}: {got} != {want}");
            checked += 1;
        }
    }
    assert!(checked > 7 * 50, "{checked} keys");
}

#[test]
fn a_base_of_a_resolved_scenario_is_its_file_reread() {
    for (name, _) in BUILT_IN {
        let s = ScenarioBase::read(name).unwrap().at(&[]).unwrap();
        let reread = ScenarioBase::from_toml(name, &s.to_toml()).unwrap();
        assert_eq!(ScenarioBase::of(&s, name).table(), reread.table(), "{name}");
        assert_eq!(reread.at(&[]).unwrap().to_toml(), s.to_toml(), "{name}");
    }
}

#[test]
fn a_typed_override_is_the_flag_a_person_types() {
    let base = ScenarioBase::read("closed-loop").unwrap();
    for (flag, typed) in [
        (
            "injector.cd_area_m2=6.5e-7",
            Override::new("injector.cd_area_m2", 6.5e-7),
        ),
        ("sensors.seed=7", Override::new("sensors.seed", 7_i64)),
        (
            "simulation.method=dopri5",
            Override::new("simulation.method", "dopri5"),
        ),
        (
            "faults.misfire_sparks=[1, 3]",
            Override::new("faults.misfire_sparks", vec![1_i64, 3]),
        ),
    ] {
        let parsed = Override::parse(flag).unwrap();
        assert_eq!(
            (&parsed.key, &parsed.value),
            (&typed.key, &typed.value),
            "{flag}"
        );
        assert_eq!(
            base.at(&[parsed]).unwrap().to_toml(),
            base.at(std::slice::from_ref(&typed)).unwrap().to_toml()
        );
        // What messages and Python show reads back to the same value.
        let shown = Override::parse(&typed.to_string()).unwrap();
        assert_eq!(shown.value, typed.value, "{typed}");
    }
}

#[test]
fn a_bad_override_is_refused_naming_it() {
    let base = ScenarioBase::read("closed-loop").unwrap();
    let e = base
        .at(&[Override::new("piston.mass_kg", "heavy")])
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("--set piston.mass_kg=\"heavy\": piston.mass_kg:"),
        "{e}"
    );
    let e = base
        .at(&[Override::new("piston.mass_kg", 1e308)])
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("--set piston.mass_kg=1e308: piston.mass_kg = 1e308: allowed"),
        "{e}"
    );
    let e = base
        .at(&[Override::new("piston.mass_kg", -1.0).given_by("start value")])
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("start value: piston.mass_kg = -1: allowed"),
        "{e}"
    );
    let e = base
        .at(&[Override::new("piston.mass_kg.x", 1.0)])
        .unwrap_err()
        .to_string();
    assert!(e.contains("piston.mass_kg"), "{e}");
    let e = Override::parse("piston.mass_kg").unwrap_err().to_string();
    assert_eq!(
        e,
        "--set piston.mass_kg: expected KEY=VALUE, e.g. piston.mass_kg=0.6"
    );
    let e = Override::parse("piston..m=1").unwrap_err().to_string();
    assert_eq!(e, "--set piston..m=1: empty key segment");
    assert_eq!(
        ScenarioBase::read("closed-loop")
            .unwrap()
            .get("piston.nope"),
        None
    );
}
