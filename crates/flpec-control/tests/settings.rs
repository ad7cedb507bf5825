//! The by-name setter (`flpec_control::settings`): every key sets its field, every refusal
//! names the key and its range and changes nothing, and the ranges it states agree with
//! `validate`.

use flpec_control::settings::{ControllerKind, SetError, Settings};
use flpec_control::{
    Controller, IterativeController, PulsePauseController, Sample, SupplyPressureSource,
};

const KINDS: [ControllerKind; 2] = [ControllerKind::Iterative, ControllerKind::OnDemand];

fn message(e: SetError) -> String {
    e.to_string()
}

#[test]
fn every_key_sets_its_field_and_keeps_settings_valid() {
    for kind in KINDS {
        for key in kind.keys() {
            let mut s = Settings::new(kind);
            let before = s;
            // A value inside every range at the defaults: the default itself, moved a little.
            let value = match key.name {
                "supply_pressure_source" => 1.0,
                "max_resparks" => 3.0,
                "exhaust_duration_s" => 0.01,
                _ => {
                    let d = default_of(&before, key.name);
                    if d == 0.0 {
                        1e-9
                    } else {
                        d * 1.01
                    }
                }
            };
            s.set(key.name, value)
                .unwrap_or_else(|e| panic!("{}: {e}", key.name));
            assert_ne!(s, before, "{} changed nothing", key.name);
            if key.name != "supply_pressure_source" && key.name != "max_resparks" {
                assert_eq!(default_of(&s, key.name), value, "{}", key.name);
            }
            s.controller().unwrap();
        }
    }
}

/// The field `name` of `s`, read through the setter's own table of names (by Debug text,
/// so that this test does not repeat the setter's match). The key `detection_hysteresis_pa`
/// is the field `hysteresis_pa` of the shared `Detection`; the other keys are field names.
fn default_of(s: &Settings, name: &str) -> f64 {
    let text = format!("{s:?}");
    let name = match name {
        "detection_hysteresis_pa" => "hysteresis_pa",
        other => other,
    };
    let start = text
        .find(&format!("{name}: "))
        .unwrap_or_else(|| panic!("{name} not in {text}"))
        + name.len()
        + 2;
    let rest = &text[start..];
    let rest = rest.strip_prefix("Some(").unwrap_or(rest);
    let end = rest.find([',', ' ', ')', '}']).unwrap();
    rest[..end].parse().unwrap()
}

#[test]
fn far_out_of_range_and_non_finite_values_are_refused_naming_the_key() {
    for kind in KINDS {
        for (i, key) in kind.keys().iter().enumerate() {
            for value in [f64::NAN, f64::INFINITY, -1e30, 1e30, 0.5] {
                let mut s = Settings::new(kind);
                let before = s;
                let Err(e) = s.set(key.name, value) else {
                    // 0.5 is allowed for some (a duration, a margin, a pressure ratio).
                    assert_eq!(value, 0.5, "{} = {value} accepted", key.name);
                    continue;
                };
                assert_eq!(
                    s, before,
                    "{}: a refused set changed the settings",
                    key.name
                );
                let SetError::OutOfRange {
                    key: k,
                    index,
                    error,
                    ..
                } = e
                else {
                    panic!("{}: {e:?}", key.name)
                };
                assert_eq!((k.name, index), (key.name, i));
                let text = message(e);
                assert!(
                    text.starts_with(&format!(
                        "{} controller setting {} = ",
                        kind.as_str(),
                        key.name
                    )),
                    "{text}"
                );
                assert!(text.contains(key.allowed), "{text}");
                if let Some(error) = error {
                    // A value far out is refused by its own range, not another's.
                    if value.abs() > 1.0 {
                        assert_eq!(error.field, key.name, "{text}");
                    }
                }
            }
        }
    }
}

#[test]
fn allowed_ranges_agree_with_validate() {
    // For each key whose own range has numeric ends: a value just inside each end is
    // accepted (when the end is inclusive) and just outside refused.
    for kind in KINDS {
        for key in kind.keys() {
            let Some((lo_inclusive, lo, hi, hi_inclusive)) = numeric_range(key.allowed) else {
                continue;
            };
            let check = |v: f64, ok: bool| {
                let mut s = Settings::new(kind);
                let r = s.set(key.name, v);
                if ok {
                    // Another field's range may still refuse an end; then it is not this key's.
                    if let Err(SetError::OutOfRange { error: Some(e), .. }) = r {
                        assert_ne!(e.field, key.name, "{} = {v}: {e}", key.name);
                    }
                } else {
                    assert!(
                        r.is_err(),
                        "{} = {v} accepted, allowed {}",
                        key.name,
                        key.allowed
                    );
                }
            };
            check(lo, lo_inclusive);
            check(hi, hi_inclusive);
            check(lo - lo.abs().max(1e-300) * 1e-9, false);
            check(hi + hi.abs().max(1e-300) * 1e-9, false);
        }
    }
}

/// `[a, b]` (or with `(`/`)`) at the start of `allowed`, both ends numbers.
fn numeric_range(allowed: &str) -> Option<(bool, f64, f64, bool)> {
    let lo_inclusive = match allowed.as_bytes().first()? {
        b'[' => true,
        b'(' => false,
        _ => return None,
    };
    let close = allowed.find([']', ')'])?;
    let hi_inclusive = allowed.as_bytes()[close] == b']';
    let inner: Vec<&str> = allowed[1..close].split(", ").collect();
    let [lo, hi] = inner[..] else { return None };
    Some((
        lo_inclusive,
        lo.parse().ok()?,
        hi.parse().ok()?,
        hi_inclusive,
    ))
}

#[test]
fn a_set_that_breaks_another_range_names_both() {
    let mut s = Settings::new(ControllerKind::Iterative);
    let e = s.set("injection_min_s", 0.09).unwrap_err();
    assert_eq!(
        message(e),
        "iterative controller setting injection_min_s = 0.09 is out of range: allowed \
         [sample_period_s, 1] s, at most injection_max_s and initial_injection_s (it would \
         leave controller setting injection_max_s = 0.08 s is out of range: allowed [0.09, \
         1] s (min is injection_min_s))"
    );
    // Making room first works.
    s.set("injection_max_s", 0.1).unwrap();
    s.set("initial_injection_s", 0.095).unwrap();
    s.set("injection_min_s", 0.09).unwrap();
}

#[test]
fn unknown_keys_and_the_other_controllers_keys_are_refused() {
    let mut s = Settings::new(ControllerKind::Iterative);
    for key in [
        "band_pa",
        "",
        "small_gain",
        "controller.small_gain_s_per_pa",
        "type",
    ] {
        assert_eq!(
            s.set(key, 1.0),
            Err(SetError::UnknownKey {
                kind: ControllerKind::Iterative
            })
        );
    }
    let text = message(s.set("band_pa", 1.0).unwrap_err());
    assert!(text
        .starts_with("not a setting of the iterative controller; its settings: sample_period_s, "));
    assert!(text.ends_with("rest_duration_s, supply_pressure_source"));
    let mut s = Settings::new(ControllerKind::OnDemand);
    assert!(matches!(
        s.set("small_gain_s_per_pa", 1e-8),
        Err(SetError::UnknownKey { .. })
    ));
    assert!(matches!(
        s.set("supply_pressure_source", 1.0),
        Err(SetError::UnknownKey { .. })
    ));
}

#[test]
fn choices_and_whole_numbers() {
    let mut s = Settings::new(ControllerKind::Iterative);
    for bad in [0.5, 2.0, -1.0, f64::NAN] {
        assert!(matches!(
            s.set("supply_pressure_source", bad),
            Err(SetError::OutOfRange { error: None, .. })
        ));
    }
    s.set("supply_pressure_source", 1.0).unwrap();
    let Settings::Iterative {
        supply_pressure_source,
        ..
    } = s
    else {
        unreachable!()
    };
    assert_eq!(supply_pressure_source, SupplyPressureSource::Sensor);
    let mut s = Settings::new(ControllerKind::OnDemand);
    for bad in [2.5, -1.0, f64::NAN, 1e10] {
        assert!(
            matches!(
                s.set("max_resparks", bad),
                Err(SetError::OutOfRange { error: None, .. })
            ),
            "{bad}"
        );
    }
    assert!(matches!(
        s.set("max_resparks", 11.0),
        Err(SetError::OutOfRange { error: Some(_), .. })
    ));
    s.set("max_resparks", 0.0).unwrap();
    let Settings::OnDemand(c) = s else {
        unreachable!()
    };
    assert_eq!(c.max_resparks, 0);
}

#[test]
fn messages_end_in_one_nul() {
    for kind in KINDS {
        for key in kind.keys() {
            assert!(key.message_nul.ends_with('\0'));
            assert!(!key.message().contains('\0'));
            assert_eq!(
                key.message(),
                format!(
                    "{} controller setting {} is out of range: allowed {}",
                    kind.as_str(),
                    key.name,
                    key.allowed
                )
            );
        }
    }
}

#[test]
fn any_controller_steps_as_the_one_it_holds() {
    let rest = 101_325.0;
    for kind in KINDS {
        let s = Settings::new(kind);
        let mut any = s.controller().unwrap();
        let mut direct: Box<dyn Controller> = match s {
            Settings::Iterative { config, .. } => {
                Box::new(IterativeController::new(config).unwrap())
            }
            Settings::OnDemand(c) => Box::new(PulsePauseController::new(c).unwrap()),
        };
        assert_eq!(any.name(), kind.as_str());
        for k in 0..2000 {
            let sample = Sample {
                t_s: k as f64 * 1e-4,
                pc_pa: rest,
                pe_pa: rest,
                pp_pa: rest + (k as f64 * 0.01).sin() * 1e5,
                ps_pa: 5e5,
            };
            assert_eq!(any.on_sample(&sample), direct.on_sample(&sample), "{k}");
            assert_eq!(any.take_completed_cycle(), direct.take_completed_cycle());
        }
    }
}

#[test]
fn the_built_in_hysteresis_has_the_bits_the_host_computes() {
    // 3 x the filtered noise of the scenarios' pump sensor, as flpec-sim computes it
    // (flpec-control-c's tests/defaults.rs compares every field with the scenarios).
    for kind in [ControllerKind::Iterative, ControllerKind::OnDemand] {
        let h = match Settings::built_in(kind) {
            Settings::Iterative { config, .. } => config.detection.hysteresis_pa,
            Settings::OnDemand(config) => config.detection.hysteresis_pa,
        };
        assert_eq!(h.to_bits(), 0x40A5_B285_56A2_88EC, "{}", kind.as_str());
    }
}
