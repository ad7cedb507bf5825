//! The command-line grammar of a study: `--vary KEY=LO:HI[:log]` flags spelled into the same
//! words as a study file's `[[vary]]` entries ([`Vary`], read by the one parser
//! [`Vary::variable`]), what the other flags add to a study file ([`Overrides`]), and a study
//! from flags alone ([`Study::from_flags`]).

use super::study::{SensorSeed, Study};
use super::variable::Variable;
use super::vary::Vary;
use crate::design::Design;
use crate::error::StudyError;

impl Vary {
    /// Spell a `--vary` flag's value: `KEY=LO:HI`, `KEY=LO:HI:log` (or `:linear`, `:int`),
    /// `KEY=normal:MEAN:STD`, `KEY=lognormal:MEDIAN:SIGMA_LOG`, `KEY=VALUE`, and for a list
    /// of spark indices `faults.misfire_sparks=misfire:P` or `misfire:PLO:PHI[:SPARKS]`.
    /// The error says what is wrong with the spelling (the caller names the flag).
    pub fn from_flag(flag: &str) -> Result<Vary, String> {
        let (key, spec) = flag
            .split_once('=')
            .ok_or("expected KEY=LO:HI[:log], e.g. piston.mass_kg=0.3:1.2")?;
        let parts: Vec<&str> = spec.split(':').map(str::trim).collect();
        let num = |s: &str| -> Result<f64, String> {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("`{s}` is not a finite number"))
        };
        let range = |lo: &str, hi: &str| -> Result<Option<Vec<f64>>, String> {
            Ok(Some(vec![num(lo)?, num(hi)?]))
        };
        let mut vary = Vary {
            key: key.trim().to_string(),
            ..Vary::default()
        };
        match parts.as_slice() {
            ["misfire", rest @ ..] => {
                let (probability, sparks) = match rest {
                    [p] => (toml::Value::Float(num(p)?), None),
                    [lo, hi] => (
                        toml::Value::Array(vec![
                            toml::Value::Float(num(lo)?),
                            toml::Value::Float(num(hi)?),
                        ]),
                        None,
                    ),
                    [lo, hi, n] => (
                        toml::Value::Array(vec![
                            toml::Value::Float(num(lo)?),
                            toml::Value::Float(num(hi)?),
                        ]),
                        Some(
                            n.parse::<u32>()
                                .map_err(|_| format!("`{n}` is not a spark count"))?,
                        ),
                    ),
                    _ => return Err("expected misfire:P or misfire:LO:HI[:SPARKS]".into()),
                };
                vary.misfire_probability = Some(probability);
                vary.sparks = sparks;
            }
            ["normal", m, s] => {
                vary.distribution = Some("normal".into());
                vary.mean = Some(num(m)?);
                vary.std = Some(num(s)?);
            }
            ["lognormal", m, s] => {
                vary.distribution = Some("lognormal".into());
                vary.median = Some(num(m)?);
                vary.sigma_log = Some(num(s)?);
            }
            [v] => vary.value = Some(num(v)?),
            [lo, hi] => vary.range = range(lo, hi)?,
            [lo, hi, scale] => {
                vary.range = range(lo, hi)?;
                match *scale {
                    "log" => vary.scale = Some("log".into()),
                    "lin" | "linear" => {}
                    "int" | "integer" => vary.integer = true,
                    other => return Err(format!("unknown scale `{other}` (log, linear, int)")),
                }
            }
            _ => return Err(
                "expected KEY=LO:HI[:log], KEY=normal:MEAN:STD or KEY=lognormal:MEDIAN:SIGMA_LOG"
                    .into(),
            ),
        }
        Ok(vary)
    }
}

impl Variable {
    /// Parse and check a `--vary` flag (see [`Vary::from_flag`] for the spellings); the error
    /// names the flag.
    pub fn from_flag(flag: &str) -> Result<Variable, StudyError> {
        Vary::from_flag(flag)
            .and_then(|v| v.variable())
            .map_err(|why| StudyError::bad(format!("--vary {flag}: {why}")))
    }
}

/// What the command line adds to (or, for the scenario, design and seed, puts in place of)
/// a study file.
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    /// Base scenario (replaces the file's).
    pub scenario: Option<String>,
    /// `--set`s, after the file's.
    pub sets: Vec<String>,
    /// `--vary` flags, after the file's keys.
    pub varies: Vec<String>,
    /// `--design` (replaces the file's).
    pub design: Option<String>,
    /// `--seed` (replaces the file's).
    pub seed: Option<u64>,
    /// `--sensitivity`.
    pub sensitivity: bool,
    /// `--constraint`s, after the file's.
    pub constraints: Vec<String>,
    /// `--metric`s to plot, after the file's.
    pub metrics: Vec<String>,
}

impl Study {
    /// A study from command-line flags: base scenario, `--set`s, `--vary`s, `--design`, seed.
    pub fn from_flags(
        scenario: &str,
        sets: &[flpec_sim::scenario::Override],
        varies: &[String],
        design: &str,
        seed: u64,
    ) -> Result<Study, StudyError> {
        let variables = varies
            .iter()
            .map(|f| Variable::from_flag(f))
            .collect::<Result<Vec<_>, _>>()?;
        let design = Design::parse(design)
            .map_err(|e| StudyError::bad(format!("--design {design}: {e}")))?;
        let study = Study {
            scenario: scenario.to_string(),
            sets: sets.to_vec(),
            sensor_seed: SensorSeed::default_for(&design),
            variables,
            design,
            seed,
            sensitivity: false,
            constraints: Vec::new(),
            plot_metrics: Vec::new(),
        };
        study.check()?;
        Ok(study)
    }
}
