//! The closed-loop half of the accuracy contract at any settings (the test,
//! `tests/accuracy_contract.rs`, runs it at the defaults):
//!
//! ```text
//! cargo run --release -p flpec-sim --example accuracy_ensemble -- simulation.rtol=1e-5 simulation.atol=1e-5
//! ```
//!
//! Each argument is one setting to compare: overrides (`key=value`) joined by commas, applied
//! to the 16 seeds of every case (none, or an empty argument: the defaults); the tight
//! ensemble, always `rtol = atol = 1e-9`, is run once for all of them. Prints one line per
//! figure (means, standard deviations, `|dmean| / sd_tight`, `sd / sd_tight - 1`), the work
//! of both ensembles, and the wall time on rayon's global pool.

#[path = "../tests/ensemble/mod.rs"]
mod ensemble;

use std::time::Instant;

fn main() {
    let mut settings: Vec<Vec<String>> = std::env::args()
        .skip(1)
        .map(|a| {
            a.split(',')
                .filter(|s| !s.is_empty())
                .map(str::to_string)
                .collect()
        })
        .collect();
    if settings.is_empty() {
        settings.push(Vec::new());
    }
    let start = Instant::now();
    let outcomes = ensemble::compare_many(&settings, None);
    let wall = start.elapsed().as_secs_f64();
    for (set, outcome) in settings.iter().zip(&outcomes) {
        println!(
            "\nsettings: {set:?} against rtol = atol = 1e-9, {} seeds",
            ensemble::SEEDS
        );
        print!("{}", ensemble::table(&outcome.rows));
        for (what, w) in [("settings", outcome.work.0), ("tight", outcome.work.1)] {
            println!(
                "{what:<8} {} runs, {:.1} simulated s: {} steps, {} rejected, {} RHS, {} Jacobians, {} LU",
                w.runs, w.simulated_s, w.steps, w.rejected, w.rhs, w.jacobians, w.lus
            );
        }
        let failed = outcome.rows.iter().filter(|r| !r.passes()).count();
        println!(
            "{} of {} figures pass",
            outcome.rows.len() - failed,
            outcome.rows.len()
        );
    }
    println!(
        "wall {wall:.1} s on {} threads",
        rayon::current_num_threads()
    );
}
