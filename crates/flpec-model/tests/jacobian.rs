//! The analytic Jacobian of the engine against central finite differences of `derivatives`,
//! at every step of real trajectories of the three configurations:
//!
//! - the chamber alone, filled through the injector (choked, subsonic, then in the band);
//! - the open-chamber test through its injection (valve latched) and after the spark (lift-off,
//!   free flight, the stop, the discharge);
//! - the whole device through a spark-driven stroke, the exhaust solenoid on for a while (every
//!   part at its stops and in free motion, two-way flows both ways, the pump's check valves).
//!
//! Entries are compared in the dimensionless form `J_ij s_j / s_i` (`s` the states' tolerance
//! scales), relative to the largest entry of the column. The differences of column `j` are
//! central at `h = 1e-6 max(|y_j|, s_j)` and `h/2`, Richardson-extrapolated (the pump's small
//! volume makes the plain central difference's `O(h^2)` error reach 1e-5 of some columns). **Kinks**: a column is compared only where the two difference points
//! `y +- h e_j`, `y +- h/2 e_j` lie on the same branch of every switch of the right-hand side as `y` itself
//! ([`branches`]: each flow's zero / band / choked / subsonic branch and direction, each valve
//! area's closed / linear / saturated branch, the outflow factor's side of `m_c = m_c(t_s)`);
//! other columns at that state are counted as skipped. The accumulators' columns must be exactly
//! zero, both ways.

use flpec_model::engine::{Configuration, Engine, Inputs, Part};
use flpec_model::flow::FlowLaw;
use flpec_model::gas::Gas;
use flpec_model::mechanics::Contact;
use flpec_model::params::PlantParams;
use flpec_model::plant::{Actuators, Ignition, Plant};
use flpec_ode::{Method, Options, System};

/// Entry-wise relative tolerance.
const TOLERANCE: f64 = 1e-5;
/// Tolerance relative to the column's largest entry (for entries near zero).
const COLUMN_TOLERANCE: f64 = 1e-7;

// ---------------------------------------------------------------------------------------------
// Branch signature.
// ---------------------------------------------------------------------------------------------

/// The branch of one orifice flow: 100 zero, 101 band, 102 choked, 103 subsonic.
fn flow_branch(law: &FlowLaw, area: f64, p_up: f64, p_down: f64) -> i32 {
    if area <= 0.0 || p_up <= p_down {
        return 100;
    }
    let r = p_down / p_up;
    if 1.0 - r < law.band {
        101
    } else if r <= law.critical_ratio {
        102
    } else {
        103
    }
}

/// A two-way flow's branch, negative when it flows from b to a (no direction through a shut
/// valve: both are zero with zero derivatives).
fn two_way_branch(law_a: &FlowLaw, law_b: &FlowLaw, area: f64, pa: f64, pb: f64) -> i32 {
    if area <= 0.0 {
        100
    } else if pa >= pb {
        flow_branch(law_a, area, pa, pb)
    } else {
        -flow_branch(law_b, area, pb, pa)
    }
}

/// A valve area's branch: 200 closed, 201 linear, 202 saturated.
fn area_branch(r: f64, r_stem: f64, x: f64) -> i32 {
    let linear = 2.0 * std::f64::consts::PI * r * x.max(0.0);
    let saturated = std::f64::consts::PI * (r * r - r_stem * r_stem);
    if x <= 0.0 {
        200
    } else if linear < saturated {
        201
    } else {
        202
    }
}

struct Laws {
    c: FlowLaw,
    e: FlowLaw,
    p: FlowLaw,
    air: FlowLaw,
    supply: FlowLaw,
}

fn laws(prm: &PlantParams) -> Laws {
    let band = prm.flow.regularisation_band;
    let law = |gamma| {
        FlowLaw::new(
            Gas {
                gamma,
                r_j_per_kg_k: prm.gas.r_j_per_kg_k,
            },
            band,
        )
    };
    Laws {
        c: law(prm.gas.gamma_c),
        e: law(prm.gas.gamma_e),
        p: law(prm.gas.gamma_p),
        air: law(prm.gas.gamma_atmosphere),
        supply: law(prm.gas.gamma_supply),
    }
}

/// Every branch switch of the right-hand side at `y`, as a list of integers; `None` where `y`
/// is outside the domain. `m_spark` is `m_c(t_s)` of the current combustion.
fn branches(engine: &Engine, laws: &Laws, m_spark: Option<f64>, y: &[f64]) -> Option<Vec<i32>> {
    let ev = engine.evaluate(y).ok()?;
    let prm = engine.params();
    let l = engine.layout();
    let patm = prm.ambient.pressure_pa;
    let mut b = vec![
        flow_branch(
            &laws.supply,
            prm.injector.cd_area_m2,
            prm.supply.pressure_pa,
            ev.pc_pa,
        ),
        flow_branch(&laws.air, prm.breathe_in.cd_area_m2, patm, ev.pc_pa),
    ];
    if l.combustion_valve.is_some() {
        let v = &prm.combustion_valve;
        let area = v.cd * engine_area(v.head_radius_m, v.stem_radius_m, ev.xv_m);
        let down = if l.e.is_some() { &laws.e } else { &laws.air };
        b.push(area_branch(v.head_radius_m, v.stem_radius_m, ev.xv_m));
        b.push(two_way_branch(&laws.c, down, area, ev.pc_pa, ev.pe_pa));
    }
    if l.exhaust_valve.is_some() {
        let v = &prm.exhaust_valve;
        let area = v.cd * engine_area(v.head_radius_m, v.stem_radius_m, ev.xev_m);
        b.push(area_branch(v.head_radius_m, v.stem_radius_m, ev.xev_m));
        b.push(two_way_branch(&laws.e, &laws.air, area, ev.pe_pa, patm));
    }
    if l.p.is_some() {
        let crack = prm.pump.cracking_pa;
        b.push(flow_branch(
            &laws.air,
            prm.pump.inlet_cd_area_m2,
            patm,
            ev.pp_pa + crack,
        ));
        b.push(flow_branch(
            &laws.p,
            prm.pump.outlet_cd_area_m2,
            ev.pp_pa,
            prm.supply.pressure_pa + crack,
        ));
    }
    if let Some(ms) = m_spark {
        b.push(300 + (y[l.c] / ms < 1.0) as i32);
    }
    Some(b)
}

fn engine_area(r: f64, r_stem: f64, x: f64) -> f64 {
    (2.0 * std::f64::consts::PI * r * x.max(0.0))
        .min(std::f64::consts::PI * (r * r - r_stem * r_stem))
}

// ---------------------------------------------------------------------------------------------
// The comparison.
// ---------------------------------------------------------------------------------------------

/// What the comparisons have seen.
#[derive(Default, Debug)]
struct Coverage {
    states: usize,
    columns_compared: usize,
    columns_skipped: usize,
    entries_compared: usize,
    /// Largest `|J_a - J_fd| / column scale` seen (dimensionless).
    worst: f64,
    worst_at: String,
    /// States with some flow on each branch: band, choked, subsonic (either direction).
    band: usize,
    choked: usize,
    subsonic: usize,
    reverse_flow: usize,
    /// States with a part at a stop, and with a part moving.
    at_stop: usize,
    moving: usize,
    failures: Vec<String>,
}

/// The analytic Jacobian at `y` (row-major), with every entry checked written.
fn analytic(engine: &Engine, y: &[f64]) -> Vec<f64> {
    let n = y.len();
    let mut jac = vec![f64::NAN; n * n];
    engine
        .jacobian(0.0, y, &mut jac)
        .expect("the engine has an analytic Jacobian")
        .expect("physical state");
    assert!(
        jac.iter().all(|v| v.is_finite()),
        "every entry written and finite"
    );
    // The column-major form the solver uses is the same matrix, entry for entry, on the
    // columns it writes (the dynamic states'), and leaves the accumulators' columns alone.
    let mut cm = vec![f64::NAN; n * n];
    engine
        .jacobian_column_major(0.0, y, &mut cm)
        .expect("the engine has a column-major Jacobian")
        .expect("physical state");
    for j in 0..n {
        for i in 0..n {
            let v = cm[j * n + i];
            if engine.is_quadrature(j) {
                assert!(v.is_nan(), "column {j} (a quadrature) written");
            } else {
                assert_eq!(v.to_bits(), jac[i * n + j].to_bits(), "entry ({i}, {j})");
            }
        }
    }
    // The step end's one evaluation gives bitwise what the right-hand side and the event
    // functions give apart.
    let m = engine.event_count();
    let (mut f, mut g) = (vec![f64::NAN; n], vec![f64::NAN; m]);
    engine.derivatives(0.0, y, &mut f).expect("physical state");
    engine.events(0.0, y, &mut g);
    let (mut f2, mut g2) = (vec![f64::NAN; n], vec![f64::NAN; m]);
    engine
        .derivatives_and_events(0.0, y, &mut f2, &mut g2)
        .expect("physical state");
    for (what, a, b) in [("dy/dt", &f, &f2), ("g", &g, &g2)] {
        for (i, (x, z)) in a.iter().zip(b).enumerate() {
            assert_eq!(
                x.to_bits(),
                z.to_bits(),
                "{what}[{i}]: {x} apart, {z} together"
            );
        }
    }
    jac
}

/// Compare `jac` (row-major) with central differences at `y`; record into `cov`.
fn compare(
    engine: &Engine,
    laws: &Laws,
    m_spark: Option<f64>,
    y: &[f64],
    jac: &[f64],
    tag: &str,
    cov: &mut Coverage,
) {
    let n = y.len();
    let a = engine.layout().accumulators;
    let s: Vec<f64> = (0..n).map(|i| engine.absolute_tolerance_scale(i)).collect();
    let here = branches(engine, laws, m_spark, y).expect("physical state");
    cov.states += 1;
    let mut f = [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let mut z = y.to_vec();
    for j in 0..n {
        // Central differences at h and h/2, extrapolated (Richardson: O(h^4)), all four points
        // on the branches of y.
        let h = 1e-6 * y[j].abs().max(s[j]);
        let offsets = [h, -h, 0.5 * h, -0.5 * h];
        let mut ok = true;
        let mut same = true;
        for (k, dz) in offsets.iter().enumerate() {
            z[j] = y[j] + dz;
            ok &= engine.derivatives(0.0, &z, &mut f[k]).is_ok();
            same &= branches(engine, laws, m_spark, &z).as_ref() == Some(&here);
        }
        let d1 = (y[j] + h) - (y[j] - h);
        let d2 = (y[j] + 0.5 * h) - (y[j] - 0.5 * h);
        z[j] = y[j];
        if j >= a {
            // An accumulator: nothing depends on it, exactly.
            let fd_zero = ok && f[0] == f[1] && f[2] == f[3];
            let an_zero = (0..n).all(|i| jac[i * n + j] == 0.0);
            if !(fd_zero && an_zero) {
                cov.failures.push(format!(
                    "{tag}: column {j} ({}) of an accumulator is not zero",
                    engine.state_name(j)
                ));
            }
            continue;
        }
        if !(ok && same) {
            cov.columns_skipped += 1;
            continue;
        }
        cov.columns_compared += 1;
        let fd: Vec<f64> = (0..n)
            .map(|i| {
                let (c1, c2) = ((f[0][i] - f[1][i]) / d1, (f[2][i] - f[3][i]) / d2);
                (4.0 * c2 - c1) / 3.0 * s[j] / s[i]
            })
            .collect();
        let an: Vec<f64> = (0..n).map(|i| jac[i * n + j] * s[j] / s[i]).collect();
        let scale = fd.iter().chain(&an).fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..n {
            cov.entries_compared += 1;
            // The differences' round-off: `f_i` to round-off, over the step, amplified by the
            // extrapolation (below 2 eps |f_i| / h; ten times that allowed).
            let f_max = f.iter().fold(0.0f64, |m, fk| m.max(fk[i].abs()));
            let noise = 10.0 * f64::EPSILON * f_max / h * s[j] / s[i];
            let err = (an[i] - fd[i]).abs();
            let rel = if scale > 0.0 { err / scale } else { 0.0 };
            if rel > cov.worst {
                cov.worst = rel;
                cov.worst_at = format!(
                    "{tag}: d({})/d({})",
                    engine.state_name(i),
                    engine.state_name(j)
                );
            }
            if err > TOLERANCE * fd[i].abs() + COLUMN_TOLERANCE * scale + noise {
                cov.failures.push(format!(
                    "{tag}: d({})/d({}) analytic {:e} vs differences {:e} (column scale {scale:e}, dimensionless)",
                    engine.state_name(i),
                    engine.state_name(j),
                    an[i],
                    fd[i]
                ));
            }
        }
    }
    // What this state exercises.
    cov.band += here.iter().any(|b| b.abs() == 101) as usize;
    cov.choked += here.iter().any(|b| b.abs() == 102) as usize;
    cov.subsonic += here.iter().any(|b| b.abs() == 103) as usize;
    cov.reverse_flow += here.iter().any(|b| *b < -100) as usize;
    let parts = [Part::CombustionValve, Part::Piston, Part::ExhaustValve];
    let present = |p: &Part| match p {
        Part::CombustionValve => engine.layout().combustion_valve.is_some(),
        Part::Piston => engine.layout().piston.is_some(),
        Part::ExhaustValve => engine.layout().exhaust_valve.is_some(),
    };
    cov.at_stop += parts
        .iter()
        .filter(|p| present(p))
        .any(|&p| engine.contact(p) != Contact::Free) as usize;
    cov.moving += parts
        .iter()
        .filter(|p| present(p))
        .any(|&p| engine.contact(p) == Contact::Free) as usize;
}

fn check(
    engine: &Engine,
    laws: &Laws,
    m_spark: Option<f64>,
    y: &[f64],
    tag: &str,
    cov: &mut Coverage,
) {
    let jac = analytic(engine, y);
    compare(engine, laws, m_spark, y, &jac, tag, cov);
}

// ---------------------------------------------------------------------------------------------
// The run loop (as tests/engine.rs drives the engine), checking at every step.
// ---------------------------------------------------------------------------------------------

struct Run {
    plant: Plant,
    laws: Laws,
    m_spark: Option<f64>,
    cov: Coverage,
}

impl Run {
    fn start(params: PlantParams, configuration: Configuration, inputs: Inputs) -> Run {
        let laws = laws(&params);
        let options = Options {
            method: Method::Rodas4,
            rtol: 1e-8,
            atol: 1e-11,
            ..Options::default()
        };
        let mut plant = Plant::new(params, configuration, options).unwrap();
        plant.set_land_on_targets(true);
        let mut run = Run {
            plant,
            laws,
            m_spark: None,
            cov: Coverage::default(),
        };
        run.check_here("start");
        run.apply(inputs, false);
        run
    }

    fn check_here(&mut self, what: &str) {
        let y = self.plant.state().to_vec();
        let tag = format!(
            "{:?} t = {:.6} s ({what})",
            self.plant.engine().configuration(),
            self.plant.t_s()
        );
        check(
            self.plant.engine(),
            &self.laws,
            self.m_spark,
            &y,
            &tag,
            &mut self.cov,
        );
    }

    /// Integrate to `t_stop`, checking at every step's end (after the reset map at an event).
    fn run_to(&mut self, t_stop: f64) {
        while self.plant.t_s() < t_stop {
            self.plant
                .advance_one_step(t_stop)
                .unwrap_or_else(|e| panic!("{e}"));
            self.check_here("step");
        }
    }

    fn apply(&mut self, inputs: Inputs, spark: bool) {
        let applied = self
            .plant
            .apply(Actuators {
                injector_open: inputs.injector_open,
                exhaust_solenoid_on: inputs.exhaust_solenoid_on,
                spark,
            })
            .unwrap();
        if let Some(Ignition::Fired(s)) = applied.ignition {
            self.m_spark = Some(s.chamber_mass_kg);
        }
        self.check_here("applied");
    }

    fn finish(self, what: &str) -> Coverage {
        let c = self.cov;
        println!(
            "{what}: {} states, {} columns compared ({} entries), {} skipped at kinks; worst {:.2e} at {}; \
             band {}, choked {}, subsonic {}, reverse {}, at a stop {}, moving {}",
            c.states,
            c.columns_compared,
            c.entries_compared,
            c.columns_skipped,
            c.worst,
            c.worst_at,
            c.band,
            c.choked,
            c.subsonic,
            c.reverse_flow,
            c.at_stop,
            c.moving
        );
        assert!(
            c.failures.is_empty(),
            "{what}: {} failures, first: {:#?}",
            c.failures.len(),
            &c.failures[..c.failures.len().min(10)]
        );
        assert!(
            c.columns_compared > 5 * c.columns_skipped,
            "{what}: too many columns skipped: {c:?}"
        );
        c
    }
}

fn injector_open() -> Inputs {
    Inputs {
        injector_open: true,
        ..Inputs::default()
    }
}

#[test]
fn chamber_filling_through_the_injector() {
    let mut run = Run::start(
        PlantParams::default(),
        Configuration::Chamber,
        injector_open(),
    );
    run.run_to(0.2);
    let c = run.finish("chamber");
    assert!(c.states >= 30, "{c:?}");
    assert!(
        c.choked >= 5 && c.subsonic >= 5 && c.band >= 3,
        "every branch of the injector: {c:?}"
    );
}

#[test]
fn open_chamber_before_and_after_lift_off() {
    let mut run = Run::start(
        PlantParams::default(),
        Configuration::OpenChamber,
        injector_open(),
    );
    run.run_to(0.040);
    let before = run.cov.states;
    assert_eq!(
        run.plant.engine().contact(Part::CombustionValve),
        Contact::Lower
    );
    assert_eq!(run.cov.moving, 0, "latched through the injection");
    run.apply(Inputs::default(), true);
    run.run_to(0.070);
    let c = run.finish("open chamber");
    assert!(before >= 10 && c.states - before >= 30, "{c:?}");
    assert!(
        c.moving >= 10 && c.at_stop >= before,
        "the valve seated and moving: {c:?}"
    );
    assert!(c.choked >= 5 && c.subsonic >= 5, "{c:?}");
}

#[test]
fn device_through_a_spark_driven_stroke_with_the_exhaust() {
    let mut run = Run::start(
        PlantParams::default(),
        Configuration::Device,
        injector_open(),
    );
    run.run_to(0.040);
    run.apply(Inputs::default(), true);
    run.run_to(0.050);
    run.apply(
        Inputs {
            exhaust_solenoid_on: true,
            ..Inputs::default()
        },
        false,
    );
    run.run_to(0.065);
    run.apply(Inputs::default(), false);
    run.run_to(0.090);
    let c = run.finish("device");
    assert!(c.states >= 200, "{c:?}");
    assert!(c.moving >= 100 && c.at_stop >= 100, "{c:?}");
    assert!(
        c.choked >= 10 && c.subsonic >= 10 && c.band >= 3 && c.reverse_flow >= 3,
        "{c:?}"
    );
}

#[test]
fn the_comparison_catches_a_wrong_entry() {
    // One entry of a correct Jacobian off by 1e-3 of itself, at a state (the piston in flight)
    // where every column is compared and agrees, must be reported; so must a dropped entry and
    // a non-zero entry in an accumulator's column.
    let mut run = Run::start(
        PlantParams::default(),
        Configuration::Device,
        injector_open(),
    );
    run.run_to(0.040);
    run.apply(Inputs::default(), true);
    run.run_to(0.047);
    let (engine, y, m_spark) = (run.plant.engine(), run.plant.state().to_vec(), run.m_spark);
    let n = y.len();
    let (pi, e, acc0) = (
        engine.layout().piston.unwrap(),
        engine.layout().e.unwrap(),
        engine.layout().accumulators,
    );
    assert_eq!(engine.contact(Part::Piston), Contact::Free);
    let jac = analytic(engine, &y);
    let mut ok = Coverage::default();
    compare(engine, &run.laws, m_spark, &y, &jac, "correct", &mut ok);
    assert!(
        ok.failures.is_empty() && ok.columns_compared >= 13,
        "{ok:?}"
    );
    // d(V_e'')/d(V_e) = -k/M off by 1e-3; d(V_e'')/d(U_e) dropped; an accumulator's column
    // not zero.
    for (i, j, change) in [(pi + 1, pi, 1e-3), (pi + 1, e + 1, -1.0), (e, acc0, 1.0)] {
        let mut bad = jac.clone();
        bad[i * n + j] += change
            * if bad[i * n + j] != 0.0 {
                bad[i * n + j]
            } else {
                1.0
            };
        assert!(bad[i * n + j] != jac[i * n + j]);
        let mut cov = Coverage::default();
        compare(engine, &run.laws, m_spark, &y, &bad, "corrupted", &mut cov);
        assert_eq!(
            cov.failures.len(),
            1,
            "entry ({i}, {j}) changed by {change}: {:?}",
            cov.failures
        );
    }
}
