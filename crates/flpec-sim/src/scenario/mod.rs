//! Scenario files: TOML with serde, every key defaulted, `--set KEY=VALUE` overrides by dotted
//! key, validated once at load with errors that name the file or flag, the key, the value and
//! the allowed range.
//!
//! - `schema`'s sections are the file's tables, each a plain serde struct with defaults;
//! - `overrides`: an [`Override`] is a dotted key and a typed TOML value, read from text only
//!   by [`Override::parse`] (the CLI's `--set KEY=VALUE`), applied before deserialising;
//! - `base`: a [`ScenarioBase`] is the parsed table and its origin; [`ScenarioBase::at`] is
//!   the one call that resolves overrides into a validated [`Scenario`] (its docs walk a
//!   parameter from a file, `--set`, study, fit or Python to the right-hand side);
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

use flpec_model::PlantParams;

mod base;
mod convert;
mod error;
mod layout;
mod overrides;
pub mod profile;
mod schema;
mod units;
mod validate;

pub use base::ScenarioBase;
pub use error::ScenarioError;
pub use overrides::{lookup, Override};
pub use schema::{
    ControllerSettings, ControllerType, Faults, HilSettings, Kind, Schedule, SensorSettings,
    SimulationSettings, SupplyPressureSourceSetting, MAX_ACTUATION_DELAY_SAMPLES,
    MIN_DEFAULT_HYSTERESIS_PA, SCENARIO_KEYS,
};

pub use units::{key_info, unit_of_key, KeyInfo, KeyUnit, KEY_UNITS};
pub use validate::numeric_leaves;

use crate::text::one_line;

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
    /// Load a scenario by built-in name or path ([`ScenarioBase::read`]) and apply `--set
    /// KEY=VALUE` flags in order, each read by [`Override::parse`] (the edge where a person
    /// typed them; every other layer builds [`Override`]s and calls [`ScenarioBase::at`]).
    pub fn load(source: &str, flags: &[String]) -> Result<Scenario, ScenarioError> {
        ScenarioBase::read(source)?.at(&Override::parse_all(flags)?)
    }

    /// Parse scenario text (`origin` names it in errors) and apply `--set KEY=VALUE` flags,
    /// as [`load`](Self::load) does.
    pub fn from_toml(
        origin: &str,
        text: &str,
        flags: &[String],
    ) -> Result<Scenario, ScenarioError> {
        ScenarioBase::from_toml(origin, text)?.at(&Override::parse_all(flags)?)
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
        let base = ScenarioBase::of(self, origin);
        let mut overrides = Vec::with_capacity(numbers.len());
        for &(key, v) in numbers {
            let value = match base.get(key) {
                Some(toml::Value::Float(_)) => toml::Value::Float(v),
                Some(toml::Value::Integer(_)) => {
                    if v.fract() != 0.0 || v.abs() > 9.007_199_254_740_992e15 {
                        return Err(bad(key, v, "an integer is expected"));
                    }
                    toml::Value::Integer(v as i64)
                }
                _ => return Err(bad(key, v, "no such numeric key")),
            };
            overrides.push(Override::new(key, value).given_by(origin));
        }
        let mut scenario = base.at(&overrides)?;
        scenario.sections_given = self.sections_given.clone();
        Ok(scenario)
    }

    /// Every value of this scenario (defaults included) as a TOML table: the table of the
    /// file [`to_toml`](Self::to_toml) writes.
    pub fn to_table(&self) -> toml::Table {
        // Serialising plain settings structs to a TOML table cannot fail (no maps with
        // non-string keys, no values TOML lacks); an empty table would only hide keys.
        toml::Table::try_from(self).unwrap_or_default()
    }

    /// This scenario's value at dotted `key` (defaults included; optional settings that are
    /// unset are absent): [`lookup`] on [`to_table`](Self::to_table).
    pub fn get(&self, key: &str) -> Option<toml::Value> {
        lookup(&self.to_table(), key).cloned()
    }

    /// Deserialise and validate a scenario's table; `overrides` are those already applied to
    /// it, which errors name instead of the file where they touch the key.
    fn from_table(
        origin: &str,
        table: toml::Table,
        overrides: &[Override],
    ) -> Result<Scenario, ScenarioError> {
        let origin_of = |key: &str| {
            overrides
                .iter()
                .rev()
                .find(|o| o.touches(key))
                .map_or(origin.to_string(), Override::blame)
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
                ScenarioError::Key {
                    origin: origin_of(&key),
                    key,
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
