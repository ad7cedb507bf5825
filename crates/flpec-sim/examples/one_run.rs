use flpec_sim::run::controller_for;
use flpec_sim::{run_with_options, RunOptions, Scenario};
fn main() {
    let sets: Vec<String> = std::env::args().skip(1).collect();
    let s = Scenario::load("closed-loop", &sets).unwrap();
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1);
    for _ in 0..reps {
        let c = controller_for(&s).unwrap();
        let sum = run_with_options(
            &s,
            c,
            &RunOptions {
                trace: false,
                probes_s: &[],
            },
            &mut [],
        )
        .unwrap();
        if reps == 1 {
            eprintln!("{:?}", sum.solver);
        }
    }
}
