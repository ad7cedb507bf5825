//! The engine as a [`Model`]: each point is one scenario run through the library, in this
//! process, with the varied keys applied as typed [`Override`]s of the base scenario's table
//! ([`ScenarioBase::at`]).

use flpec_sim::scenario::{Override, ScenarioBase};
use flpec_sim::{Scenario, ScenarioError, SimError, Summary};

use crate::error::StudyError;
use crate::metrics;
use crate::model::{Evaluation, Model, Point, Status};
use crate::setup::{Draw, SensorSeed, Study, Variable};

/// The one call that runs a scenario for a study: base scenario plus overrides in, summary
/// out. Every study run goes through here (and only here), so a change of the simulation API
/// is a change of this function alone. No trace, events or plots are recorded.
pub fn run_scenario(base: &ScenarioBase, overrides: &[Override]) -> Result<Summary, SimError> {
    let scenario = base.at(overrides)?;
    flpec_sim::batch::summary_only(&scenario)
}

/// The engine model of a study.
pub struct EngineModel {
    base: ScenarioBase,
    sets: Vec<Override>,
    variables: Vec<Variable>,
    sensor_seed: SensorSeed,
    names: Vec<String>,
    /// The base scenario, resolved (with the study's overrides).
    pub scenario: Scenario,
    /// The same as a base: every value, defaults included, for [`base_value`](Self::base_value).
    resolved: ScenarioBase,
}

/// A varied key's value as a TOML value (an integer key's as an integer).
fn toml_number(v: f64, integer: bool) -> toml::Value {
    if integer {
        toml::Value::Integer(v as i64)
    } else {
        toml::Value::Float(v)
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

    /// The same from its parts: base scenario (name or path), its overrides, the varied keys.
    pub fn for_keys(
        source: &str,
        sets: &[Override],
        variables: &[Variable],
        sensor_seed: SensorSeed,
    ) -> Result<EngineModel, StudyError> {
        let base = ScenarioBase::read(source)?;
        let scenario = base.at(sets)?;
        let resolved = ScenarioBase::of(&scenario, base.origin());
        let model = EngineModel {
            base,
            sets: sets.to_vec(),
            variables: variables.to_vec(),
            sensor_seed,
            names: metrics::NAMES.iter().map(|s| s.to_string()).collect(),
            scenario,
            resolved,
        };
        for v in variables {
            let probes: Vec<Override> = match v.draw {
                Draw::Value { integer } => v
                    .distribution
                    .probe_values()
                    .into_iter()
                    .map(|x| Override::new(&v.key, toml_number(x, integer)))
                    .collect(),
                Draw::Misfires { .. } => vec![Override::new(&v.key, vec![0_i64])],
            };
            for probe in probes {
                let sets: Vec<Override> = model.sets.iter().cloned().chain([probe]).collect();
                model.base.at(&sets).map_err(|e| {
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

    /// The overrides of a point (the study's own first).
    pub fn sets_for(&self, point: &Point) -> Vec<Override> {
        let mut sets = self.sets.clone();
        for (i, v) in self.variables.iter().enumerate() {
            match (&v.draw, point.lists.get(i).and_then(Option::as_ref)) {
                (Draw::Misfires { .. }, Some(list)) => {
                    let items: Vec<i64> = list.iter().map(|&s| i64::from(s)).collect();
                    sets.push(Override::new(&v.key, items));
                }
                (Draw::Value { integer }, _) => {
                    sets.push(Override::new(
                        &v.key,
                        toml_number(point.values[i], *integer),
                    ));
                }
                (Draw::Misfires { .. }, None) => {}
            }
        }
        if self.sensor_seed == SensorSeed::PerRun {
            // TOML integers are signed 64-bit: keep the seed within them (a u64 shifted right
            // by one always fits).
            sets.push(Override::new("sensors.seed", (point.seed >> 1) as i64));
        }
        sets
    }

    /// The full scenario of a point, as TOML (valid for `flpec run`).
    pub fn scenario_toml(&self, point: &Point) -> Result<String, ScenarioError> {
        self.base.at(&self.sets_for(point)).map(|s| s.to_toml())
    }

    /// The base scenario's value of a number-valued key (defaults included), if it has one.
    pub fn base_value(&self, key: &str) -> Option<f64> {
        let v = self.resolved.get(key)?;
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
