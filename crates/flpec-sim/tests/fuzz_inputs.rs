//! A bounded fuzz of the inputs a user controls (issue 11): scenario text mutated byte by
//! byte, and `--set` overrides of every key with hostile values. Loading never panics; what
//! loads runs (briefly) without panic, a run that stops never blames the plant's own stepping,
//! and a complete run reports finite balances. Runs in CI with a fixed seed (proptest's
//! `PROPTEST_CASES` raises the count for a longer session).

use proptest::prelude::*;

use flpec_sim::scenario::BUILT_IN;
use flpec_sim::{run, Scenario};

/// Every dotted key of a built-in scenario (the leaves of its resolved TOML).
fn keys() -> Vec<String> {
    fn walk(prefix: &str, v: &toml::Value, out: &mut Vec<String>) {
        match v {
            toml::Value::Table(t) => {
                for (k, v) in t {
                    let key = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(&key, v, out);
                }
            }
            _ => out.push(prefix.to_string()),
        }
    }
    let s = Scenario::load("closed-loop", &[]).unwrap();
    let v: toml::Value = toml::from_str(&s.to_toml()).unwrap();
    let mut out = Vec::new();
    walk("", &v, &mut out);
    out.extend([
        "faults.misfire_sparks".into(),
        "controller.type".into(),
        "no.such_key".into(),
    ]);
    out
}

const HOSTILE: [&str; 16] = [
    "nan",
    "inf",
    "-inf",
    "-0.0",
    "0",
    "-1",
    "1e308",
    "1e-308",
    "\"abc\"",
    "[1, 2]",
    "true",
    "{ a = 1 }",
    "0.5",
    "2",
    "1e6",
    "",
];

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        (0..HOSTILE.len()).prop_map(|i| HOSTILE[i].to_string()),
        (-12.0f64..12.0).prop_map(|e| format!("{:e}", 10f64.powf(e))),
        (-12.0f64..12.0).prop_map(|e| format!("{:e}", -(10f64.powf(e)))),
    ]
}

/// Load, and if it loads, run it for at most 3 ms.
fn exercise(source: &str, sets: &[String]) {
    let mut sets = sets.to_vec();
    sets.push("simulation.t_end_s=0.003".into());
    sets.push("simulation.max_wall_s=5".into());
    let Ok(s) = Scenario::load(source, &sets) else {
        return;
    };
    if let Ok(summary) = run(&s, &mut []) {
        // A run that stops says why in words, never as the plant's own fault.
        if let Some(f) = &summary.failure {
            assert!(!f.contains("internal error"), "{sets:?}: {f}");
        }
        if summary.complete {
            assert!(summary.mass_balance.relative.is_finite(), "{sets:?}");
            assert!(summary.energy_balance.relative.is_finite(), "{sets:?}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 160,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(20261216),
        ..ProptestConfig::default()
    })]

    #[test]
    fn hostile_overrides_never_panic(
        scenario in 0..BUILT_IN.len(),
        picks in proptest::collection::vec((any::<proptest::sample::Index>(), value()), 1..4),
    ) {
        let keys = keys();
        let sets: Vec<String> = picks
            .into_iter()
            .map(|(i, v)| format!("{}={v}", keys[i.index(keys.len())]))
            .collect();
        exercise(BUILT_IN[scenario].0, &sets);
    }

    #[test]
    fn mutated_scenario_text_never_panics(
        scenario in 0..BUILT_IN.len(),
        edits in proptest::collection::vec((any::<proptest::sample::Index>(), any::<u8>()), 1..6),
    ) {
        let mut bytes = BUILT_IN[scenario].1.as_bytes().to_vec();
        for (i, b) in edits {
            let at = i.index(bytes.len());
            match b % 3 {
                0 => { bytes.remove(at); }
                1 => bytes.insert(at, b" =[]\"\n.#1e-"[usize::from(b) % 11]),
                _ => bytes[at] = b,
            }
        }
        let text = String::from_utf8_lossy(&bytes).into_owned();
        if let Ok(s) = Scenario::from_toml("fuzz.toml", &text, &["simulation.t_end_s=0.003".into()]) {
            let _ = run(&s, &mut []);
        }
    }
}
