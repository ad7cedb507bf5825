//! One self-contained, interactive HTML report of an flpec output folder.
//!
//! [`detect`] tells from the files in a folder what wrote it: `flpec run` (a [`FolderKind::Run`]:
//! `trace.csv`, `events.csv`, `summary.json`), `flpec sweep` ([`FolderKind::Study`]:
//! `results.csv`, `study.json`), `flpec optimize` ([`FolderKind::Optimize`]: `history.csv`,
//! `optimize.json`) or `flpec fit` ([`FolderKind::Fit`]: `fit.json`, `fitted.toml`).
//! [`render`] reads one folder (or two run folders, overlaid) and returns one HTML document
//! that holds everything it needs: the vendored uPlot script and styles, the report's own
//! script and styles (`assets/`), and the data as JSON, the trace's columns as little-endian
//! binary (time as 64-bit, the other columns as 32-bit floats: 7 significant digits),
//! byte-shuffled and zlib-compressed in base64 (the page inflates them with the browser's
//! `DecompressionStream`). The page draws every written sample when zoomed in and a
//! min/max decimation per pixel column when zoomed out. It names no external URL and opens
//! from `file://` with no network.
//!
//! ```no_run
//! use std::path::Path;
//! let html = flpec_report::render(&[Path::new("out/closed-loop")], None).unwrap();
//! std::fs::write("out/closed-loop/report.html", html).unwrap();
//! ```
#![warn(missing_docs)]

mod error;
mod fit;
mod html;
mod run;
mod study;
mod table;

use std::path::{Path, PathBuf};

use serde_json::{json, Value};

pub use error::ReportError;
pub use run::RunProvenance;

/// What wrote a folder, from the files in it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FolderKind {
    /// `flpec run`: `summary.json` and/or `trace.csv`.
    Run,
    /// `flpec sweep`: `results.csv` and `study.json`.
    Study,
    /// `flpec optimize`: `optimize.json` and `history.csv`.
    Optimize,
    /// `flpec fit`: `fit.json`.
    Fit,
}

impl FolderKind {
    /// A word for messages.
    pub fn word(self) -> &'static str {
        match self {
            FolderKind::Run => "run",
            FolderKind::Study => "study",
            FolderKind::Optimize => "optimize",
            FolderKind::Fit => "fit",
        }
    }
}

/// The kind of folder `dir` is, or [`ReportError::NotAReport`] naming what it holds.
pub fn detect(dir: &Path) -> Result<FolderKind, ReportError> {
    let entries = std::fs::read_dir(dir).map_err(|e| ReportError::io(dir, e))?;
    let has = |name: &str| dir.join(name).is_file();
    if has("fit.json") {
        return Ok(FolderKind::Fit);
    }
    if has("optimize.json") && has("history.csv") {
        return Ok(FolderKind::Optimize);
    }
    if has("results.csv") && has("study.json") {
        return Ok(FolderKind::Study);
    }
    if has("summary.json") || has("trace.csv") {
        return Ok(FolderKind::Run);
    }
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let found = if names.is_empty() {
        "an empty folder".to_string()
    } else {
        const SHOWN: usize = 8;
        let more = names.len().saturating_sub(SHOWN);
        let mut list = names.into_iter().take(SHOWN).collect::<Vec<_>>().join(", ");
        if more > 0 {
            list.push_str(&format!(" and {more} more"));
        }
        list
    };
    Err(ReportError::NotAReport {
        dir: dir.to_path_buf(),
        found,
    })
}

/// The report of `dirs` as one HTML document: one folder of any kind, or two run folders
/// overlaid (the first drawn solid, the second dashed). `provenance` is the scenario and the
/// overrides of the first run when the caller has them in hand (`flpec run --report`);
/// without it a run's `scenario.toml`, if present, is shown.
pub fn render(dirs: &[&Path], provenance: Option<&RunProvenance>) -> Result<String, ReportError> {
    let data = collect(dirs, provenance)?;
    Ok(html::document(&data))
}

/// The report's data, as the page's script reads it (exposed for tests).
pub fn collect(dirs: &[&Path], provenance: Option<&RunProvenance>) -> Result<Value, ReportError> {
    let kinds = dirs
        .iter()
        .map(|d| detect(d))
        .collect::<Result<Vec<_>, _>>()?;
    let title_of = |d: &Path| d.display().to_string();
    match (dirs, kinds.as_slice()) {
        ([a], [FolderKind::Run]) => Ok(json!({
            "kind": "run",
            "title": title_of(a),
            "runs": [run::read(a, provenance)?],
        })),
        ([a, b], [FolderKind::Run, FolderKind::Run]) => Ok(json!({
            "kind": "run",
            "title": format!("{} vs {}", title_of(a), title_of(b)),
            "runs": [run::read(a, provenance)?, run::read(b, None)?],
        })),
        ([a], [k @ (FolderKind::Study | FolderKind::Optimize)]) => Ok(json!({
            "kind": "study",
            "title": title_of(a),
            "study": study::read(a, *k)?,
        })),
        ([a], [FolderKind::Fit]) => Ok(json!({
            "kind": "fit",
            "title": title_of(a),
            "fit": fit::read(a)?,
        })),
        ([a, b], [ka, kb]) => Err(ReportError::NotTwoRuns {
            a: a.to_path_buf(),
            b: b.to_path_buf(),
            kind_a: ka.word(),
            kind_b: kb.word(),
        }),
        _ => Err(ReportError::format(
            PathBuf::from("flpec report"),
            format!("expected one folder or two run folders, got {}", dirs.len()),
        )),
    }
}

/// Write the report of `dirs` to `out`; returns the bytes written.
pub fn write(
    dirs: &[&Path],
    provenance: Option<&RunProvenance>,
    out: &Path,
) -> Result<usize, ReportError> {
    let html = render(dirs, provenance)?;
    std::fs::write(out, &html).map_err(|e| ReportError::io(out, e))?;
    Ok(html.len())
}
