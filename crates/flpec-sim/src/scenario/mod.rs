//! Scenario files: TOML with serde, every key defaulted, `--set KEY=VALUE` overrides by dotted
//! key, validated once at load with errors that name the file or flag, the key, the value and
//! the allowed range.
//!
//! - `schema`'s sections are the file's tables, each a plain serde struct with defaults;
//! - `overrides` applies `--set KEY=VALUE` by dotted key before deserialising;
//! - `validate` checks every value once, naming the key and its allowed range;
//! - `convert` turns a scenario into what the plant and the controller take;
//! - `layout` writes and reads the file's layout: the scenario's own sections and the plant's
//!   (one [`flpec_model::PlantParams`] in [`Scenario::plant`]) side by side at the top level;
//! - `units` gives a key's unit from its name, and [`key_info`] what its owner says of it.
//!
//! One owner per key: a plant key's range, unit and words are the plant's
//! ([`flpec_model::params::PLANT_KEYS`]), a controller key's the controller crate's
//! (`flpec_control::settings::ITERATIVE_KEYS`, `ON_DEMAND_KEYS`, checked by its
//! `Config::validate`); this module keeps the ranges of its own sections only (`[simulation]`,
//! `[schedule]`, `[sensors]`, `[faults]`, `[hil]`, in `validate`), and the conditions between a
//! controller and the plant. A string-valued key is an enum (`kind`, `controller.type`,
//! `controller.supply_pressure_source`, `injector.source`, `combustion.charge_basis`,
//! `loads[].kind`), so an unknown spelling is refused with the allowed ones; the one string
//! kept as text, `simulation.method`, is checked against the integrator's names (any case).

use std::path::Path;

use flpec_model::PlantParams;

mod convert;
mod error;
mod layout;
mod overrides;
pub mod profile;
mod schema;
mod units;
mod validate;

pub use error::ScenarioError;
pub use schema::{
    ControllerSettings, ControllerType, Faults, HilSettings, Kind, Schedule, SensorSettings,
    SimulationSettings, SupplyPressureSourceSetting, MAX_ACTUATION_DELAY_SAMPLES,
    MIN_DEFAULT_HYSTERESIS_PA, SCENARIO_KEYS,
};

pub use units::{key_info, unit_of_key, KeyInfo, KeyUnit, KEY_UNITS};
pub use validate::numeric_leaves;

use crate::text::one_line;
use overrides::apply_set;

/// The built-in scenarios, name and file text (the files under `scenarios/`).
pub const BUILT_IN: [(&str, &str); 7] = [
    (
        "injection",
        include_str!("../../../../scenarios/injection.toml"),
    ),
    (
        "open-combustion",
        include_str!("../../../../scenarios/open-combustion.toml"),
    ),
    (
        "closed-loop",
        include_str!("../../../../scenarios/closed-loop.toml"),
    ),
    (
        "misfire",
        include_str!("../../../../scenarios/misfire.toml"),
    ),
    (
        "air-supply",
        include_str!("../../../../scenarios/air-supply.toml"),
    ),
    ("fill", include_str!("../../../../scenarios/fill.toml")),
    (
        "load-step",
        include_str!("../../../../scenarios/load-step.toml"),
    ),
];

/// The built-in scenarios' names, comma-separated (for messages).
pub fn built_in_names() -> String {
    BUILT_IN.map(|(name, _)| name).join(", ")
}

/// A scenario's text and where it came from: the one place that decides whether a source
/// names a built-in scenario or a file (the CLI, the studies and the Python package all read
/// through it).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScenarioText {
    /// `built-in scenario NAME`, or the path (for messages).
    pub origin: String,
    /// The TOML text.
    pub text: String,
}

impl ScenarioText {
    /// The built-in scenario named `source`, unless a regular *file* of that name exists;
    /// otherwise the file at `source`. A folder never hides a built-in: `flpec run
    /// closed-loop` writes `out/closed-loop/`, and a folder `closed-loop/` in the working
    /// directory (an `--out closed-loop`, say) must not turn the next `flpec run closed-loop`
    /// into "cannot read scenario file closed-loop: Is a directory". A path (anything with a
    /// separator or ending in `.toml`) is never a built-in name, so `./closed-loop` reads the
    /// file.
    pub fn read(source: &str) -> Result<ScenarioText, ScenarioError> {
        match BUILT_IN.iter().find(|(n, _)| *n == source) {
            Some((name, text)) if !Path::new(source).is_file() => Ok(ScenarioText {
                origin: format!("built-in scenario {name}"),
                text: text.to_string(),
            }),
            _ => std::fs::read_to_string(source)
                .map(|text| ScenarioText {
                    origin: source.to_string(),
                    text,
                })
                .map_err(|e| ScenarioError::Read {
                    path: source.to_string(),
                    reason: e.to_string(),
                }),
        }
    }
}

/// A whole scenario file.
///
/// The plant's sections are one [`PlantParams`] here and top-level tables in the file
/// (`[piston]`, `[gas]`, ... beside `[simulation]` and `[controller]`): module `layout` writes
/// and reads that layout, so a new plant section is added in `flpec-model` alone.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Scenario name, used for the default output folder.
    pub name: String,
    /// One line on what it shows.
    pub description: String,
    /// What it simulates.
    pub kind: Kind,
    /// `[simulation]`
    pub simulation: SimulationSettings,
    /// `[schedule]` (injection and open-combustion).
    pub schedule: Schedule,
    /// The plant: `[ambient]`, `[supply]`, `[gas]`, ..., `[[loads]]`, ..., `[flow]`, each a
    /// top-level table of the file ([`PlantParams::SECTIONS`]).
    pub plant: PlantParams,
    /// `[sensors]`
    pub sensors: SensorSettings,
    /// `[controller]`
    pub controller: ControllerSettings,
    /// `[faults]`
    pub faults: Faults,
    /// `[hil]` (left out of a written file when every key has its default).
    pub hil: HilSettings,
    /// The sections the file and the `--set` flags gave (for the warnings about sections a
    /// scenario's kind or controller ignores); not part of the file format.
    pub sections_given: Vec<String>,
    /// Each profile load's demand `(t_s, mdot_kg_per_s)` rows, read at load from its CSV
    /// (empty for other loads); not part of the file format.
    pub load_profiles: Vec<Vec<(f64, f64)>>,
}

impl Scenario {
    /// Load a scenario by built-in name or path ([`ScenarioText::read`]), apply `--set`
    /// overrides in order, validate.
    pub fn load(source: &str, sets: &[String]) -> Result<Scenario, ScenarioError> {
        let ScenarioText { origin, text } = ScenarioText::read(source)?;
        Self::from_toml(&origin, &text, sets)
    }

    /// Parse scenario text (`origin` names it in errors), apply overrides, validate.
    pub fn from_toml(origin: &str, text: &str, sets: &[String]) -> Result<Scenario, ScenarioError> {
        let mut table: toml::Table =
            text.parse()
                .map_err(|e: toml::de::Error| ScenarioError::Malformed {
                    origin: origin.into(),
                    message: one_line(&e.to_string()),
                })?;
        let mut set_keys = Vec::new();
        for flag in sets {
            set_keys.push((apply_set(&mut table, flag)?, flag.clone()));
        }
        Self::from_table(origin, table, &set_keys)
    }

    /// This scenario with numeric keys changed (dotted key, value), deserialised and validated
    /// as a file with those values would be (an FMU's start values): an unknown key, a value
    /// of the wrong type or out of range is the same error as in a file, naming the key and
    /// the allowed range; `origin` names where the values came from. A key that holds an
    /// integer takes only an integral value. The sections the original named are kept.
    pub fn with_numbers(
        &self,
        origin: &str,
        numbers: &[(&str, f64)],
    ) -> Result<Scenario, ScenarioError> {
        let bad = |key: &str, v: f64, message: &str| ScenarioError::Key {
            origin: origin.into(),
            key: key.into(),
            message: format!("{message} (got {})", validate::compact(v)),
        };
        let Ok(toml::Value::Table(mut table)) = toml::Value::try_from(self) else {
            return Err(bad("", f64::NAN, "the scenario cannot be serialised"));
        };
        for &(key, v) in numbers {
            let mut parts = key.split('.').peekable();
            let mut t = &mut table;
            let leaf = loop {
                let Some(p) = parts.next() else {
                    return Err(bad(key, v, "empty key"));
                };
                if parts.peek().is_none() {
                    break t.get_mut(p);
                }
                match t.get_mut(p) {
                    Some(toml::Value::Table(inner)) => t = inner,
                    _ => return Err(bad(key, v, "no such numeric key")),
                }
            };
            match leaf {
                Some(leaf @ toml::Value::Float(_)) => *leaf = toml::Value::Float(v),
                Some(leaf @ toml::Value::Integer(_)) => {
                    if v.fract() != 0.0 || v.abs() > 9.007_199_254_740_992e15 {
                        return Err(bad(key, v, "an integer is expected"));
                    }
                    *leaf = toml::Value::Integer(v as i64);
                }
                _ => return Err(bad(key, v, "no such numeric key")),
            }
        }
        let mut scenario = Self::from_table(origin, table, &[])?;
        scenario.sections_given = self.sections_given.clone();
        Ok(scenario)
    }

    /// Deserialise and validate a scenario's table; `set_keys` are the `--set` flags already
    /// applied (key, flag), which errors name instead of the file where they apply.
    fn from_table(
        origin: &str,
        table: toml::Table,
        set_keys: &[(String, String)],
    ) -> Result<Scenario, ScenarioError> {
        let origin_of = |key: &str| {
            set_keys
                .iter()
                .rev()
                .find(|(k, _)| {
                    k == key
                        || key.starts_with(&format!("{k}."))
                        || k.starts_with(&format!("{key}."))
                })
                .map_or(origin.to_string(), |(_, f)| format!("--set {f}"))
        };
        let sections_given: Vec<String> = table
            .iter()
            .filter(|(_, v)| v.is_table())
            .map(|(k, _)| k.clone())
            .collect();
        let mut scenario: Scenario = serde_path_to_error::deserialize(toml::Value::Table(table))
            .map_err(|e| {
                let key = e.path().to_string();
                let message = one_line(&e.inner().to_string());
                let full_key = key.clone();
                ScenarioError::Key {
                    origin: origin_of(&full_key),
                    key: full_key,
                    message,
                }
            })?;
        scenario.sections_given = sections_given;
        scenario.load_profiles = profile::read_profiles(origin, &scenario.plant.loads)?;
        scenario.validate().map_err(|e| match e {
            ScenarioError::Range {
                key,
                value,
                allowed,
                ..
            } => ScenarioError::Range {
                origin: origin_of(&key),
                key,
                value,
                allowed,
            },
            other => other,
        })?;
        Ok(scenario)
    }

    /// A scenario of `kind` with every default (no file): what a scenario's values are
    /// compared with.
    pub fn default_for(kind: Kind) -> Scenario {
        Scenario {
            name: String::new(),
            description: String::new(),
            kind,
            simulation: Default::default(),
            schedule: Default::default(),
            plant: PlantParams::default(),
            sensors: Default::default(),
            controller: Default::default(),
            faults: Default::default(),
            hil: Default::default(),
            sections_given: Vec::new(),
            load_profiles: Vec::new(),
        }
    }

    /// The name made safe as a folder name: letters, digits, `-`, `_` and `.` kept, anything
    /// else `_`, no leading `.`; `"scenario"` if nothing is left. `out/<this>` is the default
    /// output folder, so a name can never point outside `out/`.
    pub fn file_name(&self) -> String {
        let s: String = self
            .name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let s = s.trim_start_matches('.');
        if s.is_empty() {
            "scenario".into()
        } else {
            s.into()
        }
    }

    /// The fully resolved scenario as TOML (valid as a scenario file).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"))
    }
}
