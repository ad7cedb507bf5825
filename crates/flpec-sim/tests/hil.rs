//! Plant and controller over UDP (issue 28), in process: `serve` on a thread, a controller
//! (the scenario's own, a replay of a recorded stream, or a misbehaving test client) on
//! another, all on loopback, every wait bounded.
//!
//! Lockstep is held to `flpec run` byte for byte (trace.csv and the plant's and commands'
//! rows of events.csv; the controller's own detections stay on its side of the link).

use std::cell::RefCell;
use std::fs;
use std::net::{SocketAddr, UdpSocket};
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

use flpec_control::{Commands, Controller, Output, Sample};
use flpec_link::{Command, SAMPLE_LEN};
use flpec_sim::hil::{self, ControlEnd, ControlOptions, HilError, Mode, ServeOptions};
use flpec_sim::output::{run_to_dir, run_to_dir_with, RunFiles};
use flpec_sim::run::controller_for;
use flpec_sim::Scenario;

fn scenario(name: &str, sets: &[&str]) -> Scenario {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::load(name, &sets).expect("scenario loads")
}

fn fresh_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flpec-hil-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    d
}

/// `serve` on its own thread, bound to a free loopback port: the port and the thread.
fn spawn_serve(
    s: &Scenario,
    options: ServeOptions,
    dir: &Path,
) -> (SocketAddr, JoinHandle<Result<RunFiles, HilError>>) {
    let socket = hil::bind("127.0.0.1:0").expect("binds");
    let addr = socket.local_addr().unwrap();
    let (s, dir) = (s.clone(), dir.to_path_buf());
    let h = std::thread::spawn(move || {
        hil::serve(
            &s,
            socket,
            &options,
            &dir,
            None,
            &mut [],
            Arc::new(AtomicBool::new(false)),
        )
    });
    (addr, h)
}

fn lockstep(timeout_s: f64) -> ServeOptions {
    ServeOptions {
        mode: Mode::Lockstep,
        timeout_s,
        hello_timeout_s: 10.0,
        ..ServeOptions::default()
    }
}

/// The rows of events.csv the plant side knows too: all but the controller's detections.
fn plant_events(dir: &Path) -> Vec<String> {
    const DETECTIONS: [&str; 10] = [
        "pumping_started",
        "end_of_pumping",
        "stroke_peak",
        "piston_at_rest",
        "cycle_completed",
        "recovery",
        "misfire_detected",
        "respark",
        "pause",
        "resume",
    ];
    fs::read_to_string(dir.join("events.csv"))
        .unwrap()
        .lines()
        .filter(|l| !DETECTIONS.contains(&l.split(',').nth(1).unwrap_or("")))
        .map(str::to_string)
        .collect()
}

fn sparks(files: &RunFiles) -> Vec<f64> {
    files
        .summary
        .cycles
        .iter()
        .flatten()
        .map(|c| c.t_spark_s)
        .collect()
}

/// Lockstep with the scenario's controller over loopback against `flpec run`.
fn lockstep_equals_run(name: &str, sets: &[&str], min_sparks: usize) {
    let s = scenario(name, sets);
    let (d_run, d_served) = (
        fresh_dir(&format!("{name}-run")),
        fresh_dir(&format!("{name}-served")),
    );
    let offline = run_to_dir(&s, &d_run, None, &mut []).unwrap();
    assert!(offline.summary.complete, "{:?}", offline.summary.failure);
    let (addr, plant) = spawn_serve(&s, lockstep(10.0), &d_served);
    let socket = hil::connect(&addr.to_string()).unwrap();
    let mut controller = controller_for(&s).unwrap();
    let mut cycles = 0;
    let report = hil::control(
        &socket,
        controller.as_mut(),
        &ControlOptions { timeout_s: 10.0 },
        &AtomicBool::new(false),
        &mut |_| cycles += 1,
    )
    .unwrap();
    let served = plant.join().unwrap().unwrap();
    assert!(served.summary.complete, "{:?}", served.summary.failure);
    assert_eq!(report.ended, ControlEnd::LastSample);
    let h = served.summary.hil.as_ref().unwrap();
    assert_eq!(h.mode, "lockstep");
    assert_eq!(h.samples_sent, report.samples);
    assert_eq!(h.commands_received, h.samples_sent);
    assert_eq!(h.commands_applied, h.samples_sent);
    assert_eq!(
        (h.dropped_malformed, h.out_of_order, h.dropped_unsent_seq),
        (0, 0, 0)
    );
    let rate = s.sensors.sample_rate_hz;
    assert_eq!(
        h.samples_sent,
        hil::sample_count(s.simulation.t_end_s, 1.0 / rate)
    );
    assert!(h.plant_cpu_max_us.is_some() && h.plant_wall_p50_us.is_some());
    let trace_run = fs::read(d_run.join("trace.csv")).unwrap();
    assert!(
        trace_run == fs::read(d_served.join("trace.csv")).unwrap(),
        "{name}: the served trace differs from flpec run's"
    );
    assert_eq!(plant_events(&d_run), plant_events(&d_served), "{name}");
    let t = sparks(&offline);
    assert!(t.len() >= min_sparks, "{name}: only {} cycles", t.len());
    assert_eq!(t, sparks(&served), "{name}: spark instants");
    assert!(
        cycles >= min_sparks - 1,
        "the controller's side saw {cycles} cycles"
    );
}

#[test]
fn lockstep_over_loopback_is_flpec_run_for_the_closed_loop() {
    lockstep_equals_run("closed-loop", &["simulation.t_end_s=0.25"], 3);
}

#[test]
fn lockstep_over_loopback_is_flpec_run_for_the_misfires() {
    // Through the two misfires (sparks 7 and 8) and the controller's recovery.
    lockstep_equals_run("misfire", &["simulation.t_end_s=0.6"], 7);
}

#[test]
fn lockstep_over_loopback_is_flpec_run_for_the_air_supply() {
    // Through a pause of the supply control (the reservoir full) and the resumption.
    lockstep_equals_run("air-supply", &["simulation.t_end_s=0.8"], 5);
}

/// Records the commands its controller returns, sample by sample.
struct Recording(Box<dyn Controller>, Rc<RefCell<Vec<Commands>>>);

impl Controller for Recording {
    fn on_sample(&mut self, s: &Sample) -> Output {
        let out = self.0.on_sample(s);
        self.1.borrow_mut().push(out.commands);
        out
    }
    fn name(&self) -> &'static str {
        "recording"
    }
}

/// A client that answers sample `k` with `stream[k]` (all off past its end) and, before
/// each answer, sends what `noise(k)` returns; it answers the first `answer_first` samples
/// only (then falls silent) and returns how many samples it saw.
fn client(
    addr: SocketAddr,
    stream: &[Commands],
    answer_first: u64,
    noise: &dyn Fn(u64) -> Vec<Vec<u8>>,
) -> u64 {
    let socket = hil::connect(&addr.to_string()).unwrap();
    socket
        .set_read_timeout(Some(Duration::from_millis(100)))
        .unwrap();
    socket.send(&Command::hello().encode()).unwrap();
    let mut buf = [0u8; 128];
    let mut seen = 0;
    let mut silent_for = 0;
    loop {
        let n = match socket.recv(&mut buf) {
            Ok(n) => n,
            Err(_) => {
                silent_for += 1;
                if silent_for > 50 {
                    return seen; // 5 s of silence: the plant is gone
                }
                continue;
            }
        };
        silent_for = 0;
        assert_eq!(n, SAMPLE_LEN);
        let s = flpec_link::Sample::decode(&buf[..n]).unwrap();
        seen = seen.max(s.seq + 1);
        if s.seq >= answer_first {
            if s.is_last() {
                return seen;
            }
            continue;
        }
        for bytes in noise(s.seq) {
            socket.send(&bytes).unwrap();
        }
        let c = stream.get(s.seq as usize).copied().unwrap_or_default();
        let answer = Command {
            flags: 0,
            seq: s.seq,
            injector_open: c.injector_open,
            exhaust_open: c.exhaust_open,
            spark: c.spark,
        };
        socket.send(&answer.encode()).unwrap();
        if s.is_last() {
            return seen;
        }
    }
}

fn answer(seq: u64, spark: bool) -> Vec<u8> {
    Command {
        flags: 0,
        seq,
        injector_open: true,
        exhaust_open: true,
        spark,
    }
    .encode()
    .to_vec()
}

/// A recorded command stream, replayed by a client that also sends garbage before each
/// answer: wrong magic, wrong version, short, long, a bad boolean, a `seq` not sent yet, a
/// stale `seq` and a duplicate of the last answer. The trace is the recorded run's, and
/// every bad datagram is counted in its class.
#[test]
fn a_replayed_stream_with_garbage_reproduces_the_recorded_run_and_counts_the_garbage() {
    let s = scenario("closed-loop", &["simulation.t_end_s=0.2"]);
    let (d_rec, d_served) = (fresh_dir("replay-rec"), fresh_dir("replay-served"));
    let recorded_stream = Rc::new(RefCell::new(Vec::new()));
    let recording = Recording(controller_for(&s).unwrap(), recorded_stream.clone());
    let recorded =
        run_to_dir_with(&s, Box::new(recording), &d_rec, None, &mut [], &mut |_| {}).unwrap();
    assert!(recorded.summary.complete);
    let stream = recorded_stream.take();
    let n = stream.len() as u64;
    let (addr, plant) = spawn_serve(&s, lockstep(10.0), &d_served);
    // A stranger on another port sends a well-formed answer to sample 10 before the client.
    let stranger = UdpSocket::bind("127.0.0.1:0").unwrap();
    let noise = |k: u64| {
        if k == 10 {
            stranger.send_to(&answer(k, true), addr).unwrap();
        }
        let mut v = Vec::new();
        let mut bad_magic = answer(k, true);
        bad_magic[0] ^= 0xff;
        v.push(bad_magic);
        let mut bad_version = answer(k, true);
        bad_version[4] = 2;
        v.push(bad_version);
        v.push(answer(k, true)[..20].to_vec());
        let mut long = answer(k, true);
        long.push(0);
        v.push(long);
        let mut bad_bool = answer(k, true);
        bad_bool[16] = 2;
        v.push(bad_bool);
        v.push(answer(k + 1, true)); // a sample not sent yet
        if k >= 1 {
            v.push(answer(k - 1, true)); // stale: older than the last answer
        }
        v
    };
    // Plus a duplicate of every answer, sent right after it (the plant sees it while it
    // waits for the next command): the stream itself is sent twice per sample.
    let twice = |k: u64| {
        let mut v = noise(k);
        if k >= 1 {
            let c = stream[(k - 1) as usize];
            v.push(
                Command {
                    flags: 0,
                    seq: k - 1,
                    injector_open: c.injector_open,
                    exhaust_open: c.exhaust_open,
                    spark: c.spark,
                }
                .encode()
                .to_vec(),
            );
        }
        v
    };
    let seen = client(addr, &stream, u64::MAX, &twice);
    let served = plant.join().unwrap().unwrap();
    assert_eq!(seen, n);
    assert!(served.summary.complete, "{:?}", served.summary.failure);
    assert!(
        fs::read(d_rec.join("trace.csv")).unwrap() == fs::read(d_served.join("trace.csv")).unwrap(),
        "the replayed trace differs from the recorded one"
    );
    assert_eq!(plant_events(&d_rec), plant_events(&d_served));
    let h = served.summary.hil.unwrap();
    assert_eq!(h.samples_sent, n);
    assert_eq!(h.commands_received, n);
    assert_eq!(h.commands_applied, n);
    assert_eq!(h.dropped_malformed, 5 * n, "{h:?}");
    assert_eq!(h.dropped_unsent_seq, n);
    // Per sample k >= 1: the stale answer to k - 1 and the duplicate of it.
    assert_eq!(h.out_of_order, 2 * (n - 1));
    assert_eq!(h.dropped_foreign, 1);
}

/// A client that answers 300 samples and then stops: the lockstep run ends after the
/// timeout, its outputs written and marked incomplete, the reason in the hil block.
#[test]
fn a_client_that_stops_answering_ends_a_lockstep_run_incomplete() {
    let s = scenario("closed-loop", &["simulation.t_end_s=0.2"]);
    let d = fresh_dir("silent");
    let (addr, plant) = spawn_serve(&s, lockstep(0.3), &d);
    let t0 = std::time::Instant::now();
    let seen = client(addr, &[], 300, &|_| Vec::new());
    let served = plant.join().unwrap().unwrap();
    assert!(
        t0.elapsed() < Duration::from_secs(8),
        "bounded by the timeout"
    );
    assert_eq!(seen, 301, "the plant waits on sample 300");
    let sm = &served.summary;
    assert!(!sm.complete);
    let h = sm.hil.as_ref().unwrap();
    assert_eq!(h.samples_sent, 301);
    assert_eq!(h.commands_received, 300);
    assert!(h.samples_resent >= 1, "{h:?}");
    let why = h.stopped.as_deref().unwrap();
    assert!(why.contains("no command for sample 300"), "{why}");
    assert!(sm.failure.as_deref().unwrap().contains("sample 300"));
    let json = fs::read_to_string(d.join("summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["complete"], false);
    assert_eq!(v["hil"]["samples_sent"], 301);
    assert!(sm.t_reached_s < 0.0301 && sm.t_reached_s >= 0.0299);
}

/// Real time at 200 Hz (a period a loaded machine still keeps) with a client that answers sample `k` only once sample `k + 1` has
/// come (after its deadline, by construction): every answer is late and is applied from the
/// next instant after it came, `t_(k+2)`; the instants between are counted missing. The run
/// is then the offline run with `[hil] actuation_delay_samples = 2`.
#[test]
fn a_late_client_in_real_time_is_counted_late_and_applied_at_the_next_instant() {
    let sets = [
        "simulation.t_end_s=0.4",
        "sensors.sample_rate_hz=200",
        "sensors.noise_bandwidth_hz=50",
        "simulation.output_interval_s=5e-3",
    ];
    let s = scenario("closed-loop", &sets);
    let d = fresh_dir("late");
    // SCHED_FIFO for both sides where permitted (CI runs as root), so that a loaded machine
    // keeps the schedule; refused, they time-share and the comparison may be left out.
    let options = ServeOptions {
        mode: Mode::Realtime,
        timeout_s: 2.0,
        hello_timeout_s: 10.0,
        fifo_priority: Some(10),
        ..ServeOptions::default()
    };
    let (addr, plant) = spawn_serve(&s, options, &d);
    hil::clock::realtime_setup(Some(10), false);
    let socket = hil::connect(&addr.to_string()).unwrap();
    socket
        .set_read_timeout(Some(Duration::from_millis(100)))
        .unwrap();
    socket.send(&Command::hello().encode()).unwrap();
    let mut controller = controller_for(&s).unwrap();
    let mut buf = [0u8; 128];
    let mut owed: Option<Vec<u8>> = None;
    for _ in 0..1000 {
        let Ok(n) = socket.recv(&mut buf) else {
            continue;
        };
        let smp = flpec_link::Sample::decode(&buf[..n]).unwrap();
        if let Some(a) = owed.take() {
            socket.send(&a).unwrap();
        }
        let c = controller
            .on_sample(&Sample {
                t_s: smp.t_s,
                pc_pa: smp.pc_pa,
                pe_pa: smp.pe_pa,
                pp_pa: smp.pp_pa,
                ps_pa: smp.ps_pa,
            })
            .commands;
        owed = Some(
            Command {
                flags: 0,
                seq: smp.seq,
                injector_open: c.injector_open,
                exhaust_open: c.exhaust_open,
                spark: c.spark,
            }
            .encode()
            .to_vec(),
        );
        if smp.is_last() {
            break;
        }
    }
    hil::clock::realtime_teardown();
    let served = plant.join().unwrap().unwrap();
    assert!(served.summary.complete, "{:?}", served.summary.failure);
    let h = served.summary.hil.as_ref().unwrap();
    let n = h.samples_sent;
    assert_eq!(n, 80);
    assert_eq!(h.mode, "realtime");
    // Every answer is late by construction: it leaves after the next sample has. The answer
    // to the last sample is never sent, the one to the sample before comes after the plant's
    // last instant (and, where the plant fell behind its schedule on a loaded machine and
    // caught up, a few more of the last ones: it no longer listens).
    assert!(
        h.commands_received <= n - 2 && h.commands_received >= n / 2,
        "{h:?}"
    );
    assert_eq!(h.late, h.commands_received, "{h:?}");
    // At k >= 2 the answer to k - 1 has not come (it comes after sample k); at k = 1 neither.
    assert_eq!(h.missing, n - 1, "{h:?}");
    assert!(h.commands_applied <= h.commands_received && h.commands_applied > 0);
    assert!(h.send_lateness_max_us.is_some() && h.round_trip_p50_us.is_some());
    let on_schedule = h.deadline_misses == 0
        && h.round_trip_max_us.unwrap() + h.send_lateness_max_us.unwrap() < 9500.0;
    if !on_schedule {
        eprintln!(
            "the plant fell behind its schedule ({} deadline misses, send lateness max {:?} us, \
             round trip max {:?} us): the comparison with the offline run is left out",
            h.deadline_misses, h.send_lateness_max_us, h.round_trip_max_us
        );
    } else {
        // Each answer came while the plant waited for the next instant: applied from there.
        let delayed = scenario(
            "closed-loop",
            &[&sets[..], &["hil.actuation_delay_samples=2"]].concat(),
        );
        let d_off = fresh_dir("late-offline");
        let offline = run_to_dir(&delayed, &d_off, None, &mut []).unwrap();
        assert_eq!(plant_events(&d_off), plant_events(&d));
        assert!(
            fs::read(d_off.join("trace.csv")).unwrap() == fs::read(d.join("trace.csv")).unwrap()
        );
        // The offline cycles are the controller's (a spark at the instant it was commanded),
        // the served ones the plant's (the instant it was applied): two samples apart.
        let (a, b) = (sparks(&offline), sparks(&served));
        assert!(!a.is_empty() && a.len() == b.len(), "{a:?} {b:?}");
        for (a, b) in a.iter().zip(&b) {
            assert!((a + 2.0 / 200.0 - b).abs() < 1e-12, "{a} {b}");
        }
    }
}

/// `[hil] actuation_delay_samples` in the built-in run loop: 0 is the plain run, n shifts
/// every command edge by n samples until the plant's response makes the runs part.
#[test]
fn actuation_delay_shifts_the_first_command_edges() {
    let base = ["simulation.t_end_s=0.01"];
    let plain = scenario("closed-loop", &base);
    let zero = scenario(
        "closed-loop",
        &["simulation.t_end_s=0.01", "hil.actuation_delay_samples=0"],
    );
    let one = scenario(
        "closed-loop",
        &["simulation.t_end_s=0.01", "hil.actuation_delay_samples=1"],
    );
    let (a, b, c) = (
        fresh_dir("d-plain"),
        fresh_dir("d-zero"),
        fresh_dir("d-one"),
    );
    run_to_dir(&plain, &a, None, &mut []).unwrap();
    run_to_dir(&zero, &b, None, &mut []).unwrap();
    run_to_dir(&one, &c, None, &mut []).unwrap();
    assert!(fs::read(a.join("trace.csv")).unwrap() == fs::read(b.join("trace.csv")).unwrap());
    let first = |d: &Path| plant_events(d)[1].clone();
    assert_eq!(first(&a), "0.000000000,injection_start,\"\"");
    assert_eq!(first(&c), "0.000100000,injection_start,\"\"");
    let e = Scenario::load("closed-loop", &["hil.actuation_delay_samples=1001".into()]);
    let msg = e.unwrap_err().to_string();
    assert!(
        msg.contains("hil.actuation_delay_samples") && msg.contains("[0, 1000]"),
        "{msg}"
    );
}
