//! The study folder: `results.csv` (one row per run) and `study.json` (the resolved study,
//! counts, summary statistics, sensitivity indices).
//!
//! `results.csv` columns: `index`, `block` (Saltelli designs only), one per varied key named by
//! the key (`KEY.probability` and `KEY` for a drawn list, the list as space-separated
//! indices), `status` (`ok`, `incomplete`, `failed`), `warnings` (`;`-separated tags), the
//! metrics, `wall_time_s`, and `message`. Numbers are written in the shortest form that reads
//! back to the same `f64` (zmij), so the file is byte-identical on any number of threads apart
//! from the `wall_time_s` column.

use std::path::{Path, PathBuf};

use serde_json::{json, Map, Value};

use crate::error::StudyError;
use crate::result::{Row, Status, SweepResult};
use crate::setup::{Draw, Study};

/// File name of the results table.
pub const RESULTS: &str = "results.csv";
/// File name of the study description.
pub const STUDY_JSON: &str = "study.json";

/// A number in its shortest exact form; empty for none or not finite.
pub fn number(v: Option<f64>) -> String {
    flpec_sim::text::shortest(v)
}

/// The header of `results.csv`.
pub fn header(study: &Study, metrics: &[String]) -> Vec<String> {
    let mut h = vec!["index".to_string()];
    if study.sensitivity {
        h.push("block".into());
    }
    for v in &study.variables {
        h.push(v.column());
        if matches!(v.draw, Draw::Misfires { .. }) {
            h.push(v.key.clone());
        }
    }
    h.push("status".into());
    h.push("warnings".into());
    h.extend(metrics.iter().cloned());
    h.push("wall_time_s".into());
    h.push("message".into());
    h
}

fn record(study: &Study, row: &Row) -> Vec<String> {
    let mut r = vec![row.index.to_string()];
    if study.sensitivity {
        r.push(row.block.clone());
    }
    for (i, v) in study.variables.iter().enumerate() {
        r.push(number(row.values.get(i).copied()));
        if matches!(v.draw, Draw::Misfires { .. }) {
            let list = row.lists.get(i).and_then(Option::as_ref);
            r.push(list.map_or(String::new(), |l| {
                l.iter().map(u32::to_string).collect::<Vec<_>>().join(" ")
            }));
        }
    }
    r.push(row.status.as_str().into());
    r.push(row.warnings.join(";"));
    r.extend(row.metrics.iter().map(|m| number(*m)));
    r.push(number(Some(row.wall_time_s)));
    r.push(row.message.clone());
    r
}

fn csv_line(fields: &[String]) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    // Writing to memory cannot fail.
    let _ = w.write_record(fields);
    let bytes = w.into_inner().unwrap_or_default();
    String::from_utf8_lossy(&bytes).into_owned()
}

/// One row as a CSV line (with its newline).
pub fn row_line(study: &Study, row: &Row) -> String {
    csv_line(&record(study, row))
}

/// Write the header and `rows` to `path` (through a temporary file, so a reader never sees a
/// half-written table).
pub fn write_rows<'a>(
    path: &Path,
    header: &[String],
    study: &Study,
    rows: impl Iterator<Item = &'a Row>,
) -> Result<(), StudyError> {
    let mut text = csv_line(header);
    for row in rows {
        text.push_str(&row_line(study, row));
    }
    let tmp = path.with_extension("csv.tmp");
    std::fs::write(&tmp, text).map_err(|e| StudyError::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| StudyError::io(path, e))
}

/// The rows of an earlier run of the same study. Rows that do not parse (a line cut short
/// when the study was killed) are skipped and will be run again.
pub fn read_rows(
    path: &Path,
    header: &[String],
    study: &Study,
    metrics: &[String],
) -> Result<Vec<Row>, StudyError> {
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(path)
        .map_err(|e| StudyError::io(path, e))?;
    let found: Vec<String> = reader
        .headers()
        .map_err(|e| StudyError::io(path, e))?
        .iter()
        .map(str::to_string)
        .collect();
    if found != header {
        return Err(StudyError::bad(format!(
            "--resume: {} has other columns than this study's (a different study?)",
            path.display()
        )));
    }
    let col = |name: &str| header.iter().position(|h| h == name);
    let mut rows = Vec::new();
    for rec in reader.records().flatten() {
        if rec.len() != header.len() {
            continue;
        }
        let num = |s: &str| -> Option<f64> { s.parse().ok() };
        let parsed = (|| -> Option<Row> {
            let index = rec.get(0)?.parse().ok()?;
            let block = if study.sensitivity {
                rec.get(1)?.to_string()
            } else {
                String::new()
            };
            let mut values = Vec::new();
            let mut lists = Vec::new();
            for v in &study.variables {
                values.push(num(rec.get(col(&v.column())?)?)?);
                lists.push(match v.draw {
                    Draw::Misfires { .. } => Some(
                        rec.get(col(&v.key)?)?
                            .split_whitespace()
                            .map(|s| s.parse().ok())
                            .collect::<Option<Vec<u32>>>()?,
                    ),
                    Draw::Value { .. } => None,
                });
            }
            let status = Status::parse(rec.get(col("status")?)?)?;
            let warnings = rec
                .get(col("warnings")?)?
                .split(';')
                .filter(|s| !s.is_empty())
                .map(str::to_string)
                .collect();
            let metrics = metrics
                .iter()
                .map(|m| col(m).and_then(|c| rec.get(c)).and_then(num))
                .collect();
            Some(Row {
                index,
                block,
                values,
                lists,
                status,
                warnings,
                metrics,
                wall_time_s: num(rec.get(col("wall_time_s")?)?).unwrap_or(0.0),
                message: rec.get(col("message")?)?.to_string(),
            })
        })();
        if let Some(row) = parsed {
            rows.push(row);
        }
    }
    Ok(rows)
}

/// Refuse to resume into a folder that holds another study.
pub fn check_resumable(dir: &Path, study: &Study) -> Result<(), StudyError> {
    let path = dir.join(STUDY_JSON);
    let results = dir.join(RESULTS);
    let Ok(text) = std::fs::read_to_string(&path) else {
        if results.exists() {
            return Err(StudyError::bad(format!(
                "--resume: {} is missing, so the rows of {} cannot be matched to this study",
                path.display(),
                results.display()
            )));
        }
        return Ok(());
    };
    let found: Value = serde_json::from_str(&text).unwrap_or(Value::Null);
    let want = serde_json::to_value(study).unwrap_or(Value::Null);
    if found.get("study") != Some(&want) {
        return Err(StudyError::bad(format!(
            "--resume: {} describes a different study (scenario, keys, design or seed differ)",
            path.display()
        )));
    }
    Ok(())
}

/// Write `study.json`; with `result` and the plot files, the counts, statistics, sensitivity
/// indices and plots.
pub fn write_study_json(
    dir: &Path,
    study: &Study,
    metrics: &[String],
    result: Option<(&SweepResult, &[PathBuf])>,
) -> Result<(), StudyError> {
    let mut doc = Map::new();
    doc.insert(
        "study".into(),
        serde_json::to_value(study).unwrap_or(Value::Null),
    );
    doc.insert("design".into(), json!(study.design.spelling()));
    doc.insert("metrics".into(), json!(metrics));
    match result {
        None => {
            doc.insert("complete".into(), json!(false));
        }
        Some((r, plots)) => {
            let count = |s: Status| r.rows.iter().filter(|row| row.status == s).count();
            doc.insert("complete".into(), json!(!r.interrupted));
            doc.insert(
                "runs".into(),
                json!({
                    "planned": r.planned,
                    "finished": r.rows.len(),
                    "ok": count(Status::Ok),
                    "incomplete": count(Status::Incomplete),
                    "failed": count(Status::Failed),
                    "resumed": r.resumed,
                    "interrupted": r.interrupted,
                }),
            );
            doc.insert("wall_time_s".into(), json!(r.wall_time_s));
            if !study.constraints.is_empty() {
                let feasible = r
                    .rows
                    .iter()
                    .filter(|row| crate::stats::feasible(study, metrics, row))
                    .count();
                doc.insert(
                    "constraints".into(),
                    json!({
                        "constraints": study.constraints.iter().map(|c| c.to_string().trim_matches('"').to_string()).collect::<Vec<_>>(),
                        "feasible_rows": feasible,
                    }),
                );
            }
            let mut stats = Map::new();
            for s in &r.stats {
                stats.insert(
                    s.metric.clone(),
                    serde_json::to_value(s).unwrap_or(Value::Null),
                );
            }
            doc.insert("statistics".into(), Value::Object(stats));
            if !r.sensitivity.is_empty() {
                let mut sens = Map::new();
                for s in &r.sensitivity {
                    sens.insert(
                        s.metric.clone(),
                        serde_json::to_value(s).unwrap_or(Value::Null),
                    );
                }
                doc.insert("sensitivity".into(), Value::Object(sens));
            }
            doc.insert(
                "plots".into(),
                json!(plots
                    .iter()
                    .map(|p| p.strip_prefix(dir).unwrap_or(p).display().to_string())
                    .collect::<Vec<_>>()),
            );
        }
    }
    let path = dir.join(STUDY_JSON);
    let text = serde_json::to_string_pretty(&Value::Object(doc)).unwrap_or_default();
    std::fs::write(&path, text + "\n").map_err(|e| StudyError::io(&path, e))
}
