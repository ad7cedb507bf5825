//! Noise-free synthetic strokes: every event at the sample the rules predict.

mod common;

use common::*;
use flpec_control::{Config, CycleRecord, Event, Mode};

const H: f64 = 2800.0;

/// Index of the first sample strictly after time `t`.
fn first_sample_after(t: f64) -> usize {
    (t / DT).floor() as usize + 1
}

/// The controller detects on the mean of the last 8 samples of P_p (0.8 ms at 10 kHz).
const WINDOW: usize = 8;

/// That mean, sample by sample, from the P_p the controller was given.
fn averaged(steps: &[Step]) -> Vec<f64> {
    (0..steps.len())
        .map(|n| {
            let from = (n + 1).saturating_sub(WINDOW);
            steps[from..=n].iter().map(|s| s.pp).sum::<f64>() / (n + 1 - from) as f64
        })
        .collect()
}

/// The first sample after `from` at which `avg` is below `level`.
fn first_below(avg: &[f64], from: usize, level: f64) -> usize {
    (from..avg.len())
        .find(|&n| avg[n] < level)
        .expect("crosses")
}

/// The spark the rule predicts for the valley near time `t_valley`: its minimum sample on the
/// average, then the first sample at which the average is `h` above that minimum.
fn predicted_spark(avg: &[f64], t_valley: f64) -> usize {
    let c = (t_valley / DT).round() as usize;
    let n_min = (c - 100..c + 100)
        .min_by(|&a, &b| avg[a].total_cmp(&avg[b]))
        .unwrap();
    (n_min..avg.len())
        .find(|&n| avg[n] > avg[n_min] + H)
        .expect("rises")
}

/// Samples the 8-sample mean lags a signal by: (8 - 1) / 2.
const DELAY_S: f64 = 3.5 * DT;

fn count(steps: &[Step], e: Event) -> usize {
    steps.iter().filter(|s| s.out.events.contains(e)).count()
}

fn samples_with(steps: &[Step], e: Event) -> Vec<usize> {
    steps
        .iter()
        .filter(|s| s.out.events.contains(e))
        .map(|s| s.n)
        .collect()
}

#[test]
fn start_up_injects_then_sparks_when_the_injection_ends() {
    let mut c = controller();
    let (steps, _) = run(&mut c, 500, |_, p0| Stroke::pumping(p0), || 0.0, |_| {});
    let open: Vec<usize> = steps
        .iter()
        .filter(|s| s.out.commands.injector_open)
        .map(|s| s.n)
        .collect();
    // 0.040 s at 1e-4 s: samples 0..=399 hold the injector open.
    assert_eq!(open, (0..400).collect::<Vec<_>>());
    assert_eq!(samples_with(&steps, Event::InjectionStarted), vec![0]);
    assert_eq!(samples_with(&steps, Event::InjectionEnded), vec![400]);
    assert_eq!(samples_with(&steps, Event::Spark), vec![400]);
    assert!(steps[400].out.commands.spark && !steps[401].out.commands.spark);
    assert!(steps.iter().all(|s| !s.out.commands.exhaust_open));
    let cycle = c.current_cycle().expect("cycle 0 runs");
    assert_eq!(cycle.index, 0);
    assert_eq!(cycle.t_spark_s, 400.0 * DT);
    assert_eq!(cycle.injection_duration_s, 0.040);
    assert_eq!(cycle.next_injection_s, None);
    assert_eq!(c.mode(), Mode::PowerStroke);
}

/// The first two cycles of clean pumping strokes; returns the steps, strokes and records.
fn two_pumping_cycles(pe_peak_pa: f64) -> (Vec<Step>, Vec<(f64, Stroke)>, Vec<CycleRecord>) {
    let mut c = controller();
    let mut records = Vec::new();
    let (steps, strokes) = run(
        &mut c,
        4000,
        |_, p0| Stroke {
            pe_peak_pa,
            ..Stroke::pumping(p0)
        },
        || 0.0,
        |r| records.push(r),
    );
    (steps, strokes, records)
}

#[test]
fn clean_pumping_stroke_end_of_pumping_update_injection_exhaust_and_spark() {
    let (steps, strokes, records) = two_pumping_cycles(400e3);
    let (t_spark, stroke) = strokes[0];
    assert!(stroke.pumps());

    // Exactly one end of pumping in cycle 0, at the first sample past P_p = P_s - h down.
    let cycle0 = |s: &&Step| s.t > t_spark && s.t <= strokes[1].0;
    let ends: Vec<usize> = steps
        .iter()
        .filter(cycle0)
        .filter(|s| s.out.events.end_of_pumping)
        .map(|s| s.n)
        .collect();
    let avg = averaged(&steps);
    let n_spark = (t_spark / DT).round() as usize;
    let n_pumping = (n_spark..).find(|&n| avg[n] > P_S + H).unwrap();
    let expected = first_below(&avg, n_pumping, P_S - H);
    assert_eq!(ends, vec![expected]);
    // That is P_p = P_s - h down on the signal, plus the averaging delay.
    let raw = first_sample_after(t_spark + stroke.fall_through_s(P_S - H));
    assert!(
        expected >= raw && expected <= raw + 4,
        "{expected} vs {raw}"
    );
    assert_eq!(count(&steps, Event::StrokePeak), 0);
    let pumping: Vec<usize> = steps
        .iter()
        .filter(cycle0)
        .filter(|s| s.out.events.pumping_started)
        .map(|s| s.n)
        .collect();
    assert_eq!(pumping, vec![n_pumping]);

    // (24), pumped branch, small gain, with P_e of that sample.
    let t_end = expected as f64 * DT;
    let pe = stroke.pe(t_end - t_spark);
    let next = 0.040 - 6e-8 * (pe - P_ATM);
    let r0 = records[0];
    assert_eq!(r0.index, 0);
    assert_eq!(r0.pumped, Some(true));
    assert_eq!(r0.pe_at_pump_end_pa, Some(pe));
    assert_eq!(r0.t_end_of_stroke_s, Some(t_end));
    assert!((r0.next_injection_s.unwrap() - next).abs() < 1e-15);
    assert!((r0.max_pp_pa.unwrap() - stroke.peak_shown_pa()).abs() < 50.0);
    assert_eq!(r0.recovery, None);
    assert!(next < 0.040 && next > 0.020, "a real shortening: {next}");

    // Injection and exhaust start at that sample and last round(next / dt) samples.
    let n_inj = (next / DT).round() as usize;
    let window = expected - 5..expected + n_inj + 5;
    let inj: Vec<usize> = window
        .clone()
        .filter(|&n| steps[n].out.commands.injector_open)
        .collect();
    let exh: Vec<usize> = window
        .clone()
        .filter(|&n| steps[n].out.commands.exhaust_open)
        .collect();
    assert_eq!(inj, (expected..expected + n_inj).collect::<Vec<_>>());
    assert_eq!(exh, inj);
    assert!(steps[expected].out.events.injection_started);
    assert!(steps[expected].out.events.exhaust_opened);
    let t_inj_end = (expected + n_inj) as f64 * DT;
    assert!(steps[expected + n_inj].out.events.injection_ended);

    // This injection (about 28 ms) ends after the first valley (50 ms after the spark) has
    // been confirmed, while P_p rises: the spark waits for the next valley.
    let tau_ie = t_inj_end - t_spark;
    assert!(tau_ie > stroke.valley_s(0) + stroke.rise_by(0, H) + 5e-4);
    assert!(tau_ie < stroke.valley_s(1));
    let t_valley = t_spark + stroke.valley_s(1);
    let sparks = samples_with(&steps, Event::Spark);
    assert_eq!(sparks[0], 400);
    let spark1 = sparks[1];
    assert_eq!(spark1, predicted_spark(&avg, t_valley));
    // After the true minimum, by the rise to h plus the averaging delay (within one sample).
    let late = spark1 as f64 * DT - t_valley;
    let rule = stroke.rise_by(1, H) + DELAY_S;
    assert!(
        late > 0.0 && (late - rule).abs() <= DT,
        "{late} s after the minimum, rule {rule}"
    );

    // The record of cycle 0 and cycle 1's injection.
    assert_eq!(r0.period_s, Some(spark1 as f64 * DT - t_spark));
    assert_eq!(r0.t_injection_end_s, Some(t_inj_end));
    assert_eq!(
        records[1].injection_duration_s,
        r0.next_injection_s.unwrap()
    );
    assert_eq!(records[1].index, 1);
}

#[test]
fn short_injection_sparks_at_the_first_valley() {
    // A large P_e at the end of pumping: T_d(1) hits its lower bound, the injection ends
    // before the first valley, and the spark comes right after that valley.
    let (steps, strokes, records) = two_pumping_cycles(5.0e6);
    let (t_spark, stroke) = strokes[0];
    assert_eq!(records[0].next_injection_s, Some(0.005));
    let t_ie = records[0].t_injection_end_s.unwrap();
    assert!(t_ie - t_spark < stroke.valley_s(0));
    let spark1 = samples_with(&steps, Event::Spark)[1];
    assert_eq!(
        spark1,
        predicted_spark(&averaged(&steps), t_spark + stroke.valley_s(0))
    );
    let late = spark1 as f64 * DT - (t_spark + stroke.valley_s(0));
    let rule = stroke.rise_by(0, H) + DELAY_S;
    assert!(
        (late - rule).abs() <= DT,
        "{late} s after the minimum, rule {rule}"
    );
}

#[test]
fn sharp_minimum_is_sparked_within_one_sample() {
    // A bounce with cusps at its minima (P_p rises 25 kPa in the first sample after each):
    // the spark comes as soon as the 8-sample mean has risen h, 3 samples after the minimum.
    let mut c = controller();
    let mut pps = Vec::new();
    let mut sparks = Vec::new();
    let mut t_spark0 = None;
    for n in 0..3000 {
        let t = n as f64 * DT;
        let pp = match t_spark0 {
            None => P_ATM,
            Some(ts) => {
                // A no-pump stroke: up 400 kPa in 20 ms, then cusped valleys every 50 ms.
                let tau: f64 = t - ts;
                if tau < 0.020 {
                    P_ATM + 400e3 * tau / 0.020
                } else {
                    let u = (tau - 0.020) % 0.050;
                    P_ATM + 400e3 * ((u - 0.025).abs() / 0.025).sqrt()
                }
            }
        };
        let out = c.on_sample(&sample(t, P_ATM, pp));
        pps.push(pp);
        if out.commands.spark {
            sparks.push(n);
            t_spark0.get_or_insert(t);
        }
        if sparks.len() == 2 && n > sparks[1] + 50 {
            break;
        }
    }
    assert_eq!(sparks.len(), 2);
    let r = c.take_completed_cycle().unwrap();
    assert_eq!(r.index, 0);
    // T_d(1) = 0.040 + 1e-7 (653 - 501.3) kPa = 55 ms from the peak at 20 ms: it ends after
    // the valley at 45 ms and before the one at 95 ms.
    let tie = r.t_injection_end_s.unwrap() - r.t_spark_s;
    assert!(tie > 0.050 && tie < 0.090, "{tie}");
    let lo = sparks[0] + 900;
    let n_min = (lo..sparks[1])
        .min_by(|&a, &b| pps[a].total_cmp(&pps[b]))
        .unwrap();
    assert_eq!(n_min, sparks[0] + 950);
    // The mean of the 8 samples up to n_min + k rises above its minimum by about
    // (400 kPa sqrt(1e-4 / 0.025)) (1 + .. + k) / 8: 3.2 kPa > h at k = 1 already, but the
    // mean's own minimum lags: it sits at n_min + 3 or 4.
    let mean = |n: usize| pps[n + 1 - WINDOW..=n].iter().sum::<f64>() / WINDOW as f64;
    let m_min = (n_min..n_min + 8)
        .min_by(|&a, &b| mean(a).total_cmp(&mean(b)))
        .unwrap();
    let expected = (m_min..).find(|&n| mean(n) > mean(m_min) + H).unwrap();
    assert_eq!(sparks[1], expected);
    assert!(
        sparks[1] > n_min && sparks[1] - n_min <= 6,
        "{} vs {n_min}",
        sparks[1]
    );
}

#[test]
fn no_pump_stroke_lengthens_the_injection_with_the_large_gain() {
    let mut c = controller();
    let mut records = Vec::new();
    let weak = |_, p0| Stroke {
        peak_pa: 450e3,
        clip: None,
        ..Stroke::pumping(p0)
    };
    let (steps, strokes) = run(&mut c, 3000, weak, || 0.0, |r| records.push(r));
    let (t_spark, stroke) = strokes[0];
    assert!(!stroke.pumps());
    assert_eq!(
        count(
            &steps[..first_sample_after(strokes[1].0)],
            Event::PumpingStarted
        ),
        0
    );
    assert_eq!(
        count(
            &steps[..first_sample_after(strokes[1].0)],
            Event::EndOfPumping
        ),
        0
    );
    let peaks = samples_with(&steps, Event::StrokePeak);
    // The first sample h below the (sampled) maximum, just after the peak at 25 ms.
    let t_peak = t_spark + stroke.rise_s;
    let avg = averaged(&steps);
    let n_spark = (t_spark / DT).round() as usize;
    let max = avg[n_spark..peaks[0]]
        .iter()
        .cloned()
        .fold(f64::MIN, f64::max);
    let n_max = (n_spark..peaks[0]).find(|&n| avg[n] == max).unwrap();
    assert_eq!(peaks[0], first_below(&avg, n_max, max - H));
    let fall_by_h = stroke.fall_s * (1.0 - 2.0 * H / (450e3 - P_ATM)).acos() / std::f64::consts::PI;
    let pk = peaks[0] as f64 * DT;
    let rule = t_peak + fall_by_h + DELAY_S;
    assert!((pk - rule).abs() <= DT, "peak seen at {pk}, rule {rule}");
    let r0 = records[0];
    assert_eq!(r0.pumped, Some(false));
    assert_eq!(r0.pe_at_pump_end_pa, None);
    let max_pp = r0.max_pp_pa.unwrap();
    assert_eq!(max_pp, max);
    assert!((max_pp - 450e3).abs() < 100.0);
    let next = 0.040 - 1e-7 * (max_pp - P_S);
    assert!((r0.next_injection_s.unwrap() - next).abs() < 1e-15);
    assert!(next > 0.060, "lengthened by the large gain: {next}");
    assert!(steps[peaks[0]].out.commands.injector_open);
    assert!(steps[peaks[0]].out.commands.exhaust_open);
}

#[test]
fn exhaust_duration_override_and_shut_at_the_spark() {
    // An exhaust longer than the injection is shut at the spark; a shorter one on time.
    for (exhaust_s, shut_by_spark) in [(0.2, true), (0.010, false)] {
        let config = Config {
            exhaust_duration_s: Some(exhaust_s),
            ..Config::default()
        };
        let mut c = flpec_control::IterativeController::new(config).unwrap();
        let (steps, _) = run(&mut c, 2500, |_, p0| Stroke::pumping(p0), || 0.0, |_| {});
        let opened = samples_with(&steps, Event::ExhaustOpened);
        let closed = samples_with(&steps, Event::ExhaustClosed);
        let sparks = samples_with(&steps, Event::Spark);
        assert!(
            opened.len() >= 2 && closed.len() >= 2,
            "two ends of stroke in 2500 samples"
        );
        if shut_by_spark {
            assert_eq!(closed[0], sparks[1]);
            assert!(!steps[sparks[1]].out.commands.exhaust_open);
        } else {
            assert_eq!(closed[0] - opened[0], 100);
        }
    }
}

/// Strokes after which the piston stops at the first valley and stays (it hit its end stop):
/// no minimum of `V_e` follows, so the spark comes once the piston is seen at rest.
fn stopping_stroke(pe_peak_pa: f64) -> (Vec<Step>, Vec<(f64, Stroke)>, Vec<CycleRecord>) {
    let mut c = controller();
    let mut records = Vec::new();
    let stop = |_, p0| Stroke {
        pe_peak_pa,
        bounce_pa: 0.0,
        bounce_floor_pa: 0.0,
        ..Stroke::pumping(p0)
    };
    let (steps, strokes) = run(&mut c, 2500, stop, || 0.0, |r| records.push(r));
    (steps, strokes, records)
}

#[test]
fn piston_at_rest_sparks_when_the_injection_ends() {
    // T_d(1) of about 38 ms ends well over 20 ms after the piston came to rest (at the valley,
    // 50 ms after the spark): spark right then.
    let (steps, _, records) = stopping_stroke(100e3);
    let ie = (records[0].t_injection_end_s.unwrap() / DT).round() as usize;
    let sparks = samples_with(&steps, Event::Spark);
    assert_eq!(sparks[1], ie);
    assert!(steps[ie].out.events.piston_at_rest);
    assert_eq!(records[0].recovery, None);
    assert_eq!(count(&steps[..ie + 1], Event::Recovery), 0);
}

#[test]
fn piston_at_rest_needs_20_ms_of_quiet() {
    // A 5 ms injection ends while the piston still moves: the spark waits until P_p has been
    // within 2 h for 20 ms.
    let (steps, strokes, records) = stopping_stroke(5e6);
    let (t_spark, s) = strokes[0];
    let ie = (records[0].t_injection_end_s.unwrap() / DT).round() as usize;
    let spark1 = samples_with(&steps, Event::Spark)[1];
    assert!(steps[spark1].out.events.piston_at_rest);
    // When the clean P_p came within 2 h of where it stopped (the valley).
    let n0 = (t_spark / DT).round() as usize;
    let after_peak = n0 + (s.rise_s / DT) as usize;
    let quiet = (after_peak..)
        .find(|&n| s.pp(n as f64 * DT - t_spark) - s.valley_pa <= 2.0 * H)
        .unwrap();
    assert!(ie < quiet, "the injection ends before the piston stops");
    assert!(
        spark1 >= quiet + 200 && spark1 <= quiet + 200 + 40,
        "{spark1} vs {quiet}"
    );
}
