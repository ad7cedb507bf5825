//! A fit's files in its output folder: `fitted.toml`, `fit.json` and `plots/`.

use std::path::{Path, PathBuf};

use crate::plots::write_fit_plots;
use crate::problem::Problem;
use crate::report::{fitted_toml, report, FitReport};
use crate::solve::Fitted;
use crate::FitError;

/// What [`write_outputs`] wrote.
pub struct FitFiles {
    /// `fit.json`'s content.
    pub report: FitReport,
    /// Every file written, `fitted.toml` and `fit.json` first.
    pub files: Vec<PathBuf>,
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> FitError {
    FitError::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Write `fitted.toml`, `fit.json` and (unless `plots` is false) `plots/` into `dir`
/// (created if missing).
pub fn write_outputs(
    problem: &Problem,
    fitted: &Fitted,
    dir: &Path,
    plots: bool,
) -> Result<FitFiles, FitError> {
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    let report = report(problem, fitted)?;
    let mut files = Vec::new();
    let toml_path = dir.join("fitted.toml");
    std::fs::write(&toml_path, fitted_toml(problem, &report)?)
        .map_err(|e| io_err(&toml_path, e))?;
    files.push(toml_path);
    let json_path = dir.join("fit.json");
    let json = serde_json::to_string_pretty(&report).map_err(|e| io_err(&json_path, e))?;
    std::fs::write(&json_path, json + "\n").map_err(|e| io_err(&json_path, e))?;
    files.push(json_path);
    if plots {
        files.extend(write_fit_plots(problem, &report, &dir.join("plots"))?);
    }
    Ok(FitFiles { report, files })
}
