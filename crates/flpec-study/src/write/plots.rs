//! The figures a designer reads, each as PNG and SVG in `plots/`:
//!
//! | study | files |
//! |---|---|
//! | one varied key | `metrics_vs_KEY`: a panel per metric, the metric against the key |
//! | 2-D grid | `heatmap_METRIC` per metric and `regions`: the grid's cells coloured by the metric where the engine pumps; cells that fail, never spark, never lift the combustion valve or never pump are grey shades named in the legend, and cells that break a constraint are hatched |
//! | otherwise | `main_effects_METRIC`: the metric against each key (every run, and the mean per tenth of the key's range) |
//! | with sensitivity | `sobol_METRIC`: first- and total-order indices per key as bars, with 95 % intervals |
//! | optimize | `convergence`: best feasible metric so far per start against evaluations |
//!
//! Line figures reuse `flpec_plot`'s figure kit (panels, lines, markers); heat maps and bars are drawn
//! here on plotters directly with the same embedded font. Figures are drawn in parallel.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use rayon::prelude::*;

use flpec_plot::{write_figure, Figure, Line, Markers, Panel, Shape, FONT_FAMILY};

use crate::error::StudyError;
use crate::metrics::{key_label, label};
use crate::optimize::{OptimizeSpec, Sense};
use crate::result::{MetricIndices, OptimizeResult, Row, Status, SweepResult};
use crate::setup::{Study, Variable};

const C_BLUE: RGBColor = RGBColor(31, 119, 180);
const C_ORANGE: RGBColor = RGBColor(230, 110, 0);
const C_LIGHT_BLUE: RGBColor = RGBColor(150, 190, 225);
const PALETTE: [RGBColor; 6] = [
    C_BLUE,
    C_ORANGE,
    RGBColor(30, 150, 40),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Why a cell has no colour, in order of precedence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Region {
    /// The run could not start or stopped early.
    Failed,
    /// No spark fired.
    NoSpark,
    /// Sparks fired but the combustion valve never left its seat.
    ValveNeverLifted,
    /// The valve lifted but no cycle pumped.
    NoPumping,
    /// The engine pumps (the cell takes the metric's colour).
    Pumping,
}

impl Region {
    fn of(row: &Row) -> Region {
        let has = |w: &str| row.warnings.iter().any(|x| x == w);
        if row.status != Status::Ok {
            Region::Failed
        } else if has("no_spark") {
            Region::NoSpark
        } else if has("valve_never_lifted") {
            Region::ValveNeverLifted
        } else if has("no_pumping") {
            Region::NoPumping
        } else {
            Region::Pumping
        }
    }
    fn colour(self) -> RGBColor {
        match self {
            Region::Failed => RGBColor(40, 40, 40),
            Region::NoSpark => RGBColor(110, 110, 110),
            Region::ValveNeverLifted => RGBColor(160, 160, 160),
            Region::NoPumping => RGBColor(215, 215, 215),
            Region::Pumping => RGBColor(70, 160, 110),
        }
    }
    fn label(self) -> &'static str {
        match self {
            Region::Failed => "run failed",
            Region::NoSpark => "never sparks",
            Region::ValveNeverLifted => "combustion valve never lifts",
            Region::NoPumping => "does not pump",
            Region::Pumping => "pumps",
        }
    }
}

/// Viridis (matplotlib's default map), linear between its eight anchor colours.
fn viridis(t: f64) -> RGBColor {
    const ANCHORS: [(u8, u8, u8); 8] = [
        (68, 1, 84),
        (70, 50, 127),
        (54, 92, 141),
        (39, 127, 143),
        (31, 162, 136),
        (74, 194, 110),
        (160, 219, 57),
        (254, 232, 37),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (ANCHORS.len() - 1) as f64;
    let i = (x.floor() as usize).min(ANCHORS.len() - 2);
    let f = x - i as f64;
    let lerp = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (ANCHORS[i], ANCHORS[i + 1]);
    RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

/// Tick text for a value on an axis spanning `span`: just enough decimals to tell ticks
/// apart, and no "-0".
fn tick_text(v: f64, span: f64) -> String {
    let step = span.abs() / 8.0;
    let decimals = if step > 0.0 && step.is_finite() {
        (-step.log10().floor()).clamp(0.0, 6.0) as usize
    } else {
        3
    };
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// Short tick text for a value: 3 significant digits.
fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (2 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
    format!("{v:.digits$}")
}

fn file_safe(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

/// A heat map over a 2-D grid.
struct HeatMap {
    file_stem: String,
    title: String,
    x_label: String,
    y_label: String,
    x_levels: Vec<f64>,
    y_levels: Vec<f64>,
    /// Row-major over (x, y): cell `ix * ny + iy`.
    cells: Vec<Cell>,
    colourbar: Option<(String, f64, f64)>,
    regions_only: bool,
}

#[derive(Clone, Copy)]
struct Cell {
    region: Region,
    value: Option<f64>,
    violates: bool,
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> StudyError {
    StudyError::io(path, e)
}

fn draw_heatmap<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    map: &HeatMap,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (w, h) = root.dim_in_pixel();
    let (main, side) = root.split_horizontally(w as i32 - 260);
    let (chart_area, legend_area) = main.split_vertically(h as i32 - 90);
    let nx = map.x_levels.len();
    let ny = map.y_levels.len();
    let mut chart = ChartBuilder::on(&chart_area)
        .caption(&map.title, (FONT_FAMILY, 30))
        .margin(15)
        .x_label_area_size(70)
        .y_label_area_size(110)
        .build_cartesian_2d(-0.5..nx as f64 - 0.5, -0.5..ny as f64 - 0.5)?;
    let level = |levels: &[f64], x: f64| {
        let i = x.round();
        if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < levels.len() {
            short(levels[i as usize])
        } else {
            String::new()
        }
    };
    let x_fmt = |x: &f64| level(&map.x_levels, *x);
    let y_fmt = |y: &f64| level(&map.y_levels, *y);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(nx.min(16))
        .y_labels(ny.min(16))
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .x_desc(map.x_label.as_str())
        .y_desc(map.y_label.as_str())
        .label_style((FONT_FAMILY, 17))
        .axis_desc_style((FONT_FAMILY, 22))
        .draw()?;
    let (lo, hi) = map.colourbar.as_ref().map_or((0.0, 1.0), |c| (c.1, c.2));
    for ix in 0..nx {
        for iy in 0..ny {
            let cell = map.cells[ix * ny + iy];
            let (x, y) = (ix as f64, iy as f64);
            let colour = match (cell.region, cell.value) {
                (Region::Pumping, Some(v)) if !map.regions_only => viridis((v - lo) / (hi - lo)),
                (Region::Pumping, None) if !map.regions_only => RGBColor(255, 255, 255),
                (r, _) => r.colour(),
            };
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)],
                colour.filled(),
            )))?;
            if cell.region == Region::Failed {
                chart.draw_series(std::iter::once(Cross::new(
                    (x, y),
                    6,
                    WHITE.stroke_width(2),
                )))?;
            }
            if cell.violates && cell.region == Region::Pumping {
                // Hatch: three parallel diagonals in white.
                let style = WHITE.mix(0.85).stroke_width(2);
                for (a, b) in [
                    ((x - 0.5, y - 0.5), (x + 0.5, y + 0.5)),
                    ((x - 0.5, y), (x, y + 0.5)),
                    ((x, y - 0.5), (x + 0.5, y)),
                ] {
                    chart.draw_series(std::iter::once(PathElement::new(vec![a, b], style)))?;
                }
            }
        }
    }
    // Legend of the regions, under the chart.
    let mut entries: Vec<(RGBColor, String)> = [
        Region::Failed,
        Region::NoSpark,
        Region::ValveNeverLifted,
        Region::NoPumping,
    ]
    .iter()
    .filter(|r| map.cells.iter().any(|c| c.region == **r))
    .map(|r| (r.colour(), r.label().to_string()))
    .collect();
    if map.regions_only {
        entries.push((Region::Pumping.colour(), Region::Pumping.label().into()));
    }
    if map
        .cells
        .iter()
        .any(|c| c.violates && c.region == Region::Pumping)
    {
        entries.push((
            RGBColor(255, 255, 255),
            "hatched: breaks a constraint".into(),
        ));
    }
    let mut x = 130;
    for (colour, text) in entries {
        legend_area.draw(&Rectangle::new([(x, 20), (x + 28, 48)], colour.filled()))?;
        legend_area.draw(&Rectangle::new(
            [(x, 20), (x + 28, 48)],
            BLACK.stroke_width(1),
        ))?;
        legend_area.draw(&Text::new(text.clone(), (x + 36, 22), (FONT_FAMILY, 20)))?;
        x += 36 + 11 * text.len() as i32 + 40;
    }
    // Colour bar.
    if let Some((name, lo, hi)) = &map.colourbar {
        let (_, side_h) = side.dim_in_pixel();
        let mut bar = ChartBuilder::on(&side.margin(60, 110, 10, 40))
            .y_label_area_size(0)
            .right_y_label_area_size(90)
            .build_cartesian_2d(0.0..1.0, *lo..*hi)?;
        let steps = 100;
        bar.draw_series((0..steps).map(|k| {
            let a = lo + (hi - lo) * k as f64 / steps as f64;
            let b = lo + (hi - lo) * (k + 1) as f64 / steps as f64;
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                viridis(k as f64 / (steps - 1) as f64).filled(),
            )
        }))?;
        let span = hi - lo;
        let fmt = |v: &f64| tick_text(*v, span);
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_labels(8)
            .y_label_formatter(&fmt)
            .label_style((FONT_FAMILY, 17))
            .draw()?;
        let style = TextStyle::from((FONT_FAMILY, 20).into_font())
            .transform(FontTransform::Rotate270)
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ));
        side.draw(&Text::new(name.clone(), (232, side_h as i32 / 2), style))?;
    }
    Ok(())
}

macro_rules! write_both {
    ($dir:expr, $stem:expr, $size:expr, |$root:ident| $body:expr) => {{
        let dir: &Path = $dir;
        flpec_plot::ensure_font(dir).map_err(|e| io_err(dir, e))?;
        let png = dir.join(format!("{}.png", $stem));
        {
            let $root = BitMapBackend::new(&png, $size).into_drawing_area();
            $body.map_err(|e| io_err(&png, e))?;
            $root.present().map_err(|e| io_err(&png, e))?;
        }
        let svg = dir.join(format!("{}.svg", $stem));
        {
            let $root = SVGBackend::new(&svg, $size).into_drawing_area();
            $body.map_err(|e| io_err(&svg, e))?;
            $root.present().map_err(|e| io_err(&svg, e))?;
        }
        Ok::<Vec<PathBuf>, StudyError>(vec![png, svg])
    }};
}

fn grid_levels(study: &Study, v: &Variable, n: usize) -> (String, Vec<f64>) {
    let _ = study;
    let (label, factor) = key_label(&v.column());
    let levels = (0..n)
        .map(|k| v.value_at(k as f64 / (n - 1) as f64) * factor)
        .collect();
    (label, levels)
}

fn heat_maps(study: &Study, result: &SweepResult) -> Vec<HeatMap> {
    let dims: Vec<&Variable> = study
        .variables
        .iter()
        .filter(|v| v.dimensions() == 1)
        .collect();
    let levels = study.design.grid_levels(2).unwrap_or_default();
    let (nx, ny) = (levels[0], levels[1]);
    let (x_label, x_levels) = grid_levels(study, dims[0], nx);
    let (y_label, y_levels) = grid_levels(study, dims[1], ny);
    let feasible: Vec<bool> = result
        .rows
        .iter()
        .map(|r| crate::stats::feasible(study, &result.metric_names, r))
        .collect();
    let regions: Vec<Region> = result.rows.iter().map(Region::of).collect();
    let mut maps = Vec::new();
    let title_tail = format!("{} ({}x{} grid)", study.scenario, nx, ny);
    maps.push(HeatMap {
        file_stem: "regions".into(),
        title: format!("Where the engine pumps: {title_tail}"),
        x_label: x_label.clone(),
        y_label: y_label.clone(),
        x_levels: x_levels.clone(),
        y_levels: y_levels.clone(),
        cells: regions
            .iter()
            .zip(&feasible)
            .map(|(&region, &f)| Cell {
                region,
                value: None,
                violates: !study.constraints.is_empty() && !f,
            })
            .collect(),
        colourbar: None,
        regions_only: true,
    });
    for metric in study.plotted_metrics(&result.metric_names) {
        let Some(k) = result.metric_names.iter().position(|m| m == metric) else {
            continue;
        };
        let (name, factor) = label(metric);
        let cells: Vec<Cell> = result
            .rows
            .iter()
            .zip(&regions)
            .zip(&feasible)
            .map(|((r, &region), &f)| Cell {
                region,
                value: r.metrics[k].map(|v| v * factor),
                violates: !study.constraints.is_empty() && !f,
            })
            .collect();
        let values: Vec<f64> = cells
            .iter()
            .filter(|c| c.region == Region::Pumping)
            .filter_map(|c| c.value)
            .collect();
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (lo, hi) = if lo.is_finite() && hi > lo {
            (lo, hi)
        } else if lo.is_finite() {
            (
                lo - 0.5 * lo.abs().max(1e-12),
                hi + 0.5 * hi.abs().max(1e-12),
            )
        } else {
            (0.0, 1.0)
        };
        maps.push(HeatMap {
            file_stem: format!("heatmap_{metric}"),
            title: format!("{}: {title_tail}", capitalise(&name)),
            x_label: x_label.clone(),
            y_label: y_label.clone(),
            x_levels: x_levels.clone(),
            y_levels: y_levels.clone(),
            cells,
            colourbar: Some((name, lo, hi)),
            regions_only: false,
        });
    }
    maps
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    c.next().map_or(String::new(), |f| {
        f.to_uppercase().collect::<String>() + c.as_str()
    })
}

/// A line figure per metric against the single varied key.
fn one_dimensional(study: &Study, result: &SweepResult) -> Figure {
    let k_var = study
        .variables
        .iter()
        .position(|v| v.dimensions() == 1)
        .unwrap_or(0);
    let v = &study.variables[k_var];
    let (x_label, x_factor) = key_label(&v.column());
    let metrics = study.plotted_metrics(&result.metric_names);
    let mut order: Vec<&Row> = result.rows.iter().collect();
    order.sort_by(|a, b| a.values[k_var].total_cmp(&b.values[k_var]));
    let panels: Vec<Panel> = metrics
        .iter()
        .filter_map(|m| {
            let k = result.metric_names.iter().position(|n| n == m)?;
            let (y_label, f) = label(m);
            let (x, y): (Vec<f64>, Vec<f64>) = order
                .iter()
                .filter(|r| r.status == Status::Ok)
                .filter_map(|r| Some((r.values[k_var] * x_factor, r.metrics[k]? * f)))
                .unzip();
            let failed = order.iter().filter(|r| r.status != Status::Ok).count();
            Some(Panel {
                caption: Some(capitalise(&y_label)),
                x_label: x_label.clone(),
                y_label: y_label.clone(),
                markers: vec![Markers {
                    label: "run".into(),
                    points: x.iter().copied().zip(y.iter().copied()).collect(),
                    color: C_BLUE,
                    shape: Shape::Circle,
                }],
                lines: vec![Line {
                    label: None,
                    x,
                    y,
                    color: C_BLUE.to_rgba(),
                    width: 2,
                }],
                note: (failed > 0).then(|| format!("{failed} failed runs not shown")),
                ..Panel::default()
            })
        })
        .collect();
    let cols = 2;
    let rows = panels.len().div_ceil(cols).max(1);
    Figure {
        file_stem: format!("metrics_vs_{}", file_safe(&v.column())),
        title: format!("{}: metrics against {}", study.scenario, v.column()),
        warning: result.interrupted.then(|| "INTERRUPTED STUDY".to_string()),
        size: (2000, 650 * rows as u32),
        grid: (rows, cols),
        panels,
    }
}

/// Main-effect figures: each metric against each key.
fn main_effects(study: &Study, result: &SweepResult) -> Vec<Figure> {
    let keys: Vec<usize> = (0..study.variables.len())
        .filter(|&i| study.variables[i].dimensions() == 1)
        .collect();
    let ok: Vec<&Row> = result
        .rows
        .iter()
        .filter(|r| r.status == Status::Ok)
        .collect();
    study
        .plotted_metrics(&result.metric_names)
        .into_iter()
        .filter_map(|m| {
            let k = result.metric_names.iter().position(|n| n == m)?;
            let (y_label, f) = label(m);
            let panels: Vec<Panel> = keys
                .iter()
                .map(|&i| {
                    let v = &study.variables[i];
                    let (x_label, xf) = key_label(&v.column());
                    let pts: Vec<(f64, f64)> = ok
                        .iter()
                        .filter_map(|r| Some((r.values[i] * xf, r.metrics[k]? * f)))
                        .collect();
                    // Mean per tenth of the observed range of the key.
                    let (lo, hi) = pts
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                            (a.min(p.0), b.max(p.0))
                        });
                    let bins = 10;
                    let mut sum = vec![(0.0, 0.0, 0usize); bins];
                    for &(x, y) in &pts {
                        let b = (((x - lo) / (hi - lo) * bins as f64) as usize).min(bins - 1);
                        sum[b].0 += x;
                        sum[b].1 += y;
                        sum[b].2 += 1;
                    }
                    let (mx, my): (Vec<f64>, Vec<f64>) = sum
                        .iter()
                        .filter(|s| s.2 > 0)
                        .map(|s| (s.0 / s.2 as f64, s.1 / s.2 as f64))
                        .unzip();
                    Panel {
                        caption: Some(v.column()),
                        x_label,
                        y_label: y_label.clone(),
                        markers: vec![Markers {
                            label: "run".into(),
                            points: pts,
                            color: C_LIGHT_BLUE,
                            shape: Shape::Circle,
                        }],
                        lines: vec![Line {
                            label: Some("mean per tenth of the range".into()),
                            x: mx,
                            y: my,
                            color: C_ORANGE.to_rgba(),
                            width: 4,
                        }],
                        ..Panel::default()
                    }
                })
                .collect();
            let cols = panels.len().min(3);
            let rows = panels.len().div_ceil(cols.max(1)).max(1);
            Some(Figure {
                file_stem: format!("main_effects_{m}"),
                title: format!(
                    "Main effects on {}: {} ({})",
                    y_label,
                    study.scenario,
                    study.design.spelling()
                ),
                warning: None,
                size: (700 * cols.max(1) as u32, 650 * rows as u32 + 80),
                grid: (rows, cols.max(1)),
                panels,
            })
        })
        .collect()
}

/// Sobol bars drawn on a plain f64 axis (segment coordinates cannot place two bars side by
/// side), keys named under their pair of bars.
fn draw_sobol_bars<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &MetricIndices,
    title: &str,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let d = s.keys.len();
    let Some(ix) = &s.indices else {
        root.draw(&Text::new(
            format!("{title}: the metric does not vary, no indices"),
            (40, 40),
            (FONT_FAMILY, 24),
        ))?;
        return Ok(());
    };
    let finite = |c: f64| if c.is_finite() { c } else { 0.0 };
    let top = ix
        .total
        .iter()
        .zip(&ix.total_ci95)
        .chain(ix.first.iter().zip(&ix.first_ci95))
        .map(|(v, c)| v + finite(*c))
        .fold(1.0f64, f64::max);
    let bottom = ix
        .first
        .iter()
        .zip(&ix.first_ci95)
        .map(|(v, c)| v - finite(*c))
        .fold(0.0f64, f64::min);
    let mut chart = ChartBuilder::on(root)
        .caption(title, (FONT_FAMILY, 28))
        .margin(20)
        .x_label_area_size(90)
        .y_label_area_size(90)
        .build_cartesian_2d(-0.5..d as f64 - 0.5, bottom - 0.02..top * 1.15)?;
    let keys = s.keys.clone();
    let fmt = move |x: &f64| {
        let i = x.round();
        if (x - i).abs() < 1e-6 && i >= 0.0 {
            keys.get(i as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        }
    };
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(d + 1)
        .x_label_formatter(&fmt)
        .y_desc("Sobol index [-]")
        .label_style((FONT_FAMILY, 18))
        .axis_desc_style((FONT_FAMILY, 22))
        .draw()?;
    for (name, values, ci, colour, offset) in [
        ("first order S_i", &ix.first, &ix.first_ci95, C_BLUE, -0.2),
        ("total order ST_i", &ix.total, &ix.total_ci95, C_ORANGE, 0.2),
    ] {
        chart
            .draw_series(values.iter().enumerate().map(|(i, &v)| {
                let x = i as f64 + offset;
                Rectangle::new([(x - 0.17, 0.0), (x + 0.17, v)], colour.filled())
            }))?
            .label(name)
            .legend(move |(x, y)| Rectangle::new([(x, y - 8), (x + 20, y + 8)], colour.filled()));
        chart.draw_series(
            values
                .iter()
                .zip(ci.iter())
                .enumerate()
                .map(|(i, (&v, &c))| {
                    let x = i as f64 + offset;
                    let c = finite(c);
                    PathElement::new(vec![(x, v - c), (x, v + c)], BLACK.stroke_width(2))
                }),
        )?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FONT_FAMILY, 20))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// One figure to draw, run on the pool.
type PlotJob<'a> = Box<dyn Fn() -> Result<Vec<PathBuf>, StudyError> + Send + Sync + 'a>;

/// Every figure of a finished sweep.
pub fn write_sweep_plots(
    study: &Study,
    result: &SweepResult,
    dir: &Path,
) -> Result<Vec<PathBuf>, StudyError> {
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    let dims = study.dimensions();
    let is_grid = study.design.grid_levels(dims).is_some();
    let mut jobs: Vec<PlotJob> = Vec::new();
    if dims == 1 {
        let fig = one_dimensional(study, result);
        jobs.push(Box::new(move || {
            write_figure(&fig, dir).map_err(|e| io_err(dir, e))
        }));
    } else if dims == 2 && is_grid {
        for map in heat_maps(study, result) {
            jobs.push(Box::new(move || {
                write_both!(dir, map.file_stem, (1300, 1000), |root| draw_heatmap(
                    &root, &map
                ))
            }));
        }
    } else {
        for fig in main_effects(study, result) {
            jobs.push(Box::new(move || {
                write_figure(&fig, dir).map_err(|e| io_err(dir, e))
            }));
        }
    }
    let plotted = study.plotted_metrics(&result.metric_names);
    for s in result
        .sensitivity
        .iter()
        .filter(|s| plotted.contains(&s.metric.as_str()))
    {
        let (name, _) = label(&s.metric);
        let title = format!("Sobol indices of {name} ({} base points)", s.base_points);
        jobs.push(Box::new(move || {
            write_both!(dir, format!("sobol_{}", s.metric), (1300, 850), |root| {
                draw_sobol_bars(&root, s, &title)
            })
        }));
    }
    let written: Vec<Vec<PathBuf>> = jobs.par_iter().map(|j| j()).collect::<Result<_, _>>()?;
    Ok(written.into_iter().flatten().collect())
}

/// The convergence plot of an optimisation.
pub fn write_convergence(
    spec: &OptimizeSpec,
    result: &OptimizeResult,
    dir: &Path,
) -> Result<Vec<PathBuf>, StudyError> {
    let (y_label, f) = label(&spec.metric);
    let mut lines = Vec::new();
    let mut markers = Vec::new();
    for (s, report) in result.starts.iter().enumerate() {
        let colour = PALETTE[s % PALETTE.len()];
        let mut best = f64::INFINITY;
        let mut best_obj = None;
        let (mut x, mut y) = (Vec::new(), Vec::new());
        let mut pts = Vec::new();
        for e in result
            .history
            .iter()
            .filter(|e| e.start == Some(report.start))
        {
            if e.cost < best {
                best = e.cost;
                best_obj = e.feasible().then_some(e.objective).flatten();
            }
            if let Some(b) = best_obj {
                // A step: the best so far holds until the next improvement.
                if let Some(&last) = y.last() {
                    if last != b * f {
                        x.push(e.evaluation as f64);
                        y.push(last);
                    }
                }
                x.push(e.evaluation as f64);
                y.push(b * f);
            }
            if let (true, Some(o)) = (e.feasible(), e.objective) {
                pts.push((e.evaluation as f64, o * f));
            }
        }
        lines.push(Line {
            label: Some(format!("start {s}: best feasible so far")),
            x,
            y,
            color: colour.to_rgba(),
            width: 3,
        });
        markers.push(Markers {
            label: format!("start {s}: feasible evaluations"),
            points: pts,
            color: RGBColor(
                ((colour.0 as u16 + 255) / 2) as u8,
                ((colour.1 as u16 + 255) / 2) as u8,
                ((colour.2 as u16 + 255) / 2) as u8,
            ),
            shape: Shape::Circle,
        });
    }
    let fig = Figure {
        file_stem: "convergence".into(),
        title: format!(
            "{} {} over {} keys",
            match spec.sense {
                Sense::Maximize => "Maximising",
                Sense::Minimize => "Minimising",
            },
            y_label,
            spec.variables.len()
        ),
        warning: None,
        size: (1400, 900),
        grid: (1, 1),
        panels: vec![Panel {
            x_label: "evaluation within the start".into(),
            y_label,
            lines,
            markers,
            x_integer: true,
            ..Panel::default()
        }],
    };
    write_figure(&fig, dir).map_err(|e| io_err(dir, e))
}
