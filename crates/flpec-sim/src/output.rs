//! A run with its files: `trace.csv`, `events.csv`, `summary.json` and `plots/` in a folder.

use std::path::{Path, PathBuf};

use crate::plots::{write_plots, CyclePoint, PlotInput};
use crate::record::{EventsCsv, Memory, SummaryJson, TraceCsv};
use crate::run::{run, Observer, SimError};
use crate::scenario::Scenario;
use crate::summary::Summary;

/// What [`run_to_dir`] produced.
pub struct RunFiles {
    /// The summary (also in `summary.json`).
    pub summary: Summary,
    /// Plot files written.
    pub plots: Vec<PathBuf>,
}

/// Run `scenario` and write its outputs into `dir` (created if missing). `extra` recorders
/// (a progress bar) are fed too. Plots are drawn unless `plots` is false; a failed run's
/// plots are marked incomplete.
pub fn run_to_dir(
    scenario: &Scenario,
    dir: &Path,
    plots: bool,
    extra: &mut [&mut dyn Observer],
) -> Result<RunFiles, SimError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| std::io::Error::new(e.kind(), format!("{}: {e}", dir.display())))?;
    let mut trace = TraceCsv::create(&dir.join("trace.csv"))?;
    let mut events = EventsCsv::create(&dir.join("events.csv"))?;
    let mut summary_json = SummaryJson::new(&dir.join("summary.json"));
    let mut memory = Memory::default();
    let summary = {
        let mut recorders: Vec<&mut dyn Observer> =
            vec![&mut trace, &mut events, &mut summary_json];
        if plots {
            recorders.push(&mut memory);
        }
        for r in extra.iter_mut() {
            recorders.push(&mut **r);
        }
        run(scenario, &mut recorders)?
    };
    let mut written = Vec::new();
    if plots {
        let cycles: Vec<CyclePoint> = summary
            .cycles
            .iter()
            .flatten()
            .map(|c| CyclePoint {
                index: c.index,
                t_spark_s: c.t_spark_s,
                injection_duration_s: c.injection_duration_s,
                pumped: c.pumped,
            })
            .collect();
        let input = PlotInput {
            scenario: &scenario.name,
            kind: scenario.kind.as_str(),
            trace: &memory.trace,
            cycles: &cycles,
            supply_pressure_pa: scenario.supply.pressure_pa,
            atmosphere_pressure_pa: scenario.ambient.pressure_pa,
            complete: summary.complete,
        };
        written = write_plots(&input, &dir.join("plots"))
            .map_err(|e| SimError::Io(std::io::Error::other(e.to_string())))?;
    }
    Ok(RunFiles {
        summary,
        plots: written,
    })
}
