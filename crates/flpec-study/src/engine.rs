//! The engine as a [`Model`]: each point is one scenario run through the library, in this
//! process, with the varied keys applied as `--set KEY=VALUE` overrides.

use flpec_sim::{Scenario, ScenarioError, SimError, Summary};

use crate::error::StudyError;
use crate::metrics;
use crate::model::{Evaluation, Model, Point, Status};
use crate::setup::{Draw, SensorSeed, Study, Variable};

/// The one call that runs a scenario for a study: base scenario text plus `KEY=VALUE`
/// overrides in, summary out. Every study run goes through here (and only here), so a change
/// of the simulation API is a change of this function alone. No trace, events or plots are
/// recorded.
pub fn run_scenario(base: &BaseScenario, sets: &[String]) -> Result<Summary, SimError> {
    let scenario = Scenario::from_toml(&base.origin, &base.text, sets)?;
    flpec_sim::batch::summary_only(&scenario)
}

/// A base scenario as text (built-in or read once from its file), with its origin for
/// messages.
#[derive(Clone, Debug)]
pub struct BaseScenario {
    /// `built-in scenario NAME` or the path.
    pub origin: String,
    /// The TOML text.
    pub text: String,
}

impl BaseScenario {
    /// Read a built-in scenario by name, or a file.
    pub fn load(source: &str) -> Result<BaseScenario, ScenarioError> {
        let flpec_sim::scenario::ScenarioText { origin, text } =
            flpec_sim::scenario::ScenarioText::read(source)?;
        Ok(BaseScenario { origin, text })
    }
}

/// The engine model of a study.
pub struct EngineModel {
    base: BaseScenario,
    sets: Vec<String>,
    variables: Vec<Variable>,
    sensor_seed: SensorSeed,
    names: Vec<String>,
    /// The base scenario, resolved (with the study's `--set`s).
    pub scenario: Scenario,
}

/// A number as a TOML value for `--set` (integers without a decimal point).
fn toml_number(v: f64, integer: bool) -> String {
    if integer {
        format!("{}", v as i64)
    } else {
        // Debug keeps every digit and uses an exponent for small and large magnitudes,
        // both of which TOML reads back exactly.
        format!("{v:?}")
    }
}

impl EngineModel {
    /// Load the base scenario and check every varied key against it: each key must exist and
    /// take the bounds of its range (or the centre of its distribution). The error names the
    /// key and the value.
    pub fn new(study: &Study) -> Result<EngineModel, StudyError> {
        EngineModel::for_keys(
            &study.scenario,
            &study.sets,
            &study.variables,
            study.sensor_seed,
        )
    }

    /// The same from its parts: base scenario (name or path), its `--set`s, the varied keys.
    pub fn for_keys(
        source: &str,
        sets: &[String],
        variables: &[Variable],
        sensor_seed: SensorSeed,
    ) -> Result<EngineModel, StudyError> {
        let base = BaseScenario::load(source)?;
        let scenario = Scenario::from_toml(&base.origin, &base.text, sets)?;
        let model = EngineModel {
            base,
            sets: sets.to_vec(),
            variables: variables.to_vec(),
            sensor_seed,
            names: metrics::NAMES.iter().map(|s| s.to_string()).collect(),
            scenario,
        };
        for v in variables {
            let probes: Vec<Vec<String>> = match v.draw {
                Draw::Value { integer } => v
                    .distribution
                    .probe_values()
                    .into_iter()
                    .map(|x| vec![format!("{}={}", v.key, toml_number(x, integer))])
                    .collect(),
                Draw::Misfires { .. } => vec![vec![format!("{}=[0]", v.key)]],
            };
            for probe in probes {
                let sets: Vec<String> = model.sets.iter().cloned().chain(probe.clone()).collect();
                Scenario::from_toml(&model.base.origin, &model.base.text, &sets).map_err(|e| {
                    StudyError::bad(format!(
                        "--vary {}: {}",
                        v.key,
                        e.to_string().replacen("--set ", "value ", 1)
                    ))
                })?;
            }
        }
        Ok(model)
    }

    /// The `--set` overrides of a point (the study's own first).
    pub fn sets_for(&self, point: &Point) -> Vec<String> {
        let mut sets = self.sets.clone();
        for (i, v) in self.variables.iter().enumerate() {
            match (&v.draw, point.lists.get(i).and_then(Option::as_ref)) {
                (Draw::Misfires { .. }, Some(list)) => {
                    let items: Vec<String> = list.iter().map(u32::to_string).collect();
                    sets.push(format!("{}=[{}]", v.key, items.join(", ")));
                }
                (Draw::Value { integer }, _) => {
                    sets.push(format!(
                        "{}={}",
                        v.key,
                        toml_number(point.values[i], *integer)
                    ));
                }
                (Draw::Misfires { .. }, None) => {}
            }
        }
        if self.sensor_seed == SensorSeed::PerRun {
            // TOML integers are signed 64-bit: keep the seed within them.
            sets.push(format!("sensors.seed={}", point.seed >> 1));
        }
        sets
    }

    /// The full scenario of a point, as TOML (valid for `flpec run`).
    pub fn scenario_toml(&self, point: &Point) -> Result<String, ScenarioError> {
        Scenario::from_toml(&self.base.origin, &self.base.text, &self.sets_for(point))
            .map(|s| s.to_toml())
    }

    /// The base scenario's value of a number-valued key, if it has one.
    pub fn base_value(&self, key: &str) -> Option<f64> {
        let mut v = toml::Value::try_from(&self.scenario).ok()?;
        for part in key.split('.') {
            v = v.as_table()?.get(part)?.clone();
        }
        v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
    }
}

impl Model for EngineModel {
    fn metrics(&self) -> &[String] {
        &self.names
    }

    fn evaluate(&self, point: &Point) -> Evaluation {
        let sets = self.sets_for(point);
        let wall = std::time::Instant::now();
        let outcome = run_scenario(&self.base, &sets);
        let wall_time_s = wall.elapsed().as_secs_f64();
        let n = self.names.len();
        let mut e = match outcome {
            Ok(summary) => Evaluation {
                status: if summary.complete {
                    Status::Ok
                } else {
                    Status::Incomplete
                },
                message: summary.failure.clone().unwrap_or_default(),
                warnings: metrics::warnings(&summary),
                metrics: metrics::from_summary(&summary),
                wall_time_s,
            },
            Err(e) => Evaluation::failed(n, e.to_string()),
        };
        e.wall_time_s = wall_time_s;
        e
    }
}
