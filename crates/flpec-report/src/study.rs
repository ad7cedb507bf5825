//! A study folder (`flpec sweep`: `results.csv`, `study.json`) or an optimisation folder
//! (`flpec optimize`: `history.csv`, `optimize.json`).

use std::path::Path;

use serde_json::{json, Value};

use crate::table::{cell, read_csv};
use crate::{FolderKind, ReportError};

/// The page's data for a study: the design table (numbers as numbers), the varied keys
/// (its inputs), the metrics, the study's own JSON (Sobol indices under `sensitivity` when
/// computed) and, per row index, the relative link to that run's report or folder when the
/// study kept one (`runs/<index>/`).
pub(crate) fn read(dir: &Path, kind: FolderKind) -> Result<Value, ReportError> {
    let (table_name, meta_name) = match kind {
        FolderKind::Optimize => ("history.csv", "optimize.json"),
        _ => ("results.csv", "study.json"),
    };
    let meta_path = dir.join(meta_name);
    let text = std::fs::read_to_string(&meta_path).map_err(|e| ReportError::io(&meta_path, e))?;
    let meta: Value = serde_json::from_str(&text)
        .map_err(|e| ReportError::format(&meta_path, format!("not valid JSON: {e}")))?;
    let variables = match kind {
        FolderKind::Optimize => &meta["problem"]["variables"],
        _ => &meta["study"]["variables"],
    };
    let inputs: Vec<String> = variables
        .as_array()
        .map(|v| {
            v.iter()
                .filter_map(|x| x["key"].as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default();
    let table_path = dir.join(table_name);
    let (csv, cut) = read_csv(&table_path)?;
    let mut problems = Vec::new();
    if cut {
        problems.push(format!(
            "the last line of {table_name} is cut short and was left out"
        ));
    }
    if meta.get("complete") == Some(&Value::Bool(false)) {
        problems.push(format!("{meta_name} marks the study incomplete"));
    }
    if let Some(missing) = inputs.iter().find(|k| !csv.header.contains(k)) {
        return Err(ReportError::format(
            &table_path,
            format!("no column {missing:?}, a key {meta_name} says was varied"),
        ));
    }
    let rows: Vec<Vec<Value>> = csv
        .rows
        .iter()
        .map(|r| r.iter().map(|f| cell(f)).collect())
        .collect();
    let index = csv.header.iter().position(|h| h == "index");
    let mut links = serde_json::Map::new();
    if let Some(i) = index {
        for r in &csv.rows {
            let run = Path::new("runs").join(&r[i]);
            for target in ["report.html", "summary.json"] {
                if dir.join(&run).join(target).is_file() {
                    links.insert(
                        r[i].clone(),
                        json!(run.join(target).to_string_lossy().replace('\\', "/")),
                    );
                    break;
                }
            }
        }
    }
    let metrics = meta["metrics"].clone();
    Ok(json!({
        "dir": dir.display().to_string(),
        "kind": kind.word(),
        "table_file": table_name,
        "columns": csv.header,
        "rows": rows,
        "inputs": inputs,
        "metrics": metrics,
        "meta": meta,
        "links": links,
        "problems": problems,
    }))
}
