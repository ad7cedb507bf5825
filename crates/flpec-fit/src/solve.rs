//! The bounded Levenberg-Marquardt driver: one start, many starts, and the statistics at the
//! optimum.
//!
//! The optimiser is MINPACK's trust-region Levenberg-Marquardt (`lmder`), as ported by the
//! `levenberg-marquardt` crate (rust-cv, checked against MINPACK to floating-point
//! identity). It is unconstrained; the bounds are kept by the logistic change of variables
//! of [`crate::transform`], which also scales every parameter to order one. The Jacobian is
//! by forward differences of whole simulations in the free variables, the columns run in
//! parallel (rayon); the statistics at the optimum use central differences in the
//! parameters' own units (`2 n` more simulations, also parallel).
//!
//! Iterations are counted as Jacobian evaluations (one per accepted step, plus the first);
//! simulations count every run, the trial steps the trust region rejects included.

use std::cell::{Cell, RefCell};
use std::time::Instant;

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::storage::Owned;
use nalgebra::{DMatrix, DVector, Dyn};
use rayon::prelude::*;
use serde::Serialize;

use crate::lhs::latin_hypercube;
use crate::problem::Problem;
use crate::stats::{uncertainty, Uncertainty};
use crate::transform::Bounded;
use crate::FitError;

/// How the optimiser runs. Every field documents its default and the trade-off.
#[derive(Clone, Debug, PartialEq)]
pub struct FitOptions {
    /// Iteration limit per start (Jacobian evaluations). Default 50: the worked examples
    /// converge in 3-10; a fit that needs more is usually poorly determined.
    pub max_iterations: usize,
    /// Forward-difference step in the free variable `u` (order one). Default 1e-3: about
    /// 2.5e-4 of the bound range at mid-range, well above the integrator's own noise at
    /// `rtol = 1e-6` (smaller steps make the Jacobian noisy), small enough that curvature
    /// errs by well under 1 %.
    pub fd_step: f64,
    /// Central-difference step for the covariance, as a fraction of each bound range.
    /// Default 1e-3.
    pub central_step: f64,
    /// Stop when the relative reduction of the cost, actual and predicted, is below this.
    /// Default 1e-10.
    pub ftol: f64,
    /// Stop when the relative step is below this. Default 1e-8.
    pub xtol: f64,
    /// Stop when the cosine between the residuals and every Jacobian column is below this.
    /// Default 1e-8.
    pub gtol: f64,
    /// Extra starts from a Latin hypercube within the bounds, besides the scenario's own
    /// values. Default 0.
    pub multistart: usize,
    /// Seed of the Latin hypercube. Default 1.
    pub seed: u64,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            max_iterations: crate::spec::DEFAULT_MAX_ITERATIONS,
            fd_step: 1e-3,
            central_step: 1e-3,
            ftol: 1e-10,
            xtol: 1e-8,
            gtol: 1e-8,
            multistart: 0,
            seed: 1,
        }
    }
}

/// Why a start stopped.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Stopping {
    /// A convergence test passed (cost, step or gradient).
    pub converged: bool,
    /// Why it stopped, in words.
    pub reason: String,
    /// Jacobian evaluations.
    pub iterations: usize,
    /// Simulations run by this start.
    pub simulations: usize,
}

/// One start's outcome.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StartOutcome {
    /// Where it started, per parameter.
    pub start: Vec<f64>,
    /// Where it ended.
    pub value: Vec<f64>,
    /// Half the sum of squared (weighted, loss-applied) residuals at the end.
    pub cost: f64,
    /// Why it stopped.
    pub stopping: Stopping,
}

/// A fit's result: the best start and the statistics at its optimum.
#[derive(Clone, Debug)]
pub struct Fitted {
    /// The estimates.
    pub value: Vec<f64>,
    /// The cost at the starting values.
    pub start_cost: f64,
    /// Every start, the scenario's own first.
    pub starts: Vec<StartOutcome>,
    /// Index of the best start.
    pub best: usize,
    /// The linearised uncertainty at the optimum.
    pub uncertainty: Uncertainty,
    /// The loss residuals at the optimum.
    pub residuals: Vec<f64>,
    /// Every simulation of the fit (the checks before it and the covariance included).
    pub simulations: usize,
    /// Wall time of the fit \[s\].
    pub wall_time_s: f64,
}

/// The least-squares problem in the free variables, as the crate's optimiser sees it.
struct FreeProblem<'a> {
    problem: &'a Problem,
    bounds: Vec<Bounded>,
    u: DVector<f64>,
    /// The free variables and residuals of the last evaluation (the Jacobian is asked for at
    /// the point just evaluated).
    last: RefCell<Option<(DVector<f64>, DVector<f64>)>>,
    iterations: Cell<usize>,
    simulations: Cell<usize>,
    max_iterations: usize,
    fd_step: f64,
}

/// The parameters at free variables `u`.
fn params_of(bounds: &[Bounded], u: &DVector<f64>) -> Vec<f64> {
    bounds
        .iter()
        .zip(u.iter())
        .map(|(b, &u)| b.to_param(u))
        .collect()
}

/// The loss residuals at free variables `u` (touches only `Sync` data: called in parallel).
fn evaluate(problem: &Problem, bounds: &[Bounded], u: &DVector<f64>) -> DVector<f64> {
    DVector::from_vec(problem.loss_residuals(&params_of(bounds, u)))
}

impl FreeProblem<'_> {
    fn evaluate(&self, u: &DVector<f64>) -> DVector<f64> {
        evaluate(self.problem, &self.bounds, u)
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for FreeProblem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, u: &DVector<f64>) {
        self.u.copy_from(u);
    }

    fn params(&self) -> DVector<f64> {
        self.u.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        self.simulations.set(self.simulations.get() + 1);
        let r = self.evaluate(&self.u);
        *self.last.borrow_mut() = Some((self.u.clone(), r.clone()));
        Some(r)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        if self.iterations.get() >= self.max_iterations {
            return None; // reported as the iteration limit
        }
        self.iterations.set(self.iterations.get() + 1);
        let r0 = match &*self.last.borrow() {
            Some((u, r)) if u == &self.u => r.clone(),
            _ => {
                self.simulations.set(self.simulations.get() + 1);
                self.evaluate(&self.u)
            }
        };
        let n = self.u.len();
        let h = self.fd_step;
        let (problem, bounds, u0) = (self.problem, &self.bounds[..], &self.u);
        let columns: Vec<DVector<f64>> = (0..n)
            .into_par_iter()
            .map(|j| {
                let mut u = u0.clone();
                u[j] += h;
                (evaluate(problem, bounds, &u) - &r0) / h
            })
            .collect();
        self.simulations.set(self.simulations.get() + n);
        Some(DMatrix::from_columns(&columns))
    }
}

fn describe(reason: &TerminationReason, max_iterations: usize) -> (bool, String) {
    match reason {
        TerminationReason::Converged { ftol, xtol } => (
            true,
            match (ftol, xtol) {
                (true, true) => "converged: cost reduction and step both below tolerance",
                (true, false) => "converged: relative cost reduction below ftol",
                _ => "converged: relative step below xtol",
            }
            .into(),
        ),
        TerminationReason::Orthogonal => (
            true,
            "converged: residuals orthogonal to the Jacobian (gradient below gtol)".into(),
        ),
        TerminationReason::ResidualsZero => (true, "converged: residuals zero".into()),
        TerminationReason::NoImprovementPossible(what) => (
            true,
            format!("converged to machine precision ({what} tolerance cannot be met)"),
        ),
        TerminationReason::User(_) => (
            false,
            format!("iteration limit ({max_iterations}) reached before convergence"),
        ),
        TerminationReason::LostPatience => {
            (false, "evaluation limit reached before convergence".into())
        }
        TerminationReason::Numerical(what) => (
            false,
            format!("stopped: non-finite {what} (a simulation produced NaN or inf)"),
        ),
        other => (false, format!("stopped: {other:?}")),
    }
}

/// Minimise from `x0` (strictly inside the bounds).
pub fn minimize_from(problem: &Problem, x0: &[f64], options: &FitOptions) -> StartOutcome {
    let bounds: Vec<Bounded> = problem
        .parameters
        .iter()
        .map(|p| Bounded { lo: p.lo, hi: p.hi })
        .collect();
    let u0 = DVector::from_iterator(x0.len(), bounds.iter().zip(x0).map(|(b, &x)| b.to_free(x)));
    let free = FreeProblem {
        problem,
        bounds,
        u: u0,
        last: RefCell::new(None),
        iterations: Cell::new(0),
        simulations: Cell::new(0),
        max_iterations: options.max_iterations,
        fd_step: options.fd_step,
    };
    let n = x0.len();
    // The evaluation limit is patience * (n + 1); the iteration limit is the binding one.
    let patience = (options.max_iterations * 10).div_ceil(n + 1).max(1);
    let lm = LevenbergMarquardt::new()
        .with_ftol(options.ftol)
        .with_xtol(options.xtol)
        .with_gtol(options.gtol)
        .with_patience(patience);
    let (free, report) = lm.minimize(free);
    let (converged, reason) = describe(&report.termination, options.max_iterations);
    let value = params_of(&free.bounds, &free.u);
    let cost = if report.objective_function.is_finite() {
        report.objective_function
    } else {
        0.5 * free.evaluate(&free.u).norm_squared()
    };
    StartOutcome {
        start: x0.to_vec(),
        value,
        cost,
        stopping: Stopping {
            converged,
            reason,
            iterations: free.iterations.get(),
            simulations: free.simulations.get(),
        },
    }
}

/// The Jacobian of the loss residuals at `x` by central differences in the parameters'
/// units (each step `central_step` of the bound range, shortened to stay within the
/// bounds), columns in parallel.
pub fn central_jacobian(problem: &Problem, x: &[f64], central_step: f64) -> DMatrix<f64> {
    let columns: Vec<DVector<f64>> = problem
        .parameters
        .par_iter()
        .enumerate()
        .map(|(j, p)| {
            let h = central_step * (p.hi - p.lo);
            let (a, b) = ((x[j] - h).max(p.lo), (x[j] + h).min(p.hi));
            let mut xa = x.to_vec();
            xa[j] = a;
            let mut xb = x.to_vec();
            xb[j] = b;
            let ra = DVector::from_vec(problem.loss_residuals(&xa));
            let rb = DVector::from_vec(problem.loss_residuals(&xb));
            (rb - ra) / (b - a)
        })
        .collect();
    DMatrix::from_columns(&columns)
}

/// Fit: minimise from the scenario's values and from `options.multistart` Latin-hypercube
/// points (in parallel), keep the best, and compute the statistics at its optimum.
pub fn fit(problem: &Problem, options: &FitOptions) -> Result<Fitted, FitError> {
    let wall = Instant::now();
    let n = problem.parameters.len();
    let m = problem.residual_count();
    if m <= n {
        return Err(FitError::Data {
            file: problem.data.file.clone(),
            location: "rows".into(),
            message: format!(
                "{m} residuals for {n} parameters; allowed: more measured values than fitted parameters"
            ),
        });
    }
    let x0 = problem.start();
    let mut starts = vec![x0.clone()];
    for s in latin_hypercube(options.multistart, n, options.seed) {
        starts.push(
            problem
                .parameters
                .iter()
                .zip(s)
                .map(|(p, s)| p.lo + s * (p.hi - p.lo))
                .collect(),
        );
    }
    let start_cost = {
        let r = problem.loss_residuals(&x0);
        0.5 * r.iter().map(|v| v * v).sum::<f64>()
    };
    let outcomes: Vec<StartOutcome> = starts
        .par_iter()
        .map(|s| minimize_from(problem, s, options))
        .collect();
    let best = (0..outcomes.len())
        .min_by(|&a, &b| outcomes[a].cost.total_cmp(&outcomes[b].cost))
        .unwrap_or(0);
    let value = outcomes[best].value.clone();
    let residuals = problem.loss_residuals(&value);
    let jacobian = central_jacobian(problem, &value, options.central_step);
    let ranges: Vec<f64> = problem.parameters.iter().map(|p| p.hi - p.lo).collect();
    let uncertainty = uncertainty(&jacobian, &residuals, &ranges);
    Ok(Fitted {
        value,
        start_cost,
        starts: outcomes,
        best,
        uncertainty,
        residuals,
        simulations: problem.simulations(),
        wall_time_s: wall.elapsed().as_secs_f64(),
    })
}
