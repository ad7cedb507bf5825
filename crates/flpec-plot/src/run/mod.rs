//! A run's figures: the paper's, drawn from a finished run.
//!
//! The run loop hands [`write_plots`] the recorded trace ([`Columns`], SI units, names as in
//! `trace.csv`) and, where a controller ran, one [`CyclePoint`] per controller cycle. The figures
//! depend on the scenario kind:
//!
//! | kind | files (each as `.png` and `.svg`) | paper |
//! |---|---|---|
//! | `injection` | `fig5_injection_pc` | figure 5 |
//! | `open-combustion` | `fig6a_combustion_pc`, `fig6b_heat_release` | figure 6 a, b |
//! | `closed-loop` | `fig8_closed_loop` (six panels) and `fig8a_pc`, `fig8b_pe`, `fig8c_pp`, `fig8d_ve`, `fig8e_xv`, `fig8f_injection` | figure 8 a-f |
//! | anything else | `pc` (combustion chamber pressure) | - |
//! | with a finite reservoir, also | `supply_pressure` (P_r with the set point, band and ±5 %), `supply_flow` (demand, delivered to the loads, 0.5 s running means of the delivery and the pump), `supply_cycle_mass` (charge and air per cycle), `supply_cycle_energy` (stacked bars: where each cycle's `E_c` went) | issue 9 |
//!
//! Plotting never fails because of the data: a column a figure needs but the run did not record
//! is drawn as an empty panel that says so. Only file and drawing errors are reported.
//!
//! Axes show engineering units (kPa or MPa, ms, cm³, mm) converted from the SI columns.
//!
//! [`RunFigures`] is the [`Figures`] that `flpec_sim::output::run_to_dir` is handed by the
//! layers that write a run with its figures (the CLI's `run` and `serve`, the Python package).

mod paper;
mod supply;

use std::path::{Path, PathBuf};

use flpec_sim::output::Figures;
use flpec_sim::record::Columns;
use flpec_sim::scenario::Scenario;
use flpec_sim::summary::Summary;

use crate::{font_registered, write_figure, PlotError};

pub use supply::{energy_parts, STEMS as SUPPLY_FIGURES};

/// One controller cycle, for figure 8f.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CyclePoint {
    /// Cycle number, from 0.
    pub index: u32,
    /// Time of the cycle's spark \[s\].
    pub t_spark_s: f64,
    /// Air/fuel injection duration commanded for the cycle \[s\].
    pub injection_duration_s: f64,
    /// Whether the cycle pumped air into the reservoir; `None` while not yet known (a cycle
    /// still running at the end of the run).
    pub pumped: Option<bool>,
    /// The cycle's energy breakdown (summary.json's per-cycle terms), for the air-supply
    /// figures; `None` where not known.
    pub energy: Option<flpec_sim::summary::CycleEnergy>,
}

/// The controller's band on the reservoir pressure, for the air-supply figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupplyBand {
    /// Set point \[Pa\].
    pub set_point_pa: f64,
    /// Width of the band around it \[Pa\] (pause above `set point + band/2`, resume below
    /// `set point - band/2`).
    pub band_pa: f64,
}

/// Everything [`write_plots`] needs from a finished (or failed) run.
#[derive(Debug, Clone, Copy)]
pub struct PlotInput<'a> {
    /// Scenario name, shown in the titles.
    pub scenario: &'a str,
    /// Scenario kind: `"injection"`, `"open-combustion"` or `"closed-loop"`; any other kind gets
    /// a generic combustion chamber pressure figure.
    pub kind: &'a str,
    /// The recorded trace.
    pub trace: &'a Columns,
    /// Controller cycles (empty without a controller).
    pub cycles: &'a [CyclePoint],
    /// Reservoir (supply) pressure P_s \[Pa\], the reference line of the pump chamber plot.
    pub supply_pressure_pa: f64,
    /// Atmospheric pressure P_atm \[Pa\].
    pub atmosphere_pressure_pa: f64,
    /// With a finite reservoir: its band, and the four air-supply figures are drawn too.
    pub supply: Option<SupplyBand>,
    /// `false` when the run stopped part-way: every figure's title then says
    /// `INCOMPLETE RUN (stopped at t = ... s)`.
    pub complete: bool,
}

/// Writes a PNG and an SVG for each figure of `input.kind` into `dir` (created if missing) and
/// returns the paths written, PNG before SVG for each figure.
///
/// See the [module documentation](self) for the files per kind.
pub fn write_plots(input: &PlotInput, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|source| PlotError::CreateDir {
        path: dir.to_path_buf(),
        source,
    })?;
    if !font_registered() {
        return Err(PlotError::Font {
            path: dir.to_path_buf(),
        });
    }
    let figures = paper::figures_for(input);
    let mut written = Vec::with_capacity(2 * figures.len());
    for fig in &figures {
        written.extend(write_figure(fig, dir)?);
    }
    Ok(written)
}

/// The paper's figures of a run (and the air supply's, with a finite reservoir), as
/// `flpec_sim::output::run_to_dir` draws them into `plots/`: [`write_plots`] on the run's
/// trace, its controller cycles from the summary and the scenario's pressures and band.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunFigures;

impl RunFigures {
    /// `Some(&RunFigures)` when `plots` is true, as `run_to_dir` takes it (`--no-plots` gives
    /// `None`).
    pub fn when(plots: bool) -> Option<&'static dyn Figures> {
        plots.then_some(&RunFigures)
    }
}

impl Figures for RunFigures {
    fn write(
        &self,
        scenario: &Scenario,
        summary: &Summary,
        trace: &Columns,
        dir: &Path,
    ) -> Result<Vec<PathBuf>, Box<dyn std::error::Error + Send + Sync>> {
        let cycles: Vec<CyclePoint> = summary
            .cycles
            .iter()
            .flatten()
            .map(|c| CyclePoint {
                index: c.index,
                t_spark_s: c.t_spark_s,
                injection_duration_s: c.injection_duration_s,
                pumped: c.pumped,
                energy: c.energy,
            })
            .collect();
        let input = PlotInput {
            scenario: &scenario.name,
            kind: scenario.kind.as_str(),
            trace,
            cycles: &cycles,
            supply_pressure_pa: scenario.plant.supply.pressure_pa,
            atmosphere_pressure_pa: scenario.plant.ambient.pressure_pa,
            // The band the on-demand controller holds, as the scenario resolves it (the
            // summary's supply block reads the same).
            supply: scenario.plant.reservoir.is_finite().then(|| {
                let band = scenario.pulse_pause_config();
                SupplyBand {
                    set_point_pa: band.set_point_pa,
                    band_pa: band.band_pa,
                }
            }),
            complete: summary.complete,
        };
        Ok(write_plots(&input, dir)?)
    }
}
