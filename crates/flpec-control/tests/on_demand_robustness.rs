//! The pulse-pause controller under bad input: its settings validated field by field, a
//! missing reservoir sensor, and long runs of nonsense that must never yield NaN, an absurd
//! command or a stall.

mod common;

use common::toy::*;
use common::*;
use flpec_control::{
    Controller, CycleRecord, Event, PulsePauseConfig, PulsePauseController, PulsePauseMode,
    Recovery, Sample,
};

#[test]
fn defaults_validate_and_are_documented_values() {
    let c = PulsePauseConfig::default();
    assert_eq!(c.validate(), Ok(()));
    assert_eq!((c.set_point_pa, c.band_pa), (620e3, 30e3));
    assert_eq!((c.lower_edge_pa(), c.upper_edge_pa()), (605e3, 635e3));
    assert_eq!(c.reservoir_sensor_hold_s, 0.100);
    assert_eq!(c.initial_injection_s, 0.040);
    assert_eq!((c.injection_min_s, c.injection_max_s), (0.005, 0.080));
    assert_eq!((c.pumping_margin_pa, c.margin_gain_s_per_pa), (60e3, 1e-7));
    assert_eq!(c.injection_step_max_s, 0.005);
    assert_eq!(c.exhaust_duration_s, None);
    assert_eq!(
        (c.detection.hysteresis_pa, c.detection.timeout_s),
        (2800.0, 0.060)
    );
    assert_eq!(
        (c.detection.no_pump_arming_pa, c.detection.rest_duration_s),
        (20e3, 0.020)
    );
    assert_eq!(
        (c.misfire_window_s, c.ignition_rise_pa, c.max_resparks),
        (0.005, 10e3, 2)
    );
}

#[test]
fn every_field_is_range_checked_and_named() {
    type Set = fn(&mut PulsePauseConfig);
    let cases: [(&str, Set); 33] = [
        ("sample_period_s", |c| c.sample_period_s = 0.0),
        ("sample_period_s", |c| c.sample_period_s = f64::NAN),
        ("atmosphere_pressure_pa", |c| c.atmosphere_pressure_pa = 1e7),
        ("set_point_pa", |c| c.set_point_pa = 101_325.0),
        ("set_point_pa", |c| c.set_point_pa = f64::INFINITY),
        ("band_pa", |c| c.band_pa = -1.0),
        ("band_pa", |c| c.band_pa = 600e3),
        ("reservoir_sensor_hold_s", |c| {
            c.reservoir_sensor_hold_s = 0.0
        }),
        ("reservoir_sensor_hold_s", |c| {
            c.reservoir_sensor_hold_s = 11.0
        }),
        ("injection_min_s", |c| c.injection_min_s = 0.0),
        ("injection_max_s", |c| c.injection_max_s = 0.004),
        ("initial_injection_s", |c| c.initial_injection_s = 0.09),
        ("initial_injection_s", |c| c.initial_injection_s = f64::NAN),
        ("pumping_margin_pa", |c| c.pumping_margin_pa = -1.0),
        ("pumping_margin_pa", |c| c.pumping_margin_pa = 1e6),
        ("margin_gain_s_per_pa", |c| c.margin_gain_s_per_pa = -1e-7),
        ("margin_gain_s_per_pa", |c| c.margin_gain_s_per_pa = 1e-3),
        ("injection_step_max_s", |c| c.injection_step_max_s = -0.001),
        ("injection_step_max_s", |c| c.injection_step_max_s = 0.1),
        ("exhaust_duration_s", |c| c.exhaust_duration_s = Some(-1.0)),
        ("exhaust_duration_s", |c| {
            c.exhaust_duration_s = Some(f64::NAN)
        }),
        ("detection_hysteresis_pa", |c| {
            c.detection.hysteresis_pa = 0.0
        }),
        ("detection_hysteresis_pa", |c| {
            c.detection.hysteresis_pa = 200e3
        }),
        ("timeout_s", |c| c.detection.timeout_s = 1e-4),
        ("no_pump_arming_pa", |c| {
            c.detection.no_pump_arming_pa = -1.0
        }),
        ("rest_duration_s", |c| c.detection.rest_duration_s = 0.1),
        ("misfire_window_s", |c| c.misfire_window_s = 1e-4),
        ("misfire_window_s", |c| c.misfire_window_s = 0.031),
        ("misfire_window_s", |c| c.misfire_window_s = f64::NAN),
        ("ignition_rise_pa", |c| c.ignition_rise_pa = 1000.0),
        ("ignition_rise_pa", |c| c.ignition_rise_pa = 1e8),
        ("ignition_rise_pa", |c| c.ignition_rise_pa = f64::NAN),
        ("max_resparks", |c| c.max_resparks = 11),
    ];
    for (field, set) in cases {
        let mut c = PulsePauseConfig::default();
        set(&mut c);
        let e = c.validate().expect_err(field);
        assert_eq!(e.field, field);
        assert!(PulsePauseController::new(c).is_err(), "{field}");
        assert!(e.to_string().contains(field), "{e}");
    }
}

#[test]
fn errors_give_the_value_and_the_range() {
    let e = PulsePauseConfig {
        misfire_window_s: 0.05,
        ..PulsePauseConfig::default()
    }
    .validate()
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "controller setting misfire_window_s = 0.05 s is out of range: allowed [0.0002, 0.03] s \
         (range is 2 sample_period_s..timeout_s / 2)"
    );
    let e = PulsePauseConfig {
        max_resparks: 20,
        ..PulsePauseConfig::default()
    }
    .validate()
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "controller setting max_resparks = 20 re-sparks is out of range: allowed [0, 10] re-sparks"
    );
    // Edge values are accepted: a zero band, a zero margin, no re-sparks, a frozen law.
    let edges = PulsePauseConfig {
        band_pa: 0.0,
        pumping_margin_pa: 0.0,
        max_resparks: 0,
        injection_step_max_s: 0.0,
        margin_gain_s_per_pa: 0.0,
        ..PulsePauseConfig::default()
    };
    assert_eq!(edges.validate(), Ok(()));
}

#[test]
fn a_controller_like_any_other() {
    let mut c: Box<dyn Controller> =
        Box::new(PulsePauseController::new(PulsePauseConfig::default()).unwrap());
    assert_eq!(c.name(), "on-demand");
    let s = Sample {
        t_s: 0.0,
        pc_pa: P_ATM,
        pe_pa: P_ATM,
        pp_pa: P_ATM,
        ps_pa: 500e3,
    };
    assert!(c.on_sample(&s).commands.injector_open);
    assert!(c.take_completed_cycle().is_none() && c.current_cycle().is_none());
    // Log names: distinct snake_case.
    let mut names: Vec<&str> = Event::ALL.iter().map(|e| e.as_str()).collect();
    names.extend(
        [
            Recovery::NoStrokeEndTimeout,
            Recovery::NoSparkConditionTimeout,
            Recovery::ResparksExhausted,
            Recovery::ReservoirSensorLost,
        ]
        .map(|r| r.as_str()),
    );
    let modes = [
        PulsePauseMode::Paused,
        PulsePauseMode::Injecting,
        PulsePauseMode::AwaitingSpark,
        PulsePauseMode::PowerStroke,
    ];
    let mut mode_names: Vec<&str> = modes.iter().map(|m| m.as_str()).collect();
    for n in names.iter().chain(&mode_names) {
        assert!(n.chars().all(|c| c.is_ascii_lowercase() || c == '_'), "{n}");
    }
    let total = names.len();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), total);
    mode_names.dedup();
    assert_eq!(mode_names.len(), 4);
}

#[test]
fn without_a_reservoir_reading_it_never_starts() {
    let cfg = PulsePauseConfig::default();
    let mut c = PulsePauseController::new(cfg).unwrap();
    let mut toy = Toy::infinite(500e3);
    toy.ps_sensor = |_, _| f64::NAN;
    toy.run(&mut c, 5_000);
    assert!(toy
        .steps
        .iter()
        .all(|s| s.out.commands == Default::default()));
    let lost = toy.at(|o| o.events.recovery == Some(Recovery::ReservoirSensorLost));
    assert_eq!(lost, vec![1000]); // once, reservoir_sensor_hold_s after the first sample
    assert_eq!(c.mode(), PulsePauseMode::Paused);
    assert_eq!(c.reservoir_pressure_pa(), None);
}

#[test]
fn a_lost_reservoir_sensor_pauses_at_the_next_end_of_stroke_and_it_resumes_on_return() {
    // The reservoir (infinite, 500 kPa: always below the band) goes unread from 0.5 s to 1 s.
    let mut c = PulsePauseController::new(PulsePauseConfig::default()).unwrap();
    let mut toy = Toy::infinite(500e3);
    toy.ps_sensor = |n, x| {
        if (5000..10_000).contains(&n) {
            f64::NAN
        } else {
            x
        }
    };
    let mut recs: Vec<CycleRecord> = Vec::new();
    for _ in 0..15_000 {
        if toy.step(&mut c).out.events.cycle_completed {
            recs.push(c.take_completed_cycle().unwrap());
        }
    }
    let lost = toy.at(|o| o.events.recovery == Some(Recovery::ReservoirSensorLost));
    assert_eq!(lost.len(), 1);
    assert!(
        lost[0] > 5000 + 1000 - 2 && lost[0] <= 5000 + 1000,
        "{lost:?}"
    );
    // The cycle under way is finished, then it pauses at its end of stroke...
    let pause = toy.at(|o| o.events.pause);
    assert_eq!(pause.len(), 1);
    assert!(pause[0] >= lost[0] && toy.steps[pause[0]].out.events.end_of_stroke());
    // ...until the sensor reads again (below the band): it resumes there.
    assert_eq!(toy.at(|o| o.events.resume), vec![0, 10_000]);
    assert!(toy.steps[pause[0] + 1..10_000]
        .iter()
        .all(|s| !s.out.commands.injector_open));
    // Meanwhile the detections used the last reading: every cycle pumped.
    assert!(recs.iter().all(|r| r.pumped == Some(true)));
}

/// A stream of nonsense, as the paper's controller's robustness test uses.
fn extreme_value(rng: &mut Rng) -> f64 {
    match rng.next_u64() % 12 {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => f64::NEG_INFINITY,
        3 => f64::MAX,
        4 => -f64::MAX,
        5 => 0.0,
        6 => -1e6,
        7 => 1e12,
        8 => 620e3 + rng.range(-1e4, 1e4),
        9 => P_ATM + rng.range(-1e4, 1e4),
        _ => rng.range(-1e7, 1e7),
    }
}

fn check_record(r: &CycleRecord, cfg: &PulsePauseConfig) {
    let finite = |x: Option<f64>| x.map_or(true, f64::is_finite);
    assert!(r.t_spark_s.is_finite());
    assert!(finite(r.max_pp_pa) && finite(r.pe_at_pump_end_pa) && finite(r.t_end_of_stroke_s));
    assert!(finite(r.next_injection_s) && finite(r.period_s) && finite(r.t_injection_end_s));
    let bounded = |x: f64| x >= cfg.injection_min_s && x <= cfg.injection_max_s;
    assert!(bounded(r.injection_duration_s), "{r:?}");
    assert!(r.next_injection_s.map_or(true, bounded), "{r:?}");
    assert!(r.resparks <= cfg.max_resparks);
}

/// Runs nonsense on every channel but `P_s`, which `ps` gives; checks every output.
/// Returns the longest run of samples without a spark.
fn nonsense_run(seed: u64, ps: impl Fn(&mut Rng, usize) -> f64) -> usize {
    let cfg = PulsePauseConfig::default();
    let mut rng = Rng::new(seed);
    let mut c = PulsePauseController::new(cfg).unwrap();
    let mut t = 0.0;
    let (mut last_spark, mut max_gap, mut open_run, mut sparks) = (0usize, 0, 0, 0);
    for n in 0..200_000 {
        t = match rng.next_u64() % 50 {
            0 => f64::NAN,
            1 => t,
            2 => t - 1.0,
            3 => t + 0.5,
            _ => t + DT,
        };
        let t_in = t;
        if !t.is_finite() {
            t = n as f64 * DT;
        }
        // Stretches of one regime: nonsense, huge strokes, nothing moving, a sine.
        let regime = (n / 3000) % 4;
        let pp = match regime {
            0 => extreme_value(&mut rng),
            1 => {
                if (n / 300) % 2 == 0 {
                    1e7
                } else {
                    0.0
                }
            }
            2 => P_ATM,
            _ => P_ATM + 1e5 * ((n as f64) * 0.0123).sin(),
        };
        let out = c.on_sample(&Sample {
            t_s: t_in,
            pc_pa: extreme_value(&mut rng),
            pe_pa: extreme_value(&mut rng),
            pp_pa: pp,
            ps_pa: ps(&mut rng, n),
        });
        let k = out.commands;
        assert!(
            !(k.spark && k.injector_open),
            "spark into an open injector at {n}"
        );
        open_run = if k.injector_open { open_run + 1 } else { 0 };
        assert!(open_run <= 800, "injector open {open_run} samples");
        if k.spark {
            sparks += 1;
            max_gap = max_gap.max(n - last_spark);
            last_spark = n;
        }
        if out.events.cycle_completed {
            check_record(&c.take_completed_cycle().unwrap(), &cfg);
        }
        if let Some(r) = c.current_cycle() {
            check_record(&r, &cfg);
        }
        let td = c.injection_duration_s();
        assert!(td.is_finite() && td >= cfg.injection_min_s && td <= cfg.injection_max_s);
        assert!(c.reservoir_pressure_pa().map_or(true, f64::is_finite));
    }
    assert!(sparks > 0);
    max_gap
}

#[test]
fn nonsense_with_a_low_reservoir_never_stalls() {
    // P_s valid and below the band: the engine must keep firing. The longest cycle: three
    // misfire windows and re-sparks (15.3 ms), the stroke timeout (60 ms), the longest
    // injection (80 ms) and the spark timeout (60 ms).
    let gap = nonsense_run(11, |rng, _| 500e3 + rng.range(-5e3, 5e3));
    assert!(
        gap <= 153 + 600 + 800 + 600 + 1,
        "{gap} samples without a spark"
    );
}

#[test]
fn nonsense_everywhere_stays_bounded() {
    // P_s nonsense too: pauses and resumes at random, but never NaN nor an absurd command.
    nonsense_run(12, |rng, _| extreme_value(rng));
    // And P_s dead for stretches, then low again.
    nonsense_run(13, |rng, n| {
        if (n / 7000) % 2 == 0 {
            f64::NAN
        } else {
            500e3 + rng.range(-5e3, 5e3)
        }
    });
}
