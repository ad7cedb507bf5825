//! `flpec fit`: identify a scenario's parameters from measured traces (a thin shell over
//! `flpec_fit`).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Duration;

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use flpec_fit::output::write_outputs;
use flpec_fit::{fit, FitError, FitOptions, FitSpec, Problem};

use crate::{note, out, Exit};

/// The arguments of `flpec fit`; every one can also come from a fit file (`--file`), whose
/// values the flags override.
#[derive(Args)]
pub struct FitArgs {
    /// A scenario file, or a built-in name (see `flpec list`).
    pub scenario: Option<String>,
    /// A fit file (TOML) holding the arguments below under their names (`data`, `param`,
    /// `signal`, `window`, `weight`, `loss`, `multistart`, `seed`, `max_iterations`, `set`,
    /// `out`, `scenario`); paths in it are relative to it.
    #[arg(long, value_name = "FIT.toml")]
    pub file: Option<PathBuf>,
    /// The measured CSV: `t_s` and signals named as trace columns (pc_pa, pe_pa, pp_pa, ...).
    #[arg(long, value_name = "FILE.csv")]
    pub data: Option<PathBuf>,
    /// A scenario key to fit, with bounds (default [start/2, 2 start]); repeatable.
    #[arg(long = "param", value_name = "KEY[=LO:HI]")]
    pub params: Vec<String>,
    /// A measured column to fit; repeatable [default: every column of the data].
    #[arg(long = "signal", value_name = "COLUMN")]
    pub signals: Vec<String>,
    /// Fit only the rows with T0 <= t_s <= T1 [s].
    #[arg(long, value_name = "T0:T1")]
    pub window: Option<String>,
    /// Weight of a signal's squared residuals [default: 1]; repeatable.
    #[arg(long = "weight", value_name = "SIGNAL=W")]
    pub weights: Vec<String>,
    /// `linear` (least squares, default) or `huber[:DELTA_PA]` (robust to outliers).
    #[arg(long, value_name = "LOSS")]
    pub loss: Option<String>,
    /// Extra starts from a Latin hypercube within the bounds [default: 0].
    #[arg(long, value_name = "N")]
    pub multistart: Option<usize>,
    /// Seed of the Latin hypercube [default: 1].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Iteration limit per start [default: 50].
    #[arg(long, value_name = "N")]
    pub max_iterations: Option<usize>,
    /// Override a scenario key before fitting (repeatable, applied in order).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Output folder [default: out/fit-<scenario name>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Do not draw the plots.
    #[arg(long)]
    pub no_plots: bool,
    /// No progress spinner and no report on stdout (warnings still go to stderr).
    #[arg(long)]
    pub quiet: bool,
}

fn fail(e: FitError) -> Exit {
    if e.is_bad_input() {
        Exit::Usage(e.to_string())
    } else {
        Exit::Failed(e.to_string())
    }
}

/// Run `flpec fit`: the report on stdout, warnings on stderr.
pub fn run(args: FitArgs) -> Result<Exit, Exit> {
    let flags = FitSpec {
        scenario: args.scenario,
        data: args.data,
        set: args.sets,
        param: args.params,
        signal: args.signals,
        window: args.window,
        weight: args.weights,
        loss: args.loss,
        multistart: args.multistart,
        seed: args.seed,
        max_iterations: args.max_iterations,
        out: args.out,
    };
    let spec = match &args.file {
        Some(path) => FitSpec::load(path).map_err(fail)?.overridden_by(flags),
        None => flags,
    };
    let problem = Problem::new(&spec).map_err(fail)?;
    let defaults = FitOptions::default();
    let options = FitOptions {
        multistart: spec.multistart.unwrap_or(defaults.multistart),
        seed: spec.seed.unwrap_or(defaults.seed),
        max_iterations: spec.max_iterations.unwrap_or(defaults.max_iterations),
        ..defaults
    };
    if options.max_iterations == 0 {
        return Err(Exit::Usage(
            "--max-iterations 0: allowed: at least 1".into(),
        ));
    }
    let dir = spec
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(format!("fit-{}", problem.scenario.name)));
    let _lock = crate::lock_out(&dir)?;
    let bar = if args.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
        b.set_style(
            ProgressStyle::with_template("{spinner} fitting {msg} ({elapsed})")
                .unwrap_or_else(|_| ProgressStyle::default_spinner()),
        );
        b
    };
    let fitted = std::thread::scope(|s| {
        let worker = s.spawn(|| fit(&problem, &options));
        while !worker.is_finished() {
            bar.set_message(format!(
                "{}: {} simulations",
                problem.scenario.name,
                problem.simulations()
            ));
            bar.tick();
            std::thread::sleep(Duration::from_millis(100));
        }
        worker.join()
    });
    bar.finish_and_clear();
    let fitted = fitted
        .map_err(|_| Exit::Failed("the fit stopped unexpectedly".into()))?
        .map_err(fail)?;
    let files = write_outputs(&problem, &fitted, &dir, !args.no_plots).map_err(fail)?;
    let r = &files.report;
    for w in &r.warnings {
        note(&format!("flpec: warning: {w}"));
    }
    if !args.quiet {
        let mut text = format!(
            "{}: {} parameter(s) fitted to {} rows of {} from {}: {}; {} iterations, {} simulations, {:.2} s\n",
            r.scenario,
            r.parameters.len(),
            r.rows,
            r.signals
                .iter()
                .map(|s| s.signal.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            r.data,
            r.stopping.reason,
            r.stopping.iterations,
            r.stopping.simulations,
            r.wall_time_s
        );
        for p in &r.parameters {
            text.push_str(&format!(
                "  {} = {:.5e} ± {:.2e} ({:.2} %), 95 % CI [{:.5e}, {:.5e}]; start {:.4e}, bounds [{:.3e}, {:.3e}]\n",
                p.key,
                p.value,
                p.std_error,
                100.0 * p.relative_std_error,
                p.ci95[0],
                p.ci95[1],
                p.start,
                p.bounds[0],
                p.bounds[1]
            ));
        }
        for s in &r.signals {
            text.push_str(&format!(
                "  {}: RMS residual {:.4e} at the start, {:.4e} fitted (noise in the data {:.4e})\n",
                s.signal, s.rms_start, s.rms_fitted, s.noise_std_estimate
            ));
        }
        text.push_str(&format!(
            "outputs in {} ({} files)\n",
            dir.display(),
            files.files.len()
        ));
        out(&text)?;
    }
    Ok(Exit::Ok)
}
