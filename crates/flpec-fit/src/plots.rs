//! A fit's figures, each as PNG and SVG in `plots/`:
//!
//! | file | what |
//! |---|---|
//! | `fit_before_after` | per signal: the measured values, the model at the starting values and at the estimates |
//! | `fit_residuals` | per signal: measured minus model at the start and at the estimates, with the 95 % band of the data's noise |
//! | `fit_correlation` | the correlation matrix of the estimates |
//!
//! The first two are built as [`Figure`]s and drawn by `flpec_plot` (the paper's
//! figures' renderer); the matrix is drawn with plotters directly.

use std::path::{Path, PathBuf};

use flpec_plot::{
    font_registered, write_figure, Figure, Line, Markers, Panel, Reference, Shape, FONT_FAMILY,
};
use flpec_sim::record::Columns;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::problem::Problem;
use crate::report::FitReport;
use crate::FitError;

const MEASURED: RGBColor = RGBColor(90, 90, 90);
const START: RGBColor = RGBColor(230, 110, 0);
const FITTED: RGBColor = RGBColor(31, 119, 180);
const BAND: RGBColor = RGBColor(30, 150, 40);
/// Up to this many rows the measured values are drawn as markers (which the renderer puts
/// over the model lines), beyond as a thin line under them.
const MARKER_ROWS: usize = 150;

/// An axis unit: value in the unit = SI value * `factor`.
struct Unit<'a> {
    factor: f64,
    name: &'a str,
}

/// The display unit of a trace column: kPa or MPa for `_pa`, else the column's SI unit.
fn unit_of(column: &str, max_abs: f64) -> Unit<'_> {
    if column.ends_with("_pa") {
        if max_abs >= 1e6 {
            Unit {
                factor: 1e-6,
                name: "MPa",
            }
        } else {
            Unit {
                factor: 1e-3,
                name: "kPa",
            }
        }
    } else {
        Unit {
            factor: 1.0,
            name: column.rsplit('_').next().unwrap_or(""),
        }
    }
}

fn scaled(v: &[f64], f: f64) -> Vec<f64> {
    v.iter().map(|x| x * f).collect()
}

fn plot_err(path: &Path, e: impl std::fmt::Display) -> FitError {
    FitError::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// The last segment of a dotted key (`a_k` of `combustion.a_k`).
fn short(key: &str) -> &str {
    key.rsplit('.').next().unwrap_or(key)
}

/// A number with a given count of significant digits (`{:.4}` = 4), without an exponent
/// between 1e-3 and 1e6.
struct Sig(f64);

impl std::fmt::Display for Sig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let digits = f.precision().unwrap_or(4).max(1);
        let v = self.0;
        if v == 0.0 || !v.is_finite() {
            return write!(f, "{v}");
        }
        let mag = v.abs().log10().floor() as i32;
        if (-3..6).contains(&mag) {
            let decimals = (digits as i32 - 1 - mag).max(0) as usize;
            write!(f, "{v:.decimals$}")
        } else {
            write!(f, "{v:.*e}", digits - 1)
        }
    }
}

/// Measured against the model before and after, one panel per signal.
fn before_after(
    problem: &Problem,
    report: &FitReport,
    start: &Columns,
    fitted: &Columns,
) -> Figure {
    let t_ms = scaled(&problem.data.t_s, 1e3);
    let mut panels = Vec::new();
    for (k, name) in problem.data.names.iter().enumerate() {
        let measured = &problem.data.values[k];
        let max = measured.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let u = unit_of(name, max);
        let cu = unit_of(name, report.signals[k].rms_start.min(9.99e5));
        let mut panel = Panel {
            caption: Some(format!(
                "{name}: RMS residual {:.4} {u} at the start, {:.4} {u} fitted (noise {:.4} {u})",
                Sig(report.signals[k].rms_start * cu.factor),
                Sig(report.signals[k].rms_fitted * cu.factor),
                Sig(report.signals[k].noise_std_estimate * cu.factor),
                u = cu.name
            )),
            x_label: "t [ms]".into(),
            y_label: format!("{name} [{}]", u.name),
            ..Panel::default()
        };
        let values = |v: &dyn Fn(&crate::report::ParameterReport) -> f64| {
            report
                .parameters
                .iter()
                .map(|p| format!("{} = {:.4}", short(&p.key), Sig(v(p))))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let start_label = format!("model, start: {}", values(&|p| p.start));
        let fitted_label = format!("model, fitted: {}", values(&|p| p.value));
        for (trace, label, color) in [(start, start_label, START), (fitted, fitted_label, FITTED)] {
            if let (Some(t), Some(y)) = (trace.get("t_s"), trace.get(name)) {
                panel.lines.push(Line {
                    label: Some(label),
                    x: scaled(t, 1e3),
                    y: scaled(y, u.factor),
                    color: color.to_rgba(),
                    width: 3,
                });
            }
        }
        let y = scaled(measured, u.factor);
        if measured.len() <= MARKER_ROWS {
            panel.markers.push(Markers {
                label: format!("measured ({} rows)", measured.len()),
                points: t_ms.iter().copied().zip(y).collect(),
                color: MEASURED,
                shape: Shape::Cross,
            });
        } else {
            panel.lines.insert(
                0,
                Line {
                    label: Some(format!("measured ({} rows)", measured.len())),
                    x: t_ms.clone(),
                    y,
                    color: MEASURED.to_rgba(),
                    width: 1,
                },
            );
        }
        panels.push(panel);
    }
    let n = panels.len();
    Figure {
        file_stem: "fit_before_after".into(),
        title: format!(
            "flpec fit: {} to {}",
            report.scenario,
            Path::new(&report.data)
                .file_name()
                .map_or(report.data.clone(), |f| f.to_string_lossy().into_owned())
        ),
        warning: None,
        size: (1400, 150 + 800 * n as u32),
        grid: (n, 1),
        panels,
    }
}

/// Residuals (measured - model) at the start and at the estimates, two panels per signal.
fn residuals(
    problem: &Problem,
    report: &FitReport,
    start: &[Vec<f64>],
    fitted: &[Vec<f64>],
) -> Figure {
    let t_ms = scaled(&problem.data.t_s, 1e3);
    let mut panels = Vec::new();
    for (k, name) in problem.data.names.iter().enumerate() {
        let measured = &problem.data.values[k];
        for (model, when, rms, color) in [
            (
                &start[k],
                "at the start",
                report.signals[k].rms_start,
                START,
            ),
            (&fitted[k], "fitted", report.signals[k].rms_fitted, FITTED),
        ] {
            let r: Vec<f64> = measured.iter().zip(model).map(|(y, m)| y - m).collect();
            let max = r.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let u = unit_of(name, max);
            let band = 1.96 * report.signals[k].noise_std_estimate * u.factor;
            panels.push(Panel {
                caption: Some(format!(
                    "{name}, {when}: RMS {:.4} {}",
                    Sig(rms * u.factor),
                    u.name
                )),
                x_label: "t [ms]".into(),
                y_label: format!("measured - model [{}]", u.name),
                lines: vec![Line {
                    label: Some("residual".into()),
                    x: t_ms.clone(),
                    y: scaled(&r, u.factor),
                    color: color.to_rgba(),
                    width: 2,
                }],
                references: vec![
                    Reference {
                        label: "+1.96 × noise std (estimated from the data)".into(),
                        y: band,
                        color: BAND,
                    },
                    Reference {
                        label: "−1.96 × noise std".into(),
                        y: -band,
                        color: BAND,
                    },
                ],
                ..Panel::default()
            });
        }
    }
    let n = panels.len();
    Figure {
        file_stem: "fit_residuals".into(),
        title: format!("flpec fit: residuals, {}", report.scenario),
        warning: None,
        size: (1400, 100 + 600 * n as u32),
        grid: (n, 1),
        panels,
    }
}

/// Blue (-1) through white (0) to red (+1).
fn diverging(r: f64) -> RGBColor {
    let r = if r.is_finite() {
        r.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let mix = |a: u8, b: u8, w: f64| (a as f64 + (b as f64 - a as f64) * w).round() as u8;
    if r >= 0.0 {
        RGBColor(255, mix(255, 60, r), mix(255, 50, r))
    } else {
        RGBColor(mix(255, 40, -r), mix(255, 100, -r), 255)
    }
}

/// Layout of the correlation figure \[px\]: cell side, room for the row labels, room above.
const CELL: i32 = 160;
const LEFT: i32 = 460;
const TOP: i32 = 170;

/// The size of the correlation figure for `n` parameters \[px\].
fn correlation_size(n: usize) -> (u32, u32) {
    (
        (LEFT + CELL * n as i32 + 60) as u32,
        (TOP + CELL * n as i32 + 60) as u32,
    )
}

/// The correlation matrix as coloured cells with their values; pairs above the warning
/// level framed in black.
fn correlation<DB: DrawingBackend>(
    report: &FitReport,
    root: DrawingArea<DB, Shift>,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let keys = &report.correlation.keys;
    let n = keys.len();
    let (cell, left, top) = (CELL, LEFT, TOP);
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let title = TextStyle::from((FONT_FAMILY, 30).into_font()).color(&BLACK);
    root.draw(&Text::new(
        format!("Correlations of the estimates ({})", report.scenario),
        (20, 20),
        title,
    ))
    .map_err(|e| e.to_string())?;
    let note = TextStyle::from((FONT_FAMILY, 20).into_font()).color(&RGBColor(90, 90, 90));
    root.draw(&Text::new(
        format!(
            "framed: |r| > {}, the data determine a combination of the two better than each",
            crate::report::CORRELATION_WARNING
        ),
        (20, 62),
        note,
    ))
    .map_err(|e| e.to_string())?;
    let label = TextStyle::from((FONT_FAMILY, 22).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Right, VPos::Center));
    let index = TextStyle::from((FONT_FAMILY, 24).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Center, VPos::Bottom));
    for (i, key) in keys.iter().enumerate() {
        let y = top + cell * i as i32 + cell / 2;
        root.draw(&Text::new(
            format!("({}) {key}", i + 1),
            (left - 15, y),
            label.clone(),
        ))
        .map_err(|e| e.to_string())?;
        let x = left + cell * i as i32 + cell / 2;
        root.draw(&Text::new(
            format!("({})", i + 1),
            (x, top - 12),
            index.clone(),
        ))
        .map_err(|e| e.to_string())?;
    }
    for i in 0..n {
        for j in 0..n {
            let r = report.correlation.matrix[i][j];
            let (x0, y0) = (left + cell * j as i32, top + cell * i as i32);
            let fill = if i == j {
                RGBColor(235, 235, 235)
            } else {
                diverging(r)
            };
            root.draw(&Rectangle::new(
                [(x0, y0), (x0 + cell, y0 + cell)],
                fill.filled(),
            ))
            .map_err(|e| e.to_string())?;
            root.draw(&Rectangle::new(
                [(x0, y0), (x0 + cell, y0 + cell)],
                RGBColor(150, 150, 150).stroke_width(1),
            ))
            .map_err(|e| e.to_string())?;
            if i != j && r.abs() > crate::report::CORRELATION_WARNING {
                root.draw(&Rectangle::new(
                    [(x0 + 3, y0 + 3), (x0 + cell - 3, y0 + cell - 3)],
                    BLACK.stroke_width(5),
                ))
                .map_err(|e| e.to_string())?;
            }
            let text = if i == j {
                "1".into()
            } else if r.is_finite() {
                format!("{r:+.3}")
            } else {
                "n/a".into()
            };
            let color = if i != j && r.abs() > 0.7 {
                WHITE
            } else {
                BLACK
            };
            let style = TextStyle::from((FONT_FAMILY, 30).into_font())
                .color(&color)
                .pos(Pos::new(HPos::Center, VPos::Center));
            root.draw(&Text::new(text, (x0 + cell / 2, y0 + cell / 2), style))
                .map_err(|e| e.to_string())?;
        }
    }
    root.present().map_err(|e| e.to_string())
}

/// Draw the three figures into `dir`; returns the files written.
pub fn write_fit_plots(
    problem: &Problem,
    report: &FitReport,
    dir: &Path,
) -> Result<Vec<PathBuf>, FitError> {
    let start_x = problem.start();
    let fitted_x: Vec<f64> = report.parameters.iter().map(|p| p.value).collect();
    let (start_trace, fitted_trace) =
        rayon::join(|| problem.trace(&start_x), || problem.trace(&fitted_x));
    let (start_sim, fitted_sim) = (problem.simulate(&start_x)?, problem.simulate(&fitted_x)?);
    let mut files = Vec::new();
    let fig = before_after(problem, report, &start_trace?, &fitted_trace?);
    files.extend(write_figure(&fig, dir).map_err(|e| plot_err(dir, e))?);
    let fig = residuals(problem, report, &start_sim.values, &fitted_sim.values);
    files.extend(write_figure(&fig, dir).map_err(|e| plot_err(dir, e))?);
    let png = dir.join("fit_correlation.png");
    if !font_registered() {
        return Err(plot_err(&png, "the embedded plot font could not be loaded"));
    }
    let size = correlation_size(report.parameters.len());
    correlation(report, BitMapBackend::new(&png, size).into_drawing_area())
        .map_err(|e| plot_err(&png, e))?;
    files.push(png);
    let svg = dir.join("fit_correlation.svg");
    correlation(report, SVGBackend::new(&svg, size).into_drawing_area())
        .map_err(|e| plot_err(&svg, e))?;
    files.push(svg);
    Ok(files)
}
