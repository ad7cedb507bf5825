//! What a fit reports: `fit.json` (values, standard errors, 95 % intervals, correlations,
//! residual RMS per signal, the stopping report, warnings) and `fitted.toml` (the scenario
//! with the fitted values, ready for `flpec run`).

use serde::Serialize;

use crate::problem::Problem;
use crate::solve::{Fitted, StartOutcome, Stopping};
use crate::spec::Loss;
use crate::transform::Bounded;
use crate::FitError;

/// Correlations above this (in magnitude) say that the data determine a combination of two
/// parameters rather than each.
pub const CORRELATION_WARNING: f64 = 0.95;

/// A fitted residual RMS above this multiple of the data's own noise level is reported: the
/// fit leaves more than noise.
pub const MISFIT_RATIO: f64 = 1.5;

/// One fitted parameter in `fit.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParameterReport {
    /// Dotted scenario key.
    pub key: String,
    /// The scenario's value, where the fit started.
    pub start: f64,
    /// The estimate.
    pub value: f64,
    /// Standard error (`null` in JSON when the data do not determine it).
    pub std_error: f64,
    /// Standard error relative to the value.
    pub relative_std_error: f64,
    /// 95 % confidence interval `[lo, hi]`.
    pub ci95: [f64; 2],
    /// The bounds `[lo, hi]`.
    pub bounds: [f64; 2],
    /// The estimate is within 0.1 % of the bound range from a bound.
    pub at_bound: bool,
}

/// Residuals of one signal, in its unit (Pa for pressures).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SignalReport {
    /// Trace column.
    pub signal: String,
    /// Weight of its squared residuals.
    pub weight: f64,
    /// Rows fitted.
    pub rows: usize,
    /// RMS of model - measured at the starting values.
    pub rms_start: f64,
    /// RMS of model - measured at the estimates.
    pub rms_fitted: f64,
    /// The data's noise standard deviation, estimated from the data alone: a
    /// fit that reaches it leaves nothing but noise.
    pub noise_std_estimate: f64,
    /// Huber threshold (of the weighted residual), where the loss is Huber.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub huber_delta: Option<f64>,
}

/// The correlation matrix with its keys.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Correlation {
    /// Row and column keys.
    pub keys: Vec<String>,
    /// `matrix[i][j]`, 1 on the diagonal (`null` where undetermined).
    pub matrix: Vec<Vec<f64>>,
}

/// `fit.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FitReport {
    /// Scenario name.
    pub scenario: String,
    /// Scenario kind.
    pub kind: String,
    /// The measured data file.
    pub data: String,
    /// The fitted window \[s\], or the data's span.
    pub window_s: [f64; 2],
    /// Data rows fitted.
    pub rows: usize,
    /// The loss.
    pub loss: Loss,
    /// Per fitted parameter.
    pub parameters: Vec<ParameterReport>,
    /// Correlations of the estimates.
    pub correlation: Correlation,
    /// Per fitted signal.
    pub signals: Vec<SignalReport>,
    /// Residual standard deviation `s` (of the weighted, loss-applied residuals).
    pub residual_std: f64,
    /// Residuals minus parameters.
    pub degrees_of_freedom: f64,
    /// Half the sum of squared (weighted, loss-applied) residuals at the start.
    pub cost_start: f64,
    /// The same at the estimates.
    pub cost_fitted: f64,
    /// Why the best start stopped; `simulations` here counts every run of the fit.
    pub stopping: Stopping,
    /// Every start (the scenario's values first, then the Latin hypercube).
    pub starts: Vec<StartOutcome>,
    /// Wall time of the fit \[s\].
    pub wall_time_s: f64,
    /// Where the data do not determine a parameter, or the fit did not converge.
    pub warnings: Vec<String>,
}

fn rms(model: &[f64], measured: &[f64]) -> f64 {
    let n = measured.len().max(1) as f64;
    (model
        .iter()
        .zip(measured)
        .map(|(m, y)| (m - y).powi(2))
        .sum::<f64>()
        / n)
        .sqrt()
}

/// Format a value with four significant digits for messages.
fn g(v: f64) -> String {
    format!("{v:.4e}")
}

/// The warnings of a fit: non-convergence, estimates on a bound, undetermined parameters,
/// intervals wider than the bounds, correlations above [`CORRELATION_WARNING`].
pub fn warnings(fitted: &Fitted, parameters: &[ParameterReport]) -> Vec<String> {
    let mut w = Vec::new();
    let best = &fitted.starts[fitted.best];
    if !best.stopping.converged {
        w.push(format!(
            "the fit did not converge ({}): the estimates and intervals are those of the last iterate",
            best.stopping.reason
        ));
    }
    for p in parameters {
        if p.at_bound {
            w.push(format!(
                "{} = {} is on its bound [{}, {}]: widen the bounds, or the model cannot match the data with it",
                p.key,
                g(p.value),
                g(p.bounds[0]),
                g(p.bounds[1])
            ));
        }
        if !p.std_error.is_finite() {
            w.push(format!(
                "{}: the fitted signals do not depend on it (or only through the other parameters): the data do not determine it",
                p.key
            ));
        } else if p.ci95[1] - p.ci95[0] > p.bounds[1] - p.bounds[0] {
            w.push(format!(
                "{}: the 95 % interval [{}, {}] is wider than the bounds [{}, {}]: the data do not determine it",
                p.key,
                g(p.ci95[0]),
                g(p.ci95[1]),
                g(p.bounds[0]),
                g(p.bounds[1])
            ));
        }
    }
    let c = &fitted.uncertainty.correlation;
    for i in 0..parameters.len() {
        for j in i + 1..parameters.len() {
            let r = c[(i, j)];
            if r.abs() > CORRELATION_WARNING {
                w.push(format!(
                    "{} and {} are correlated (r = {r:.3}): the data determine a combination of them better than each",
                    parameters[i].key, parameters[j].key
                ));
            }
        }
    }
    let multistart_spread = fitted
        .starts
        .iter()
        .filter(|s| s.stopping.converged && s.cost > best.cost * (1.0 + 1e-3) + 1e-12)
        .count();
    if multistart_spread > 0 {
        w.push(format!(
            "{multistart_spread} of {} starts converged to a worse local minimum: the cost has several minima within the bounds",
            fitted.starts.len()
        ));
    }
    w
}

/// Assemble `fit.json` from a finished fit.
pub fn report(problem: &Problem, fitted: &Fitted) -> Result<FitReport, FitError> {
    let u = &fitted.uncertainty;
    let parameters: Vec<ParameterReport> = problem
        .parameters
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let v = fitted.value[i];
            let se = u.std_error[i];
            let hw = u.ci95_half_width[i];
            ParameterReport {
                key: p.key.clone(),
                start: p.start,
                value: v,
                std_error: se,
                relative_std_error: se / v.abs(),
                ci95: [v - hw, v + hw],
                bounds: [p.lo, p.hi],
                at_bound: Bounded { lo: p.lo, hi: p.hi }.near_bound(v),
            }
        })
        .collect();
    let start_sim = problem.simulate(&problem.start())?;
    let fitted_sim = problem.simulate(&fitted.value)?;
    let signals: Vec<SignalReport> = problem
        .data
        .names
        .iter()
        .enumerate()
        .map(|(k, name)| SignalReport {
            signal: name.clone(),
            weight: problem.weights[k],
            rows: problem.data.t_s.len(),
            rms_start: rms(&start_sim.values[k], &problem.data.values[k]),
            rms_fitted: rms(&fitted_sim.values[k], &problem.data.values[k]),
            noise_std_estimate: problem.noise_std_pa[k],
            huber_delta: problem.huber_delta.as_ref().map(|d| d[k]),
        })
        .collect();
    let n = parameters.len();
    let best = &fitted.starts[fitted.best];
    let t = &problem.data.t_s;
    let mut warnings = warnings(fitted, &parameters);
    for s in &signals {
        if s.rms_fitted > MISFIT_RATIO * s.noise_std_estimate {
            warnings.push(format!(
                "{}: the fitted residual RMS {} is {:.1} times the noise estimated from the data ({}): the model does not follow the data (a local minimum, a wrong model, or parameters missing from the fit)",
                s.signal,
                g(s.rms_fitted),
                s.rms_fitted / s.noise_std_estimate,
                g(s.noise_std_estimate)
            ));
        }
    }
    Ok(FitReport {
        scenario: problem.scenario.name.clone(),
        kind: problem.scenario.kind.as_str().into(),
        data: problem.data.file.clone(),
        window_s: problem
            .window_s
            .map_or([t[0], t[t.len() - 1]], |(a, b)| [a, b]),
        rows: t.len(),
        loss: problem.loss,
        correlation: Correlation {
            keys: parameters.iter().map(|p| p.key.clone()).collect(),
            matrix: (0..n)
                .map(|i| (0..n).map(|j| u.correlation[(i, j)]).collect())
                .collect(),
        },
        parameters,
        signals,
        residual_std: u.residual_std,
        degrees_of_freedom: u.degrees_of_freedom,
        cost_start: fitted.start_cost,
        cost_fitted: best.cost,
        stopping: Stopping {
            simulations: fitted.simulations,
            ..best.stopping.clone()
        },
        starts: fitted.starts.clone(),
        wall_time_s: fitted.wall_time_s,
        warnings,
    })
}

/// `fitted.toml`: the scenario at the estimates, named `<name>-fitted`, with a comment
/// header that gives each estimate with its interval.
pub fn fitted_toml(problem: &Problem, report: &FitReport) -> Result<String, FitError> {
    let values: Vec<f64> = report.parameters.iter().map(|p| p.value).collect();
    let mut scenario = problem.scenario_at(&values)?;
    scenario.description = format!(
        "{} (fitted to {} by flpec fit)",
        scenario.description, report.data
    );
    scenario.name = format!("{}-fitted", scenario.name);
    let mut s = format!(
        "# Fitted by `flpec fit` to {} ({} rows of {}, window [{}, {}] s).\n",
        report.data,
        report.rows,
        report
            .signals
            .iter()
            .map(|s| s.signal.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        report.window_s[0],
        report.window_s[1]
    );
    for p in &report.parameters {
        s.push_str(&format!(
            "# {} = {} +- {} (95 % CI [{}, {}]; started at {})\n",
            p.key,
            g(p.value),
            g(p.std_error),
            g(p.ci95[0]),
            g(p.ci95[1]),
            g(p.start)
        ));
    }
    for w in &report.warnings {
        s.push_str(&format!("# warning: {w}\n"));
    }
    s.push_str(&scenario.to_toml());
    Ok(s)
}
