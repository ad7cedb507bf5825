//! A constraint on a metric: `net_air_kg_per_s>=2e-4`, `peak_pc_pa<=3e6`.

use serde::Serialize;

/// `metric >= bound` or `metric <= bound`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Constraint {
    /// Metric name (a `results.csv` column).
    pub metric: String,
    /// `true` for `>=`, `false` for `<=`.
    pub at_least: bool,
    /// The bound, in the metric's unit.
    pub bound: f64,
}

impl std::fmt::Display for Constraint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let op = if self.at_least { ">=" } else { "<=" };
        write!(f, "\"{}{}{}\"", self.metric, op, self.bound)
    }
}

impl Constraint {
    /// Parse `METRIC>=X` or `METRIC<=X` (spaces allowed).
    pub fn parse(text: &str) -> Result<Constraint, String> {
        let (metric, at_least, bound) = if let Some((m, b)) = text.split_once(">=") {
            (m, true, b)
        } else if let Some((m, b)) = text.split_once("<=") {
            (m, false, b)
        } else {
            return Err(format!(
                "\"{text}\": expected METRIC>=X or METRIC<=X, e.g. net_air_kg_per_s>=2e-4"
            ));
        };
        let metric = metric.trim();
        if metric.is_empty() {
            return Err(format!("\"{text}\": no metric before the operator"));
        }
        let bound = bound
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|b| b.is_finite())
            .ok_or_else(|| format!("\"{text}\": `{}` is not a finite number", bound.trim()))?;
        Ok(Constraint {
            metric: metric.to_string(),
            at_least,
            bound,
        })
    }

    /// How far `value` is on the wrong side, relative to the bound's magnitude (0 when met;
    /// 1 for a missing value).
    pub fn violation(&self, value: Option<f64>) -> f64 {
        let Some(v) = value.filter(|v| v.is_finite()) else {
            return 1.0;
        };
        let short = if self.at_least {
            self.bound - v
        } else {
            v - self.bound
        };
        if short <= 0.0 {
            0.0
        } else {
            short / self.bound.abs().max(f64::MIN_POSITIVE)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_measures_violation() {
        let c = Constraint::parse("net_air_kg_per_s >= 2e-4").unwrap();
        assert_eq!(c.metric, "net_air_kg_per_s");
        assert!(c.at_least);
        assert_eq!(c.violation(Some(3e-4)), 0.0);
        assert!((c.violation(Some(1e-4)) - 0.5).abs() < 1e-12);
        assert_eq!(c.violation(None), 1.0);
        let c = Constraint::parse("peak_pc_pa<=3e6").unwrap();
        assert!(c.violation(Some(4.5e6)) > 0.0);
        assert!(Constraint::parse("x=1").is_err());
        assert!(Constraint::parse("x>=a").is_err());
    }
}
