//! The paper's three experiments end to end, on the default parameters (issue 5).

use flpec_sim::record::Memory;
use flpec_sim::Observer;
use flpec_sim::{run, Scenario, Summary};

fn run_builtin(name: &str, sets: &[&str]) -> (Summary, Memory) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let scenario = Scenario::load(name, &sets).expect("built-in scenario loads");
    let mut memory = Memory::default();
    let summary = {
        let mut recorders: Vec<&mut dyn Observer> = vec![&mut memory];
        run(&scenario, &mut recorders).expect("run starts")
    };
    assert!(summary.complete, "{name} failed: {:?}", summary.failure);
    (summary, memory)
}

fn assert_balances(s: &Summary) {
    assert!(
        s.mass_balance.relative < 1e-9,
        "{}: mass residual {:e}",
        s.scenario,
        s.mass_balance.relative
    );
    assert!(
        s.energy_balance.relative < 1e-5,
        "{}: first-law residual {:e}",
        s.scenario,
        s.energy_balance.relative
    );
}

#[test]
fn injection_choked_slope_matches_closed_form() {
    let (s, m) = run_builtin("injection", &[]);
    assert_balances(&s);
    let p = Scenario::load("injection", &[]).unwrap();
    let (gamma, r) = (p.plant.gas.gamma_c, p.plant.gas.r_j_per_kg_k);
    let (ps, ts, vc, cda) = (
        p.plant.supply.pressure_pa,
        p.plant.supply.temperature_k,
        p.plant.combustion_chamber.volume_m3,
        p.plant.injector.cd_area_m2,
    );
    let c1 = (gamma / r * (2.0 / (gamma + 1.0)).powf((gamma + 1.0) / (gamma - 1.0))).sqrt();
    let pcr = (2.0 / (gamma + 1.0)).powf(gamma / (gamma - 1.0));
    let slope = gamma * r * ts * cda * c1 * ps / ts.sqrt() / vc;
    let t = m.trace.get("t_s").unwrap();
    let pc = m.trace.get("pc_pa").unwrap();
    // Least-squares line through the choked part (after 0.5 ms, below 0.95 P_cr P_s).
    let pts: Vec<(f64, f64)> = t
        .iter()
        .zip(pc)
        .filter(|(t, p)| **t > 5e-4 && **p < 0.95 * pcr * ps)
        .map(|(a, b)| (*a, *b))
        .collect();
    assert!(pts.len() > 50);
    let n = pts.len() as f64;
    let (mt, mp) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let fit = pts.iter().map(|(a, b)| (a - mt) * (b - mp)).sum::<f64>()
        / pts.iter().map(|(a, _)| (a - mt).powi(2)).sum::<f64>();
    assert!(
        (fit / slope - 1.0).abs() < 0.005,
        "choked slope {fit} vs closed form {slope}"
    );
    // No piston, no pump, no valve in this configuration: their columns are absent.
    for absent in ["pe_pa", "pp_pa", "ve_m3", "xv_m", "mdot_2_kg_per_s"] {
        assert!(m.trace.get(absent).is_none(), "{absent} should be left out");
    }
}

#[test]
fn open_combustion_reproduces_figure_6() {
    let (s, m) = run_builtin("open-combustion", &[]);
    assert_balances(&s);
    assert_eq!(s.combustion.len(), 1);
    let c = &s.combustion[0];
    assert!((c.ec_j / 130.2 - 1.0).abs() < 0.02, "E_c {} J", c.ec_j);
    assert!(
        (c.heat_released_j / 93.8 - 1.0).abs() < 0.05,
        "effective heat {} J",
        c.heat_released_j
    );
    let lift = c.valve_liftoff_s.expect("valve lifts off");
    let seat = c.valve_seat_s.expect("valve seats again");
    assert!(c.t_spark_s < lift && lift < seat && seat < s.t_end_s);
    assert!(c.peak_pc_pa > 1.0e6, "peak P_c {}", c.peak_pc_pa);
    assert!(m.events.iter().any(|e| e.1 == "combustion_valve_lift_off"));
    assert!(m.events.iter().any(|e| e.1 == "combustion_valve_seat"));
}

#[test]
fn closed_loop_behaves_like_figure_8() {
    let (s, m) = run_builtin("closed-loop", &[]);
    assert_balances(&s);
    let cycles = s.cycles.as_ref().expect("closed loop has cycles");
    let n = cycles.len();
    assert!((18..=26).contains(&n), "{n} sparks in 1 s");
    assert_eq!(s.combustion.len(), n);
    for c in &s.combustion {
        assert!(
            (1.5e6..=3.0e6).contains(&c.peak_pc_pa),
            "peak P_c {} at spark {}",
            c.peak_pc_pa,
            c.t_spark_s
        );
    }
    for c in &cycles[..10] {
        assert_eq!(c.pumped, Some(true), "cycle {} did not pump", c.index);
        assert!(
            c.pumped_mass_kg.unwrap_or(0.0) > 0.0,
            "cycle {} delivered nothing",
            c.index
        );
    }
    // The injection falls from 0.040 s while the engine pumps, and settles near the paper's.
    assert_eq!(cycles[0].injection_duration_s, 0.040);
    for w in cycles[..8].windows(2) {
        assert!(
            w[1].injection_duration_s < w[0].injection_duration_s,
            "not falling at cycle {}",
            w[1].index
        );
    }
    let tail: Vec<f64> = cycles
        .iter()
        .rev()
        .take(5)
        .map(|c| c.injection_duration_s)
        .collect();
    let mean = tail.iter().sum::<f64>() / 5.0;
    assert!(
        (mean / 0.027 - 1.0).abs() < 0.10,
        "settled injection {mean} s"
    );
    assert_eq!(s.converged_injection_duration_s, Some(mean));
    // The controller's columns are in the trace.
    for col in [
        "pp_sensor_pa",
        "injector_open",
        "exhaust_open",
        "spark",
        "pe_pa",
        "pp_pa",
        "ve_m3",
        "xv_m",
        "xev_m",
    ] {
        assert!(m.trace.get(col).is_some(), "missing {col}");
    }
    // The last cycle is still running: what is not known is null.
    let last = cycles.last().unwrap();
    assert!(last.period_s.is_none() && last.pumped_mass_kg.is_none());
}

#[test]
fn same_seed_same_bytes_other_seed_other_noise() {
    let (a_s, a) = run_builtin("closed-loop", &["simulation.t_end_s=0.2"]);
    let (b_s, b) = run_builtin("closed-loop", &["simulation.t_end_s=0.2"]);
    let (_, c) = run_builtin("closed-loop", &["simulation.t_end_s=0.2", "sensors.seed=7"]);
    assert_eq!(a.trace, b.trace);
    assert_eq!(a.events, b.events);
    assert_eq!(a_s.solver, b_s.solver);
    assert_ne!(a.trace.get("pp_sensor_pa"), c.trace.get("pp_sensor_pa"));
    // The noise is on the sensed pressure only: the true pressure before the first spark agrees.
    let t = a.trace.get("t_s").unwrap();
    let k = t.iter().position(|&t| t >= 0.03).unwrap();
    assert_eq!(
        a.trace.get("pp_pa").unwrap()[..k],
        c.trace.get("pp_pa").unwrap()[..k]
    );
}

#[test]
fn closed_loop_does_not_depend_on_the_method_or_a_tolerance_nudge() {
    // Regression: the root finder can land exactly on F_net = 0 at the valve's lift-off; the
    // reset map once kept the valve latched there (rodas4 at rtol 0.97e-6 burned cycle 0 in a
    // closed chamber). Every method and tolerance must see the same engine.
    let mut converged = Vec::new();
    for method in ["dopri5", "rodas4"] {
        for rtol in ["0.97e-6", "1e-6", "3e-6"] {
            let (s, _) = run_builtin(
                "closed-loop",
                &[
                    &format!("simulation.method={method}"),
                    &format!("simulation.rtol={rtol}"),
                ],
            );
            let cycles = s.cycles.as_ref().unwrap();
            assert_eq!(cycles.len(), 20, "{method} {rtol}");
            assert!(
                cycles.iter().all(|c| c.recovery.is_none()),
                "{method} {rtol}: a recovery"
            );
            assert!(
                s.combustion.iter().all(|c| c.valve_liftoff_s.is_some()),
                "{method} {rtol}: a valve stayed latched"
            );
            converged.push(s.converged_injection_duration_s.unwrap());
        }
    }
    let (lo, hi) = converged
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &c| (a.min(c), b.max(c)));
    assert!(hi - lo < 1e-4, "converged injection spread {lo}..{hi} s");
}

#[test]
fn a_noiseless_sensor_runs_with_the_least_default_hysteresis() {
    let s = Scenario::load("closed-loop", &["sensors.pump_noise_std_pa=0".into()]).unwrap();
    assert_eq!(
        s.controller_config().detection.hysteresis_pa,
        flpec_sim::scenario::MIN_DEFAULT_HYSTERESIS_PA
    );
    let (summary, m) = run_builtin("closed-loop", &["sensors.pump_noise_std_pa=0"]);
    // No noise: the sensed pressure is the true one (to the round-off of the dense output) at
    // every sample instant; the row at t_end holds the last sample before it.
    let n = m.trace.get("t_s").unwrap().len();
    for (sensed, truth) in m
        .trace
        .get("pp_sensor_pa")
        .unwrap()
        .iter()
        .zip(m.trace.get("pp_pa").unwrap())
        .take(n - 1)
    {
        assert!(
            (sensed - truth).abs() <= 1e-9 * truth,
            "{sensed} vs {truth}"
        );
    }
    let cycles = summary.cycles.unwrap();
    assert!(cycles.len() >= 15 && cycles.iter().all(|c| c.recovery.is_none()));
    let settled = summary.converged_injection_duration_s.unwrap();
    assert!((settled / 0.027 - 1.0).abs() < 0.10, "{settled}");
}

#[test]
fn misfires_and_a_sensor_dropout_are_recovered() {
    let (s, m) = run_builtin("misfire", &[]);
    assert_balances(&s);
    let cycles = s.cycles.as_ref().unwrap();
    let misfired: Vec<u32> = cycles
        .iter()
        .filter(|c| c.misfire)
        .map(|c| c.index)
        .collect();
    assert_eq!(misfired, vec![7, 8]);
    for c in cycles.iter().filter(|c| c.misfire) {
        // No stroke follows a misfire: the controller's stroke timeout ends the cycle, with
        // the no-pump branch of (24), which lengthens the injection.
        assert_eq!(
            c.recovery.as_deref(),
            Some("no_stroke_end_timeout"),
            "cycle {}",
            c.index
        );
        assert_eq!(c.pumped, Some(false));
        assert!(
            c.pumped_mass_kg.unwrap().abs() < 1e-15,
            "nothing delivered (to round-off)"
        );
        let (now, next) = (c.injection_duration_s, c.next_injection_s.unwrap());
        assert!(
            next > now || next == 0.080,
            "cycle {}: {now} -> {next} s (lengthened, or at the bound)",
            c.index
        );
    }
    assert_eq!(
        s.combustion.len(),
        cycles.len() - 2,
        "a misfire burns nothing"
    );
    assert_eq!(m.events.iter().filter(|e| e.1 == "misfire").count(), 2);
    // The unburned charge stays in the chamber and is burned by the next spark that fires.
    let before = s.combustion[6].ec_j;
    let after = s.combustion[7].ec_j;
    assert!(
        after > before * 1.1,
        "E_c {before} J before the misfires, {after} J after"
    );
    // The engine comes back: every later complete cycle pumps, through the sensor dropout.
    let later: Vec<_> = cycles
        .iter()
        .filter(|c| c.index > 8 && c.period_s.is_some())
        .collect();
    assert!(later.len() >= 8);
    for c in later {
        assert_eq!(c.pumped, Some(true), "cycle {}", c.index);
        assert!(
            c.pumped_mass_kg.unwrap() > 0.0 && c.recovery.is_none(),
            "cycle {}",
            c.index
        );
    }
    let t = m.trace.get("t_s").unwrap();
    let sensed = m.trace.get("pp_sensor_pa").unwrap();
    let dead: Vec<f64> = t
        .iter()
        .zip(sensed)
        .filter(|(t, _)| (1.0..1.03).contains(*t))
        .map(|(_, p)| *p)
        .collect();
    assert!(
        !dead.is_empty() && dead.iter().all(|p| p.is_nan()),
        "the dropout reads no value"
    );
}

#[test]
fn closed_loop_cost_stays_in_its_band() {
    // A coarse snapshot of the integrator's cost on the main job (exact counts depend on the
    // platform's libm, so a band): a change in cost shows up here in review. Measured at
    // 4 805 steps, 890 rejected attempts, 33 473 RHS evaluations and 120 events (rodas4,
    // analytic Jacobian, the default rtol = atol = 5e-6 of issue 27; 5 529 steps, 891
    // rejected and 37 825 RHS at the former 3e-6, 3 991 and 853 at 1e-5, 7 612 steps at 1e-6). The rejections are
    // mostly at kinks (a check valve opening, a flow reversing), about as many at any
    // tolerance, so they are bounded in number, not as a share of the steps.
    let (s, _) = run_builtin("closed-loop", &[]);
    let st = &s.solver;
    assert_eq!(st.method, "rodas4");
    assert!((4_100..=5_500).contains(&st.steps), "steps {}", st.steps);
    assert!(
        (28_500..=38_500).contains(&st.rhs_evaluations),
        "RHS evaluations {}",
        st.rhs_evaluations
    );
    assert!((100..=140).contains(&st.events), "events {}", st.events);
    assert!(
        st.rejected_steps < 1_000,
        "rejections {} of {}",
        st.rejected_steps,
        st.steps
    );
}
