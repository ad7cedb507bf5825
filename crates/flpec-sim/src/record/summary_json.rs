//! `summary.json`.

use std::io::{self, Write};
use std::path::{Path, PathBuf};

use super::create;
use crate::run::Observer;
use crate::summary::Summary;

/// Writes `summary.json` at the end.
pub struct SummaryJson {
    path: PathBuf,
}

impl SummaryJson {
    /// To be written at `path`.
    pub fn new(path: &Path) -> Self {
        SummaryJson {
            path: path.to_path_buf(),
        }
    }
}

impl Observer for SummaryJson {
    fn finish(&mut self, summary: &Summary) -> io::Result<()> {
        let mut out = create(&self.path)?;
        serde_json::to_writer_pretty(&mut out, summary).map_err(io::Error::other)?;
        writeln!(out)?;
        out.flush()
    }
}
