//! Demand profiles of `[[loads]] kind = "profile"`: a CSV file with a header naming the
//! columns `t_s` and `mdot_kg_per_s`, one row per change of the demand, times strictly
//! increasing from `>= 0`, flows `>= 0` and finite. The demand is held from a row's time to the
//! next row's (zero before the first).

use std::path::{Path, PathBuf};

use flpec_model::params::{Load, LoadKind};

use super::ScenarioError;

/// The rows of every profile load (empty for other loads), the files found next to the
/// scenario file `origin` (or relative to the working directory).
pub(crate) fn read_profiles(
    origin: &str,
    loads: &[Load],
) -> Result<Vec<Vec<(f64, f64)>>, ScenarioError> {
    loads
        .iter()
        .enumerate()
        .map(|(i, load)| {
            if load.kind != LoadKind::Profile || load.profile_csv.is_empty() {
                return Ok(Vec::new());
            }
            let key = format!("loads[{i}].profile_csv");
            let path = resolve(origin, &load.profile_csv);
            let text = std::fs::read_to_string(&path).map_err(|e| ScenarioError::Profile {
                path: path.display().to_string(),
                key: key.clone(),
                message: format!("cannot read: {e}"),
            })?;
            parse(&text).map_err(|message| ScenarioError::Profile {
                path: path.display().to_string(),
                key,
                message,
            })
        })
        .collect()
}

fn resolve(origin: &str, file: &str) -> PathBuf {
    let p = Path::new(file);
    if p.is_absolute() {
        return p.to_path_buf();
    }
    match Path::new(origin).parent() {
        Some(dir) if Path::new(origin).is_file() && dir.join(p).exists() => dir.join(p),
        _ => p.to_path_buf(),
    }
}

/// Parse a profile; the error names the line, the value and what is allowed.
pub(crate) fn parse(text: &str) -> Result<Vec<(f64, f64)>, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((_, header)) = lines.next() else {
        return Err("empty: allowed a header `t_s,mdot_kg_per_s` and rows".into());
    };
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let (Some(it), Some(im)) = (
        cols.iter().position(|c| *c == "t_s"),
        cols.iter().position(|c| *c == "mdot_kg_per_s"),
    ) else {
        return Err(format!(
            "line 1: header `{header}`: allowed columns named t_s and mdot_kg_per_s"
        ));
    };
    let mut rows: Vec<(f64, f64)> = Vec::new();
    for (n, line) in lines {
        let line_no = n + 1;
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let num = |k: usize, name: &str| -> Result<f64, String> {
            let s = fields.get(k).copied().unwrap_or("");
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("line {line_no}: {name} = `{s}`: allowed a finite number"))
        };
        let (t, m) = (num(it, "t_s")?, num(im, "mdot_kg_per_s")?);
        if t < 0.0 {
            return Err(format!("line {line_no}: t_s = {t}: allowed >= 0"));
        }
        if let Some(&(prev, _)) = rows.last() {
            if t <= prev {
                return Err(format!(
                    "line {line_no}: t_s = {t}: allowed > {prev} (times strictly increasing)"
                ));
            }
        }
        if m < 0.0 {
            return Err(format!("line {line_no}: mdot_kg_per_s = {m}: allowed >= 0"));
        }
        rows.push((t, m));
    }
    if rows.is_empty() {
        return Err("no rows: allowed at least one `t_s,mdot_kg_per_s` row".into());
    }
    Ok(rows)
}

/// The demand of `rows` at `t_s` (held from each row's time; 0 before the first) \[kg/s\].
pub fn demand_at(rows: &[(f64, f64)], t_s: f64) -> f64 {
    match rows.iter().rposition(|&(t, _)| t <= t_s) {
        Some(k) => rows[k].1,
        None => 0.0,
    }
}

/// The first change of `rows` strictly after `t_s` \[s\] (infinite if none).
pub fn next_change_after(rows: &[(f64, f64)], t_s: f64) -> f64 {
    rows.iter()
        .map(|&(t, _)| t)
        .find(|&t| t > t_s)
        .unwrap_or(f64::INFINITY)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_holds_piecewise_constant() {
        let rows = parse("t_s,mdot_kg_per_s\n0,1e-4\n2.5,3e-4\n").unwrap();
        assert_eq!(rows, vec![(0.0, 1e-4), (2.5, 3e-4)]);
        assert_eq!(demand_at(&rows, 2.49), 1e-4);
        assert_eq!(demand_at(&rows, 2.5), 3e-4);
        assert_eq!(next_change_after(&rows, 0.0), 2.5);
        assert!(next_change_after(&rows, 2.5).is_infinite());
    }

    #[test]
    fn refuses_bad_profiles_naming_line_and_value() {
        let e = parse("t_s,mdot_kg_per_s\n0,1e-4\n0,2e-4\n").unwrap_err();
        assert!(
            e.contains("line 3") && e.contains("strictly increasing"),
            "{e}"
        );
        let e = parse("t_s,mdot_kg_per_s\n0,-1e-4\n").unwrap_err();
        assert!(
            e.contains("mdot_kg_per_s = -0.0001") && e.contains(">= 0"),
            "{e}"
        );
        let e = parse("t_s,mdot_kg_per_s\n0,abc\n").unwrap_err();
        assert!(e.contains("`abc`"), "{e}");
        let e = parse("time,flow\n0,1\n").unwrap_err();
        assert!(e.contains("header"), "{e}");
    }
}
