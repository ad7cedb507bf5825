//! `--set KEY=VALUE`: overrides applied by dotted key to the TOML table before it is
//! deserialised, so that a key that does not exist is refused by the same check as in a file.

use super::ScenarioError;

/// Parse a `--set` value as a TOML value (number, boolean, quoted string, array); anything
/// else is taken as a bare string (so `method=dopri5` works, and `mass_kg=heavy` is refused by
/// the type check with the key named).
fn parse_value(text: &str) -> toml::Value {
    match format!("v = {text}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").unwrap_or(toml::Value::String(text.into())),
        Err(_) => toml::Value::String(text.into()),
    }
}

pub(super) fn apply_set(table: &mut toml::Table, flag: &str) -> Result<String, ScenarioError> {
    let bad = |reason: &str| ScenarioError::BadSet {
        flag: flag.to_string(),
        reason: reason.to_string(),
    };
    let (key, value) = flag
        .split_once('=')
        .ok_or_else(|| bad("expected KEY=VALUE, e.g. piston.mass_kg=0.6"))?;
    let key = key.trim();
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(bad("empty key segment"));
    }
    let mut t = table;
    for p in &parts[..parts.len() - 1] {
        let entry = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry
            .as_table_mut()
            .ok_or_else(|| bad(&format!("`{p}` is not a section")))?;
    }
    t.insert(
        parts[parts.len() - 1].to_string(),
        parse_value(value.trim()),
    );
    Ok(key.to_string())
}
