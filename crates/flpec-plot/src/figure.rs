//! A small description of a figure (panels of lines, markers and reference levels) and its
//! rendering on any plotters backend. The paper's figures are built as data in `paper.rs`; this
//! file knows nothing of the engine.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use crate::decimate::min_max_decimate;
use crate::FONT_FAMILY;

/// Title font size of a figure [px].
const TITLE_PX: u32 = 34;
/// Caption font size of a panel in a multi-panel figure [px].
const PANEL_CAPTION_PX: u32 = 27;
/// Axis description font size [px].
const AXIS_DESC_PX: u32 = 24;
/// Tick label and legend font size [px].
const LABEL_PX: u32 = 20;
/// Line spacing of one legend entry [px] (font plus plotters' row gap), used to leave room
/// above the data for the legend.
const LEGEND_ROW_PX: f64 = 30.0;
/// Colour of the warning line of an incomplete run.
pub const WARNING: RGBColor = RGBColor(200, 0, 0);

/// One image: a title (and an optional red warning line under it) over a grid of panels.
pub struct Figure {
    /// File name without extension.
    pub file_stem: String,
    /// Title line.
    pub title: String,
    /// Second title line in red (the incomplete-run notice), if any.
    pub warning: Option<String>,
    /// Image size \[px\].
    pub size: (u32, u32),
    /// Grid of panels: (rows, columns), filled row by row.
    pub grid: (usize, usize),
    /// The panels.
    pub panels: Vec<Panel>,
}

/// One set of axes.
#[derive(Clone, Default)]
pub struct Panel {
    /// Caption above the axes (used in multi-panel figures).
    pub caption: Option<String>,
    /// Horizontal axis description, with unit.
    pub x_label: String,
    /// Vertical axis description, with unit.
    pub y_label: String,
    /// Polylines, drawn in order (later ones on top).
    pub lines: Vec<Line>,
    /// Scatter sets, drawn after the lines.
    pub markers: Vec<Markers>,
    /// Dashed horizontal reference levels across the whole panel.
    pub references: Vec<Reference>,
    /// Shown in the middle of the panel (e.g. "pe_pa not recorded in this run").
    pub note: Option<String>,
    /// The horizontal axis counts things (cycle index): integer ticks only.
    pub x_integer: bool,
}

/// A polyline in data coordinates (already in the axis units).
#[derive(Clone)]
pub struct Line {
    /// Legend entry; `None` keeps it out of the legend.
    pub label: Option<String>,
    /// Horizontal coordinates, non-decreasing.
    pub x: Vec<f64>,
    /// Vertical coordinates.
    pub y: Vec<f64>,
    /// Colour, with alpha.
    pub color: RGBAColor,
    /// Stroke width \[px\].
    pub width: u32,
}

/// Marker shapes of a scatter set.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Shape {
    /// Filled circle.
    Circle,
    /// Filled triangle.
    Triangle,
    /// Diagonal cross.
    Cross,
}

/// A scatter set in data coordinates.
#[derive(Clone)]
pub struct Markers {
    /// Legend entry.
    pub label: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub color: RGBColor,
    /// Shape.
    pub shape: Shape,
}

/// A dashed horizontal line at `y`.
#[derive(Clone)]
pub struct Reference {
    /// Legend entry (empty: none).
    pub label: String,
    /// Level, in the axis unit.
    pub y: f64,
    /// Colour.
    pub color: RGBColor,
}

/// How lines are handed to the backend.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Strokes {
    /// One polyline per line (compact; right for SVG, which joins thick lines itself).
    Polyline,
    /// One two-point segment per pair of points: plotters' bitmap rasteriser draws thick
    /// polylines with miter joins that shoot far outside the chart at sharp turns
    /// (plotters-rs/plotters#549, open); separate segments have no joins.
    Segments,
}

/// Draws `fig` on `root` (fills the background first). Errors are the backend's, as text.
pub fn render<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure,
    strokes: Strokes,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    // ab_glyph places glyph tops a little above the nominal text box: keep them off the edge.
    let mut area = root
        .margin(12, 0, 0, 0)
        .titled(
            &fig.title,
            (FONT_FAMILY, TITLE_PX).into_font().color(&BLACK),
        )
        .map_err(|e| e.to_string())?;
    if let Some(w) = &fig.warning {
        area = area
            .titled(w, (FONT_FAMILY, TITLE_PX).into_font().color(&WARNING))
            .map_err(|e| e.to_string())?;
    }
    let cells = area.split_evenly(fig.grid);
    for (panel, cell) in fig.panels.iter().zip(cells.iter()) {
        draw_panel(cell, panel, strokes).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The finite extent of a set of values, or `None` if there is none.
fn extent(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Widens a degenerate range so plotters can lay out ticks.
fn widen(lo: f64, hi: f64) -> (f64, f64) {
    if hi > lo {
        (lo, hi)
    } else {
        let pad = if lo == 0.0 { 1.0 } else { lo.abs() * 0.05 };
        (lo - pad, hi + pad)
    }
}

/// Number of decimals that make ticks `step` apart distinct and no longer than needed.
fn decimals_for(step: f64) -> usize {
    if !(step.is_finite() && step > 0.0) {
        return 0;
    }
    (-step.log10().floor()).clamp(0.0, 6.0) as usize
}

/// Tick label formatter for an axis spanning `span` with about `ticks` ticks.
fn tick_format(span: f64, ticks: usize) -> impl Fn(&f64) -> String {
    let decimals = decimals_for(span / ticks.max(1) as f64);
    move |v: &f64| {
        let s = format!("{:.*}", decimals, v);
        // Avoid "-0" / "-0.0" at the origin.
        if s.trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            s.trim_start_matches('-').to_string()
        } else {
            s
        }
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    strokes: Strokes,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let x_ext = extent(
        panel.lines.iter().flat_map(|l| l.x.iter().copied()).chain(
            panel
                .markers
                .iter()
                .flat_map(|m| m.points.iter().map(|p| p.0)),
        ),
    );
    let y_ext = extent(
        panel
            .lines
            .iter()
            .flat_map(|l| l.y.iter().copied())
            .chain(
                panel
                    .markers
                    .iter()
                    .flat_map(|m| m.points.iter().map(|p| p.1)),
            )
            .chain(panel.references.iter().map(|r| r.y)),
    );
    let (mut x0, mut x1) = x_ext.unwrap_or((0.0, 1.0));
    if panel.x_integer {
        x0 -= 0.5;
        x1 += 0.5;
    }
    let (x0, x1) = widen(x0, x1);
    let (y_lo, y_hi) = widen(y_ext.map_or(0.0, |e| e.0), y_ext.map_or(1.0, |e| e.1));

    let legend_rows = panel.lines.iter().filter(|l| l.label.is_some()).count()
        + panel.markers.len()
        + panel
            .references
            .iter()
            .filter(|r| !r.label.is_empty())
            .count();

    let (w_px, h_px) = area.dim_in_pixel();
    let caption_px = if panel.caption.is_some() {
        PANEL_CAPTION_PX as f64 * 1.6
    } else {
        0.0
    };
    // Height of the plotting rectangle: the cell minus caption, bottom label area and margins.
    let plot_h = (h_px as f64 - caption_px - 80.0 - 30.0).max(50.0);
    // Leave the top of the axes free for the legend (upper right) so it covers no data.
    let legend_px = if legend_rows > 0 {
        legend_rows as f64 * LEGEND_ROW_PX + 20.0
    } else {
        0.0
    };
    let headroom = (legend_px / plot_h).clamp(0.04, 0.6);
    let data_span = y_hi - y_lo;
    let y0 = y_lo - 0.06 * data_span;
    let y1 = y_hi + data_span * headroom / (1.0 - headroom);

    let mut builder = ChartBuilder::on(area);
    builder
        .margin_top(10)
        .margin_right(30)
        .margin_left(10)
        .margin_bottom(10)
        .x_label_area_size(70)
        .y_label_area_size(110);
    if let Some(c) = &panel.caption {
        builder.caption(c, (FONT_FAMILY, PANEL_CAPTION_PX));
    }
    let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1)?;

    let x_ticks = if panel.x_integer {
        ((x1 - x0).ceil() as usize + 1).clamp(2, 11)
    } else {
        10
    };
    let x_fmt = if panel.x_integer {
        Box::new(|v: &f64| format!("{:.0}", v)) as Box<dyn Fn(&f64) -> String>
    } else {
        Box::new(tick_format(x1 - x0, x_ticks))
    };
    let y_fmt = tick_format(y1 - y0, 10);
    chart
        .configure_mesh()
        .x_labels(x_ticks)
        .y_labels(10)
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style((FONT_FAMILY, LABEL_PX))
        .axis_desc_style((FONT_FAMILY, AXIS_DESC_PX))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(200, 200, 200))
        .draw()?;

    // Two samples per pixel column bucket keeps the envelope exact at the drawn resolution.
    let buckets = (w_px as usize).max(100);
    for line in &panel.lines {
        let pts = min_max_decimate(&line.x, &line.y, (x0, x1), buckets);
        let style = ShapeStyle {
            color: line.color,
            filled: false,
            stroke_width: line.width,
        };
        let series = match strokes {
            Strokes::Polyline => chart.draw_series(LineSeries::new(pts, style))?,
            Strokes::Segments => chart.draw_series(
                pts.windows(2)
                    .map(|w| PathElement::new(vec![w[0], w[1]], style)),
            )?,
        };
        if let Some(label) = &line.label {
            series.label(label.as_str()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 30, y)], style.stroke_width(3))
            });
        }
    }
    for r in &panel.references {
        let style = ShapeStyle {
            color: r.color.to_rgba(),
            filled: false,
            stroke_width: 2,
        };
        let series = chart.draw_series(DashedLineSeries::new(
            vec![(x0, r.y), (x1, r.y)],
            12,
            8,
            style,
        ))?;
        // An empty label keeps a second level of the same kind (a band's lower edge) out of
        // the legend.
        if !r.label.is_empty() {
            series.label(r.label.as_str()).legend(move |(x, y)| {
                DashedPathElement::new(vec![(x, y), (x + 30, y)], 8, 5, style)
            });
        }
    }
    for m in &panel.markers {
        let style = m.color.filled();
        let size = 7;
        let series = match m.shape {
            Shape::Circle => chart.draw_series(
                m.points
                    .iter()
                    .map(|&p| Circle::new(p, size, style).into_dyn()),
            )?,
            Shape::Triangle => chart.draw_series(
                m.points
                    .iter()
                    .map(|&p| TriangleMarker::new(p, size + 2, style).into_dyn()),
            )?,
            Shape::Cross => chart.draw_series(
                m.points
                    .iter()
                    .map(|&p| Cross::new(p, size, m.color.stroke_width(3)).into_dyn()),
            )?,
        };
        let shape = m.shape;
        let color = m.color;
        series.label(m.label.as_str()).legend(move |(x, y)| {
            let c = (x + 15, y);
            match shape {
                Shape::Circle => Circle::new(c, size, color.filled()).into_dyn(),
                Shape::Triangle => TriangleMarker::new(c, size + 2, color.filled()).into_dyn(),
                Shape::Cross => Cross::new(c, size, color.stroke_width(3)).into_dyn(),
            }
        });
    }
    if legend_rows > 0 {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .margin(10)
            .legend_area_size(40)
            .label_font((FONT_FAMILY, LABEL_PX))
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(150, 150, 150))
            .draw()?;
    }
    if let Some(note) = &panel.note {
        let style = TextStyle::from((FONT_FAMILY, AXIS_DESC_PX).into_font())
            .color(&RGBColor(120, 120, 120))
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Center,
            ));
        let plot = chart.plotting_area();
        let (pw, ph) = plot.dim_in_pixel();
        plot.strip_coord_spec().draw(&Text::new(
            note.as_str(),
            ((pw / 2) as i32, (ph / 2) as i32),
            style,
        ))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_have_just_enough_decimals() {
        assert_eq!(tick_format(1000.0, 10)(&200.0), "200");
        assert_eq!(tick_format(1.0, 10)(&0.3), "0.3");
        assert_eq!(tick_format(0.05, 10)(&0.025), "0.025");
        assert_eq!(tick_format(1.0, 10)(&-0.0001), "0.0");
    }
}
