//! A fit folder (`flpec fit`: `fit.json`, `fitted.toml`): the tables from `fit.json`, and the
//! traces at the start and at the fitted values, re-simulated from `fitted.toml` against the
//! data file `fit.json` names.

use std::path::{Path, PathBuf};

use flpec_fit::{FitSpec, Problem};
use serde_json::{json, Value};

use crate::table::pack_columns;
use crate::ReportError;

/// The page's data for a fit. The traces need the data file; when it cannot be found (the
/// fit was made elsewhere) `traces` is null and `problems` says why.
pub(crate) fn read(dir: &Path) -> Result<Value, ReportError> {
    let fit_path = dir.join("fit.json");
    let text = std::fs::read_to_string(&fit_path).map_err(|e| ReportError::io(&fit_path, e))?;
    let fit: Value = serde_json::from_str(&text)
        .map_err(|e| ReportError::format(&fit_path, format!("not valid JSON: {e}")))?;
    let fitted_path = dir.join("fitted.toml");
    let fitted_toml = std::fs::read_to_string(&fitted_path).ok();
    let mut problems = Vec::new();
    let traces = match (&fitted_toml, data_file(dir, &fit)) {
        (None, _) => {
            problems.push("fitted.toml is missing: the traces cannot be re-simulated".to_string());
            Value::Null
        }
        (Some(_), Err(why)) => {
            problems.push(why);
            Value::Null
        }
        (Some(_), Ok(data)) => traces(&fit_path, &fitted_path, &data, &fit)?,
    };
    Ok(json!({
        "dir": dir.display().to_string(),
        "fit": fit,
        "fitted_toml": fitted_toml,
        "traces": traces,
        "problems": problems,
    }))
}

/// The data file: as `fit.json` names it, else relative to the fit folder.
fn data_file(dir: &Path, fit: &Value) -> Result<PathBuf, String> {
    let named = fit["data"]
        .as_str()
        .ok_or("fit.json names no data file: the traces cannot be drawn")?;
    let named = PathBuf::from(named);
    let candidates = [named.clone(), dir.join(&named)];
    candidates
        .into_iter()
        .find(|p| p.is_file())
        .ok_or_else(|| {
            format!(
                "the data file {} is not found (as named or beside fit.json): the traces cannot be drawn",
                named.display()
            )
        })
}

/// Start and fitted traces over the data's span, the data, and the residuals
/// (model - measured) at the data's instants.
fn traces(
    fit_path: &Path,
    fitted_path: &Path,
    data: &Path,
    fit: &Value,
) -> Result<Value, ReportError> {
    let bad = |key: &str| ReportError::format(fit_path, format!("{key} is missing or malformed"));
    let parameters = fit["parameters"]
        .as_array()
        .ok_or_else(|| bad("parameters"))?;
    let mut param = Vec::new();
    let (mut start, mut value) = (Vec::new(), Vec::new());
    for p in parameters {
        let key = p["key"].as_str().ok_or_else(|| bad("parameters[].key"))?;
        let lo = p["bounds"][0]
            .as_f64()
            .ok_or_else(|| bad("parameters[].bounds"))?;
        let hi = p["bounds"][1]
            .as_f64()
            .ok_or_else(|| bad("parameters[].bounds"))?;
        param.push(format!("{key}={lo:e}:{hi:e}"));
        start.push(
            p["start"]
                .as_f64()
                .ok_or_else(|| bad("parameters[].start"))?,
        );
        value.push(
            p["value"]
                .as_f64()
                .ok_or_else(|| bad("parameters[].value"))?,
        );
    }
    let signal: Vec<String> = fit["signals"]
        .as_array()
        .ok_or_else(|| bad("signals"))?
        .iter()
        .filter_map(|s| s["signal"].as_str().map(str::to_string))
        .collect();
    let window = match (fit["window_s"][0].as_f64(), fit["window_s"][1].as_f64()) {
        (Some(a), Some(b)) => Some(format!("{a:e}:{b:e}")),
        _ => None,
    };
    let spec = FitSpec {
        scenario: Some(fitted_path.display().to_string()),
        data: Some(data.to_path_buf()),
        param,
        signal: signal.clone(),
        window,
        ..FitSpec::default()
    };
    let fail = |source| ReportError::Fit {
        path: fit_path.to_path_buf(),
        source: Box::new(source),
    };
    let problem = Problem::new(&spec).map_err(fail)?;
    let keep = |c: flpec_sim::record::Columns| {
        let mut names = vec!["t_s".to_string()];
        let mut cols = vec![c.get("t_s").map(<[f64]>::to_vec).unwrap_or_default()];
        for s in &signal {
            if let Some(v) = c.get(s) {
                names.push(s.clone());
                cols.push(v.to_vec());
            }
        }
        pack_columns(&names, &cols)
    };
    let start_trace = keep(problem.trace(&start).map_err(fail)?);
    let fitted_trace = keep(problem.trace(&value).map_err(fail)?);
    let at_start = problem.simulate(&start).map_err(fail)?;
    let at_fit = problem.simulate(&value).map_err(fail)?;
    let d = &problem.data;
    let mut names = vec!["t_s".to_string()];
    let mut cols = vec![d.t_s.clone()];
    for (k, name) in d.names.iter().enumerate() {
        names.push(name.clone());
        cols.push(d.values[k].clone());
    }
    for (label, sim) in [("start", &at_start), ("fitted", &at_fit)] {
        for (k, name) in d.names.iter().enumerate() {
            names.push(format!("residual_{label}_{name}"));
            cols.push(
                sim.values[k]
                    .iter()
                    .zip(&d.values[k])
                    .map(|(m, y)| m - y)
                    .collect(),
            );
        }
    }
    Ok(json!({
        "signals": d.names,
        "data_file": data.display().to_string(),
        "start": start_trace,
        "fitted": fitted_trace,
        "data": pack_columns(&names, &cols),
    }))
}
