//! The metrics of one engine run, all taken from its [`Summary`] (the run writes no trace).
//!
//! | column | unit | from the summary |
//! |---|---|---|
//! | `spark_rate_hz` | Hz | combustions (sparks that fired) over the run's duration |
//! | `converged_injection_s` | s | `converged_injection_duration_s` (mean of the last five cycles) |
//! | `air_delivered_kg` | kg | `performance.pumped_mass_kg` |
//! | `air_delivered_kg_per_s` | kg/s | the same over the run's duration |
//! | `net_air_kg` | kg | `performance.net_delivered_kg` (delivered minus the injector's use) |
//! | `net_air_kg_per_s` | kg/s | the same over the run's duration |
//! | `fuel_energy_j` | J | `performance.fuel_energy_j` (`sum E_c`) |
//! | `fuel_energy_per_kg_air_j_per_kg` | J/kg | fuel energy over air delivered; empty when none was |
//! | `isothermal_efficiency` | - | `performance.isothermal_efficiency` |
//! | `peak_pc_pa` | Pa | largest `combustion[].peak_pc_pa` |
//! | `peak_pp_sensed_pa` | Pa | largest `cycles[].max_pp_pa` (the controller's sensed `P_p`) |
//! | `peak_valve_lift_m` | m | largest `combustion[].max_valve_lift_m` (combustion valve) |
//! | `valve_lift_fraction` | - | combustions whose valve lifted off, over combustions |
//! | `pumping_fraction` | - | cycles the controller saw pump, over cycles with a verdict |
//! | `misfires` | - | cycles whose spark did not ignite |
//! | `mass_balance_relative` | - | `mass_balance.relative` |
//! | `energy_balance_relative` | - | `energy_balance.relative` |
//! | `solver_steps` | - | `solver.steps` |
//!
//! The run's duration is `t_end_s` for a complete run and `t_reached_s` otherwise (an earlier
//! run loop reported a `t_reached_s` far beyond `t_end_s` on extreme designs, piston 0.1 kg at
//! 2 MPa supply; the rates no longer depend on it).
//!
//! Not in the summary, so left out: the plant's own peak `P_p` (only the sensed one is kept
//! per cycle), the piston's stroke and the exhaust valve's lift.

use flpec_sim::Summary;

/// Every metric column, in `results.csv` order.
pub const NAMES: [&str; 18] = [
    "spark_rate_hz",
    "converged_injection_s",
    "air_delivered_kg",
    "air_delivered_kg_per_s",
    "net_air_kg",
    "net_air_kg_per_s",
    "fuel_energy_j",
    "fuel_energy_per_kg_air_j_per_kg",
    "isothermal_efficiency",
    "peak_pc_pa",
    "peak_pp_sensed_pa",
    "peak_valve_lift_m",
    "valve_lift_fraction",
    "pumping_fraction",
    "misfires",
    "mass_balance_relative",
    "energy_balance_relative",
    "solver_steps",
];

/// The metrics plotted by default.
pub const PLOTTED: [&str; 10] = [
    "air_delivered_kg_per_s",
    "net_air_kg_per_s",
    "isothermal_efficiency",
    "fuel_energy_per_kg_air_j_per_kg",
    "spark_rate_hz",
    "converged_injection_s",
    "peak_pc_pa",
    "peak_valve_lift_m",
    "valve_lift_fraction",
    "pumping_fraction",
];

/// A readable label with a display unit and the factor from SI to it, for plot axes.
pub fn label(metric: &str) -> (String, f64) {
    let (text, factor) = match metric {
        "spark_rate_hz" => ("spark rate [Hz]", 1.0),
        "converged_injection_s" => ("converged injection duration [ms]", 1e3),
        "air_delivered_kg" => ("air delivered [g]", 1e3),
        "air_delivered_kg_per_s" => ("air delivered [g/s]", 1e3),
        "net_air_kg" => ("net air delivered [g]", 1e3),
        "net_air_kg_per_s" => ("net air delivered [g/s]", 1e3),
        "fuel_energy_j" => ("fuel energy [J]", 1.0),
        "fuel_energy_per_kg_air_j_per_kg" => ("fuel energy per kg of air [MJ/kg]", 1e-6),
        "isothermal_efficiency" => ("isothermal efficiency [%]", 100.0),
        "peak_pc_pa" => ("peak combustion chamber pressure [MPa]", 1e-6),
        "peak_pp_sensed_pa" => ("peak pump pressure, sensed [kPa]", 1e-3),
        "peak_valve_lift_m" => ("peak combustion valve lift [mm]", 1e3),
        "valve_lift_fraction" => ("combustions that lift the valve [%]", 100.0),
        "pumping_fraction" => ("cycles that pump [%]", 100.0),
        "misfires" => ("misfires [-]", 1.0),
        "mass_balance_relative" => ("mass balance residual [-]", 1.0),
        "energy_balance_relative" => ("first-law residual [-]", 1.0),
        "solver_steps" => ("solver steps [-]", 1.0),
        other => return (other.to_string(), 1.0),
    };
    (text.to_string(), factor)
}

/// A readable axis label for a scenario key, with the factor from SI to its display unit.
pub fn key_label(key: &str) -> (String, f64) {
    let last = key.rsplit('.').next().unwrap_or(key);
    let (unit, factor) = if last.ends_with("_pa") {
        ("kPa", 1e-3)
    } else if last.ends_with("_m3") {
        ("cm³", 1e6)
    } else if last.ends_with("_m2") {
        ("mm²", 1e6)
    } else if last.ends_with("_kg") {
        ("kg", 1.0)
    } else if last.ends_with("_s") {
        ("ms", 1e3)
    } else if last.ends_with("_m") {
        ("mm", 1e3)
    } else {
        ("", 1.0)
    };
    if unit.is_empty() {
        (key.to_string(), factor)
    } else {
        (format!("{key} [{unit}]"), factor)
    }
}

/// The metric values of a run, in [`NAMES`] order.
pub fn from_summary(s: &Summary) -> Vec<Option<f64>> {
    let p = &s.performance;
    let duration = if s.complete {
        s.t_end_s
    } else {
        s.t_reached_s.min(s.t_end_s)
    };
    let per_s = |v: f64| (duration > 0.0).then(|| v / duration);
    let max = |it: &mut dyn Iterator<Item = f64>| {
        it.fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))))
    };
    let cycles = s.cycles.as_deref().unwrap_or(&[]);
    let verdicts: Vec<bool> = cycles.iter().filter_map(|c| c.pumped).collect();
    let lifted = s
        .combustion
        .iter()
        .filter(|c| c.valve_liftoff_s.is_some())
        .count();
    let values = [
        per_s(s.combustion.len() as f64),
        s.converged_injection_duration_s,
        Some(p.pumped_mass_kg),
        per_s(p.pumped_mass_kg),
        Some(p.net_delivered_kg),
        per_s(p.net_delivered_kg),
        Some(p.fuel_energy_j),
        (p.pumped_mass_kg > 0.0).then(|| p.fuel_energy_j / p.pumped_mass_kg),
        Some(p.isothermal_efficiency),
        max(&mut s.combustion.iter().map(|c| c.peak_pc_pa)),
        max(&mut cycles.iter().filter_map(|c| c.max_pp_pa)),
        max(&mut s.combustion.iter().map(|c| c.max_valve_lift_m)),
        (!s.combustion.is_empty()).then(|| lifted as f64 / s.combustion.len() as f64),
        (!verdicts.is_empty())
            .then(|| verdicts.iter().filter(|v| **v).count() as f64 / verdicts.len() as f64),
        s.cycles
            .as_ref()
            .map(|c| c.iter().filter(|c| c.misfire).count() as f64),
        Some(s.mass_balance.relative),
        Some(s.energy_balance.relative),
        Some(s.solver.steps as f64),
    ];
    values
        .into_iter()
        .map(|v| v.filter(|x| x.is_finite()))
        .collect()
}

/// Warning tags of a run: `no_spark`, `no_pumping` (no cycle pumped), `valve_never_lifted`
/// (sparks fired but the combustion valve never left its seat), `incomplete`.
pub fn warnings(s: &Summary) -> Vec<String> {
    let mut w = Vec::new();
    if !s.complete {
        w.push("incomplete".to_string());
    }
    if s.combustion.is_empty() {
        w.push("no_spark".to_string());
    } else if s.combustion.iter().all(|c| c.valve_liftoff_s.is_none()) {
        w.push("valve_never_lifted".to_string());
    }
    if let Some(cycles) = &s.cycles {
        if !cycles.iter().any(|c| c.pumped == Some(true)) {
            w.push("no_pumping".to_string());
        }
    } else if s.performance.pumped_mass_kg <= 0.0 && s.kind == "closed-loop" {
        w.push("no_pumping".to_string());
    }
    w
}
