//! The stiff problems of the Test Set for IVP Solvers (HIRES, VDPOL with eps = 1e-6, ROBER to
//! t = 1e11, POLLU), solved by every method with each kind of Jacobian at rtol 1e-4 to 1e-10
//! (atol as the test set sets it), against the test set's reference solutions. Prints the
//! table kept in the crate documentation (`flpec_ode::test_set`), as Markdown:
//!
//! ```text
//! cargo run --release -p flpec-ode --example stiff_table
//! ```
//!
//! Digits are the test set's `scd` (significant correct digits), or for ROBER its mixed
//! measure `mescd`; FD: finite differences; wid: finite-difference columns widened.
//! Dormand-Prince runs HIRES and VDPOL only: it is stability-bound, and on
//! ROBER and POLLU (eigenvalues to -1e4 and -4e11) it would need ~1e13 steps.

#[path = "../tests/common/mod.rs"]
mod common;

use common::integrate;
use common::stiff::{stiff_problems, StiffProblem};
use flpec_ode::{Method, Options};

const TOLERANCES: [f64; 4] = [1e-4, 1e-6, 1e-8, 1e-10];

/// One row: the problem solved by `method` at `rtol`.
fn row(p: &StiffProblem, method: Method, analytic: bool, rtol: f64) {
    let options = Options {
        method,
        rtol,
        atol: p.atol_per_rtol * rtol,
        ..Options::default()
    };
    let jacobian = match (method, analytic) {
        (Method::DormandPrince5, _) => "-",
        (_, true) => "analytic",
        (_, false) => "FD",
    };
    match integrate(&*p.system, options, 0.0, &p.y0, p.t_end) {
        Ok(s) => {
            let st = s.stats();
            println!(
                "| {:<7} | {:<6} | {:<8} | {:>5.0e} | {:>6.2} | {:>7} | {:>3} | {:>7} | {:>5} | {:>5} | {:>3} |",
                p.name,
                method.name(),
                jacobian,
                rtol,
                p.digits(s.y()),
                st.steps,
                st.rejected_steps,
                st.rhs_evaluations,
                st.jacobian_evaluations,
                st.lu_factorisations,
                st.jacobian_columns_widened,
            );
        }
        Err(e) => println!(
            "| {} | {} | {jacobian} | {rtol:.0e} | failed: {e} |",
            p.name,
            method.name()
        ),
    }
}

fn main() {
    println!(
        "| problem | method | Jacobian | rtol  | digits |   steps | rej |     RHS |   Jac |    LU | wid |"
    );
    println!(
        "|---------|--------|----------|-------|--------|---------|-----|---------|-------|-------|-----|"
    );
    for (k, p) in stiff_problems(true).iter().enumerate() {
        let fd = &stiff_problems(false)[k];
        for rtol in TOLERANCES {
            row(p, Method::Rodas4, true, rtol);
        }
        for rtol in TOLERANCES {
            row(fd, Method::Rodas4, false, rtol);
        }
        for rtol in TOLERANCES {
            row(p, Method::Rodas5, true, rtol);
        }
        for rtol in TOLERANCES {
            row(fd, Method::Rodas5, false, rtol);
        }
        if p.name == "HIRES" || p.name == "VDPOL" {
            for rtol in TOLERANCES {
                row(p, Method::DormandPrince5, true, rtol);
            }
        }
    }
}
