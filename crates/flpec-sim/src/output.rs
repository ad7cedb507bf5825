//! A run with its files: `trace.csv`, `events.csv`, `summary.json` and `plots/` in a folder.
//!
//! A folder never holds the outputs of two runs, and never presents a partial run as complete:
//! a run holds the folder's lock ([`crate::lock`]) while it writes, so a second writer is
//! refused; before anything else, the outputs of an earlier run are removed and a `summary.json` saying
//! `"complete": false, "status": "running"` is written; the final `summary.json` replaces it
//! (written to a temporary name and renamed) only after the trace, the events and the plots
//! are all on disk. A run that fails, is interrupted or fills the disk leaves that marker or a
//! summary with `complete: false` and the reason.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::record::{Columns, EventsCsv, Memory, TraceCsv};
use crate::run::{controller_for, run_with, Observer, SimError};
use crate::scenario::Scenario;
use crate::summary::Summary;

/// The files a run writes into its folder (and `plots/`); the last two, the controller's
/// streams, only when asked ([`crate::record::StreamsCsv`]). All are removed before a run.
pub const OUTPUT_FILES: [&str; 5] = [
    "trace.csv",
    "events.csv",
    "summary.json",
    "samples.csv",
    "commands.csv",
];

/// Draws a finished run's figures. flpec-sim draws none itself (it builds without a plotting
/// library): `flpec_plot::RunFigures` draws the paper's, and the layer that writes a run with
/// figures (the CLI's `run` and `serve`, the Python package) hands it to [`run_to_dir`].
pub trait Figures {
    /// Writes the figures of the finished (or failed part-way: `summary.complete` is false)
    /// run of `scenario` into `dir` (created if missing) and returns the files written. The
    /// error's text follows `writing plots: ` in the summary's `failure`.
    fn write(
        &self,
        scenario: &Scenario,
        summary: &Summary,
        trace: &Columns,
        dir: &Path,
    ) -> Result<Vec<PathBuf>, Box<dyn std::error::Error + Send + Sync>>;
}

/// What [`run_to_dir`] produced.
pub struct RunFiles {
    /// The summary (also in `summary.json`).
    pub summary: Summary,
    /// Plot files written.
    pub plots: Vec<PathBuf>,
}

/// Make `dir` a usable, empty-of-our-outputs folder: created if missing, refused if it is a
/// file or cannot be written; the outputs of an earlier run removed.
pub fn prepare_dir(dir: &Path) -> Result<(), SimError> {
    let refuse = crate::lock::refusal(dir);
    crate::lock::make_folder(dir)?;
    for name in OUTPUT_FILES {
        let p = dir.join(name);
        if p.exists() {
            std::fs::remove_file(&p).map_err(|e| refuse(format!("cannot remove {name}: {e}")))?;
        }
    }
    let plots = dir.join("plots");
    if plots.is_dir() {
        std::fs::remove_dir_all(&plots)
            .map_err(|e| refuse(format!("cannot remove plots/: {e}")))?;
    }
    Ok(())
}

/// Write `text` to `path` atomically: a temporary name in the same folder, then a rename.
fn write_atomic(path: &Path, text: &str) -> std::io::Result<()> {
    let tmp = path.with_extension("json.partial");
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|e| std::io::Error::new(e.kind(), format!("{}: {e}", path.display())))
}

fn write_summary(dir: &Path, summary: &Summary) -> std::io::Result<()> {
    let mut text = serde_json::to_string_pretty(summary).map_err(std::io::Error::other)?;
    text.push('\n');
    write_atomic(&dir.join("summary.json"), &text)
}

/// Run `scenario` and write its outputs into `dir` (created if missing; see the module docs
/// for what a folder can hold). `extra` observers (a progress bar) are fed too. With
/// `figures`, the run's trace is kept in memory and the figures are drawn into `plots/` after
/// the run; without, no trace is kept and no `plots/` written.
pub fn run_to_dir(
    scenario: &Scenario,
    dir: &Path,
    figures: Option<&dyn Figures>,
    extra: &mut [&mut dyn Observer],
) -> Result<RunFiles, SimError> {
    let controller = controller_for(scenario)?;
    run_to_dir_with(scenario, controller, dir, figures, extra, &mut |_| {})
}

/// [`run_to_dir`] with any controller (the link of `flpec serve`); `amend` may add to the
/// summary before it is written (the `hil` block).
pub fn run_to_dir_with(
    scenario: &Scenario,
    controller: Box<dyn flpec_control::Controller>,
    dir: &Path,
    figures: Option<&dyn Figures>,
    extra: &mut [&mut dyn Observer],
    amend: &mut dyn FnMut(&mut Summary),
) -> Result<RunFiles, SimError> {
    let _lock = crate::lock::OutDirLock::acquire(dir, &crate::lock::this_command())?;
    prepare_dir(dir)?;
    let marker = serde_json::json!({
        "scenario": scenario.name,
        "complete": false,
        "status": "running",
    });
    write_atomic(&dir.join("summary.json"), &format!("{marker:#}\n"))?;
    let mut trace = TraceCsv::create(&dir.join("trace.csv"))?;
    let mut events = EventsCsv::create(&dir.join("events.csv"))?;
    let mut memory = Memory::default();
    let result = {
        let mut observers: Vec<&mut dyn Observer> = vec![&mut trace, &mut events];
        if figures.is_some() {
            observers.push(&mut memory);
        }
        for r in extra.iter_mut() {
            observers.push(&mut **r);
        }
        run_with(scenario, controller, &mut observers)
    };
    let mut summary = match result {
        Ok(s) => s,
        Err(e) => {
            // The marker says incomplete; say why, if the disk still lets us.
            let failed = serde_json::json!({
                "scenario": scenario.name,
                "complete": false,
                "status": "failed",
                "failure": e.to_string(),
            });
            let _ = write_atomic(&dir.join("summary.json"), &format!("{failed:#}\n"));
            return Err(e);
        }
    };
    amend(&mut summary);
    let mut written = Vec::new();
    if let Some(figures) = figures {
        match figures.write(scenario, &summary, &memory.trace, &dir.join("plots")) {
            Ok(w) => written = w,
            Err(e) => {
                summary.complete = false;
                summary.failure = Some(format!("writing plots: {e}"));
                write_summary(dir, &summary)?;
                return Err(SimError::Io(std::io::Error::other(format!(
                    "writing plots: {e}"
                ))));
            }
        }
    }
    write_summary(dir, &summary)?;
    Ok(RunFiles {
        summary,
        plots: written,
    })
}
