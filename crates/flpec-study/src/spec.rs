//! A study as the user writes it (a TOML file, `--vary` flags) and resolved: the varied keys
//! with their ranges or distributions, the design, the seed, the constraints and the metrics
//! to plot. Every check names the key, flag or value at fault.
//!
//! A study file:
//! ```toml
//! scenario = "closed-loop"            # built-in name, or a path relative to the study file
//! set = ["simulation.t_end_s=0.5"]    # overrides of the base scenario, as `--set`
//! design = "grid:15"                  # grid:N | grid:NxM.. | lhs:N | sobol:N | mc:N
//! seed = 1
//! sensitivity = false                 # Sobol indices (design sobol: Saltelli scheme)
//! sensor_seed = "common"              # "common" (the scenario's) | "per-run"
//! constraints = ["net_air_kg_per_s>=2e-4"]
//! metrics = ["isothermal_efficiency"] # metrics to plot (default: the main ones)
//!
//! [[vary]]
//! key = "piston.mass_kg"
//! range = [0.3, 1.2]
//! scale = "linear"                    # or "log"
//!
//! [[vary]]
//! key = "combustion.heat_release_fraction"   # any number-valued key
//! distribution = "normal"             # uniform (range) | normal (mean, std) |
//! mean = 0.9                          # lognormal (median, sigma_log)
//! std = 0.02
//!
//! [[vary]]
//! key = "faults.misfire_sparks"       # a list drawn per run: each of `sparks` sparks
//! misfire_probability = 0.05          # misfires with this probability (or a range:
//! sparks = 100                        # misfire_probability = [0, 0.2])
//! ```

use std::path::Path;

use flpec_sim::scenario::Override;
use serde::{Deserialize, Serialize};

use crate::constraint::Constraint;
use crate::design::Design;
use crate::StudyError;

/// How a varied value is drawn from its design coordinate `u` in \[0, 1\].
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "distribution", rename_all = "lowercase")]
pub enum Distribution {
    /// Uniform on `[lo, hi]`: `lo + u (hi - lo)`.
    Uniform {
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// Log-uniform on `[lo, hi]` (both > 0): `lo (hi / lo)^u`; `--vary KEY=LO:HI:log`.
    LogUniform {
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// Normal: `mean + std Phi^-1(u)`.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        std: f64,
    },
    /// Log-normal: `median exp(sigma_log Phi^-1(u))`.
    LogNormal {
        /// Median (> 0).
        median: f64,
        /// Standard deviation of the logarithm (> 0).
        sigma_log: f64,
    },
    /// One value for every run (takes no dimension of the design).
    Fixed {
        /// The value.
        value: f64,
    },
}

impl Distribution {
    /// The value at design coordinate `u` in \[0, 1\] (the inverse CDF).
    pub fn value_at(&self, u: f64) -> f64 {
        // Keep the inverse normal CDF finite at the ends of the unit interval.
        let open = u.clamp(1e-12, 1.0 - 1e-12);
        match *self {
            Distribution::Uniform { lo, hi } => lo + u * (hi - lo),
            Distribution::LogUniform { lo, hi } => lo * (hi / lo).powf(u),
            Distribution::Normal { mean, std } => mean + std * inverse_normal_cdf(open),
            Distribution::LogNormal { median, sigma_log } => {
                median * (sigma_log * inverse_normal_cdf(open)).exp()
            }
            Distribution::Fixed { value } => value,
        }
    }
    /// The design coordinate of `value` for bounded distributions (inverse of
    /// [`value_at`](Self::value_at)), `None` for the unbounded ones.
    pub fn coordinate_of(&self, value: f64) -> Option<f64> {
        match *self {
            Distribution::Uniform { lo, hi } => Some((value - lo) / (hi - lo)),
            Distribution::LogUniform { lo, hi } => Some((value / lo).ln() / (hi / lo).ln()),
            _ => None,
        }
    }
    /// Bounds `(lo, hi)` of a bounded distribution.
    pub fn bounds(&self) -> Option<(f64, f64)> {
        match *self {
            Distribution::Uniform { lo, hi } | Distribution::LogUniform { lo, hi } => {
                Some((lo, hi))
            }
            Distribution::Fixed { value } => Some((value, value)),
            _ => None,
        }
    }
    /// Whether the plots should use a logarithmic axis.
    pub fn is_log(&self) -> bool {
        matches!(
            self,
            Distribution::LogUniform { .. } | Distribution::LogNormal { .. }
        )
    }
    /// Values worth checking against the scenario's validation at setup: the bounds, or the
    /// centre of an unbounded distribution.
    pub fn probe_values(&self) -> Vec<f64> {
        match *self {
            Distribution::Uniform { lo, hi } | Distribution::LogUniform { lo, hi } => {
                vec![lo, hi]
            }
            Distribution::Normal { mean, .. } => vec![mean],
            Distribution::LogNormal { median, .. } => vec![median],
            Distribution::Fixed { value } => vec![value],
        }
    }
}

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

    /// Parse a `--vary` flag: `KEY=LO:HI`, `KEY=LO:HI:log`, `KEY=normal:MEAN:STD`,
    /// `KEY=lognormal:MEDIAN:SIGMA_LOG`, `KEY=VALUE`, and for a list of spark indices
    /// `faults.misfire_sparks=misfire:P` or `misfire:PLO:PHI[:SPARKS]`.
    pub fn from_flag(flag: &str) -> Result<Variable, StudyError> {
        let bad = |why: &str| StudyError::bad(format!("--vary {flag}: {why}"));
        let (key, spec) = flag
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=LO:HI[:log], e.g. piston.mass_kg=0.3:1.2"))?;
        let key = key.trim();
        let parts: Vec<&str> = spec.split(':').map(str::trim).collect();
        let num = |s: &str| -> Result<f64, StudyError> {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(&format!("`{s}` is not a finite number")))
        };
        let (distribution, draw) = match parts.as_slice() {
            ["misfire", rest @ ..] => {
                let (dist, sparks) = match rest {
                    [p] => (Distribution::Fixed { value: num(p)? }, None),
                    [lo, hi] => (
                        Distribution::Uniform {
                            lo: num(lo)?,
                            hi: num(hi)?,
                        },
                        None,
                    ),
                    [lo, hi, n] => (
                        Distribution::Uniform {
                            lo: num(lo)?,
                            hi: num(hi)?,
                        },
                        Some(
                            n.parse::<u32>()
                                .map_err(|_| bad(&format!("`{n}` is not a spark count")))?,
                        ),
                    ),
                    _ => return Err(bad("expected misfire:P or misfire:LO:HI[:SPARKS]")),
                };
                (
                    dist,
                    Draw::Misfires {
                        sparks: sparks.unwrap_or(DEFAULT_SPARKS),
                    },
                )
            }
            ["normal", m, s] => (
                Distribution::Normal {
                    mean: num(m)?,
                    std: num(s)?,
                },
                Draw::Value { integer: false },
            ),
            ["lognormal", m, s] => (
                Distribution::LogNormal {
                    median: num(m)?,
                    sigma_log: num(s)?,
                },
                Draw::Value { integer: false },
            ),
            [v] => (
                Distribution::Fixed { value: num(v)? },
                Draw::Value { integer: false },
            ),
            [lo, hi] => (
                Distribution::Uniform {
                    lo: num(lo)?,
                    hi: num(hi)?,
                },
                Draw::Value { integer: false },
            ),
            [lo, hi, scale] => {
                let (lo, hi) = (num(lo)?, num(hi)?);
                let distribution = match *scale {
                    "log" => Distribution::LogUniform { lo, hi },
                    "lin" | "linear" => Distribution::Uniform { lo, hi },
                    "int" | "integer" => {
                        return Variable::checked(
                            key,
                            Distribution::Uniform { lo, hi },
                            Draw::Value { integer: true },
                        )
                        .map_err(|e| bad(&e))
                    }
                    other => {
                        return Err(bad(&format!("unknown scale `{other}` (log, linear, int)")))
                    }
                };
                (distribution, Draw::Value { integer: false })
            }
            _ => return Err(bad(
                "expected KEY=LO:HI[:log], KEY=normal:MEAN:STD or KEY=lognormal:MEDIAN:SIGMA_LOG",
            )),
        };
        Variable::checked(key, distribution, draw).map_err(|e| bad(&e))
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

/// Where the sensor-noise seed of each run comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SensorSeed {
    /// Every run keeps the scenario's `sensors.seed`: designs are compared under the same
    /// noise (common random numbers). The default of grid, LHS and Sobol designs.
    Common,
    /// Each run's `sensors.seed` is derived from the study seed and the run index. The default
    /// of Monte Carlo designs.
    PerRun,
}

/// A resolved study.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Study {
    /// The base scenario: a built-in name or a path.
    pub scenario: String,
    /// Overrides of the base scenario (the file's `set` and the `--set` flags, read once by
    /// `Override::parse`), applied before the varied keys.
    pub sets: Vec<Override>,
    /// The varied keys, in column order.
    pub variables: Vec<Variable>,
    /// The design.
    pub design: Design,
    /// Study seed; run `i`'s seed is derived from it and `i`.
    pub seed: u64,
    /// Compute Sobol first- and total-order indices (Saltelli scheme; design `sobol`).
    pub sensitivity: bool,
    /// Where each run's sensor seed comes from.
    pub sensor_seed: SensorSeed,
    /// Feasibility constraints on metrics (marked in the plots, counted in `study.json`).
    pub constraints: Vec<Constraint>,
    /// Metrics to plot; empty: [`crate::metrics::PLOTTED`].
    pub plot_metrics: Vec<String>,
}

/// The study file, as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    scenario: Option<String>,
    #[serde(default)]
    set: Vec<String>,
    design: Option<String>,
    seed: Option<u64>,
    #[serde(default)]
    sensitivity: bool,
    sensor_seed: Option<String>,
    #[serde(default)]
    constraints: Vec<String>,
    #[serde(default)]
    metrics: Vec<String>,
    #[serde(default)]
    vary: Vec<VaryEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct VaryEntry {
    key: String,
    range: Option<Vec<f64>>,
    value: Option<f64>,
    scale: Option<String>,
    distribution: Option<String>,
    mean: Option<f64>,
    std: Option<f64>,
    median: Option<f64>,
    sigma_log: Option<f64>,
    misfire_probability: Option<toml::Value>,
    sparks: Option<u32>,
    #[serde(default)]
    integer: bool,
}

impl VaryEntry {
    fn resolve(&self, origin: &str, i: usize) -> Result<Variable, StudyError> {
        let at =
            |why: String| StudyError::bad(format!("{origin}: vary[{i}] ({}): {why}", self.key));
        let need = |v: Option<f64>, name: &str, dist: &str| {
            v.ok_or_else(|| at(format!("distribution \"{dist}\" needs `{name}`")))
        };
        let range = || -> Result<(f64, f64), StudyError> {
            match self.range.as_deref() {
                Some([lo, hi]) => Ok((*lo, *hi)),
                Some(_) => Err(at("`range` takes two numbers, [LO, HI]".into())),
                None => Err(at("needs `range = [LO, HI]`".into())),
            }
        };
        if let Some(p) = &self.misfire_probability {
            let dist = match p {
                toml::Value::Float(v) => Distribution::Fixed { value: *v },
                toml::Value::Integer(v) => Distribution::Fixed { value: *v as f64 },
                toml::Value::Array(a) => match a.as_slice() {
                    [lo, hi] => Distribution::Uniform {
                        lo: toml_number(lo)
                            .ok_or_else(|| at("misfire_probability: not a number".into()))?,
                        hi: toml_number(hi)
                            .ok_or_else(|| at("misfire_probability: not a number".into()))?,
                    },
                    _ => return Err(at("misfire_probability takes P or [LO, HI]".into())),
                },
                _ => return Err(at("misfire_probability takes P or [LO, HI]".into())),
            };
            let draw = Draw::Misfires {
                sparks: self.sparks.unwrap_or(DEFAULT_SPARKS),
            };
            return Variable::checked(&self.key, dist, draw).map_err(&at);
        }
        let distribution = match (self.distribution.as_deref(), self.scale.as_deref()) {
            (_, Some(s)) if s != "log" && s != "linear" => {
                return Err(at(format!("unknown scale \"{s}\" (\"linear\" or \"log\")")))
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
                return Err(at(format!(
                    "unknown distribution \"{d}\" (uniform, loguniform, normal, lognormal)"
                )))
            }
        };
        Variable::checked(
            &self.key,
            distribution,
            Draw::Value {
                integer: self.integer,
            },
        )
        .map_err(at)
    }
}

fn toml_number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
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
        sets: &[Override],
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
            sensor_seed: design.default_sensor_seed(),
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

    /// A study from a TOML file (see the [module documentation](self)). A relative scenario
    /// path is taken relative to the file.
    pub fn from_file(path: &Path) -> Result<Study, StudyError> {
        let study = Study::from_file_unchecked(path)?;
        study.check()?;
        Ok(study)
    }

    fn from_file_unchecked(path: &Path) -> Result<Study, StudyError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| StudyError::bad(format!("{origin}: cannot read study file: {e}")))?;
        let value: toml::Value = text
            .parse::<toml::Table>()
            .map(toml::Value::Table)
            .map_err(|e| {
                StudyError::bad(format!(
                    "{origin}: malformed TOML: {}",
                    one_line(&e.to_string())
                ))
            })?;
        let file: StudyFile = serde_path_to_error::deserialize(value).map_err(|e| {
            StudyError::bad(format!(
                "{origin}: {}: {}",
                e.path(),
                one_line(&e.inner().to_string())
            ))
        })?;
        let scenario = file.scenario.clone().ok_or_else(|| {
            StudyError::bad(format!(
                "{origin}: scenario: missing (a built-in name or a path)"
            ))
        })?;
        let scenario = match path.parent() {
            Some(dir)
                if !flpec_sim::scenario::BUILT_IN
                    .iter()
                    .any(|(n, _)| *n == scenario)
                    && Path::new(&scenario).is_relative() =>
            {
                dir.join(&scenario).display().to_string()
            }
            _ => scenario,
        };
        let design_text = file.design.clone().unwrap_or_else(|| "grid:5".into());
        let design = Design::parse(&design_text)
            .map_err(|e| StudyError::bad(format!("{origin}: design = \"{design_text}\": {e}")))?;
        let sensor_seed = match file.sensor_seed.as_deref() {
            None => design.default_sensor_seed(),
            Some("common") => SensorSeed::Common,
            Some("per-run") => SensorSeed::PerRun,
            Some(other) => {
                return Err(StudyError::bad(format!(
                    "{origin}: sensor_seed = \"{other}\": allowed \"common\" or \"per-run\""
                )))
            }
        };
        let variables = file
            .vary
            .iter()
            .enumerate()
            .map(|(i, v)| v.resolve(&origin, i))
            .collect::<Result<Vec<_>, _>>()?;
        let constraints = file
            .constraints
            .iter()
            .map(|c| {
                Constraint::parse(c)
                    .map_err(|e| StudyError::bad(format!("{origin}: constraints: {e}")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let study = Study {
            scenario,
            sets: Override::parse_all(&file.set)?,
            variables,
            design,
            seed: file.seed.unwrap_or(1),
            sensitivity: file.sensitivity,
            sensor_seed,
            constraints,
            plot_metrics: file.metrics,
        };
        Ok(study)
    }

    /// A study from an optional file and the command line's flags.
    pub fn resolve(file: Option<&Path>, o: &Overrides) -> Result<Study, StudyError> {
        let mut study = match file {
            Some(path) => Study::from_file_unchecked(path)?,
            None => Study {
                scenario: o.scenario.clone().ok_or_else(|| {
                    StudyError::bad(
                        "no scenario: give SCENARIO (a built-in name or a file) or --study FILE",
                    )
                })?,
                sets: Vec::new(),
                variables: Vec::new(),
                design: Design::Grid { points: vec![5] },
                seed: 1,
                sensitivity: false,
                sensor_seed: SensorSeed::Common,
                constraints: Vec::new(),
                plot_metrics: Vec::new(),
            },
        };
        if let Some(s) = &o.scenario {
            study.scenario = s.clone();
        }
        study.sets.extend(Override::parse_all(&o.sets)?);
        for flag in &o.varies {
            study.variables.push(Variable::from_flag(flag)?);
        }
        if let Some(d) = &o.design {
            study.design =
                Design::parse(d).map_err(|e| StudyError::bad(format!("--design {d}: {e}")))?;
            if file.is_none() {
                study.sensor_seed = study.design.default_sensor_seed();
            }
        }
        if let Some(seed) = o.seed {
            study.seed = seed;
        }
        study.sensitivity |= o.sensitivity;
        for c in &o.constraints {
            study.constraints.push(
                Constraint::parse(c).map_err(|e| StudyError::bad(format!("--constraint {e}")))?,
            );
        }
        study.plot_metrics.extend(o.metrics.iter().cloned());
        study.check()?;
        Ok(study)
    }

    /// Number of design dimensions (varied keys that are not fixed).
    pub fn dimensions(&self) -> usize {
        self.variables.iter().map(Variable::dimensions).sum()
    }

    /// Checks that need no scenario: at least one key, no key twice, the design fits the keys.
    pub fn check(&self) -> Result<(), StudyError> {
        if self.variables.is_empty() {
            return Err(StudyError::bad(
                "no varied key: give --vary KEY=LO:HI (or [[vary]] in the study file)",
            ));
        }
        for (i, v) in self.variables.iter().enumerate() {
            if self.variables[..i].iter().any(|w| w.key == v.key) {
                return Err(StudyError::bad(format!("{}: varied twice", v.key)));
            }
        }
        if self.dimensions() == 0 {
            return Err(StudyError::bad(
                "every varied key has a single value: give at least one range",
            ));
        }
        self.design
            .check(self.dimensions(), self.sensitivity)
            .map_err(StudyError::bad)
    }

    /// The metrics to plot.
    pub fn plotted_metrics<'a>(&'a self, available: &'a [String]) -> Vec<&'a str> {
        if self.plot_metrics.is_empty() {
            crate::metrics::PLOTTED
                .iter()
                .copied()
                .filter(|m| available.iter().any(|a| a == m))
                .collect::<Vec<_>>()
                .into_iter()
                .chain(
                    // A model with none of the engine's metrics (a test function) plots its own.
                    if crate::metrics::PLOTTED
                        .iter()
                        .any(|m| available.iter().any(|a| a == m))
                    {
                        Vec::new()
                    } else {
                        available.iter().map(String::as_str).collect()
                    },
                )
                .collect()
        } else {
            self.plot_metrics.iter().map(String::as_str).collect()
        }
    }

    /// Checks against the model's metrics: constraints and plotted metrics must name one.
    pub fn check_metrics(&self, available: &[String]) -> Result<(), StudyError> {
        let known = |m: &str| available.iter().any(|a| a == m);
        for c in &self.constraints {
            if !known(&c.metric) {
                return Err(StudyError::bad(format!(
                    "constraint {}: unknown metric `{}` (metrics: {})",
                    c,
                    c.metric,
                    available.join(", ")
                )));
            }
        }
        for m in &self.plot_metrics {
            if !known(m) {
                return Err(StudyError::bad(format!(
                    "metrics: unknown metric `{m}` (metrics: {})",
                    available.join(", ")
                )));
            }
        }
        Ok(())
    }
}

pub(crate) fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// `Phi^-1(p)`, the standard normal quantile, by Acklam's rational approximation (relative
/// error below 1.2e-9 on (0, 1)), for `p` in (0, 1).
pub fn inverse_normal_cdf(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e+01,
        2.209460984245205e+02,
        -2.759285104469687e+02,
        1.383_577_518_672_69e2,
        -3.066479806614716e+01,
        2.506628277459239e+00,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e+01,
        1.615858368580409e+02,
        -1.556989798598866e+02,
        6.680131188771972e+01,
        -1.328068155288572e+01,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-03,
        -3.223964580411365e-01,
        -2.400758277161838e+00,
        -2.549732539343734e+00,
        4.374664141464968e+00,
        2.938163982698783e+00,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-03,
        3.224671290700398e-01,
        2.445134137142996e+00,
        3.754408661907416e+00,
    ];
    const P_LOW: f64 = 0.02425;
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < P_LOW {
        tail((-2.0 * p.ln()).sqrt())
    } else if p <= 1.0 - P_LOW {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_parse_ranges_scales_and_distributions() {
        let v = Variable::from_flag("piston.mass_kg=0.3:1.2").unwrap();
        assert_eq!(v.distribution, Distribution::Uniform { lo: 0.3, hi: 1.2 });
        let v = Variable::from_flag("supply.pressure_pa=400e3:900e3:log").unwrap();
        assert_eq!(
            v.distribution,
            Distribution::LogUniform { lo: 4e5, hi: 9e5 }
        );
        assert!((v.value_at(0.5) - (4e5f64 * 9e5).sqrt()).abs() < 1e-6);
        let v = Variable::from_flag("combustion.x=normal:1:0.1").unwrap();
        assert!((v.value_at(0.5) - 1.0).abs() < 1e-12);
        let v = Variable::from_flag("faults.misfire_sparks=misfire:0.1").unwrap();
        assert_eq!(v.dimensions(), 0);
        assert_eq!(
            v.draw,
            Draw::Misfires {
                sparks: DEFAULT_SPARKS
            }
        );
        let v = Variable::from_flag("faults.misfire_sparks=misfire:0:0.2").unwrap();
        assert_eq!(v.dimensions(), 1);
    }

    #[test]
    fn bad_ranges_are_named() {
        for (flag, says) in [
            ("piston.mass_kg=1:1", "empty range"),
            ("piston.mass_kg=1.2:0.3", "inverted range"),
            ("piston.mass_kg=-1:1:log", "LO > 0"),
            ("piston.mass_kg=a:1", "not a finite number"),
            ("piston.mass_kg", "expected KEY="),
        ] {
            let e = Variable::from_flag(flag).unwrap_err().to_string();
            assert!(
                e.contains(says) && e.contains("piston.mass_kg"),
                "{flag}: {e}"
            );
        }
    }

    #[test]
    fn inverse_normal_cdf_matches_known_quantiles() {
        assert!(inverse_normal_cdf(0.5).abs() < 1e-12);
        assert!((inverse_normal_cdf(0.975) - 1.959963984540054).abs() < 1e-8);
        assert!((inverse_normal_cdf(0.001) + 3.090232306167813).abs() < 1e-8);
    }
}
