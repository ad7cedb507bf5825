//! Recorders: observers of the run loop. The run loop feeds them trace rows, discrete events,
//! progress and the final summary; they write files. Physics and the solver never call them.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::plots::Columns;
use crate::summary::Summary;

/// An observer of a run.
pub trait Recorder {
    /// The trace's column names (first `t_s`), before the first row.
    fn start(&mut self, _columns: &[String]) -> io::Result<()> {
        Ok(())
    }
    /// One trace row at an output instant (`values[0]` is `t_s`).
    fn row(&mut self, _values: &[f64]) -> io::Result<()> {
        Ok(())
    }
    /// A discrete event.
    fn event(&mut self, _t_s: f64, _event: &str, _detail: &str) -> io::Result<()> {
        Ok(())
    }
    /// Simulated time reached [s] (called after every step).
    fn progress(&mut self, _t_s: f64, _t_end_s: f64) {}
    /// The run is over (complete or not).
    fn finish(&mut self, _summary: &Summary) -> io::Result<()> {
        Ok(())
    }
}

fn create(path: &Path) -> io::Result<BufWriter<File>> {
    File::create(path)
        .map(|f| BufWriter::with_capacity(1 << 16, f))
        .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))
}

/// Writes `trace.csv`: `t_s` then one column per quantity, units in the headers. Numbers are
/// written with the shortest representation that round-trips (ryu), so equal runs give
/// byte-identical files.
pub struct TraceCsv {
    out: BufWriter<File>,
    line: String,
    number: ryu::Buffer,
}

impl TraceCsv {
    /// Create `path`.
    pub fn create(path: &Path) -> io::Result<Self> {
        Ok(TraceCsv { out: create(path)?, line: String::with_capacity(1024), number: ryu::Buffer::new() })
    }
}

impl Recorder for TraceCsv {
    fn start(&mut self, columns: &[String]) -> io::Result<()> {
        writeln!(self.out, "{}", columns.join(","))
    }
    fn row(&mut self, values: &[f64]) -> io::Result<()> {
        self.line.clear();
        for (i, v) in values.iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            self.line.push_str(if v.is_finite() { self.number.format_finite(*v) } else { "nan" });
        }
        self.line.push('\n');
        self.out.write_all(self.line.as_bytes())
    }
    fn finish(&mut self, _summary: &Summary) -> io::Result<()> {
        self.out.flush()
    }
}

/// Writes `events.csv`: `t_s,event,detail`.
pub struct EventsCsv {
    out: BufWriter<File>,
}

impl EventsCsv {
    /// Create `path` and write the header.
    pub fn create(path: &Path) -> io::Result<Self> {
        let mut out = create(path)?;
        writeln!(out, "t_s,event,detail")?;
        Ok(EventsCsv { out })
    }
}

impl Recorder for EventsCsv {
    fn event(&mut self, t_s: f64, event: &str, detail: &str) -> io::Result<()> {
        let detail = detail.replace('"', "'");
        writeln!(self.out, "{t_s:.9},{event},\"{detail}\"")
    }
    fn finish(&mut self, _summary: &Summary) -> io::Result<()> {
        self.out.flush()
    }
}

/// Keeps the trace and the events in memory (for plots and tests).
#[derive(Default)]
pub struct Memory {
    /// The trace.
    pub trace: Columns,
    /// The events: `(t_s, event, detail)`.
    pub events: Vec<(f64, String, String)>,
}

impl Recorder for Memory {
    fn start(&mut self, columns: &[String]) -> io::Result<()> {
        self.trace = Columns { names: columns.to_vec(), data: vec![Vec::new(); columns.len()] };
        Ok(())
    }
    fn row(&mut self, values: &[f64]) -> io::Result<()> {
        for (c, v) in self.trace.data.iter_mut().zip(values) {
            c.push(*v);
        }
        Ok(())
    }
    fn event(&mut self, t_s: f64, event: &str, detail: &str) -> io::Result<()> {
        self.events.push((t_s, event.to_string(), detail.to_string()));
        Ok(())
    }
}

/// Writes `summary.json` at the end.
pub struct SummaryJson {
    path: PathBuf,
}

impl SummaryJson {
    /// To be written at `path`.
    pub fn new(path: &Path) -> Self {
        SummaryJson { path: path.to_path_buf() }
    }
}

impl Recorder for SummaryJson {
    fn finish(&mut self, summary: &Summary) -> io::Result<()> {
        let mut out = create(&self.path)?;
        serde_json::to_writer_pretty(&mut out, summary).map_err(io::Error::other)?;
        writeln!(out)?;
        out.flush()
    }
}
