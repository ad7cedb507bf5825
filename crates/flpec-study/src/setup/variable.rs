//! One varied key ([`Variable`]): its distribution and what the key receives, and the one
//! check every grammar (study file, `--vary` flag) goes through ([`Variable::checked`]).

use serde::Serialize;

use super::distribution::Distribution;

/// What a varied key receives.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "draw", rename_all = "snake_case")]
pub enum Draw {
    /// The number itself (rounded when the key takes an integer).
    Value {
        /// Round to the nearest integer (keys such as `sensors.seed`).
        integer: bool,
    },
    /// A list of spark indices drawn per run (`faults.misfire_sparks`): each of `sparks`
    /// sparks misfires independently with the varied value as its probability.
    Misfires {
        /// Sparks considered, from index 0.
        sparks: u32,
    },
}

/// One varied key.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Variable {
    /// Dotted scenario key, e.g. `piston.mass_kg`.
    pub key: String,
    /// How its value follows from the design coordinate.
    #[serde(flatten)]
    pub distribution: Distribution,
    /// What the key receives.
    #[serde(flatten)]
    pub draw: Draw,
}

/// Refuse a key varied twice (a sweep's columns, an optimiser's coordinates): the message
/// names the key.
pub fn no_key_twice(variables: &[Variable]) -> Result<(), crate::error::StudyError> {
    for (i, v) in variables.iter().enumerate() {
        if variables[..i].iter().any(|w| w.key == v.key) {
            return Err(crate::error::StudyError::bad(format!(
                "{}: varied twice",
                v.key
            )));
        }
    }
    Ok(())
}

impl Variable {
    /// Number of design dimensions it takes (0 for a fixed value).
    pub fn dimensions(&self) -> usize {
        usize::from(!matches!(self.distribution, Distribution::Fixed { .. }))
    }
    /// The `results.csv` column of its value: the key, or `KEY.probability` for a drawn list
    /// (whose drawn indices are in the column named by the key).
    pub fn column(&self) -> String {
        match self.draw {
            Draw::Value { .. } => self.key.clone(),
            Draw::Misfires { .. } => format!("{}.probability", self.key),
        }
    }
    /// The value at design coordinate `u`.
    pub fn value_at(&self, u: f64) -> f64 {
        let v = self.distribution.value_at(u);
        match self.draw {
            Draw::Value { integer: true } => v.round(),
            _ => v,
        }
    }

    /// Build and check a variable; the error says what is wrong (the caller names the source).
    pub fn checked(key: &str, distribution: Distribution, draw: Draw) -> Result<Variable, String> {
        if key.is_empty() || key.split('.').any(str::is_empty) {
            return Err(format!(
                "`{key}` is not a dotted key such as piston.mass_kg"
            ));
        }
        match distribution {
            Distribution::Uniform { lo, hi } | Distribution::LogUniform { lo, hi } => {
                if !(lo.is_finite() && hi.is_finite()) {
                    return Err(format!("{key}: range {lo}:{hi} is not finite"));
                }
                if hi == lo {
                    return Err(format!(
                        "{key}: empty range {lo}:{hi} (give LO < HI, or a single value)"
                    ));
                }
                if hi < lo {
                    return Err(format!(
                        "{key}: inverted range {lo}:{hi} (LO must be below HI)"
                    ));
                }
                if matches!(distribution, Distribution::LogUniform { .. }) && lo <= 0.0 {
                    return Err(format!("{key}: a log scale needs LO > 0, got {lo}"));
                }
            }
            Distribution::Normal { std, .. } if std.is_nan() || std <= 0.0 => {
                return Err(format!("{key}: normal std must be > 0, got {std}"));
            }
            Distribution::LogNormal { median, sigma_log }
                if median.is_nan() || sigma_log.is_nan() || median <= 0.0 || sigma_log <= 0.0 =>
            {
                return Err(format!(
                    "{key}: log-normal needs median > 0 and sigma_log > 0, got {median} and {sigma_log}"
                ));
            }
            _ => {}
        }
        if let Draw::Misfires { sparks } = draw {
            let (lo, hi) = distribution
                .bounds()
                .ok_or_else(|| format!("{key}: a misfire probability takes a value or a range"))?;
            if !(0.0..=1.0).contains(&lo) || !(0.0..=1.0).contains(&hi) {
                return Err(format!(
                    "{key}: misfire probability must be in [0, 1], got {lo}:{hi}"
                ));
            }
            if sparks == 0 {
                return Err(format!("{key}: sparks must be >= 1"));
            }
        }
        Ok(Variable {
            key: key.to_string(),
            distribution,
            draw,
        })
    }
}

/// Sparks considered for drawn misfires when the study does not say (a 1 s closed loop has
/// about 20).
pub const DEFAULT_SPARKS: u32 = 200;
