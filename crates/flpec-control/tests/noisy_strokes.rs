//! Thousands of seeded random strokes with the default band-limited sensor noise on `P_p`:
//! every event once per cycle, at its place, none missed, none doubled.

mod common;

use common::*;
use flpec_control::{CycleRecord, Event, Recovery};
use std::f64::consts::PI;

const H: f64 = 2800.0;
/// Filtered noise standard deviation at the default level (checked below).
const SIGMA: f64 = 930.0;
/// The delay of the controller's moving average on `P_p` (8 samples at 10 kHz).
const DELAY_S: f64 = 3.5 * DT;

#[test]
fn default_noise_level_is_about_0_93_kpa_filtered() {
    let mut noise = BandLimitedNoise::default_level(7);
    let n = 200_000;
    let (mut s, mut s2) = (0.0, 0.0);
    for _ in 0..n {
        let x = noise.next();
        s += x;
        s2 += x * x;
    }
    let mean = s / n as f64;
    let std = (s2 / n as f64 - mean * mean).sqrt();
    assert!((std - 930.0).abs() < 40.0, "filtered std {std}");
    assert!(mean.abs() < 30.0, "mean {mean}");
    // The controller's 8-sample mean of it: a little less noisy (0.7), and much smoother: its
    // change over 0.3 ms (what fakes an extremum) is under half the raw noise's.
    let mut window = [0.0; 8];
    let (mut raw_hist, mut avg_hist) = ([0.0; 3], [0.0; 3]);
    let (mut a2, mut draw2, mut davg2) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let x = noise.next();
        window[i % 8] = x;
        let m = window.iter().sum::<f64>() / 8.0;
        if i >= 8 {
            a2 += m * m;
            draw2 += (x - raw_hist[i % 3]).powi(2);
            davg2 += (m - avg_hist[i % 3]).powi(2);
        }
        raw_hist[i % 3] = x;
        avg_hist[i % 3] = m;
    }
    let k = (n - 8) as f64;
    let (averaged, d_raw, d_avg) = ((a2 / k).sqrt(), (draw2 / k).sqrt(), (davg2 / k).sqrt());
    assert!(
        averaged > 0.6 * std && averaged < 0.8 * std,
        "averaged std {averaged}"
    );
    assert!(
        d_avg < 0.5 * d_raw,
        "0.3 ms change: averaged {d_avg}, raw {d_raw}"
    );
}

macro_rules! ensure {
    ($c:expr, $($fmt:tt)+) => {
        let ok: bool = $c;
        if !ok {
            return Err(format!($($fmt)+));
        }
    };
}

macro_rules! ensure_eq {
    ($a:expr, $b:expr, $($fmt:tt)+) => {
        if $a != $b {
            return Err(format!("{:?} != {:?}: {}", $a, $b, format!($($fmt)+)));
        }
    };
}

/// A random stroke from `p0`: pumping or not, 20 Hz give or take, random `P_e`.
fn random_stroke(rng: &mut Rng, p0: f64) -> Stroke {
    let valley = rng.range(P_ATM - 2e3, P_ATM + 10e3);
    let pumping = rng.uniform() < 0.6;
    let (peak, clip) = if pumping {
        (
            rng.range(P_S + 150e3, P_S + 800e3),
            Some(rng.range(0.1, 0.2)),
        )
    } else {
        (rng.range(p0 + 60e3, P_S - 30e3), None)
    };
    Stroke {
        p0_pa: p0,
        rise_s: rng.range(0.020, 0.030),
        peak_pa: peak,
        fall_s: rng.range(0.020, 0.030),
        valley_pa: valley,
        bounce_half_s: rng.range(0.020, 0.026),
        bounce_pa: rng.range(60e3, 300e3),
        bounce_decay: rng.range(0.5, 0.9),
        bounce_floor_pa: 60e3,
        clip,
        pe_peak_pa: rng.range(0.0, 1.0e6),
    }
}

/// Times of the samples in `[from, to)` with event `e` (sample n is at n DT).
fn times(steps: &[Step], from: f64, to: f64, e: Event) -> Vec<f64> {
    let index = |t: f64| ((t / DT - 1e-6).ceil() as usize).min(steps.len());
    let (a, b) = (index(from), index(to));
    steps[a..b]
        .iter()
        .filter(|s| s.out.events.contains(e))
        .map(|s| s.t)
        .collect()
}

/// Checks cycle `k` (stroke `strokes[k]`, from its spark to the next) against the truth.
fn check_cycle(
    steps: &[Step],
    strokes: &[(f64, Stroke)],
    rec: &CycleRecord,
    k: usize,
) -> Result<(), String> {
    let (ts, s) = strokes[k];
    let t_next = strokes[k + 1].0;
    let ctx = format!("cycle {k}: {s:?} record {rec:?}");
    ensure_eq!(rec.index as usize, k, "{ctx}");
    ensure_eq!(rec.t_spark_s, ts, "{ctx}");
    ensure!(rec.recovery.is_none(), "{ctx}");
    ensure_eq!(rec.pumped, Some(s.pumps()), "{ctx}");

    let pumping = times(steps, ts, t_next, Event::PumpingStarted);
    let eop = times(steps, ts, t_next, Event::EndOfPumping);
    let peak = times(steps, ts, t_next, Event::StrokePeak);
    let t_end = rec.t_end_of_stroke_s.expect("an end of stroke");
    if s.pumps() {
        ensure_eq!(pumping.len(), 1, "{ctx}");
        ensure_eq!(eop, vec![t_end], "{ctx}");
        ensure!(peak.is_empty(), "{ctx}");
        // On the fall, between the samples where the clean P_p passes P_s - h + 6 sigma and
        // P_s - h - 6 sigma.
        let through = |level: f64| {
            let raw = match s.clip {
                Some(k) if level > P_S => P_S + (level - P_S) / k,
                _ => level,
            };
            let c = 2.0 * (raw - s.valley_pa) / (s.peak_pa - s.valley_pa) - 1.0;
            s.rise_s + s.fall_s * c.acos() / std::f64::consts::PI
        };
        let (early, late) = (
            through(P_S - H + 6.0 * SIGMA),
            through(P_S - H - 6.0 * SIGMA),
        );
        let tau = t_end - ts;
        ensure!(
            tau > early && tau < late + 5.0 * DT,
            "{ctx}: {tau} not in [{early}, {late}]"
        );
        ensure_eq!(rec.pe_at_pump_end_pa, Some(s.pe(t_end - ts)), "{ctx}");
    } else {
        ensure!(pumping.is_empty(), "{ctx}");
        ensure!(eop.is_empty(), "{ctx}");
        ensure_eq!(peak, vec![t_end], "{ctx}");
        // Within a few ms of the true peak, and near its top.
        let dt_peak = t_end - (ts + s.rise_s);
        // Not before the top (3 ms: where noise hides the curvature of the weakest strokes),
        // and no later than the clean fall by h, plus the averaging delay, plus 2 ms.
        let fall_by_h = s.fall_s * (1.0 - 2.0 * H / (s.peak_pa - s.valley_pa)).acos() / PI;
        let late = fall_by_h + DELAY_S + 2e-3;
        ensure!(
            dt_peak > -3e-3 && dt_peak < late,
            "{ctx}: {dt_peak} s from the peak"
        );
    }
    // One injection and one exhaust opening, at the end of stroke; one spark at the end.
    ensure_eq!(
        times(steps, ts + 1e-9, t_next, Event::InjectionStarted),
        vec![t_end],
        "{ctx}"
    );
    ensure_eq!(
        times(steps, ts, t_next, Event::ExhaustOpened),
        vec![t_end],
        "{ctx}"
    );
    ensure_eq!(
        times(steps, ts + 1e-9, t_next + 1e-9, Event::Spark),
        vec![t_next],
        "{ctx}"
    );

    // The spark at the valley (minimum of V_e) the rule picks: the first one confirmed after
    // the end of the injection. Noise moves a confirmation by a few ms around the flat bottom
    // of a valley: when the injection ends within 3 ms of a clean confirmation, either
    // neighbour is right. "At a valley": from 3 ms before it (where the noise hides the
    // curvature) to the clean rise by h, plus the averaging delay, plus 2 ms after it;
    // sparking on a flank or a top, or one valley too late, fails this.
    let tie = rec.t_injection_end_s.expect("injection end") - ts;
    let tau_spark = t_next - ts;
    ensure!(tau_spark >= tie, "{ctx}");
    let confirm = |m: u32| s.valley_s(m) + s.rise_by(m, H);
    let m_star = (0..20).find(|&m| confirm(m) >= tie).unwrap();
    let mut allowed = vec![m_star];
    if confirm(m_star) - tie < 3e-3 {
        allowed.push(m_star + 1);
    }
    if m_star > 0 && tie - confirm(m_star - 1) < 3e-3 {
        allowed.push(m_star - 1);
    }
    let clean = s.pp(tau_spark);
    let near = allowed.iter().any(|&m| {
        let d = tau_spark - s.valley_s(m);
        d > -3e-3 && d < s.rise_by(m, H) + DELAY_S + 2e-3
    });
    ensure!(
        near,
        "{ctx}: spark {tau_spark} s after its own, {:.0} Pa above the valley, injection end \
         {tie}, valleys {allowed:?}",
        clean - s.valley_pa
    );
    Ok(())
}

/// Runs `n_strokes` random strokes from `seed` with default noise; checks every cycle.
fn noisy_run(seed: u64, n_strokes: usize) -> (usize, usize) {
    let mut rng = Rng::new(seed);
    let mut noise = BandLimitedNoise::default_level(seed ^ 0xA5A5);
    let mut c = controller();
    let mut records = Vec::new();
    // Up to 80 ms of injection + ~55 ms of spark wait + ~30 ms of stroke: 1700 samples each.
    let (steps, strokes) = run(
        &mut c,
        400 + 1700 * n_strokes,
        |_, p0| random_stroke(&mut rng, p0),
        || noise.next(),
        |r| records.push(r),
    );
    let recoveries: Vec<f64> = steps
        .iter()
        .filter(|s| s.out.events.recovery.is_some())
        .map(|s| s.t)
        .collect();
    assert!(
        recoveries.is_empty(),
        "seed {seed}: recoveries at {recoveries:?}"
    );
    assert!(steps
        .iter()
        .all(|s| !(s.out.commands.spark && s.out.commands.injector_open)));
    // Every spark but the last completes a cycle (a spark at the very last sample starts no
    // stroke in the stream).
    let (r, n) = (records.len(), strokes.len());
    assert!(
        r + 1 == n || (r == n && steps.last().unwrap().out.commands.spark),
        "{r} records, {n} strokes"
    );
    let failures: Vec<String> = records
        .iter()
        .enumerate()
        .filter(|(k, _)| k + 1 < strokes.len())
        .filter_map(|(k, rec)| check_cycle(&steps, &strokes, rec, k).err())
        .collect();
    for f in failures.iter().take(3) {
        let short = f.find(" record ").map_or(f.as_str(), |i| &f[..i]);
        let tail = f.rfind("}: ").map_or("", |i| &f[i + 3..]);
        eprintln!("seed {seed}: {short} ... {tail}");
    }
    (records.len(), failures.len())
}

#[test]
fn thousands_of_noisy_strokes_no_double_or_missed_events() {
    let (mut cycles, mut wrong) = (0, 0);
    for seed in 1..=8 {
        let (c, w) = noisy_run(seed, 300);
        cycles += c;
        wrong += w;
    }
    assert_eq!(wrong, 0, "{wrong} of {cycles} cycles wrong");
    assert!(cycles >= 8 * 200, "only {cycles} cycles");
}

#[test]
fn noise_on_a_still_piston_never_fakes_an_event() {
    // After the first spark, a misfire: P_p stays at the atmosphere with noise. Only the
    // stroke timeout and the rest rule may act, never earlier than they should.
    let mut c = controller();
    let mut noise = BandLimitedNoise::default_level(99);
    let mut evs = Vec::new();
    for n in 0..20_000 {
        let t = n as f64 * DT;
        let out = c.on_sample(&sample(t, P_ATM, P_ATM + noise.next()));
        for e in out.events.iter() {
            evs.push((n, e, out.events.recovery));
        }
    }
    let at = |wanted: Event| -> Vec<usize> {
        evs.iter()
            .filter(|(_, e, _)| *e == wanted)
            .map(|(n, _, _)| *n)
            .collect()
    };
    for e in [
        Event::PumpingStarted,
        Event::EndOfPumping,
        Event::StrokePeak,
    ] {
        assert!(at(e).is_empty(), "{e:?} from noise");
    }
    // Spark at 400; stroke timeout 600 samples later; injection of 80 ms (the no-pump branch
    // lengthens to the bound); the piston has been still all along, so the spark comes as
    // soon as the injection ends: a misfire cycle is 600 + 800 samples.
    let timeouts = at(Event::Recovery);
    assert!(evs
        .iter()
        .all(|(_, _, r)| r.is_none_or(|r| r == Recovery::NoStrokeEndTimeout)));
    let cycles = (20_000 - 400 - 1) / 1400;
    assert_eq!(
        timeouts,
        (0..=cycles).map(|k| 1000 + 1400 * k).collect::<Vec<_>>()
    );
    let rests = at(Event::PistonAtRest);
    assert_eq!(
        rests,
        (0..cycles).map(|k| 1800 + 1400 * k).collect::<Vec<_>>()
    );
    assert_eq!(at(Event::Spark)[1..], rests[..]);
}
