//! `flpec`: simulate the free liquid-piston engine compressor from a scenario file.
//!
//! Exit status: 0 success; 2 bad input (usage, unreadable or malformed file, unknown key,
//! value out of range, an unusable `--out`); 1 the simulation could not complete, or an
//! output could not be written (what was written is marked incomplete in `summary.json`);
//! 130 interrupted (SIGINT; outputs marked incomplete); 141 stdout closed early (a broken
//! pipe, as `head` does: quiet, no message).

// Doc comments here are clap's help text, written for a terminal, not for rustdoc.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_html_tags)]

mod fit;
mod fmu;
mod hil;
mod replay;
mod report;
mod study;

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{error::ErrorKind, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use flpec_plot::RunFigures;
use flpec_sim::output::run_to_dir;
use flpec_sim::scenario::BUILT_IN;
use flpec_sim::{Observer, RunEvent, Scenario, SimError};

#[derive(Parser)]
#[command(
    name = "flpec",
    version,
    about = "Simulate and control a free liquid-piston engine compressor"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a scenario and write trace.csv, events.csv, summary.json and plots/.
    Run {
        /// A scenario file, or a built-in name (see `flpec list`).
        scenario: String,
        /// Output folder [default: out/<scenario name>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a key: --set piston.mass_kg=0.6 (repeatable, applied in order).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Do not draw the plots.
        #[arg(long)]
        no_plots: bool,
        /// No progress bar and no report on stdout.
        #[arg(long)]
        quiet: bool,
        /// Also write the controller's streams: samples.csv (what it was handed) and
        /// commands.csv (what it returned), one line per sample.
        #[arg(long)]
        record_samples: bool,
        /// Also write DIR/report.html (interactive, self-contained) and DIR/scenario.toml.
        #[arg(long)]
        report: bool,
    },
    /// Load and validate a scenario; print it fully resolved.
    Check {
        /// A scenario file, or a built-in name.
        scenario: String,
        /// Override a key (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
    },
    /// Print the fully resolved parameters as TOML (valid as a scenario file).
    Params {
        /// A scenario file, or a built-in name [default: closed-loop, the device's defaults].
        scenario: Option<String>,
        /// Override a key (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
    },
    /// List the built-in scenarios.
    List,
    /// Fit scenario parameters to measured traces; write fitted.toml, fit.json and plots/.
    Fit(Box<fit::FitArgs>),
    /// Run a design study: vary keys over a design, in parallel; results.csv, study.json, plots/.
    Sweep(study::SweepArgs),
    /// Maximise or minimise a metric over keys within bounds, subject to constraints.
    Optimize(study::OptimizeArgs),
    /// Pack a scenario as an FMI 2.0 / 3.0 co-simulation FMU (closed loop, or --plant-only).
    Fmu(fmu::FmuArgs),
    /// Run a controller over a sample stream (samples.csv); print the command stream.
    Replay(replay::ReplayArgs),
    /// Serve a scenario's plant over UDP to a controller in another process (docs/HIL.md).
    Serve(Box<hil::ServeArgs>),
    /// Run a scenario's controller against a plant served over UDP (docs/HIL.md).
    Control(hil::ControlArgs),
    /// Write one self-contained interactive HTML report of a run, sweep, optimize or fit folder.
    Report(report::ReportArgs),
}

/// Set by SIGINT: the run stops at the next sample, its outputs marked incomplete.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Feeds an indicatif bar with simulated time, and stops the run on SIGINT.
struct Progress {
    bar: ProgressBar,
    last_ms: u64,
}

impl Observer for Progress {
    fn on_event(&mut self, event: &RunEvent<'_>) -> std::io::Result<()> {
        if let RunEvent::Progress { t_s, .. } = event {
            if INTERRUPTED.load(Ordering::Relaxed) {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::Interrupted,
                    "interrupted (SIGINT)",
                ));
            }
            let ms = (t_s * 1e3) as u64;
            if ms != self.last_ms {
                self.last_ms = ms;
                self.bar.set_position(ms);
            }
        }
        Ok(())
    }
}

/// How the process ends.
enum Exit {
    Ok,
    /// Bad input: the message is printed.
    Usage(String),
    /// The run or an output failed: the message is printed.
    Failed(String),
    /// SIGINT.
    Interrupted(String),
    /// stdout was closed by the reader.
    BrokenPipe,
}

/// Write to stdout; a closed pipe ends the process quietly, another error names stdout.
fn out(text: &str) -> Result<(), Exit> {
    let mut o = std::io::stdout().lock();
    o.write_all(text.as_bytes())
        .and_then(|_| o.flush())
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::BrokenPipe => Exit::BrokenPipe,
            _ => Exit::Failed(format!("writing to stdout: {e}")),
        })
}

/// Write a line to stderr; if stderr itself cannot be written there is no one to tell.
fn note(text: &str) {
    let _ = writeln!(std::io::stderr().lock(), "{text}");
}

/// Hold the output folder `dir` for this process (created if missing): another flpec writing
/// there, or a folder that cannot be made, is a usage error (exit 2) naming it.
fn lock_out(dir: &std::path::Path) -> Result<flpec_sim::lock::OutDirLock, Exit> {
    flpec_sim::lock::OutDirLock::acquire(dir, &flpec_sim::lock::this_command())
        .map_err(|e| Exit::Usage(e.to_string()))
}

fn load(scenario: &str, sets: &[String]) -> Result<Scenario, Exit> {
    Scenario::load(scenario, sets).map_err(|e| Exit::Usage(e.to_string()))
}

fn main() -> ExitCode {
    // A file-size limit (`ulimit -f`) would kill the process with SIGXFSZ, leaving outputs
    // marked "running"; with the signal caught, the write fails with EFBIG instead and is
    // reported as any write failure (exit 1, outputs marked incomplete). The flag is not read.
    #[cfg(unix)]
    let _ = signal_hook::flag::register(
        signal_hook::consts::SIGXFSZ,
        std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false)),
    );
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => {
            return finish(out(&e.to_string()).map(|_| Exit::Ok).unwrap_or_else(|x| x));
        }
        Err(e) => {
            // One line: clap's first, with what it lists under it (the missing arguments),
            // and the hint to --help.
            let text = e.to_string();
            let mut lines = text
                .lines()
                .map(str::trim)
                .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more"))
                .filter(|l| !l.is_empty());
            let first = lines.next().unwrap_or("bad usage");
            let first = first.strip_prefix("error: ").unwrap_or(first);
            let listed: Vec<&str> = lines.collect();
            let line = if listed.is_empty() {
                first.to_string()
            } else {
                format!("{} {}", first, listed.join(", "))
            };
            return finish(Exit::Usage(format!("{line} (see flpec --help)")));
        }
    };
    finish(command(cli.command).unwrap_or_else(|x| x))
}

fn finish(exit: Exit) -> ExitCode {
    match exit {
        Exit::Ok => ExitCode::SUCCESS,
        Exit::Usage(m) => {
            note(&format!("flpec: error: {m}"));
            ExitCode::from(2)
        }
        Exit::Failed(m) => {
            note(&format!("flpec: error: {m}"));
            ExitCode::from(1)
        }
        Exit::Interrupted(m) => {
            note(&format!("flpec: {m}"));
            ExitCode::from(130)
        }
        Exit::BrokenPipe => ExitCode::from(141),
    }
}

fn command(command: Command) -> Result<Exit, Exit> {
    match command {
        Command::Fit(args) => fit::run(*args),
        Command::Sweep(args) => study::sweep_command(args),
        Command::Optimize(args) => study::optimize_command(args),
        Command::Fmu(args) => fmu::run(args),
        Command::Replay(args) => replay::run(args),
        Command::Serve(args) => hil::serve(*args),
        Command::Control(args) => hil::control(args),
        Command::Report(args) => report::command(args),
        Command::List => {
            let mut text = String::new();
            for (name, source) in BUILT_IN {
                let description = Scenario::from_toml(name, source, &[])
                    .map(|s| s.description)
                    .unwrap_or_default();
                text.push_str(&format!("{name:<16} {description}\n"));
            }
            out(&text)?;
            Ok(Exit::Ok)
        }
        Command::Check { scenario, sets } => {
            let s = load(&scenario, &sets)?;
            out(&s.to_toml())?;
            note(&format!("flpec: {scenario}: valid"));
            Ok(Exit::Ok)
        }
        Command::Params { scenario, sets } => {
            let s = load(scenario.as_deref().unwrap_or("closed-loop"), &sets)?;
            out(&s.to_toml())?;
            Ok(Exit::Ok)
        }
        Command::Run {
            scenario,
            out: out_dir,
            sets,
            no_plots,
            quiet,
            record_samples,
            report,
        } => run(
            &scenario,
            out_dir,
            &sets,
            no_plots,
            quiet,
            record_samples,
            report,
        ),
    }
}

fn progress_bar(s: &Scenario, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::with_draw_target(
        Some((s.simulation.t_end_s * 1e3) as u64),
        ProgressDrawTarget::stderr(),
    );
    b.set_style(
        ProgressStyle::with_template(
            "{spinner} {msg} [{bar:40}] {pos}/{len} ms simulated ({elapsed})",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    b.set_message(s.name.clone());
    b
}

fn run(
    scenario: &str,
    out_dir: Option<PathBuf>,
    sets: &[String],
    no_plots: bool,
    quiet: bool,
    record_samples: bool,
    report: bool,
) -> Result<Exit, Exit> {
    let s = load(scenario, sets)?;
    let dir = out_dir.unwrap_or_else(|| PathBuf::from("out").join(s.file_name()));
    let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::Relaxed));
    let bar = progress_bar(&s, quiet);
    let mut progress = Progress {
        bar: bar.clone(),
        last_ms: u64::MAX,
    };
    let mut streams = flpec_sim::record::StreamsCsv::new(&dir);
    let mut observers: Vec<&mut dyn Observer> = vec![&mut progress];
    if record_samples {
        observers.push(&mut streams);
    }
    let result = run_to_dir(&s, &dir, RunFigures::when(!no_plots), &mut observers);
    bar.finish_and_clear();
    let files = match result {
        Err(e @ (SimError::Scenario(_) | SimError::Model(_) | SimError::OutDir { .. })) => {
            return Err(Exit::Usage(e.to_string()))
        }
        Err(e) => return Err(Exit::Failed(e.to_string())),
        Ok(files) => files,
    };
    let sm = &files.summary;
    if !quiet {
        out(&format!(
            "{}: {} at t = {:.4} s; {} sparks; mass residual {:.1e}, first-law residual {:.1e} (relative); {} steps in {:.3} s; outputs in {}{}\n",
            sm.scenario,
            if sm.complete { "complete" } else { "INCOMPLETE" },
            sm.t_reached_s,
            sm.combustion.len(),
            sm.mass_balance.relative,
            sm.energy_balance.relative,
            sm.solver.steps,
            sm.wall_time_s,
            dir.display(),
            if files.plots.is_empty() { String::new() } else { format!(" ({} plot files)", files.plots.len()) },
        ))?;
    }
    for w in &sm.warnings {
        note(&format!("flpec: warning: {w}"));
    }
    if report {
        let provenance = flpec_report::RunProvenance {
            scenario: scenario.to_string(),
            sets: sets.to_vec(),
            resolved_toml: s.to_toml(),
        };
        let (file, bytes) = report::after_run(&dir, &provenance)?;
        if !quiet {
            out(&format!(
                "report: {} ({:.2} MB)\n",
                file.display(),
                bytes as f64 / 1e6
            ))?;
        }
    }
    match &sm.failure {
        Some(f) if INTERRUPTED.load(Ordering::Relaxed) => Err(Exit::Interrupted(format!(
            "{f}; outputs in {} are marked incomplete",
            dir.display()
        ))),
        Some(f) => Err(Exit::Failed(format!(
            "the simulation stopped early: {f}; outputs in {} are marked incomplete",
            dir.display()
        ))),
        None => Ok(Exit::Ok),
    }
}
