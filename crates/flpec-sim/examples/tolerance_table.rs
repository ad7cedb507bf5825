//! The cost of each method and tolerance on the closed loop (1 s) and the air supply (10 s):
//! steps, rejected attempts, right-hand sides, Jacobians, LU factorisations (counts, which
//! do not depend on the machine's load), then the median in-process wall time of 5 runs
//! without trace (which does).
//!
//! ```text
//! cargo run --release -p flpec-sim --example tolerance_table [-- SCENARIO]
//! ```
//!
//! Which of these settings hold the accuracy contract is
//! `cargo run --release -p flpec-sim --example accuracy_ensemble -- simulation.method=M,simulation.rtol=R,simulation.atol=R`.

use std::time::Instant;

use flpec_sim::{batch, Scenario};

const SETTINGS: [(&str, &[f64]); 3] = [
    ("rodas4", &[1e-6, 3e-6, 1e-5, 3e-5, 1e-4]),
    ("rodas5", &[3e-6, 1e-5, 3e-5]),
    ("dopri5", &[1e-5, 1e-4]),
];

fn main() {
    let only: Option<String> = std::env::args().nth(1);
    println!(
        "{:<12} {:<7} {:>7} {:>7} {:>7} {:>8} {:>7} {:>7} {:>9}",
        "scenario", "method", "rtol", "steps", "rejected", "RHS", "Jac", "LU", "wall ms"
    );
    for name in ["closed-loop", "air-supply"] {
        if only.as_deref().is_some_and(|o| o != name) {
            continue;
        }
        for (method, tols) in SETTINGS {
            for &tol in tols {
                let s = Scenario::load(
                    name,
                    &[
                        format!("simulation.method={method}"),
                        format!("simulation.rtol={tol:e}"),
                        format!("simulation.atol={tol:e}"),
                    ],
                )
                .expect("built-in scenario loads");
                let mut walls = Vec::new();
                let mut last = None;
                for _ in 0..5 {
                    let start = Instant::now();
                    let r = batch::run_all(std::slice::from_ref(&s), Some(1)).remove(0);
                    walls.push(start.elapsed().as_secs_f64());
                    last = Some(r.expect("run starts"));
                }
                let summary = last.expect("five runs");
                assert!(
                    summary.complete,
                    "{name} {method} {tol:e}: {:?}",
                    summary.failure
                );
                walls.sort_by(f64::total_cmp);
                let st = &summary.solver;
                println!(
                    "{:<12} {:<7} {:>7.0e} {:>7} {:>7} {:>8} {:>7} {:>7} {:>9.1}",
                    name,
                    method,
                    tol,
                    st.steps,
                    st.rejected_steps,
                    st.rhs_evaluations,
                    st.jacobian_evaluations,
                    st.lu_factorisations,
                    walls[2] * 1e3
                );
            }
        }
    }
}
