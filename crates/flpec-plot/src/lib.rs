//! flpec-plot: the figures of flpec, drawn with plotters as PNG and SVG.
//!
//! - The figure kit: a [`Figure`] is panels of [`Line`]s, [`Markers`] and [`Reference`]
//!   lines described as data (SI values already converted to the axis unit), drawn by
//!   [`write_figure`]; long lines are reduced by [`min_max_decimate`] (the first, smallest,
//!   largest and last sample of each pixel column) before drawing, so every spike survives.
//!   Studies and fits describe their own figures with it, and draw on plotters directly with
//!   the same font ([`ensure_font`], [`FONT_FAMILY`]) where a figure is not lines (heat maps,
//!   bars, a matrix).
//! - [`run`]: a run's figures (the paper's 5, 6 and 8, the air supply's), from the trace type
//!   of flpec-sim's recorders ([`flpec_sim::record::Columns`]) and the summary;
//!   [`RunFigures`] is the [`flpec_sim::output::Figures`] a run's folder is written with.
//!
//! Dependencies point one way: this crate uses flpec-sim (the trace, the summary, the
//! scenario) and plotters; flpec-sim never names it, so the simulator builds without a
//! plotting library. Inside, `run` uses the kit (`figure`, `decimate`, the writers here); the
//! kit uses nothing of `run`.
//!
//! Text is drawn with an embedded DejaVu Sans face (`assets/fonts`), so no system font is
//! needed.
#![warn(missing_docs)]

mod decimate;
mod figure;
pub mod run;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

pub use decimate::min_max_decimate;
pub use figure::{Figure, Line, Markers, Panel, Reference, Shape};
pub use run::{
    energy_parts, write_plots, CyclePoint, PlotInput, RunFigures, SupplyBand, SUPPLY_FIGURES,
};

/// The embedded font (DejaVu Sans Book; licence in `assets/fonts/LICENSE-DejaVu.txt`).
static FONT_REGULAR: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// The font family name every figure asks for; registered once with the embedded face.
pub const FONT_FAMILY: &str = "sans-serif";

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
