//! The controller's side of the link: `flpec control`, the stand-in for a board.

use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use flpec_control::{Controller, CycleRecord, Output, Sample};
use flpec_link::{Command, SAMPLE_LEN};

use super::plant::resolve;
use super::HilError;

/// How [`control`] runs.
#[derive(Clone, Debug)]
pub struct ControlOptions {
    /// The longest silence of the plant \[s\] (before the first sample too, while the hello
    /// is repeated every 200 ms); past it [`control`] ends with [`ControlEnd::Silent`].
    pub timeout_s: f64,
}

impl Default for ControlOptions {
    fn default() -> Self {
        ControlOptions { timeout_s: 5.0 }
    }
}

/// Why [`control`] ended.
#[derive(Clone, Debug, PartialEq)]
pub enum ControlEnd {
    /// It answered the sample flagged last.
    LastSample,
    /// SIGINT.
    Interrupted,
    /// The plant fell silent for `timeout_s` after it had started.
    Silent {
        /// \[s\]
        timeout_s: f64,
    },
}

/// What [`control`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlReport {
    /// Distinct samples answered (one controller step each).
    pub samples: u64,
    /// Samples received again (the plant resends while it waits) and answered again with
    /// the same command, without stepping the controller.
    pub repeats: u64,
    /// Samples skipped: a `seq` more than one past the last (lost datagrams).
    pub gaps: u64,
    /// Samples older than the last: dropped.
    pub stale: u64,
    /// Datagrams that are not a valid sample: dropped.
    pub dropped_malformed: u64,
    /// The newest sample's `seq` (`None`: none came).
    pub last_seq: Option<u64>,
    /// Why it ended.
    pub ended: ControlEnd,
}

/// A socket for talking to the plant at `addr` (`HOST:PORT`): bound to any port of the same
/// family and connected, so that only the plant's datagrams are received.
pub fn connect(addr: &str) -> Result<UdpSocket, HilError> {
    let plant = resolve("--plant", addr)?;
    let any: SocketAddr = if plant.is_ipv4() {
        ([0, 0, 0, 0], 0).into()
    } else {
        (std::net::Ipv6Addr::UNSPECIFIED, 0).into()
    };
    let fail = |e: io::Error| HilError::Address {
        flag: "--plant".into(),
        addr: addr.to_string(),
        reason: e.to_string(),
    };
    let socket = UdpSocket::bind(any).map_err(fail)?;
    socket.connect(plant).map_err(fail)?;
    Ok(socket)
}

const HELLO_EVERY: Duration = Duration::from_millis(200);
const SLICE: Duration = Duration::from_millis(50);

/// Answer the plant's samples on `socket` (from [`connect`]) with `controller`'s commands
/// until the sample flagged last, a silence of `options.timeout_s`, or `stop`. Each cycle the
/// controller completes is handed to `on_cycle`. The controller steps once per distinct
/// sample, in `seq` order, exactly as the built-in run loop steps it.
pub fn control(
    socket: &UdpSocket,
    controller: &mut dyn Controller,
    options: &ControlOptions,
    stop: &AtomicBool,
    on_cycle: &mut dyn FnMut(&CycleRecord),
) -> Result<ControlReport, HilError> {
    socket.set_read_timeout(Some(SLICE)).map_err(HilError::Io)?;
    let plant = socket
        .peer_addr()
        .map_or("?".into(), |a: SocketAddr| a.to_string());
    let timeout = Duration::from_secs_f64(options.timeout_s);
    let mut report = ControlReport {
        samples: 0,
        repeats: 0,
        gaps: 0,
        stale: 0,
        dropped_malformed: 0,
        last_seq: None,
        ended: ControlEnd::LastSample,
    };
    let hello = Command::hello().encode();
    let send = |bytes: &[u8]| match socket.send(bytes) {
        // Nobody listening yet (ICMP port unreachable on loopback): the next hello retries;
        // a send cut by SIGINT is a lost datagram (the stop flag ends the loop next turn).
        Err(e)
            if matches!(
                e.kind(),
                io::ErrorKind::ConnectionRefused | io::ErrorKind::Interrupted
            ) =>
        {
            Ok(())
        }
        other => other.map(|_| ()),
    };
    send(&hello).map_err(HilError::Io)?;
    let mut last_hello = Instant::now();
    let mut heard = Instant::now();
    let mut last: Option<(u64, [u8; 24])> = None;
    let mut buf = [0u8; SAMPLE_LEN + 64];
    loop {
        if stop.load(Ordering::Relaxed) {
            report.ended = ControlEnd::Interrupted;
            return Ok(report);
        }
        let n = match socket.recv(&mut buf) {
            Ok(n) => n,
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::WouldBlock
                        | io::ErrorKind::TimedOut
                        // SIGINT during the receive (EINTR): the stop flag is read next turn.
                        | io::ErrorKind::Interrupted
                        | io::ErrorKind::ConnectionRefused
                        | io::ErrorKind::ConnectionReset
                ) =>
            {
                if heard.elapsed() > timeout {
                    return match last {
                        None => Err(HilError::NoPlant {
                            plant,
                            timeout_s: options.timeout_s,
                        }),
                        Some(_) => {
                            report.ended = ControlEnd::Silent {
                                timeout_s: options.timeout_s,
                            };
                            Ok(report)
                        }
                    };
                }
                if last.is_none() && last_hello.elapsed() >= HELLO_EVERY {
                    send(&hello).map_err(HilError::Io)?;
                    last_hello = Instant::now();
                }
                continue;
            }
            Err(e) => return Err(HilError::Io(e)),
        };
        let s = match flpec_link::Sample::decode(&buf[..n]) {
            Ok(s) => s,
            Err(_) => {
                report.dropped_malformed += 1;
                continue;
            }
        };
        heard = Instant::now();
        report.last_seq = report.last_seq.max(Some(s.seq));
        match last {
            Some((seq, answer)) if s.seq == seq => {
                report.repeats += 1;
                send(&answer).map_err(HilError::Io)?;
            }
            Some((seq, _)) if s.seq < seq => report.stale += 1,
            _ => {
                if let Some((seq, _)) = last {
                    report.gaps += s.seq - seq - 1;
                }
                let Output { commands, .. } = controller.on_sample(&Sample {
                    t_s: s.t_s,
                    pc_pa: s.pc_pa,
                    pe_pa: s.pe_pa,
                    pp_pa: s.pp_pa,
                    ps_pa: s.ps_pa,
                });
                while let Some(record) = controller.take_completed_cycle() {
                    on_cycle(&record);
                }
                let answer = Command {
                    flags: 0,
                    seq: s.seq,
                    injector_open: commands.injector_open,
                    exhaust_open: commands.exhaust_open,
                    spark: commands.spark,
                }
                .encode();
                send(&answer).map_err(HilError::Io)?;
                report.samples += 1;
                last = Some((s.seq, answer));
            }
        }
        if s.is_last() {
            report.ended = ControlEnd::LastSample;
            return Ok(report);
        }
    }
}
