//! A finished run's trace in memory, column by column.

/// A finished run's recorded columns.
///
/// Names are as in `trace.csv` (`"t_s"`, `"pc_pa"`, ...), values in SI units; every column has
/// the same length (one entry per output instant). [`Memory`](super::Memory) fills one from
/// the run's stream; figures (`flpec-plot`), fits and reports read it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Columns {
    /// Column names, in the order of `data`.
    pub names: Vec<String>,
    /// One vector per name, all of the same length.
    pub data: Vec<Vec<f64>>,
}

impl Columns {
    /// The column called `name`, or `None` if the run did not record it.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .and_then(|i| self.data.get(i))
            .map(Vec::as_slice)
    }

    /// Number of rows (the length of the shortest column; 0 without columns).
    pub fn rows(&self) -> usize {
        self.data.iter().map(Vec::len).min().unwrap_or(0)
    }
}
