//! Replaying a controller over a recorded (or synthetic) sample stream, without a plant: the
//! library behind `flpec replay`, and the host reference the C interface and the firmware are
//! checked against.
//!
//! A stream is `samples.csv` as [`crate::record::StreamsCsv`] writes it; the output is
//! `commands.csv`'s format. Because the controller's settings come from a scenario exactly as
//! the run loop takes them ([`Scenario::controller_settings`](crate::Scenario::controller_settings), the same fields as
//! [`crate::run::controller_for`]), replaying a run's own `samples.csv` with that run's
//! scenario gives its `commands.csv` byte for byte.
//!
//! ```
//! use flpec_control::ControllerKind;
//! use flpec_sim::replay::{parse_samples, replay, replay_settings};
//! let text = "t_s,pc_pa,pe_pa,pp_pa,ps_pa\n0,101325,101325,101325,\n1e-4,101325,101325,,\n";
//! let samples = parse_samples("demo.csv", text).unwrap();
//! let sets = ["controller.initial_injection_s=0.03".to_string()];
//! let settings = replay_settings(ControllerKind::Iterative, None, &sets).unwrap();
//! let mut controller = settings.controller().unwrap();
//! let mut out = Vec::new();
//! replay(&mut controller, &samples, &mut out).unwrap();
//! let out = String::from_utf8(out).unwrap();
//! // Numbers in zmij's shortest round-trip form: `0.0`, `0.0001`.
//! assert_eq!(out, "t_s,injector_open,exhaust_open,spark\n0.0,1,0,0\n0.0001,1,0,0\n");
//! ```

use std::io::{self, Write};
use std::path::Path;

use flpec_control::{Controller, Sample, SetError, Settings, SupplyPressureSource};

pub use flpec_control::ControllerKind;

use crate::record::{StreamFormat, COMMANDS_HEADER, SAMPLES_HEADER};
use crate::scenario::{Override, ScenarioBase, ScenarioError};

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
                            "column {} ({}): '{}' is not a number; expected a number, or \
                             nothing for a missing reading",
                            k + 1,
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

/// The built-in scenario whose settings a replay of `kind` takes by default: `closed-loop` for
/// the iterative controller, `air-supply` for the on-demand one.
pub fn default_scenario(kind: ControllerKind) -> &'static str {
    match kind {
        ControllerKind::Iterative => "closed-loop",
        ControllerKind::OnDemand => "air-supply",
    }
}

/// Settings a replay cannot take.
#[derive(Debug, thiserror::Error)]
pub enum SettingsError {
    /// The scenario does not load (or a non-controller `--set` is refused).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// `controller.KEY=VALUE` with a VALUE that is not a number.
    #[error("--set {key}={value}: the value is not a number")]
    NotANumber {
        /// The key, as given.
        key: String,
        /// The value, as given.
        value: String,
    },
    /// `--set controller.type=...`: the controller is chosen by the replay itself.
    #[error("--set controller.type: choose the controller with --controller")]
    Type,
    /// The controller refused the setting.
    #[error("--set {key}: {source}")]
    Refused {
        /// The key, as given.
        key: String,
        /// Why (boxed: a `SetError` carries a whole `ConfigError`).
        source: Box<SetError>,
    },
}

/// The settings a replay runs `kind` with: those `scenario` (a file or a built-in name;
/// default [`default_scenario`]) gives that controller, exactly as a run builds it, then each
/// `controller.KEY=VALUE` of `sets` in order through the by-name setter
/// ([`Settings::set`], the one the C interface and the firmware call; for
/// `supply_pressure_source` the names `fixed` and `sensor` are taken too). Any other key of
/// `sets` (say `sensors.sample_rate_hz`) is a scenario override, applied when it loads.
pub fn replay_settings(
    kind: ControllerKind,
    scenario: Option<&str>,
    sets: &[String],
) -> Result<Settings, SettingsError> {
    let (by_name, overrides): (Vec<&String>, Vec<&String>) =
        sets.iter().partition(|s| s.starts_with("controller."));
    let base = ScenarioBase::read(scenario.unwrap_or(default_scenario(kind)))?;
    let mut overrides = Override::parse_all(&overrides)?;
    overrides.push(Override::new("controller.type", kind.as_str()));
    let scenario = base.at(&overrides)?;
    let mut settings = scenario.controller_settings(kind);
    for set in by_name {
        let (key, value) = set.split_once('=').unwrap_or((set, ""));
        let name = &key["controller.".len()..];
        if name == "type" {
            return Err(SettingsError::Type);
        }
        let number = match (name, value.trim()) {
            ("supply_pressure_source", v) if SupplyPressureSource::from_name(v).is_some() => {
                f64::from(SupplyPressureSource::from_name(v) == Some(SupplyPressureSource::Sensor))
            }
            (_, v) => v.parse::<f64>().map_err(|_| SettingsError::NotANumber {
                key: key.to_string(),
                value: value.to_string(),
            })?,
        };
        settings
            .set(name, number)
            .map_err(|source| SettingsError::Refused {
                key: key.to_string(),
                source: Box::new(source),
            })?;
    }
    Ok(settings)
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
            "s.csv:2: column 3 (pe_pa): 'x2' is not a number; expected a number, or nothing \
             for a missing reading"
        );
        assert!(err("t_s,pc_pa,pe_pa,pp_pa,ps_pa\n\n0,1,2,3,4\n").starts_with("s.csv:2: 1 fields"));
        assert!(err("").starts_with("s.csv:1: header is ''"));
    }

    #[test]
    fn by_name_sets_give_the_settings_scenario_overrides_give() {
        for (kind, sets) in [
            (
                ControllerKind::Iterative,
                vec![
                    "controller.small_gain_s_per_pa=4e-8",
                    "controller.exhaust_duration_s=0.01",
                    "controller.detection_hysteresis_pa=3000",
                ],
            ),
            (
                ControllerKind::OnDemand,
                vec!["controller.band_pa=25000", "controller.max_resparks=1"],
            ),
        ] {
            let sets: Vec<String> = sets.into_iter().map(String::from).collect();
            let by_name = replay_settings(kind, None, &sets).unwrap();
            let mut overrides = Override::parse_all(&sets).unwrap();
            overrides.push(Override::new("controller.type", kind.as_str()));
            let scenario = ScenarioBase::read(default_scenario(kind))
                .unwrap()
                .at(&overrides)
                .unwrap();
            assert_eq!(by_name, scenario.controller_settings(kind));
            assert_ne!(by_name, replay_settings(kind, None, &[]).unwrap());
        }
    }

    #[test]
    fn refused_settings_name_the_key() {
        let e = |sets: &[&str]| {
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            replay_settings(ControllerKind::Iterative, None, &sets)
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            e(&["controller.timeout_s=abc"]),
            "--set controller.timeout_s=abc: the value is not a number"
        );
        assert!(e(&["controller.timeout_s=20"]).starts_with(
            "--set controller.timeout_s: iterative controller setting timeout_s = 20 is out of \
             range: allowed [10 sample_period_s, 10] s"
        ));
        assert!(e(&["controller.band_pa=1"])
            .starts_with("--set controller.band_pa: not a setting of the iterative controller"));
        assert_eq!(
            e(&["controller.type=schedule"]),
            "--set controller.type: choose the controller with --controller"
        );
        let sensor = replay_settings(
            ControllerKind::Iterative,
            None,
            &["controller.supply_pressure_source=sensor".to_string()],
        )
        .unwrap();
        assert!(matches!(
            sensor,
            Settings::Iterative {
                supply_pressure_source: SupplyPressureSource::Sensor,
                ..
            }
        ));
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
