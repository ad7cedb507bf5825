//! The paper's law with `P_s` read from the reservoir sensor
//! ([`SupplyPressureSource::Sensor`]): the same rules against the sensed `P_s` of each sample;
//! the default ([`SupplyPressureSource::Fixed`]) ignores the sensor.

mod common;

use common::*;
use flpec_control::{Config, Event, IterativeController, Output, Sample, SupplyPressureSource};

/// A stroke that peaks at 560 kPa 10 ms after the spark, above a 500 kPa reservoir and below
/// the nominal 653 kPa, and falls back in 10 ms.
fn low_stroke(p0: f64) -> Stroke {
    Stroke {
        peak_pa: 560e3,
        rise_s: 0.010,
        fall_s: 0.010,
        clip: None,
        ..Stroke::pumping(p0)
    }
}

/// Runs one controller on cycle-0 strokes given by `low_stroke` with the sensed `P_s` of
/// sample `n` given by `ps(n)`; returns every output.
fn run_with(
    c: &mut IterativeController,
    n_samples: usize,
    ps: impl Fn(usize) -> f64,
) -> Vec<Output> {
    let mut t_spark = None;
    let mut out = Vec::with_capacity(n_samples);
    for n in 0..n_samples {
        let t = n as f64 * DT;
        let (pp, pe) = match t_spark {
            Some(ts) => (low_stroke(P_ATM).pp(t - ts), low_stroke(P_ATM).pe(t - ts)),
            None => (P_ATM, P_ATM),
        };
        let o = c.on_sample(&Sample {
            t_s: t,
            pc_pa: P_ATM,
            pe_pa: pe,
            pp_pa: pp,
            ps_pa: ps(n),
        });
        if o.commands.spark && t_spark.is_none() {
            t_spark = Some(t);
        }
        out.push(o);
    }
    out
}

fn first(out: &[Output], e: Event) -> Option<usize> {
    out.iter().position(|o| o.events.contains(e))
}

fn sensed() -> IterativeController {
    controller().with_supply_pressure_source(SupplyPressureSource::Sensor)
}

/// With a 30 ms timeout, so that a hold can expire before the stroke.
fn sensed_short_hold() -> IterativeController {
    let mut cfg = Config::default();
    cfg.detection.timeout_s = 0.030;
    IterativeController::new(cfg)
        .unwrap()
        .with_supply_pressure_source(SupplyPressureSource::Sensor)
}

#[test]
fn the_default_ignores_the_sensor() {
    assert_eq!(
        controller().supply_pressure_source(),
        SupplyPressureSource::Fixed
    );
    let a = run_with(&mut controller(), 1400, |_| f64::NAN);
    let b = run_with(&mut controller(), 1400, |_| 500e3);
    assert_eq!(a, b);
    // Fixed: 560 kPa never pumps into 653 kPa; the stroke ends at its peak.
    assert_eq!(first(&a, Event::PumpingStarted), None);
    assert!(first(&a, Event::StrokePeak).is_some());
}

#[test]
fn sensed_supply_sets_the_pumping_thresholds() {
    let h = Config::default().detection.hysteresis_pa;
    // 90 ms: to within the next injection (the second spark comes after it).
    let mut c = sensed();
    let out = run_with(&mut c, 900, |_| 500e3);
    let s = low_stroke(P_ATM);
    let spark = first(&out, Event::Spark).unwrap();
    let start = first(&out, Event::PumpingStarted).expect("pumping into 500 kPa");
    let end = first(&out, Event::EndOfPumping).expect("its end");
    assert!(first(&out, Event::StrokePeak).map_or(true, |n| n > end));
    // Against 500 kPa +- h, on the 8-sample mean (3.5 samples late, give or take one).
    let rise_s = {
        // the half-cosine rise from P_atm to 560 kPa passes 500 kPa + h at
        let c = 1.0 - 2.0 * (500e3 + h - P_ATM) / (560e3 - P_ATM);
        s.rise_s * c.acos() / core::f64::consts::PI
    };
    let predicted = spark as f64 + rise_s / DT + 3.5;
    assert!(
        (start as f64 - predicted).abs() <= 1.5,
        "{start} vs {predicted}"
    );
    let predicted = spark as f64 + s.fall_through_s(500e3 - h) / DT + 3.5;
    assert!(
        (end as f64 - predicted).abs() <= 1.5,
        "{end} vs {predicted}"
    );
    let r = c.current_cycle().unwrap();
    assert_eq!(r.index, 0);
    assert_eq!(r.pumped, Some(true));
    assert!(r.pe_at_pump_end_pa.is_some());
}

#[test]
fn a_constant_sensed_supply_equal_to_the_nominal_changes_nothing() {
    let a = run_with(&mut controller(), 3000, |_| f64::NAN);
    let b = run_with(&mut sensed(), 3000, |_| {
        Config::default().supply_pressure_pa
    });
    assert_eq!(a, b);
}

#[test]
fn gaps_are_bridged_by_the_last_mean_then_the_nominal_takes_over() {
    // A reservoir at 500 kPa whose sensor drops out. The spark comes at sample 400 (after the
    // 40 ms start-up injection), pumping into 500 kPa near sample 480 and its end near 530.
    // With a 30 ms timeout, the last mean holds for 300 samples after the last reading: from
    // sample 450 on it covers the stroke; from sample 100 on it has expired at the spark, and
    // the nominal 653 kPa is used: no pumping.
    let held = run_with(&mut sensed_short_hold(), 1400, |n| {
        if n < 450 {
            500e3
        } else {
            f64::NAN
        }
    });
    assert!(first(&held, Event::PumpingStarted).is_some());
    assert!(first(&held, Event::EndOfPumping).is_some());
    let expired = run_with(&mut sensed_short_hold(), 1400, |n| {
        if n < 100 {
            500e3
        } else {
            f64::NAN
        }
    });
    assert_eq!(first(&expired, Event::PumpingStarted), None);
    assert!(first(&expired, Event::StrokePeak).is_some());
    // Readings missing one in five are bridged: the same events as without the gaps.
    let clean = run_with(&mut sensed(), 1400, |_| 500e3);
    let holey = run_with(&mut sensed(), 1400, |n| {
        if n % 5 == 0 {
            f64::NAN
        } else {
            500e3
        }
    });
    for e in [Event::PumpingStarted, Event::EndOfPumping, Event::Spark] {
        assert_eq!(first(&clean, e), first(&holey, e), "{e:?}");
    }
}

#[test]
fn source_names_round_trip() {
    for s in SupplyPressureSource::ALL {
        assert_eq!(SupplyPressureSource::from_name(s.as_str()), Some(s));
    }
    assert_eq!(SupplyPressureSource::from_name("reservoir"), None);
    assert_eq!(SupplyPressureSource::default(), SupplyPressureSource::Fixed);
}
