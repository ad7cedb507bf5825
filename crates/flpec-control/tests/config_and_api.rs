//! Configuration validation, the small API types, and the no_std / no-allocation guarantees.

use flpec_control::{Config, ConfigError, Event, IterativeController, Mode, Observed, Recovery};

#[test]
fn defaults_are_model_section_10_and_validate() {
    let c = Config::default();
    assert_eq!(c.sample_period_s, 1e-4);
    assert_eq!(c.atmosphere_pressure_pa, 101_325.0);
    assert_eq!(c.supply_pressure_pa, 653_000.0);
    assert_eq!(c.initial_injection_s, 0.040);
    assert_eq!(c.small_gain_s_per_pa, 6e-8);
    assert_eq!(c.large_gain_s_per_pa, 1e-7);
    assert_eq!((c.injection_min_s, c.injection_max_s), (0.005, 0.080));
    assert_eq!(c.exhaust_duration_s, None);
    assert_eq!(c.detection.hysteresis_pa, 2800.0);
    assert_eq!(c.detection.timeout_s, 0.060);
    assert_eq!(c.detection.no_pump_arming_pa, 20_000.0);
    assert_eq!(c.detection.rest_duration_s, 0.020);
    assert_eq!(c.validate(), Ok(()));
    assert!((Config::hysteresis_for_noise(930.0) - 2790.0).abs() < 1e-9);
}

/// Each field set to a bad value is rejected with that field's name.
#[test]
fn every_field_is_range_checked_and_named() {
    type Set = fn(&mut Config);
    let cases: [(&str, Set); 26] = [
        ("sample_period_s", |c| c.sample_period_s = 0.0),
        ("sample_period_s", |c| c.sample_period_s = 1e-7),
        ("sample_period_s", |c| c.sample_period_s = f64::NAN),
        ("atmosphere_pressure_pa", |c| {
            c.atmosphere_pressure_pa = -1.0
        }),
        ("supply_pressure_pa", |c| c.supply_pressure_pa = 101_325.0),
        ("supply_pressure_pa", |c| {
            c.supply_pressure_pa = f64::INFINITY
        }),
        ("initial_injection_s", |c| c.initial_injection_s = 0.09),
        ("initial_injection_s", |c| c.initial_injection_s = 0.001),
        ("small_gain_s_per_pa", |c| c.small_gain_s_per_pa = -6e-8),
        ("large_gain_s_per_pa", |c| c.large_gain_s_per_pa = f64::NAN),
        ("injection_min_s", |c| c.injection_min_s = 0.0),
        ("injection_min_s", |c| c.injection_min_s = 5e-5),
        ("injection_max_s", |c| c.injection_max_s = 0.004),
        ("injection_max_s", |c| c.injection_max_s = 2.0),
        ("exhaust_duration_s", |c| c.exhaust_duration_s = Some(-0.01)),
        ("exhaust_duration_s", |c| {
            c.exhaust_duration_s = Some(f64::NAN)
        }),
        ("detection_hysteresis_pa", |c| {
            c.detection.hysteresis_pa = 0.0
        }),
        ("detection_hysteresis_pa", |c| {
            c.detection.hysteresis_pa = 200e3
        }),
        ("timeout_s", |c| c.detection.timeout_s = 5e-4),
        ("timeout_s", |c| c.detection.timeout_s = f64::INFINITY),
        ("no_pump_arming_pa", |c| {
            c.detection.no_pump_arming_pa = -1.0
        }),
        ("no_pump_arming_pa", |c| c.detection.no_pump_arming_pa = 1e6),
        ("no_pump_arming_pa", |c| {
            c.detection.no_pump_arming_pa = f64::NAN
        }),
        ("rest_duration_s", |c| c.detection.rest_duration_s = 0.0),
        ("rest_duration_s", |c| c.detection.rest_duration_s = 0.1),
        ("rest_duration_s", |c| {
            c.detection.rest_duration_s = f64::NAN
        }),
    ];
    for (field, set) in cases {
        let mut c = Config::default();
        set(&mut c);
        let e = c.validate().expect_err(field);
        assert_eq!(e.field, field);
        assert!(IterativeController::new(c).is_err(), "{field}");
        let text = e.to_string();
        assert!(text.contains(field), "{text}");
    }
}

#[test]
fn config_error_message_gives_value_and_range() {
    let c = Config {
        injection_max_s: 2.0,
        ..Config::default()
    };
    let e: ConfigError = c.validate().unwrap_err();
    assert_eq!((e.value, e.min, e.max), (2.0, 0.005, 1.0));
    assert_eq!(e.unit, "s");
    assert_eq!(
        e.to_string(),
        "controller setting injection_max_s = 2 s is out of range: allowed [0.005, 1] s \
         (min is injection_min_s)"
    );
    let e = Config {
        supply_pressure_pa: 1e5,
        ..Config::default()
    }
    .validate()
    .unwrap_err();
    assert!(
        e.to_string().contains("allowed (101325, 100000000] Pa"),
        "{e}"
    );
    // Usable as a std error (e.g. with thiserror's #[from]).
    let boxed: Box<dyn std::error::Error> = Box::new(e);
    assert!(boxed
        .to_string()
        .starts_with("controller setting supply_pressure_pa"));
}

#[test]
fn valid_edge_values_are_accepted() {
    let c = Config {
        exhaust_duration_s: Some(0.0),
        small_gain_s_per_pa: 0.0,
        injection_min_s: 0.080,
        initial_injection_s: 0.080,
        ..Config::default()
    };
    assert_eq!(c.validate(), Ok(()));
    // An exhaust of 0 never opens.
    let mut ctl = IterativeController::new(c).unwrap();
    for n in 0..3000 {
        let t = n as f64 * 1e-4;
        let out = ctl.on_sample(&flpec_control::Sample {
            t_s: t,
            pc_pa: 101_325.0,
            pe_pa: 101_325.0,
            pp_pa: 101_325.0,
            ps_pa: f64::NAN,
        });
        assert!(!out.commands.exhaust_open && !out.events.exhaust_opened);
    }
    assert_eq!(ctl.config(), &c);
}

#[test]
fn names_for_logs_are_distinct_snake_case() {
    let mut names: Vec<&str> = Event::ALL.iter().map(|e| e.as_str()).collect();
    names.extend(
        [
            Recovery::NoStrokeEndTimeout,
            Recovery::NoSparkConditionTimeout,
        ]
        .map(|r| r.as_str()),
    );
    names.extend(
        [
            Mode::StartupInjection,
            Mode::PowerStroke,
            Mode::Injecting,
            Mode::AwaitingSpark,
        ]
        .map(|m| m.as_str()),
    );
    for n in &names {
        assert!(n.chars().all(|c| c.is_ascii_lowercase() || c == '_'), "{n}");
    }
    let mut sorted = names.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), names.len());
}

#[test]
fn observed_iterates_its_events_in_order() {
    let o = Observed {
        spark: true,
        injection_ended: true,
        cycle_completed: true,
        recovery: Some(Recovery::NoSparkConditionTimeout),
        ..Observed::default()
    };
    let v: Vec<Event> = o.iter().collect();
    assert_eq!(
        v,
        vec![
            Event::Recovery,
            Event::InjectionEnded,
            Event::CycleCompleted,
            Event::Spark
        ]
    );
    assert!(!o.is_empty() && Observed::default().is_empty());
    assert!(!o.end_of_stroke());
    assert!(Observed {
        stroke_peak: true,
        ..Observed::default()
    }
    .end_of_stroke());
}

/// The crate is `#![no_std]` (so it cannot use std, and every build of it proves that), has
/// no dependency at all and never names `alloc`: stepping cannot allocate.
#[test]
fn crate_is_no_std_without_dependencies_or_alloc() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let lib = std::fs::read_to_string(format!("{dir}/src/lib.rs")).unwrap();
    assert_eq!(lib.lines().next(), Some("#![no_std]"));
    // Every source file, module folders included.
    let mut folders = vec![std::path::PathBuf::from(format!("{dir}/src"))];
    let mut files = 0;
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(folder).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                folders.push(path);
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            for word in ["extern crate alloc", "alloc::", "extern crate std", "std::"] {
                assert!(!text.contains(word), "{} names {word}", path.display());
            }
            files += 1;
        }
    }
    assert!(files > 10, "{files} source files");
    let manifest = std::fs::read_to_string(format!("{dir}/Cargo.toml")).unwrap();
    let deps = manifest
        .split("[dependencies]")
        .nth(1)
        .expect("a [dependencies] table");
    let first_entry = deps
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'));
    assert!(
        first_entry.is_none_or(|l| l.starts_with('[')),
        "flpec-control has a dependency: {first_entry:?}"
    );
    // The controller is a plain fixed-size value.
    assert!(std::mem::size_of::<IterativeController>() < 1024);
    // Three 16-sample means (P_p, P_c, P_s) and two cycle records make most of it.
    assert!(std::mem::size_of::<flpec_control::PulsePauseController>() < 1536);
}
