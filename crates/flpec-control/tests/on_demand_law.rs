//! The pulse-pause controller's injection law on the toy engine (tests/common/toy.rs): it
//! drives the pumping margin `max (P_p - P_s)` to its target, against the sensed `P_s`.

mod common;

use common::toy::*;
use common::*;
use flpec_control::{CycleRecord, PulsePauseConfig, PulsePauseController};

/// Runs `toy` for `n` samples; returns the completed cycles.
fn cycles(toy: &mut Toy, c: &mut PulsePauseController, n: usize) -> Vec<CycleRecord> {
    let mut recs = Vec::new();
    for _ in 0..n {
        if toy.step(c).out.events.cycle_completed {
            recs.push(c.take_completed_cycle().unwrap());
        }
    }
    recs
}

fn controller_with(cfg: PulsePauseConfig) -> PulsePauseController {
    PulsePauseController::new(cfg).unwrap()
}

#[test]
fn each_step_is_the_margin_law() {
    let cfg = PulsePauseConfig::default();
    let mut c = controller_with(cfg);
    let recs = cycles(&mut Toy::infinite(600e3), &mut c, 10_000);
    assert!(recs.len() >= 8);
    for r in &recs {
        // The margin the law saw: the stroke's max P_p against the (constant) sensed P_s.
        let margin = r.max_pp_pa.unwrap() - 600e3;
        let step = (1e-7 * (60e3 - margin)).clamp(-0.005, 0.005);
        let expected = (r.injection_duration_s + step).clamp(0.005, 0.080);
        assert!(
            (r.next_injection_s.unwrap() - expected).abs() < 1e-12,
            "{r:?}"
        );
        assert_eq!(r.pumped, Some(true));
        assert!(r.recovery.is_none() && r.resparks == 0 && !r.pause_follows);
    }
    // Each cycle is fuelled by the previous one's result.
    for w in recs.windows(2) {
        assert_eq!(w[1].injection_duration_s, w[0].next_injection_s.unwrap());
    }
}

#[test]
fn converges_to_the_margin_against_the_sensed_reservoir() {
    // The toy's margin grows 5 kPa per ms of injection once pumping: the target injection
    // depends on the reservoir pressure, which only the sensor tells. (A set point of 800 kPa:
    // the engine never pauses.)
    for ps in [600e3, 500e3, 650e3] {
        let mut c = controller_with(PulsePauseConfig {
            set_point_pa: 800e3,
            ..PulsePauseConfig::default()
        });
        let recs = cycles(&mut Toy::infinite(ps), &mut c, 25_000);
        let target = injection_for_margin(60e3, ps);
        let tail = &recs[12..];
        assert!(tail.len() >= 8, "{} cycles", recs.len());
        for r in tail {
            // Within the toy's quantisation: the charge is counted in whole samples
            // (0.1 ms, 0.5 kPa of margin).
            assert!(
                (r.injection_duration_s - target).abs() < 1.5e-4,
                "P_s {ps}: T_d {} vs {target}",
                r.injection_duration_s
            );
            let margin = r.max_pp_pa.unwrap() - ps;
            assert!((margin - 60e3).abs() < 1.5e3, "P_s {ps}: margin {margin}");
        }
    }
}

#[test]
fn converges_through_sensor_noise() {
    let mut c = controller_with(PulsePauseConfig::default());
    let mut toy = Toy::infinite(600e3);
    toy.pp_noise = Some(BandLimitedNoise::default_level(7));
    toy.ps_noise = Some(BandLimitedNoise::default_level(8));
    let recs = cycles(&mut toy, &mut c, 40_000);
    let tail = &recs[15..];
    assert!(tail.len() >= 15, "{} cycles", recs.len());
    let target = injection_for_margin(60e3, 600e3);
    let mean = tail.iter().map(|r| r.injection_duration_s).sum::<f64>() / tail.len() as f64;
    assert!((mean - target).abs() < 3e-4, "mean T_d {mean} vs {target}");
    for r in tail {
        assert!((r.injection_duration_s - target).abs() < 1e-3, "{r:?}");
        assert!(r.recovery.is_none() && r.pumped == Some(true), "{r:?}");
    }
}

#[test]
fn strokes_that_do_not_pump_lengthen_by_the_bounded_step() {
    // From 15 ms (a raw peak of 400 kPa, under the 600 kPa reservoir) the law lengthens by
    // injection_step_max_s per cycle until the engine pumps, then settles on the margin.
    let cfg = PulsePauseConfig {
        initial_injection_s: 0.015,
        ..PulsePauseConfig::default()
    };
    let mut c = controller_with(cfg);
    let recs = cycles(&mut Toy::infinite(600e3), &mut c, 30_000);
    let mut k = 0;
    let h = PulsePauseConfig::default().detection.hysteresis_pa;
    while recs[k].pumped == Some(false) {
        assert!(recs[k].max_pp_pa.unwrap() < 600e3 + h);
        let next = recs[k].next_injection_s.unwrap();
        assert!((next - (recs[k].injection_duration_s + 0.005)).abs() < 1e-12);
        k += 1;
    }
    assert!(k >= 2, "{k} cycles without pumping");
    let last = recs.last().unwrap();
    assert!((last.injection_duration_s - injection_for_margin(60e3, 600e3)).abs() < 1.5e-4);
}

#[test]
fn an_unreachable_margin_stops_at_the_upper_bound() {
    // A 200 kPa margin needs T_d = 65 ms on the toy; with T_d,max = 50 ms the law stays at
    // the bound, never beyond.
    let cfg = PulsePauseConfig {
        pumping_margin_pa: 200e3,
        injection_max_s: 0.050,
        ..PulsePauseConfig::default()
    };
    let mut c = controller_with(cfg);
    let recs = cycles(&mut Toy::infinite(600e3), &mut c, 30_000);
    assert!(recs.iter().all(|r| r.injection_duration_s <= 0.050));
    assert_eq!(recs.last().unwrap().next_injection_s, Some(0.050));
}
