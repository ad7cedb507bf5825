//! The plant's side of the link: `flpec serve`. The run loop is the built-in one
//! ([`crate::output::run_to_dir_with`]); what answers its samples is a [`Controller`] that
//! sends each sample over UDP and returns the command the remote controller sent back, so a
//! lockstep run is `flpec run` by construction.

use std::cell::RefCell;
use std::io;
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::path::Path;
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use flpec_control::{Commands, Controller, CycleRecord, Output, Sample};
use flpec_link::{Command, COMMAND_LEN, FLAG_LAST};

use super::clock::{percentiles, realtime_setup, thread_cpu_s, wait_until, RealtimeSetup, SPIN_S};
use super::cycles::CommandCycles;
use super::{HilError, HilSummary};
use crate::output::{run_to_dir_with, Figures, RunFiles};
use crate::run::{Observer, RunEvent};
use crate::scenario::Scenario;

/// How the plant keeps time with the controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The plant advances past `t_k` only once the command answering sample `k` has come;
    /// it applies from `t_k`, as in `flpec run`. Deterministic; as fast as both sides go.
    Lockstep,
    /// Sample `k` leaves at `t0 + k dt` of the monotonic clock; a command that has come by
    /// the next instant applies from it (one sample of actuation delay); a missing one holds
    /// the previous command.
    Realtime,
}

impl Mode {
    /// `"lockstep"` or `"realtime"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Lockstep => "lockstep",
            Mode::Realtime => "realtime",
        }
    }
}

/// How `serve` runs.
#[derive(Clone, Debug)]
pub struct ServeOptions {
    /// Lockstep or real time.
    pub mode: Mode,
    /// Lockstep: the longest wait for one command \[s\]; real time: the longest silence of
    /// the controller \[s\]. Past it the run stops, its outputs marked incomplete.
    pub timeout_s: f64,
    /// The longest wait for the controller's hello \[s\].
    pub hello_timeout_s: f64,
    /// (Real time) ask for `SCHED_FIFO` at this priority (1-99).
    pub fifo_priority: Option<i32>,
    /// (Real time) lock the process's memory (`mlockall`).
    pub lock_memory: bool,
}

impl Default for ServeOptions {
    fn default() -> Self {
        ServeOptions {
            mode: Mode::Lockstep,
            timeout_s: 5.0,
            hello_timeout_s: 60.0,
            fifo_priority: None,
            lock_memory: false,
        }
    }
}

/// Resolve `addr` (`HOST:PORT`, IPv4 or IPv6) for the flag `flag`.
pub fn resolve(flag: &str, addr: &str) -> Result<SocketAddr, HilError> {
    addr.to_socket_addrs()
        .map_err(|e| e.to_string())
        .and_then(|mut a| a.next().ok_or_else(|| "resolves to no address".to_string()))
        .map_err(|reason| HilError::Address {
            flag: flag.to_string(),
            addr: addr.to_string(),
            reason: format!("{reason} (expected ADDR:PORT, e.g. 127.0.0.1:5555 or [::1]:5555)"),
        })
}

/// The plant's socket, bound to `addr` (port 0: any free port; read it back with
/// `local_addr`).
pub fn bind(addr: &str) -> Result<UdpSocket, HilError> {
    let a = resolve("--bind", addr)?;
    UdpSocket::bind(a).map_err(|e| HilError::Address {
        flag: "--bind".into(),
        addr: addr.to_string(),
        reason: e.to_string(),
    })
}

/// The number of sample instants of a run: the `k` with `k dt < t_end`, computed as the run
/// loop computes them (`k as f64 * dt`).
pub fn sample_count(t_end_s: f64, dt_s: f64) -> u64 {
    let mut n = (t_end_s / dt_s).ceil().max(0.0) as u64;
    while (n as f64) * dt_s < t_end_s {
        n += 1;
    }
    while n > 0 && ((n - 1) as f64) * dt_s >= t_end_s {
        n -= 1;
    }
    n
}

/// How often an unanswered sample is sent again in lockstep (a datagram may be lost).
const RESEND: Duration = Duration::from_millis(100);
/// The longest wait for a datagram before the stop flag is looked at again.
const SLICE: Duration = Duration::from_millis(50);

/// The link's state, shared by the controller the run loop steps and the observer that stops
/// the run when the link failed.
struct Link {
    socket: UdpSocket,
    peer: SocketAddr,
    mode: Mode,
    dt_s: f64,
    n_samples: u64,
    timeout: Duration,
    stop: Arc<AtomicBool>,
    setup: RealtimeSetup,
    report: HilSummary,
    /// Why the run must stop (read by [`StopRun`]).
    stopped: Option<String>,
    held: Commands,
    /// Newest valid command received: its `seq`.
    newest_seq: Option<u64>,
    /// (Real time) the newest command received and not applied yet.
    pending: Option<Commands>,
    t0: Option<Instant>,
    /// When each sample was (first) sent, by `seq`.
    sent_at: Vec<Instant>,
    last_heard: Instant,
    /// When the plant handed the last sample over: wall clock and thread CPU time \[s\].
    last_exit: Option<(Instant, Option<f64>)>,
    plant_cpu_us: Vec<f64>,
    plant_wall_us: Vec<f64>,
    send_late_us: Vec<f64>,
    round_trip_us: Vec<f64>,
    cycles: CommandCycles,
}

impl Link {
    fn send(&mut self, k: u64, sample: &Sample, flags: u16) {
        let s = flpec_link::Sample {
            flags,
            seq: k,
            t_s: sample.t_s,
            pc_pa: sample.pc_pa,
            pe_pa: sample.pe_pa,
            pp_pa: sample.pp_pa,
            ps_pa: sample.ps_pa,
        };
        // A send that fails (the peer's port closed: ICMP on loopback) is a lost datagram:
        // the controller's silence is what the timeouts judge.
        let _ = self.socket.send_to(&s.encode(), self.peer);
    }

    /// Classify one datagram received at `at`; a valid, new command is returned.
    fn receive(&mut self, bytes: &[u8], from: SocketAddr, at: Instant) -> Option<(u64, Commands)> {
        let r = &mut self.report;
        if from != self.peer {
            r.dropped_foreign += 1;
            return None;
        }
        let c = match Command::decode(bytes) {
            Ok(c) => c,
            Err(_) => {
                r.dropped_malformed += 1;
                return None;
            }
        };
        if c.is_hello() {
            r.hellos_repeated += 1;
            return None;
        }
        if c.seq >= r.samples_sent {
            r.dropped_unsent_seq += 1;
            return None;
        }
        if self.newest_seq.is_some_and(|n| c.seq <= n) {
            r.out_of_order += 1;
            return None;
        }
        r.commands_received += 1;
        self.newest_seq = Some(c.seq);
        self.last_heard = at;
        if let Some(sent) = self.sent_at.get(c.seq as usize) {
            self.round_trip_us
                .push(at.saturating_duration_since(*sent).as_secs_f64() * 1e6);
        }
        if let (Mode::Realtime, Some(t0)) = (self.mode, self.t0) {
            let deadline = t0 + Duration::from_secs_f64((c.seq + 1) as f64 * self.dt_s);
            if at > deadline {
                r.late += 1;
            }
        }
        let commands = Commands {
            injector_open: c.injector_open,
            exhaust_open: c.exhaust_open,
            spark: c.spark,
        };
        Some((c.seq, commands))
    }

    /// Receive one datagram, waiting for at most `wait` (`None`: do not wait). The socket is
    /// non-blocking; the wait is [`readable`]'s, to the microsecond.
    fn receive_one(&mut self, wait: Option<Duration>) -> io::Result<Option<(u64, Commands)>> {
        let mut buf = [0u8; 2 * COMMAND_LEN + 80];
        if let Some(w) = wait {
            if !readable(&self.socket, w)? {
                return Ok(None);
            }
        }
        match self.socket.recv_from(&mut buf) {
            Ok((n, from)) => {
                let at = Instant::now();
                Ok(self.receive(&buf[..n], from, at))
            }
            Err(e) if quiet(&e) => Ok(None),
            Err(e) => Err(e),
        }
    }

    fn stop_with(&mut self, reason: String) {
        if self.stopped.is_none() {
            self.stopped = Some(reason);
        }
    }

    /// Lockstep: send sample `k`, wait for its command.
    fn lockstep(&mut self, k: u64, sample: &Sample, flags: u16) -> Commands {
        self.send(k, sample, flags);
        let start = Instant::now();
        self.sent_at.push(start);
        self.report.samples_sent = k + 1;
        let mut last_send = start;
        loop {
            if self.stop.load(Ordering::Relaxed) {
                self.stop_with("interrupted (SIGINT)".into());
                return self.held;
            }
            match self.receive_one(Some(SLICE)) {
                Ok(Some((_, commands))) => {
                    // Valid means answering a sample sent and newer than the last: this one.
                    self.report.commands_applied += 1;
                    self.held = commands;
                    return commands;
                }
                Ok(None) => {}
                Err(e) => {
                    self.stop_with(format!("lockstep: receiving from {}: {e}", self.peer));
                    return self.held;
                }
            }
            let now = Instant::now();
            if now - start > self.timeout {
                self.stop_with(format!(
                    "lockstep: no command for sample {k} (t = {:.6} s) from {} within {} s",
                    sample.t_s,
                    self.peer,
                    self.timeout.as_secs_f64()
                ));
                return self.held;
            }
            if now - last_send >= RESEND {
                self.send(k, sample, flags);
                self.report.samples_resent += 1;
                last_send = now;
            }
        }
    }

    /// Real time: wait for `t0 + k dt` taking in commands, apply the newest, send sample `k`.
    fn realtime(&mut self, k: u64, sample: &Sample, flags: u16, entered: Instant) -> Commands {
        let t0 = *self.t0.get_or_insert(entered);
        let deadline = t0 + Duration::from_secs_f64(k as f64 * self.dt_s);
        if entered > deadline {
            self.report.deadline_misses += 1;
        }
        let spin = Duration::from_secs_f64(SPIN_S);
        let mut failed = None;
        wait_until(deadline, |left| {
            let wait = (left > spin).then(|| left - spin);
            match self.receive_one(wait) {
                Ok(Some((_, c))) => self.pending = Some(c),
                Ok(None) => {}
                Err(e) => failed = Some(e),
            }
            wait.is_some()
        });
        // What came in while the plant computed (and all of it, if it was late).
        loop {
            match self.receive_one(None) {
                Ok(Some((_, c))) => self.pending = Some(c),
                Ok(None) => break,
                Err(e) => {
                    failed = Some(e);
                    break;
                }
            }
        }
        if let Some(e) = failed {
            self.stop_with(format!("realtime: receiving from {}: {e}", self.peer));
        }
        if let Some(c) = self.pending.take() {
            self.held = c;
            self.report.commands_applied += 1;
        }
        if k >= 1 && self.newest_seq.is_none_or(|n| n + 1 < k) {
            self.report.missing += 1;
        }
        self.send(k, sample, flags);
        let sent = Instant::now();
        self.sent_at.push(sent);
        self.report.samples_sent = k + 1;
        self.send_late_us
            .push(sent.saturating_duration_since(deadline).as_secs_f64() * 1e6);
        if self.stop.load(Ordering::Relaxed) {
            self.stop_with("interrupted (SIGINT)".into());
        } else if sent.saturating_duration_since(self.last_heard) > self.timeout {
            self.stop_with(format!(
                "realtime: no command from {} for {} s",
                self.peer,
                self.timeout.as_secs_f64()
            ));
        }
        self.held
    }

    fn on_sample(&mut self, sample: &Sample) -> Commands {
        let entered = Instant::now();
        let cpu = thread_cpu_s();
        if let Some((wall, cpu0)) = self.last_exit {
            self.plant_wall_us
                .push((entered - wall).as_secs_f64() * 1e6);
            if let (Some(a), Some(b)) = (cpu0, cpu) {
                self.plant_cpu_us.push((b - a) * 1e6);
            }
        }
        let k = self.report.samples_sent;
        let flags = if k + 1 >= self.n_samples {
            FLAG_LAST
        } else {
            0
        };
        let commands = if self.stopped.is_some() {
            self.held
        } else {
            match self.mode {
                Mode::Lockstep => self.lockstep(k, sample, flags),
                Mode::Realtime => self.realtime(k, sample, flags, entered),
            }
        };
        self.cycles.hold(k as f64 * self.dt_s, commands);
        self.last_exit = Some((Instant::now(), thread_cpu_s()));
        commands
    }

    /// Tell the controller the run is over (a stopped run: the sample it waits on, flagged).
    fn hang_up(&mut self) {
        if self.stopped.is_some() && self.report.samples_sent > 0 {
            let k = self.report.samples_sent - 1;
            let t_s = k as f64 * self.dt_s;
            let nan = f64::NAN;
            let s = Sample {
                t_s,
                pc_pa: nan,
                pe_pa: nan,
                pp_pa: nan,
                ps_pa: nan,
            };
            self.send(k, &s, FLAG_LAST);
        }
    }

    fn finish(&mut self, wall_s: f64) -> HilSummary {
        let mut r = self.report.clone();
        [
            r.plant_cpu_p50_us,
            r.plant_cpu_p99_us,
            r.plant_cpu_p999_us,
            r.plant_cpu_max_us,
        ] = percentiles(&mut self.plant_cpu_us);
        [
            r.plant_wall_p50_us,
            r.plant_wall_p99_us,
            r.plant_wall_p999_us,
            r.plant_wall_max_us,
        ] = percentiles(&mut self.plant_wall_us);
        if self.mode == Mode::Realtime {
            [
                r.send_lateness_p50_us,
                r.send_lateness_p99_us,
                r.send_lateness_p999_us,
                r.send_lateness_max_us,
            ] = percentiles(&mut self.send_late_us);
        }
        let [p50, p99, _, max] = percentiles(&mut self.round_trip_us);
        (
            r.round_trip_p50_us,
            r.round_trip_p99_us,
            r.round_trip_max_us,
        ) = (p50, p99, max);
        r.samples_per_s = if wall_s > 0.0 {
            r.samples_sent as f64 / wall_s
        } else {
            0.0
        };
        r.sched_fifo = self.setup.sched_fifo.clone();
        r.mlockall = self.setup.mlockall.clone();
        r.stopped = self.stopped.clone();
        r
    }
}

/// The run loop's controller: the remote one, behind the link.
struct Remote(Rc<RefCell<Link>>);

impl Controller for Remote {
    fn on_sample(&mut self, sample: &Sample) -> Output {
        let commands = self.0.borrow_mut().on_sample(sample);
        Output {
            commands,
            ..Output::default()
        }
    }
    fn take_completed_cycle(&mut self) -> Option<CycleRecord> {
        self.0.borrow_mut().cycles.take_completed()
    }
    fn current_cycle(&self) -> Option<CycleRecord> {
        self.0.borrow().cycles.current()
    }
    fn name(&self) -> &'static str {
        "remote"
    }
}

/// Stops the run (at the sample's progress event) once the link has failed or was
/// interrupted: the run loop then writes its outputs marked incomplete, with the reason.
struct StopRun(Rc<RefCell<Link>>);

impl Observer for StopRun {
    fn on_event(&mut self, event: &RunEvent<'_>) -> io::Result<()> {
        if let RunEvent::Progress { .. } = event {
            if let Some(reason) = &self.0.borrow().stopped {
                return Err(io::Error::new(io::ErrorKind::Interrupted, reason.clone()));
            }
        }
        Ok(())
    }
}

/// A receive that found nothing to read: no datagram yet, or the ICMP error a datagram sent
/// to a closed port brought back (loopback), which is a lost datagram, not a failure.
fn quiet(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::WouldBlock
            | io::ErrorKind::TimedOut
            | io::ErrorKind::Interrupted
            | io::ErrorKind::ConnectionRefused
            | io::ErrorKind::ConnectionReset
    )
}

/// Wait until `socket` has something to read or `wait` has passed; whether it has.
/// `ppoll` on Linux: its timeout is a high-resolution timer (to the microsecond with the
/// timer slack `realtime_setup` sets), where a socket's receive timeout (`SO_RCVTIMEO`) counts
/// in scheduler ticks (4 ms at 250 Hz) and once made a 1 kHz plant 7 ms late every eighth
/// sample. Elsewhere: a short sleep, then the caller tries to read.
fn readable(socket: &UdpSocket, wait: Duration) -> io::Result<bool> {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        let mut fd = libc::pollfd {
            fd: socket.as_raw_fd(),
            events: libc::POLLIN,
            revents: 0,
        };
        let ts = libc::timespec {
            tv_sec: wait.as_secs().min(86_400) as libc::time_t,
            tv_nsec: wait.subsec_nanos() as libc::c_long,
        };
        // SAFETY: one valid pollfd, a valid timespec, no signal mask; both outlive the call.
        let rc = unsafe { libc::ppoll(&mut fd, 1, &ts, std::ptr::null()) };
        if rc < 0 {
            let e = io::Error::last_os_error();
            return if e.kind() == io::ErrorKind::Interrupted {
                Ok(false)
            } else {
                Err(e)
            };
        }
        Ok(rc > 0)
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = socket;
        std::thread::sleep(wait.min(Duration::from_micros(200)));
        Ok(true)
    }
}

/// Wait for a controller's hello on `socket`; its address. Anything else that comes is
/// counted in the returned report (as dropped), never answered.
pub fn wait_for_hello(
    socket: &UdpSocket,
    timeout_s: f64,
    stop: &AtomicBool,
) -> Result<(SocketAddr, HilSummary), HilError> {
    let start = Instant::now();
    let mut early = HilSummary::default();
    let mut buf = [0u8; 2 * COMMAND_LEN + 80];
    socket.set_nonblocking(false).map_err(HilError::Io)?;
    socket.set_read_timeout(Some(SLICE)).map_err(HilError::Io)?;
    loop {
        if stop.load(Ordering::Relaxed) {
            return Err(HilError::Interrupted);
        }
        if start.elapsed().as_secs_f64() > timeout_s {
            return Err(HilError::NoHello {
                local: socket.local_addr().map_or("?".into(), |a| a.to_string()),
                timeout_s,
            });
        }
        match socket.recv_from(&mut buf) {
            Ok((n, from)) => match Command::decode(&buf[..n]) {
                Ok(c) if c.is_hello() => return Ok((from, early)),
                Ok(_) => early.dropped_unsent_seq += 1,
                Err(_) => early.dropped_malformed += 1,
            },
            Err(e) if quiet(&e) => {}
            Err(e) => return Err(HilError::Io(e)),
        }
    }
}

/// Serve `scenario`'s plant over `socket` to the controller whose hello comes first: the
/// built-in run loop writes `trace.csv`, `events.csv`, `summary.json` (with its `hil` block)
/// and, with `figures`, the plots into `dir`, as `flpec run` does, with the remote
/// controller's commands.
/// `stop` (set by SIGINT) ends the run at the next sample, marked incomplete, as does a
/// timeout of the link (`summary.json` says which); both are `Ok` with `complete = false`.
pub fn serve(
    scenario: &Scenario,
    socket: UdpSocket,
    options: &ServeOptions,
    dir: &Path,
    figures: Option<&dyn Figures>,
    extra: &mut [&mut dyn Observer],
    stop: Arc<AtomicBool>,
) -> Result<RunFiles, HilError> {
    let (peer, early) = wait_for_hello(&socket, options.hello_timeout_s, &stop)?;
    let dt_s = 1.0 / scenario.sensors.sample_rate_hz;
    let n_samples = sample_count(scenario.simulation.t_end_s, dt_s);
    let setup = match options.mode {
        Mode::Realtime => realtime_setup(options.fifo_priority, options.lock_memory),
        Mode::Lockstep => realtime_setup(None, false),
    };
    socket.set_nonblocking(true).map_err(HilError::Io)?;
    let capacity = n_samples.min(1 << 24) as usize;
    let link = Rc::new(RefCell::new(Link {
        socket,
        peer,
        mode: options.mode,
        dt_s,
        n_samples,
        timeout: Duration::from_secs_f64(options.timeout_s),
        stop,
        setup,
        report: HilSummary {
            mode: options.mode.as_str().into(),
            peer: peer.to_string(),
            sample_rate_hz: scenario.sensors.sample_rate_hz,
            ..early
        },
        stopped: None,
        held: Commands::default(),
        newest_seq: None,
        pending: None,
        t0: None,
        sent_at: Vec::with_capacity(capacity),
        last_heard: Instant::now(),
        last_exit: None,
        plant_cpu_us: Vec::with_capacity(capacity),
        plant_wall_us: Vec::with_capacity(capacity),
        send_late_us: Vec::with_capacity(capacity),
        round_trip_us: Vec::with_capacity(capacity),
        cycles: CommandCycles::default(),
    }));
    let mut guard = StopRun(link.clone());
    let mut observers: Vec<&mut dyn Observer> = vec![&mut guard];
    for o in extra.iter_mut() {
        observers.push(&mut **o);
    }
    let wall = Instant::now();
    let remote = Box::new(Remote(link.clone()));
    let mut amend = |summary: &mut crate::Summary| {
        let mut l = link.borrow_mut();
        l.hang_up();
        super::clock::realtime_teardown();
        summary.hil = Some(l.finish(wall.elapsed().as_secs_f64()));
    };
    let files = run_to_dir_with(scenario, remote, dir, figures, &mut observers, &mut amend)?;
    Ok(files)
}
