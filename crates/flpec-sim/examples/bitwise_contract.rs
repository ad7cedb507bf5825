//! The previous accuracy contract (issue 10), kept as a diagnostic: against the same scenario
//! at `rtol = atol = 1e-9`, does every spark fall on the same sample instant, is every pumped
//! verdict the same, and how far is each injection duration from the tight run's (the old bar
//! was 5 us)?
//!
//! ```text
//! cargo run --release -p flpec-sim --example bitwise_contract -- [KEY=VALUE ..]
//! ```
//!
//! The overrides (none: the defaults) apply to `closed-loop` and `misfire`. This compares
//! single discrete decisions: the controller's detectors decide on the sampled `P_p` against
//! thresholds, and a decision whose margin lies inside the integration error moves a spark by
//! a whole piston swing (rodas5 at rtol 4e-6: `P_p` within 0.25 Pa of the tight run's around
//! cycle 12's spark, and the spark 11.3 ms later). The verdict is therefore not monotonic in
//! the tolerance and flips on round-off; the contract the defaults must hold is the ensemble
//! one of `tests/accuracy_contract.rs`. Use this to find the first cycle that moved and look
//! at the margins of its detector decisions.

use flpec_sim::{run, Scenario, Summary};

fn run_builtin(name: &str, sets: &[String]) -> Summary {
    let scenario = Scenario::load(name, sets).expect("built-in scenario loads");
    let summary = run(&scenario, &mut []).expect("run starts");
    assert!(summary.complete, "{name} failed: {:?}", summary.failure);
    summary
}

fn main() {
    let settings: Vec<String> = std::env::args().skip(1).collect();
    let tight: Vec<String> = ["simulation.rtol=1e-9", "simulation.atol=1e-9"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    println!("settings {settings:?} against rtol = atol = 1e-9");
    for name in ["closed-loop", "misfire"] {
        let a = run_builtin(name, &settings);
        let b = run_builtin(name, &tight);
        let (ca, cb) = (
            a.cycles.as_ref().expect("cycles"),
            b.cycles.as_ref().expect("cycles"),
        );
        let mut first_moved = None;
        let mut verdicts = 0;
        let mut worst = 0.0_f64;
        for (x, y) in ca.iter().zip(cb) {
            if x.t_spark_s != y.t_spark_s && first_moved.is_none() {
                first_moved = Some((x.index, (x.t_spark_s - y.t_spark_s) * 1e3));
            }
            if first_moved.is_none() {
                worst = worst.max((x.injection_duration_s - y.injection_duration_s).abs());
            }
            verdicts += usize::from(x.pumped != y.pumped);
        }
        let sparks = match first_moved {
            None => "every spark on the same sample".to_string(),
            Some((i, d)) => format!("cycle {i}'s spark moved {d:+.3} ms"),
        };
        println!(
            "{name:<12} {} against {} cycles; {sparks}; {verdicts} pumped verdicts differ; \
             injection within {:.2} us before any spark moved (old bar 5 us); \
             {} / {} steps",
            ca.len(),
            cb.len(),
            worst * 1e6,
            a.solver.steps,
            b.solver.steps
        );
    }
}
