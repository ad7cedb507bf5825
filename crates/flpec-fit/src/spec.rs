//! What to fit, as the command line or a fit file states it, and its parsing.
//!
//! A fit file (TOML) holds the same content as the command line, under the flags' names, so
//! that a fit can be rerun exactly:
//!
//! ```toml
//! scenario = "open-combustion"          # built-in name or path
//! data = "open-combustion.csv"          # paths are relative to the fit file's folder
//! set = ["injector.cd_area_m2=6.5e-7"]  # scenario overrides, as --set
//! param = ["combustion.k_per_s=1.0e4:4.0e4", "combustion.a_k=1000:4000"]
//! signal = ["pc_pa"]                    # default: every measured column
//! window = "0.040:0.060"                # optional, seconds
//! weight = ["pc_pa=1"]                  # optional, default 1 per signal
//! loss = "linear"                       # or "huber" / "huber:DELTA_PA"
//! multistart = 0                        # extra starts from a Latin hypercube
//! seed = 1
//! max_iterations = 50
//! ```
//!
//! ```
//! use flpec_fit::spec::{FitSpec, Loss, ParamArg};
//! let p = ParamArg::parse("combustion.a_k=1000:4000").unwrap();
//! assert_eq!((p.key.as_str(), p.bounds), ("combustion.a_k", Some((1000.0, 4000.0))));
//! assert_eq!(ParamArg::parse("injector.cd_area_m2").unwrap().bounds, None);
//! assert_eq!(Loss::parse("huber:3000").unwrap(), Loss::Huber { delta_pa: Some(3000.0) });
//! let spec = FitSpec::from_toml("fit.toml", "scenario = \"injection\"\nparam = [\"injector.cd_area_m2\"]\n").unwrap();
//! assert_eq!(spec.scenario.as_deref(), Some("injection"));
//! assert!(FitSpec::from_toml("fit.toml", "scenaro = \"injection\"\n").is_err());
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::FitError;

/// Default number of Levenberg-Marquardt iterations (Jacobian evaluations) per start.
pub const DEFAULT_MAX_ITERATIONS: usize = 50;

/// `--param KEY[=LO:HI]`: a scenario key to fit and, optionally, its bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamArg {
    /// Dotted scenario key (`injector.cd_area_m2`).
    pub key: String,
    /// `(LO, HI)`; absent: `[start / 2, 2 start]` (see [`crate::problem::default_bounds`]).
    pub bounds: Option<(f64, f64)>,
}

impl ParamArg {
    /// Parse `KEY` or `KEY=LO:HI`.
    pub fn parse(flag: &str) -> Result<ParamArg, FitError> {
        let origin = format!("--param {flag}");
        let (key, bounds) = match flag.split_once('=') {
            None => (flag.trim(), None),
            Some((k, b)) => (k.trim(), Some(parse_pair(&origin, b, "LO:HI")?)),
        };
        if key.is_empty() || key.split('.').any(str::is_empty) {
            return Err(FitError::spec(
                origin,
                "expected KEY[=LO:HI] with a dotted scenario key, e.g. injector.cd_area_m2=4e-7:1e-6",
            ));
        }
        if let Some((lo, hi)) = bounds {
            if lo >= hi {
                return Err(FitError::spec(
                    origin,
                    format!("LO = {lo} is not below HI = {hi}; allowed: LO < HI"),
                ));
            }
        }
        Ok(ParamArg {
            key: key.to_string(),
            bounds,
        })
    }
}

/// Two finite numbers `A:B`.
fn parse_pair(origin: &str, text: &str, what: &str) -> Result<(f64, f64), FitError> {
    let bad = || {
        FitError::spec(
            origin,
            format!("`{text}` is not {what} with two finite numbers, e.g. 0.04:0.06"),
        )
    };
    let (a, b) = text.split_once(':').ok_or_else(bad)?;
    let a: f64 = a.trim().parse().map_err(|_| bad())?;
    let b: f64 = b.trim().parse().map_err(|_| bad())?;
    if !(a.is_finite() && b.is_finite()) {
        return Err(bad());
    }
    Ok((a, b))
}

/// `--window T0:T1` \[s\].
pub fn parse_window(text: &str) -> Result<(f64, f64), FitError> {
    let origin = format!("--window {text}");
    let (t0, t1) = parse_pair(&origin, text, "T0:T1")?;
    if t0 >= t1 || t0 < 0.0 {
        return Err(FitError::spec(
            origin,
            format!("[{t0}, {t1}] is empty or starts before 0; allowed: 0 <= T0 < T1 [s]"),
        ));
    }
    Ok((t0, t1))
}

/// `--weight SIGNAL=W`, `W > 0`.
pub fn parse_weight(text: &str) -> Result<(String, f64), FitError> {
    let origin = format!("--weight {text}");
    let bad = |why: &str| FitError::spec(&origin, why.to_string());
    let (name, w) = text
        .split_once('=')
        .ok_or_else(|| bad("expected SIGNAL=WEIGHT, e.g. pc_pa=1"))?;
    let w: f64 = w
        .trim()
        .parse()
        .map_err(|_| bad("the weight is not a number; allowed: a finite number > 0"))?;
    if !(w.is_finite() && w > 0.0) {
        return Err(bad("allowed: a finite weight > 0"));
    }
    Ok((name.trim().to_string(), w))
}

/// The loss applied to each (weighted) residual.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Loss {
    /// Least squares: `rho(r) = r^2 / 2`.
    Linear,
    /// Huber: `r^2 / 2` within `delta`, `delta (|r| - delta / 2)` beyond, so outliers pull
    /// linearly, not quadratically. `delta` \[Pa\]; absent: 1.345 times the noise standard
    /// deviation estimated from the data (95 % efficiency for Gaussian noise).
    Huber {
        /// The threshold \[Pa\] (of the weighted residual).
        delta_pa: Option<f64>,
    },
}

impl Loss {
    /// Parse `linear`, `huber` or `huber:DELTA_PA`.
    pub fn parse(text: &str) -> Result<Loss, FitError> {
        let origin = format!("--loss {text}");
        match text.trim().split_once(':') {
            None if text.trim() == "linear" => Ok(Loss::Linear),
            None if text.trim() == "huber" => Ok(Loss::Huber { delta_pa: None }),
            Some(("huber", d)) => match d.trim().parse::<f64>() {
                Ok(d) if d.is_finite() && d > 0.0 => Ok(Loss::Huber { delta_pa: Some(d) }),
                _ => Err(FitError::spec(
                    origin,
                    "the Huber threshold is not a number > 0; allowed: huber:DELTA_PA, e.g. huber:3000",
                )),
            },
            _ => Err(FitError::spec(
                origin,
                "allowed: linear, huber, huber:DELTA_PA",
            )),
        }
    }
}

/// The whole fit, as stated on the command line or in a fit file (every field optional, so
/// a file and flags can be merged: flags win).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitSpec {
    /// Built-in scenario name or scenario file.
    pub scenario: Option<String>,
    /// The measured CSV.
    pub data: Option<PathBuf>,
    /// Scenario overrides `KEY=VALUE`, applied before fitting (as `flpec run --set`).
    #[serde(default)]
    pub set: Vec<String>,
    /// `KEY[=LO:HI]`, one per fitted parameter.
    #[serde(default)]
    pub param: Vec<String>,
    /// Signals to fit; empty: every measured column.
    #[serde(default)]
    pub signal: Vec<String>,
    /// `T0:T1` \[s\]: fit only the rows in this window.
    pub window: Option<String>,
    /// `SIGNAL=W`: weight of a signal's squared residuals (default 1).
    #[serde(default)]
    pub weight: Vec<String>,
    /// `linear` (default), `huber` or `huber:DELTA_PA`.
    pub loss: Option<String>,
    /// Extra starts drawn from a Latin hypercube within the bounds (default 0).
    pub multistart: Option<usize>,
    /// Seed of the Latin hypercube (default 1).
    pub seed: Option<u64>,
    /// Iteration limit per start (default [`DEFAULT_MAX_ITERATIONS`]).
    pub max_iterations: Option<usize>,
    /// Output folder (default `out/fit-<scenario name>`).
    pub out: Option<PathBuf>,
}

impl FitSpec {
    /// Read a fit file; relative paths in it (`data`, `out`, a scenario file) are taken
    /// relative to the file's folder.
    pub fn load(path: &Path) -> Result<FitSpec, FitError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| FitError::spec(&origin, format!("cannot read the fit file: {e}")))?;
        let mut spec = Self::from_toml(&origin, &text)?;
        let dir = path.parent().unwrap_or(Path::new(""));
        let rel = |p: &Path| {
            if p.is_relative() {
                dir.join(p)
            } else {
                p.to_path_buf()
            }
        };
        spec.data = spec.data.as_deref().map(rel);
        spec.out = spec.out.as_deref().map(rel);
        if let Some(s) = &spec.scenario {
            let candidate = dir.join(s);
            if Path::new(s).is_relative() && candidate.is_file() {
                spec.scenario = Some(candidate.display().to_string());
            }
        }
        Ok(spec)
    }

    /// Parse fit-file text; `origin` names it in errors. Unknown keys are errors.
    pub fn from_toml(origin: &str, text: &str) -> Result<FitSpec, FitError> {
        toml::from_str(text).map_err(|e: toml::de::Error| {
            let at = e
                .span()
                .map(|s| format!("{origin}: line {}", text[..s.start].matches('\n').count() + 1))
                .unwrap_or_else(|| origin.to_string());
            FitError::spec(
                at,
                format!(
                    "{} (a fit file takes: scenario, data, set, param, signal, window, weight, loss, multistart, seed, max_iterations, out)",
                    flpec_sim::text::one_line(e.message())
                ),
            )
        })
    }

    /// `self` (a fit file) with every field that `flags` gives replaced by the flag's value.
    pub fn overridden_by(self, flags: FitSpec) -> FitSpec {
        let list = |a: Vec<String>, b: Vec<String>| if b.is_empty() { a } else { b };
        FitSpec {
            scenario: flags.scenario.or(self.scenario),
            data: flags.data.or(self.data),
            set: list(self.set, flags.set),
            param: list(self.param, flags.param),
            signal: list(self.signal, flags.signal),
            window: flags.window.or(self.window),
            weight: list(self.weight, flags.weight),
            loss: flags.loss.or(self.loss),
            multistart: flags.multistart.or(self.multistart),
            seed: flags.seed.or(self.seed),
            max_iterations: flags.max_iterations.or(self.max_iterations),
            out: flags.out.or(self.out),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_are_parsed_or_refused_with_the_flag_named() {
        assert!(ParamArg::parse("a.b=2:1")
            .unwrap_err()
            .to_string()
            .contains("--param a.b=2:1"));
        assert!(ParamArg::parse("a.b=x:1").is_err());
        assert!(ParamArg::parse("=1:2").is_err());
        assert!(ParamArg::parse("a..b").is_err());
        assert_eq!(parse_window("0.04:0.06").unwrap(), (0.04, 0.06));
        assert!(parse_window("0.06:0.04").is_err());
        assert!(parse_window("-1:0.04").is_err());
        assert_eq!(parse_weight("pc_pa=2").unwrap(), ("pc_pa".into(), 2.0));
        assert!(parse_weight("pc_pa=0").is_err());
        assert!(parse_weight("pc_pa").is_err());
        assert_eq!(Loss::parse("linear").unwrap(), Loss::Linear);
        assert_eq!(
            Loss::parse("huber").unwrap(),
            Loss::Huber { delta_pa: None }
        );
        assert!(Loss::parse("huber:-1").is_err());
        assert!(Loss::parse("cauchy").is_err());
    }

    #[test]
    fn flags_override_a_fit_file() {
        let file = FitSpec::from_toml(
            "f.toml",
            "scenario = \"injection\"\nparam = [\"injector.cd_area_m2\"]\nmultistart = 3\n",
        )
        .unwrap();
        let flags = FitSpec {
            multistart: Some(0),
            signal: vec!["pc_pa".into()],
            ..FitSpec::default()
        };
        let m = file.overridden_by(flags);
        assert_eq!(m.scenario.as_deref(), Some("injection"));
        assert_eq!(m.param, vec!["injector.cd_area_m2".to_string()]);
        assert_eq!(m.multistart, Some(0));
        assert_eq!(m.signal, vec!["pc_pa".to_string()]);
    }
}
