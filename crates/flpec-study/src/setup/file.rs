//! The study file's grammar (see the [`setup`](super) documentation for a file): TOML read
//! with unknown keys refused, each `[[vary]]` entry read into [`Vary`] and through the one
//! parser [`Vary::variable`], every error naming the file and the entry.

use std::path::Path;

use serde::Deserialize;

use super::study::{SensorSeed, Study};
use super::vary::Vary;
use crate::constraint::Constraint;
use crate::design::Design;
use crate::error::StudyError;
use flpec_sim::text::one_line;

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
    vary: Vec<Vary>,
}

impl Study {
    /// A study from a TOML file (see the [module documentation](self)). A relative scenario
    /// path is taken relative to the file.
    pub fn from_file(path: &Path) -> Result<Study, StudyError> {
        let study = Study::from_file_unchecked(path)?;
        study.check()?;
        Ok(study)
    }

    pub(super) fn from_file_unchecked(path: &Path) -> Result<Study, StudyError> {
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
            None => SensorSeed::default_for(&design),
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
            .map(|(i, v)| {
                v.variable().map_err(|why| {
                    StudyError::bad(format!("{origin}: vary[{i}] ({}): {why}", v.key))
                })
            })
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
            sets: flpec_sim::scenario::Override::parse_all(&file.set)?,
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
}
