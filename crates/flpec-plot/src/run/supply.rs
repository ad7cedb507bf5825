//! The air-supply figures (issue 9), for a run with a finite reservoir: the reservoir pressure
//! in its band, the loads' demand against what they got, each cycle's charge against the air it
//! delivered, and where each cycle's fuel energy went.

use plotters::style::{Color, RGBColor};

use super::{CyclePoint, PlotInput, SupplyBand};
use crate::figure::{Figure, Line, Markers, Panel, Reference, Shape};

const SIZE: (u32, u32) = (1400, 900);
const C_BLUE: RGBColor = RGBColor(31, 119, 180);
const C_ORANGE: RGBColor = RGBColor(230, 110, 0);
const C_GREEN: RGBColor = RGBColor(30, 150, 40);
const C_RED: RGBColor = RGBColor(214, 39, 40);
const C_PURPLE: RGBColor = RGBColor(148, 103, 189);
const C_GREY: RGBColor = RGBColor(110, 110, 110);

/// The file stems of the supply figures (written by `figures`), in order.
pub const STEMS: [&str; 4] = [
    "supply_pressure",
    "supply_flow",
    "supply_cycle_mass",
    "supply_cycle_energy",
];

/// The four figures of a run with a finite reservoir (`band` given).
pub(super) fn figures(
    input: &PlotInput,
    band: &SupplyBand,
    warning: Option<String>,
) -> Vec<Figure> {
    let title = |what: &str| format!("{}: {what}", input.scenario);
    let fig = |stem: &str, what: &str, panel: Panel| Figure {
        file_stem: stem.to_string(),
        title: title(what),
        warning: warning.clone(),
        size: SIZE,
        grid: (1, 1),
        panels: vec![panel],
    };
    vec![
        fig(
            STEMS[0],
            "reservoir pressure and its set-point band",
            pressure(input, band),
        ),
        fig(
            STEMS[1],
            "demand against flow delivered to the loads",
            flow(input),
        ),
        fig(
            STEMS[2],
            "charge injected and air delivered per cycle",
            cycle_mass(input.cycles),
        ),
        fig(
            STEMS[3],
            "where each cycle's fuel energy went",
            cycle_energy(input.cycles),
        ),
    ]
}

/// The trace's time in s and the column `name` scaled by `factor`, or the panel's note.
fn series(input: &PlotInput, name: &str, factor: f64) -> Result<(Vec<f64>, Vec<f64>), String> {
    match (input.trace.get("t_s"), input.trace.get(name)) {
        (Some(t), Some(y)) => Ok((t.to_vec(), y.iter().map(|v| v * factor).collect())),
        _ => Err(format!("{name} not recorded in this run")),
    }
}

fn line(label: &str, (x, y): (Vec<f64>, Vec<f64>), color: RGBColor, width: u32) -> Line {
    Line {
        label: Some(label.to_string()),
        x,
        y,
        color: color.to_rgba(),
        width,
    }
}

fn pressure(input: &PlotInput, band: &SupplyBand) -> Panel {
    let kpa = 1e-3;
    let mut panel = Panel {
        x_label: "time t [s]".into(),
        y_label: "reservoir pressure P_r [kPa]".into(),
        ..Panel::default()
    };
    if let Ok(s) = series(input, "p_reservoir_sensor_pa", kpa) {
        panel.lines.push(Line {
            color: C_GREY.mix(0.5),
            ..line("sensed", s, C_GREY, 1)
        });
    }
    match series(input, "p_reservoir_pa", kpa) {
        Ok(s) => panel.lines.push(line("P_r (plant)", s, C_BLUE, 2)),
        Err(note) => panel.note = Some(note),
    }
    let (sp, half) = (band.set_point_pa, 0.5 * band.band_pa);
    panel.references = vec![
        Reference {
            label: format!("set point {:.0} kPa", sp * kpa),
            y: sp * kpa,
            color: C_GREEN,
        },
        Reference {
            label: format!("band ±{:.0} kPa (pause above, resume below)", half * kpa),
            y: (sp + half) * kpa,
            color: C_ORANGE,
        },
        Reference {
            label: String::new(),
            y: (sp - half) * kpa,
            color: C_ORANGE,
        },
        Reference {
            label: "±5 % of the set point".into(),
            y: 1.05 * sp * kpa,
            color: C_RED,
        },
        Reference {
            label: String::new(),
            y: 0.95 * sp * kpa,
            color: C_RED,
        },
    ];
    panel
}

fn flow(input: &PlotInput) -> Panel {
    let g_per_s = 1e3;
    let mut panel = Panel {
        x_label: "time t [s]".into(),
        y_label: "mass flow [g/s]".into(),
        ..Panel::default()
    };
    let mut missing = Vec::new();
    let demand = match series(input, "mdot_demand_kg_per_s", g_per_s) {
        Ok(s) if s.1.iter().any(|v| *v != 0.0) => Some(s),
        Ok(_) => None,
        Err(n) => {
            missing.push(n);
            None
        }
    };
    let delivered_label = if demand.is_some() {
        "delivered to the loads"
    } else {
        "delivered to the loads (orifice loads: each draws what P_r drives through it, no separate demand)"
    };
    // The demand first and wide, so the delivery drawn over it shows where they coincide.
    if let Some(s) = demand {
        panel
            .lines
            .push(line("demanded (profile loads)", s, C_ORANGE, 6));
    }
    match series(input, "mdot_load_kg_per_s", g_per_s) {
        Ok(s) => {
            let delivered_label = if s.1.iter().all(|v| *v == 0.0) {
                "delivered to the loads (none drew air in this run)"
            } else {
                delivered_label
            };
            panel
                .lines
                .push(line(delivered_label, s.clone(), C_BLUE, 2));
            panel.lines.push(line(
                "delivered to the loads, 0.5 s running mean",
                (s.0.clone(), running_mean(&s.0, &s.1, MEAN_WINDOW_S)),
                C_PURPLE,
                3,
            ));
        }
        Err(n) => missing.push(n),
    }
    // The pump's delivery from the cycles' exact masses (the trace's 1 ms rows undersample its
    // 1-2 ms pulses): each cycle's air spread over its window, then the same running mean.
    if let Some(t) = input.trace.get("t_s") {
        let windows: Vec<(f64, f64, f64)> = input
            .cycles
            .iter()
            .filter_map(|c| c.energy)
            .filter(|e| e.energy_window_end_s > e.energy_window_start_s)
            .map(|e| {
                let (a, b) = (e.energy_window_start_s, e.energy_window_end_s);
                (a, b, e.air_delivered_kg / (b - a) * g_per_s)
            })
            .collect();
        if !windows.is_empty() {
            let mut k = 0;
            let rate: Vec<f64> = t
                .iter()
                .map(|&ti| {
                    while k + 1 < windows.len() && ti >= windows[k].1 {
                        k += 1;
                    }
                    if ti >= windows[k].0 && ti <= windows[k].1 {
                        windows[k].2
                    } else {
                        0.0
                    }
                })
                .collect();
            let mean = running_mean(t, &rate, MEAN_WINDOW_S);
            panel.lines.push(line(
                "pumped into the reservoir, 0.5 s running mean",
                (t.to_vec(), mean),
                C_GREEN,
                3,
            ));
        }
    }
    if !missing.is_empty() {
        panel.note = Some(missing.join("; "));
    }
    panel
}

/// The window of the running means of `supply_flow` \[s\] (the built-in load's period).
const MEAN_WINDOW_S: f64 = 0.5;

/// The mean of `y` over `[t - w/2, t + w/2]` at every `t`, by the trapezoidal rule; NaN (not
/// drawn) where the window does not fit in the trace; `t` non-decreasing.
fn running_mean(t: &[f64], y: &[f64], w: f64) -> Vec<f64> {
    let mut integral = vec![0.0; t.len()];
    for i in 1..t.len() {
        integral[i] = integral[i - 1] + 0.5 * (y[i] + y[i - 1]) * (t[i] - t[i - 1]);
    }
    let (mut lo, mut hi) = (0, 0);
    (0..t.len())
        .map(|i| {
            while t[lo] < t[i] - 0.5 * w {
                lo += 1;
            }
            while hi + 1 < t.len() && t[hi + 1] <= t[i] + 0.5 * w {
                hi += 1;
            }
            let span = t[hi] - t[lo];
            let fits = t[i] - 0.5 * w >= t[0] && t[i] + 0.5 * w <= t[t.len() - 1];
            if !fits {
                f64::NAN
            } else if span > 0.0 {
                (integral[hi] - integral[lo]) / span
            } else {
                y[i]
            }
        })
        .collect()
}

fn cycle_mass(cycles: &[CyclePoint]) -> Panel {
    let mg = 1e6;
    let pts = |f: fn(&flpec_sim::summary::CycleEnergy) -> f64| -> Vec<(f64, f64)> {
        cycles
            .iter()
            .filter_map(|c| c.energy.map(|e| (c.index as f64, f(&e) * mg)))
            .collect()
    };
    let mut panel = Panel {
        x_label: "controller cycle index".into(),
        y_label: "mass per cycle [mg]".into(),
        x_integer: true,
        ..Panel::default()
    };
    let sets = [
        (
            "charge injected (mixture)",
            pts(|e| e.charge_kg),
            C_ORANGE,
            Shape::Triangle,
        ),
        (
            "air delivered to the reservoir",
            pts(|e| e.air_delivered_kg),
            C_BLUE,
            Shape::Circle,
        ),
    ];
    for (label, points, color, shape) in sets {
        if points.len() > 1 {
            panel.lines.push(Line {
                label: None,
                x: points.iter().map(|p| p.0).collect(),
                y: points.iter().map(|p| p.1).collect(),
                color: color.mix(0.5),
                width: 1,
            });
        }
        panel.markers.push(Markers {
            label: label.into(),
            points,
            color,
            shape,
        });
    }
    if cycles.iter().all(|c| c.energy.is_none()) {
        panel.note = Some("no cycles in this run".into());
    }
    panel
}

/// The four parts of a cycle's fuel energy `E_c` \[J\], which add up to it exactly: not
/// released (`E_c - Q`), left with the exhaust (`H_exh - H_inj + dU_ce`), pump work `W_p`,
/// and the piston's damping, impacts and motion (`W_e - W_p`).
pub fn energy_parts(e: &flpec_sim::summary::CycleEnergy) -> [f64; 4] {
    [
        e.fuel_energy_j - e.heat_released_j,
        e.exhaust_enthalpy_out_j - e.charge_enthalpy_in_j + e.chamber_energy_change_j,
        e.pump_work_j,
        e.piston_work_j - e.pump_work_j,
    ]
}

fn cycle_energy(cycles: &[CyclePoint]) -> Panel {
    let parts = [
        ("not released (E_c - Q)", C_GREY),
        ("exhaust, net of the charge's enthalpy", C_RED),
        ("pump work W_p", C_GREEN),
        ("piston damping, impacts, motion (W_e - W_p)", C_PURPLE),
    ];
    let n = cycles.iter().filter(|c| c.energy.is_some()).count().max(1);
    // Bars as thick vertical strokes, about 70 % of the space per cycle on a 1400 px figure.
    let width = ((0.7 * 1150.0 / n as f64) as u32).clamp(1, 40);
    let mut panel = Panel {
        x_label: "controller cycle index".into(),
        y_label: "energy per cycle [J]".into(),
        x_integer: true,
        ..Panel::default()
    };
    let mut labelled = [false; 4];
    for c in cycles {
        let Some(e) = c.energy else { continue };
        let x = c.index as f64;
        let (mut up, mut down) = (0.0, 0.0);
        for (k, v) in energy_parts(&e).into_iter().enumerate() {
            let (from, to) = if v >= 0.0 {
                up += v;
                (up - v, up)
            } else {
                down += v;
                (down - v, down)
            };
            let label = (!labelled[k]).then(|| parts[k].0.to_string());
            labelled[k] = true;
            panel.lines.push(Line {
                label,
                x: vec![x, x],
                y: vec![from, to],
                color: parts[k].1.to_rgba(),
                width,
            });
        }
    }
    let fuel: Vec<(f64, f64)> = cycles
        .iter()
        .filter_map(|c| c.energy.map(|e| (c.index as f64, e.fuel_energy_j)))
        .collect();
    if fuel.is_empty() {
        panel.note = Some("no cycles in this run".into());
    } else {
        panel.markers.push(Markers {
            label: "fuel energy E_c (the bar's top)".into(),
            points: fuel,
            color: RGBColor(0, 0, 0),
            shape: Shape::Cross,
        });
    }
    panel
}
