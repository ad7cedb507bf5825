//! Speed of the three scenarios: first the closed loop's headline figures (the whole process
//! `flpec run closed-loop --no-plots`, median of 15 with its output folder reused as a user
//! would; one closed-loop second in process with and without trace; batch throughput on 1 and
//! 2 threads; the solver's work counters; what the model's own evaluations cost, timed on the
//! run's states and multiplied by its counts), then wall time per simulated second, steps,
//! right-hand-side evaluations and events, for each method, with outputs on (trace.csv,
//! events.csv, summary.json written to a temporary folder) and off (no recorder at all).
//!
//! ```sh
//! cargo run --release -p flpec-sim --example bench            # the table
//! cargo run --release -p flpec-sim --example bench -- profile  # where the closed loop's steps go
//! cargo run --release -p flpec-sim --example bench -- headline # the closed loop's figures only
//! ```
//! Figures are medians of several runs; this machine is shared, so compare ratios.

use std::time::Instant;

use flpec_model::PlantEvent;
use flpec_sim::output::run_to_dir;
use flpec_sim::{batch, run, run_with_options, Observer, RunEvent, RunOptions, Scenario};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Counts accepted steps per time bin.
struct StepProfile {
    bin_s: f64,
    counts: Vec<u64>,
}

impl Observer for StepProfile {
    fn on_event(&mut self, event: &RunEvent<'_>) -> std::io::Result<()> {
        if let RunEvent::Plant(PlantEvent::StepEnd { t_s, .. }) = event {
            let i = (t_s / self.bin_s) as usize;
            if i >= self.counts.len() {
                self.counts.resize(i + 1, 0);
            }
            self.counts[i] += 1;
        }
        Ok(())
    }
}

fn main() {
    if std::env::args().any(|a| a == "profile") {
        for method in ["dopri5", "rodas4"] {
            let s = Scenario::load(
                "closed-loop",
                &[
                    format!("simulation.method={method}"),
                    "simulation.t_end_s=0.2".into(),
                ],
            )
            .unwrap();
            let mut p = StepProfile {
                bin_s: 0.002,
                counts: vec![],
            };
            let mut m = flpec_sim::record::Memory::default();
            let summary = run(&s, &mut [&mut p, &mut m]).unwrap();
            println!("{method}: steps per 2 ms over the first 0.2 s (events for orientation)");
            for (i, c) in p.counts.iter().enumerate() {
                let (a, b) = (i as f64 * p.bin_s, (i + 1) as f64 * p.bin_s);
                let ev: Vec<&str> = m
                    .events
                    .iter()
                    .filter(|e| e.0 >= a && e.0 < b)
                    .map(|e| e.1.as_str())
                    .collect();
                println!("  {:6.1} ms {:5} {}", a * 1e3, c, ev.join(" "));
            }
            println!("  total {} steps", summary.solver.steps);
        }
        return;
    }
    headline();
    if std::env::args().any(|a| a == "headline") {
        return;
    }
    let runs = 7;
    println!(
        "{:<16} {:<7} {:<8} {:>10} {:>12} {:>8} {:>9} {:>7} {:>12}",
        "scenario",
        "method",
        "outputs",
        "wall [ms]",
        "ms per sim s",
        "steps",
        "rhs",
        "events",
        "us per step"
    );
    let dir = std::env::temp_dir().join(format!("flpec-bench-{}", std::process::id()));
    let variants: [(&str, &str, &[&str]); 8] = [
        ("injection", "dopri5", &[]),
        ("injection", "rodas4", &[]),
        ("open-combustion", "dopri5", &[]),
        ("open-combustion", "rodas4", &[]),
        ("closed-loop", "dopri5", &[]),
        ("closed-loop", "rodas4", &[]),
        (
            "closed-loop",
            "dopri5",
            &["simulation.land_on_samples=true"],
        ),
        (
            "closed-loop",
            "rodas4",
            &["simulation.land_on_samples=true"],
        ),
    ];
    for (name, method, extra) in variants {
        {
            let mut sets = vec![format!("simulation.method={method}")];
            sets.extend(extra.iter().map(|s| s.to_string()));
            let s = Scenario::load(name, &sets).unwrap();
            let label = if extra.is_empty() {
                name.to_string()
            } else {
                format!("{name}*")
            };
            for outputs in [false, true] {
                let mut times = Vec::new();
                let mut last = None;
                for _ in 0..runs {
                    let t0 = Instant::now();
                    let summary = if outputs {
                        run_to_dir(&s, &dir, None, &mut []).unwrap().summary
                    } else {
                        run(&s, &mut []).unwrap()
                    };
                    times.push(t0.elapsed().as_secs_f64());
                    last = Some(summary);
                }
                let sm = last.unwrap();
                let wall = median(times);
                println!(
                    "{:<16} {:<7} {:<8} {:>10.2} {:>12.1} {:>8} {:>9} {:>7} {:>12.2}",
                    label,
                    method,
                    if outputs { "on" } else { "off" },
                    wall * 1e3,
                    wall * 1e3 / s.simulation.t_end_s,
                    sm.solver.steps,
                    sm.solver.rhs_evaluations,
                    sm.solver.events,
                    wall * 1e6 / sm.solver.steps as f64
                );
            }
        }
    }
    println!("* steps landed on every 0.1 ms sample instant instead of reading samples from the dense output");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The closed loop's headline figures (the speed table in docs/speed.md).
fn headline() {
    let s = Scenario::load("closed-loop", &[]).unwrap();
    let sim_s = s.simulation.t_end_s;
    // The whole process, if the CLI is built beside this example (target/<profile>/flpec).
    let cli = std::env::current_exe()
        .ok()
        .and_then(|e| Some(e.parent()?.parent()?.join("flpec")))
        .filter(|p| p.exists());
    let dir = std::env::temp_dir().join(format!("flpec-bench-cli-{}", std::process::id()));
    match cli {
        Some(cli) => {
            // `/bin/true` in turn with the run: the process start of this machine, beside it.
            let (mut times, mut start) = (Vec::new(), Vec::new());
            for i in 0..16 {
                let t0 = Instant::now();
                let status = std::process::Command::new(&cli)
                    .args(["run", "closed-loop", "--no-plots", "--quiet", "--out"])
                    .arg(&dir)
                    .status()
                    .unwrap();
                assert!(status.success());
                let t1 = Instant::now();
                let started = std::process::Command::new("/bin/true").status();
                if i > 0 {
                    times.push((t1 - t0).as_secs_f64()); // the first warms the caches
                    if started.is_ok_and(|s| s.success()) {
                        start.push(t1.elapsed().as_secs_f64());
                    }
                }
            }
            let true_ms = if start.is_empty() {
                "not run".to_string()
            } else {
                format!("{:.1} ms", median(start) * 1e3)
            };
            println!(
                "whole process `flpec run closed-loop --no-plots` (median of 15, folder reused): {:.1} ms; `/bin/true` {true_ms}",
                median(times) * 1e3
            );
        }
        None => println!("whole process: build the CLI first (cargo build --release)"),
    }
    let runs = 9;
    let mut with_trace = Vec::new();
    let mut without = Vec::new();
    let mut last = None;
    for _ in 0..runs {
        let t0 = Instant::now();
        run_to_dir(&s, &dir, None, &mut []).unwrap();
        with_trace.push(t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        let controller = flpec_sim::run::controller_for(&s).unwrap();
        let options = RunOptions {
            trace: false,
            probes_s: &[],
        };
        last = Some(run_with_options(&s, controller, &options, &mut []).unwrap());
        without.push(t0.elapsed().as_secs_f64());
    }
    let _ = std::fs::remove_dir_all(&dir);
    let without_s = median(without);
    println!(
        "in process, one closed-loop second: {:.1} ms with trace (files written), {:.1} ms without",
        median(with_trace) * 1e3 / sim_s,
        without_s * 1e3 / sim_s
    );
    let batch_of: Vec<Scenario> = (0..8).map(|_| s.clone()).collect();
    for threads in [1, 2] {
        let mut rates = Vec::new();
        for _ in 0..3 {
            let t0 = Instant::now();
            let results = batch::run_all(&batch_of, Some(threads));
            rates.push(batch::throughput(&results, t0.elapsed().as_secs_f64()));
        }
        println!(
            "batch of 8 closed loops, no trace, {threads} thread(s): {:.0} simulated s per wall s",
            median(rates)
        );
    }
    let st = last.unwrap().solver;
    println!(
        "solver, closed loop: {} steps, {} rejected, {} RHS, {} Jacobians, {} LU factorisations",
        st.steps,
        st.rejected_steps,
        st.rhs_evaluations,
        st.jacobian_evaluations,
        st.lu_factorisations
    );
    model_costs(&s, &st, without_s / sim_s);
}

/// What the model's own evaluations cost: the right-hand side and the Jacobian timed on the
/// closed loop's states at its sample instants, each in the mode the plant is in there, then
/// multiplied by the run's counts. The run is replayed from its commands on a plant of its
/// own (the spark held for one sample period, as the run loop holds it), so the states are
/// the run's to within its tolerance.
fn model_costs(s: &Scenario, st: &flpec_sim::summary::SolverSummary, run_s_per_sim_s: f64) {
    use flpec_model::plant::Actuators;
    use flpec_ode::System;
    use flpec_sim::run::CommandEdge;
    use std::hint::black_box;

    /// The run's command changes, in order.
    #[derive(Default)]
    struct Commands(Vec<(f64, Option<CommandEdge>)>);
    impl Observer for Commands {
        fn on_event(&mut self, event: &RunEvent<'_>) -> std::io::Result<()> {
            match event {
                RunEvent::Command { t_s, edge } => self.0.push((*t_s, Some(*edge))),
                RunEvent::Spark(spark) => self.0.push((spark.t_s, None)),
                _ => {}
            }
            Ok(())
        }
    }
    let mut commands = Commands::default();
    run(s, &mut [&mut commands]).unwrap();
    let dt = 1.0 / s.sensors.sample_rate_hz;
    let samples = (s.simulation.t_end_s / dt).round() as usize;
    let mut plant = flpec_sim::run::plant_for(s).unwrap();
    let n = plant.engine().dimension();
    let (mut dydt, mut jac) = (vec![0.0; n], vec![0.0; n * n]);
    let mut held = Actuators::default();
    let mut next = 0;
    let (mut rhs_s, mut jac_s, mut plant_s, mut evaluated) = (0.0, 0.0, 0.0, 0usize);
    const REPEATS: usize = 16;
    for k in 0..=samples {
        let t = (k as f64 * dt).min(s.simulation.t_end_s);
        let t0 = Instant::now();
        plant.advance_to(t).unwrap();
        plant.drain_events().for_each(drop);
        let mut now = Actuators {
            spark: false,
            ..held
        };
        while next < commands.0.len() && commands.0[next].0 <= t + 0.5 * dt {
            match commands.0[next].1 {
                Some(CommandEdge::InjectionStart) => now.injector_open = true,
                Some(CommandEdge::InjectionStop) => now.injector_open = false,
                Some(CommandEdge::ExhaustOpen) => now.exhaust_solenoid_on = true,
                Some(CommandEdge::ExhaustClose) => now.exhaust_solenoid_on = false,
                None => now.spark = true,
            }
            next += 1;
        }
        if now != held {
            plant.apply(now).unwrap();
            plant.drain_events().for_each(drop);
            held = now;
        }
        plant_s += t0.elapsed().as_secs_f64();
        let (engine, y) = (plant.engine(), plant.state());
        if engine.derivatives(t, y, &mut dydt).is_err() {
            continue;
        }
        let t0 = Instant::now();
        for _ in 0..REPEATS {
            let _ = engine.derivatives(t, black_box(y), black_box(&mut dydt));
        }
        rhs_s += t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        for _ in 0..REPEATS {
            let _ = engine.jacobian_column_major(t, black_box(y), black_box(&mut jac));
        }
        jac_s += t0.elapsed().as_secs_f64();
        evaluated += REPEATS;
    }
    // The replay follows the run: the same steps and restarts (printed for comparison).
    let replayed = plant.stats();
    let (rhs_ns, jac_ns) = (
        rhs_s / evaluated as f64 * 1e9,
        jac_s / evaluated as f64 * 1e9,
    );
    // Each sample instant is one more evaluation of the plant (without the rates: counted at
    // the right-hand side's cost, a slight overcount; the check-valve scans' bisections, a
    // few per cycle, are not counted).
    let rhs_calls = st.rhs_evaluations as f64 + samples as f64;
    let model_s = rhs_calls * rhs_ns * 1e-9 + st.jacobian_evaluations as f64 * jac_ns * 1e-9;
    println!(
        "model evaluations, timed on the run's {} sample states: right-hand side {:.0} ns, \
         Jacobian {:.0} ns; x ({:.0} RHS incl. samples, {} Jacobians) = {:.1} ms, {:.0} % of \
         the {:.1} ms the replayed plant took to integrate the second in the same loop (the \
         whole run without trace: {:.1} ms); replay: {} steps, {} command restarts (the run: \
         {} and {})\n",
        evaluated / REPEATS,
        rhs_ns,
        jac_ns,
        rhs_calls,
        st.jacobian_evaluations,
        model_s * 1e3,
        100.0 * model_s / plant_s,
        plant_s * 1e3,
        run_s_per_sim_s * 1e3,
        replayed.solver.steps,
        replayed.command_restarts,
        st.steps,
        st.command_restarts
    );
}
