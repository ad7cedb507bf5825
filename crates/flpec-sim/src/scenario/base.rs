//! [`ScenarioBase`]: a scenario's parsed table and where it came from, resolved at any list of
//! [`Override`]s. Every layer that changes a parameter (the CLI's `--set`, a study's points, a
//! fit's iterates, Python's overrides, an FMU's start values) resolves through
//! [`ScenarioBase::at`].

use std::path::Path;

use super::overrides::{lookup, Override};
use super::{Scenario, ScenarioError, BUILT_IN};
use crate::text::one_line;

/// A scenario file's table, parsed once, with its origin for messages and its text.
///
/// # The walk of a parameter: `injector.cd_area_m2` from where a person gives it to the
/// right-hand side
///
/// The value is text only where a person typed it; from the first step on it is a typed
/// [`toml::Value`] (here a `Float`), then an `f64` field.
///
/// 1. **Where it is given** (one of five doors):
///    - a scenario file, `[injector] cd_area_m2 = 6.5e-7`: [`ScenarioBase::read`] (or
///      [`ScenarioBase::from_toml`]) parses the file into the table once;
///    - `flpec run closed-loop --set injector.cd_area_m2=6.5e-7`: `flpec-cli/src/main.rs`
///      `load` calls [`Scenario::load`], where [`Override::parse`] (`scenario/overrides.rs`)
///      turns the flag into `Override { key, value: Float(6.5e-7) }`, the only reading of text;
///    - a study's `[[vary]] key = "injector.cd_area_m2"` (or `--vary`):
///      `flpec-study/src/setup/vary.rs` `Vary::variable` makes a `Variable`;
///      `flpec-study/src/engine.rs`
///      `EngineModel::sets_for` builds `Override::new(key, Float(x))` for each drawn point and
///      `run_scenario` calls [`ScenarioBase::at`];
///    - a fit's `--param injector.cd_area_m2=3e-7:1.3e-6`: `flpec-fit/src/spec.rs`
///      `ParamArg::parse` reads the bounds; `flpec-fit/src/problem.rs` `Problem::new` reads
///      the start value with [`ScenarioBase::get`], and `Problem::sets_for` /
///      `Problem::scenario_at` put each iterate `x` as `Override::new(key, x)` through
///      [`ScenarioBase::at`];
///    - Python, `flpec.run("closed-loop", {"injector.cd_area_m2": 6.5e-7})`:
///      `python/src/values.rs` `to_toml` / `override_of` types the Python float as
///      `Float(6.5e-7)`, and `python/src/scenario.rs` `PyScenario::build` calls
///      [`ScenarioBase::at`].
/// 2. **Applied**: [`ScenarioBase::at`] clones the table and `Override::apply`
///    (`scenario/overrides.rs`) puts the value at its dotted key.
/// 3. **Deserialised and checked**: `Scenario::from_table` (`scenario/mod.rs`) deserialises the
///    table (the plant sections through `scenario/layout.rs`) into `Scenario.plant.injector`, a
///    `flpec_model::params::Injector` whose `cd_area_m2: f64` holds the number, and runs the
///    range checks, the key's own range from its one owner (the rows of
///    `flpec-model/src/params/keys.rs`, checked by `PlantParams::validate` in `params/mod.rs`);
///    an error names the override that set the key (`--set
///    KEY=VALUE`, or the origin given by [`Override::given_by`]).
/// 4. **To the plant**: `run::plant_for` (`run/mod.rs`) hands `Scenario.plant`, the
///    `PlantParams`, to `flpec_model::Plant::new` (`flpec-model/src/plant/mod.rs`), which
///    builds the `flpec_model::engine::Engine` holding them.
/// 5. **The right-hand side**: `Engine::derivatives` (`flpec-model/src/engine/system.rs`)
///    calls `Engine::evaluate` / `evaluate_on` (`flpec-model/src/engine/evaluate.rs`), where
///    `prm.injector.cd_area_m2` is the effective area of the injector's orifice law
///    (`law_supply.mass_flow_kg_per_s`, giving `mdot_inj` [kg/s]).
///
/// The FMU's start values take the same road from step 2: `Scenario::with_numbers` makes
/// each an `Override` given by `start value` on [`ScenarioBase::of`] the resolved scenario.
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
