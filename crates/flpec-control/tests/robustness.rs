//! Timeouts and recovery, bounds under extreme inputs, non-finite samples.

mod common;

use common::*;
use flpec_control::{
    Config, CycleRecord, Event, IterativeController, Mode, Output, Recovery, Sample,
};

/// Cycle 0 runs a clean pumping stroke; from cycle 1 on the engine misfires: P_p stays at the
/// value it had at the spark. After `resume_at` samples strokes come back.
#[test]
fn missing_pressure_rise_after_a_spark_times_out_and_recovers() {
    let mut c = controller();
    let mut records: Vec<CycleRecord> = Vec::new();
    let resume_at = 6000;
    let mut steps = Vec::new();
    let mut spark_n: Vec<usize> = Vec::new();
    let mut stroke: Option<(f64, Stroke)> = None;
    let mut flat = None;
    for n in 0..12_000 {
        let t = n as f64 * DT;
        let (pp, pe) = match (stroke, flat) {
            (_, Some(p)) => (p, P_ATM),
            (Some((ts, s)), None) => (s.pp(t - ts), s.pe(t - ts)),
            (None, None) => (P_ATM, P_ATM),
        };
        let out = c.on_sample(&sample(t, pe, pp));
        if out.events.cycle_completed {
            records.push(c.take_completed_cycle().unwrap());
        }
        if out.commands.spark {
            spark_n.push(n);
            if spark_n.len() == 1 || n >= resume_at {
                stroke = Some((t, Stroke::pumping(pp)));
                flat = None;
            } else {
                flat = Some(pp);
            }
        }
        steps.push(out);
    }
    let recoveries: Vec<(usize, Recovery)> = steps
        .iter()
        .enumerate()
        .filter_map(|(n, o)| o.events.recovery.map(|r| (n, r)))
        .collect();
    // Cycle 1: no end of stroke within 60 ms (600 samples) of its spark.
    let s1 = spark_n[1];
    assert_eq!(recoveries[0], (s1 + 600, Recovery::NoStrokeEndTimeout));
    let out = steps[s1 + 600];
    assert!(out.events.injection_started && out.events.exhaust_opened);
    assert!(!out.events.end_of_pumping && !out.events.stroke_peak);
    let r1 = records[1];
    assert_eq!(r1.recovery, Some(Recovery::NoStrokeEndTimeout));
    assert_eq!(r1.pumped, Some(false));
    assert_eq!(r1.t_end_of_stroke_s, Some((s1 + 600) as f64 * DT));
    // The no-pump branch lengthens from the flat max P_p, to the upper bound here.
    let max_pp = r1.max_pp_pa.unwrap();
    let raw = r1.injection_duration_s - 1e-7 * (max_pp - P_S);
    assert!(raw > 0.080);
    assert_eq!(r1.next_injection_s, Some(0.080));
    // Then the piston is still at rest when that 80 ms injection ends: spark at once.
    let ie = s1 + 600 + 800;
    assert!(steps[ie].events.injection_ended);
    assert!(steps[ie].events.piston_at_rest && steps[ie].commands.spark);
    assert_eq!(spark_n[2], ie);
    assert_eq!(records[1].period_s, Some((spark_n[2] - s1) as f64 * DT));
    // Only stroke timeouts while it misfires, and it never stalls: 600 + 800 samples a cycle.
    assert!(recoveries
        .iter()
        .all(|(_, r)| *r == Recovery::NoStrokeEndTimeout));
    for w in spark_n.windows(2).skip(1) {
        if w[1] < resume_at {
            assert_eq!(w[1] - w[0], 1400);
        }
    }
    // Strokes come back: normal cycles without recovery follow.
    let later: Vec<&CycleRecord> = records
        .iter()
        .filter(|r| r.t_spark_s >= resume_at as f64 * DT)
        .collect();
    assert!(
        later.len() >= 2,
        "{} normal cycles after the resume",
        later.len()
    );
    assert!(later
        .iter()
        .all(|r| r.recovery.is_none() && r.pumped == Some(true)));
}

#[test]
fn dead_sensor_after_the_end_of_stroke_sparks_on_the_timeout() {
    // A clean pumping stroke, then P_p reads NaN from the end of pumping on: no minimum and
    // no rest can be seen, so the spark comes timeout_s after the end of the injection; the
    // next stroke, blind too, ends on its timeout and keeps T_d (nothing to learn from).
    let mut c = controller();
    let s = Stroke::pumping(P_ATM);
    let mut dead = false;
    let (mut t_spark, mut evs, mut records) = (None, Vec::new(), Vec::new());
    for n in 0..6000 {
        let t = n as f64 * DT;
        let pp = match t_spark {
            _ if dead => f64::NAN,
            Some(ts) => s.pp(t - ts),
            None => P_ATM,
        };
        let out = c.on_sample(&sample(t, P_ATM, pp));
        if out.commands.spark && t_spark.is_none() {
            t_spark = Some(t);
        }
        dead |= out.events.end_of_pumping;
        if out.events.cycle_completed {
            records.push(c.take_completed_cycle().unwrap());
        }
        evs.push(out);
    }
    let at = |e: Event| -> Vec<usize> {
        evs.iter()
            .enumerate()
            .filter(|(_, o)| o.events.contains(e))
            .map(|(n, _)| n)
            .collect()
    };
    let eop = at(Event::EndOfPumping);
    let ended = at(Event::InjectionEnded);
    let sparks = at(Event::Spark);
    assert_eq!(eop.len(), 1);
    let ie = ended[1]; // [0] is the start-up injection
    assert_eq!(sparks[1], ie + 600);
    assert_eq!(
        evs[ie + 600].events.recovery,
        Some(Recovery::NoSparkConditionTimeout)
    );
    assert!(at(Event::PistonAtRest).is_empty());
    // The blind cycle: its stroke times out 600 samples after the spark, T_d kept.
    let timeout = sparks[1] + 600;
    assert_eq!(
        evs[timeout].events.recovery,
        Some(Recovery::NoStrokeEndTimeout)
    );
    let blind = records[1];
    assert_eq!(blind.index, 1);
    assert_eq!(blind.recovery, Some(Recovery::NoStrokeEndTimeout));
    assert_eq!(records[0].recovery, Some(Recovery::NoSparkConditionTimeout));
    assert_eq!(blind.max_pp_pa, None);
    assert_eq!(blind.next_injection_s, Some(blind.injection_duration_s));
    assert!(blind.invalid_samples >= 600);
}

#[test]
fn pumping_that_never_ends_times_out_on_the_pumped_branch() {
    // P_p rises above P_s after the first spark and stays there (a stuck outlet, or a sensor
    // stuck high): pumping is seen, its end never comes.
    let mut c = controller();
    let mut evs: Vec<(usize, Output)> = Vec::new();
    for n in 0..1200 {
        let t = n as f64 * DT;
        let pp = if n > 400 { P_S + 50e3 } else { P_ATM };
        let out = c.on_sample(&sample(t, 200e3, pp));
        evs.push((n, out));
    }
    let pumping: Vec<usize> = evs
        .iter()
        .filter(|(_, o)| o.events.pumping_started)
        .map(|(n, _)| *n)
        .collect();
    assert_eq!(pumping.len(), 1);
    let timeouts: Vec<usize> = evs
        .iter()
        .filter(|(_, o)| o.events.recovery.is_some())
        .map(|(n, _)| *n)
        .collect();
    assert_eq!(timeouts, vec![1000]);
    let r = c.current_cycle().unwrap();
    assert_eq!(r.recovery, Some(Recovery::NoStrokeEndTimeout));
    assert_eq!(r.pumped, Some(true));
    assert_eq!(r.pe_at_pump_end_pa, Some(200e3));
    let next = 0.040 - 6e-8 * (200e3 - P_ATM);
    assert!((r.next_injection_s.unwrap() - next).abs() < 1e-15);
    assert_eq!(c.mode(), Mode::Injecting);
}

#[test]
fn non_finite_samples_are_skipped_and_counted() {
    // The clean pumping stroke of cycle 0 with every 7th P_p NaN, every 11th P_e infinite and
    // every 13th time NaN: the same events as without them, give or take two samples (the
    // 8-sample mean of P_p skips the missing ones, so it spans a little more time).
    let run_with = |faulty: bool| {
        let mut c = controller();
        let mut out = Vec::new();
        let mut t_spark = None;
        for n in 0..1400 {
            let t = n as f64 * DT;
            let s = Stroke::pumping(P_ATM);
            let (mut pp, mut pe) = match t_spark {
                Some(ts) => (s.pp(t - ts), s.pe(t - ts)),
                None => (P_ATM, P_ATM),
            };
            let mut ts = t;
            if faulty && n > 410 {
                if n % 7 == 0 {
                    pp = f64::NAN;
                }
                if n % 11 == 0 {
                    pe = f64::INFINITY;
                }
                if n % 13 == 0 {
                    ts = f64::NAN;
                }
            }
            let o = c.on_sample(&Sample {
                t_s: ts,
                pc_pa: f64::NAN,
                pe_pa: pe,
                pp_pa: pp,
                ps_pa: f64::NAN,
            });
            if o.commands.spark && t_spark.is_none() {
                t_spark = Some(t);
            }
            out.push(o);
        }
        (c, out)
    };
    let (clean_c, clean) = run_with(false);
    let (faulty_c, faulty) = run_with(true);
    let first = |o: &[Output], e: Event| o.iter().position(|x| x.events.contains(e)).unwrap();
    for e in [
        Event::PumpingStarted,
        Event::EndOfPumping,
        Event::InjectionEnded,
    ] {
        let (a, b) = (first(&clean, e), first(&faulty, e));
        assert!(a.abs_diff(b) <= 2, "{e:?}: {a} vs {b}");
    }
    let (rc, rf) = (
        clean_c.current_cycle().unwrap(),
        faulty_c.current_cycle().unwrap(),
    );
    assert_eq!(rc.invalid_samples, 0);
    // Samples 411..1400: multiples of 7, 11 or 13, counted once each.
    let bad = (411..1400)
        .filter(|n| n % 7 == 0 || n % 11 == 0 || n % 13 == 0)
        .count() as u32;
    assert_eq!(rf.invalid_samples, bad);
    assert!(rf.next_injection_s.unwrap().is_finite());
    assert!((rf.next_injection_s.unwrap() - rc.next_injection_s.unwrap()).abs() < 2e-4);
}

/// A stream of nonsense: NaN, infinities, huge and negative pressures, times that stall,
/// jump back or leap ahead, steps between extremes.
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
        8 => P_S + rng.range(-1e4, 1e4),
        9 => P_ATM + rng.range(-1e4, 1e4),
        _ => rng.range(-1e7, 1e7),
    }
}

fn check_record(r: &CycleRecord, cfg: &Config) {
    let finite = |x: Option<f64>| x.map_or(true, f64::is_finite);
    assert!(r.t_spark_s.is_finite());
    assert!(finite(r.max_pp_pa) && finite(r.pe_at_pump_end_pa) && finite(r.t_end_of_stroke_s));
    assert!(finite(r.next_injection_s) && finite(r.period_s) && finite(r.t_injection_end_s));
    let bounded = |x: f64| x >= cfg.injection_min_s && x <= cfg.injection_max_s;
    assert!(bounded(r.injection_duration_s), "{r:?}");
    assert!(r.next_injection_s.map_or(true, bounded), "{r:?}");
}

#[test]
fn bounds_hold_under_a_long_run_of_extreme_inputs() {
    let cfg = Config::default();
    let mut rng = Rng::new(2024);
    let mut c = IterativeController::new(cfg).unwrap();
    let mut t = 0.0;
    let (mut sparks, mut last_spark, mut open_run, mut max_open_run) = (0, 0usize, 0, 0);
    let mut max_gap = 0;
    let mut at_min = 0;
    let mut at_max = 0;
    let n_samples = 300_000;
    for n in 0..n_samples {
        // Time: mostly regular, sometimes NaN, stalled, backwards or far ahead.
        t = match rng.next_u64() % 50 {
            0 => f64::NAN,
            1 => t,
            2 => t - 1.0,
            3 => t + 0.5,
            4 if n % 7 == 0 => f64::MAX,
            5 if n % 7 == 0 => -1e300,
            _ => t + DT,
        };
        let t_in = t;
        if !t.is_finite() || t.abs() > 1e6 {
            t = n as f64 * DT;
        }
        // Pressures: long stretches of one regime so that strokes of both kinds happen.
        let regime = (n / 3000) % 4;
        let pp = match regime {
            0 => extreme_value(&mut rng),
            1 => {
                // Huge pumping strokes with huge P_e: drive T_d to its lower bound.
                if (n / 300) % 2 == 0 {
                    1e7
                } else {
                    0.0
                }
            }
            2 => P_ATM, // nothing moves: timeouts, T_d to its upper bound
            _ => P_ATM + 1e5 * ((n as f64) * 0.0123).sin(),
        };
        let pe = if regime == 1 {
            1e9
        } else {
            extreme_value(&mut rng)
        };
        let out = c.on_sample(&Sample {
            t_s: t_in,
            pc_pa: extreme_value(&mut rng),
            pe_pa: pe,
            pp_pa: pp,
            ps_pa: f64::NAN,
        });
        let k = out.commands;
        assert!(
            !(k.spark && k.injector_open),
            "spark into an open injector at {n}"
        );
        if k.injector_open {
            open_run += 1;
            max_open_run = max_open_run.max(open_run);
        } else {
            open_run = 0;
        }
        if k.spark {
            sparks += 1;
            max_gap = max_gap.max(n - last_spark);
            last_spark = n;
        }
        if out.events.cycle_completed {
            let r = c.take_completed_cycle().unwrap();
            check_record(&r, &cfg);
            let next = r.next_injection_s.unwrap();
            at_min += (next == cfg.injection_min_s) as u32;
            at_max += (next == cfg.injection_max_s) as u32;
        }
        if let Some(r) = c.current_cycle() {
            check_record(&r, &cfg);
        }
        assert!(c.injection_duration_s().is_finite());
    }
    // Injector never open longer than the largest injection (in samples).
    assert!(max_open_run <= 800, "injector open {max_open_run} samples");
    // Never stalls: a cycle takes at most a timeout, the longest injection and a timeout
    // (samples counted; the sample clock is the input's, so leaps ahead only shorten this).
    assert!(
        max_gap <= 600 + 800 + 600 + 1,
        "{max_gap} samples without a spark"
    );
    assert!(sparks > n_samples / 2100, "{sparks} sparks");
    // Both bounds were reached, so both clamps were exercised.
    assert!(at_min > 0 && at_max > 0, "min {at_min}, max {at_max}");
}

#[test]
fn the_clock_survives_bad_stamps_and_follows_a_real_leap() {
    // When does the 40 ms start-up injection end, given the stamps?
    let end_of_injection = |stamp: &dyn Fn(usize) -> f64| -> (usize, u32) {
        let mut c = controller();
        for n in 0..2000 {
            let out = c.on_sample(&sample(stamp(n), P_ATM, P_ATM));
            if out.events.injection_ended {
                return (n, c.current_cycle().unwrap().invalid_samples);
            }
        }
        panic!("the injection never ended");
    };
    // Regular stamps.
    assert_eq!(end_of_injection(&|n| n as f64 * DT), (400, 0));
    // Single absurd stamps (huge, backwards, NaN) are replaced by the previous time + dt.
    let glitchy = |n: usize| match n {
        100 => f64::MAX,
        150 => -1e300,
        200 => 1e5,
        250 => f64::NAN,
        _ => n as f64 * DT,
    };
    assert_eq!(end_of_injection(&glitchy), (400, 4));
    // A real leap of 1 s at sample 100, confirmed by the next stamp: the clock follows it
    // (the leap itself counts as one bad stamp), so the 40 ms are over at sample 101.
    let leap = |n: usize| n as f64 * DT + if n >= 100 { 1.0 } else { 0.0 };
    assert_eq!(end_of_injection(&leap), (101, 1));
}
