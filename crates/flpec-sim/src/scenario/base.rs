//! [`ScenarioBase`]: a scenario's parsed table and where it came from, resolved at any list of
//! [`Override`]s. Every layer that changes a parameter (the CLI's `--set`, a study's points, a
//! fit's iterates, Python's overrides, an FMU's start values) resolves through
//! [`ScenarioBase::at`].

use std::path::Path;

use super::overrides::{lookup, one_line, Override};
use super::{Scenario, ScenarioError, BUILT_IN};

/// A scenario file's table, parsed once, with its origin for messages and its text.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioBase {
    origin: String,
    text: String,
    table: toml::Table,
}

impl ScenarioBase {
    /// The built-in scenario named `source`, unless a regular *file* of that name exists;
    /// otherwise the file at `source`. A folder never hides a built-in: `flpec run
    /// closed-loop` writes `out/closed-loop/`, and a folder `closed-loop/` in the working
    /// directory (an `--out closed-loop`, say) must not turn the next `flpec run closed-loop`
    /// into "cannot read scenario file closed-loop: Is a directory". A path (anything with a
    /// separator or ending in `.toml`) is never a built-in name, so `./closed-loop` reads the
    /// file. The origin is `built-in scenario NAME` or the path.
    pub fn read(source: &str) -> Result<ScenarioBase, ScenarioError> {
        match BUILT_IN.iter().find(|(n, _)| *n == source) {
            Some((name, text)) if !Path::new(source).is_file() => {
                ScenarioBase::from_toml(&format!("built-in scenario {name}"), text)
            }
            _ => {
                let text = std::fs::read_to_string(source).map_err(|e| ScenarioError::Read {
                    path: source.to_string(),
                    reason: e.to_string(),
                })?;
                ScenarioBase::from_toml(source, &text)
            }
        }
    }

    /// Scenario text (`origin` names it in errors), parsed; malformed TOML is refused here.
    pub fn from_toml(origin: &str, text: &str) -> Result<ScenarioBase, ScenarioError> {
        let table = text
            .parse()
            .map_err(|e: toml::de::Error| ScenarioError::Malformed {
                origin: origin.into(),
                message: one_line(&e.to_string()),
            })?;
        Ok(ScenarioBase {
            origin: origin.into(),
            text: text.into(),
            table,
        })
    }

    /// A resolved scenario as a base: its every value (defaults included), so that
    /// [`at`](Self::at) changes only what the overrides name and [`get`](Self::get) answers
    /// for every key. `origin` names it in errors.
    pub fn of(scenario: &Scenario, origin: &str) -> ScenarioBase {
        ScenarioBase {
            origin: origin.into(),
            text: scenario.to_toml(),
            table: scenario.to_table(),
        }
    }

    /// `built-in scenario NAME`, the path, or what the caller named it.
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// The TOML text it was parsed from.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The parsed table (as written: keys the file leaves out are absent).
    pub fn table(&self) -> &toml::Table {
        &self.table
    }

    /// The table's value at dotted `key` (`"injector.cd_area_m2"`; a section gives its table).
    pub fn get(&self, key: &str) -> Option<&toml::Value> {
        lookup(&self.table, key)
    }

    /// The scenario with `overrides` applied in order, deserialised and validated as a file
    /// holding those values would be. An error caused by an override's key names the override
    /// (`--set KEY=VALUE`, the last one touching the key) instead of the file.
    pub fn at(&self, overrides: &[Override]) -> Result<Scenario, ScenarioError> {
        let mut table = self.table.clone();
        for o in overrides {
            o.apply(&mut table)?;
        }
        Scenario::from_table(&self.origin, table, overrides)
    }
}
