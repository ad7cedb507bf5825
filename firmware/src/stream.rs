//! The stream files, read and written exactly as the host's `flpec replay` does (the format of
//! `docs/INTERFACE.md`, streams): `samples.csv` in, `commands.csv` out.
//!
//! Reading follows the host's rules one by one, so that a stream the host accepts gives the
//! same samples here bit for bit, and one it rejects is rejected here: the header
//! `t_s,pc_pa,pe_pa,pp_pa,ps_pa`; then one sample per line, five comma-separated fields, each
//! trimmed of white space and read as an `f64` by `core`'s parser (the one the host uses:
//! correctly rounded, so both sides get the same bits), an empty field a missing reading (NaN);
//! a `\r` before the `\n` is dropped; one final `\n` ends the file, a blank line anywhere else is
//! a line of one field. Writing uses the host's number printer (`zmij`, shortest round trip; a
//! non-finite time is an empty field).

use flpec_control::{Commands, Sample};

use crate::host::{File, IoError};

/// The header of `samples.csv`.
pub const SAMPLES_HEADER: &str = "t_s,pc_pa,pe_pa,pp_pa,ps_pa";
/// The header of `commands.csv`.
pub const COMMANDS_HEADER: &str = "t_s,injector_open,exhaust_open,spark";
/// The longest line read \[bytes\], `\n` excluded (a sample line of five 17-digit numbers in
/// exponent form is about 120 bytes).
pub const MAX_LINE_BYTES: usize = 1024;

/// The columns of `samples.csv`, in order.
const FIELDS: [&str; 5] = ["t_s", "pc_pa", "pe_pa", "pp_pa", "ps_pa"];

/// Why a stream could not be read. The line is counted from 1 (the header).
#[derive(Clone, Copy, Debug)]
pub enum StreamError {
    /// The host failed a read.
    Io,
    /// The header is not `t_s,pc_pa,pe_pa,pp_pa,ps_pa`.
    Header,
    /// A line is longer than [`MAX_LINE_BYTES`].
    TooLong { line: usize },
    /// A line is not UTF-8.
    NotText { line: usize },
    /// A field is not a number: its column and its first 40 bytes.
    NotANumber {
        line: usize,
        field: usize,
        text: [u8; 40],
        len: usize,
    },
    /// A line has `count` fields, not 5.
    FieldCount { line: usize, count: usize },
}

/// Reads `samples.csv` line by line from a host file through a 4 KiB buffer.
pub struct SampleReader {
    file: File,
    buf: [u8; 4096],
    start: usize,
    end: usize,
    eof: bool,
    /// The number of the last line read (1: the header).
    line: usize,
    line_buf: [u8; MAX_LINE_BYTES],
}

impl SampleReader {
    /// Opens the stream and checks its header.
    pub fn new(file: File) -> Result<SampleReader, StreamError> {
        let mut reader = SampleReader {
            file,
            buf: [0; 4096],
            start: 0,
            end: 0,
            eof: false,
            line: 0,
            line_buf: [0; MAX_LINE_BYTES],
        };
        // The first segment is the header even if empty (an empty file has the header '').
        let len = match reader.next_line()? {
            Some(len) => len,
            None => 0,
        };
        if &reader.line_buf[..len] != SAMPLES_HEADER.as_bytes() {
            return Err(StreamError::Header);
        }
        Ok(reader)
    }

    /// Copies the next line (without `\n` and a `\r` before it) into `line_buf`; its length,
    /// or `None` at the end of the stream.
    fn next_line(&mut self) -> Result<Option<usize>, StreamError> {
        let mut len = 0;
        loop {
            if self.start == self.end && !self.eof {
                let n = self
                    .file
                    .read(&mut self.buf)
                    .map_err(|IoError| StreamError::Io)?;
                self.start = 0;
                self.end = n;
                self.eof = n == 0;
            }
            if self.start == self.end {
                // End of file: what follows the last '\n' is a line if it is not empty, or if
                // it is the header (a file without any '\n').
                if len == 0 && self.line > 0 {
                    return Ok(None);
                }
                self.line += 1;
                return Ok(Some(strip_cr(&self.line_buf[..len])));
            }
            let byte = self.buf[self.start];
            self.start += 1;
            if byte == b'\n' {
                self.line += 1;
                return Ok(Some(strip_cr(&self.line_buf[..len])));
            }
            if len == MAX_LINE_BYTES {
                return Err(StreamError::TooLong {
                    line: self.line + 1,
                });
            }
            self.line_buf[len] = byte;
            len += 1;
        }
    }

    /// The next sample, or `None` at the end of the stream.
    pub fn next_sample(&mut self) -> Result<Option<Sample>, StreamError> {
        let Some(len) = self.next_line()? else {
            return Ok(None);
        };
        let line = self.line;
        let text = core::str::from_utf8(&self.line_buf[..len])
            .map_err(|_| StreamError::NotText { line })?;
        parse_sample(line, text).map(Some)
    }
}

/// The length of `line` without one trailing `\r`.
fn strip_cr(line: &[u8]) -> usize {
    match line.last() {
        Some(b'\r') => line.len() - 1,
        _ => line.len(),
    }
}

/// One sample line (the host's rules: fields past the fifth are counted, not read).
fn parse_sample(line: usize, text: &str) -> Result<Sample, StreamError> {
    let mut v = [f64::NAN; 5];
    let mut count = 0;
    for (k, field) in text.split(',').enumerate() {
        count += 1;
        if k >= FIELDS.len() {
            continue;
        }
        let field = field.trim();
        if !field.is_empty() {
            v[k] = field.parse::<f64>().map_err(|_| {
                let mut text = [0u8; 40];
                // The first 40 bytes, cut back to a whole character.
                let mut len = field.len().min(40);
                while !field.is_char_boundary(len) {
                    len -= 1;
                }
                text[..len].copy_from_slice(&field.as_bytes()[..len]);
                StreamError::NotANumber {
                    line,
                    field: k,
                    text,
                    len,
                }
            })?;
        }
    }
    if count != FIELDS.len() {
        return Err(StreamError::FieldCount { line, count });
    }
    Ok(Sample {
        t_s: v[0],
        pc_pa: v[1],
        pe_pa: v[2],
        pp_pa: v[3],
        ps_pa: v[4],
    })
}

/// The name of field `k` of a sample line.
pub fn field_name(k: usize) -> &'static str {
    FIELDS.get(k).copied().unwrap_or("?")
}

/// Formats `commands.csv` lines.
pub struct CommandFormat {
    number: zmij::Buffer,
    line: [u8; 48],
}

impl CommandFormat {
    /// A formatter with empty buffers.
    pub fn new() -> CommandFormat {
        CommandFormat {
            number: zmij::Buffer::new(),
            line: [0; 48],
        }
    }

    /// The line of the commands `c` returned for the sample at `t_s` \[s\], with its `\n`.
    pub fn line(&mut self, t_s: f64, c: &Commands) -> &[u8] {
        let mut len = 0;
        if t_s.is_finite() {
            let digits = self.number.format_finite(t_s).as_bytes();
            // zmij writes at most 24 bytes for an f64.
            self.line[..digits.len()].copy_from_slice(digits);
            len = digits.len();
        }
        for on in [c.injector_open, c.exhaust_open, c.spark] {
            self.line[len] = b',';
            self.line[len + 1] = if on { b'1' } else { b'0' };
            len += 2;
        }
        self.line[len] = b'\n';
        &self.line[..len + 1]
    }
}
