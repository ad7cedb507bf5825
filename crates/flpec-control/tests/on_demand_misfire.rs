//! Misfires: a spark that does not ignite leaves `P_c` flat; the pulse-pause controller sees it
//! within `misfire_window_s` and re-sparks the charge already in the chamber (no new
//! injection), up to `max_resparks` times, then falls back to the stroke timeout. On the toy
//! engine (tests/common/toy.rs), whose listed spark pulses do not ignite.

mod common;

use common::toy::*;
use common::*;
use flpec_control::{CycleRecord, PulsePauseConfig, PulsePauseController, Recovery};

/// Never pauses (set point far above the toy's 600 kPa reservoir).
fn config() -> PulsePauseConfig {
    PulsePauseConfig {
        set_point_pa: 800e3,
        ..PulsePauseConfig::default()
    }
}

/// A run of `n` samples with the given spark pulses misfiring; the toy and the cycles.
fn run_with(cfg: PulsePauseConfig, misfires: &[u32], n: usize) -> (Toy, Vec<CycleRecord>) {
    let mut c = PulsePauseController::new(cfg).unwrap();
    let mut toy = Toy::infinite(600e3);
    toy.misfire_pulses = misfires.to_vec();
    let mut recs = Vec::new();
    for _ in 0..n {
        if toy.step(&mut c).out.events.cycle_completed {
            recs.push(c.take_completed_cycle().unwrap());
        }
    }
    (toy, recs)
}

fn misfired(toy: &Toy) -> Vec<usize> {
    toy.steps
        .iter()
        .filter(|s| s.misfired)
        .map(|s| s.n)
        .collect()
}

#[test]
fn a_misfire_is_resparked_within_10_ms_and_costs_no_fuel() {
    let (clean, clean_recs) = run_with(config(), &[], 20_000);
    let (toy, recs) = run_with(config(), &[3], 20_000);
    let m = misfired(&toy);
    assert_eq!(m.len(), 1);
    let m = m[0];
    // The verdict at the end of the 5 ms window, the re-spark on the next sample.
    assert_eq!(toy.at(|o| o.events.misfire), vec![m + 50]);
    assert_eq!(toy.at(|o| o.events.respark), vec![m + 51]);
    let re = toy.steps[m + 51];
    assert!(re.out.commands.spark && re.ignited && !re.out.events.spark);
    assert!((m + 51 - m) as f64 * DT <= 0.010);
    // One-sample pulses.
    assert!(!toy.steps[m + 50].out.commands.spark && !toy.steps[m + 52].out.commands.spark);
    // No fuel between the missed spark and the end of the re-sparked stroke.
    let end = toy
        .at(|o| o.events.end_of_pumping)
        .into_iter()
        .find(|&n| n > m)
        .unwrap();
    assert!(toy.steps[m..end]
        .iter()
        .all(|s| !s.out.commands.injector_open));
    // The cycle is kept: its spark, its injection, one re-spark, no recovery.
    let r = recs.iter().find(|r| r.resparks > 0).unwrap();
    assert_eq!(r.t_spark_s, m as f64 * DT);
    assert_eq!((r.resparks, r.recovery, r.pumped), (1, None, Some(true)));
    // Cycle by cycle the same injections as without the misfire: it cost no extra fuel and
    // did not disturb the law. (The toy's re-sparked stroke peaks where the clean one does,
    // but rises from where the bounce had got to: the mean of P_p at its top differs by a few
    // pascals, T_d by microseconds.)
    assert_eq!(recs.len(), clean_recs.len());
    for (a, b) in recs.iter().zip(&clean_recs) {
        assert_eq!(a.index, b.index);
        assert!((a.injection_duration_s - b.injection_duration_s).abs() < 2e-5);
        assert!((a.next_injection_s.unwrap() - b.next_injection_s.unwrap()).abs() < 2e-5);
    }
    // The whole run injected no more than the clean one (it is 5 ms behind it).
    let open = |t: &Toy| {
        t.steps
            .iter()
            .filter(|s| s.out.commands.injector_open)
            .count()
    };
    assert!(open(&toy) <= open(&clean));
}

#[test]
fn half_the_p_c_readings_are_enough() {
    let mut c = PulsePauseController::new(config()).unwrap();
    let mut toy = Toy::infinite(600e3);
    toy.misfire_pulses = vec![3];
    toy.pc_sensor = |n, x| if n % 2 == 1 { f64::NAN } else { x };
    toy.run(&mut c, 20_000);
    let m = misfired(&toy)[0];
    assert_eq!(toy.at(|o| o.events.respark), vec![m + 51]);
}

#[test]
fn repeated_misfires_fall_back_to_the_stroke_timeout() {
    // The cycle's spark and both re-sparks misfire; the next spark, after the fallback, fires.
    let (toy, recs) = run_with(config(), &[3, 4, 5], 20_000);
    let m = misfired(&toy);
    assert_eq!(m.len(), 3);
    assert_eq!(m[1], m[0] + 51);
    assert_eq!(m[2], m[1] + 51);
    assert_eq!(
        toy.at(|o| o.events.misfire),
        vec![m[0] + 50, m[1] + 50, m[2] + 50]
    );
    assert_eq!(toy.at(|o| o.events.respark), vec![m[1], m[2]]);
    let exhausted = m[2] + 50;
    assert_eq!(
        toy.steps[exhausted].out.events.recovery,
        Some(Recovery::ResparksExhausted)
    );
    // Then, as the paper's controller: the stroke times out (counted from the last re-spark;
    // the piston's bounce meanwhile is not taken for a stroke), T_d is kept, and injection and
    // exhaust start.
    let timeout = m[2] + 600;
    let o = toy.steps[timeout].out;
    assert_eq!(o.events.recovery, Some(Recovery::NoStrokeEndTimeout));
    assert!(o.events.injection_started && o.events.exhaust_opened);
    assert!(toy.steps[m[0]..timeout]
        .iter()
        .all(|s| !s.out.events.end_of_stroke()));
    let r = recs.iter().find(|r| r.resparks > 0).unwrap();
    assert_eq!(r.resparks, 2);
    assert_eq!(r.recovery, Some(Recovery::ResparksExhausted));
    assert_eq!(r.pumped, Some(false));
    assert_eq!(r.next_injection_s, Some(r.injection_duration_s));
    // The engine comes back: the next sparks fire and the cycles pump again.
    let later: Vec<&CycleRecord> = recs.iter().filter(|x| x.index > r.index).collect();
    assert!(later.len() >= 3);
    assert!(later
        .iter()
        .all(|x| x.pumped == Some(true) && x.resparks == 0));
}

#[test]
fn with_no_resparks_allowed_the_first_misfire_falls_back() {
    let cfg = PulsePauseConfig {
        max_resparks: 0,
        ..config()
    };
    let (toy, recs) = run_with(cfg, &[3], 20_000);
    let m = misfired(&toy)[0];
    assert!(toy.at(|o| o.events.respark).is_empty());
    assert_eq!(toy.at(|o| o.events.misfire), vec![m + 50]);
    assert_eq!(
        toy.steps[m + 50].out.events.recovery,
        Some(Recovery::ResparksExhausted)
    );
    assert_eq!(
        toy.steps[m + 600].out.events.recovery,
        Some(Recovery::NoStrokeEndTimeout)
    );
    let r = recs.iter().find(|r| r.recovery.is_some()).unwrap();
    assert_eq!(
        (r.resparks, r.next_injection_s),
        (0, Some(r.injection_duration_s))
    );
}

#[test]
fn without_a_p_c_sensor_there_is_no_verdict_and_no_respark() {
    // P_c never reads: the check cannot tell a misfire, so it never re-sparks; the cycle ends
    // as the paper's controller would end it, and the engine goes on.
    let mut c = PulsePauseController::new(config()).unwrap();
    let mut toy = Toy::infinite(600e3);
    toy.misfire_pulses = vec![3];
    toy.pc_sensor = |_, _| f64::NAN;
    let mut recs = Vec::new();
    for _ in 0..20_000 {
        if toy.step(&mut c).out.events.cycle_completed {
            recs.push(c.take_completed_cycle().unwrap());
        }
    }
    assert!(toy.at(|o| o.events.misfire || o.events.respark).is_empty());
    assert!(recs.len() >= 10);
    assert!(recs.iter().all(|r| r.resparks == 0));
    let m = misfired(&toy)[0];
    let after: Vec<&CycleRecord> = recs
        .iter()
        .filter(|r| r.t_spark_s > m as f64 * DT)
        .collect();
    assert!(after.len() >= 5 && after.iter().rev().take(3).all(|r| r.pumped == Some(true)));
}

#[test]
fn a_slow_real_ignition_inside_the_window_is_not_a_misfire() {
    // The running cycles of the toy ignite at once; a window just long enough for the mean of
    // P_c to rise 10 kPa (0.6 ms here) still sees every ignition.
    let cfg = PulsePauseConfig {
        misfire_window_s: 0.0006,
        ..config()
    };
    let (toy, recs) = run_with(cfg, &[], 20_000);
    assert!(toy.at(|o| o.events.misfire).is_empty());
    assert!(recs.iter().all(|r| r.recovery.is_none()));
}

#[test]
fn noise_on_p_c_neither_hides_nor_fakes_a_misfire() {
    // White noise of +-3 kPa on every P_c reading (the mean leaves about +-1 kPa), far more
    // than the default sensor's: no running cycle is taken for a misfire, the real one is.
    let mut c = PulsePauseController::new(config()).unwrap();
    let mut toy = Toy::infinite(600e3);
    toy.misfire_pulses = vec![5];
    toy.pc_sensor = |n, x| x + 3e3 * (((n as u64 * 2_654_435_761) % 1000) as f64 / 500.0 - 1.0);
    toy.run(&mut c, 30_000);
    let m = misfired(&toy);
    assert_eq!(toy.at(|o| o.events.misfire), vec![m[0] + 50]);
    assert_eq!(toy.at(|o| o.events.respark), vec![m[0] + 51]);
    assert!(toy.at(|o| o.events.spark).len() >= 20);
}
