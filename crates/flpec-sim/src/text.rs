//! How numbers and messages are written, once for the crates that write them (the scenario
//! checks, the trace and stream writers, studies and fits): the shortest text that reads back
//! to a number's bits, a number as a person writes it in a message, and a message on one line.
//!
//! ```
//! use flpec_sim::text::{compact, one_line, shortest};
//! assert_eq!(shortest(Some(0.1)), "0.1");
//! assert_eq!(shortest(Some(f64::NAN)), ""); // a missing value: an empty field
//! assert_eq!(compact(0.045), "0.045");
//! assert_eq!(compact(6e5), "600000");
//! assert_eq!(compact(1e308), "1e308");
//! assert_eq!(one_line("expected a number\n  at line 2"), "expected a number at line 2");
//! ```

/// A number as a person writes it in a message: `0.045`, `600000`, `1e308`, never 300 digits.
/// Plain for `1e-4 <= |v| < 1e6`, for 0 and for values that are not finite (`inf`, `NaN`),
/// else with an exponent (`6.5e-7`); either way the shortest digits that read back to `v`.
/// One printer: the plant's key table writes its ranges with it too.
pub use flpec_model::params::compact;

/// The shortest text that reads back to the bits of `v` (`0.1`, `6.5e-7`, `1e21`), as the
/// trace, the controller streams and the study tables write numbers; empty for none or a value
/// that is not finite (a missing value in a CSV field). [`ShortestWriter`] writes the same
/// into a line without allocating.
pub fn shortest(v: Option<f64>) -> String {
    let mut line = String::new();
    if let Some(v) = v {
        ShortestWriter::default().push(&mut line, v);
    }
    line
}

/// Appends numbers to a line as [`shortest`] writes them, reusing one buffer: a number costs
/// no allocation (the trace writer's and the stream recorders' inner loop).
#[derive(Default)]
pub struct ShortestWriter {
    buffer: zmij::Buffer,
}

impl ShortestWriter {
    /// Appends `v` to `line` in its shortest exact form, or nothing if it is not finite.
    pub fn push(&mut self, line: &mut String, v: f64) {
        if v.is_finite() {
            line.push_str(self.buffer.format_finite(v));
        }
    }
}

/// `s` on one line: every run of white space (line breaks included) becomes one space, and
/// the ends are trimmed, so that a parser's multi-line report fits an error message's line.
pub fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shortest_reads_back_to_the_same_bits() {
        let mut w = ShortestWriter::default();
        for v in [
            0.1,
            1.0 / 3.0,
            6.5e-7,
            -2.1e-13,
            1e21,
            f64::MIN_POSITIVE,
            f64::MAX,
            -0.0,
        ] {
            let mut line = String::new();
            w.push(&mut line, v);
            assert_eq!(
                line.parse::<f64>().unwrap().to_bits(),
                v.to_bits(),
                "{line}"
            );
            assert_eq!(shortest(Some(v)), line);
        }
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(shortest(Some(v)), "");
        }
        assert_eq!(shortest(None), "");
    }

    #[test]
    fn compact_is_plain_in_the_middle_and_exponential_outside() {
        assert_eq!(compact(1e-4), "0.0001");
        assert_eq!(compact(9.9e-5), "9.9e-5");
        assert_eq!(compact(999_999.0), "999999");
        assert_eq!(compact(1e6), "1e6");
        assert_eq!(compact(-2.5e-7), "-2.5e-7");
        assert_eq!(compact(f64::INFINITY), "inf");
        assert_eq!(compact(f64::NAN), "NaN");
        assert_eq!(compact(0.0), "0");
    }
}
