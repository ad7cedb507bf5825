//! The plot writer on synthetic runs of each kind: the files exist, are real images of a
//! readable size, carry their titles, and an incomplete run says so.

use std::path::{Path, PathBuf};
use std::time::Instant;

use flpec_plot::{energy_parts, write_plots, CyclePoint, PlotInput, RunFigures, SUPPLY_FIGURES};
use flpec_sim::record::Columns;

const P_ATM: f64 = 101_325.0;
const P_S: f64 = 600_000.0;

/// A fresh, empty directory under the system temp dir.
fn temp_dir(tag: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let dir =
        std::env::temp_dir().join(format!("flpec-plots-{tag}-{}-{nanos}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn columns(n: usize, t_end: f64, cols: &[(&str, &dyn Fn(f64) -> f64)]) -> Columns {
    let t: Vec<f64> = (0..n).map(|i| t_end * i as f64 / (n - 1) as f64).collect();
    let mut names = vec!["t_s".to_string()];
    let mut data = vec![t.clone()];
    for (name, f) in cols {
        names.push(name.to_string());
        data.push(t.iter().map(|&x| f(x)).collect());
    }
    Columns { names, data }
}

fn injection_trace() -> Columns {
    let rise = |t: f64| P_ATM + (P_S * 0.93 - P_ATM) * (1.0 - (-t / 0.012).exp());
    columns(
        4001,
        0.04,
        &[
            ("pc_pa", &rise),
            ("tc_k", &|t| 300.0 + 40.0 * t / 0.04),
            ("mdot_inj_kg_per_s", &|_| 1e-3),
        ],
    )
}

fn open_combustion_trace() -> Columns {
    let spark = 0.04;
    let pc = move |t: f64| {
        if t < spark {
            550_000.0
        } else {
            let s = t - spark;
            550_000.0 + 3.0e6 * (s / 0.004) * (-(s / 0.004)).exp() * 2.7
        }
    };
    let xv = move |t: f64| {
        if t < spark + 0.006 {
            0.0
        } else {
            (2.5e-3_f64).min((t - spark - 0.006) * 1.0)
        }
    };
    let released = move |t: f64| {
        if t < spark {
            0.0
        } else {
            93.8 * (1.0 - (-(t - spark) / 0.003).exp())
        }
    };
    let q = move |t: f64| 130.2 - released(t);
    columns(
        20_001,
        0.08,
        &[
            ("pc_pa", &pc),
            ("xv_m", &xv),
            ("q_j", &q),
            ("heat_released_j", &released),
        ],
    )
}

fn closed_loop_trace() -> (Columns, Vec<CyclePoint>) {
    let period = 0.1;
    let phase = move |t: f64| (t % period) / period;
    let pc = move |t: f64| P_ATM + 4.0e6 * (-((phase(t) - 0.05) / 0.01).powi(2)).exp();
    let pe = move |t: f64| P_ATM + 1.5e6 * (-((phase(t) - 0.08) / 0.03).powi(2)).exp();
    let pp = move |t: f64| P_ATM + 900_000.0 * (-((phase(t) - 0.3) / 0.08).powi(2)).exp();
    // Deterministic "noise" on the sensed pump pressure, with a one-sample spike.
    let pp_sensed = move |t: f64| {
        let spike = if (t - 0.5).abs() < 2.6e-5 {
            400_000.0
        } else {
            0.0
        };
        pp(t) + 20_000.0 * (t * 91_733.0).sin() + spike
    };
    let ve = move |t: f64| 40e-6 + 120e-6 * (std::f64::consts::PI * phase(t)).sin();
    let xv = move |t: f64| 3e-3 * (-((phase(t) - 0.07) / 0.02).powi(2)).exp();
    let trace = columns(
        20_001,
        1.0,
        &[
            ("pc_pa", &pc),
            ("pe_pa", &pe),
            ("pp_pa", &pp),
            ("pp_sensor_pa", &pp_sensed),
            ("ve_m3", &ve),
            ("xv_m", &xv),
            ("spark", &|t| if phase(t) < 0.01 { 1.0 } else { 0.0 }),
        ],
    );
    let cycles = (0..10)
        .map(|i| CyclePoint {
            index: i,
            t_spark_s: i as f64 * period,
            injection_duration_s: 0.027 + 0.01 * (-(i as f64) / 2.0).exp(),
            pumped: match i {
                0 | 1 => Some(false),
                9 => None,
                _ => Some(true),
            },
            energy: None,
        })
        .collect();
    (trace, cycles)
}

fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    assert_eq!(&bytes[12..16], b"IHDR");
    let w = u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]);
    let h = u32::from_be_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
    (w, h)
}

/// Checks every expected figure was written as a plausible PNG and an SVG with `title_text`.
fn check(written: &[PathBuf], dir: &Path, stems: &[&str], title_text: &str) {
    assert_eq!(written.len(), 2 * stems.len(), "written: {written:?}");
    for stem in stems {
        let png = dir.join(format!("{stem}.png"));
        let svg = dir.join(format!("{stem}.svg"));
        assert!(
            written.contains(&png) && written.contains(&svg),
            "{stem} not reported"
        );
        let bytes = std::fs::read(&png).expect("PNG written");
        let (w, h) = png_size(&bytes);
        assert!(w >= 640 && h >= 400, "{stem}.png is {w}x{h}");
        // A blank image of this size compresses to a few hundred bytes.
        assert!(
            bytes.len() > 8000,
            "{stem}.png is only {} bytes",
            bytes.len()
        );
        let text = std::fs::read_to_string(&svg).expect("SVG written");
        assert!(
            text.contains("<svg") && text.contains("<text"),
            "{stem}.svg has no text"
        );
        assert!(text.contains(title_text), "{stem}.svg lacks {title_text:?}");
        assert!(
            text.contains("<polyline") || text.contains("<path"),
            "{stem}.svg has no lines"
        );
    }
}

fn input<'a>(
    kind: &'a str,
    trace: &'a Columns,
    cycles: &'a [CyclePoint],
    complete: bool,
) -> PlotInput<'a> {
    PlotInput {
        scenario: kind,
        kind,
        trace,
        cycles,
        supply_pressure_pa: P_S,
        atmosphere_pressure_pa: P_ATM,
        supply: None,
        complete,
    }
}

#[test]
fn injection_writes_figure_5() {
    let trace = injection_trace();
    let dir = temp_dir("injection");
    let written = write_plots(&input("injection", &trace, &[], true), &dir).unwrap();
    check(&written, &dir, &["fig5_injection_pc"], "Fig. 5");
    let svg = std::fs::read_to_string(dir.join("fig5_injection_pc.svg")).unwrap();
    assert!(svg.contains("choked limit"));
    assert!(!svg.contains("INCOMPLETE"));
}

#[test]
fn open_combustion_writes_figure_6() {
    let trace = open_combustion_trace();
    let dir = temp_dir("open-combustion");
    let written = write_plots(&input("open-combustion", &trace, &[], true), &dir).unwrap();
    check(
        &written,
        &dir,
        &["fig6a_combustion_pc", "fig6b_heat_release"],
        "Fig. 6",
    );
}

#[test]
fn closed_loop_writes_figure_8_quickly() {
    let (trace, cycles) = closed_loop_trace();
    let dir = temp_dir("closed-loop");
    let start = Instant::now();
    let written = write_plots(&input("closed-loop", &trace, &cycles, true), &dir).unwrap();
    let elapsed = start.elapsed();
    check(
        &written,
        &dir,
        &[
            "fig8_closed_loop",
            "fig8a_pc",
            "fig8b_pe",
            "fig8c_pp",
            "fig8d_ve",
            "fig8e_xv",
            "fig8f_injection",
        ],
        "Fig. 8",
    );
    let f = std::fs::read_to_string(dir.join("fig8f_injection.svg")).unwrap();
    assert!(f.contains("pumped") && f.contains("did not pump") && f.contains("unknown"));
    if !cfg!(debug_assertions) {
        assert!(
            elapsed.as_secs_f64() < 2.0,
            "closed-loop plots took {elapsed:?}"
        );
    }
    eprintln!("closed-loop plots in {elapsed:?} into {}", dir.display());
}

#[test]
fn incomplete_run_is_marked_in_every_title() {
    let (trace, cycles) = closed_loop_trace();
    // Cut the run at 0.42 s, as a failed run would be.
    let rows = 8401;
    let cut = Columns {
        names: trace.names.clone(),
        data: trace.data.iter().map(|c| c[..rows].to_vec()).collect(),
    };
    let dir = temp_dir("incomplete");
    let written = write_plots(&input("closed-loop", &cut, &cycles[..5], false), &dir).unwrap();
    assert_eq!(written.len(), 14);
    for svg in written
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
    {
        let text = std::fs::read_to_string(svg).unwrap();
        assert!(
            text.contains("INCOMPLETE RUN (stopped at t = 0.4200 s)"),
            "{} not marked incomplete",
            svg.display()
        );
    }
}

#[test]
fn unknown_kind_and_missing_columns_still_plot() {
    // No pressure column at all, unknown kind: a generic figure with a note, never an error.
    let trace = columns(100, 1.0, &[("tc_k", &|t| 300.0 + t)]);
    let dir = temp_dir("generic");
    let written = write_plots(&input("pump-test", &trace, &[], true), &dir).unwrap();
    check(&written, &dir, &["pc"], "pump-test");
    let svg = std::fs::read_to_string(dir.join("pc.svg")).unwrap();
    assert!(svg.contains("not recorded in this run: pc_pa"));

    // A closed-loop run that recorded nothing and had no cycles.
    let empty = Columns::default();
    let dir = temp_dir("empty");
    let written = write_plots(&input("closed-loop", &empty, &[], false), &dir).unwrap();
    assert_eq!(written.len(), 14);
    let svg = std::fs::read_to_string(dir.join("fig8_closed_loop.svg")).unwrap();
    assert!(svg.contains("INCOMPLETE RUN (stopped at t = unknown s)"));
    assert!(svg.contains("no controller cycles recorded"));
}

#[test]
fn air_supply_writes_its_four_figures_from_a_run() {
    // A real run (2 s of the built-in scenario): the figures read its trace and the summary's
    // per-cycle terms.
    let scenario =
        flpec_sim::Scenario::load("air-supply", &["simulation.t_end_s=2".to_string()]).unwrap();
    let dir = temp_dir("air-supply");
    let files = flpec_sim::output::run_to_dir(&scenario, &dir, Some(&RunFigures), &mut []).unwrap();
    let plots = dir.join("plots");
    let mut stems: Vec<&str> = vec!["fig8_closed_loop"];
    stems.extend(SUPPLY_FIGURES);
    for stem in stems {
        assert!(
            files.plots.contains(&plots.join(format!("{stem}.png"))),
            "{stem}"
        );
    }
    let supply: Vec<PathBuf> = files
        .plots
        .iter()
        .filter(|p| SUPPLY_FIGURES.iter().any(|s| p.file_stem().unwrap() == *s))
        .cloned()
        .collect();
    check(&supply, &plots, &SUPPLY_FIGURES, "air-supply");
    let svg = |stem: &str| std::fs::read_to_string(plots.join(format!("{stem}.svg"))).unwrap();
    let p = svg("supply_pressure");
    assert!(p.contains("reservoir pressure P_r [kPa]") && p.contains("set point 620 kPa"));
    assert!(p.contains("±5 % of the set point"));
    let f = svg("supply_flow");
    assert!(f.contains("mass flow [g/s]") && f.contains("delivered to the loads"));
    assert!(f.contains("pumped into the reservoir, 0.5 s running mean"));
    assert!(f.contains("no separate demand"));
    let m = svg("supply_cycle_mass");
    assert!(m.contains("mass per cycle [mg]") && m.contains("charge injected"));
    let e = svg("supply_cycle_energy");
    assert!(e.contains("energy per cycle [J]") && e.contains("pump work W_p"));
    assert!(e.contains("not released") && e.contains("fuel energy E_c"));
    // The bars' four parts add up to each cycle's fuel energy.
    let cycles = files.summary.cycles.as_deref().unwrap();
    assert!(cycles.len() > 3);
    for c in cycles {
        let en = c.energy.unwrap();
        let sum: f64 = energy_parts(&en).iter().sum();
        assert!(
            (sum - en.fuel_energy_j).abs() < 1e-9 * en.fuel_energy_j.max(1.0),
            "{sum} vs {en:?}"
        );
    }
}

#[test]
fn no_supply_figures_without_a_finite_reservoir() {
    let scenario =
        flpec_sim::Scenario::load("closed-loop", &["simulation.t_end_s=0.2".to_string()]).unwrap();
    let dir = temp_dir("closed-loop-run");
    let files = flpec_sim::output::run_to_dir(&scenario, &dir, Some(&RunFigures), &mut []).unwrap();
    assert!(!files.plots.is_empty());
    assert!(files.plots.iter().all(|p| !p
        .file_stem()
        .unwrap()
        .to_string_lossy()
        .starts_with("supply_")));
}

#[test]
fn supply_flow_draws_a_profile_loads_demand() {
    let dir = temp_dir("profile-demand");
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("demand.csv");
    std::fs::write(&csv, "t_s,mdot_kg_per_s\n0,1e-4\n0.3,4e-4\n").unwrap();
    let sets = [
        "simulation.t_end_s=0.6".to_string(),
        format!(
            "loads=[{{kind = \"profile\", profile_csv = \"{}\", regulator_pa = 400000}}]",
            csv.display()
        ),
    ];
    let scenario = flpec_sim::Scenario::load("air-supply", &sets).unwrap();
    let files =
        flpec_sim::output::run_to_dir(&scenario, &dir.join("run"), Some(&RunFigures), &mut [])
            .unwrap();
    assert!(files.summary.supply.unwrap().demanded_kg > 0.0);
    let svg = std::fs::read_to_string(dir.join("run/plots/supply_flow.svg")).unwrap();
    assert!(svg.contains("demanded (profile loads)"));
    assert!(!svg.contains("no separate demand"));
}
