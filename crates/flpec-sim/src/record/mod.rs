//! Recorders: observers of the run's stream that write files or keep what they saw. Physics
//! and the solver never call them.

mod columns;
mod events;
mod memory;
mod streams;
mod summary_json;
mod trace;

pub use columns::Columns;
pub use events::{event_line, EventsCsv};
pub use memory::Memory;
pub use streams::{StreamFormat, StreamsCsv, COMMANDS_HEADER, SAMPLES_HEADER};
pub use summary_json::SummaryJson;
pub use trace::TraceCsv;

use std::fs::File;
use std::io::{self, BufWriter};
use std::path::Path;

fn create(path: &Path) -> io::Result<BufWriter<File>> {
    File::create(path)
        .map(|f| BufWriter::with_capacity(1 << 16, f))
        .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))
}
