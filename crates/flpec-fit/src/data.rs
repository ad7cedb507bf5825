//! Measured data: a CSV with a `t_s` column and one or more measured signals named as trace
//! columns (`pc_pa`, `pe_pa`, `pp_pa`, ...), sampled at any rate, possibly irregularly.
//!
//! The file is validated once, at load, and every refusal names the file, the line (the
//! file's own line number, counting the header as line 1) or the column, and what is
//! allowed. Lines starting with `#` and blank lines are skipped.
//!
//! ```
//! use flpec_fit::data::Measured;
//! let m = Measured::parse("m.csv", "t_s,pc_pa\n0.0,101325\n0.001,110000\n").unwrap();
//! assert_eq!(m.t_s, vec![0.0, 0.001]);
//! assert_eq!(m.column("pc_pa").unwrap()[1], 110000.0);
//! let e = Measured::parse("m.csv", "t_s,pc_pa\n0.0,101325\n0.001,NaN\n").unwrap_err();
//! assert_eq!(e.to_string(),
//!     "m.csv: line 3, column pc_pa: `NaN` is not a finite number; allowed: finite numbers (no empty cells, NaN or inf)");
//! ```

use std::path::Path;

use crate::FitError;

/// Measured signals on one time base.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    /// The file, as named in errors.
    pub file: String,
    /// Time stamps \[s\], strictly increasing.
    pub t_s: Vec<f64>,
    /// Signal names (the header without `t_s`), in file order.
    pub names: Vec<String>,
    /// One vector per name, each as long as `t_s`.
    pub values: Vec<Vec<f64>>,
    /// The file line of each row (for messages).
    pub lines: Vec<usize>,
}

impl Measured {
    /// Read and validate a CSV file.
    pub fn load(path: &Path) -> Result<Measured, FitError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| FitError::Data {
            file: file.clone(),
            location: "file".into(),
            message: format!("cannot read: {e}; allowed: a readable CSV with a t_s column"),
        })?;
        Self::parse(&file, &text)
    }

    /// Validate CSV text; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<Measured, FitError> {
        let err = |location: String, message: String| FitError::Data {
            file: file.to_string(),
            location,
            message,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (header_line, header) = lines.next().ok_or_else(|| {
            err(
                "header".into(),
                "the file is empty; allowed: a header `t_s,<signal>,...` and rows of numbers"
                    .into(),
            )
        })?;
        let names: Vec<String> = header
            .split(',')
            .map(|c| c.trim().trim_matches('"').to_string())
            .collect();
        let Some(t_col) = names.iter().position(|n| n == "t_s") else {
            return Err(err(
                format!("line {header_line} (header)"),
                format!(
                    "no `t_s` column (found: {}); allowed: a header with `t_s` and signals named as trace columns (pc_pa, pe_pa, pp_pa, ...)",
                    names.join(", ")
                ),
            ));
        };
        for (i, n) in names.iter().enumerate() {
            if n.is_empty() {
                return Err(err(
                    format!("line {header_line} (header), column {}", i + 1),
                    "empty column name; allowed: trace column names".into(),
                ));
            }
            if names[..i].contains(n) {
                return Err(err(
                    format!("line {header_line} (header), column {n}"),
                    "appears twice; allowed: each column once".into(),
                ));
            }
        }
        if names.len() < 2 {
            return Err(err(
                format!("line {header_line} (header)"),
                "only `t_s`; allowed: `t_s` and at least one measured signal".into(),
            ));
        }
        let signal_cols: Vec<usize> = (0..names.len()).filter(|&i| i != t_col).collect();
        let mut m = Measured {
            file: file.to_string(),
            t_s: Vec::new(),
            names: signal_cols.iter().map(|&i| names[i].clone()).collect(),
            values: vec![Vec::new(); signal_cols.len()],
            lines: Vec::new(),
        };
        let mut row = Vec::with_capacity(names.len());
        for (line, text) in lines {
            row.clear();
            for (i, cell) in text.split(',').enumerate() {
                let cell = cell.trim();
                let name = names.get(i).map_or("?", String::as_str);
                let v: f64 = cell.parse().map_err(|_| {
                    err(
                        format!("line {line}, column {name}"),
                        format!("`{cell}` is not a number; allowed: finite numbers (no empty cells, NaN or inf)"),
                    )
                })?;
                if !v.is_finite() {
                    return Err(err(
                        format!("line {line}, column {name}"),
                        format!("`{cell}` is not a finite number; allowed: finite numbers (no empty cells, NaN or inf)"),
                    ));
                }
                row.push(v);
            }
            if row.len() != names.len() {
                return Err(err(
                    format!("line {line}"),
                    format!(
                        "{} values; allowed: {} (one per header column)",
                        row.len(),
                        names.len()
                    ),
                ));
            }
            let t = row[t_col];
            if let Some(&previous) = m.t_s.last() {
                if t <= previous {
                    return Err(err(
                        format!("line {line}, column t_s"),
                        format!("t_s = {t} does not follow the previous row's {previous}; allowed: strictly increasing time"),
                    ));
                }
            }
            m.t_s.push(t);
            m.lines.push(line);
            for (k, &c) in signal_cols.iter().enumerate() {
                m.values[k].push(row[c]);
            }
        }
        if m.t_s.is_empty() {
            return Err(err(
                "rows".into(),
                "no data rows; allowed: at least one row of numbers under the header".into(),
            ));
        }
        Ok(m)
    }

    /// The measured column `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.values[i].as_slice())
    }

    /// The rows with `t0_s <= t_s <= t1_s`; an error if none is left.
    pub fn window(&self, t0_s: f64, t1_s: f64) -> Result<Measured, FitError> {
        let keep: Vec<usize> = (0..self.t_s.len())
            .filter(|&i| self.t_s[i] >= t0_s && self.t_s[i] <= t1_s)
            .collect();
        if keep.is_empty() {
            return Err(FitError::Data {
                file: self.file.clone(),
                location: "column t_s".into(),
                message: format!(
                    "no row within the window [{t0_s}, {t1_s}] s (the data span [{}, {}] s); allowed: a window that holds data",
                    self.t_s[0],
                    self.t_s[self.t_s.len() - 1]
                ),
            });
        }
        Ok(Measured {
            file: self.file.clone(),
            t_s: keep.iter().map(|&i| self.t_s[i]).collect(),
            names: self.names.clone(),
            values: self
                .values
                .iter()
                .map(|v| keep.iter().map(|&i| v[i]).collect())
                .collect(),
            lines: keep.iter().map(|&i| self.lines[i]).collect(),
        })
    }

    /// Check that every row lies in the simulated span `[0, t_end_s]`, naming the first row
    /// outside it.
    pub fn check_span(&self, t_end_s: f64, scenario: &str) -> Result<(), FitError> {
        let outside = self.t_s.iter().position(|&t| !(0.0..=t_end_s).contains(&t));
        match outside {
            None => Ok(()),
            Some(i) => Err(FitError::Data {
                file: self.file.clone(),
                location: format!("line {}, column t_s", self.lines[i]),
                message: format!(
                    "t_s = {} is outside the simulated span [0, {t_end_s}] s of scenario {scenario}; allowed: 0 <= t_s <= simulation.t_end_s (narrow the data with --window, or --set simulation.t_end_s=...)",
                    self.t_s[i]
                ),
            }),
        }
    }

    /// Keep only the signals `names` (in that order); the error names a missing one and lists
    /// the file's columns.
    pub fn select(&self, names: &[String]) -> Result<Measured, FitError> {
        let mut values = Vec::with_capacity(names.len());
        for n in names {
            let Some(c) = self.column(n) else {
                return Err(FitError::Data {
                    file: self.file.clone(),
                    location: format!("column {n}"),
                    message: format!(
                        "no such column (the file has: t_s, {}); allowed: a signal the file measures",
                        self.names.join(", ")
                    ),
                });
            };
            values.push(c.to_vec());
        }
        Ok(Measured {
            file: self.file.clone(),
            t_s: self.t_s.clone(),
            names: names.to_vec(),
            values,
            lines: self.lines.clone(),
        })
    }

    /// Write `t_s` and the signals as CSV (the format [`Measured::parse`] reads), with
    /// optional `#` comment lines first.
    pub fn to_csv(&self, comments: &[String]) -> String {
        let mut s = String::new();
        for c in comments {
            s.push_str("# ");
            s.push_str(c);
            s.push('\n');
        }
        s.push_str("t_s");
        for n in &self.names {
            s.push(',');
            s.push_str(n);
        }
        s.push('\n');
        for i in 0..self.t_s.len() {
            s.push_str(&format!("{:.7}", self.t_s[i]));
            for v in &self.values {
                s.push_str(&format!(",{:.1}", v[i]));
            }
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refused(text: &str) -> String {
        Measured::parse("m.csv", text).unwrap_err().to_string()
    }

    #[test]
    fn bad_files_are_refused_naming_the_place() {
        assert!(refused("").contains("empty"));
        assert!(refused("time,pc_pa\n0,1\n").contains("no `t_s` column"));
        assert!(refused("t_s\n0\n").contains("only `t_s`"));
        assert!(refused("t_s,pc_pa,pc_pa\n0,1,1\n").contains("appears twice"));
        assert!(refused("t_s,pc_pa\n").contains("no data rows"));
        let e = refused("t_s,pc_pa\n0,1\n0.2,2\n0.1,3\n");
        assert!(
            e.contains("line 4, column t_s") && e.contains("strictly increasing"),
            "{e}"
        );
        let e = refused("t_s,pc_pa\n0,1\n0,2\n");
        assert!(e.contains("line 3, column t_s"), "{e}");
        let e = refused("t_s,pc_pa\n0,1\n1,\n");
        assert!(
            e.contains("line 3, column pc_pa") && e.contains("not a number"),
            "{e}"
        );
        let e = refused("t_s,pc_pa\n0,1\n1,inf\n");
        assert!(e.contains("not a finite number"), "{e}");
        let e = refused("t_s,pc_pa\n0,1,3\n");
        assert!(e.contains("line 2") && e.contains("3 values"), "{e}");
    }

    #[test]
    fn comments_window_span_and_selection() {
        let m = Measured::parse(
            "m.csv",
            "# measured\nt_s,pe_pa,pc_pa\n0.0,1,10\n\n0.01,2,20\n0.02,3,30\n",
        )
        .unwrap();
        assert_eq!(m.lines, vec![3, 5, 6]);
        let w = m.window(0.005, 0.02).unwrap();
        assert_eq!(w.t_s, vec![0.01, 0.02]);
        assert!(m.window(0.5, 0.6).is_err());
        assert!(m.check_span(0.02, "x").is_ok());
        let e = m.check_span(0.015, "x").unwrap_err().to_string();
        assert!(
            e.contains("line 6, column t_s") && e.contains("outside"),
            "{e}"
        );
        let s = m.select(&["pc_pa".into()]).unwrap();
        assert_eq!(s.values, vec![vec![10.0, 20.0, 30.0]]);
        let e = m.select(&["pp_pa".into()]).unwrap_err().to_string();
        assert!(
            e.contains("column pp_pa") && e.contains("t_s, pe_pa, pc_pa"),
            "{e}"
        );
        let back = Measured::parse("again.csv", &s.to_csv(&["c".into()])).unwrap();
        assert_eq!(back.values, s.values);
    }
}
