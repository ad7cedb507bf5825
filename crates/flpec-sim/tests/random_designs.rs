//! The random-design property test (issue 11): 150 designs with 21 keys each log-uniform in
//! 0.3-3x of the defaults (fixed seed). Wherever a design runs, no part passes its stops (in
//! any mode), the time reached never passes the end, and a run that says it is complete has
//! closed its first-law balance (or says it has not, as a warning).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use flpec_model::engine::Evaluation;
use flpec_model::PlantEvent;
use flpec_sim::{run, Observer, RunEvent, Scenario};

const KEYS: [&str; 21] = [
    "supply.pressure_pa",
    "combustion_chamber.volume_m3",
    "injector.cd_area_m2",
    "breathe_in.cd_area_m2",
    "combustion.k_per_s",
    "combustion.a_k",
    "combustion_valve.mass_kg",
    "combustion_valve.latch_force_n",
    "combustion_valve.latch_decay_m",
    "combustion_valve.head_radius_m",
    "exhaust_valve.mass_kg",
    "exhaust_valve.spring_n_per_m",
    "exhaust_valve.damping_n_s_per_m",
    "exhaust_valve.solenoid_force_n",
    "exhaust_valve.head_radius_m",
    "piston.mass_kg",
    "piston.stiffness_n_per_m",
    "piston.damping_ratio",
    "pump.dead_volume_m3",
    "pump.inlet_cd_area_m2",
    "pump.outlet_cd_area_m2",
];

/// The largest excursions of every moving part, over samples and step ends.
#[derive(Default)]
struct Extremes {
    xv_max: f64,
    xev_max: f64,
    xev_min: f64,
    ve_min: f64,
    ve_max: f64,
}

impl Extremes {
    fn see(&mut self, ev: &Evaluation) {
        self.xv_max = self.xv_max.max(ev.xv_m);
        self.xev_max = self.xev_max.max(ev.xev_m);
        self.xev_min = self.xev_min.min(ev.xev_m);
        self.ve_min = self.ve_min.min(ev.ve_m3);
        self.ve_max = self.ve_max.max(ev.ve_m3);
    }
}

impl Observer for Extremes {
    fn on_event(&mut self, event: &RunEvent<'_>) -> std::io::Result<()> {
        match event {
            RunEvent::Sample { truth, .. } => self.see(truth),
            RunEvent::Plant(PlantEvent::StepEnd { evaluation, .. }) => self.see(evaluation),
            _ => {}
        }
        Ok(())
    }
}

fn default_of(base: &toml::Value, key: &str) -> f64 {
    let (sec, k) = key.split_once('.').unwrap();
    base[sec][k].as_float().unwrap()
}

#[test]
fn random_designs_hold_their_stops_end_in_time_and_close_their_balances() {
    let base: toml::Value =
        toml::from_str(&Scenario::load("closed-loop", &[]).unwrap().to_toml()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(150);
    let (mut ran, mut refused, mut complete, mut warned) = (0, 0, 0, 0);
    let mut failed: Vec<String> = Vec::new();
    while ran < 150 {
        let mut sets: Vec<String> = KEYS
            .iter()
            .map(|k| {
                let f: f64 = 10f64.powf(rng.random_range(0.3f64.log10()..3f64.log10()));
                format!("{k}={:e}", default_of(&base, k) * f)
            })
            .collect();
        sets.push("simulation.t_end_s=0.4".into());
        sets.push("simulation.max_wall_s=20".into());
        let Ok(s) = Scenario::load("closed-loop", &sets) else {
            refused += 1; // a design the validation refuses (inconsistent geometry)
            continue;
        };
        ran += 1;
        let mut x = Extremes {
            ve_min: f64::INFINITY,
            xev_min: f64::INFINITY,
            ..Extremes::default()
        };
        let summary = run(&s, &mut [&mut x]).expect("a validated design starts");
        let tag = format!("design {ran}: {}", sets.join(" "));
        assert!(
            summary.t_reached_s <= summary.t_end_s,
            "{tag}: t_reached {}",
            summary.t_reached_s
        );
        // The event location's own tolerance: a stop is found within a few nanoseconds, where
        // a valve at 1 m/s is a few nm past it (the findings were 67 % to 235 % past).
        let round_off = 1e-6;
        let cv = s.plant.combustion_valve.max_lift_m;
        let ev = s.plant.exhaust_valve.max_lift_m;
        assert!(
            x.xv_max <= cv * (1.0 + round_off),
            "{tag}: combustion valve {} > {cv}",
            x.xv_max
        );
        assert!(
            x.xev_max <= ev * (1.0 + round_off),
            "{tag}: exhaust valve {} > {ev}",
            x.xev_max
        );
        assert!(
            x.xev_min >= -ev * round_off,
            "{tag}: exhaust valve below its seat {}",
            x.xev_min
        );
        let (lo, hi) = (s.plant.piston.min_volume_m3, s.plant.piston.max_volume_m3);
        assert!(
            x.ve_min >= lo - (hi - lo) * round_off,
            "{tag}: V_e {} < {lo}",
            x.ve_min
        );
        assert!(
            x.ve_max <= hi + (hi - lo) * round_off,
            "{tag}: V_e {} > {hi}",
            x.ve_max
        );
        if summary.complete {
            complete += 1;
            let e = summary.energy_balance.relative;
            let says = summary.warnings.iter().any(|w| w.contains("first-law"));
            assert!(
                e < 1e-5 || says,
                "{tag}: first-law residual {e:e} without a warning"
            );
            assert!(e < 1e-5, "{tag}: first-law residual {e:e}");
            assert!(summary.mass_balance.relative < 1e-9, "{tag}");
        } else {
            failed.push(format!("{tag}: {:?}", summary.failure));
        }
        if !summary.warnings.is_empty() {
            warned += 1;
        }
    }
    println!("{ran} designs run ({refused} refused at validation): {complete} complete, {warned} with warnings");
    // Every one: the one failure of this seed was the plant's own (a stop met after the
    // sample time being advanced to, see the test below).
    assert_eq!(complete, ran, "{complete} of {ran} complete: {failed:#?}");
}

#[test]
fn the_exhaust_valve_findings_hold_their_stop_and_close_the_balance() {
    for sets in [
        &["exhaust_valve.solenoid_force_n=22"][..],
        &["combustion.a_k=706", "exhaust_valve.solenoid_force_n=18.92"],
    ] {
        let mut sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        sets.push("simulation.t_end_s=0.5".into());
        // The tolerance the findings were made at (the default until issue 27): the catch is
        // exercised only where a step crosses the stop, which depends on the step sizes.
        sets.push("simulation.rtol=3e-6".into());
        sets.push("simulation.atol=3e-6".into());
        let s = Scenario::load("closed-loop", &sets).unwrap();
        let mut x = Extremes::default();
        let summary = run(&s, &mut [&mut x]).unwrap();
        assert!(summary.complete);
        // Today's build: 7.46 mm and 5.17 mm past a 3 mm stop, first law 1000x worse.
        assert!(x.xev_max <= 3e-3 * (1.0 + 1e-6), "{sets:?}: {}", x.xev_max);
        assert!(summary.energy_balance.relative < 1e-5, "{sets:?}");
        assert!(
            summary.solver.missed_stops_caught > 0,
            "{sets:?}: the catch is what holds it"
        );
    }
}

#[test]
fn a_stop_met_just_after_a_sample_time_does_not_end_the_run() {
    // The integrator's step carried the piston (here, and the valves in designs of the random
    // space) past a stop after the sample time the plant was being advanced to; the catch
    // restarted the integrator at the stop and lost the dense output before it. Found as
    // "integrator: t = 9.64e-2 s is outside the last step [9.6507e-2, 9.6507e-2] s", exit 1.
    for sets in [
        &["piston.damping_ratio=2.157157e-4", "simulation.t_end_s=0.3"][..],
        &[
            "exhaust_valve.max_lift_m=3.177977e-3",
            "flow.regularisation_band=1.67606e-5",
            "combustion_valve.latch_decay_m=1.248002e-5",
            "simulation.t_end_s=0.2",
        ],
    ] {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let s = Scenario::load("closed-loop", &sets).unwrap();
        let mut x = Extremes {
            ve_min: f64::INFINITY,
            xev_min: f64::INFINITY,
            ..Extremes::default()
        };
        let summary = run(&s, &mut [&mut x]).unwrap();
        assert!(summary.complete, "{sets:?}: {:?}", summary.failure);
        assert_eq!(summary.t_reached_s, summary.t_end_s);
        let (lo, hi) = (s.plant.piston.min_volume_m3, s.plant.piston.max_volume_m3);
        assert!(x.ve_min >= lo - (hi - lo) * 1e-6 && x.ve_max <= hi + (hi - lo) * 1e-6);
        assert!(x.xev_max <= s.plant.exhaust_valve.max_lift_m * (1.0 + 1e-6));
        assert!(summary.energy_balance.relative < 1e-5, "{sets:?}");
    }
}

#[test]
fn a_part_caught_at_the_start_of_a_long_step_does_not_stall_the_run() {
    // The combustion valve, released from its upper stop at rest, was found past the stop at
    // the very start of the next 0.6 ms step (the interpolant there off by more than the
    // stop's 1e-9 slack): caught, restarted with the same step, caught again, about 2e5
    // times with time advancing by 1e-12 s, until the step budget stopped the run at
    // t = 8.7 ms. Design 11 of the random designs at the default rtol 3e-6.
    let mut sets: Vec<String> = [
        "supply.pressure_pa=902991.9",
        "combustion_chamber.volume_m3=7.166633e-06",
        "injector.cd_area_m2=1.276555e-06",
        "breathe_in.cd_area_m2=5.750086e-06",
        "combustion.k_per_s=49974.27",
        "combustion.a_k=6580.267",
        "combustion_valve.mass_kg=0.01439951",
        "combustion_valve.latch_force_n=45.41161",
        "combustion_valve.latch_decay_m=0.0001685669",
        "combustion_valve.head_radius_m=0.01871899",
        "exhaust_valve.mass_kg=0.0178582",
        "exhaust_valve.spring_n_per_m=4345.108",
        "exhaust_valve.damping_n_s_per_m=1.614302",
        "exhaust_valve.solenoid_force_n=51.02969",
        "exhaust_valve.head_radius_m=0.009597207",
        "piston.mass_kg=0.387178",
        "piston.stiffness_n_per_m=11845.45",
        "piston.damping_ratio=0.1127502",
        "pump.dead_volume_m3=1.158357e-05",
        "pump.inlet_cd_area_m2=8.758249e-05",
        "pump.outlet_cd_area_m2=3.3581e-05",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    sets.push("simulation.t_end_s=0.4".into());
    sets.push("simulation.max_steps=20000".into());
    let s = Scenario::load("closed-loop", &sets).unwrap();
    let mut x = Extremes::default();
    let summary = run(&s, &mut [&mut x]).unwrap();
    assert!(summary.complete, "{:?}", summary.failure);
    assert!(
        summary.solver.steps < 5_000,
        "{} steps",
        summary.solver.steps
    );
    assert!(x.xv_max <= s.plant.combustion_valve.max_lift_m * (1.0 + 1e-6));
    assert!(summary.energy_balance.relative < 1e-5);
}
