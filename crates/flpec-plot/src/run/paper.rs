//! The paper's figures (5, 6a, 6b, 8a-f) as [`Figure`] descriptions built from a run's columns.

use plotters::style::{Color, RGBAColor, RGBColor};

use super::{CyclePoint, PlotInput};
use crate::figure::{Figure, Line, Markers, Panel, Reference, Shape};

/// Ratio of specific heats assumed for the choked-flow reference line of figure 5.
const CHOKED_LIMIT_GAMMA: f64 = 1.3;

/// Size of a single-panel figure [px].
const SINGLE: (u32, u32) = (1400, 900);
/// Size of the two-panel figure 6a [px].
const TWO_STACKED: (u32, u32) = (1400, 1250);
/// Size of the six-panel figure 8 [px].
const SIX_PANELS: (u32, u32) = (2400, 2200);

const C_BLUE: RGBColor = RGBColor(31, 119, 180);
const C_ORANGE: RGBColor = RGBColor(230, 110, 0);
const C_GREEN: RGBColor = RGBColor(30, 150, 40);
const C_RED: RGBColor = RGBColor(214, 39, 40);
const C_PURPLE: RGBColor = RGBColor(148, 103, 189);
const C_BROWN: RGBColor = RGBColor(140, 86, 75);
const C_GREY: RGBColor = RGBColor(110, 110, 110);
const C_DARK_RED: RGBColor = RGBColor(170, 0, 0);

/// Critical pressure ratio of choked flow, `(2 / (γ + 1))^(γ / (γ - 1))` [-]; 0.5457 for
/// γ = 1.3.
pub fn critical_pressure_ratio(gamma: f64) -> f64 {
    (2.0 / (gamma + 1.0)).powf(gamma / (gamma - 1.0))
}

/// An axis unit: value in the unit = SI value * `factor`.
#[derive(Clone, Copy)]
struct Unit {
    factor: f64,
    name: &'static str,
}

/// kPa, or MPa when the largest magnitude reaches 1 MPa.
fn pressure_unit(max_abs_pa: f64) -> Unit {
    if max_abs_pa >= 1.0e6 {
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
}

/// ms for runs up to 5 s, s beyond.
fn time_unit(t: &[f64]) -> Unit {
    let span = t
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    if span <= 5.0 {
        Unit {
            factor: 1e3,
            name: "ms",
        }
    } else {
        Unit {
            factor: 1.0,
            name: "s",
        }
    }
}

/// J, or kJ from 10 kJ on.
fn energy_unit(max_abs_j: f64) -> Unit {
    if max_abs_j >= 1.0e4 {
        Unit {
            factor: 1e-3,
            name: "kJ",
        }
    } else {
        Unit {
            factor: 1.0,
            name: "J",
        }
    }
}

fn max_abs<'a>(cols: impl IntoIterator<Item = &'a [f64]>) -> f64 {
    cols.into_iter()
        .flat_map(|c| c.iter().copied())
        .filter(|v| v.is_finite())
        .fold(0.0, |m, v| m.max(v.abs()))
}

/// One trace column to draw as a line.
struct Curve {
    column: &'static str,
    label: Option<&'static str>,
    color: RGBAColor,
    width: u32,
}

impl Curve {
    fn new(column: &'static str, label: &'static str, color: RGBColor) -> Self {
        Curve {
            column,
            label: Some(label),
            color: color.to_rgba(),
            width: 2,
        }
    }
}

/// What every figure of one run shares.
struct Context<'a> {
    input: &'a PlotInput<'a>,
    time: Option<&'a [f64]>,
    time_unit: Unit,
    warning: Option<String>,
}

impl<'a> Context<'a> {
    fn new(input: &'a PlotInput<'a>) -> Self {
        let time = input.trace.get("t_s");
        let warning = (!input.complete).then(|| {
            let stopped = time
                .and_then(|t| t.iter().rev().copied().find(|v| v.is_finite()))
                .map_or_else(|| "unknown".to_string(), |t| format!("{t:.4}"));
            format!("INCOMPLETE RUN (stopped at t = {stopped} s)")
        });
        Context {
            input,
            time,
            time_unit: time_unit(time.unwrap_or(&[])),
            warning,
        }
    }

    fn title(&self, what: &str) -> String {
        format!("{}: {}", self.input.scenario, what)
    }

    fn figure(
        &self,
        stem: &str,
        what: &str,
        size: (u32, u32),
        grid: (usize, usize),
        panels: Vec<Panel>,
    ) -> Figure {
        Figure {
            file_stem: stem.to_string(),
            title: self.title(what),
            warning: self.warning.clone(),
            size,
            grid,
            panels,
        }
    }

    fn time_label(&self) -> String {
        format!("time t [{}]", self.time_unit.name)
    }

    /// A panel of trace columns against time, values multiplied by `factor`; columns the run
    /// did not record are named in the panel's note.
    fn time_panel(
        &self,
        caption: Option<&str>,
        y_label: String,
        factor: f64,
        curves: &[Curve],
        references: Vec<Reference>,
    ) -> Panel {
        let mut missing = Vec::new();
        if self.time.is_none() {
            missing.push("t_s");
        }
        let x: Vec<f64> = self
            .time
            .unwrap_or(&[])
            .iter()
            .map(|v| v * self.time_unit.factor)
            .collect();
        let mut lines = Vec::new();
        for c in curves {
            match self.input.trace.get(c.column) {
                None => missing.push(c.column),
                Some(_) if self.time.is_none() => {}
                Some(y) => lines.push(Line {
                    label: c.label.map(str::to_string),
                    x: x.clone(),
                    y: y.iter().map(|v| v * factor).collect(),
                    color: c.color,
                    width: c.width,
                }),
            }
        }
        Panel {
            caption: caption.map(str::to_string),
            x_label: self.time_label(),
            y_label,
            lines,
            markers: Vec::new(),
            references,
            note: (!missing.is_empty())
                .then(|| format!("not recorded in this run: {}", missing.join(", "))),
            x_integer: false,
        }
    }

    fn columns(&self, names: &[&str]) -> Vec<&'a [f64]> {
        names
            .iter()
            .filter_map(|n| self.input.trace.get(n))
            .collect()
    }

    fn atmosphere(&self, unit: Unit) -> Reference {
        Reference {
            label: format!(
                "P_atm = {:.1} kPa",
                self.input.atmosphere_pressure_pa * 1e-3
            ),
            y: self.input.atmosphere_pressure_pa * unit.factor,
            color: C_GREY,
        }
    }

    fn supply(&self, unit: Unit) -> Reference {
        Reference {
            label: format!(
                "reservoir P_s = {:.0} kPa",
                self.input.supply_pressure_pa * 1e-3
            ),
            y: self.input.supply_pressure_pa * unit.factor,
            color: C_DARK_RED,
        }
    }

    // --- panels -----------------------------------------------------------------------------

    fn pc_panel(&self, caption: Option<&str>, extra: Vec<Reference>) -> Panel {
        let extra_max = extra.iter().fold(0.0_f64, |m, r| m.max(r.y.abs()));
        let unit = pressure_unit(max_abs(self.columns(&["pc_pa"])).max(extra_max));
        let mut references: Vec<Reference> = extra
            .into_iter()
            .map(|r| Reference {
                y: r.y * unit.factor,
                ..r
            })
            .collect();
        references.push(self.atmosphere(unit));
        self.time_panel(
            caption,
            format!("combustion chamber pressure P_c [{}]", unit.name),
            unit.factor,
            &[Curve::new("pc_pa", "P_c", C_BLUE)],
            references,
        )
    }

    fn pe_panel(&self, caption: Option<&str>) -> Panel {
        let unit = pressure_unit(max_abs(self.columns(&["pe_pa"])));
        self.time_panel(
            caption,
            format!("expansion chamber pressure P_e [{}]", unit.name),
            unit.factor,
            &[Curve::new("pe_pa", "P_e", C_GREEN)],
            vec![self.atmosphere(unit)],
        )
    }

    fn pp_panel(&self, caption: Option<&str>) -> Panel {
        let unit = pressure_unit(
            max_abs(self.columns(&["pp_pa", "pp_sensor_pa"])).max(self.input.supply_pressure_pa),
        );
        let sensed = Curve {
            column: "pp_sensor_pa",
            label: Some("P_p sensed (noisy)"),
            color: C_ORANGE.mix(0.45),
            width: 1,
        };
        let mut panel = self.time_panel(
            caption,
            format!("pump chamber pressure P_p [{}]", unit.name),
            unit.factor,
            &[sensed, Curve::new("pp_pa", "P_p true", C_PURPLE)],
            vec![self.supply(unit), self.atmosphere(unit)],
        );
        // The sensed trace is optional (no controller, no sensor): do not flag its absence.
        if self.input.trace.get("pp_sensor_pa").is_none() {
            panel.note = panel.note.and_then(|n| {
                let rest: Vec<&str> = n
                    .trim_start_matches("not recorded in this run: ")
                    .split(", ")
                    .filter(|c| *c != "pp_sensor_pa")
                    .collect();
                (!rest.is_empty()).then(|| format!("not recorded in this run: {}", rest.join(", ")))
            });
        }
        panel
    }

    fn ve_panel(&self, caption: Option<&str>) -> Panel {
        self.time_panel(
            caption,
            "expansion chamber volume V_e [cm³]".to_string(),
            1e6,
            &[Curve::new("ve_m3", "V_e", C_BROWN)],
            Vec::new(),
        )
    }

    fn xv_panel(&self, caption: Option<&str>) -> Panel {
        self.time_panel(
            caption,
            "combustion valve lift x_v [mm]".to_string(),
            1e3,
            &[Curve::new("xv_m", "x_v", C_RED)],
            Vec::new(),
        )
    }

    fn heat_panel(&self) -> Panel {
        let unit = energy_unit(max_abs(self.columns(&["q_j", "heat_released_j"])));
        self.time_panel(
            None,
            format!("heat [{}]", unit.name),
            unit.factor,
            &[
                Curve::new("q_j", "heat potential q", C_ORANGE),
                Curve::new(
                    "heat_released_j",
                    "effective heat released (cumulative)",
                    C_RED,
                ),
            ],
            Vec::new(),
        )
    }

    fn injection_panel(&self, caption: Option<&str>) -> Panel {
        let cycles: &[CyclePoint] = self.input.cycles;
        let pt = |c: &CyclePoint| (c.index as f64, c.injection_duration_s * 1e3);
        let groups = [
            (Some(true), "pumped", C_GREEN, Shape::Circle),
            (Some(false), "did not pump", C_RED, Shape::Triangle),
            (None, "unknown (cycle unfinished)", C_GREY, Shape::Cross),
        ];
        let markers = groups
            .iter()
            .filter_map(|&(pumped, label, color, shape)| {
                let points: Vec<(f64, f64)> = cycles
                    .iter()
                    .filter(|c| c.pumped == pumped)
                    .map(pt)
                    .collect();
                (!points.is_empty()).then(|| Markers {
                    label: label.to_string(),
                    points,
                    color,
                    shape,
                })
            })
            .collect();
        let mut sorted: Vec<(f64, f64)> = cycles.iter().map(pt).collect();
        sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
        let lines = if sorted.len() > 1 {
            vec![Line {
                label: None,
                x: sorted.iter().map(|p| p.0).collect(),
                y: sorted.iter().map(|p| p.1).collect(),
                color: C_GREY.mix(0.6),
                width: 1,
            }]
        } else {
            Vec::new()
        };
        Panel {
            caption: caption.map(str::to_string),
            x_label: "controller cycle index".to_string(),
            y_label: "injection duration [ms]".to_string(),
            lines,
            markers,
            references: Vec::new(),
            note: cycles
                .is_empty()
                .then(|| "no controller cycles recorded".to_string()),
            x_integer: true,
        }
    }

    // --- figures ----------------------------------------------------------------------------

    fn fig5(&self) -> Figure {
        let ps = self.input.supply_pressure_pa;
        let pcr = critical_pressure_ratio(CHOKED_LIMIT_GAMMA);
        let refs = vec![
            Reference {
                label: format!("supply P_s = {:.0} kPa", ps * 1e-3),
                y: ps,
                color: C_DARK_RED,
            },
            Reference {
                label: format!("choked limit P_cr·P_s (P_cr = {pcr:.4}, γ = {CHOKED_LIMIT_GAMMA})"),
                y: pcr * ps,
                color: C_PURPLE,
            },
        ];
        self.figure(
            "fig5_injection_pc",
            "Fig. 5, combustion chamber pressure P_c during air/fuel injection",
            SINGLE,
            (1, 1),
            vec![self.pc_panel(None, refs)],
        )
    }

    fn fig6(&self) -> Vec<Figure> {
        vec![
            self.figure(
                "fig6a_combustion_pc",
                "Fig. 6a, combustion pressure P_c and combustion valve lift x_v",
                TWO_STACKED,
                (2, 1),
                vec![
                    self.pc_panel(Some("Combustion chamber pressure P_c"), Vec::new()),
                    self.xv_panel(Some("Combustion valve lift x_v")),
                ],
            ),
            self.figure(
                "fig6b_heat_release",
                "Fig. 6b, heat release of combustion",
                SINGLE,
                (1, 1),
                vec![self.heat_panel()],
            ),
        ]
    }

    fn fig8(&self) -> Vec<Figure> {
        type Build<'b> = fn(&Context<'b>, Option<&str>) -> Panel;
        let parts: [(&str, &str, &str, Build<'a>); 6] = [
            (
                "fig8a_pc",
                "a",
                "combustion chamber pressure P_c",
                |c, t| c.pc_panel(t, Vec::new()),
            ),
            ("fig8b_pe", "b", "expansion chamber pressure P_e", |c, t| {
                c.pe_panel(t)
            }),
            ("fig8c_pp", "c", "pump chamber pressure P_p", |c, t| {
                c.pp_panel(t)
            }),
            (
                "fig8d_ve",
                "d",
                "piston dynamics, expansion chamber volume V_e",
                |c, t| c.ve_panel(t),
            ),
            ("fig8e_xv", "e", "combustion valve lift x_v", |c, t| {
                c.xv_panel(t)
            }),
            (
                "fig8f_injection",
                "f",
                "air/fuel injection duration per cycle",
                |c, t| c.injection_panel(t),
            ),
        ];
        let grid_panels = parts
            .iter()
            .map(|(_, letter, what, build)| {
                build(self, Some(&format!("({letter}) {}", capitalise(what))))
            })
            .collect();
        let mut figures = vec![self.figure(
            "fig8_closed_loop",
            "Fig. 8, closed loop with the pressure-based iterative controller",
            SIX_PANELS,
            (3, 2),
            grid_panels,
        )];
        figures.extend(parts.iter().map(|(stem, letter, what, build)| {
            self.figure(
                stem,
                &format!("Fig. 8{letter}, {what}"),
                SINGLE,
                (1, 1),
                vec![build(self, None)],
            )
        }));
        figures
    }

    fn generic(&self) -> Figure {
        self.figure(
            "pc",
            &format!(
                "combustion chamber pressure P_c (kind \"{}\")",
                self.input.kind
            ),
            SINGLE,
            (1, 1),
            vec![self.pc_panel(None, Vec::new())],
        )
    }
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_uppercase().chain(c).collect())
        .unwrap_or_default()
}

/// The figures for `input.kind` (see the module table in `plots`).
pub fn figures_for(input: &PlotInput) -> Vec<Figure> {
    let ctx = Context::new(input);
    let mut figures = match input.kind {
        "injection" => vec![ctx.fig5()],
        "open-combustion" => ctx.fig6(),
        "closed-loop" => ctx.fig8(),
        _ => vec![ctx.generic()],
    };
    if let Some(band) = &input.supply {
        figures.extend(super::supply::figures(input, band, ctx.warning.clone()));
    }
    figures
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn critical_ratio_for_gamma_1_3() {
        assert!((critical_pressure_ratio(1.3) - 0.5457).abs() < 1e-4);
    }
}
