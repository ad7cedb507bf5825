//! # flpec-firmware: flpec's controllers on a Cortex-M
//!
//! A bare-metal program for the Arm MPS2 board models (Cortex-M4F: `mps2-an386`; Cortex-M7:
//! `mps2-an500`) that runs one controller of `flpec-control` over a recorded or synthetic
//! sample stream and writes the command stream it returns, in the formats of the streams in
//! `docs/INTERFACE.md`, so that it can be compared byte for byte with the host's
//! `flpec replay`.
//! `firmware/run` builds it, runs it in QEMU and prints the commands (README.md).
//!
//! The controller, either one chosen by name and set up through `flpec-control`'s by-name
//! settings (the API the C interface wraps), is stepped by [`flpec_firmware_step`], the one
//! function a bench firmware would call from its sample-timer interrupt; everything else here
//! is test harness: the stream comes from a host file over semihosting and the commands go
//! back to one.
//!
//! Command line (QEMU's `-semihosting-config arg=...`):
//! `flpec-firmware SAMPLES.csv COMMANDS.csv iterative|on-demand [--stats] [KEY=VALUE]...`,
//! each `KEY=VALUE` one of the scenario's `[controller]` settings, applied in order over the
//! built-in scenario's (README.md).
#![no_std]
#![no_main]

mod controller;
mod host;
mod measure;
mod stream;

use core::fmt::Write as _;

use cortex_m_rt::{entry, exception, ExceptionFrame};
use flpec_control::{
    AnyController, Commands, ControllerKind, IterativeController, PulsePauseController, Sample,
};

use controller::SetupError;
use host::{File, Writer};
use stream::{CommandFormat, SampleReader, StreamError, COMMANDS_HEADER};

/// Steps the controller on one sample and returns the commands to hold until the next one:
/// the whole per-sample work of the firmware, and the root of the call graph that
/// `firmware/check-no-panic` proves free of any path to the panic handler.
#[no_mangle]
#[inline(never)]
pub fn flpec_firmware_step(controller: &mut AnyController, sample: &Sample) -> Commands {
    controller::step(controller, sample)
}

/// Samples stepped between two paintings of the stack (and parsed before them).
const CHUNK: usize = 64;

/// What the run measured.
struct Stats {
    kind: ControllerKind,
    samples: u64,
    ticks_total: u64,
    ticks_min: u32,
    ticks_max: u32,
    /// Deepest stack use of one step below its caller's stack pointer \[bytes\].
    stack_bytes: usize,
}

#[entry]
fn main() -> ! {
    let mut cmdline = [0u8; 2048];
    let ok = match host::command_line(&mut cmdline) {
        Some(line) => run(line),
        None => {
            say(format_args!(
                "flpec-firmware: no command line from the host (semihosting GET_CMDLINE)"
            ));
            false
        }
    };
    host::exit(ok)
}

/// Writes one line to the host's stderr (its first 1023 bytes).
fn say(args: core::fmt::Arguments<'_>) {
    struct Line([u8; 1024], usize);
    impl core::fmt::Write for Line {
        fn write_str(&mut self, s: &str) -> core::fmt::Result {
            // Room for the '\n'; a cut inside a character only shortens the message.
            let n = s.len().min(self.0.len() - 1 - self.1);
            self.0[self.1..self.1 + n].copy_from_slice(&s.as_bytes()[..n]);
            self.1 += n;
            Ok(())
        }
    }
    let mut line = Line([0; 1024], 0);
    let _ = line.write_fmt(args);
    let n = line.1.min(1023);
    line.0[n] = b'\n';
    if let Ok(mut err) = File::stderr() {
        let _ = err.write_all(&line.0[..n + 1]);
    }
}

fn run(cmdline: &str) -> bool {
    let mut words = cmdline.split(' ').filter(|w| !w.is_empty());
    let _program = words.next();
    let (Some(samples_path), Some(commands_path), Some(name)) =
        (words.next(), words.next(), words.next())
    else {
        say(format_args!(
            "usage: flpec-firmware SAMPLES.csv COMMANDS.csv iterative|on-demand [--stats] [KEY=VALUE]..."
        ));
        return false;
    };
    let Some(kind) = controller::kind(name) else {
        say(format_args!(
            "flpec-firmware: controller '{name}': expected iterative or on-demand"
        ));
        return false;
    };
    let mut stats_wanted = false;
    let mut settings = [("", ""); controller::MAX_SETTINGS];
    let mut n_settings = 0;
    for word in words {
        if word == "--stats" {
            stats_wanted = true;
            continue;
        }
        let Some(setting) = word.split_once('=') else {
            say(format_args!("flpec-firmware: '{word}' is not KEY=VALUE"));
            return false;
        };
        if n_settings == settings.len() {
            say(format_args!(
                "flpec-firmware: more than {} settings",
                settings.len()
            ));
            return false;
        }
        settings[n_settings] = setting;
        n_settings += 1;
    }
    let mut controller = match controller::build(kind, &settings[..n_settings]) {
        Ok(c) => c,
        Err(e) => {
            report_setup(e);
            return false;
        }
    };
    let Ok(input) = File::open(samples_path) else {
        say(format_args!("{samples_path}: cannot be opened on the host"));
        return false;
    };
    let Ok(output) = File::create(commands_path) else {
        say(format_args!(
            "{commands_path}: cannot be created on the host"
        ));
        return false;
    };
    let mut reader = match SampleReader::new(input) {
        Ok(r) => r,
        Err(e) => {
            report_stream(samples_path, &e);
            return false;
        }
    };
    let mut out = Writer::new(output);
    match replay(kind, &mut controller, &mut reader, &mut out) {
        Ok(stats) => {
            if out.flush().is_err() {
                say(format_args!("{commands_path}: write failed"));
                return false;
            }
            if stats_wanted {
                report_stats(&stats);
            }
            true
        }
        Err(Failure::Stream(e)) => {
            report_stream(samples_path, &e);
            false
        }
        Err(Failure::Write) => {
            say(format_args!("{commands_path}: write failed"));
            false
        }
    }
}

enum Failure {
    Stream(StreamError),
    Write,
}

/// Steps the controller over the whole stream, [`CHUNK`] samples at a time: parse them, paint
/// the stack, step each one under the SysTick counter, read the paint, write their commands.
fn replay(
    kind: ControllerKind,
    controller: &mut AnyController,
    reader: &mut SampleReader,
    out: &mut Writer,
) -> Result<Stats, Failure> {
    out.write(COMMANDS_HEADER.as_bytes())
        .and_then(|()| out.write(b"\n"))
        .map_err(|_| Failure::Write)?;
    measure::start_counter();
    let mut stats = Stats {
        kind,
        samples: 0,
        ticks_total: 0,
        ticks_min: u32::MAX,
        ticks_max: 0,
        stack_bytes: 0,
    };
    let mut format = CommandFormat::new();
    let mut samples = [Sample {
        t_s: 0.0,
        pc_pa: 0.0,
        pe_pa: 0.0,
        pp_pa: 0.0,
        ps_pa: 0.0,
    }; CHUNK];
    let mut commands = [Commands::default(); CHUNK];
    loop {
        let mut n = 0;
        while n < CHUNK {
            match reader.next_sample().map_err(Failure::Stream)? {
                Some(s) => {
                    samples[n] = s;
                    n += 1;
                }
                None => break,
            }
        }
        if n == 0 {
            return Ok(stats);
        }
        let bottom = measure::paint_stack();
        let caller_sp = measure::stack_pointer();
        for k in 0..n {
            let t0 = measure::now();
            commands[k] = flpec_firmware_step(controller, &samples[k]);
            let ticks = measure::elapsed(t0, measure::now());
            stats.ticks_total += u64::from(ticks);
            stats.ticks_min = stats.ticks_min.min(ticks);
            stats.ticks_max = stats.ticks_max.max(ticks);
        }
        if let Some(low) = measure::lowest_dirty(bottom) {
            stats.stack_bytes = stats.stack_bytes.max(caller_sp.saturating_sub(low));
        }
        stats.samples += n as u64;
        for k in 0..n {
            out.write(format.line(samples[k].t_s, &commands[k]))
                .map_err(|_| Failure::Write)?;
        }
    }
}

fn report_setup(e: SetupError<'_>) {
    // As flpec replay words them.
    match e {
        SetupError::NotANumber(key, value) => say(format_args!(
            "--set controller.{key}={value}: the value is not a number"
        )),
        SetupError::Refused(key, error) => say(format_args!("--set controller.{key}: {error}")),
        SetupError::Invalid => say(format_args!("controller settings do not validate")),
    }
}

fn report_stream(path: &str, e: &StreamError) {
    match *e {
        StreamError::Io => say(format_args!("{path}: read failed")),
        StreamError::Header => say(format_args!(
            "{path}:1: header is not '{}'",
            stream::SAMPLES_HEADER
        )),
        StreamError::TooLong { line } => say(format_args!(
            "{path}:{line}: longer than {} bytes",
            stream::MAX_LINE_BYTES
        )),
        StreamError::NotText { line } => say(format_args!("{path}:{line}: not UTF-8 text")),
        StreamError::NotANumber {
            line,
            field,
            text,
            len,
        } => say(format_args!(
            "{path}:{line}: {} = '{}' is not a number (a number, or empty for a missing reading)",
            stream::field_name(field),
            core::str::from_utf8(&text[..len]).unwrap_or("?")
        )),
        StreamError::FieldCount { line, count } => say(format_args!(
            "{path}:{line}: {count} fields, expected 5 ({})",
            stream::SAMPLES_HEADER
        )),
    }
}

fn report_stats(s: &Stats) {
    let (cal_ticks, cal_instructions) = measure::instructions_per_tick();
    // Instructions per tick, rounded (40 under -icount shift=0 at the board's 25 MHz).
    let per_tick = (cal_instructions + cal_ticks / 2) / cal_ticks.max(1);
    let mean_x10 = (s.ticks_total * 10 * u64::from(per_tick)) / s.samples.max(1);
    say(format_args!(
        "stats: controller={} samples={} state_bytes={} any_controller_bytes={} stack_bytes={} instructions_per_tick={} step_instructions_min={} step_instructions_mean={}.{} step_instructions_max={}",
        s.kind.as_str(),
        s.samples,
        match s.kind {
            ControllerKind::Iterative => core::mem::size_of::<IterativeController>(),
            ControllerKind::OnDemand => core::mem::size_of::<PulsePauseController>(),
        },
        core::mem::size_of::<AnyController>(),
        s.stack_bytes,
        per_tick,
        if s.samples == 0 { 0 } else { s.ticks_min * per_tick },
        mean_x10 / 10,
        mean_x10 % 10,
        s.ticks_max * per_tick,
    ));
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    say(format_args!("flpec-firmware: {info}"));
    host::exit(false)
}

/// A fault (for example an `f64` instruction of an M7 image on an M4, which has no
/// double-precision unit) ends the run with a message instead of hanging until the timeout.
#[exception]
unsafe fn HardFault(frame: &ExceptionFrame) -> ! {
    say(format_args!(
        "flpec-firmware: hard fault at pc {:#010x} (an image built for another CPU?)",
        frame.pc()
    ));
    host::exit(false)
}
