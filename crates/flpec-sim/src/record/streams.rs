//! The controller's streams: `samples.csv` (what it was handed at each sample) and
//! `commands.csv` (what it returned), and the one number printer and reader both sides of a
//! replay share.
//!
//! Format (the contract of `docs/STREAMS.md`):
//! - `samples.csv`: header `t_s,pc_pa,pe_pa,pp_pa,ps_pa`, one line per sample, the fields of
//!   [`flpec_control::Sample`];
//! - `commands.csv`: header `t_s,injector_open,exhaust_open,spark`, one line per sample, `t_s`
//!   copied from the sample, then `0`/`1`.
//!
//! A finite number is written in the shortest form that reads back to the same `f64` bit for
//! bit (zmij, as `trace.csv`); a non-finite one (a missing reading, NaN `ps_pa` without a
//! reservoir sensor) is an empty field. Lines end in `\n`.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use flpec_control::{Commands, Sample};

use super::create;
use crate::run::{Observer, RunEvent};
use crate::summary::Summary;

/// The header of `samples.csv`.
pub const SAMPLES_HEADER: &str = "t_s,pc_pa,pe_pa,pp_pa,ps_pa";
/// The header of `commands.csv`.
pub const COMMANDS_HEADER: &str = "t_s,injector_open,exhaust_open,spark";

/// Formats stream lines; holds the number buffer, so that a line costs no allocation.
#[derive(Default)]
pub struct StreamFormat {
    number: crate::text::ShortestWriter,
    line: String,
}

impl StreamFormat {
    fn push(&mut self, v: f64) {
        self.number.push(&mut self.line, v);
    }

    /// The `samples.csv` line of `s`, with its `\n`.
    pub fn sample_line(&mut self, s: &Sample) -> &str {
        self.line.clear();
        for (i, v) in [s.t_s, s.pc_pa, s.pe_pa, s.pp_pa, s.ps_pa]
            .into_iter()
            .enumerate()
        {
            if i > 0 {
                self.line.push(',');
            }
            self.push(v);
        }
        self.line.push('\n');
        &self.line
    }

    /// The `commands.csv` line of the commands `c` returned for the sample at `t_s` \[s\],
    /// with its `\n`.
    pub fn commands_line(&mut self, t_s: f64, c: &Commands) -> &str {
        self.line.clear();
        self.push(t_s);
        for on in [c.injector_open, c.exhaust_open, c.spark] {
            self.line.push_str(if on { ",1" } else { ",0" });
        }
        self.line.push('\n');
        &self.line
    }
}

/// Writes `samples.csv` and `commands.csv` into a run's folder (`flpec run --record-samples`),
/// from [`RunEvent::Decision`]. The files are created at [`RunEvent::Start`], after the run has
/// prepared its folder.
pub struct StreamsCsv {
    dir: PathBuf,
    files: Option<(BufWriter<File>, BufWriter<File>)>,
    format: StreamFormat,
}

impl StreamsCsv {
    /// To be written into `dir`.
    pub fn new(dir: &Path) -> Self {
        StreamsCsv {
            dir: dir.to_path_buf(),
            files: None,
            format: StreamFormat::default(),
        }
    }
}

impl Observer for StreamsCsv {
    fn on_event(&mut self, event: &RunEvent<'_>) -> io::Result<()> {
        match event {
            RunEvent::Start { .. } => {
                let mut samples = create(&self.dir.join("samples.csv"))?;
                let mut commands = create(&self.dir.join("commands.csv"))?;
                writeln!(samples, "{SAMPLES_HEADER}")?;
                writeln!(commands, "{COMMANDS_HEADER}")?;
                self.files = Some((samples, commands));
            }
            RunEvent::Decision { sensed, commands } => {
                if let Some((s, c)) = self.files.as_mut() {
                    s.write_all(self.format.sample_line(sensed).as_bytes())?;
                    c.write_all(self.format.commands_line(sensed.t_s, commands).as_bytes())?;
                }
            }
            _ => {}
        }
        Ok(())
    }

    fn finish(&mut self, _summary: &Summary) -> io::Result<()> {
        if let Some((s, c)) = self.files.as_mut() {
            s.flush()?;
            c.flush()?;
        }
        Ok(())
    }
}
