//! Figures of the paper drawn from a finished run.
//!
//! The run loop hands [`write_plots`] the recorded trace columns (SI units, names as in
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
//! Axes show engineering units (kPa or MPa, ms, cm³, mm) converted from the SI columns. Long
//! traces are reduced to the first, smallest, largest and last sample of each pixel column
//! before drawing, so every spike of the trace survives.
//!
//! Text is drawn with an embedded DejaVu Sans face (`assets/fonts`), so no system font is
//! needed.

mod decimate;
mod figure;
mod paper;
mod supply;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

pub use decimate::min_max_decimate;
pub use figure::{Figure, Line, Markers, Panel, Reference, Shape};
pub use supply::{energy_parts, STEMS as SUPPLY_FIGURES};

/// The embedded font (DejaVu Sans Book; licence in `assets/fonts/LICENSE-DejaVu.txt`).
static FONT_REGULAR: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The font family name every figure asks for; registered once with the embedded face.
pub const FONT_FAMILY: &str = "sans-serif";

/// A finished run's recorded columns.
///
/// Names are as in `trace.csv` (`"t_s"`, `"pc_pa"`, ...), values in SI units; every column has
/// the same length (one entry per output instant).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Columns {
    /// Column names, in the order of `data`.
    pub names: Vec<String>,
    /// One vector per name, all of the same length.
    pub data: Vec<Vec<f64>>,
}

impl Columns {
    /// The column called `name`, or `None` if the run did not record it.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .and_then(|i| self.data.get(i))
            .map(Vec::as_slice)
    }

    /// Number of rows (the length of the shortest column; 0 without columns).
    pub fn rows(&self) -> usize {
        self.data.iter().map(Vec::len).min().unwrap_or(0)
    }
}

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
    pub energy: Option<crate::summary::CycleEnergy>,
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

/// Why a figure could not be written.
#[derive(thiserror::Error, Debug)]
pub enum PlotError {
    /// The output directory could not be created.
    #[error("cannot create the plot directory {path}: {source}")]
    CreateDir {
        /// The directory.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// Drawing or encoding a figure failed (includes file write errors).
    #[error("cannot write the figure {path}: {message}")]
    Draw {
        /// The file being written.
        path: PathBuf,
        /// The backend's description of the failure.
        message: String,
    },
    /// The embedded font could not be parsed (a broken build, not bad data).
    #[error("the embedded plot font could not be loaded (needed for {path})")]
    Font {
        /// The first file that needed it.
        path: PathBuf,
    },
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

/// Writes one [`Figure`] as `<file_stem>.png` and `<file_stem>.svg` into `dir` (created if
/// missing) and returns the two paths, PNG first. Other crates (design studies) describe
/// their own figures with the same panels, lines and markers as the paper's.
pub fn write_figure(fig: &Figure, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|source| PlotError::CreateDir {
        path: dir.to_path_buf(),
        source,
    })?;
    ensure_font(dir)?;
    let png = dir.join(format!("{}.png", fig.file_stem));
    draw(
        &png,
        BitMapBackend::new(&png, fig.size).into_drawing_area(),
        fig,
        figure::Strokes::Segments,
    )?;
    let svg = dir.join(format!("{}.svg", fig.file_stem));
    draw(
        &svg,
        SVGBackend::new(&svg, fig.size).into_drawing_area(),
        fig,
        figure::Strokes::Polyline,
    )?;
    Ok(vec![png, svg])
}

/// Registers the embedded font under [`FONT_FAMILY`] (once per process), for code that draws
/// on a plotters backend itself; the error names `path`, the figure that needed it.
pub fn ensure_font(path: &Path) -> Result<(), PlotError> {
    if font_registered() {
        Ok(())
    } else {
        Err(PlotError::Font {
            path: path.to_path_buf(),
        })
    }
}

/// Renders `fig` on `root` and writes it out, naming `path` in the error.
fn draw<DB: DrawingBackend>(
    path: &Path,
    root: DrawingArea<DB, Shift>,
    fig: &figure::Figure,
    strokes: figure::Strokes,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    figure::render(&root, fig, strokes)
        .and_then(|()| root.present().map_err(|e| e.to_string()))
        .map_err(|message| PlotError::Draw {
            path: path.to_path_buf(),
            message,
        })
}

/// Registers the embedded face under [`FONT_FAMILY`] once per process (for figures drawn with
/// plotters directly, too); `false` if it would not parse.
pub fn font_registered() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED.get_or_init(|| register_font(FONT_FAMILY, FontStyle::Normal, FONT_REGULAR).is_ok())
}
