//! Keeps a run's trace and events in memory.

use std::io;

use super::{event_line, Columns};
use crate::run::{Observer, RunEvent};

/// Keeps the trace and the events in memory (for plots and tests).
#[derive(Default)]
pub struct Memory {
    /// The trace.
    pub trace: Columns,
    /// The events: `(t_s, event, detail)`.
    pub events: Vec<(f64, String, String)>,
}

impl Observer for Memory {
    fn on_event(&mut self, event: &RunEvent<'_>) -> io::Result<()> {
        match event {
            RunEvent::Start { columns } => {
                self.trace = Columns {
                    names: columns.to_vec(),
                    data: vec![Vec::new(); columns.len()],
                };
            }
            RunEvent::Row { values } => {
                for (c, v) in self.trace.data.iter_mut().zip(values.iter()) {
                    c.push(*v);
                }
            }
            _ => self.events.extend(event_line(event)),
        }
        Ok(())
    }
}
