//! A run folder: `summary.json`, `trace.csv`, `events.csv` and, if present, `scenario.toml`.

use std::path::Path;

use serde_json::{json, Value};

use crate::table::{number, pack_columns, read_csv};
use crate::ReportError;

/// The scenario that made a run and the overrides given on the command line, as the report
/// shows them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunProvenance {
    /// The scenario argument as typed (a built-in name or a file).
    pub scenario: String,
    /// The `--set KEY=VALUE` overrides, in order.
    pub sets: Vec<String>,
    /// The fully resolved scenario as TOML (`flpec check` prints the same).
    pub resolved_toml: String,
}

impl RunProvenance {
    /// The text of `scenario.toml`: comment lines naming the scenario argument and each
    /// override, then the resolved scenario; [`RunProvenance::parse`] reads it back.
    pub fn to_file_text(&self) -> String {
        let mut s = format!("# flpec run {}\n", self.scenario);
        for set in &self.sets {
            s.push_str(&format!("# --set {set}\n"));
        }
        s.push_str(&self.resolved_toml);
        s
    }

    /// Read back the text [`RunProvenance::to_file_text`] writes; any other TOML is taken as
    /// the resolved scenario with no overrides known.
    pub fn parse(text: &str) -> RunProvenance {
        let mut p = RunProvenance {
            resolved_toml: text.to_string(),
            ..RunProvenance::default()
        };
        for line in text.lines() {
            if let Some(s) = line.strip_prefix("# flpec run ") {
                p.scenario = s.trim().to_string();
            } else if let Some(s) = line.strip_prefix("# --set ") {
                p.sets.push(s.trim().to_string());
            } else if !line.starts_with('#') {
                break;
            }
        }
        p
    }
}

/// The page's data for one run folder. What is missing or cut short is listed in
/// `problems` (shown in the red banner) rather than refused, so that an incomplete run's
/// report shows what was written.
pub(crate) fn read(dir: &Path, provenance: Option<&RunProvenance>) -> Result<Value, ReportError> {
    let mut problems: Vec<String> = Vec::new();
    let summary_path = dir.join("summary.json");
    let summary = if summary_path.is_file() {
        let text = std::fs::read_to_string(&summary_path)
            .map_err(|e| ReportError::io(&summary_path, e))?;
        match serde_json::from_str::<Value>(&text) {
            Ok(v) => {
                if v.get("complete") == Some(&Value::Bool(false)) {
                    let why = v
                        .get("failure")
                        .and_then(Value::as_str)
                        .unwrap_or("no reason given");
                    problems.push(format!(
                        "the run is marked incomplete in summary.json: {why}"
                    ));
                }
                v
            }
            Err(e) => {
                problems.push(format!(
                    "summary.json is not valid JSON ({e}): a run still writing, or cut short"
                ));
                Value::Null
            }
        }
    } else {
        problems.push("summary.json is missing: the run did not finish writing".into());
        Value::Null
    };

    let trace_path = dir.join("trace.csv");
    let trace = if trace_path.is_file() {
        let (csv, cut) = read_csv(&trace_path)?;
        if cut {
            problems.push("the last line of trace.csv is cut short and was left out".into());
        }
        if csv.header.first().map(String::as_str) != Some("t_s") {
            return Err(ReportError::format(
                &trace_path,
                format!(
                    "the first column is {:?}; a trace starts with t_s",
                    csv.header.first().map(String::as_str).unwrap_or("")
                ),
            ));
        }
        let mut columns = vec![Vec::with_capacity(csv.rows.len()); csv.header.len()];
        for row in &csv.rows {
            for (c, field) in columns.iter_mut().zip(row) {
                c.push(number(field));
            }
        }
        pack_columns(&csv.header, &columns)
    } else {
        problems.push("trace.csv is missing".into());
        Value::Null
    };

    let events_path = dir.join("events.csv");
    let events = if events_path.is_file() {
        let (csv, cut) = read_csv(&events_path)?;
        if cut {
            problems.push("the last line of events.csv is cut short and was left out".into());
        }
        let col = |name: &str| csv.header.iter().position(|h| h == name);
        let (Some(t), Some(e), Some(d)) = (col("t_s"), col("event"), col("detail")) else {
            return Err(ReportError::format(
                &events_path,
                format!(
                    "header {:?}; expected t_s,event,detail",
                    csv.header.join(",")
                ),
            ));
        };
        json!({
            "t_s": csv.rows.iter().map(|r| number(&r[t])).collect::<Vec<_>>(),
            "event": csv.rows.iter().map(|r| r[e].as_str()).collect::<Vec<_>>(),
            "detail": csv.rows.iter().map(|r| r[d].as_str()).collect::<Vec<_>>(),
        })
    } else {
        problems.push("events.csv is missing".into());
        Value::Null
    };

    let scenario_path = dir.join("scenario.toml");
    let provenance = match provenance {
        Some(p) => Some(p.clone()),
        None if scenario_path.is_file() => Some(RunProvenance::parse(
            &std::fs::read_to_string(&scenario_path)
                .map_err(|e| ReportError::io(&scenario_path, e))?,
        )),
        None => None,
    };
    let scenario = provenance
        .map(|p| json!({"argument": p.scenario, "sets": p.sets, "toml": p.resolved_toml}));
    Ok(json!({
        "dir": dir.display().to_string(),
        "summary": summary,
        "trace": trace,
        "events": events,
        "scenario": scenario,
        "problems": problems,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn provenance_survives_its_file() {
        let p = RunProvenance {
            scenario: "closed-loop".into(),
            sets: vec!["piston.mass_kg=0.6".into(), "simulation.t_end_s=0.2".into()],
            resolved_toml: "name = \"closed-loop\"\n# a comment inside\n".into(),
        };
        let back = RunProvenance::parse(&p.to_file_text());
        assert_eq!(back.scenario, p.scenario);
        assert_eq!(back.sets, p.sets);
        assert!(back.resolved_toml.ends_with(&p.resolved_toml));
    }

    #[test]
    fn an_incomplete_run_is_read_with_its_problems_listed() {
        let dir = std::env::temp_dir().join(format!("flpec-report-run-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("summary.json"),
            r#"{"scenario":"x","complete":false,"failure":"step size too small at t = 0.1 s"}"#,
        )
        .unwrap();
        std::fs::write(dir.join("trace.csv"), "t_s,pc_pa\n0,1\n0.1,2\n0.2").unwrap();
        let v = read(&dir, None).unwrap();
        let problems: Vec<&str> = v["problems"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p.as_str().unwrap())
            .collect();
        assert_eq!(problems.len(), 3, "{problems:?}");
        assert!(problems[0].contains("step size too small at t = 0.1 s"));
        assert!(problems[1].contains("trace.csv is cut short"));
        assert!(problems[2].contains("events.csv is missing"));
        assert_eq!(v["trace"]["rows"], 2);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
