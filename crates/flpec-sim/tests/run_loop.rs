//! The run loop's own mechanics (issue 8): the rollback at a command change, the zero-order
//! hold of commands between samples, sample instants computed from their index, landing on
//! samples against dense output, and a plant driven from outside the loop by a controller
//! written here.

use flpec_control::{Commands, Controller, Output, Sample};
use flpec_model::plant::{Actuators, Ignition, PlantEvent};
use flpec_model::{Configuration, Plant, PlantParams};
use flpec_ode::Options;
use flpec_sim::record::Memory;
use flpec_sim::{run, run_with, Observer, RunEvent, Scenario, Summary};

fn scenario(name: &str, sets: &[&str]) -> Scenario {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::load(name, &sets).expect("scenario loads")
}

fn run_memory(s: &Scenario) -> (Summary, Memory) {
    let mut memory = Memory::default();
    let summary = run(s, &mut [&mut memory]).expect("run starts");
    assert!(summary.complete, "{:?}", summary.failure);
    (summary, memory)
}

fn column<'a>(m: &'a Memory, name: &str) -> &'a [f64] {
    let i = m.trace.names.iter().position(|n| n == name).expect(name);
    &m.trace.data[i]
}

#[test]
fn a_command_change_rolls_the_integrator_back_to_the_sample_instant() {
    let mut plant = Plant::new(
        PlantParams::default(),
        Configuration::Chamber,
        Options::default(),
    )
    .unwrap();
    plant
        .apply(Actuators {
            injector_open: true,
            ..Actuators::default()
        })
        .unwrap();
    // Advance to instants until the integrator has stepped past the plant's time.
    let mut t = 0.0;
    while plant.integrated_to_s() <= t + 1e-12 {
        t += 1e-4;
        plant.advance_to(t).unwrap();
    }
    assert!(plant.integrated_to_s() > t, "the integrator runs ahead");
    let before = plant.state().to_vec();
    let restarts = plant.stats().command_restarts;
    let applied = plant.apply(Actuators::default()).unwrap();
    assert!(applied.restarted && applied.ignition.is_none());
    assert_eq!(
        plant.integrated_to_s(),
        t,
        "rolled back to the command instant"
    );
    assert_eq!(
        plant.state(),
        &before[..],
        "the state there is the interpolated one"
    );
    assert_eq!(plant.stats().command_restarts, restarts + 1);
    // Unchanged commands change nothing.
    assert!(!plant.apply(Actuators::default()).unwrap().restarted);
    // With the injector shut the chamber holds its pressure from t on.
    let pc = plant.evaluation().pc_pa;
    plant.advance_to(t + 0.01).unwrap();
    assert!((plant.evaluation().pc_pa - pc).abs() < 1e-9 * pc);
}

#[test]
fn commands_are_held_between_samples_and_change_only_on_sample_instants() {
    // Rows ten times finer than the 10 kHz samples.
    let s = scenario(
        "injection",
        &[
            "simulation.output_interval_s=1e-5",
            "schedule.injection_start_s=0.00123",
            "schedule.injection_duration_s=0.01",
        ],
    );
    let (_, m) = run_memory(&s);
    let (t, open, mdot) = (
        column(&m, "t_s"),
        column(&m, "injector_open"),
        column(&m, "mdot_inj_kg_per_s"),
    );
    let dt = 1.0 / s.sensors.sample_rate_hz;
    let mut edges = Vec::new();
    for i in 1..t.len() {
        if open[i] != open[i - 1] {
            edges.push(t[i]);
        }
        // The flow follows the held command: no flow outside the injection, flow within.
        assert_eq!(mdot[i] > 0.0, open[i] == 1.0, "t = {}", t[i]);
    }
    // Start 1.23 ms rounds to sample 12 (1.2 ms); the end to sample 112.
    assert_eq!(edges.len(), 2, "{edges:?}");
    for (edge, k) in edges.iter().zip([12.0, 112.0]) {
        assert!((edge - k * dt).abs() < 1e-12, "edge at {edge}, sample {k}");
    }
}

/// Never commands anything.
struct Idle;

impl Controller for Idle {
    fn on_sample(&mut self, _sample: &Sample) -> Output {
        Output::default()
    }
    fn name(&self) -> &'static str {
        "idle"
    }
}

/// The sample times of a run, as its observers see them.
struct SampleTimes(Vec<f64>);

impl Observer for SampleTimes {
    fn on_event(&mut self, event: &RunEvent<'_>) -> std::io::Result<()> {
        if let RunEvent::Sample { sensed, .. } = event {
            self.0.push(sensed.t_s);
        }
        Ok(())
    }
}

#[test]
fn sample_instants_are_k_dt_from_their_index_never_accumulated() {
    // 0.1 is not a multiple of 1e-4 in binary; a clock that adds dt drifts by many ulps.
    let s = scenario("injection", &["simulation.t_end_s=0.1"]);
    let mut times = SampleTimes(Vec::new());
    let summary = run_with(&s, Box::new(Idle), &mut [&mut times]).unwrap();
    assert!(summary.complete);
    let dt = 1.0 / s.sensors.sample_rate_hz;
    // Samples at t < t_end: 0 .. 999 (the 1000th would be at t_end itself).
    assert_eq!(times.0.len(), 1000);
    for (k, t) in times.0.iter().enumerate() {
        assert_eq!(*t, k as f64 * dt, "sample {k}");
    }
    let mut accumulated = 0.0;
    for _ in 0..999 {
        accumulated += dt;
    }
    assert_ne!(accumulated, 999.0 * dt, "the test would not see drift");
}

#[test]
fn landing_on_samples_gives_the_same_cycles_as_dense_output() {
    let dense = scenario("closed-loop", &["simulation.t_end_s=0.4"]);
    let landed = scenario(
        "closed-loop",
        &["simulation.t_end_s=0.4", "simulation.land_on_samples=true"],
    );
    let (a, _) = run_memory(&dense);
    let (b, _) = run_memory(&landed);
    let (ca, cb) = (a.cycles.unwrap(), b.cycles.unwrap());
    assert!(ca.len() >= 6, "{} cycles", ca.len());
    assert_eq!(ca.len(), cb.len());
    for (x, y) in ca.iter().zip(&cb) {
        assert_eq!(
            x.t_spark_s, y.t_spark_s,
            "cycle {}: same sample instant",
            x.index
        );
        assert_eq!(x.pumped, y.pumped, "cycle {}", x.index);
        assert!(
            (x.injection_duration_s - y.injection_duration_s).abs() < 5e-6,
            "cycle {}: {} vs {}",
            x.index,
            x.injection_duration_s,
            y.injection_duration_s
        );
    }
    assert!(b.solver.steps > a.solver.steps, "landing costs steps");
}

/// A controller written here, on the plant alone: inject until `P_c` reaches a threshold,
/// then spark once.
struct FillThenSpark {
    threshold_pa: f64,
    sparked: bool,
}

impl FillThenSpark {
    fn commands(&mut self, pc_pa: f64) -> Commands {
        if self.sparked {
            return Commands::default();
        }
        if pc_pa < self.threshold_pa {
            Commands {
                injector_open: true,
                ..Commands::default()
            }
        } else {
            self.sparked = true;
            Commands {
                spark: true,
                ..Commands::default()
            }
        }
    }
}

#[test]
fn a_plant_driven_from_outside_the_run_loop_by_a_controller_of_its_own() {
    let mut plant = Plant::new(
        PlantParams::default(),
        Configuration::OpenChamber,
        Options::default(),
    )
    .unwrap();
    plant.set_horizon(0.06).unwrap();
    let mut controller = FillThenSpark {
        threshold_pa: 500e3,
        sparked: false,
    };
    let dt = 1e-4;
    let (mut ignition, mut lift_off, mut seat) = (None, None, None);
    for k in 0..600u32 {
        let t = f64::from(k) * dt;
        plant.advance_to(t).unwrap();
        let c = controller.commands(plant.evaluation().pc_pa);
        let applied = plant
            .apply(Actuators {
                injector_open: c.injector_open,
                exhaust_solenoid_on: false,
                spark: c.spark,
            })
            .unwrap();
        if let Some(Ignition::Fired(s)) = applied.ignition {
            ignition = Some(s);
        }
        for e in plant.drain_events() {
            if let PlantEvent::Transition { t_s, kind, .. } = e {
                use flpec_model::plant::TransitionKind::*;
                match kind {
                    LiftOff if lift_off.is_none() => lift_off = Some(t_s),
                    Seat if lift_off.is_some() && seat.is_none() => seat = Some(t_s),
                    _ => {}
                }
            }
        }
    }
    plant.advance_to(0.06).unwrap();
    let spark = ignition.expect("the charge ignited");
    assert!(
        spark.charge_energy_j > 10.0,
        "E_c {} J",
        spark.charge_energy_j
    );
    let (up, down) = (lift_off.expect("valve lifts"), seat.expect("valve seats"));
    assert!(spark.t_s < up && up < down, "{} {up} {down}", spark.t_s);
    let b = plant.balance();
    assert!(b.mass.relative < 1e-9, "mass {:e}", b.mass.relative);
    assert!(b.energy.relative < 1e-5, "energy {:e}", b.energy.relative);
    assert_eq!(b.energy.fuel_energy_j, spark.charge_energy_j);
}

/// Collects rows and probes.
#[derive(Default)]
struct Rows {
    rows: Vec<Vec<f64>>,
    probes: Vec<Vec<f64>>,
}

impl Observer for Rows {
    fn on_event(&mut self, event: &RunEvent<'_>) -> std::io::Result<()> {
        match event {
            RunEvent::Row { values } => self.rows.push(values.to_vec()),
            RunEvent::Probe { values } => self.probes.push(values.to_vec()),
            _ => {}
        }
        Ok(())
    }
}

#[test]
fn probes_read_the_trace_at_any_instant_and_the_trace_can_be_off() {
    use flpec_sim::{run::controller_for, run_with_options, RunOptions};
    let s = scenario("closed-loop", &["simulation.t_end_s=0.1"]);
    let mut full = Rows::default();
    let a = run(&s, &mut [&mut full]).unwrap();
    // Probes on row instants (rows every 1e-4 s) and between them.
    let probes: Vec<f64> = (0..200)
        .map(|k| f64::from(k) * 5e-4 + 2.5e-5 * f64::from(k % 2))
        .collect();
    let probes: Vec<f64> = probes.into_iter().filter(|t| *t <= 0.1).collect();
    let mut probed = Rows::default();
    let options = RunOptions {
        trace: false,
        probes_s: &probes,
    };
    let b = run_with_options(
        &s,
        controller_for(&s).unwrap(),
        &options,
        &mut [&mut probed],
    )
    .unwrap();
    assert!(probed.rows.is_empty(), "no trace rows");
    assert_eq!(probed.probes.len(), probes.len());
    // The summary does not depend on what is reported.
    assert_eq!(a.cycles, b.cycles);
    assert_eq!(a.combustion, b.combustion);
    assert_eq!(a.solver, b.solver);
    for (p, t) in probed.probes.iter().zip(&probes) {
        assert_eq!(p[0], *t);
        if let Some(row) = full.rows.iter().find(|r| r[0] == *t) {
            assert_eq!(p, row, "a probe on a row instant is that row");
        }
    }
    // Unsorted or out-of-range probes are refused.
    let bad = [0.05, 0.01];
    let options = RunOptions {
        trace: false,
        probes_s: &bad,
    };
    assert!(run_with_options(&s, controller_for(&s).unwrap(), &options, &mut []).is_err());
}
