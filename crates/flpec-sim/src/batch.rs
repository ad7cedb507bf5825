//! Runs without traces, one or many in one process.
//!
//! [`summary_only`] is the one call that runs a scenario for its summary alone:
//! [`crate::run_with_options`] with [`RunOptions::trace`] off and no observer, so a run costs
//! its integration and its summary only (no rows assembled, no file). Every study point runs
//! through it (`flpec-study`'s `engine::run_scenario`, on the study's own thread pool, which
//! writes rows as they come), and [`run_all`] spreads many over a [rayon] thread pool (the
//! benchmark's batches). A fit's run is not one of these: it needs the trace's columns at the
//! measured instants ([`RunOptions::probes_s`] and an observer), so `flpec-fit` calls
//! [`crate::run_with_options`] itself. Runs are independent; [`run_all`]'s results come back
//! in the order of the input, whatever the number of threads, and each run's result is the
//! same as a sequential run's (a run shares nothing with another).
//!
//! What is reused: the thread pool, and on each thread the allocator's free lists. The
//! per-step work allocates nothing; a run sizes its solver, plant, controller and summary
//! once. Measured with a counting allocator on the closed loop (1 s simulated): 354
//! allocations, 213 kB in all (most of it the summary's per-cycle records), against about
//! 25 ms of integration: at some 50 ns an allocation, under 0.1 % of a run, below what this
//! machine can resolve. So runs do not pool their buffers: a pool would tie the run loop's
//! types to the batch for no measurable gain.
//!
//! ```no_run
//! use flpec_sim::scenario::{Override, ScenarioBase};
//! use flpec_sim::{batch, Scenario};
//!
//! let base = ScenarioBase::read("closed-loop").unwrap();
//! let scenarios: Vec<Scenario> = [0.5, 1.0]
//!     .iter()
//!     .map(|&d| base.at(&[Override::new("simulation.t_end_s", d)]).unwrap())
//!     .collect();
//! let summaries = batch::run_all(&scenarios, None);
//! assert_eq!(summaries.len(), 2);
//! ```

use rayon::prelude::*;

use crate::run::{controller_for, run_with_options, RunOptions, SimError};
use crate::scenario::Scenario;
use crate::summary::Summary;

/// Run `scenario` with the controller it chooses, for its summary alone: no trace rows, no
/// observer. As [`crate::run()`] otherwise (a run that fails part-way is `Ok` with
/// `complete = false`; `Err` means it could not start).
pub fn summary_only(scenario: &Scenario) -> Result<Summary, SimError> {
    let controller = controller_for(scenario)?;
    let options = RunOptions {
        trace: false,
        probes_s: &[],
    };
    run_with_options(scenario, controller, &options, &mut [])
}

/// Run every scenario with the controller it chooses, without traces, on `threads` threads
/// (`None`: rayon's global pool, one thread per core; `Some(1)`: sequentially on the calling
/// thread). The results are in the order of `scenarios`; a failure to start one run is that
/// run's `Err` and does not stop the others.
pub fn run_all(scenarios: &[Scenario], threads: Option<usize>) -> Vec<Result<Summary, SimError>> {
    match threads {
        Some(1) => scenarios.iter().map(summary_only).collect(),
        Some(n) => match rayon::ThreadPoolBuilder::new().num_threads(n).build() {
            Ok(pool) => pool.install(|| scenarios.par_iter().map(summary_only).collect()),
            // A pool that cannot be built (no threads to spawn): sequentially.
            Err(_) => scenarios.iter().map(summary_only).collect(),
        },
        None => scenarios.par_iter().map(summary_only).collect(),
    }
}

/// Simulated seconds per wall second of a batch: the sum of the runs' `t_reached_s` over
/// `wall_s`.
pub fn throughput(summaries: &[Result<Summary, SimError>], wall_s: f64) -> f64 {
    let simulated: f64 = summaries
        .iter()
        .filter_map(|r| r.as_ref().ok())
        .map(|s| s.t_reached_s)
        .sum();
    simulated / wall_s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_back_in_input_order_and_equal_sequential_runs() {
        let base = crate::scenario::ScenarioBase::read("closed-loop").unwrap();
        let scenarios: Vec<Scenario> = [0.02, 0.01, 0.03]
            .iter()
            .map(|&t| {
                base.at(&[crate::scenario::Override::new("simulation.t_end_s", t)])
                    .unwrap()
            })
            .collect();
        let sequential = run_all(&scenarios, Some(1));
        let parallel = run_all(&scenarios, Some(2));
        for ((s, p), sc) in sequential.iter().zip(&parallel).zip(&scenarios) {
            let (s, p) = (s.as_ref().unwrap(), p.as_ref().unwrap());
            assert_eq!(s.t_reached_s, sc.simulation.t_end_s);
            assert_eq!(p.t_reached_s, sc.simulation.t_end_s);
            assert_eq!(s.solver.steps, p.solver.steps);
            assert_eq!(s.pumped_mass_kg.to_bits(), p.pumped_mass_kg.to_bits());
        }
    }
}
