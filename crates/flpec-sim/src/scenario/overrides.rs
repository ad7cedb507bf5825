//! Overrides: a dotted key and a typed TOML value, applied to a scenario's table before it is
//! deserialised, so that a key that does not exist is refused by the same check as in a file.
//!
//! Text becomes a value in one place only, [`Override::parse`], at the edge where a person
//! typed `--set KEY=VALUE`. Every other layer (a study's varied keys, a fit's parameters, a
//! Python keyword, an FMU's start values) builds an [`Override`] from the number, boolean,
//! string or list it holds ([`Override::new`]), and [`lookup`] is the one reading of a dotted
//! key back out of a table.

use std::fmt;

use super::ScenarioError;

/// One override: the value at a dotted key (`injector.cd_area_m2`, `sensors.seed`), replacing
/// the file's (or adding it; a key the scenario does not have is refused when it is loaded,
/// naming the override).
///
/// Messages name an override as `--set KEY=VALUE`: the flag as it was typed when it came from
/// [`Override::parse`], else the key and the value written as TOML.
///
/// ```
/// use flpec_sim::scenario::Override;
/// let typed = Override::new("injector.cd_area_m2", 6.5e-7);
/// assert_eq!(typed.value, toml::Value::Float(6.5e-7));
/// let flag = Override::parse("simulation.method=dopri5").unwrap();
/// assert_eq!(flag.value, toml::Value::String("dopri5".into())); // a bare word is a string
/// assert_eq!(flag.to_string(), "simulation.method=dopri5");
/// assert!(Override::parse("piston.mass_kg").is_err()); // no `=`
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The dotted key.
    pub key: String,
    /// The value, as a scenario file would hold it.
    pub value: toml::Value,
    /// The `KEY=VALUE` flag as a person typed it (`None`: built from a typed value).
    typed: Option<String>,
    /// What messages name as the override's origin, when not `--set KEY=VALUE`.
    origin: Option<String>,
}

impl Override {
    /// The override of `key` with `value` (an `f64`, `i64`, `bool`, `&str`, a `Vec` of them or
    /// a [`toml::Value`]).
    pub fn new(key: impl Into<String>, value: impl Into<toml::Value>) -> Override {
        Override {
            key: key.into(),
            value: value.into(),
            typed: None,
            origin: None,
        }
    }

    /// A `--set KEY=VALUE` flag: the value is read as a TOML value (number, boolean, quoted
    /// string, array); anything else is taken as a bare string, so `method=dopri5` works and
    /// `mass_kg=heavy` is refused by the type check with the key named. The error names the
    /// flag: no `=`, or an empty key segment.
    pub fn parse(flag: &str) -> Result<Override, ScenarioError> {
        let bad = |reason: &str| ScenarioError::BadSet {
            flag: flag.to_string(),
            reason: reason.to_string(),
        };
        let (key, text) = flag
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=VALUE, e.g. piston.mass_kg=0.6"))?;
        let key = key.trim();
        if key.split('.').any(str::is_empty) {
            return Err(bad("empty key segment"));
        }
        let text = text.trim();
        let value = match format!("v = {text}").parse::<toml::Table>() {
            Ok(mut t) => t.remove("v").unwrap_or(toml::Value::String(text.into())),
            Err(_) => toml::Value::String(text.into()),
        };
        Ok(Override {
            key: key.to_string(),
            value,
            typed: Some(flag.to_string()),
            origin: None,
        })
    }

    /// Each flag through [`Override::parse`], in order.
    pub fn parse_all<S: AsRef<str>>(flags: &[S]) -> Result<Vec<Override>, ScenarioError> {
        flags.iter().map(|f| Override::parse(f.as_ref())).collect()
    }

    /// The same override, named `origin` in messages instead of `--set KEY=VALUE` (an FMU's
    /// `start value`, say).
    pub fn given_by(mut self, origin: impl Into<String>) -> Override {
        self.origin = Some(origin.into());
        self
    }

    /// What messages name as the origin of an error this override caused.
    pub(super) fn blame(&self) -> String {
        self.origin
            .clone()
            .unwrap_or_else(|| format!("--set {self}"))
    }

    /// Whether this override sets `key`, a section holding it, or a key inside it.
    pub(super) fn touches(&self, key: &str) -> bool {
        let k = self.key.as_str();
        k == key || key.starts_with(&format!("{k}.")) || k.starts_with(&format!("{key}."))
    }

    /// Put the value at its key of `table`, creating the sections on the way; a segment that
    /// holds a value, not a section, is refused naming the override.
    pub(super) fn apply(&self, table: &mut toml::Table) -> Result<(), ScenarioError> {
        let parts: Vec<&str> = self.key.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(self.bad("empty key segment"));
        }
        let mut t = table;
        for p in &parts[..parts.len() - 1] {
            let entry = t
                .entry(p.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            t = entry
                .as_table_mut()
                .ok_or_else(|| self.bad(&format!("`{p}` is not a section")))?;
        }
        t.insert(parts[parts.len() - 1].to_string(), self.value.clone());
        Ok(())
    }

    fn bad(&self, reason: &str) -> ScenarioError {
        ScenarioError::BadSet {
            flag: self.to_string(),
            reason: reason.to_string(),
        }
    }
}

impl fmt::Display for Override {
    /// `KEY=VALUE`: the flag as typed, or the key and the value written as TOML (which
    /// [`Override::parse`] reads back to the same value; a finite float in Rust's shortest
    /// round-trip form, `6.5e-7`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.typed {
            Some(flag) => f.write_str(flag),
            // Debug keeps every digit of a float and uses an exponent for small and large
            // magnitudes (`6.5e-7`), both of which TOML reads back exactly.
            None => match &self.value {
                toml::Value::Float(v) if v.is_finite() => write!(f, "{}={v:?}", self.key),
                value => write!(f, "{}={value}", self.key),
            },
        }
    }
}

impl serde::Serialize for Override {
    /// As its `KEY=VALUE` text (a study's record of the overrides it ran with).
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// The value at dotted `key` of a TOML table (`None` when a segment is missing or is not a
/// section): the one reading of a dotted key, for [`ScenarioBase::get`](super::ScenarioBase::get)
/// and [`Scenario::get`](super::Scenario::get).
pub fn lookup<'t>(table: &'t toml::Table, key: &str) -> Option<&'t toml::Value> {
    let mut parts = key.split('.');
    let mut v = table.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}
