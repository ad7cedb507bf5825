//! One owner per key, met through the binary: a key's range is the same whichever side of it
//! a value falls, an unknown spelling of a string-valued key is refused with the allowed
//! ones, and the plant keys that had no bounds have them.

#[allow(dead_code)] // fresh_dir: no test here writes a folder
mod common;

use common::flpec;

/// `flpec check closed-loop --set FLAG`: exit 2 and the message (stderr).
fn refused(scenario: &str, flag: &str) -> String {
    let out = flpec(&["check", scenario, "--set", flag]);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{flag}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains(&format!("--set {flag}")),
        "the flag is named: {err}"
    );
    err
}

#[test]
fn gamma_c_below_and_above_its_range_is_refused_with_one_range() {
    let low = refused("closed-loop", "gas.gamma_c=1.005");
    let high = refused("closed-loop", "gas.gamma_c=1.69");
    for e in [&low, &high] {
        assert!(e.contains("gas.gamma_c"), "{e}");
        assert!(e.trim_end().ends_with("allowed [1.01, 1.67]"), "{e}");
    }
}

#[test]
fn an_unknown_enum_spelling_is_refused_with_the_allowed_list() {
    for (flag, allowed) in [
        (
            "controller.supply_pressure_source=sensr",
            ["`fixed`", "`sensor`"].as_slice(),
        ),
        (
            "controller.type=iterativ",
            &["`iterative`", "`schedule`", "`on-demand`"],
        ),
        ("injector.source=tank", &["`supply`", "`reservoir`"]),
        (
            "combustion.charge_basis=all",
            &["`chamber_mass`", "`injected_mass`"],
        ),
        (
            "kind=closedloop",
            &["`injection`", "`open-combustion`", "`closed-loop`"],
        ),
    ] {
        let e = refused("closed-loop", flag);
        let key = flag.split('=').next().unwrap();
        assert!(e.contains(key), "{e}");
        for a in allowed {
            assert!(e.contains(a), "{flag}: {a} not named: {e}");
        }
    }
    // The spellings that exist are taken.
    for flag in [
        "controller.supply_pressure_source=fixed",
        "controller.supply_pressure_source=sensor",
    ] {
        let out = flpec(&["check", "closed-loop", "--set", flag]);
        assert_eq!(out.status.code(), Some(0), "{flag}");
    }
}

#[test]
fn plant_keys_without_bounds_before_are_bounded() {
    for (scenario, flag, allowed) in [
        (
            "air-supply",
            "reservoir.initial_temperature_k=1",
            "[150, 600] K",
        ),
        (
            "air-supply",
            "reservoir.initial_temperature_k=1e9",
            "[150, 600] K",
        ),
        (
            "closed-loop",
            "pump.cracking_pa=9223372036854775807",
            "[0, 1e6] Pa",
        ),
        (
            "closed-loop",
            "exhaust_valve.spring_n_per_m=0",
            "[2, 2e6] N/m",
        ),
    ] {
        let e = refused(scenario, flag);
        assert!(
            e.trim_end().ends_with(&format!("allowed {allowed}")),
            "{flag}: {e}"
        );
    }
}
