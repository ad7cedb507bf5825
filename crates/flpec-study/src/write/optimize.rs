//! An optimisation's files: `history.csv` (every evaluation, with the best so far per start),
//! `optimize.json` (the problem, base, best and per-start reports), `best.toml` (the best
//! point as a runnable scenario) and `plots/convergence.png`/`.svg`.

use std::path::{Path, PathBuf};

use serde_json::json;

use super::output::number;
use super::plots;
use crate::error::StudyError;
use crate::optimize::{OptimizeSpec, Sense};
use crate::result::OptimizeResult;

/// Write `history.csv`, `optimize.json`, `best.toml` (when given) and the convergence plot
/// into `dir`; returns the files written.
pub fn write_outputs(
    spec: &OptimizeSpec,
    result: &OptimizeResult,
    dir: &Path,
    best_toml: Option<&str>,
) -> Result<Vec<PathBuf>, StudyError> {
    std::fs::create_dir_all(dir).map_err(|e| StudyError::io(dir, e))?;
    let mut written = Vec::new();
    let keys: Vec<&str> = spec.variables.iter().map(|v| v.key.as_str()).collect();
    let mut header: Vec<String> = vec!["start".into(), "evaluation".into()];
    header.extend(keys.iter().map(|k| k.to_string()));
    header.extend(
        [
            "status",
            "feasible",
            "violation",
            "objective",
            "best_so_far",
        ]
        .iter()
        .map(|s| s.to_string()),
    );
    header.extend(result.metric_names.iter().cloned());
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    let io = |e: csv::Error| StudyError::io(&dir.join("history.csv"), e);
    w.write_record(&header).map_err(io)?;
    let mut best_cost = f64::INFINITY;
    let mut best_obj: Option<f64> = None;
    let mut current = None;
    for e in &result.history {
        if current != e.start {
            current = e.start;
            best_cost = f64::INFINITY;
            best_obj = None;
        }
        if e.cost < best_cost {
            best_cost = e.cost;
            best_obj = e.feasible().then_some(e.objective).flatten();
        }
        let mut r = vec![
            e.start.map_or(String::new(), |s| s.to_string()),
            e.evaluation.to_string(),
        ];
        r.extend(e.values.iter().map(|v| number(Some(*v))));
        r.push(e.status.as_str().into());
        r.push(e.feasible().to_string());
        r.push(number(Some(e.violation)));
        r.push(number(e.objective));
        r.push(number(best_obj));
        r.extend(e.metrics.iter().map(|m| number(*m)));
        w.write_record(&r).map_err(io)?;
    }
    let bytes = w.into_inner().map_err(|e| StudyError::io(dir, e))?;
    let path = dir.join("history.csv");
    std::fs::write(&path, bytes).map_err(|e| StudyError::io(&path, e))?;
    written.push(path);
    if let Some(toml) = best_toml {
        let path = dir.join("best.toml");
        let head = format!(
            "# flpec optimize: {} {} = {} (base {}); run it with `flpec run {}`\n",
            match spec.sense {
                Sense::Maximize => "maximised",
                Sense::Minimize => "minimised",
            },
            spec.metric,
            number(result.best.objective),
            number(result.base.objective),
            path.display()
        );
        std::fs::write(&path, head + toml).map_err(|e| StudyError::io(&path, e))?;
        written.push(path);
    }
    let doc = json!({
        "problem": spec,
        "base": result.base,
        "best": result.best,
        "improvement": result.improvement(),
        "relative_improvement": result.improvement().zip(result.base.objective)
            .and_then(|(d, b)| (b != 0.0).then(|| d / b.abs())),
        "best_feasible": result.best.feasible(),
        "evaluations": result.history.len(),
        "interrupted": result.interrupted,
        "starts": result.starts,
        "metrics": result.metric_names,
    });
    let path = dir.join("optimize.json");
    std::fs::write(
        &path,
        serde_json::to_string_pretty(&doc).unwrap_or_default() + "\n",
    )
    .map_err(|e| StudyError::io(&path, e))?;
    written.push(path);
    written.extend(plots::write_convergence(spec, result, &dir.join("plots"))?);
    Ok(written)
}
