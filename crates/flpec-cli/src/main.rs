//! `flpec`: simulate the free liquid-piston engine compressor from a scenario file.
//!
//! Exit status: 0 success; 2 bad input (usage, unreadable or malformed file, unknown key,
//! value out of range); 1 the simulation could not complete (what was written is marked
//! incomplete in `summary.json`).

// Doc comments here are clap's help text, written for a terminal, not for rustdoc.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_html_tags)]

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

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
}

/// Feeds an indicatif bar with simulated time.
struct Progress {
    bar: ProgressBar,
    last_ms: u64,
}

impl Observer for Progress {
    fn on_event(&mut self, event: &RunEvent<'_>) -> std::io::Result<()> {
        if let RunEvent::Progress { t_s, .. } = event {
            let ms = (t_s * 1e3) as u64;
            if ms != self.last_ms {
                self.last_ms = ms;
                self.bar.set_position(ms);
            }
        }
        Ok(())
    }
}

fn load(scenario: &str, sets: &[String]) -> Result<Scenario, ExitCode> {
    Scenario::load(scenario, sets).map_err(|e| {
        eprintln!("flpec: error: {e}");
        ExitCode::from(2)
    })
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::List => {
            for (name, text) in BUILT_IN {
                let description = Scenario::from_toml(name, text, &[])
                    .map(|s| s.description)
                    .unwrap_or_default();
                println!("{name:<16} {description}");
            }
            ExitCode::SUCCESS
        }
        Command::Check { scenario, sets } => match load(&scenario, &sets) {
            Ok(s) => {
                print!("{}", s.to_toml());
                eprintln!("flpec: {scenario}: valid");
                ExitCode::SUCCESS
            }
            Err(code) => code,
        },
        Command::Params { scenario, sets } => {
            match load(scenario.as_deref().unwrap_or("closed-loop"), &sets) {
                Ok(s) => {
                    print!("{}", s.to_toml());
                    ExitCode::SUCCESS
                }
                Err(code) => code,
            }
        }
        Command::Run {
            scenario,
            out,
            sets,
            no_plots,
            quiet,
        } => {
            let s = match load(&scenario, &sets) {
                Ok(s) => s,
                Err(code) => return code,
            };
            let dir = out.unwrap_or_else(|| PathBuf::from("out").join(&s.name));
            let bar = if quiet || !std::io::stderr().is_terminal() {
                ProgressBar::hidden()
            } else {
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
            };
            let mut progress = Progress {
                bar: bar.clone(),
                last_ms: u64::MAX,
            };
            let result = run_to_dir(&s, &dir, !no_plots, &mut [&mut progress]);
            bar.finish_and_clear();
            match result {
                Err(e @ (SimError::Scenario(_) | SimError::Model(_))) => {
                    eprintln!("flpec: error: {e}");
                    ExitCode::from(2)
                }
                Err(e) => {
                    eprintln!("flpec: error: {e}");
                    ExitCode::from(1)
                }
                Ok(files) => {
                    let sm = &files.summary;
                    if !quiet {
                        println!(
                            "{}: {} at t = {:.4} s; {} sparks; mass residual {:.1e}, first-law residual {:.1e} (relative); {} steps in {:.3} s; outputs in {}{}",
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
                        );
                    }
                    if let Some(f) = &sm.failure {
                        eprintln!("flpec: error: the simulation stopped early: {f}; outputs in {} are marked incomplete", dir.display());
                        return ExitCode::from(1);
                    }
                    ExitCode::SUCCESS
                }
            }
        }
    }
}
