//! The plant's compute per sample, as a real-time plant (`flpec serve --realtime`) needs it:
//! the time between consecutive sample events of an in-process run (trace off, the
//! scenario's own controller), as the thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`) and as
//! wall time, with percentiles, and what the worst samples have in common (accepted steps,
//! a spark or a command change at their start, the moving parts' transitions in them).
//!
//! ```sh
//! cargo run --release -p flpec-sim --example sample_cost                  # closed loop, air supply
//! cargo run --release -p flpec-sim --example sample_cost -- misfire 1.5   # any scenario, t_end [s]
//! ```
//! Each scenario runs three times; the figures are per run. The machine is shared: the CPU
//! time is the plant's own cost, the wall time adds what the operating system took.

use std::time::Instant;

use flpec_model::PlantEvent;
use flpec_sim::hil::clock::{percentiles, thread_cpu_s};
use flpec_sim::{run_with_options, Observer, RunEvent, RunOptions, Scenario};

/// One sample interval: from one sample event to the next.
#[derive(Clone, Copy, Default)]
struct Interval {
    t_s: f64,
    cpu_us: f64,
    wall_us: f64,
    steps: u32,
    transitions: u32,
    impacts: u32,
    check_valves: u32,
    /// A spark (fired or misfired) applied at the interval's start.
    spark: bool,
    /// A command edge applied at the interval's start (the integrator restarts there).
    command: bool,
}

/// Whether a sample interval belongs to a class.
type Class = fn(&Interval) -> bool;

#[derive(Default)]
struct Timer {
    open: Interval,
    last: Option<(f64, Instant)>,
    done: Vec<Interval>,
}

impl Observer for Timer {
    fn on_event(&mut self, event: &RunEvent<'_>) -> std::io::Result<()> {
        match event {
            RunEvent::Sample { sensed, .. } => {
                let (cpu, wall) = (thread_cpu_s().unwrap_or(f64::NAN), Instant::now());
                if let Some((cpu0, wall0)) = self.last {
                    self.open.cpu_us = (cpu - cpu0) * 1e6;
                    self.open.wall_us = (wall - wall0).as_secs_f64() * 1e6;
                    self.open.t_s = sensed.t_s;
                    self.done.push(self.open);
                }
                self.open = Interval::default();
                self.last = Some((thread_cpu_s().unwrap_or(f64::NAN), Instant::now()));
            }
            RunEvent::Plant(PlantEvent::StepEnd { .. }) => self.open.steps += 1,
            RunEvent::Plant(PlantEvent::Transition {
                impact_velocity, ..
            }) => {
                self.open.transitions += 1;
                self.open.impacts += u32::from(impact_velocity.is_some());
            }
            RunEvent::Plant(PlantEvent::CheckValve { .. }) => self.open.check_valves += 1,
            RunEvent::Spark(_) => self.open.spark = true,
            RunEvent::Command { .. } => self.open.command = true,
            _ => {}
        }
        Ok(())
    }
}

fn fmt(v: Option<f64>) -> String {
    v.map_or("-".into(), |x| format!("{x:.1}"))
}

fn measure(name: &str, t_end_s: Option<f64>) {
    let sets: Vec<String> = t_end_s
        .map(|t| vec![format!("simulation.t_end_s={t}")])
        .unwrap_or_default();
    let s = Scenario::load(name, &sets).expect("scenario");
    println!(
        "\n{name}: {} s simulated at {} Hz, trace off, 3 runs",
        s.simulation.t_end_s, s.sensors.sample_rate_hz
    );
    println!(
        "run  samples  cpu p50 / p99 / p99.9 / max [us]      wall p50 / p99 / p99.9 / max [us]"
    );
    let mut last = Vec::new();
    for r in 0..3 {
        let mut timer = Timer::default();
        let options = RunOptions {
            trace: false,
            ..RunOptions::default()
        };
        let controller = flpec_sim::run::controller_for(&s).expect("controller");
        let summary = run_with_options(&s, controller, &options, &mut [&mut timer]).expect("run");
        assert!(summary.complete, "{:?}", summary.failure);
        let mut cpu: Vec<f64> = timer.done.iter().map(|i| i.cpu_us).collect();
        let mut wall: Vec<f64> = timer.done.iter().map(|i| i.wall_us).collect();
        let c = percentiles(&mut cpu);
        let w = percentiles(&mut wall);
        println!(
            "{r:>3}  {:>7}  {:>6} / {:>6} / {:>6} / {:>6}      {:>6} / {:>6} / {:>6} / {:>6}",
            timer.done.len(),
            fmt(c[0]),
            fmt(c[1]),
            fmt(c[2]),
            fmt(c[3]),
            fmt(w[0]),
            fmt(w[1]),
            fmt(w[2]),
            fmt(w[3])
        );
        last = timer.done;
    }
    // What the costly samples of the last run have in common.
    let n = last.len() as f64;
    let mut by_cost = last.clone();
    by_cost.sort_by(|a, b| b.cpu_us.total_cmp(&a.cpu_us));
    let classes: [(&str, Class); 5] = [
        ("spark at start", |i| i.spark),
        ("command edge at start", |i| i.command && !i.spark),
        ("an impact", |i| i.impacts > 0),
        ("a transition", |i| i.transitions > 0),
        ("none of these", |i| {
            !i.spark && !i.command && i.transitions == 0
        }),
    ];
    let mean = |v: &[Interval], f: fn(&Interval) -> f64| {
        v.iter().map(f).sum::<f64>() / v.len().max(1) as f64
    };
    let over30: Vec<Interval> = last.iter().copied().filter(|i| i.cpu_us > 30.0).collect();
    let top = &by_cost[..((n * 0.001).ceil() as usize).max(1)];
    println!(
        "samples by class (last run): share of all | of the {} over 30 us cpu | of the worst 0.1 % ({}); mean cpu [us], mean steps",
        over30.len(),
        top.len()
    );
    for (label, f) in classes {
        let all: Vec<Interval> = last.iter().copied().filter(f).collect();
        let share = |v: &[Interval]| {
            100.0 * v.iter().filter(|i| f(i)).count() as f64 / v.len().max(1) as f64
        };
        println!(
            "  {label:<22} {:>6.2} % | {:>6.1} % | {:>6.1} %;  {:>7.1} us, {:>5.2} steps",
            share(&last),
            share(&over30),
            share(top),
            mean(&all, |i| i.cpu_us),
            mean(&all, |i| i.steps as f64),
        );
    }
    println!(
        "  all samples: {:.2} steps, {:.2} us cpu per sample; over 30 us: {:.1} steps, {:.1} us",
        mean(&last, |i| i.steps as f64),
        mean(&last, |i| i.cpu_us),
        mean(&over30, |i| i.steps as f64),
        mean(&over30, |i| i.cpu_us),
    );
    println!("  the 8 worst: t [s], cpu [us], wall [us], steps, transitions (impacts), check valves, spark, command");
    for i in by_cost.iter().take(8) {
        println!(
            "    {:.4}  {:>7.1}  {:>7.1}  {:>4}  {} ({})  {}  {}  {}",
            i.t_s,
            i.cpu_us,
            i.wall_us,
            i.steps,
            i.transitions,
            i.impacts,
            i.check_valves,
            i.spark,
            i.command
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first() {
        Some(name) => measure(name, args.get(1).and_then(|t| t.parse().ok())),
        None => {
            measure("closed-loop", None);
            measure("air-supply", None);
        }
    }
}
