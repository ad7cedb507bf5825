//! When the pulse-pause controller runs: cycles while the sensed reservoir pressure is below
//! the band's upper edge, a pause above it, a clean restart from rest below the lower edge.
//! On the toy engine and a half-litre toy reservoir drained by a load (tests/common/toy.rs).

mod common;

use common::toy::*;
use common::*;
use flpec_control::{CycleRecord, Event, PulsePauseConfig, PulsePauseController, PulsePauseMode};

/// The controller's 8-sample mean of the sensed `P_s` at each sample.
fn mean_ps(toy: &Toy) -> Vec<f64> {
    let ps: Vec<f64> = toy.steps.iter().map(|s| s.sample.ps_pa).collect();
    (0..ps.len())
        .map(|n| {
            let from = (n + 1).saturating_sub(8);
            ps[from..=n].iter().sum::<f64>() / (n + 1 - from) as f64
        })
        .collect()
}

fn run(toy: &mut Toy, c: &mut PulsePauseController, n: usize) -> Vec<CycleRecord> {
    let mut recs = Vec::new();
    for _ in 0..n {
        if toy.step(c).out.events.cycle_completed {
            recs.push(c.take_completed_cycle().unwrap());
        }
    }
    recs
}

#[test]
fn pauses_above_the_band_and_resumes_below() {
    let cfg = PulsePauseConfig::default();
    let (lower, upper) = (cfg.lower_edge_pa(), cfg.upper_edge_pa());
    assert_eq!((lower, upper), (605e3, 635e3));
    let mut c = PulsePauseController::new(cfg).unwrap();
    // 0.3 g/s out of half a litre: -51 kPa/s; a stroke at the 60 kPa margin delivers 60 mg,
    // +10 kPa.
    let mut toy = Toy::half_litre(560e3, 0.3e-3);
    let recs = run(&mut toy, &mut c, 40_000);
    let avg = mean_ps(&toy);
    let pauses = toy.at(|o| o.events.pause);
    let resumes = toy.at(|o| o.events.resume);
    assert!(pauses.len() >= 3, "{} pauses", pauses.len());
    // The first resume is the start at sample 0 (below the set point); then they alternate.
    assert_eq!(resumes[0], 0);
    assert!(resumes.len() == pauses.len() || resumes.len() == pauses.len() + 1);
    for (k, &p) in pauses.iter().enumerate() {
        assert!(resumes[k] < p && resumes.get(k + 1).map_or(true, |&r| r > p));
        let o = toy.steps[p].out;
        // A pause is decided at an end of stroke, with the filtered P_s at the upper edge.
        assert!(o.events.end_of_pumping || o.events.stroke_peak, "{p}");
        assert!(avg[p] >= upper, "pause at {p} with P_s {}", avg[p]);
        assert!(o.events.cycle_completed && o.events.exhaust_opened);
        assert!(!o.commands.injector_open && !o.events.injection_started);
        // It resumes at the first sample whose filtered P_s is below the lower edge.
        let Some(&r) = resumes.get(k + 1) else {
            assert!(avg[p..].iter().all(|&x| x >= lower));
            continue;
        };
        let expected = (p..avg.len()).find(|&n| avg[n] < lower);
        assert_eq!(Some(r), expected, "resume after the pause at {p}");
        // Paused: no fuel, no spark; the exhaust vents the last stroke once, then stays shut.
        let paused = &toy.steps[p + 1..r];
        assert!(paused
            .iter()
            .all(|s| !s.out.commands.injector_open && !s.out.commands.spark));
        let vent = paused
            .iter()
            .take_while(|s| s.out.commands.exhaust_open)
            .count();
        assert!(paused[vent..].iter().all(|s| !s.out.commands.exhaust_open));
        let record = recs
            .iter()
            .find(|r| r.t_end_of_stroke_s == Some(p as f64 * DT))
            .unwrap();
        assert!(record.pause_follows && record.t_injection_end_s.is_none());
        assert_eq!(record.period_s, Some(p as f64 * DT - record.t_spark_s));
        assert!((vent as f64 * DT - record.next_injection_s.unwrap()).abs() < 1.5 * DT);
    }
    // Once in the band, the true reservoir pressure stays within it, give or take the last
    // stroke's delivery above and the restart's delay below.
    let entered = toy
        .steps
        .iter()
        .position(|s| s.reservoir_pa >= lower)
        .unwrap();
    for s in &toy.steps[entered..] {
        assert!(
            s.reservoir_pa > lower - 5e3 && s.reservoir_pa < upper + 12e3,
            "{s:?}"
        );
    }
    // Every cycle pumped and none needed a recovery.
    assert!(recs
        .iter()
        .all(|r| r.pumped == Some(true) && r.recovery.is_none()));
}

#[test]
fn restart_from_rest_injects_the_learned_charge_then_sparks_at_its_end() {
    let mut c = PulsePauseController::new(PulsePauseConfig::default()).unwrap();
    let mut toy = Toy::half_litre(560e3, 0.3e-3);
    let recs = run(&mut toy, &mut c, 40_000);
    let resumes = toy.at(|o| o.events.resume);
    assert!(resumes.len() >= 3);
    for &r in &resumes[1..] {
        // The injection after a pause is the one the law computed at the pause.
        let before = recs
            .iter()
            .rev()
            .find(|x| x.t_spark_s < r as f64 * DT)
            .unwrap();
        assert!(before.pause_follows);
        let td = before.next_injection_s.unwrap();
        let o = toy.steps[r].out;
        assert!(o.events.injection_started && o.commands.injector_open);
        let samples = (td / DT).round() as usize;
        let end = r + samples;
        assert!(toy.steps[end].out.events.injection_ended);
        assert!(toy.steps[r..end]
            .iter()
            .all(|s| s.out.commands.injector_open));
        // The piston came to rest during the pause: the spark follows the injection at once.
        let spark = toy.steps[end].out;
        assert!(spark.events.piston_at_rest && spark.commands.spark, "{r}");
        // And the cycle it starts is fuelled by that injection.
        let next = recs
            .iter()
            .find(|x| x.t_spark_s == end as f64 * DT)
            .unwrap();
        assert_eq!(next.injection_duration_s, td);
        assert_eq!(next.resparks, 0);
    }
    // Cycle indices run on across pauses.
    for (k, r) in recs.iter().enumerate() {
        assert_eq!(r.index as usize, k);
    }
}

#[test]
fn a_short_pause_restarts_on_the_bounce() {
    // The sensor reads 640 kPa for 10 ms around the end of the fourth stroke (the toy's
    // reservoir stays at 600 kPa): the engine pauses there, resumes 10 ms later while the
    // piston still bounces, and sparks at a minimum of P_p, not "at rest".
    let mut c = PulsePauseController::new(PulsePauseConfig::default()).unwrap();
    let mut toy = Toy::infinite(600e3);
    toy.run(&mut c, 12_000);
    let ends = toy.at(|o| o.events.end_of_stroke());
    let pause_at = ends[3];
    let (from, to) = (pause_at - 50, pause_at + 100);
    let mut c = PulsePauseController::new(PulsePauseConfig::default()).unwrap();
    let mut toy = Toy::infinite(600e3);
    for _ in 0..12_000 {
        let n = toy.steps.len();
        if (from..to).contains(&n) {
            toy.ps_sensor = |_, _| 640e3;
        } else {
            toy.ps_sensor = |_, x| x;
        }
        toy.step(&mut c);
    }
    // (The end of pumping comes a little earlier against the higher P_s it is told.)
    let pauses = toy.at(|o| o.events.pause);
    assert_eq!(pauses.len(), 1);
    assert!((from..to).contains(&pauses[0]), "{pauses:?}");
    let resumes = toy.at(|o| o.events.resume);
    assert_eq!(resumes.len(), 2);
    let r = resumes[1];
    assert!(r > to && r < to + 10, "resume at {r}");
    let spark = toy
        .at(|o| o.events.spark)
        .into_iter()
        .find(|&n| n > r)
        .unwrap();
    let ended = toy
        .at(|o| o.events.injection_ended)
        .into_iter()
        .find(|&n| n > r)
        .unwrap();
    assert!(spark > ended);
    assert!(!toy.steps[spark].out.events.piston_at_rest);
    assert!(toy.steps[spark].out.events.recovery.is_none());
    // At a minimum: P_p rose h above its lowest value just before.
    let pp: Vec<f64> = toy.steps[ended..=spark]
        .iter()
        .map(|s| s.sample.pp_pa)
        .collect();
    let lowest = pp.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(lowest < P_ATM + 5e3, "the valley is at P_atm: {lowest}");
    assert!(Event::ALL.contains(&Event::Resume));
}

#[test]
fn a_full_reservoir_at_the_start_waits_for_the_lower_edge() {
    let cfg = PulsePauseConfig::default();
    let mut c = PulsePauseController::new(cfg).unwrap();
    // 625 kPa: above the set point, inside the band. The load takes it down at 51 kPa/s.
    let mut toy = Toy::half_litre(625e3, 0.3e-3);
    toy.step(&mut c);
    assert_eq!(c.mode(), PulsePauseMode::Paused);
    assert!(c.current_cycle().is_none());
    toy.run(&mut c, 5_999);
    let avg = mean_ps(&toy);
    let first = toy.at(|o| o.commands.injector_open)[0];
    assert_eq!(toy.at(|o| o.events.resume)[0], first);
    assert_eq!(
        Some(first),
        avg.iter().position(|&p| p < cfg.lower_edge_pa())
    );
    assert!(toy.steps[..first].iter().all(|s| !s.out.commands.spark));
    assert!(c.current_cycle().is_some());
}
