//! `flpec serve` and `flpec control` as two processes over loopback (issue 28): the outputs
//! of `flpec run` in lockstep, and both sides ending cleanly, bounded in time, when the other
//! is interrupted. The link's finer behaviour is tested in process (crates/flpec-sim/tests/hil.rs).

use std::net::UdpSocket;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{flpec, fresh_dir};

fn flpec_bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_flpec"))
}

/// A free loopback port (bound, read back, released).
fn free_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn serve(port: u16, dir: &Path, extra: &[&str]) -> Child {
    flpec_bin()
        .args(["serve", "closed-loop", "--lockstep", "--no-plots", "--bind"])
        .arg(format!("127.0.0.1:{port}"))
        .arg("--out")
        .arg(dir)
        .args(["--hello-timeout-s", "20"])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn control(port: u16, extra: &[&str]) -> Child {
    flpec_bin()
        .args(["control", "closed-loop", "--plant"])
        .arg(format!("127.0.0.1:{port}"))
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Wait for `child` at most `limit`, killing it past that (the test then fails).
fn wait(mut child: Child, limit: Duration) -> Output {
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

fn interrupt(child: &Child) {
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
}

/// Wait until the served run has written `rows` trace rows.
fn running(dir: &Path, rows: usize) {
    let start = Instant::now();
    while std::fs::read_to_string(dir.join("trace.csv")).map_or(0, |t| t.lines().count()) < rows {
        assert!(start.elapsed() < Duration::from_secs(60), "never got going");
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn serve_and_control_in_lockstep_give_the_trace_of_flpec_run() {
    let (served, offline) = (
        fresh_dir("hil", "served", false),
        fresh_dir("hil", "run", false),
    );
    let short = ["--set", "simulation.t_end_s=0.05"];
    let port = free_port();
    let plant = serve(port, &served, &short);
    let c = wait(control(port, &short), Duration::from_secs(60));
    let p = wait(plant, Duration::from_secs(60));
    assert!(c.status.success(), "{}", stderr(&c));
    assert!(p.status.success(), "{}", stderr(&p));
    assert!(
        stderr(&c).contains("answered 500 samples"),
        "{}",
        stderr(&c)
    );
    let report = String::from_utf8_lossy(&p.stdout);
    assert!(
        report.contains("lockstep complete") && report.contains("500 samples"),
        "{report}"
    );
    let o = flpec(&[
        "run",
        "closed-loop",
        "--quiet",
        "--no-plots",
        "--set",
        "simulation.t_end_s=0.05",
        "--out",
        offline.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let read = |d: &Path| std::fs::read(d.join("trace.csv")).unwrap();
    assert!(read(&served) == read(&offline), "the traces differ");
    let s = summary(&served);
    assert_eq!(s["hil"]["mode"], "lockstep");
    assert_eq!(s["hil"]["samples_sent"], 500);
    assert!(s["hil"]["plant_cpu_p999_us"].is_number() && s["hil"]["plant_wall_max_us"].is_number());
}

#[test]
fn ctrl_c_on_the_controller_ends_the_plant_by_its_timeout_exit_1_and_incomplete() {
    let d = fresh_dir("hil", "ctrl-c-controller", false);
    let port = free_port();
    let plant = serve(port, &d, &["--timeout-s", "0.5"]);
    let c = control(port, &["--quiet"]);
    running(&d, 300);
    interrupt(&c);
    let c = wait(c, Duration::from_secs(10));
    assert_eq!(c.status.code(), Some(130), "{}", stderr(&c));
    assert!(stderr(&c).contains("interrupted"), "{}", stderr(&c));
    let t0 = Instant::now();
    let p = wait(plant, Duration::from_secs(20));
    assert!(t0.elapsed() < Duration::from_secs(10));
    assert_eq!(p.status.code(), Some(1), "{}", stderr(&p));
    assert!(stderr(&p).contains("marked incomplete"), "{}", stderr(&p));
    let s = summary(&d);
    assert_eq!(s["complete"], false);
    assert!(s["hil"]["stopped"]
        .as_str()
        .unwrap()
        .contains("no command for sample"));
    // Both ports are free again.
    UdpSocket::bind(("127.0.0.1", port)).expect("the plant's port is released");
}

#[test]
fn ctrl_c_on_the_plant_ends_it_incomplete_and_the_controller_sees_the_last_sample_flag() {
    let d = fresh_dir("hil", "ctrl-c-plant", false);
    let port = free_port();
    let plant = serve(port, &d, &[]);
    let c = control(port, &["--quiet"]);
    running(&d, 300);
    interrupt(&plant);
    let p = wait(plant, Duration::from_secs(10));
    assert_eq!(p.status.code(), Some(130), "{}", stderr(&p));
    assert!(stderr(&p).contains("marked incomplete"), "{}", stderr(&p));
    let c = wait(c, Duration::from_secs(10));
    assert_eq!(c.status.code(), Some(1), "{}", stderr(&c));
    assert!(stderr(&c).contains("ended the run early"), "{}", stderr(&c));
    let s = summary(&d);
    assert_eq!(s["complete"], false);
    assert!(
        s["failure"].as_str().unwrap().contains("interrupted"),
        "{s}"
    );
    UdpSocket::bind(("127.0.0.1", port)).expect("the plant's port is released");
}

#[test]
fn bad_addresses_and_flags_are_usage_errors() {
    let d = fresh_dir("hil", "bad", false);
    let o = flpec(&[
        "serve",
        "closed-loop",
        "--lockstep",
        "--bind",
        "nowhere",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--bind nowhere") && stderr(&o).contains("ADDR:PORT"),
        "{}",
        stderr(&o)
    );
    let o = flpec(&["serve", "closed-loop", "--bind", "127.0.0.1:0"]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "one of --lockstep, --realtime is required"
    );
    let o = flpec(&[
        "serve",
        "closed-loop",
        "--lockstep",
        "--bind",
        "127.0.0.1:0",
        "--timeout-s",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--timeout-s 0: allowed (0, 86400] s"),
        "{}",
        stderr(&o)
    );
    let o = flpec(&[
        "control",
        "closed-loop",
        "--plant",
        "127.0.0.1:1",
        "--timeout-s",
        "0.3",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("no sample from the plant at 127.0.0.1:1 within 0.3 s"),
        "{}",
        stderr(&o)
    );
}

/// The recorded streams of `flpec run --record-samples` (docs/STREAMS.md), over the link: a
/// test client that answers each sample with the recorded command receives the recorded
/// samples bit for bit, and the served trace is the recorded one.
#[test]
fn a_client_replaying_the_recorded_commands_receives_the_recorded_samples_and_trace() {
    let (rec, served) = (
        fresh_dir("hil", "rec", false),
        fresh_dir("hil", "rec-served", false),
    );
    let short = ["--set", "simulation.t_end_s=0.1"];
    let o = flpec(
        &[
            &[
                "run",
                "closed-loop",
                "--quiet",
                "--no-plots",
                "--record-samples",
                "--out",
            ][..],
            &[rec.to_str().unwrap()],
            &short,
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = |name: &str| -> Vec<Vec<f64>> {
        std::fs::read_to_string(rec.join(name))
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .map(|v| {
                        if v.is_empty() {
                            f64::NAN
                        } else {
                            v.parse().unwrap()
                        }
                    })
                    .collect()
            })
            .collect()
    };
    let (samples, commands) = (rows("samples.csv"), rows("commands.csv"));
    assert_eq!(samples.len(), 1000);
    assert_eq!(commands.len(), 1000);
    let port = free_port();
    let plant = serve(port, &served, &short);
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    socket.connect(("127.0.0.1", port)).unwrap();
    socket
        .set_read_timeout(Some(Duration::from_millis(200)))
        .unwrap();
    let hello = flpec_link::Command::hello().encode();
    let mut buf = [0u8; 128];
    let start = Instant::now();
    let mut answered = 0;
    loop {
        assert!(start.elapsed() < Duration::from_secs(60), "bounded");
        if answered == 0 {
            let _ = socket.send(&hello);
        }
        let Ok(n) = socket.recv(&mut buf) else {
            continue;
        };
        let s = flpec_link::Sample::decode(&buf[..n]).unwrap();
        let k = s.seq as usize;
        let got = [s.t_s, s.pc_pa, s.pe_pa, s.pp_pa, s.ps_pa];
        for (g, r) in got.iter().zip(&samples[k]) {
            assert!(
                g.to_bits() == r.to_bits() || (g.is_nan() && r.is_nan()),
                "sample {k}: {got:?} against {:?}",
                samples[k]
            );
        }
        let c = &commands[k];
        assert_eq!(c[0].to_bits(), s.t_s.to_bits());
        let answer = flpec_link::Command {
            flags: 0,
            seq: s.seq,
            injector_open: c[1] == 1.0,
            exhaust_open: c[2] == 1.0,
            spark: c[3] == 1.0,
        };
        socket.send(&answer.encode()).unwrap();
        answered += 1;
        if s.is_last() {
            break;
        }
    }
    let p = wait(plant, Duration::from_secs(30));
    assert!(p.status.success(), "{}", stderr(&p));
    assert_eq!(answered, 1000);
    let read = |d: &Path| std::fs::read(d.join("trace.csv")).unwrap();
    assert!(
        read(&served) == read(&rec),
        "the served trace differs from the recorded one"
    );
}
