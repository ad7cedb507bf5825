//! `flpec report DIR [DIR_B] [--out FILE.html]`, and the report `flpec run --report` writes.

use std::path::{Path, PathBuf};

use clap::Args;
use flpec_report::{ReportError, RunProvenance};

use crate::{out, Exit};

/// `flpec report`'s arguments.
#[derive(Args, Debug)]
pub struct ReportArgs {
    /// A run, sweep, optimize or fit folder.
    pub dir: PathBuf,
    /// A second run folder, overlaid on the first (dashed).
    pub dir_b: Option<PathBuf>,
    /// The HTML file to write [default: DIR/report.html].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print nothing on stdout.
    #[arg(long)]
    pub quiet: bool,
}

fn exit_of(e: ReportError) -> Exit {
    if e.is_bad_input() {
        Exit::Usage(e.to_string())
    } else {
        Exit::Failed(e.to_string())
    }
}

/// `flpec report`.
pub fn command(args: ReportArgs) -> Result<Exit, Exit> {
    for d in std::iter::once(&args.dir).chain(args.dir_b.as_ref()) {
        if !d.is_dir() {
            return Err(Exit::Usage(format!(
                "{}: no such folder (expected a run, sweep, optimize or fit folder)",
                d.display()
            )));
        }
    }
    let dirs: Vec<&Path> = std::iter::once(args.dir.as_path())
        .chain(args.dir_b.as_deref())
        .collect();
    let file = args.out.unwrap_or_else(|| args.dir.join("report.html"));
    let bytes = flpec_report::write(&dirs, None, &file).map_err(exit_of)?;
    if !args.quiet {
        out(&format!(
            "report: {} ({:.2} MB)\n",
            file.display(),
            bytes as f64 / 1e6
        ))?;
    }
    Ok(Exit::Ok)
}

/// After `flpec run --report`: record the scenario in `DIR/scenario.toml` and write
/// `DIR/report.html`; returns the report's path and size [bytes].
pub fn after_run(dir: &Path, provenance: &RunProvenance) -> Result<(PathBuf, usize), Exit> {
    let scenario = dir.join("scenario.toml");
    std::fs::write(&scenario, provenance.to_file_text())
        .map_err(|e| Exit::Failed(format!("{}: {e}", scenario.display())))?;
    let file = dir.join("report.html");
    let bytes = flpec_report::write(&[dir], Some(provenance), &file).map_err(exit_of)?;
    Ok((file, bytes))
}
