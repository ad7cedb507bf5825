//! The one parser of a varied key. Both grammars describe the same thing (a key, a
//! distribution or range with its scale, what the key receives), so both are read into the
//! same words, [`Vary`]: a study file's `[[vary]]` table deserialises into it directly, and a
//! `--vary KEY=LO:HI[:log]` flag is spelled into it ([`super::flag`]). [`Vary::variable`] then
//! chooses the distribution and checks it ([`Variable::checked`]), the same way for both.

use serde::Deserialize;

use super::distribution::Distribution;
use super::variable::{Draw, Variable, DEFAULT_SPARKS};

/// A varied key in words: a study file's `[[vary]]` entry, or a `--vary` flag spelled out.
/// Fields left out are `None` (or `false`).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vary {
    /// Dotted scenario key.
    pub key: String,
    /// `[LO, HI]` of a uniform or log-uniform range.
    pub range: Option<Vec<f64>>,
    /// A single value for every run.
    pub value: Option<f64>,
    /// `"linear"` (default) or `"log"`.
    pub scale: Option<String>,
    /// `uniform` (default), `loguniform`, `normal`, `lognormal`.
    pub distribution: Option<String>,
    /// Mean of a normal distribution.
    pub mean: Option<f64>,
    /// Standard deviation of a normal distribution.
    pub std: Option<f64>,
    /// Median of a log-normal distribution.
    pub median: Option<f64>,
    /// Standard deviation of the logarithm of a log-normal distribution.
    pub sigma_log: Option<f64>,
    /// For a drawn list of misfiring sparks: the probability `P` or a range `[LO, HI]`.
    pub misfire_probability: Option<toml::Value>,
    /// Sparks considered for drawn misfires (default [`DEFAULT_SPARKS`]).
    pub sparks: Option<u32>,
    /// Round the value to the nearest integer.
    #[serde(default)]
    pub integer: bool,
}

impl Vary {
    /// The variable these words describe, checked; the error says what is wrong (the caller
    /// names the file entry or the flag).
    pub fn variable(&self) -> Result<Variable, String> {
        let need = |v: Option<f64>, name: &str, dist: &str| {
            v.ok_or_else(|| format!("distribution \"{dist}\" needs `{name}`"))
        };
        let range = || -> Result<(f64, f64), String> {
            match self.range.as_deref() {
                Some([lo, hi]) => Ok((*lo, *hi)),
                Some(_) => Err("`range` takes two numbers, [LO, HI]".into()),
                None => Err("needs `range = [LO, HI]`".into()),
            }
        };
        if let Some(p) = &self.misfire_probability {
            let not_a_number = || "misfire_probability: not a number".to_string();
            let dist = match p {
                toml::Value::Float(v) => Distribution::Fixed { value: *v },
                toml::Value::Integer(v) => Distribution::Fixed { value: *v as f64 },
                toml::Value::Array(a) => match a.as_slice() {
                    [lo, hi] => Distribution::Uniform {
                        lo: toml_number(lo).ok_or_else(not_a_number)?,
                        hi: toml_number(hi).ok_or_else(not_a_number)?,
                    },
                    _ => return Err("misfire_probability takes P or [LO, HI]".into()),
                },
                _ => return Err("misfire_probability takes P or [LO, HI]".into()),
            };
            let draw = Draw::Misfires {
                sparks: self.sparks.unwrap_or(DEFAULT_SPARKS),
            };
            return Variable::checked(&self.key, dist, draw);
        }
        let distribution = match (self.distribution.as_deref(), self.scale.as_deref()) {
            (_, Some(s)) if s != "log" && s != "linear" => {
                return Err(format!("unknown scale \"{s}\" (\"linear\" or \"log\")"))
            }
            (None, _) if self.value.is_some() && self.range.is_none() => Distribution::Fixed {
                value: self.value.unwrap_or_default(),
            },
            (None | Some("uniform"), Some("log")) | (Some("loguniform"), _) => {
                let (lo, hi) = range()?;
                Distribution::LogUniform { lo, hi }
            }
            (None | Some("uniform"), _) => {
                let (lo, hi) = range()?;
                Distribution::Uniform { lo, hi }
            }
            (Some("normal"), _) => Distribution::Normal {
                mean: need(self.mean, "mean", "normal")?,
                std: need(self.std, "std", "normal")?,
            },
            (Some("lognormal"), _) => Distribution::LogNormal {
                median: need(self.median, "median", "lognormal")?,
                sigma_log: need(self.sigma_log, "sigma_log", "lognormal")?,
            },
            (Some(d), _) => {
                return Err(format!(
                    "unknown distribution \"{d}\" (uniform, loguniform, normal, lognormal)"
                ))
            }
        };
        Variable::checked(
            &self.key,
            distribution,
            Draw::Value {
                integer: self.integer,
            },
        )
    }
}

fn toml_number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}
