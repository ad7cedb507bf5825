//! `flpec serve` and `flpec control`: plant and controller in separate processes over UDP
//! (a thin shell over `flpec_sim::hil`; docs/HIL.md).

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use clap::{ArgGroup, Args};

use flpec_sim::hil::{self, ControlEnd, ControlOptions, HilError, Mode, ServeOptions};
use flpec_sim::run::controller_for;
use flpec_sim::SimError;

use crate::{load, note, out, Exit};

/// `flpec serve`: the plant, its sensors and its outputs; the controller on the link.
#[derive(Args)]
#[command(group(ArgGroup::new("mode").required(true).args(["lockstep", "realtime"])))]
pub struct ServeArgs {
    /// A scenario file, or a built-in name (see `flpec list`).
    scenario: String,
    /// The address to listen on: ADDR:PORT (IPv4 or IPv6, e.g. 127.0.0.1:5555, [::1]:5555).
    #[arg(long, value_name = "ADDR:PORT")]
    bind: String,
    /// Advance past t_k only once the command for sample k has come (deterministic: the
    /// outputs of `flpec run`).
    #[arg(long)]
    lockstep: bool,
    /// Send sample k at t0 + k dt of the monotonic clock; a command applies from the next
    /// sample instant (one sample of actuation delay).
    #[arg(long)]
    realtime: bool,
    /// Override a key: --set simulation.t_end_s=0.4 (repeatable, applied in order).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Output folder [default: out/<scenario name>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Lockstep: the longest wait for one command; real time: the longest silence [s].
    #[arg(long, value_name = "S", default_value_t = 5.0)]
    timeout_s: f64,
    /// The longest wait for the controller's hello [s].
    #[arg(long, value_name = "S", default_value_t = 60.0)]
    hello_timeout_s: f64,
    /// Real time: ask for SCHED_FIFO at this priority (1-99; needs CAP_SYS_NICE).
    #[arg(long, value_name = "P")]
    fifo_priority: Option<i32>,
    /// Real time: lock the process's memory (mlockall).
    #[arg(long)]
    mlock: bool,
    /// Do not draw the plots.
    #[arg(long)]
    no_plots: bool,
    /// No report on stdout.
    #[arg(long)]
    quiet: bool,
}

/// `flpec control`: the scenario's controller as a separate process.
#[derive(Args)]
pub struct ControlArgs {
    /// A scenario file, or a built-in name: its [controller] and [sensors] settings.
    scenario: String,
    /// The plant's address: ADDR:PORT (as given to `flpec serve --bind`).
    #[arg(long, value_name = "ADDR:PORT")]
    plant: String,
    /// Override a key (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// The longest silence of the plant, before its first sample too [s].
    #[arg(long, value_name = "S", default_value_t = 5.0)]
    timeout_s: f64,
    /// Ask for SCHED_FIFO at this priority (1-99; needs CAP_SYS_NICE), as a board's loop has.
    #[arg(long, value_name = "P")]
    fifo_priority: Option<i32>,
    /// Lock the process's memory (mlockall).
    #[arg(long)]
    mlock: bool,
    /// No cycle lines on stdout.
    #[arg(long)]
    quiet: bool,
}

/// A timeout flag's value, checked: finite, in (0, 86400] s.
fn timeout(flag: &str, v: f64) -> Result<f64, Exit> {
    if v.is_finite() && v > 0.0 && v <= 86_400.0 {
        Ok(v)
    } else {
        Err(Exit::Usage(format!("{flag} {v}: allowed (0, 86400] s")))
    }
}

/// `--fifo-priority`, checked: 1 to 99.
fn fifo_priority(p: Option<i32>) -> Result<Option<i32>, Exit> {
    match p {
        Some(p) if !(1..=99).contains(&p) => {
            Err(Exit::Usage(format!("--fifo-priority {p}: allowed 1 to 99")))
        }
        p => Ok(p),
    }
}

fn interrupt_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    let _ = ctrlc::set_handler(move || f.store(true, Ordering::Relaxed));
    flag
}

fn hil_exit(e: HilError) -> Exit {
    match e {
        HilError::Address { .. }
        | HilError::Sim(SimError::Scenario(_) | SimError::Model(_) | SimError::OutDir { .. }) => {
            Exit::Usage(e.to_string())
        }
        HilError::Interrupted => Exit::Interrupted(e.to_string()),
        e => Exit::Failed(e.to_string()),
    }
}

/// Run `flpec serve`.
pub fn serve(args: ServeArgs) -> Result<Exit, Exit> {
    let s = load(&args.scenario, &args.sets)?;
    let options = ServeOptions {
        mode: if args.realtime {
            Mode::Realtime
        } else {
            Mode::Lockstep
        },
        timeout_s: timeout("--timeout-s", args.timeout_s)?,
        hello_timeout_s: timeout("--hello-timeout-s", args.hello_timeout_s)?,
        fifo_priority: fifo_priority(args.fifo_priority)?,
        lock_memory: args.mlock,
    };
    let dir = args
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(s.file_name()));
    let socket = hil::bind(&args.bind).map_err(hil_exit)?;
    let stop = interrupt_flag();
    if !args.quiet {
        let local = socket
            .local_addr()
            .map_or(args.bind.clone(), |a| a.to_string());
        note(&format!(
            "flpec serve: {} plant of {} on {local}, waiting for a controller's hello",
            options.mode.as_str(),
            s.name
        ));
    }
    let files = hil::serve(
        &s,
        socket,
        &options,
        &dir,
        flpec_plot::RunFigures::when(!args.no_plots),
        &mut [],
        stop.clone(),
    )
    .map_err(hil_exit)?;
    let sm = &files.summary;
    if let (false, Some(h)) = (args.quiet, &sm.hil) {
        let us = |v: Option<f64>| v.map_or("-".into(), |x| format!("{x:.1}"));
        out(&format!(
            "{}: {} {} at t = {:.4} s with {}; {} samples, {} commands ({} late, {} missing, {} malformed, {} out of order); plant cpu per sample p50 {} us, p99.9 {} us, max {} us; {} deadline misses; {:.0} samples/s; outputs in {}\n",
            sm.scenario,
            h.mode,
            if sm.complete { "complete" } else { "INCOMPLETE" },
            sm.t_reached_s,
            h.peer,
            h.samples_sent,
            h.commands_received,
            h.late,
            h.missing,
            h.dropped_malformed,
            h.out_of_order,
            us(h.plant_cpu_p50_us),
            us(h.plant_cpu_p999_us),
            us(h.plant_cpu_max_us),
            h.deadline_misses,
            h.samples_per_s,
            dir.display(),
        ))?;
    }
    for w in &sm.warnings {
        note(&format!("flpec: warning: {w}"));
    }
    match &sm.failure {
        Some(f) if stop.load(Ordering::Relaxed) => Err(Exit::Interrupted(format!(
            "{f}; outputs in {} are marked incomplete",
            dir.display()
        ))),
        Some(f) => Err(Exit::Failed(format!(
            "the run stopped early: {f}; outputs in {} are marked incomplete",
            dir.display()
        ))),
        None => Ok(Exit::Ok),
    }
}

/// Run `flpec control`: a line per completed cycle on stdout, the end on stderr.
pub fn control(args: ControlArgs) -> Result<Exit, Exit> {
    let s = load(&args.scenario, &args.sets)?;
    let options = ControlOptions {
        timeout_s: timeout("--timeout-s", args.timeout_s)?,
    };
    let fifo = fifo_priority(args.fifo_priority)?;
    let mut controller = controller_for(&s).map_err(|e| Exit::Usage(e.to_string()))?;
    let socket = hil::connect(&args.plant).map_err(hil_exit)?;
    if fifo.is_some() || args.mlock {
        let setup = hil::clock::realtime_setup(fifo, args.mlock);
        if !args.quiet {
            note(&format!(
                "flpec control: SCHED_FIFO {}, mlockall {}",
                setup.sched_fifo, setup.mlockall
            ));
        }
    }
    let stop = interrupt_flag();
    let mut failed_write = None;
    let quiet = args.quiet;
    let mut on_cycle = |c: &flpec_control::CycleRecord| {
        if quiet || failed_write.is_some() {
            return;
        }
        let ms = |v: Option<f64>| v.map_or("-".into(), |x| format!("{:.3} ms", x * 1e3));
        let pumped = match c.pumped {
            Some(true) => "yes",
            Some(false) => "no",
            None => "-",
        };
        let recovery = c
            .recovery
            .map_or(String::new(), |r| format!(", recovery {}", r.as_str()));
        if let Err(e) = out(&format!(
            "cycle {}: spark at t = {:.6} s, period {}, injection {:.3} ms, pumped {pumped}, next injection {}{recovery}\n",
            c.index,
            c.t_spark_s,
            ms(c.period_s),
            c.injection_duration_s * 1e3,
            ms(c.next_injection_s),
        )) {
            failed_write = Some(e);
        }
    };
    let report = hil::control(&socket, controller.as_mut(), &options, &stop, &mut on_cycle)
        .map_err(hil_exit)?;
    if let Some(e) = failed_write {
        return Err(e);
    }
    let what = format!(
        "{}: {} controller answered {} samples ({} repeated, {} lost, {} stale, {} malformed)",
        s.name,
        controller.name(),
        report.samples,
        report.repeats,
        report.gaps,
        report.stale,
        report.dropped_malformed
    );
    match report.ended {
        ControlEnd::LastSample => {
            let n = hil::sample_count(s.simulation.t_end_s, 1.0 / s.sensors.sample_rate_hz);
            let k = report.last_seq.map_or(0, |k| k + 1);
            if k < n {
                return Err(Exit::Failed(format!(
                    "{what}; the plant ended the run early, after sample {} of {n} (interrupted or timed out on its side)",
                    k.saturating_sub(1)
                )));
            }
            note(&format!(
                "flpec control: {what}; the plant sent its last sample"
            ));
            Ok(Exit::Ok)
        }
        ControlEnd::Interrupted => Err(Exit::Interrupted(format!("{what}; interrupted (SIGINT)"))),
        ControlEnd::Silent { timeout_s } => Err(Exit::Failed(format!(
            "{what}; the plant at {} fell silent for {timeout_s} s before its last sample",
            args.plant
        ))),
    }
}
