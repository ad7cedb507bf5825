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

/// The page's packing of one numeric column: the values' little-endian IEEE 754 bytes,
/// shuffled (every value's first byte, then every value's second byte, ...: smooth signals
/// then hold long runs of equal high bytes), compressed with zlib (RFC 1950, which the
/// browser's `DecompressionStream("deflate")` reads), in base64. Lossless for the width
/// given; a 10 s trace at 0.1 ms compresses to about a fifth of its binary size.
fn pack(bytes_le: Vec<u8>, width: usize) -> String {
    let n = bytes_le.len() / width;
    let mut shuffled = vec![0u8; bytes_le.len()];
    for (i, value) in bytes_le.chunks_exact(width).enumerate() {
        for (j, byte) in value.iter().enumerate() {
            shuffled[j * n + i] = *byte;
        }
    }
    let compressed = miniz_oxide::deflate::compress_to_vec_zlib(&shuffled, 6);
    base64::engine::general_purpose::STANDARD.encode(compressed)
}

/// The values as 64-bit floats (`Float64Array` in the page), packed as [`pack`] says.
pub(crate) fn pack_f64(values: &[f64]) -> String {
    pack(values.iter().flat_map(|v| v.to_le_bytes()).collect(), 8)
}

/// The values as 32-bit floats (`Float32Array`): 7 significant digits, NaN kept; packed as
/// [`pack`] says.
pub(crate) fn pack_f32(values: &[f64]) -> String {
    pack(
        values
            .iter()
            .flat_map(|v| (*v as f32).to_le_bytes())
            .collect(),
        4,
    )
}

/// Numeric columns for the page: `{"names": [...], "rows": n, "t_s": f64 packed,
/// "columns": [f32 packed, ...]}`, the first column being the time.
pub(crate) fn pack_columns(names: &[String], columns: &[Vec<f64>]) -> Value {
    let rows = columns.first().map_or(0, Vec::len);
    json!({
        "names": names,
        "rows": rows,
        "encoding": "le-shuffle-zlib-base64",
        "t_s": columns.first().map(|c| pack_f64(c)).unwrap_or_default(),
        "columns": columns.iter().skip(1).map(|c| pack_f32(c)).collect::<Vec<_>>(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The page's unpacking, in Rust: base64, zlib, unshuffle.
    fn unpack(text: &str, width: usize) -> Vec<u8> {
        let z = base64::engine::general_purpose::STANDARD
            .decode(text)
            .unwrap();
        let shuffled = miniz_oxide::inflate::decompress_to_vec_zlib(&z).unwrap();
        let n = shuffled.len() / width;
        (0..shuffled.len())
            .map(|k| shuffled[(k % width) * n + k / width])
            .collect()
    }

    #[test]
    fn packs_round_trip() {
        let v = [0.0, 1.5, -2.25e5, f64::NAN, 1.0 / 3.0];
        let back: Vec<f64> = unpack(&pack_f64(&v), 8)
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(back.len(), 5);
        assert_eq!(&back[..3], &v[..3]);
        assert!(back[3].is_nan());
        assert_eq!(back[4], 1.0 / 3.0);
        let back: Vec<f32> = unpack(&pack_f32(&v), 4)
            .chunks(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(back.len(), 5);
        assert_eq!(back[2], -2.25e5);
        assert!(back[3].is_nan());
        assert_eq!(back[4], (1.0f64 / 3.0) as f32);
    }

    #[test]
    fn a_constant_column_packs_to_almost_nothing() {
        let v = vec![101_325.0; 100_000];
        assert!(pack_f32(&v).len() < 2_000, "{}", pack_f32(&v).len());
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
