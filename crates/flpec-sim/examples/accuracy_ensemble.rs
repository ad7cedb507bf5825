//! The closed-loop half of the accuracy contract at any settings (the test,
//! `tests/accuracy_contract.rs`, runs it at the defaults):
//!
//! ```text
//! cargo run --release -p flpec-sim --example accuracy_ensemble -- simulation.rtol=1e-5 simulation.atol=1e-5
//! ```
//!
//! Each argument is an override (`key=value`) applied to the 16 seeds of every case (none:
//! the defaults); the tight ensemble is always `rtol = atol = 1e-9`. Prints one line per
//! figure (means, standard deviations, `|dmean| / sd_tight`, `sd / sd_tight - 1`), the work
//! of both ensembles, and the wall time on rayon's global pool.

#[path = "../tests/ensemble/mod.rs"]
mod ensemble;

use std::time::Instant;

fn main() {
    let settings: Vec<String> = std::env::args().skip(1).collect();
    let start = Instant::now();
    let outcome = ensemble::compare(&settings, None);
    let wall = start.elapsed().as_secs_f64();
    println!(
        "settings: {settings:?} against rtol = atol = 1e-9, {} seeds",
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
        "{} of {} figures pass; wall {wall:.1} s on {} threads",
        outcome.rows.len() - failed,
        outcome.rows.len(),
        rayon::current_num_threads()
    );
}
