//! `trace.csv`, written on a thread of its own.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use super::create;
use crate::run::{Observer, RunEvent};
use crate::summary::Summary;

/// Writes `trace.csv`: `t_s` then one column per quantity, units in the headers. Numbers are
/// written with the shortest representation that round-trips (zmij), so equal runs give
/// byte-identical files. A sensor sample that is missing (`pp_sensor_pa` during a
/// `[faults]` dropout) is an empty field; no other value can be missing.
///
/// Formatting and writing run on a thread of their own, fed in batches of rows, so that on a
/// machine with two cores the trace costs the simulation almost nothing; the rows arrive in
/// order through one channel, so the file is the same as a sequential writer's.
pub struct TraceCsv {
    path: PathBuf,
    file: Option<BufWriter<File>>,
    width: usize,
    batch: Vec<f64>,
    sender: Option<std::sync::mpsc::SyncSender<Vec<f64>>>,
    writer: Option<std::thread::JoinHandle<io::Result<()>>>,
}

/// Rows per batch handed to the writer thread.
const TRACE_BATCH_ROWS: usize = 256;

impl TraceCsv {
    /// Create `path` fresh (the writer thread starts with the header): an existing file is
    /// removed first, since truncating a 3 MB trace in place costs 4-8 ms on this machine's
    /// filesystem against 0.1-0.2 ms for removing it. (A removal that fails is left to the
    /// creation to report.)
    pub fn create(path: &Path) -> io::Result<Self> {
        let _ = std::fs::remove_file(path);
        Ok(TraceCsv {
            path: path.to_path_buf(),
            file: Some(create(path)?),
            width: 0,
            batch: Vec::new(),
            sender: None,
            writer: None,
        })
    }

    fn send(&mut self, batch: Vec<f64>) -> io::Result<()> {
        match self.sender.as_ref().map(|s| s.send(batch)) {
            Some(Ok(())) => Ok(()),
            // The thread has stopped: its own error is returned by `finish`.
            _ => self.join(),
        }
    }

    fn join(&mut self) -> io::Result<()> {
        drop(self.sender.take());
        match self.writer.take() {
            Some(w) => match w.join() {
                Ok(result) => result
                    .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", self.path.display()))),
                Err(_) => Err(io::Error::other(format!(
                    "{}: the trace writer panicked",
                    self.path.display()
                ))),
            },
            None => Ok(()),
        }
    }
}

/// The writer thread: batches of rows, `width` values each, formatted and written in order.
fn write_trace(
    mut out: BufWriter<File>,
    width: usize,
    receiver: std::sync::mpsc::Receiver<Vec<f64>>,
) -> io::Result<()> {
    let mut number = crate::text::ShortestWriter::default();
    let mut line = String::with_capacity(1 << 12);
    for batch in receiver {
        for row in batch.chunks(width.max(1)) {
            line.clear();
            for (i, v) in row.iter().enumerate() {
                if i > 0 {
                    line.push(',');
                }
                // Only a missing sensor sample is not finite (the run loop refuses any other
                // non-finite value): it is an empty field.
                number.push(&mut line, *v);
            }
            line.push('\n');
            out.write_all(line.as_bytes())?;
        }
    }
    out.flush()
}

impl TraceCsv {
    fn start(&mut self, columns: &[String]) -> io::Result<()> {
        let mut file = self
            .file
            .take()
            .ok_or_else(|| io::Error::other("trace.csv started twice"))?;
        writeln!(file, "{}", columns.join(","))?;
        self.width = columns.len();
        self.batch.reserve(self.width * TRACE_BATCH_ROWS);
        let (sender, receiver) = std::sync::mpsc::sync_channel::<Vec<f64>>(16);
        let width = self.width;
        self.writer = Some(std::thread::spawn(move || {
            write_trace(file, width, receiver)
        }));
        self.sender = Some(sender);
        Ok(())
    }
    fn row(&mut self, values: &[f64]) -> io::Result<()> {
        self.batch.extend_from_slice(values);
        if self.batch.len() >= self.width * TRACE_BATCH_ROWS {
            let full = std::mem::replace(
                &mut self.batch,
                Vec::with_capacity(self.width * TRACE_BATCH_ROWS),
            );
            self.send(full)?;
        }
        Ok(())
    }
}

impl Observer for TraceCsv {
    fn on_event(&mut self, event: &RunEvent<'_>) -> io::Result<()> {
        match event {
            RunEvent::Start { columns } => self.start(columns),
            RunEvent::Row { values } => self.row(values),
            _ => Ok(()),
        }
    }
    fn finish(&mut self, _summary: &Summary) -> io::Result<()> {
        if !self.batch.is_empty() {
            let rest = std::mem::take(&mut self.batch);
            self.send(rest)?;
        }
        self.join()
    }
}
