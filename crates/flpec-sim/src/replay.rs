//! Replaying a controller over a recorded (or synthetic) sample stream, without a plant: the
//! library behind `flpec replay`, and the host reference the C interface and the firmware are
//! checked against.
//!
//! A stream is `samples.csv` as [`crate::record::StreamsCsv`] writes it; the output is
//! `commands.csv`'s format. Because the controller is built from a scenario exactly as the run
//! loop builds it ([`crate::run::controller_for`]), replaying a run's own `samples.csv` with
//! that run's scenario gives its `commands.csv` byte for byte.
//!
//! ```
//! use flpec_sim::replay::{parse_samples, replay, replay_scenario, ReplayController};
//! let text = "t_s,pc_pa,pe_pa,pp_pa,ps_pa\n0,101325,101325,101325,\n0.0001,101325,101325,,\n";
//! let samples = parse_samples("demo.csv", text).unwrap();
//! let scenario = replay_scenario(ReplayController::Iterative, None, &[]).unwrap();
//! let mut controller = flpec_sim::run::controller_for(&scenario).unwrap();
//! let mut out = Vec::new();
//! replay(controller.as_mut(), &samples, &mut out).unwrap();
//! let out = String::from_utf8(out).unwrap();
//! assert_eq!(out, "t_s,injector_open,exhaust_open,spark\n0,1,0,0\n0.0001,1,0,0\n");
//! ```

use std::io::{self, Write};
use std::path::Path;

use flpec_control::{Controller, Sample};

use crate::record::{StreamFormat, COMMANDS_HEADER, SAMPLES_HEADER};
use crate::scenario::{Scenario, ScenarioError};

/// A stream that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum StreamError {
    /// The file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        source: io::Error,
    },
    /// A line is not a sample.
    #[error("{path}:{line}: {reason}")]
    Malformed {
        /// The file.
        path: String,
        /// The line, from 1 (the header).
        line: usize,
        /// What is wrong, with what was expected.
        reason: String,
    },
}

/// The columns of `samples.csv`, in order.
const FIELDS: [&str; 5] = ["t_s", "pc_pa", "pe_pa", "pp_pa", "ps_pa"];

/// Reads a sample stream file ([`parse_samples`]).
pub fn read_samples(path: &Path) -> Result<Vec<Sample>, StreamError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| StreamError::Io {
        path: name.clone(),
        source,
    })?;
    parse_samples(&name, &text)
}

/// Parses a sample stream: the header `t_s,pc_pa,pe_pa,pp_pa,ps_pa`, then one sample per line,
/// five fields, each a number (as Rust reads an `f64`: `1e5`, `-0.5`, `NaN`, `inf`) or empty
/// for a missing reading (NaN). A `\r` before the `\n` is accepted; a blank line is not, except
/// at the very end. `path` names the stream in errors.
pub fn parse_samples(path: &str, text: &str) -> Result<Vec<Sample>, StreamError> {
    let bad = |line: usize, reason: String| StreamError::Malformed {
        path: path.to_string(),
        line,
        reason,
    };
    let body = text.strip_suffix('\n').unwrap_or(text);
    let mut lines = body.split('\n').map(|l| l.strip_suffix('\r').unwrap_or(l));
    let header = lines.next().unwrap_or_default();
    if header != SAMPLES_HEADER {
        return Err(bad(
            1,
            format!(
                "header is '{}', expected '{SAMPLES_HEADER}'",
                header.chars().take(80).collect::<String>()
            ),
        ));
    }
    let mut samples = Vec::new();
    for (i, line) in lines.enumerate() {
        let n = i + 2;
        let mut v = [f64::NAN; 5];
        let mut count = 0;
        for (k, field) in line.split(',').enumerate() {
            count += 1;
            if k >= FIELDS.len() {
                continue;
            }
            let field = field.trim();
            if !field.is_empty() {
                v[k] = field.parse::<f64>().map_err(|_| {
                    bad(
                        n,
                        format!(
                            "{} = '{}' is not a number (a number, or empty for a missing reading)",
                            FIELDS[k],
                            field.chars().take(40).collect::<String>()
                        ),
                    )
                })?;
            }
        }
        if count != FIELDS.len() {
            return Err(bad(
                n,
                format!("{count} fields, expected 5 ({SAMPLES_HEADER})"),
            ));
        }
        samples.push(Sample {
            t_s: v[0],
            pc_pa: v[1],
            pe_pa: v[2],
            pp_pa: v[3],
            ps_pa: v[4],
        });
    }
    Ok(samples)
}

/// The controllers a stream can be replayed with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReplayController {
    /// The paper's law (`[controller] type = "iterative"`); default scenario `closed-loop`.
    Iterative,
    /// The pulse-pause controller (`type = "on-demand"`); default scenario `air-supply`.
    OnDemand,
}

impl ReplayController {
    /// The scenario's `[controller] type` name.
    pub fn as_str(self) -> &'static str {
        match self {
            ReplayController::Iterative => "iterative",
            ReplayController::OnDemand => "on-demand",
        }
    }

    /// The built-in scenario whose settings are the default for this controller.
    pub fn default_scenario(self) -> &'static str {
        match self {
            ReplayController::Iterative => "closed-loop",
            ReplayController::OnDemand => "air-supply",
        }
    }
}

/// The scenario a replay takes its controller's settings from: `scenario` (a file or a
/// built-in name; default [`ReplayController::default_scenario`]) with `sets` applied in order
/// (`controller.KEY=VALUE`, or any other key the controller's settings derive from, such as
/// `sensors.sample_rate_hz`), and `controller.type` set to `controller` last.
pub fn replay_scenario(
    controller: ReplayController,
    scenario: Option<&str>,
    sets: &[String],
) -> Result<Scenario, ScenarioError> {
    let mut all = sets.to_vec();
    all.push(format!("controller.type={}", controller.as_str()));
    Scenario::load(scenario.unwrap_or(controller.default_scenario()), &all)
}

/// Steps `controller` on every sample in order and writes the command stream to `out`: the
/// header `t_s,injector_open,exhaust_open,spark`, then one line per sample.
pub fn replay(
    controller: &mut dyn Controller,
    samples: &[Sample],
    out: &mut dyn Write,
) -> io::Result<()> {
    let mut format = StreamFormat::default();
    writeln!(out, "{COMMANDS_HEADER}")?;
    for s in samples {
        let commands = controller.on_sample(s).commands;
        // Cycle records are not part of the stream; taking them keeps none queued.
        while controller.take_completed_cycle().is_some() {}
        out.write_all(format.commands_line(s.t_s, &commands).as_bytes())?;
    }
    out.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        parse_samples("s.csv", text).unwrap_err().to_string()
    }

    #[test]
    fn parses_numbers_and_missing_fields() {
        let s = parse_samples(
            "s.csv",
            "t_s,pc_pa,pe_pa,pp_pa,ps_pa\r\n0.5,1,-2e5,,NaN\r\n",
        )
        .unwrap();
        assert_eq!(s.len(), 1);
        assert_eq!((s[0].t_s, s[0].pc_pa, s[0].pe_pa), (0.5, 1.0, -2e5));
        assert!(s[0].pp_pa.is_nan() && s[0].ps_pa.is_nan());
        assert!(parse_samples("s.csv", "t_s,pc_pa,pe_pa,pp_pa,ps_pa")
            .unwrap()
            .is_empty());
    }

    #[test]
    fn malformed_streams_name_file_and_line() {
        assert_eq!(
            err("t,pc\n"),
            "s.csv:1: header is 't,pc', expected 't_s,pc_pa,pe_pa,pp_pa,ps_pa'"
        );
        assert_eq!(
            err("t_s,pc_pa,pe_pa,pp_pa,ps_pa\n0,1,2,3,4\n0,1,2,3\n"),
            "s.csv:3: 4 fields, expected 5 (t_s,pc_pa,pe_pa,pp_pa,ps_pa)"
        );
        assert_eq!(
            err("t_s,pc_pa,pe_pa,pp_pa,ps_pa\n0,1,x2,3,4\n"),
            "s.csv:2: pe_pa = 'x2' is not a number (a number, or empty for a missing reading)"
        );
        assert!(err("t_s,pc_pa,pe_pa,pp_pa,ps_pa\n\n0,1,2,3,4\n").starts_with("s.csv:2: 1 fields"));
        assert!(err("").starts_with("s.csv:1: header is ''"));
    }

    #[test]
    fn numbers_round_trip_bit_for_bit() {
        let mut f = StreamFormat::default();
        let values = [0.1 + 0.2, 1e-300, -653_000.0, 5e-324, 0.0001 * 3.0];
        let s = Sample {
            t_s: values[0],
            pc_pa: values[1],
            pe_pa: values[2],
            pp_pa: values[3],
            ps_pa: values[4],
        };
        let text = format!("{SAMPLES_HEADER}\n{}", f.sample_line(&s));
        let back = parse_samples("s.csv", &text).unwrap()[0];
        let got = [back.t_s, back.pc_pa, back.pe_pa, back.pp_pa, back.ps_pa];
        for (a, b) in values.iter().zip(got) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        let missing = Sample {
            pp_pa: f64::NAN,
            ps_pa: f64::INFINITY,
            ..s
        };
        assert!(f.sample_line(&missing).ends_with(",,\n"));
    }
}
