//! Reading the CSV files the commands write, and packing numeric columns for the page.

use std::path::Path;

use base64::Engine;
use serde_json::{json, Value};

use crate::ReportError;

/// A CSV file read whole: its header and its records as text (comment lines `#` skipped).
pub(crate) struct CsvText {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

/// Read `path` as CSV; a record whose field count differs from the header's is an error
/// naming its line, except a last record cut short (a run stopped while writing), which is
/// dropped and counted in `cut`.
pub(crate) fn read_csv(path: &Path) -> Result<(CsvText, bool), ReportError> {
    let text = std::fs::read_to_string(path).map_err(|e| ReportError::io(path, e))?;
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .flexible(true)
        .from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| ReportError::format(path, format!("unreadable header: {e}")))?
        .iter()
        .map(str::to_string)
        .collect();
    if header.is_empty() || header.iter().all(String::is_empty) {
        return Err(ReportError::format(path, "no header line"));
    }
    let mut rows = Vec::new();
    let mut cut = false;
    let records: Vec<_> = reader.records().collect();
    let last = records.len().saturating_sub(1);
    for (i, record) in records.into_iter().enumerate() {
        let record = record.map_err(|e| ReportError::format(path, e.to_string()))?;
        if record.len() != header.len() {
            if i == last && record.len() < header.len() {
                cut = true;
                continue;
            }
            let line = record.position().map(|p| p.line()).unwrap_or(0);
            return Err(ReportError::format(
                path,
                format!(
                    "line {line}: {} fields where the header has {}",
                    record.len(),
                    header.len()
                ),
            ));
        }
        rows.push(record.iter().map(str::to_string).collect());
    }
    Ok((CsvText { header, rows }, cut))
}

/// A field as a number: empty or unparsable -> NaN (as `trace.csv` writes a missing value).
pub(crate) fn number(field: &str) -> f64 {
    field.trim().parse().unwrap_or(f64::NAN)
}

/// A field as JSON: a number where it parses as a finite one, else the text.
pub(crate) fn cell(field: &str) -> Value {
    match field.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => json!(x),
        _ => json!(field),
    }
}

/// Base64 of the values as little-endian IEEE 754 doubles (`Float64Array` in the page).
pub(crate) fn pack_f64(values: &[f64]) -> String {
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// Base64 of the values as little-endian IEEE 754 singles (`Float32Array`): 7 significant
/// digits, NaN kept.
pub(crate) fn pack_f32(values: &[f64]) -> String {
    let bytes: Vec<u8> = values
        .iter()
        .flat_map(|v| (*v as f32).to_le_bytes())
        .collect();
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// Numeric columns for the page: `{"names": [...], "rows": n, "t_s": f64 base64,
/// "columns": [f32 base64, ...]}`, the first column being the time.
pub(crate) fn pack_columns(names: &[String], columns: &[Vec<f64>]) -> Value {
    let rows = columns.first().map_or(0, Vec::len);
    json!({
        "names": names,
        "rows": rows,
        "t_s": columns.first().map(|c| pack_f64(c)).unwrap_or_default(),
        "columns": columns.iter().skip(1).map(|c| pack_f32(c)).collect::<Vec<_>>(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packs_round_trip_through_base64() {
        let v = [0.0, 1.5, -2.25e5, f64::NAN];
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(pack_f64(&v))
            .unwrap();
        let back: Vec<f64> = bytes
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(&back[..3], &v[..3]);
        assert!(back[3].is_nan());
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(pack_f32(&v))
            .unwrap();
        assert_eq!(bytes.len(), 16);
        assert_eq!(f32::from_le_bytes(bytes[8..12].try_into().unwrap()), -2.25e5);
    }

    #[test]
    fn a_last_row_cut_short_is_dropped_and_flagged() {
        let dir = std::env::temp_dir().join(format!("flpec-report-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("trace.csv");
        std::fs::write(&p, "t_s,pc_pa\n0.0,1\n0.1,2\n0.2").unwrap();
        let (t, cut) = read_csv(&p).unwrap();
        assert!(cut);
        assert_eq!(t.rows.len(), 2);
        std::fs::write(&p, "t_s,pc_pa\n0.0,1\n0.1\n0.2,3\n").unwrap();
        let e = read_csv(&p).err().unwrap().to_string();
        assert!(e.contains("line 3") && e.contains("1 fields"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
