//! `flpec sweep` and `flpec optimize`: parse, call `flpec_study`, report.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use flpec_study::model::Status;
use flpec_study::optimize::OptimizeOptions;
use flpec_study::setup::SensorSeed;
use flpec_study::write::{sweep_into, write_outputs, Folder};
use flpec_study::{
    optimize, Constraint, EngineModel, OptimizeSpec, Overrides, Point, RunOptions, Sense, Study,
    StudyError, Variable,
};

use super::{out, Exit};

/// Set by Ctrl-C: no new run starts; the finished ones are written.
static CANCEL: AtomicBool = AtomicBool::new(false);

fn on_ctrl_c() {
    // A second Ctrl-C leaves at once.
    let _ = ctrlc::set_handler(|| {
        if CANCEL.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    });
}

fn fail(e: StudyError) -> Exit {
    if e.is_bad_input() {
        Exit::Usage(e.to_string())
    } else {
        Exit::Failed(e.to_string())
    }
}

fn bar(total: u64, quiet: bool, unit: &str) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    // Only a sweep has a message (its failed runs): no empty field for the others.
    let msg = if unit == "runs" { ", {msg}" } else { "" };
    b.set_style(
        ProgressStyle::with_template(&format!(
            "{{spinner}} [{{bar:40}}] {{pos}}/{{len}} {unit}{msg} ({{elapsed}}, ETA {{eta}})"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    b
}

/// `flpec sweep`: run a design study.
#[derive(Args)]
pub struct SweepArgs {
    /// Base scenario: a file or a built-in name (optional with --study).
    scenario: Option<String>,
    /// A study file (TOML: scenario, set, design, seed, sensitivity, constraints, metrics,
    /// [[vary]]); flags add to it.
    #[arg(long)]
    study: Option<PathBuf>,
    /// A varied key: KEY=LO:HI, KEY=LO:HI:log, KEY=normal:MEAN:STD, KEY=lognormal:MEDIAN:SIGMA,
    /// faults.misfire_sparks=misfire:P (repeatable).
    #[arg(long = "vary", value_name = "KEY=LO:HI[:log]")]
    varies: Vec<String>,
    /// grid:N (N levels per key), grid:NxM, lhs:N, sobol:N, mc:N [default: grid:5].
    #[arg(long)]
    design: Option<String>,
    /// Study seed [default: 1].
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads [default: one per core; at most one per core and per run].
    #[arg(long, default_value_t = 0, hide_default_value = true)]
    jobs: usize,
    /// Keep the rows already in OUT/results.csv; run only the others.
    #[arg(long)]
    resume: bool,
    /// Study folder [default: out/sweep-<scenario>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override a key of the base scenario (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Sobol first- and total-order indices (design sobol:N, Saltelli scheme).
    #[arg(long)]
    sensitivity: bool,
    /// A feasibility constraint, "METRIC>=X" or "METRIC<=X", marked in the plots (repeatable).
    #[arg(long = "constraint", value_name = "CONSTRAINT")]
    constraints: Vec<String>,
    /// A metric to plot (repeatable) [default: the main ones].
    #[arg(long = "metric")]
    metrics: Vec<String>,
    /// Do not draw the plots.
    #[arg(long)]
    no_plots: bool,
    /// No progress bar and no report on stdout.
    #[arg(long)]
    quiet: bool,
}

/// Run `flpec sweep`.
pub fn sweep_command(a: SweepArgs) -> Result<Exit, Exit> {
    let overrides = Overrides {
        scenario: a.scenario.clone(),
        sets: a.sets.clone(),
        varies: a.varies.clone(),
        design: a.design.clone(),
        seed: a.seed,
        sensitivity: a.sensitivity,
        constraints: a.constraints.clone(),
        metrics: a.metrics.clone(),
    };
    let study = Study::resolve(a.study.as_deref(), &overrides).map_err(fail)?;
    let model = EngineModel::new(&study).map_err(fail)?;
    let dir = a
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(format!("sweep-{}", model.scenario.name)));
    let _lock = super::lock_out(&dir)?;
    let total = study
        .design
        .plan(study.dimensions(), study.seed, study.sensitivity)
        .len();
    let jobs = cap_jobs(a.jobs, total);
    let progress_bar = bar(total as u64, a.quiet, "runs");
    let pb = progress_bar.clone();
    let progress = move |p: &flpec_study::Progress| {
        pb.set_position(p.done as u64);
        pb.set_message(format!("{} failed", p.failed));
    };
    on_ctrl_c();
    let options = RunOptions {
        jobs,
        cancel: Some(&CANCEL),
        progress: Some(&progress),
    };
    let folder = Folder {
        dir: dir.clone(),
        resume: a.resume,
        plots: !a.no_plots,
    };
    let written = sweep_into(&study, &model, &options, &folder);
    progress_bar.finish_and_clear();
    let written = written.map_err(fail)?;
    let r = &written.result;
    let count = |s: Status| r.rows.iter().filter(|row| row.status == s).count();
    let ran = r.rows.len() - r.resumed;
    if !a.quiet {
        out(&format!(
            "sweep {}: {} of {} runs ({} ok, {} incomplete, {} failed{}) in {:.2} s on {} threads ({:.1} runs/s); {} and {} in {}{}\n",
            study.scenario,
            r.rows.len(),
            r.planned,
            count(Status::Ok),
            count(Status::Incomplete),
            count(Status::Failed),
            if r.resumed > 0 { format!(", {} resumed", r.resumed) } else { String::new() },
            r.wall_time_s,
            if jobs == 0 { rayon_threads().min(total.max(1)) } else { jobs },
            ran as f64 / r.wall_time_s.max(1e-9),
            flpec_study::write::output::RESULTS,
            flpec_study::write::output::STUDY_JSON,
            dir.display(),
            if written.plots.is_empty() { String::new() } else { format!(" ({} plot files)", written.plots.len()) },
        ))?;
    }
    if r.interrupted {
        return Err(Exit::Interrupted(format!(
            "interrupted: {} of {} rows kept in {}; finish with --resume",
            r.rows.len(),
            r.planned,
            dir.join(flpec_study::write::output::RESULTS).display()
        )));
    }
    Ok(Exit::Ok)
}

/// A number for a person to read in a report line: six significant digits in compact
/// notation (`0.477148`, `2.74642e-4`); the files keep every digit.
fn human(x: f64) -> String {
    let rounded: f64 = format!("{x:.5e}").parse().unwrap_or(x);
    flpec_sim::text::compact(rounded)
}

fn rayon_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// `--jobs`: 0 (one per core) stays; more threads than the machine's cores or than there are
/// runs to share out (`runs`) gain nothing, so a larger request is capped, with a warning.
fn cap_jobs(requested: usize, runs: usize) -> usize {
    let cap = rayon_threads().min(runs.max(1));
    if requested > cap {
        super::note(&format!(
            "flpec: warning: --jobs {requested}: using {cap} (one per core and per run: {} cores, \
             {runs} runs)",
            rayon_threads()
        ));
        cap
    } else {
        requested
    }
}

/// `flpec optimize`: maximise or minimise a metric over keys within bounds.
#[derive(Args)]
pub struct OptimizeArgs {
    /// Base scenario: a file or a built-in name.
    scenario: String,
    /// A key and its bounds: KEY=LO:HI or KEY=LO:HI:log (repeatable).
    #[arg(long = "vary", value_name = "KEY=LO:HI[:log]", required = true)]
    varies: Vec<String>,
    /// The metric to maximise (a results.csv column, e.g. isothermal_efficiency).
    #[arg(
        long,
        conflicts_with = "minimize",
        required_unless_present = "minimize"
    )]
    maximize: Option<String>,
    /// The metric to minimise.
    #[arg(long)]
    minimize: Option<String>,
    /// A constraint, "METRIC>=X" or "METRIC<=X" (repeatable).
    #[arg(long = "constraint", value_name = "CONSTRAINT")]
    constraints: Vec<String>,
    /// Simulations in all, the base scenario's included.
    #[arg(long, default_value_t = 60)]
    budget: usize,
    /// Nelder-Mead starts, run in parallel (start 0 at the base scenario).
    #[arg(long, default_value_t = 2)]
    starts: usize,
    /// Seed of the other starts.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads [default: one per core; at most one per core and per run].
    #[arg(long, default_value_t = 0, hide_default_value = true)]
    jobs: usize,
    /// Override a key of the base scenario (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Output folder [default: out/optimize-<scenario>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress bar and no report on stdout.
    #[arg(long)]
    quiet: bool,
}

/// Run `flpec optimize`.
pub fn optimize_command(a: OptimizeArgs) -> Result<Exit, Exit> {
    let parsed = (|| -> Result<(OptimizeSpec, EngineModel), StudyError> {
        let variables = a
            .varies
            .iter()
            .map(|f| Variable::from_flag(f))
            .collect::<Result<Vec<_>, _>>()?;
        let constraints = a
            .constraints
            .iter()
            .map(|c| Constraint::parse(c).map_err(|e| StudyError::bad(format!("--constraint {e}"))))
            .collect::<Result<Vec<_>, _>>()?;
        let sets = flpec_sim::scenario::Override::parse_all(&a.sets)?;
        let model = EngineModel::for_keys(&a.scenario, &sets, &variables, SensorSeed::Common)?;
        let (metric, sense) = match (&a.maximize, &a.minimize) {
            (Some(m), _) => (m.clone(), Sense::Maximize),
            (None, Some(m)) => (m.clone(), Sense::Minimize),
            (None, None) => {
                return Err(StudyError::bad(
                    "give --maximize METRIC or --minimize METRIC",
                ))
            }
        };
        let base: Option<Vec<f64>> = variables.iter().map(|v| model.base_value(&v.key)).collect();
        let spec = OptimizeSpec {
            variables,
            metric,
            sense,
            constraints,
            budget: a.budget,
            starts: a.starts,
            seed: a.seed,
            base,
            cost_tolerance: 1e-12,
        };
        flpec_study::optimize::check(&spec, flpec_study::Model::metrics(&model))?;
        Ok((spec, model))
    })();
    let (spec, model) = parsed.map_err(fail)?;
    let dir = a
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(format!("optimize-{}", model.scenario.name)));
    let _lock = super::lock_out(&dir)?;
    let progress_bar = bar(spec.budget as u64, a.quiet, "evaluations");
    let pb = progress_bar.clone();
    let progress = move |done: usize, _budget: usize| pb.set_position(done as u64);
    on_ctrl_c();
    let options = OptimizeOptions {
        jobs: cap_jobs(a.jobs, spec.starts),
        cancel: Some(&CANCEL),
        progress: Some(&progress),
        observer: None,
    };
    let result = optimize(&spec, &model, &options);
    progress_bar.finish_and_clear();
    let r = result.map_err(fail)?;
    let point = Point {
        index: 0,
        values: r.best.values.clone(),
        lists: vec![None; r.best.values.len()],
        seed: 0,
    };
    let best_toml = model.scenario_toml(&point).ok();
    let files = write_outputs(&spec, &r, &dir, best_toml.as_deref()).map_err(fail)?;
    if !a.quiet {
        let keys: Vec<String> = spec
            .variables
            .iter()
            .zip(&r.best.values)
            .map(|(v, x)| format!("{} = {}", v.key, human(*x)))
            .collect();
        out(&format!(
            "optimize {}: {} {} from {} (base) to {} ({}{}) in {} evaluations; best: {}; {} files in {} (best.toml runs with `flpec run`)\n",
            a.scenario,
            match spec.sense {
                Sense::Maximize => "maximised",
                Sense::Minimize => "minimised",
            },
            spec.metric,
            r.base.objective.map_or("none".into(), human),
            r.best.objective.map_or("none".into(), human),
            if r.best.feasible() { "feasible" } else { "NO FEASIBLE POINT FOUND" },
            r.improvement()
                .zip(r.base.objective)
                .filter(|(_, b)| *b != 0.0)
                .map_or(String::new(), |(d, b)| format!(", {:+.1} %", 100.0 * d / b.abs())),
            r.history.len(),
            keys.join(", "),
            files.len(),
            dir.display(),
        ))?;
    }
    if r.interrupted {
        return Err(Exit::Interrupted(format!(
            "interrupted after {} evaluations; the best so far is in {}",
            r.history.len(),
            dir.display()
        )));
    }
    Ok(Exit::Ok)
}
