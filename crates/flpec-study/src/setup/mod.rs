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
//!
//! The grammars and the checks live apart, by concern:
//! - [`distribution`]: how a value follows from its design coordinate;
//! - [`variable`]: one varied key and its one check, [`Variable::checked`];
//! - [`vary`]: the one parser of a varied key, [`Vary::variable`], behind both grammars;
//! - [`file`](mod@file): the study file's grammar; [`flag`]: the command line's;
//! - [`study`]: the resolved [`Study`] and its checks; here, [`Study::resolve`], a file and
//!   the command line together.
//!
//! Imports run down that list: `variable` takes `distribution`; `vary` takes both; `study`
//! takes `variable`; `file` and `flag` take `vary` and `study`; this module takes `file` and
//! `flag`, and none of them imports it.

pub mod distribution;
pub mod file;
pub mod flag;
pub mod study;
pub mod variable;
pub mod vary;

use std::path::Path;

pub use distribution::{inverse_normal_cdf, Distribution};
pub use flag::Overrides;
pub use study::{SensorSeed, Study};
pub use variable::{no_key_twice, Draw, Variable, DEFAULT_SPARKS};
pub use vary::Vary;

use crate::constraint::Constraint;
use crate::design::Design;
use crate::error::StudyError;

impl Study {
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
        study
            .sets
            .extend(flpec_sim::scenario::Override::parse_all(&o.sets)?);
        for flag in &o.varies {
            study.variables.push(Variable::from_flag(flag)?);
        }
        if let Some(d) = &o.design {
            study.design =
                Design::parse(d).map_err(|e| StudyError::bad(format!("--design {d}: {e}")))?;
            if file.is_none() {
                study.sensor_seed = SensorSeed::default_for(&study.design);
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
    fn a_flag_and_a_file_entry_are_read_by_one_parser_into_one_variable() {
        let entry = |text: &str| -> Vary { toml::from_str(text).unwrap() };
        for (flag, file) in [
            ("k.x=0.3:1.2", "key = 'k.x'\nrange = [0.3, 1.2]"),
            (
                "k.x=4e5:9e5:log",
                "key = 'k.x'\nrange = [4e5, 9e5]\nscale = 'log'",
            ),
            ("k.x=1:9:int", "key = 'k.x'\nrange = [1, 9]\ninteger = true"),
            (
                "k.x=normal:1:0.1",
                "key = 'k.x'\ndistribution = 'normal'\nmean = 1\nstd = 0.1",
            ),
            (
                "k.x=lognormal:2:0.5",
                "key = 'k.x'\ndistribution = 'lognormal'\nmedian = 2\nsigma_log = 0.5",
            ),
            ("k.x=0.7", "key = 'k.x'\nvalue = 0.7"),
            ("k.x=misfire:0.1", "key = 'k.x'\nmisfire_probability = 0.1"),
            (
                "k.x=misfire:0:0.2:30",
                "key = 'k.x'\nmisfire_probability = [0, 0.2]\nsparks = 30",
            ),
        ] {
            let from_flag = Variable::from_flag(flag).unwrap();
            assert_eq!(from_flag, entry(file).variable().unwrap(), "{flag}");
        }
        // The same check refuses the same range in both, in the same words.
        let flag = Variable::from_flag("k.x=2:1").unwrap_err().to_string();
        let file = entry("key = 'k.x'\nrange = [2, 1]").variable().unwrap_err();
        assert_eq!(flag, format!("--vary k.x=2:1: {file}"));
    }
}
